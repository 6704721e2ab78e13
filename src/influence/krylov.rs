//! Iterative solve of C(s) X = W for large meshes: GMRES, right-preconditioned by the steady
//! influence matrix carrying the wake's convected phase.
//!
//! Why: a dense complex LU costs (8/3) N^3 real operations at every s-plane point, four times
//! the steady real LU; at N = 4000 it is most of a Q point (README, Benchmarks). But C(s) tends
//! to C_0 where the unsteady factor does (seed Eq. 5: Kbar_p -> 1 as xi -> 0), so C_0's LU,
//! computed once per Mach number, is a preconditioner whose quality does not depend on the
//! paneling (iteration counts are the same at N = 250, 1000 and 4000), and each iteration then
//! costs one pass over C(s) and one product with C_0^-1 (O(N^2); a pair of triangular solves
//! with C_0's LU until the inverse is formed at the third solve, `INVERSE_AFTER`). The
//! preconditioner is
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
//! Flexible GMRES (Saad 1993; GMRES: Saad & Schultz 1986) runs the right-hand sides in
//! lockstep, one Arnoldi process per column, so that every iteration reads C(s) once for all
//! of them (`rows_times`, a row-parallel, cache-tiled product, two columns per pass) and
//! applies C_0^-1 once to their 2 m real and imaginary parts. Right preconditioning keeps the
//! monitored residual the true one, W - C X; the answer is accepted only after a final
//! explicit residual W - C X in double precision meets 10 GMRES_TOL, otherwise the caller
//! falls back to the LU (`None`).
//!
//! Which solver serves a point (`Iterative::solve`) is decided on this machine's times: a
//! prior cost model (`iteration_budget`) picks the first trial; every GMRES solve is then timed
//! (`Timing`), C_0's LU was timed when the preconditioner was built, and `GafEngine` times its
//! LU solves, so that GMRES is kept where one LU costs at least GMRES_MIN_BUDGET of its
//! iterations (`Costs`). Between machines the two solvers' relative cost differs by a factor of
//! two (Costs' constants); the answer does not depend on the choice beyond GMRES_TOL.
use faer::Mat;
use rayon::prelude::*;

use super::solve::{transpose, PackedLu};
use super::{linalg_pool, SteadyAic};
use crate::C64;

/// Relative residual ||w_j - C x_j|| / ||w_j|| at which a column is accepted. The mixed
/// LU reaches about eps sqrt(N) ||C|| ||x||; 1e-12 keeps the answer within about 1e-12 of
/// it (tests `gmres_matches_lu`, `engine_solves_large_systems_iteratively`), far inside the
/// table's own 1e-6.
pub const GMRES_TOL: f64 = 1e-12;

/// Most iterations ever taken before the fallback to the LU.
pub const GMRES_MAX_ITER: usize = 50;

/// Iterations a point is taken to need while its mesh has no record (`Costs::choose`), and the
/// least cap of a trial: typical points need
/// 9-25 iterations (module doc), 44 at |p| = 2 on the bench wing; a solve that runs out costs
/// the budget's iterations and then the LU, once per engine (`GafEngine` keeps to the LU from
/// that |p| on).
pub const GMRES_MIN_BUDGET: usize = 25;

/// How many iterations cost as much as the complex LU, for N panels and m right-hand sides:
/// the prior, used until the engine has timed its own solves (`Costs`). An iteration (C(s) x,
/// the product with C_0^-1 and the orthogonalization) costs about N^2 (1.0 + 0.55 m) ns + 0.15 ms, the mixed LU about 0.027 N^3 + 35 N^2 ns (`splane bench`,
/// N = 250-4000, m = 2, 5, 10, per iteration: m = 2 1.2-1.6, 1.8-2.2, 2.2-2.3 N^2 ns at
/// N = 1000, 2000, 4000; m = 10 5.3-8.2; the LU 0.055-0.10 s, 0.28-0.43 s, 1.7-2.4 s). So the
/// budget is 27 for N = 1000 and m = 2, 41 for N = 2000, 50 (the cap) for N = 4000; 22 for
/// N = 4000 and m = 10, 9 for N = 250. Ratios measured on this machine (2-core Xeon with
/// AVX-512); they decide only which solver is tried first, not the answer.
pub fn iteration_budget(n: usize, m: usize) -> usize {
    let n2 = (n * n) as f64;
    let lu = 0.027 * n2 * n as f64 + 35.0 * n2;
    let iteration = n2 * (1.0 + 0.55 * m as f64) + 1.5e5;
    ((lu / iteration).floor() as usize).min(GMRES_MAX_ITER)
}

/// Smallest prior `iteration_budget` for which GMRES is tried on a mesh whose costs have not
/// been measured yet (`Costs`): the prior's constants are one machine's, and on another the
/// two solvers' relative cost differs by a factor of two (2-core AMD EPYC with AVX-512,
/// 2026-12-21: ten modes at N = 4000, 45 ms per iteration against the prior's 104, the LU
/// 1.75 s against 2.29). Half of GMRES_MIN_BUDGET: where GMRES loses, each of a mesh's trial
/// points (`Costs::choose`, the first three) costs at most about two LUs, once per mesh.
pub const GMRES_TRY_BUDGET: usize = 12;

/// The complex mixed LU's time over that of C_0's real single-precision LU at the same N,
/// used for the LU's cost until the engine has timed one: 4 by operation count ((8/3) N^3
/// against (2/3) N^3 real operations); measured 3.0-3.3 (Xeon) and 3.85 (EPYC) at N = 4000,
/// 2.5-3.2 at N = 1000, so it errs towards trying GMRES.
pub const LU_PER_C0_LU: f64 = 4.0;

/// Fewest iterations of a solve whose time is taken as the iteration's (`Costs::note_gmres`):
/// a solve's fixed costs (the final residual's product pass, the set-up) are spread over its
/// iterations; timed so, the two-iteration solve at p = 0 made GMRES look slower than the LU
/// at every later point of a 2000-panel mesh with ten modes.
pub const TIMED_MIN_ITERATIONS: usize = 8;

/// What the solves of one mesh cost on this machine, measured as they run: the inputs of the
/// measured budget (`Costs::budget`), which replaces the prior `iteration_budget` once GMRES
/// has run with the inverse in place. Fastest times seen (the others carry other load).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Costs {
    /// Seconds of C_0's single-precision LU (the preconditioner's).
    pub c0_lu: Option<f64>,
    /// Seconds of the complex mixed LU solve of C(s) (`GafEngine`'s fallback).
    pub lu: Option<f64>,
    /// Right-hand sides and seconds per GMRES iteration, with the inverse in place
    /// (`Timing::iteration_seconds`).
    pub iteration: Option<(usize, f64)>,
}

impl Costs {
    /// The LU's time: measured, else LU_PER_C0_LU times C_0's.
    pub fn lu_seconds(&self) -> Option<f64> {
        self.lu.or(self.c0_lu.map(|t| LU_PER_C0_LU * t))
    }

    /// How many iterations with m right-hand sides cost one LU, from measured times (None
    /// until both are known for this m).
    pub fn budget(&self, m: usize) -> Option<usize> {
        let t = self.iteration_for(m)?;
        let lu = self.lu_seconds()?;
        Some(((lu / t).floor() as usize).min(GMRES_MAX_ITER))
    }

