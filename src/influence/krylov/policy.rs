//! Which solver serves a point: a fixed rule of N, the number of right-hand sides m and |p|
//! (`choose`), and the engine's solver state (`Iterative`: the user's choice, the
//! preconditioner, the record of what was done).
//!
//! The rule compares two numbers. `iteration_budget(n, m)`: how many GMRES iterations cost as
//! much as the complex mixed LU, from a cost model of the two (an iteration reads C(s) once
//! and multiplies 2 m real columns by C_0^-1: about N^2 (A + B m); the LU is about C N^3 +
//! D N^2). `expected_iterations(|p|)`: the iterations a point takes, which grow about linearly
//! with |p| (the unsteady part of C(s) that M = D_r C_0 D_s leaves out grows with the reduced
//! frequency) and do not depend on the paneling. GMRES serves a point where the expected
//! iterations are within GMRES_SHARE of the budget; a point where GMRES then runs out of its
//! budget goes to the LU (the solve is repeated, the answer is the LU's). The constants and the
//! measurements behind them: docs/solver.md.

use faer::Mat;

use super::block::{block_rows, Recycle};
use super::preconditioner::SteadyPreconditioner;
use super::GMRES_MAX_ITER;
use crate::error::{input, Result};
use crate::influence::SteadyAic;
use crate::C64;

/// The user's choice of solver for C(s) X = W.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Solver {
    /// The rule of `choose` (default).
    #[default]
    Auto,
    /// The mixed LU at every point.
    Lu,
    /// GMRES at every point of a mesh with a preconditioner, up to GMRES_MAX_ITER iterations,
    /// else the LU.
    Gmres,
}

impl Solver {
    /// "auto" | "lu" | "gmres".
    pub fn parse(s: &str) -> Result<Solver> {
        match s {
            "auto" => Ok(Solver::Auto),
            "lu" => Ok(Solver::Lu),
            "gmres" => Ok(Solver::Gmres),
            _ => Err(input(format!(
                "--solver {s}: use auto (the rule of docs/solver.md), lu or gmres"
            ))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Solver::Auto => "auto",
            Solver::Lu => "lu",
            Solver::Gmres => "gmres",
        }
    }

    fn code(self) -> u8 {
        self as u8
    }

    fn from_code(c: u8) -> Solver {
        match c {
            1 => Solver::Lu,
            2 => Solver::Gmres,
            _ => Solver::Auto,
        }
    }
}

/// Fewest panels solved by GMRES under `Solver::Auto`: the mixed LU's threshold. Below it the
/// LU is a small part of a Q point (the assembly and the table dominate) and the cost model,
/// measured from N = 1000, is not known to hold.
pub const GMRES_MIN_N: usize = crate::linalg::MIXED_MIN_N;

/// Share of the budget the expected iterations may take for GMRES to serve a point: the
/// expected count is a model (`expected_iterations`, within about 25 % of the measured counts
/// on the meshes of docs/solver.md), and a point that runs out costs the budget and the LU.
pub(super) const GMRES_SHARE: f64 = 0.75;

/// Cost model (docs/solver.md), in units of one pass over C(s): an iteration costs
/// N^2 (ITER_A + ITER_B m) + ITER_C, the mixed LU LU_C N^3 + LU_D N^2. Fitted to the measured
/// ratio LU / iteration on the bench wing (N = 1000-4000, m = 2-10).
const ITER_A: f64 = 1.0;
const ITER_B: f64 = 0.1;
const ITER_C: f64 = 5.0e4;
const LU_C: f64 = 0.008;
const LU_D: f64 = 30.0;

/// How many GMRES iterations with m right-hand sides cost as much as the complex mixed LU at N
/// panels (the cost model above; at most GMRES_MAX_ITER).
pub fn iteration_budget(n: usize, m: usize) -> usize {
    let n2 = (n * n) as f64;
    let lu = LU_C * n2 * n as f64 + LU_D * n2;
    let iteration = n2 * (ITER_A + ITER_B * m as f64) + ITER_C;
    ((lu / iteration).floor() as usize).min(GMRES_MAX_ITER)
}

/// Iterations expected at |p| (p = s b / U): ITS_0 + ITS_SLOPE |p|, fitted to the counts on
/// the imaginary axis of the bench wing (12, 16, 24, 42 at |p| = 0.25, 0.5, 1, 2, the same
/// with 2 and 10 modes and at every N; docs/solver.md). Damped points (Re p < 0) take more
/// beyond |p| = 1: GMRES then runs out of its budget and the LU answers.
pub fn expected_iterations(p_abs: f64) -> f64 {
    ITS_0 + ITS_SLOPE * p_abs
}

const ITS_0: f64 = 7.0;
const ITS_SLOPE: f64 = 18.0;

/// The solver of one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// GMRES with this iteration cap (then the LU).
    Gmres(usize),
    /// The LU.
    Lu,
}

