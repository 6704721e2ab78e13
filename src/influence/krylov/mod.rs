//! Iterative solve of C(s) X = W for large meshes: GMRES, right-preconditioned by the steady
//! influence matrix carrying the wake's convected phase.
//!
//! Why: a dense complex LU costs (8/3) N^3 real operations at every s-plane point, four times
//! the steady real LU; at N = 4000 it is most of a Q point (docs/solver.md). But C(s) tends
//! to C_0 where the unsteady factor does (Cho & Williams 1993, Eq. 5: Kbar_p -> 1 as xi -> 0), so C_0's LU,
//! computed once per Mach number, is a preconditioner whose quality does not depend on the
//! paneling (iteration counts are the same at N = 250, 1000 and 4000), and each iteration then
//! costs one pass over C(s) and one product with C_0^-1 (O(N^2); the explicit inverse is
//! formed once per Mach number, with the preconditioner). The preconditioner is
//!
//!   M = D_r C_0 D_s,  D_r = diag exp(-s_bar (x_i - x_c)),  D_s = diag exp(s_bar (x_j - x_c)),
//!
//! i.e. M_ij = exp(-s_bar (x_i - x_j)) C_0,ij with x_i the receiver's control point and x_j the
//! source's load point: the phase e^{-s (x_i - x_j) / U} with which a disturbance shed at x_j
//! reaches x_i downstream by convection (the wake's part of the kernel), so M^-1 = D_s^-1 C_0^-1 D_r^-1
//! costs no more than C_0^-1. x_c (the mean x) only keeps the factors near 1; the product does
//! not depend on it. Measured on the AR 4 bench wing, N = 1000, relative residual 1e-12:
//! 20 iterations at p = -0.2 + 0.8i against 25 with C_0 alone, 37 against 49 at p = 2i, 9
//! against 10 at p = 0.1i (the exponent scale 0.5, 0.8, 1.2 instead of 1 needed more).
//!
//! Block flexible GCR (`block`) minimises every column's residual over one search space
//! shared by the right-hand sides: each pass reads C(s) once for the m new directions
//! (`rows_times`, a row-parallel, cache-tiled product) and applies C_0^-1 once to their 2 m
//! real and imaginary parts. A sequence of points (`GafEngine::q_points`) recycles: each
//! point's space is seeded with the answers extrapolated from the points before and its
//! directions are deflated by the previous point's space (`Recycle`). The monitored residual
//! is the true one, W - C X, up to rounding; the answer is accepted only after an explicit
//! residual W - C X in double precision meets 10 GMRES_TOL, otherwise the caller falls back
//! to the LU (`None`).
//!
//! Which solver serves a point is a fixed rule of N, the number of right-hand sides m and |p|
//! (`policy::choose`), never of timings: the same input gives the same bits on every run. A
//! point solved alone (`GafEngine::q`, the root finders) depends on no other point; a point
//! of a `q_points` sequence depends on the set of points (within GMRES_TOL), which is solved
//! in an order fixed by the points' values. The rule's constants
//! (the cost of an iteration against the LU's, and the iterations a point takes) were measured
//! once and are written down with the measurements in docs/solver.md. `--solver lu|gmres`
//! overrides it; the answers of the two agree to about GMRES_TOL.
//!
//! Files: `policy` (the rule and the engine's solver state), `preconditioner` (M^-1),
//! `product` (C(s) X), `block` (the iteration and the recycling).

mod block;
mod policy;
mod preconditioner;
mod product;
#[cfg(test)]
mod tests;

pub use block::{block_rows, BlockSolve, Recycle, Space};
pub use policy::{
    choose, expected_iterations, iteration_budget, Choice, Iterative, Record, Solver, GMRES_MIN_N,
};
pub use preconditioner::SteadyPreconditioner;
pub use product::rows_times;

/// Relative residual ||w_j - C x_j|| / ||w_j|| at which a column is accepted. The mixed
/// LU reaches about eps sqrt(N) ||C|| ||x||; 1e-12 keeps the answer within about 1e-12 of
/// it (tests `gmres_matches_lu`, `engine_solves_large_systems_iteratively`), far inside the
/// table's own 1e-6.
pub const GMRES_TOL: f64 = 1e-12;

/// Most iterations ever taken before the fallback to the LU.
pub const GMRES_MAX_ITER: usize = 50;