    /// The solver for a point of n unknowns and m right-hand sides where `expected`
    /// iterations are expected (`expected_at`; GMRES_MIN_BUDGET when unknown). With measured
    /// costs, GMRES capped at the measured budget where that covers the expected iterations,
    /// but first the LU once to be timed while its time is only estimated and the budget is
    /// under twice them (where the estimate's error could decide, `needs_lu_timing`). Without,
    /// a trial where the prior `iteration_budget` reaches GMRES_TRY_BUDGET, capped at the
    /// larger of the prior and GMRES_MIN_BUDGET (a mesh's first INVERSE_AFTER + 1 GMRES solves
    /// are trials: the iteration is timed once the inverse is in place, `note_gmres`), unless
    /// the expected iterations exceed that cap.
    pub fn choose(&self, n: usize, m: usize, expected: Option<f64>) -> Choice {
        let need = expected.unwrap_or(GMRES_MIN_BUDGET as f64);
        if self.needs_lu_timing(m, need) {
            return Choice::Lu(Why::TimeLu);
        }
        match self.budget(m) {
            Some(b) if b as f64 >= need => Choice::Gmres(b),
            Some(_) => Choice::Lu(Why::Slower),
            None => {
                let prior = iteration_budget(n, m);
                let cap = prior.max(GMRES_MIN_BUDGET);
                if prior < GMRES_TRY_BUDGET {
                    Choice::Lu(Why::Small)
                } else if need > cap as f64 {
                    Choice::Lu(Why::Beyond)
                } else {
                    Choice::Gmres(cap)
                }
            }
        }
    }

    /// Whether the choice between the solvers waits on timing the LU (`choose`): its time is
    /// only estimated and the measured budget is under twice the iterations needed.
    pub fn needs_lu_timing(&self, m: usize, need: f64) -> bool {
        self.lu.is_none() && self.budget(m).is_some_and(|b| (b as f64) < 2.0 * need)
    }

    /// Seconds per iteration measured with m right-hand sides.
    fn iteration_for(&self, m: usize) -> Option<f64> {
        self.iteration.filter(|&(mi, _)| mi == m).map(|(_, t)| t)
    }

    fn keep_fastest(old: Option<f64>, t: f64) -> Option<f64> {
        if !(t.is_finite() && t > 0.0) {
            return old;
        }
        Some(old.map_or(t, |o| o.min(t)))
    }

    /// Take in a timed GMRES solve of m right-hand sides: one with the inverse in place and of
    /// TIMED_MIN_ITERATIONS or more (until then a mesh's solves are trials, `choose`).
    pub fn note_gmres(&mut self, m: usize, timing: &Timing) {
        if timing.iterations < TIMED_MIN_ITERATIONS {
            return;
        }
        let Some(t) = timing.iteration_seconds() else {
            return;
        };
        self.iteration = Costs::keep_fastest(self.iteration_for(m), t).map(|t| (m, t));
    }

    /// Take in a timed LU solve.
    pub fn note_lu(&mut self, seconds: f64) {
        self.lu = Costs::keep_fastest(self.lu, seconds);
    }
}

/// The solver `Costs::choose` picks for a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// GMRES with this iteration cap.
    Gmres(usize),
    /// The LU, and why.
    Lu(Why),
}

/// Why a point goes to the LU (`Choice`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Why {
    /// Nothing measured and the prior budget below GMRES_TRY_BUDGET: a small mesh or many
    /// right-hand sides.
    Small,
    /// Nothing measured and the iterations expected beyond the trial's cap.
    Beyond,
    /// The LU is timed once, the choice being close (`Costs::needs_lu_timing`).
    TimeLu,
    /// The measured budget is below the iterations expected.
    Slower,
}

/// Where the time of one GMRES solve went (`gmres_rows`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timing {
    /// Iterations taken.
    pub iterations: usize,
    /// The whole solve, and the forming of C_0^-1 where this solve formed it (seconds).
    pub seconds: f64,
    pub inverse: f64,
    /// Whether M^-1 used the explicit inverse.
    pub with_inverse: bool,
}

impl Timing {
    /// Seconds per iteration with the inverse in place: the solve's time less the inverse's
    /// forming, over the iterations (None without iterations, or for a solve by triangular
    /// solves, which cost 2-3 times the inverse's product and are not what later points pay).
    pub fn iteration_seconds(&self) -> Option<f64> {
        (self.iterations > 0 && self.with_inverse)
            .then(|| (self.seconds - self.inverse) / self.iterations as f64)
    }
}

/// Largest |Re s_bar| |x - x_c| for which the phase factors are used; beyond it they would
/// spread the scaling by more than e^15 and the preconditioner falls back to C_0 alone.
const PHASE_MAX: f64 = 15.0;

/// Iterations expected at |s_bar| = `s` from earlier solves of the same mesh, given as
/// (|s_bar|, iterations) of the smallest and the largest |s_bar| solved: the counts grow about
/// linearly with |s_bar| (bench wing: 9, 14, 23, 44 at |p| = 0.1, 0.42, 0.82, 2), so beyond the
/// largest they are extrapolated along the line through the two (through the origin, which
/// overestimates, when they are closer than a factor 1.2). None (try it) within the range
/// solved, beyond 3 times its top (too far to extrapolate) or without history.
pub fn expected_iterations(lo: (f64, usize), hi: (f64, usize), s: f64) -> Option<f64> {
    if !(s > hi.0 && s <= 3.0 * hi.0) || hi.0 <= 0.0 {
        return None;
    }
    let slope = if hi.0 > 1.2 * lo.0 {
        (hi.1 as f64 - lo.1 as f64) / (hi.0 - lo.0)
    } else {
        hi.1 as f64 / hi.0
    };
    Some(hi.1 as f64 + slope.max(0.0) * (s - hi.0))
}

/// Iterations expected at |s_bar| = `s` up to the largest |s_bar| solved, from the same
/// (|s_bar|, iterations) pairs as `expected_iterations`: the smallest's count below it,
/// linear between the two. None beyond the largest.
pub fn iterations_within(lo: (f64, usize), hi: (f64, usize), s: f64) -> Option<f64> {
    if s > hi.0 {
        return None;
    }
    if s <= lo.0 || hi.0 <= lo.0 {
        return Some(lo.1 as f64);
    }
    let t = (s - lo.0) / (hi.0 - lo.0);
    Some(lo.1 as f64 + t * (hi.1 as f64 - lo.1 as f64))
}

/// Iterations expected at |s_bar| = `s` from a mesh's record (`iterations_within`, else
/// `expected_iterations`); None without history or too far beyond it.
pub fn expected_at(range: Option<((f64, usize), (f64, usize))>, s: f64) -> Option<f64> {
    let (lo, hi) = range?;
    iterations_within(lo, hi, s).or_else(|| expected_iterations(lo, hi, s))
}

/// What the iterative solves of one mesh have done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Record {
    /// Solves by GMRES and their iterations in all.
    pub solves: usize,
    pub iterations: usize,
    /// Points sent to the LU after GMRES ran out of iterations.
    pub fallbacks: usize,
    /// Points sent to the LU without trying, their expected iterations being over the budget.
    pub skipped: usize,
    /// Points sent to the LU because the measured costs (`Costs`) put fewer iterations in one
    /// LU than the point is expected to need.
    pub slower: usize,
    /// Points sent to the LU to time it (`Costs::needs_lu_timing`).
    pub lu_timing: usize,
    /// (|s_bar|, iterations) of the solves at the smallest and the largest |s_bar|.
    pub range: Option<((f64, usize), (f64, usize))>,
    /// Smallest |s_bar| at which GMRES ran out: points at or beyond it go to the LU.
    pub limit: Option<f64>,
}