/// The solver for a point of n unknowns, m right-hand sides and |p| = `p_abs` under `solver`.
/// Auto: GMRES capped at the budget where N >= GMRES_MIN_N and the expected iterations are
/// within GMRES_SHARE of it.
pub fn choose(solver: Solver, n: usize, m: usize, p_abs: f64) -> Choice {
    match solver {
        Solver::Lu => Choice::Lu,
        Solver::Gmres => Choice::Gmres(GMRES_MAX_ITER),
        Solver::Auto => {
            let budget = iteration_budget(n, m);
            if n >= GMRES_MIN_N && expected_iterations(p_abs) <= GMRES_SHARE * budget as f64 {
                Choice::Gmres(budget)
            } else {
                Choice::Lu
            }
        }
    }
}

/// What the solves of one mesh have done so far (counts only: the same for every run).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Record {
    /// Solves by GMRES and their iterations in all.
    pub solves: usize,
    pub iterations: usize,
    /// Points sent to the LU after GMRES ran out of iterations.
    pub fallbacks: usize,
    /// Points the rule sent to the LU.
    pub lu: usize,
}

/// The solver state of one mesh: the user's choice, the preconditioner (built on first use),
/// the record.
#[derive(Default)]
pub struct Iterative {
    solver: std::sync::atomic::AtomicU8,
    precond: std::sync::OnceLock<Option<SteadyPreconditioner>>,
    record: std::sync::Mutex<Record>,
}

impl Iterative {
    /// X of C X = W (C row-major at s_bar, |p| = `p_abs`) by the iterative solver, or None
    /// where the caller solves by the LU: `choose` picks the LU, C_0 has no preconditioner,
    /// or the iteration runs out. With `rec` (a sequence of points) the solve is seeded and
    /// deflated from the points before (`block`); the caller keeps the answer in it.
    pub fn solve(
        &self,
        aic: &SteadyAic,
        sbar: C64,
        p_abs: f64,
        rows: &[C64],
        w: &Mat<C64>,
        rec: Option<&mut Recycle>,
    ) -> Option<Mat<C64>> {
        let (n, m) = (w.nrows(), w.ncols());
        let cap = match choose(self.solver(), n, m, p_abs) {
            Choice::Gmres(cap) => cap,
            Choice::Lu => {
                self.lock_record().lu += 1;
                return None;
            }
        };
        let Some(pre) = self.preconditioner(aic) else {
            self.lock_record().lu += 1;
            return None;
        };
        let (seeds, previous) = match &rec {
            Some(r) => (r.seeds(sbar, m), r.space()),
            None => (Vec::new(), None),
        };
        let solve = block_rows(rows, n, w, pre, sbar, cap, &seeds, previous);
        let (x, its) = (solve.x, solve.passes);
        if let (Some(r), Some(x)) = (rec, &x) {
            r.keep(sbar, x, Some(solve.space));
        }
        if std::env::var("SPLANE_DEBUG").is_ok() {
            let how = if x.is_some() { "converged" } else { "ran out" };
            let seeded = if seeds.is_empty() { "" } else { ", seeded" };
            eprintln!(
                "GMRES N {n} m {m} |p| {p_abs:.4}: {its} iterations ({how}, cap {cap}{seeded})"
            );
        }
        let mut r = self.lock_record();
        if x.is_some() {
            r.solves += 1;
            r.iterations += its;
        } else {
            r.fallbacks += 1;
        }
        x
    }

    fn lock_record(&self) -> std::sync::MutexGuard<'_, Record> {
        self.record.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The preconditioner of `aic`, built on first use (None if C_0 has no single-precision
    /// inverse).
    pub fn preconditioner(&self, aic: &SteadyAic) -> Option<&SteadyPreconditioner> {
        self.precond
            .get_or_init(|| SteadyPreconditioner::new(aic))
            .as_ref()
    }

    /// The solver to use from now on.
    pub fn set_solver(&self, s: Solver) {
        self.solver
            .store(s.code(), std::sync::atomic::Ordering::Relaxed);
    }

    pub fn solver(&self) -> Solver {
        Solver::from_code(self.solver.load(std::sync::atomic::Ordering::Relaxed))
    }

    pub fn record(&self) -> Record {
        *self.lock_record()
    }
}