/// The iterative solve of one mesh's systems: whether to use it at a point (the budget,
/// the record of earlier points), its preconditioner (built on first use) and the record.
#[derive(Default)]
pub struct Iterative {
    disabled: std::sync::atomic::AtomicBool,
    precond: std::sync::OnceLock<Option<SteadyPreconditioner>>,
    record: std::sync::Mutex<Record>,
    costs: std::sync::Mutex<Costs>,
}

impl Iterative {
    /// X of C X = W (C row-major at s_bar) by GMRES, or None where the caller should use the
    /// LU: GMRES ran out at a |s_bar| this small before, `Costs::choose` picks the LU (from
    /// the measured costs, else the prior budget, and the iterations the mesh's record
    /// expects here, `expected_at`; the reason is counted in the record), C_0 has no
    /// preconditioner, or GMRES runs out now. Every GMRES solve is timed into the costs.
    pub fn solve(
        &self,
        aic: &SteadyAic,
        sbar: C64,
        rows: &[C64],
        w: &Mat<C64>,
    ) -> Option<Mat<C64>> {
        let (n, m) = (w.nrows(), w.ncols());
        let s = sbar.norm();
        if self.disabled.load(std::sync::atomic::Ordering::Relaxed) {
            return None;
        }
        let cap = {
            let mut r = self.lock_record();
            if r.limit.is_some_and(|l| s >= l) {
                return None;
            }
            match self.costs().choose(n, m, expected_at(r.range, s)) {
                Choice::Gmres(cap) => cap,
                Choice::Lu(why) => {
                    match why {
                        Why::Small => {}
                        Why::Beyond => r.skipped += 1,
                        Why::TimeLu => r.lu_timing += 1,
                        Why::Slower => r.slower += 1,
                    }
                    return None;
                }
            }
        };
        let pre = self.preconditioner(aic)?;
        let (out, timing) = gmres_rows(rows, n, w, pre, sbar, cap);
        {
            let mut c = self.lock_costs();
            c.c0_lu.get_or_insert(pre.lu_seconds);
            if out.is_some() {
                c.note_gmres(m, &timing);
            }
        }
        let mut r = self.lock_record();
        match &out {
            Some((_, its)) => {
                let its = *its;
                r.solves += 1;
                r.iterations += its;
                r.range = Some(match r.range {
                    None => ((s, its), (s, its)),
                    Some((lo, hi)) => (
                        if s < lo.0 { (s, its) } else { lo },
                        if s > hi.0 { (s, its) } else { hi },
                    ),
                });
            }
            None => {
                r.fallbacks += 1;
                r.limit = Some(r.limit.map_or(s, |l| l.min(s)));
            }
        }
        out.map(|(x, _)| x)
    }

    /// Take in the time of an LU solve of this mesh's C(s) (`GafEngine` times its own).
    pub fn note_lu(&self, seconds: f64) {
        self.lock_costs().note_lu(seconds);
    }

    /// The costs measured so far.
    pub fn costs(&self) -> Costs {
        *self.lock_costs()
    }

    fn lock_costs(&self) -> std::sync::MutexGuard<'_, Costs> {
        self.costs.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn lock_record(&self) -> std::sync::MutexGuard<'_, Record> {
        self.record.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The preconditioner of `aic`, built on first use (None if C_0 has no single-precision
    /// LU).
    pub fn preconditioner(&self, aic: &SteadyAic) -> Option<&SteadyPreconditioner> {
        self.precond
            .get_or_init(|| SteadyPreconditioner::new(aic))
            .as_ref()
    }

    /// Use the iterative solve where it pays (default) or never.
    pub fn enable(&self, on: bool) {
        self.disabled
            .store(!on, std::sync::atomic::Ordering::Relaxed);
    }

    pub fn record(&self) -> Record {
        *self.lock_record()
    }
}

/// Solves with the preconditioner before its explicit inverse is formed (`SteadyPreconditioner`):
/// the inverse costs about two LUs and saves 10-20 ms per iteration at N = 4000 (0.3-0.45 s
/// per point), so it is formed at the third point, once the mesh has shown it is solved
/// repeatedly.
pub const INVERSE_AFTER: usize = 2;

/// C_0 in single precision for M^-1 (its LU, and from the third solve on its explicit
/// inverse), and the x of the receivers and sources.
pub struct SteadyPreconditioner {
    n: usize,
    /// LU of C_0^T (C_0 row-major read column-major), solved transposed
    lu: PackedLu<f32>,
    /// C_0^-1, column-major n x n, once formed (`form_inverse`): M^-1 is then one matrix
    /// product per iteration. For 2 m = 4 real right-hand sides at N = 4000: 8 ms, against
    /// 23 ms for the two triangular solves with the LU (faer packs the factors on every
    /// call); 17 against 33 ms for 20.
    inv: std::sync::OnceLock<Vec<f32>>,
    /// GMRES solves run with this preconditioner
    solves: std::sync::atomic::AtomicUsize,
    /// Seconds its LU took (`Costs::c0_lu`).
    lu_seconds: f64,
    /// x_i - x_c of the receivers' control points
    x_ctrl: Vec<f64>,
    /// x_j - x_c of the sources' load points
    x_load: Vec<f64>,
}

impl SteadyPreconditioner {
    /// The LU of the steady influence (image groups summed), None when it is singular or
    /// beyond single precision's range. Single precision is enough for a preconditioner: its
    /// error only costs iterations (flexible GMRES keeps the preconditioned vectors, so the
    /// answer does not depend on the preconditioner being exactly linear); the answer's
    /// accuracy comes from C(s) itself.
    pub fn new(aic: &SteadyAic) -> Option<SteadyPreconditioner> {
        let n = aic.n;
        let rows = aic.steady_rows();
        if n == 0 || !rows.iter().all(|c| (*c as f32).is_finite()) {
            return None;
        }
        let low: Vec<f32> = rows.par_iter().map(|&c| c as f32).collect();
        drop(rows);
        let t = std::time::Instant::now();
        let lu = linalg_pool().install(|| PackedLu::factor_buffer(low, n));
        let lu_seconds = t.elapsed().as_secs_f64();
        // a singular C_0 shows as a non-finite solve
        let mut probe = Mat::<f32>::from_fn(n, 1, |i, _| 1.0 + i as f32 / n as f32);
        linalg_pool().install(|| lu.solve_in_place(true, probe.as_mut()));
        if !probe.col(0).iter().all(|v| v.is_finite()) {
            return None;
        }
        let xs: Vec<f64> = aic.ctrl.iter().map(|p| p[0]).collect();
        let xl: Vec<f64> = aic.groups[0].load.iter().map(|p| p[0]).collect();
        let xc = (xs.iter().sum::<f64>() + xl.iter().sum::<f64>()) / (2 * n) as f64;
        Some(SteadyPreconditioner {
            n,
            lu,
            inv: std::sync::OnceLock::new(),
            solves: std::sync::atomic::AtomicUsize::new(0),
            lu_seconds,
            x_ctrl: xs.iter().map(|x| x - xc).collect(),
            x_load: xl.iter().map(|x| x - xc).collect(),
        })
    }

    /// Form C_0^-1 from the LU (once; `gmres_rows` does it at its INVERSE_AFTER + 1-th solve).
    /// The row-major C_0 read column-major is C_0^T, so the LU's inverse is C_0^-T and its
    /// transpose C_0^-1. Whether it is finite was settled by the LU's probe in `new` (a
    /// non-finite inverse would only cost the fallback to the LU: GMRES's explicit residual
    /// check).
    pub fn form_inverse(&self) {
        self.inv
            .get_or_init(|| linalg_pool().install(|| transpose(&self.lu.inverse())));
    }

    /// Whether the explicit inverse is in use.
    pub fn has_inverse(&self) -> bool {
        self.inv.get().is_some()
    }

    /// The diagonal phase factors 1 / D_r and 1 / D_s at s_bar (all 1 when PHASE_MAX is
    /// exceeded).
    fn phases(&self, sbar: C64) -> (Vec<C64>, Vec<C64>) {
        let reach = self
            .x_ctrl
            .iter()
            .chain(&self.x_load)
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let s = if sbar.re.abs() * reach > PHASE_MAX {
            C64::new(0.0, 0.0)
        } else {
            sbar
        };
        (
            self.x_ctrl.iter().map(|&x| (s * x).exp()).collect(),
            self.x_load.iter().map(|&x| (-s * x).exp()).collect(),
        )
    }

    /// M^-1 v = D_s^-1 C_0^-1 D_r^-1 v for each column v: the real and imaginary parts of
    /// all columns as 2 m real columns of one product with C_0^-1 (or of one triangular solve
    /// with its LU before the inverse is formed).
    fn apply(&self, phases: &(Vec<C64>, Vec<C64>), v: &[Vec<C64>]) -> Vec<Vec<C64>> {
        let (n, m) = (self.n, v.len());
        let mut b = Mat::<f32>::from_fn(n, 2 * m, |i, k| {
            let z = v[k / 2][i] * phases.0[i];
            if k % 2 == 0 {
                z.re as f32
            } else {
                z.im as f32
            }
        });
        let x = match self.inv.get() {
            Some(inv) => {
                let mut x = Mat::<f32>::zeros(n, 2 * m);
                linalg_pool().install(|| {
                    faer::linalg::matmul::matmul(
                        x.as_mut(),
                        faer::Accum::Replace,
                        faer::MatRef::from_column_major_slice(inv, n, n),
                        b.as_ref(),
                        1.0,
                        faer::get_global_parallelism(),
                    )
                });
                x
            }
            None => {
                linalg_pool().install(|| self.lu.solve_in_place(true, b.as_mut()));
                b
            }
        };
        (0..m)
            .map(|j| {
                (0..n)
                    .map(|i| C64::new(x[(i, 2 * j)] as f64, x[(i, 2 * j + 1)] as f64) * phases.1[i])
                    .collect()
            })
            .collect()
    }
}

/// y_j = A x_j for every column, A complex row-major n x n. A complex product is two real
/// dot products of the row's (re, im) sequence with the column's values duplicated,
/// ((xr, xr), (xi, xi)): sum a_k x_k = (sum ar xr - ai xi, sum ai xr + ar xi), from the even
/// and odd lanes (`block_product`).
pub fn rows_times(a: &[C64], n: usize, x: &[Vec<C64>]) -> Vec<Vec<C64>> {
    rows_times_with(Kernel::detect(), a, n, x)
}

/// `rows_times` with the given build of the inner sums (tests compare the three).
fn rows_times_with(kernel: Kernel, a: &[C64], n: usize, x: &[Vec<C64>]) -> Vec<Vec<C64>> {
    let dup = |f: fn(&C64) -> f64| -> Vec<Vec<f64>> {
        x.iter()
            .map(|c| c.iter().flat_map(|z| [f(z), f(z)]).collect())
            .collect()
    };
    let (xr, xi) = (dup(|z| z.re), dup(|z| z.im));
    let flat: &[f64] = bytemuck::cast_slice(a);
    block_product(kernel, flat, 2 * n, &xr, &xi, |p, q| {
        let even = |v: &[f64; LANES]| v.iter().step_by(2).sum::<f64>();
        let odd = |v: &[f64; LANES]| v.iter().skip(1).step_by(2).sum::<f64>();
        // p lanes: (ar xr, ai xr), q lanes: (ar xi, ai xi)
        C64::new(even(p) - odd(q), odd(p) + even(q))
    })
}

/// Accumulator width of `block_product`: a multiple of every SIMD width used. A lane holds
/// sums over entries t of its own parity (`finish` tells real from imaginary parts by it).
const LANES: usize = 8;
/// Rows per parallel task and row entries per tile: a tile of ROWS rows and the columns'
/// matching pieces (2 x 8 KB each) stay in cache while every column uses them, so each row
/// comes from memory once.
const ROWS: usize = 16;
const TILE: usize = 1024;

/// Which build of the inner sums (`dots`) runs.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kernel {
    /// AVX-512F: GROUP rows x PAIR columns per pass, 8-wide
    Avx512,
    /// AVX2 + FMA: GROUP rows x 1 column per pass, 4-wide
    Avx2,
    /// the baseline target's plain body
    Plain,
}

impl Kernel {
    fn detect() -> Kernel {
        if crate::simd::avx512() {
            Kernel::Avx512
        } else if crate::simd::avx2_fma() {
            Kernel::Avx2
        } else {
            Kernel::Plain
        }
    }
}

/// For every row i of the row-major matrix `a` (rows of length `len`) and every column j:
/// the lane-wise sums p = sum_t a_it u_jt and q = sum_t a_it v_jt (`LANES`), combined into y_ij
/// by `finish`; returned as columns. Parallel over rows, tiled for the cache; the inner sums
/// take GROUP rows and PAIR columns at a time (`dots`).
fn block_product(
    kernel: Kernel,
    a: &[f64],
    len: usize,
    u: &[Vec<f64>],
    v: &[Vec<f64>],
    finish: impl Fn(&[f64; LANES], &[f64; LANES]) -> C64 + Sync,
) -> Vec<Vec<C64>> {
    let m = u.len();
    let nrows = a.len().checked_div(len).unwrap_or(0);
    let mut y = vec![C64::new(0.0, 0.0); nrows * m];
    if m == 0 || nrows == 0 {
        return vec![vec![]; m];
    }
    y.par_chunks_mut(ROWS * m).enumerate().for_each(|(ci, yc)| {
        let r0 = ci * ROWS;
        let nr = yc.len() / m;
        let mut acc = vec![[0.0f64; LANES]; 2 * nr * m];
        for t0 in (0..len).step_by(TILE) {
            let t1 = (t0 + TILE).min(len);
            // GROUP rows at a time: each column piece loaded once for all of them
            for g0 in (0..nr).step_by(GROUP) {
                let rows: [&[f64]; GROUP] = std::array::from_fn(|r| {
                    let i = (r0 + (g0 + r).min(nr - 1)) * len;
                    &a[i + t0..i + t1]
                });
                // PAIR columns at a time: each row piece loaded once for both (an odd last
                // column alone)
                let mut add = |j0: usize, sums: &[Sums]| {
                    for (c, per) in sums.iter().enumerate() {
                        for (r, (p, q)) in per.iter().enumerate().take(nr - g0) {
                            let k = 2 * ((g0 + r) * m + j0 + c);
                            acc[k].iter_mut().zip(p).for_each(|(a, b)| *a += b);
                            acc[k + 1].iter_mut().zip(q).for_each(|(a, b)| *a += b);
                        }
                    }
                };
                for j0 in (0..m).step_by(PAIR) {
                    if m - j0 >= PAIR {
                        let uc: [&[f64]; PAIR] = std::array::from_fn(|c| &u[j0 + c][t0..t1]);
                        let vc: [&[f64]; PAIR] = std::array::from_fn(|c| &v[j0 + c][t0..t1]);
                        add(j0, &dots(kernel, &rows, &uc, &vc));
                    } else {
                        let (uc, vc) = ([&u[j0][t0..t1]], [&v[j0][t0..t1]]);
                        add(j0, &dots(kernel, &rows, &uc, &vc));
                    }
                }
            }
        }
        for (k, out) in yc.iter_mut().enumerate() {
            *out = finish(&acc[2 * k], &acc[2 * k + 1]);
        }
    });
    (0..m)
        .map(|j| (0..nrows).map(|i| y[i * m + j]).collect())
        .collect()
}

/// Rows and columns handled together by `dots`.
const GROUP: usize = 4;
const PAIR: usize = 2;

/// Lane sums of one column: per row of the group, (p, q).
type Sums = [([f64; LANES], [f64; LANES]); GROUP];

/// Per column c of the P (PAIR or 1) and row r of the group: p = sum_t a_rt u_ct and q = sum_t
/// a_rt v_ct lane-wise (one tile of `block_product`; all slices of one length).
#[inline]
fn dots<const P: usize>(
    kernel: Kernel,
    a: &[&[f64]; GROUP],
    u: &[&[f64]; P],
    v: &[&[f64]; P],
) -> [Sums; P] {
    assert!(a.iter().chain(u).chain(v).all(|x| x.len() == u[0].len()));
    match kernel {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Kernel::detect` chose it, so the processor has AVX-512F; lengths asserted
        Kernel::Avx512 if crate::simd::avx512() => unsafe { dots_avx512(a, u, v) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, AVX2 and FMA
        Kernel::Avx2 if crate::simd::avx2_fma() => {
            std::array::from_fn(|c| unsafe { dots_avx2(a, u[c], v[c]) })
        }
        _ => std::array::from_fn(|c| dots_plain(a, u[c], v[c])),
    }
}

/// `dots` with AVX-512F intrinsics: the 2 P GROUP accumulators (16 of the 32 registers for a
/// pair) are named vectors, so every row load feeds 2 P multiply-adds and every column load
/// GROUP. (A generic body over `[f64; LANES]` arrays, returned through memory, kept its
/// accumulators there: a store after every multiply-add, half the speed.) The last len %
/// LANES entries go into lanes 0.. (tiles start at multiples of LANES).
///
/// # Safety
/// The processor has AVX-512F, and every slice has the length of `u[0]`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn dots_avx512<const P: usize>(
    a: &[&[f64]; GROUP],
    u: &[&[f64]; P],
    v: &[&[f64]; P],
) -> [Sums; P] {
    use std::arch::x86_64::*;
    let len = u[0].len();
    let full = len - len % LANES;
    // per row and column: the u and v accumulators
    let mut acc_u = [[_mm512_setzero_pd(); P]; GROUP];
    let mut acc_v = [[_mm512_setzero_pd(); P]; GROUP];
    for o in (0..full).step_by(LANES) {
        // SAFETY: o + LANES <= len for every slice (the caller's contract)
        unsafe {
            let cu: [__m512d; P] = std::array::from_fn(|c| _mm512_loadu_pd(u[c].as_ptr().add(o)));
            let cv: [__m512d; P] = std::array::from_fn(|c| _mm512_loadu_pd(v[c].as_ptr().add(o)));
            for (r, row) in a.iter().enumerate() {
                let at = _mm512_loadu_pd(row.as_ptr().add(o));
                for c in 0..P {
                    acc_u[r][c] = _mm512_fmadd_pd(at, cu[c], acc_u[r][c]);
                    acc_v[r][c] = _mm512_fmadd_pd(at, cv[c], acc_v[r][c]);
                }
            }
        }
    }
    // stored by constant-bound loops (unrolled, so the accumulators stay in registers above)
    let mut out = [[([0.0; LANES], [0.0; LANES]); GROUP]; P];
    for r in 0..GROUP {
        for c in 0..P {
            // SAFETY: each target holds LANES f64
            unsafe {
                _mm512_storeu_pd(out[c][r].0.as_mut_ptr(), acc_u[r][c]);
                _mm512_storeu_pd(out[c][r].1.as_mut_ptr(), acc_v[r][c]);
            }
        }
    }
    for (c, sums) in out.iter_mut().enumerate() {
        for (r, s) in sums.iter_mut().enumerate() {
            tail(s, a[r], u[c], v[c], full);
        }
    }
    out
}

/// `dots` for one column with AVX2 and FMA intrinsics, 4-wide (lanes 4.. stay 0): 2 GROUP
/// accumulators and the column's two vectors fit AVX2's 16 registers.
///
/// # Safety
/// The processor has AVX2 and FMA, and every slice has the length of `u`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dots_avx2(a: &[&[f64]; GROUP], u: &[f64], v: &[f64]) -> Sums {
    use std::arch::x86_64::*;
    const W: usize = 4;
    let len = u.len();
    let full = len - len % W;
    let mut acc = [[_mm256_setzero_pd(); 2]; GROUP];
    for o in (0..full).step_by(W) {
        // SAFETY: o + W <= len for every slice (the caller's contract)
        unsafe {
            let (ut, vt) = (
                _mm256_loadu_pd(u.as_ptr().add(o)),
                _mm256_loadu_pd(v.as_ptr().add(o)),
            );
            for (r, row) in a.iter().enumerate() {
                let at = _mm256_loadu_pd(row.as_ptr().add(o));
                acc[r][0] = _mm256_fmadd_pd(at, ut, acc[r][0]);
                acc[r][1] = _mm256_fmadd_pd(at, vt, acc[r][1]);
            }
        }
    }
    let mut out = [([0.0; LANES], [0.0; LANES]); GROUP];
    for r in 0..GROUP {
        // SAFETY: each target holds LANES >= W f64
        unsafe {
            _mm256_storeu_pd(out[r].0.as_mut_ptr(), acc[r][0]);
            _mm256_storeu_pd(out[r].1.as_mut_ptr(), acc[r][1]);
        }
    }
    for (r, s) in out.iter_mut().enumerate() {
        tail(s, a[r], u, v, full);
    }
    out
}

/// `dots` for one column in plain code (the baseline target).
fn dots_plain(a: &[&[f64]; GROUP], u: &[f64], v: &[f64]) -> Sums {
    let len = u.len();
    let full = len - len % LANES;
    std::array::from_fn(|r| {
        let mut s = ([0.0; LANES], [0.0; LANES]);
        for (t, ((x, y), z)) in a[r][..full].iter().zip(u).zip(v).enumerate() {
            s.0[t % LANES] += x * y;
            s.1[t % LANES] += x * z;
        }
        tail(&mut s, a[r], u, v, full);
        s
    })
}

/// Entries t >= full of one row and column into lanes t - full (full is even).
#[inline(always)]
fn tail(s: &mut ([f64; LANES], [f64; LANES]), row: &[f64], u: &[f64], v: &[f64], full: usize) {
    for t in full..u.len() {
        s.0[t - full] += row[t] * u[t];
        s.1[t - full] += row[t] * v[t];
    }
}

fn norm(v: &[C64]) -> f64 {
    v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// <u, v> = sum conj(u) v
fn inner(u: &[C64], v: &[C64]) -> C64 {
    u.iter().zip(v).map(|(a, b)| a.conj() * b).sum()
}

/// One column's flexible Arnoldi process (FGMRES, Saad 1993): orthonormal basis v_k, the
/// preconditioned vectors z_k = M^-1 v_k the answer is combined from, Hessenberg columns
/// rotated to upper triangular form by Givens rotations (c real, s complex), and the rotated
/// right-hand side g (|g[k]| is the residual norm after k steps).
struct Arnoldi {
    basis: Vec<Vec<C64>>,
    z: Vec<Vec<C64>>,
    r: Vec<Vec<C64>>,
    rot: Vec<(f64, C64)>,
    g: Vec<C64>,
    beta: f64,
    done: bool,
}

impl Arnoldi {
    fn new(w: Vec<C64>) -> Arnoldi {
        let beta = norm(&w);
        let done = beta == 0.0;
        let v = if done {
            w
        } else {
            w.iter().map(|z| z / beta).collect()
        };
        Arnoldi {
            basis: vec![v],
            z: vec![],
            r: vec![],
            rot: vec![],
            g: vec![C64::new(beta, 0.0)],
            beta,
            done,
        }
    }

    fn residual(&self) -> f64 {
        self.g.last().map_or(0.0, |g| g.norm())
    }

    /// Take z_k = M^-1 v_k and A z_k (`av`): modified Gram-Schmidt against the basis, the new
    /// Hessenberg column through the previous rotations and a new one (Saad, Iterative
    /// Methods, Alg. 9.5).
    fn step(&mut self, z: Vec<C64>, mut av: Vec<C64>, tol: f64) {
        self.z.push(z);
        let k = self.basis.len() - 1;
        let mut h = Vec::with_capacity(k + 2);
        for v in &self.basis {
            let hij = inner(v, &av);
            av.iter_mut().zip(v).for_each(|(a, b)| *a -= hij * b);
            h.push(hij);
        }
        let hn = norm(&av);
        h.push(C64::new(hn, 0.0));
        for (i, &(c, s)) in self.rot.iter().enumerate() {
            let t = c * h[i] + s * h[i + 1];
            h[i + 1] = -s.conj() * h[i] + c * h[i + 1];
            h[i] = t;
        }
        // rotation zeroing h[k + 1]: c = |a| / r, s = (a / |a|) conj(b) / r
        let (a, b) = (h[k], h[k + 1]);
        let r = (a.norm_sqr() + b.norm_sqr()).sqrt();
        let (c, s, phase) = if a.norm() == 0.0 {
            (0.0, C64::new(1.0, 0.0), C64::new(1.0, 0.0))
        } else {
            let ph = a / a.norm();
            (a.norm() / r, ph * b.conj() / r, ph)
        };
        h[k] = phase * r;
        h.truncate(k + 1);
        self.rot.push((c, s));
        let gk = self.g[k];
        self.g[k] = c * gk;
        self.g.push(-s.conj() * gk);
        self.r.push(h);
        // an exact breakdown (hn = 0) means the Krylov space holds the solution
        self.done = self.residual() <= tol * self.beta || hn == 0.0;
        if !self.done {
            self.basis.push(av.iter().map(|z| z / hn).collect());
        }
    }

    /// y = R^-1 g over the steps taken, then x = Z y.
    fn combination(&self) -> Vec<C64> {
        let k = self.r.len();
        let mut y = vec![C64::new(0.0, 0.0); k];
        for i in (0..k).rev() {
            let mut t = self.g[i];
            for (j, yj) in y.iter().enumerate().skip(i + 1) {
                t -= self.r[j][i] * yj;
            }
            y[i] = t / self.r[i][i];
        }
        let n = self.basis[0].len();
        let mut out = vec![C64::new(0.0, 0.0); n];
        for (v, yj) in self.z.iter().zip(&y) {
            out.iter_mut().zip(v).for_each(|(o, a)| *o += yj * a);
        }
        out
    }
}

/// Solve C X = W, C row-major (`SteadyAic::unsteady_rows` at `sbar`), by GMRES preconditioned
/// with `pre` (module doc): the answer and its iteration count, or None when some column
/// needs more than `max_iter` iterations or the final residual misses GMRES_TOL; and where the
/// solve's time went (`Timing`, for `Costs`).
pub fn gmres_rows(
    rows: &[C64],
    n: usize,
    w: &Mat<C64>,
    pre: &SteadyPreconditioner,
    sbar: C64,
    max_iter: usize,
) -> (Option<(Mat<C64>, usize)>, Timing) {
    let start = std::time::Instant::now();
    let mut timing = Timing::default();
    if pre.n != n || w.nrows() != n || rows.len() != n * n {
        return (None, timing);
    }
    let since = |t: std::time::Instant| t.elapsed().as_secs_f64();
    let phases = pre.phases(sbar);
    let solves = pre
        .solves
        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    if solves >= INVERSE_AFTER && !pre.has_inverse() {
        let t = std::time::Instant::now();
        pre.form_inverse();
        timing.inverse = since(t);
    }
    timing.with_inverse = pre.has_inverse();
    let cols: Vec<Vec<C64>> = (0..w.ncols())
        .map(|j| w.col(j).iter().copied().collect())
        .collect();
    let mut arn: Vec<Arnoldi> = cols.iter().cloned().map(Arnoldi::new).collect();
    while arn.iter().any(|a| !a.done) {
        if timing.iterations == max_iter {
            timing.seconds = since(start);
            return (None, timing);
        }
        timing.iterations += 1;
        let active: Vec<usize> = (0..arn.len()).filter(|&j| !arn[j].done).collect();
        let v: Vec<Vec<C64>> = active
            .iter()
            .map(|&j| arn[j].basis.last().unwrap().clone())
            .collect();
        let z = pre.apply(&phases, &v);
        let az = rows_times(rows, n, &z);
        let mut picked: Vec<&mut Arnoldi> = arn.iter_mut().filter(|a| !a.done).collect();
        picked
            .par_iter_mut()
            .zip(z.into_par_iter().zip(az.into_par_iter()))
            .for_each(|(a, (zj, col))| a.step(zj, col, GMRES_TOL));
    }
    // X = Z y, and the explicit residual check
    let x: Vec<Vec<C64>> = arn.iter().map(|a| a.combination()).collect();
    let cx = rows_times(rows, n, &x);
    let ok = cols.iter().zip(&cx).all(|(wj, cj)| {
        let r: f64 = wj
            .iter()
            .zip(cj)
            .map(|(a, b)| (a - b).norm_sqr())
            .sum::<f64>()
            .sqrt();
        r.is_finite() && r <= 10.0 * GMRES_TOL * norm(wj)
    });
    let its = timing.iterations;
    timing.seconds = since(start);
    (
        ok.then(|| (Mat::from_fn(n, x.len(), |i, j| x[j][i]), its)),
        timing,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaf::GafEngine;
    use crate::geometry::Case;
    use crate::influence::solve::tests::rel;
    use crate::influence::{solve_complex_rows, Factor};

    /// A 1980-panel wing with one mode: large enough for GMRES (`iteration_budget`).
    const WING_1980: &str = r#"{"name": "wing-1980", "flow": {"mach": 0.5, "ref_length": 0.5},
        "surfaces": [{"name": "wing", "kind": "wing", "segments": [{"root_le": [0, -2, 0],
          "root_chord": 1, "tip_le": [0, 2, 0], "tip_chord": 1, "nchord": 30,
          "nspan": 66}]}],
        "modes": [{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}]}"#;

    fn engine_from(text: &str, name: &str) -> GafEngine {
        GafEngine::from_case(&Case::from_json(text, name).unwrap()).unwrap()
    }

    fn engine(file: &str, mach: Option<f64>) -> GafEngine {
        let path = format!("{}/modes/{file}", env!("CARGO_MANIFEST_DIR"));
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        if let Some(m) = mach {
            v["flow"]["mach"] = m.into();
        }
        engine_from(&v.to_string(), file)
    }

    /// The tiled, vectorized block product against the plain sum, by each build of the inner
    /// sums this processor can run (AVX-512, AVX2, plain), on sizes that are not multiples of
    /// the lanes, the tile, the row groups or the column pairs (n = 603: rows of 1206 reals,
    /// two tiles, the second with a tail of 6; 1, 2 and 3 columns).
    #[test]
    fn rows_times_matches_plain_product() {
        let mut seed = 1u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut kernels = vec![Kernel::Plain];
        if crate::simd::avx2_fma() {
            kernels.push(Kernel::Avx2);
        }
        if crate::simd::avx512() {
            kernels.push(Kernel::Avx512);
        }
        for (n, m) in [(37, 3), (603, 3), (603, 2), (20, 1)] {
            let a: Vec<C64> = (0..n * n).map(|_| C64::new(next(), next())).collect();
            let x: Vec<Vec<C64>> = (0..m)
                .map(|_| (0..n).map(|_| C64::new(next(), next())).collect())
                .collect();
            for &kernel in &kernels {
                let y = rows_times_with(kernel, &a, n, &x);
                for j in 0..m {
                    for i in 0..n {
                        let want: C64 = (0..n).map(|k| a[i * n + k] * x[j][k]).sum();
                        let d = (y[j][i] - want).norm();
                        assert!(d < 1e-12, "{kernel:?} n {n} row {i} column {j}: {d:.1e}");
                    }
                }
            }
        }
    }

    /// GMRES gives the LU's answer (to 1e-10 relative; GMRES_TOL is on the residual) on meshes
    /// with image groups (ground effect), a pylon, a duct with vane, the Table 1 wing and a
    /// supersonic wing, in both half planes, within 40 iterations.
    #[test]
    fn gmres_matches_lu() {
        let cases = [
            ("rect_ar4_ground0.5.json", None, C64::new(-0.2, 0.8)),
            ("swept_wing_pylon.json", None, C64::new(0.3, 0.3)),
            ("duct_vane.json", None, C64::new(-0.1, 0.5)),
            ("ueda_ar3.json", None, C64::new(0.1, 1.0)),
            ("rect_ar4_m08.json", Some(1.5), C64::new(-0.4, 0.6)),
        ];
        for (file, mach, p) in cases {
            let eng = engine(file, mach);
            let n = eng.aic.n;
            let sb = p / eng.b();
            let rows = eng.aic.unsteady_rows(sb, Factor::Direct).unwrap();
            let w = eng.normalwash(sb);
            let pre = SteadyPreconditioner::new(&eng.aic).unwrap();
            let (x, its) = gmres_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER)
                .0
                .unwrap();
            let lu = solve_complex_rows(&rows, n, &w).unwrap();
            let d = rel(&x, &lu);
            assert!(d < 1e-10 && its <= 40, "{file}: {its} iterations, {d:.2e}");
        }
    }

    /// A zero right-hand side gives zero (its column takes no step); too few iterations give
    /// None (the caller's fallback), as does a preconditioner of another size.
    #[test]
    fn gmres_columns_and_giving_up() {
        let eng = engine("rect_ar4.json", None);
        let n = eng.aic.n;
        let sb = C64::new(0.0, 0.8) / eng.b();
        let rows = eng.aic.unsteady_rows(sb, Factor::Direct).unwrap();
        let mut w = eng.normalwash(sb);
        w.col_mut(1).fill(C64::new(0.0, 0.0));
        let pre = SteadyPreconditioner::new(&eng.aic).unwrap();
        let (x, _) = gmres_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER)
            .0
            .unwrap();
        assert!(x.col(1).iter().all(|z| *z == C64::new(0.0, 0.0)));
        assert!(rel(&x, &solve_complex_rows(&rows, n, &w).unwrap()) < 1e-10);
        assert!(gmres_rows(&rows, n, &w, &pre, sb, 2).0.is_none());
        let other = SteadyPreconditioner::new(&engine("swept_wing.json", None).aic).unwrap();
        assert!(gmres_rows(&rows, n, &w, &other, sb, GMRES_MAX_ITER)
            .0
            .is_none());
    }

    /// The preconditioner forms C_0^-1 at its third solve (INVERSE_AFTER = 2), and the
    /// product with it preconditions as the triangular solves did: same iterations (to one),
    /// same answer (the LU's to 1e-10).
    #[test]
    fn inverse_is_formed_at_the_third_solve() {
        let eng = engine("swept_wing_pylon.json", None);
        let n = eng.aic.n;
        let sb = C64::new(-0.1, 0.7) / eng.b();
        let rows = eng.aic.unsteady_rows(sb, Factor::Direct).unwrap();
        let w = eng.normalwash(sb);
        let lu = solve_complex_rows(&rows, n, &w).unwrap();
        let pre = SteadyPreconditioner::new(&eng.aic).unwrap();
        let mut its = vec![];
        for k in 0..=INVERSE_AFTER {
            assert_eq!(pre.has_inverse(), k > INVERSE_AFTER, "solve {k}");
            let (x, i) = gmres_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER)
                .0
                .unwrap();
            assert!(rel(&x, &lu) < 1e-10, "solve {k}: {:.1e}", rel(&x, &lu));
            its.push(i);
        }
        assert!(pre.has_inverse());
        assert!(its[INVERSE_AFTER].abs_diff(its[0]) <= 1, "{its:?}");
    }

    /// The extrapolation of iteration counts along |s_bar| (bench wing, |p| = 0.42 and 0.82
    /// solved in 14 and 23: |p| = 2 expects about 50, beyond the budget of 38 for 5 modes).
    #[test]
    fn iteration_counts_extrapolate() {
        let (lo, hi) = ((0.84, 14), (1.64, 23));
        let e = expected_iterations(lo, hi, 4.0).unwrap();
        assert!(
            (e - 49.55).abs() < 0.01 && e > iteration_budget(4000, 5) as f64,
            "{e}"
        );
        assert!(expected_iterations(lo, hi, 1.0).is_none());
        assert!(expected_iterations(lo, hi, 6.0).is_none());
        // one point: through the origin
        let e = expected_iterations(hi, hi, 2.0).unwrap();
        assert!((e - 23.0 * 2.0 / 1.64).abs() < 1e-9);
    }

    /// The measured budget: LU time (measured, else LU_PER_C0_LU times C_0's) over the
    /// iteration's, for the same number of right-hand sides only; GMRES where it covers the
    /// iterations expected (GMRES_MIN_BUDGET when unknown); with the LU's time estimated and
    /// the budget under twice them, the LU once to time it; without measurements a trial where
    /// the prior reaches GMRES_TRY_BUDGET and the expected iterations fit its cap; the fastest
    /// time kept, non-finite times and solves of under TIMED_MIN_ITERATIONS ignored.
    #[test]
    fn measured_costs_choose_the_solver() {
        use Choice::{Gmres, Lu};
        let none = Costs::default();
        assert_eq!(none.choose(250, 2, None), Lu(Why::Small));
        assert!(iteration_budget(4000, 10) >= GMRES_TRY_BUDGET);
        assert_eq!(none.choose(4000, 10, None), Gmres(GMRES_MIN_BUDGET));
        assert_eq!(none.choose(4000, 10, Some(30.0)), Lu(Why::Beyond));
        assert_eq!(none.choose(4000, 1, None), Gmres(GMRES_MAX_ITER));
        let mut c = Costs {
            c0_lu: Some(0.5),
            ..Costs::default()
        };
        let timed = |iterations, seconds| Timing {
            iterations,
            seconds,
            with_inverse: true,
            ..Timing::default()
        };
        c.note_gmres(10, &timed(20, 1.25));
        assert_eq!(c.iteration, Some((10, 0.0625)));
        assert_eq!(c.lu_seconds(), Some(2.0));
        assert_eq!(c.budget(10), Some(32));
        assert_eq!(c.choose(4000, 10, None), Lu(Why::TimeLu), "32 < 2 x 25");
        assert_eq!(c.choose(4000, 10, Some(15.0)), Gmres(32), "32 >= 2 x 15");
        assert_eq!(c.budget(2), None, "another m: the prior decides");
        assert_eq!(c.choose(4000, 2, None), Gmres(GMRES_MAX_ITER));
        c.note_lu(f64::NAN);
        c.note_lu(1.5);
        c.note_lu(3.0);
        assert_eq!(c.lu, Some(1.5));
        assert_eq!(c.budget(10), Some(24));
        assert!(!c.needs_lu_timing(10, 25.0));
        assert_eq!(c.choose(4000, 10, None), Lu(Why::Slower));
        assert_eq!(c.choose(4000, 10, Some(24.5)), Lu(Why::Slower));
        assert_eq!(c.choose(4000, 10, Some(15.0)), Gmres(24));
        let fast = Costs { lu: Some(2.5), ..c };
        assert_eq!(fast.budget(10), Some(40));
        assert_eq!(fast.choose(4000, 10, None), Gmres(40));
        let estimated = Costs {
            c0_lu: Some(1.0),
            lu: None,
            ..c
        };
        assert_eq!(estimated.budget(10), Some(GMRES_MAX_ITER));
        assert!(!estimated.needs_lu_timing(10, 25.0));
        assert_eq!(estimated.choose(4000, 10, None), Gmres(GMRES_MAX_ITER));
        // a solve of few iterations (p = 0) does not count, nor a slower one
        let before = c;
        c.note_gmres(10, &timed(TIMED_MIN_ITERATIONS - 1, 0.01));
        c.note_gmres(10, &timed(10, 5.0));
        assert_eq!(c, before);
    }

    /// Expected iterations from a mesh's record: the smallest |s_bar|'s count below it,
    /// linear between the smallest and the largest, extrapolated beyond (`expected_iterations`).
    #[test]
    fn expected_iterations_from_the_record() {
        let range = Some(((0.2, 9), (1.0, 17)));
        assert_eq!(expected_at(None, 0.5), None);
        assert_eq!(expected_at(range, 0.1), Some(9.0));
        assert!((expected_at(range, 0.6).unwrap() - 13.0).abs() < 1e-12);
        assert_eq!(expected_at(range, 1.0), Some(17.0));
        assert!((expected_at(range, 1.5).unwrap() - 22.0).abs() < 1e-12);
        assert_eq!(expected_at(range, 3.5), None);
        assert_eq!(expected_at(Some(((1.0, 5), (1.0, 5))), 0.5), Some(5.0));
    }

    /// Seconds per iteration with the inverse in place: the inverse's forming left out; none
    /// for a solve by triangular solves or without iterations.
    #[test]
    fn iteration_seconds_with_the_inverse() {
        let t = Timing {
            iterations: 4,
            seconds: 3.0,
            inverse: 1.0,
            with_inverse: true,
        };
        assert_eq!(t.iteration_seconds(), Some(0.5));
        let before = Timing {
            with_inverse: false,
            inverse: 0.0,
            ..t
        };
        assert_eq!(before.iteration_seconds(), None);
        assert_eq!(Timing::default().iteration_seconds(), None);
    }

    /// On a mesh GMRES takes: its first solve records C_0's LU time, not the iteration's (the
    /// inverse is not formed yet); with the inverse in place the iteration's (one right-hand
    /// side); an LU timed at fewer iterations than the point took then sends it to the LU,
    /// counted as slower, and one timed at a few more keeps GMRES.
    #[test]
    fn engine_costs_choose_the_solver() {
        let eng = engine_from(WING_1980, "wing-1980");
        let it = Iterative::default();
        let p = C64::new(-0.1, 0.6);
        let sb = p / eng.b();
        let tab = eng.table_for(p, 1.0).unwrap();
        let rows = eng.aic.unsteady_rows(sb, Factor::Table(&tab)).unwrap();
        let w = eng.normalwash(sb);
        assert_eq!(it.costs(), Costs::default());
        assert!(it.solve(&eng.aic, sb, &rows, &w).is_some());
        let c = it.costs();
        assert!(c.c0_lu.is_some_and(|t| t > 0.0), "{c:?}");
        assert!(c.iteration.is_none(), "timed before the inverse: {c:?}");
        it.preconditioner(&eng.aic).unwrap().form_inverse();
        assert!(it.solve(&eng.aic, sb, &rows, &w).is_some());
        let c = it.costs();
        let (m, t) = c.iteration.expect("iteration timed");
        assert!(m == 1 && t > 0.0 && c.lu.is_none(), "{c:?}");
        // an LU as fast as 2 iterations, then as fast as 2 more than the point took
        let its = it.record().range.unwrap().1 .1;
        assert!(its >= TIMED_MIN_ITERATIONS, "{its}");
        it.note_lu(2.0 * t);
        assert!(it.solve(&eng.aic, sb, &rows, &w).is_none());
        let r = it.record();
        assert!(r.solves == 2 && r.slower == 1 && r.fallbacks == 0, "{r:?}");
        let more = Iterative::default();
        more.lock_costs().iteration = Some((1, t));
        more.lock_costs().lu = Some((its as f64 + 2.0) * t);
        more.lock_record().range = it.record().range;
        assert!(more.solve(&eng.aic, sb, &rows, &w).is_some());
        assert_eq!(more.record().solves, 1);
    }

    /// The budget model: GMRES only for large N and few right-hand sides.
    #[test]
    fn budget_grows_with_n_and_falls_with_modes() {
        assert!(iteration_budget(250, 2) < GMRES_MIN_BUDGET);
        assert!(iteration_budget(1000, 2) >= GMRES_MIN_BUDGET);
        assert!(iteration_budget(1000, 5) < GMRES_MIN_BUDGET);
        assert!(iteration_budget(4000, 2) >= 45);
        assert!(iteration_budget(4000, 10) < GMRES_MIN_BUDGET);
        assert_eq!(iteration_budget(100_000, 1), GMRES_MAX_ITER);
    }

    /// Through the engine: a wing of 1980 panels and one mode is solved by GMRES (the budget
    /// allows it) and Q equals the LU's to 1e-10 of max |Q|, on a table point; with the
    /// iterative solve switched off the LU is used.
    #[test]
    fn engine_solves_large_systems_iteratively() {
        let eng = engine_from(WING_1980, "wing-1980");
        assert_eq!(eng.aic.n, 1980);
        assert!(iteration_budget(1980, 1) >= GMRES_MIN_BUDGET);
        let p = C64::new(-0.1, 0.6);
        let qi = eng.q_table(p, 1.0).unwrap();
        let r = eng.iterative_record();
        assert!(
            r.solves == 1 && r.fallbacks == 0 && r.iterations > 0,
            "{r:?}"
        );
        assert!(eng.solver_costs().lu.is_none());
        eng.set_iterative(false);
        let ql = eng.q_table(p, 1.0).unwrap();
        assert_eq!(eng.iterative_record().solves, 1);
        let c = eng.solver_costs();
        assert!(c.lu.is_some() && c.c0_lu.is_some(), "{c:?}");
        let d = (&qi - &ql).iter().map(|z| z.norm()).fold(0.0, f64::max);
        let s = ql.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(d < 1e-10 * s, "{:.2e}", d / s);
    }
}
