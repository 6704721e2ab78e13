//! Generalized aerodynamic forces Q(p) by the panel method (`GafEngine`: direct, per-ray table and
//! fan-of-rays paths) and the `QSource` trait other modules consume; gaf.json's types are in
//! [`file`].

pub mod file;
pub mod gust;

pub use file::{GafFile, GafPoint, NORMALIZATION};
pub use gust::GustField;

use nalgebra::{DMatrix, DVector};

use crate::error::{input, numerical, Result};
use crate::influence::krylov::Recycle;
use crate::C64;

/// Anything that gives Q(p) for a mode set: the panel method, a rational fit, a test function.
pub trait QSource: Sync {
    fn nmodes(&self) -> usize;
    /// Reference length b in p = s b / U.
    fn ref_length(&self) -> f64;
    fn q(&self, p: C64) -> Result<DMatrix<C64>>;
    /// A hint before many evaluations near the ray arg p = `arg` with |p| <= `pmax` (a root
    /// locus): a tabulating source builds its tables now, once and at the full size, with all
    /// threads. The default does nothing.
    fn prepare(&self, pmax: f64, arg: f64) -> Result<()> {
        let _ = (pmax, arg);
        Ok(())
    }
}

/// Q(p) of a case by the Cho & Williams panel method.
///
/// Normalwash (docs/method.md): w/U = dh/dx + s_bar h at the control points, s_bar = p / b;
/// C(s) P/U = w/U; dCp = 2 P/U; Q = H_load^T diag(A) dCp.
pub struct GafEngine {
    pub case: crate::geometry::Case,
    pub mesh: crate::geometry::Mesh,
    pub modes: crate::modes::PanelModes,
    pub aic: crate::influence::SteadyAic,
    /// Tables per ray: (phi, |s_bar| max covered, table).
    tables: std::sync::Mutex<Vec<(f64, f64, std::sync::Arc<crate::kernel::table::KbarTable>)>>,
    /// Rays whose table is being built (by another thread), as f64 bits of Phi.
    building: std::sync::Mutex<Vec<u64>>,
    /// Smallest |s_bar| a fan table is built for (set by `prepare`), as f64 bits.
    reserve: std::sync::atomic::AtomicU64,
    /// The solver state (`influence::krylov::Iterative`: the user's choice, GMRES's
    /// preconditioner and the record of what served the points).
    iterative: crate::influence::krylov::Iterative,
    /// C(s) buffers of earlier points, for the next ones (`unsteady_rows_in`; at most
    /// SPARE_BUFFERS kept).
    spare: std::sync::Mutex<Vec<Vec<C64>>>,
    /// Evaluate points beyond RESOLUTION_LIMIT (`--force-large-p`).
    pub allow_large_p: bool,
    /// Tables built so far and the seconds their builds took (`table_record`).
    built: std::sync::Mutex<(usize, f64)>,
    /// Wall seconds of the points' C(s) assemblies and of their solves (`point_record`).
    points_time: std::sync::Mutex<(f64, f64)>,
}

/// C(s) buffers `GafEngine` keeps between points: one per point solved at the same time
/// (parallel root-locus branches), up to two.
const SPARE_BUFFERS: usize = 2;

/// `GafEngine::resolution` above which `resolution_note` speaks under the one-point rule
/// (about 1 % error: the rule errs by 10-15 % of the figure, docs/theodorsen_strips.md).
pub const RESOLUTION_NOTE: f64 = 0.1;

/// The same under the refined rule: the largest figure its wide-strip check covers (strips one
/// semichord wide, 8 chordwise panels, |p| up to 0.54: within 2.0 % of Theodorsen on uniform
/// and 0.73 % on cosine chordwise spacing, docs/panel_quadrature.md). Beyond it the rule's
/// error is not measured.
pub const RESOLUTION_NOTE_REFINED: f64 = 0.55;

/// Uniformly spaced strips with fewer chordwise panels than this get `chordwise_note`: the
/// moment about mid-chord is then off by more than about 3 % (0.7 / n_c, docs/chordwise.md).
pub const CHORDWISE_NOTE_PANELS: usize = 24;

/// `GafEngine::resolution` beyond which a point is refused unless forced (`allow_large_p`):
/// Eq. 5's error estimate (10-15 % of the figure) is then several times Q itself, and the
/// kernel's cost grows with |p| without bound (|p| = 1e6 on a 2 x 0.5 chord wing does not end).
pub const RESOLUTION_LIMIT: f64 = 50.0;

/// Table node count, relative to M <= 0.83, from which `mach_note` speaks.
pub const MACH_COST_NOTE: f64 = 10.0;

/// Q(p) with, when a gust field is given, the gust column Q_g(p) (n x n, n).
pub type QPair = Result<QWithGust>;

/// Q(p) and, with a gust field, Q_g(p).
pub type QWithGust = (DMatrix<C64>, Option<DVector<C64>>);

/// The panel-method Q source of a case (the name other modules use).
pub type CaseQ = GafEngine;

impl GafEngine {
    /// Mesh, mode values and the steady influence matrices of a case.
    pub fn from_case(case: &crate::geometry::Case) -> Result<GafEngine> {
        let mesh = crate::geometry::Mesh::build(case)?;
        let modes = crate::modes::PanelModes::evaluate(case, &mesh)?;
        let rule = case.flow.unsteady_rule.unwrap_or_default();
        let aic = crate::influence::SteadyAic::assemble_with(&mesh, case.flow.mach, rule);
        Ok(GafEngine {
            case: case.clone(),
            mesh,
            modes,
            aic,
            tables: std::sync::Mutex::new(vec![]),
            building: std::sync::Mutex::new(vec![]),
            reserve: std::sync::atomic::AtomicU64::new(0),
            iterative: Default::default(),
            spare: std::sync::Mutex::new(vec![]),
            allow_large_p: false,
            built: std::sync::Mutex::new((0, 0.0)),
            points_time: std::sync::Mutex::new((0.0, 0.0)),
        })
    }

    pub fn b(&self) -> f64 {
        self.case.flow.ref_length
    }

    /// Paneling check for Q up to |p| = `pmax`: the largest |p| d / b over the panels, d the
    /// larger of a panel's chord and width, with the panel's index. The unsteady factor is held
    /// at its load-point value over each panel (Cho & Williams 1993, Eq. 5); measured on
    /// large-aspect-ratio wings against Theodorsen, the resulting error is first order in d and
    /// about 10-15 % of |p| d / b, and it comes from every panel within a few chords of a receiver, not only
    /// the receiver's own (docs/theodorsen_strips.md).
    pub fn resolution(&self, pmax: f64) -> (f64, usize) {
        let b = self.b();
        self.mesh
            .panels
            .iter()
            .enumerate()
            .map(|(k, pn)| (pmax.abs() * pn.chord.max(pn.width) / b, k))
            .fold(
                (0.0, 0),
                |a, v| if v.0 > a.0 * (1.0 + 1e-9) { v } else { a },
            )
    }

    /// A note for users when the Mach number is close enough to 1 that the Kbar tables get
    /// expensive, else None. The table spacing is h = min(0.05, 0.25 |1 - M| / M)
    /// (`kernel::table::default_spacing`: the upstream wave oscillates at the rate M / |1 - M|
    /// in sx) and the quadrature of B grows with |zeta-| ~ 1 / |1 - M|, so a table's cost grows
    /// faster than (0.05 / h)^2; the note speaks from MACH_COST_NOTE times the nodes of
    /// M <= 0.83 (about M >= 0.94 and M <= 1.07). Measured on a 96-panel wing, one 5-point ray:
    /// 8, 25 and 5 times the time at M = 0.8 for M = 0.95, 0.98 and 1.05.
    pub fn mach_note(&self) -> Option<String> {
        let mach = self.case.flow.mach;
        let h = crate::kernel::table::default_spacing(mach);
        let factor = (0.05 / h).powi(2);
        if factor < MACH_COST_NOTE {
            return None;
        }
        Some(format!(
            "note: M = {mach} is close to 1: the Kbar tables use spacing {h:.4} (0.25 |1 - M| / \
             M), about {factor:.0} times the nodes of a table at M <= 0.83, each on a longer B \
             quadrature; table builds will be slow (15 s for a 96-panel wing at M = 0.98 on 2 \
             cores). Linear theory is also least reliable there."
        ))
    }

    /// What the paneling figure `resolution` means under the case's unsteady rule, in one
    /// sentence, and the figure from which `resolution_note` speaks.
    pub fn resolution_reading(&self) -> (&'static str, f64) {
        match self.aic.rule {
            crate::case::UnsteadyRule::OnePoint => (
                "under the one-point rule (Eq. 5) the error is about 10-15 % of this figure \
                 (docs/theodorsen_strips.md): keep it below 0.1 for about 1 %",
                RESOLUTION_NOTE,
            ),
            crate::case::UnsteadyRule::Refined => (
                "the refined rule is measured up to 0.54 (strips one semichord wide, 8 \
                 chordwise panels: within 2.0 % of Theodorsen on uniform and 0.73 % on cosine \
                 chordwise spacing, docs/panel_quadrature.md) and not beyond",
                RESOLUTION_NOTE_REFINED,
            ),
        }
    }

    /// A note for users when `resolution(pmax)` exceeds the rule's figure
    /// (`resolution_reading`), else None.
    pub fn resolution_note(&self, pmax: f64) -> Option<String> {
        let (r, k) = self.resolution(pmax);
        let (reading, limit) = self.resolution_reading();
        if r <= limit {
            return None;
        }
        let pn = &self.mesh.panels[k];
        let surf = &self.mesh.surfaces[pn.surface].name;
        Some(format!(
            "note: at |p| = {} the panels are coarse for the unsteady factor: surface \
             '{surf}', strip {}, chordwise panel {} has |p| max(chord, width) / b = {r:.2}; \
             {reading}. Use finer spanwise and chordwise stations within a few chords of where \
             Q matters.",
            crate::error::short(pmax),
            pn.strip - self.mesh.surfaces[pn.surface].strips.start,
            pn.ichord
        ))
    }

    /// A note for users when a surface has uniformly spaced strips of fewer than
    /// CHORDWISE_NOTE_PANELS chordwise panels, else None. The load of a constant-pressure panel
    /// sits about 0.17 of a panel aft of the exact load, so on uniform spacing the moment
    /// about mid-chord is off by about 0.7 / n_c (the 2D flat plate: 7.2 % at 10 panels);
    /// cosine spacing with the control point mapped with it removes most of it
    /// (docs/chordwise.md).
    pub fn chordwise_note(&self) -> Option<String> {
        // uniform: equal panel chords at mid-span and each control point at the uniform
        // rule's fraction of its panel (cosine spacing maps the control point instead)
        let coarse = self.mesh.strips.iter().find(|s| {
            let n = s.nchord();
            let xm: Vec<f64> = s.x.iter().map(|l| 0.5 * (l[0] + l[1])).collect();
            let dx = xm[1] - xm[0];
            let uniform = (0..n).all(|k| {
                let c = self.mesh.panels[s.first_panel + k].control[0];
                let f = (c - xm[k]) / (xm[k + 1] - xm[k]);
                (xm[k + 1] - xm[k] - dx).abs() <= 1e-9 * dx.abs()
                    && (f - crate::geometry::mesh::CONTROL_FRACTION).abs() <= 1e-6
            });
            n > 1 && n < CHORDWISE_NOTE_PANELS && uniform
        })?;
        let n = coarse.nchord();
        Some(format!(
            "note: surface '{}' has uniform chordwise spacing of {n} panels: the load of each \
             constant-pressure panel sits about 0.17 of a panel aft of the exact load, so the \
             moments (pitch and torsion rows) are off by 0.17 panel chords times the lift, about \
             {:.0} % of the moment about mid-chord here (0.7 / n_c in 2D, docs/chordwise.md). \
             \"chord_spacing\": \"cosine\" brings that within about 1 % at 10 panels; \
             uniform spacing needs {} or more.",
            self.mesh.surfaces[coarse.surface].name,
            70.0 / n as f64,
            CHORDWISE_NOTE_PANELS
        ))
    }

    /// Refuse points the kernel cannot take: the subsonic branch cut and non-finite p.
    pub fn check_point(&self, p: C64) -> Result<()> {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(input(format!(
                "p = {p} is not finite (give RE,IM as finite numbers)"
            )));
        }
        if self.case.flow.mach < 1.0 && p.im == 0.0 && p.re < 0.0 {
            return Err(input(format!(
                "p = {} lies on the branch cut of the subsonic kernel (the negative real axis); \
                 move it off the axis, e.g. p = {} + 1e-6i",
                crate::error::short(p.re),
                crate::error::short(p.re)
            )));
        }
        let (r, k) = self.resolution(p.norm());
        if r > RESOLUTION_LIMIT && !self.allow_large_p {
            let pn = &self.mesh.panels[k];
            return Err(input(format!(
                "p = {}{}{}i: |p| d / b = {} on surface '{}' exceeds {RESOLUTION_LIMIT} (d the \
                 larger of a panel's chord and width, b = {}): the panels are far too coarse \
                 for this |p| (Eq. 5's error is 10-15 % of the figure) and the kernel's cost \
                 grows without bound; use |p| <= {} on this mesh, finer panels, or force it \
                 with --force-large-p",
                crate::error::short(p.re),
                if p.im < 0.0 { " - " } else { " + " },
                crate::error::short(p.im.abs()),
                crate::error::short(r),
                self.mesh.surfaces[pn.surface].name,
                crate::error::short(self.b()),
                crate::error::short(RESOLUTION_LIMIT * p.norm() / r)
            )));
        }
        Ok(())
    }

    /// The modes' normalwash w/U = dh/dx + s_bar h at the control points (docs/method.md): rows =
    /// panels, columns = modes.
    pub fn normalwash(&self, sbar: C64) -> faer::Mat<C64> {
        let m = &self.modes;
        faer::Mat::from_fn(m.h_ctrl.nrows(), m.h_ctrl.ncols(), |i, j| {
            C64::new(m.dhdx_ctrl[(i, j)], 0.0) + sbar * m.h_ctrl[(i, j)]
        })
    }

    /// Q(p) from a given assembly of C(s) (row-major), with the gust column Q_g(p) of `gust`
    /// when given: one more right-hand side in the same solve (`gust::GustField::normalwash`).
    fn q_from_rows(
        &self,
        p: C64,
        rows: &[C64],
        gust: Option<&GustField>,
        rec: Option<&mut Recycle>,
    ) -> Result<(DMatrix<C64>, Option<DVector<C64>>)> {
        let m = &self.modes;
        let (np, nm) = (m.h_ctrl.nrows(), m.h_ctrl.ncols());
        let sb = p / self.b();
        let mut w = self.normalwash(sb);
        if let Some(g) = gust {
            let wg = g.normalwash(&self.mesh, sb);
            w = faer::Mat::from_fn(np, nm + 1, |i, j| if j < nm { w[(i, j)] } else { wg[i] });
        }
        let x = self.solve(sb, rows, &w, rec)?;
        // Q = H_load^T diag(A) dCp, dCp = 2 P/U (the gust column in column nm of x)
        let nc = w.ncols();
        let mut q = DMatrix::zeros(nm, nc);
        for k in 0..np {
            let a2 = 2.0 * self.mesh.panels[k].area;
            for i in 0..nm {
                let hi = m.h_load[(k, i)] * a2;
                if hi != 0.0 {
                    for j in 0..nc {
                        q[(i, j)] += x[(k, j)] * hi;
                    }
                }
            }
        }
        let qg = gust.map(|_| q.column(nm).into_owned());
        Ok((q.columns(0, nm).into_owned(), qg))
    }

    /// Solve C(s) X = W (C row-major at s_bar): by the preconditioned iteration where the
    /// rule of `influence::krylov::choose` (N, the modes, |p|) or the user's `--solver` takes
    /// it and it converges, else by the LU. `rec`: the sequence the point belongs to
    /// (`q_points`), which seeds the iteration and keeps the answer.
    fn solve(
        &self,
        sbar: C64,
        rows: &[C64],
        w: &faer::Mat<C64>,
        mut rec: Option<&mut Recycle>,
    ) -> Result<faer::Mat<C64>> {
        let p_abs = sbar.norm() * self.b();
        if let Some(x) = self
            .iterative
            .solve(&self.aic, sbar, p_abs, rows, w, rec.as_deref_mut())
        {
            return Ok(x);
        }
        let x = crate::linalg::solve_complex_rows(rows, w.nrows(), w)?;
        if let Some(r) = rec {
            r.keep(sbar, &x, None);
        }
        Ok(x)
    }

    /// GMRES's preconditioner, built on first use (None if C_0 has no single-precision
    /// inverse).
    pub fn preconditioner(&self) -> Option<&crate::influence::krylov::SteadyPreconditioner> {
        self.iterative.preconditioner(&self.aic)
    }

    /// The solver of C(s) X = W from now on (default `Solver::Auto`).
    pub fn set_solver(&self, s: crate::influence::krylov::Solver) {
        self.iterative.set_solver(s);
    }

    /// Kbar tables built so far and the wall seconds of their builds (for the time summary of
    /// `splane gaf`; nothing is chosen from it).
    pub fn table_record(&self) -> (usize, f64) {
        *self.built.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Wall seconds of the points' C(s) assemblies and of their solves so far (for the time
    /// summary of `splane gaf`; nothing is chosen from it).
    pub fn point_record(&self) -> (f64, f64) {
        *self.points_time.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// What served the points so far (`krylov::Record`).
    pub fn iterative_record(&self) -> crate::influence::krylov::Record {
        self.iterative.record()
    }

    /// Q(p) (and Q_g(p) of `gust`) from C(s) assembled with `f`, in a buffer of an earlier
    /// point when one is spare.
    fn q_with(&self, p: C64, f: crate::influence::Factor, gust: Option<&GustField>) -> QPair {
        self.q_in(p, f, gust, None)
    }

    /// `q_with` as a point of the sequence `rec` (`q_points`).
    fn q_in(
        &self,
        p: C64,
        f: crate::influence::Factor,
        gust: Option<&GustField>,
        rec: Option<&mut Recycle>,
    ) -> QPair {
        let spare = || self.spare.lock().unwrap_or_else(|e| e.into_inner());
        let buf = spare().pop().unwrap_or_default();
        let t0 = std::time::Instant::now();
        let rows = self.aic.unsteady_rows_in(p / self.b(), f, buf)?;
        let t1 = std::time::Instant::now();
        let q = self.q_from_rows(p, &rows, gust, rec);
        {
            let mut t = self.points_time.lock().unwrap_or_else(|e| e.into_inner());
            t.0 += (t1 - t0).as_secs_f64();
            t.1 += t1.elapsed().as_secs_f64();
        }
        let mut kept = spare();
        if kept.len() < SPARE_BUFFERS {
            kept.push(rows);
        }
        q
    }

    /// Q(p) with direct kernel evaluation for every panel pair (no table).
    pub fn q_direct(&self, p: C64) -> Result<DMatrix<C64>> {
        Ok(self.q_direct_with(p, None)?.0)
    }

    /// `q_direct` with the gust column Q_g(p) of `gust` (one more right-hand side).
    pub fn q_direct_with(&self, p: C64, gust: Option<&GustField>) -> QPair {
        self.check_point(p)?;
        self.q_with(p, crate::influence::Factor::Direct, gust)
    }

    /// The cached table of the ray arg s_bar = phi covering |s_bar| up to `smax`, built if
    /// missing (a too-small table on the same ray is replaced by one 1.5 times larger).
    ///
    /// The build runs outside the cache lock, on its own thread pool (`table_pool`) with all
    /// cores, called from a plain thread, so that a parallel caller (the branches of a root
    /// locus) neither serializes the build nor re-enters it (a rayon thread that waits runs
    /// other queued jobs, and another branch would wait for the table it is itself building); a
    /// ray being built by one thread is not built again by another, which waits for it.
    pub fn table_at(
        &self,
        phi: f64,
        smax: f64,
    ) -> Result<std::sync::Arc<crate::kernel::table::KbarTable>> {
        let key = phi.to_bits();
        loop {
            let grow = match self.cached(phi, smax) {
                Ok(t) => return Ok(t),
                Err(grow) => grow,
            };
            let mine = {
                let mut b = self.building.lock().unwrap_or_else(|e| e.into_inner());
                if b.contains(&key) {
                    None
                } else {
                    // a build may have finished since the first look (lock order: building,
                    // then tables; nobody takes them the other way round)
                    match self.cached(phi, smax) {
                        Ok(t) => return Ok(t),
                        Err(grow) => {
                            b.push(key);
                            Some(grow)
                        }
                    }
                }
            };
            if let Some(size) = mine {
                return self.build_table(phi, size.max(grow), key);
            }
            // another thread builds this ray: wait for it, then look again
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }

    /// The cached table of ray `phi` covering `smax`, or the size a new one should have.
    fn cached(
        &self,
        phi: f64,
        smax: f64,
    ) -> std::result::Result<std::sync::Arc<crate::kernel::table::KbarTable>, f64> {
        let tabs = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        let mut grow = smax;
        for t in tabs.iter() {
            if (t.0 - phi).abs() < 1e-12 {
                if t.1 >= smax {
                    return Ok(t.2.clone());
                }
                grow = grow.max(1.5 * t.1);
            }
        }
        Err(grow)
    }

    /// Build the table of ray `phi` up to |s_bar| = `smax` and cache it (`key` is marked as
    /// being built by the caller; the mark is removed here, also on error).
    fn build_table(
        &self,
        phi: f64,
        smax: f64,
        key: u64,
    ) -> Result<std::sync::Arc<crate::kernel::table::KbarTable>> {
        let (xmin, xmax, ximax) = self.aic.pair_ranges();
        let t0 = std::time::Instant::now();
        let build = || {
            table_pool().install(|| {
                crate::kernel::table::KbarTable::build(
                    self.case.flow.mach,
                    phi,
                    smax * xmin * 1.02 - 1e-9,
                    smax * xmax * 1.02 + 1e-9,
                    smax * ximax * 1.02 + 1e-9,
                    crate::kernel::table::default_spacing(self.case.flow.mach),
                )
            })
        };
        // From a thread of another rayon pool, `install` runs that pool's queued jobs while it
        // waits, e.g. another branch that waits for this very table: a deadlock. A plain thread
        // just blocks.
        let built = if rayon::current_thread_index().is_some() {
            std::thread::scope(|sc| sc.spawn(build).join())
                .unwrap_or_else(|_| Err(numerical("Kbar table build panicked")))
        } else {
            build()
        };
        let done = |this: &Self| {
            let mut b = this.building.lock().unwrap_or_else(|e| e.into_inner());
            b.retain(|&k| k != key);
        };
        {
            let mut b = self.built.lock().unwrap_or_else(|e| e.into_inner());
            b.0 += 1;
            b.1 += t0.elapsed().as_secs_f64();
        }
        let t = match built {
            Ok(t) => std::sync::Arc::new(t),
            Err(e) => {
                done(self);
                return Err(e);
            }
        };
        if std::env::var("SPLANE_DEBUG").is_ok() {
            eprintln!(
                "table phi {:.4} deg |s| <= {smax:.4}: {} nodes",
                phi.to_degrees(),
                t.nodes()
            );
        }
        {
            let mut tabs = self.tables.lock().unwrap_or_else(|e| e.into_inner());
            tabs.retain(|x| !((x.0 - phi).abs() < 1e-12 && x.1 <= smax));
            tabs.push((phi, smax, t.clone()));
        }
        done(self);
        Ok(t)
    }

    /// The table of p's ray covering |p| up to pmax (kept for callers that sweep a ray).
    pub fn table_for(
        &self,
        p: C64,
        pmax: f64,
    ) -> Result<std::sync::Arc<crate::kernel::table::KbarTable>> {
        self.table_at(p.arg(), pmax.max(p.norm()) / self.b())
    }

    /// Q(p) through the table of p's ray (built once per ray and reused for every |p| up to its
    /// maximum).
    pub fn q_table(&self, p: C64, pmax: f64) -> Result<DMatrix<C64>> {
        Ok(self.q_table_with(p, pmax, None)?.0)
    }

    /// `q_table` with the gust column Q_g(p) of `gust` (one more right-hand side).
    pub fn q_table_with(&self, p: C64, pmax: f64, gust: Option<&GustField>) -> QPair {
        self.check_point(p)?;
        if p == C64::new(0.0, 0.0) {
            return self.q_with(p, crate::influence::Factor::Direct, gust);
        }
        let t = self.table_for(p, pmax)?;
        self.q_with(p, crate::influence::Factor::Table(&t), gust)
    }

    /// Q(p) at any p through a fan of ray tables at arguments Phi_k = k h (h = FAN_STEP_DEG),
    /// combined by FAN_POINTS-point Lagrange interpolation in arg p of the analytic Kbar_p
    /// (exact on the nodes, e.g. the imaginary axis). The tables are built on demand and
    /// reused by every later p in their sector: the fast path for root finding.
    pub fn q_fan(&self, p: C64) -> Result<DMatrix<C64>> {
        Ok(self.q_fan_with(p, None)?.0)
    }

    /// `q_fan` with the gust column Q_g(p) of `gust` (one more right-hand side).
    pub fn q_fan_with(&self, p: C64, gust: Option<&GustField>) -> QPair {
        self.q_fan_in(p, gust, None)
    }

    /// `q_fan_with` as a point of the sequence `rec` (`q_points`).
    fn q_fan_in(&self, p: C64, gust: Option<&GustField>, rec: Option<&mut Recycle>) -> QPair {
        self.check_point(p)?;
        if p == C64::new(0.0, 0.0) {
            return self.q_with(p, crate::influence::Factor::Direct, gust);
        }
        let h = FAN_STEP_DEG.to_radians();
        let need = (p.norm() / self.b()).max(FAN_MIN_P / self.b());
        let reserve = f64::from_bits(self.reserve.load(std::sync::atomic::Ordering::Relaxed));
        // tables 25 % larger than asked, so that a locus does not regrow them at every step;
        // within the size `prepare` reserved, that size
        let size = |s: f64| if s <= reserve { reserve } else { s * 1.25 };
        let a = p.norm() / self.b();
        if !self.fan_affordable(size(need)) {
            // tables this large cost more than the direct evaluations they would save
            return self.q_direct_with(p, gust);
        }
        let Some((ks, weights)) = self.fan_stencil(p.arg()) else {
            return self.q_direct_with(p, gust);
        };
        let mut tabs = Vec::with_capacity(ks.len());
        for &k in &ks {
            tabs.push(self.table_at(k as f64 * h, size(need))?);
        }
        let sb: Vec<C64> = ks
            .iter()
            .map(|&k| C64::from_polar(a, k as f64 * h))
            .collect();
        self.q_in(
            p,
            crate::influence::Factor::Fan {
                tables: &tabs,
                weights: &weights,
                sbar: &sb,
            },
            gust,
            rec,
        )
    }
}

impl GafEngine {
    /// The fan nodes k (tables at arg k h, h = FAN_STEP_DEG) that Q at arg p = `phi` combines,
    /// with their Lagrange weights at t = phi / h: the node alone when phi is on one, else
    /// FAN_POINTS nodes around t; None (the direct kernel) beyond the last node short of the
    /// branch cut arg = +-pi below M = 1.
    fn fan_stencil(&self, phi: f64) -> Option<(Vec<i64>, Vec<f64>)> {
        let h = FAN_STEP_DEG.to_radians();
        let t = phi / h;
        if (t - t.round()).abs() < 1e-9 {
            return Some((vec![t.round() as i64], vec![1.0]));
        }
        let mut k0 = t.floor() as i64 - (FAN_POINTS as i64 / 2 - 1);
        let np = FAN_POINTS as i64;
        if self.case.flow.mach < 1.0 {
            // keep the stencil off the branch cut (arg = +-pi), shifting it inwards
            let kmax = ((std::f64::consts::PI - 1e-9) / h).floor() as i64;
            if t.abs() > kmax as f64 {
                return None;
            }
            k0 = k0.clamp(-kmax, kmax - np + 1);
        }
        let ks: Vec<i64> = (0..np).map(|j| k0 + j).collect();
        // Lagrange weights at t on the integer nodes ks
        let weights: Vec<f64> = ks
            .iter()
            .map(|&k| {
                ks.iter()
                    .filter(|&&m| m != k)
                    .map(|&m| (t - m as f64) / (k - m) as f64)
                    .product()
            })
            .collect();
        Some((ks, weights))
    }

    /// Build, at the size for |p| <= `pmax`, the fan tables that points near arg p = `arg` use:
    /// the nodes of the stencils on both sides of `arg` (FAN_POINTS + 1 rays; on a node, the
    /// node's own table too), one after the other with all threads. Later fan tables are built
    /// at least this large, so that a root locus does not rebuild them as |p| grows. Nothing is
    /// built when the tables would cost more than the direct evaluations (`fan_affordable`).
    pub fn prepare_fan(&self, pmax: f64, arg: f64) -> Result<()> {
        if !(pmax.is_finite() && pmax > 0.0 && arg.is_finite()) {
            return Ok(());
        }
        let smax = pmax.max(FAN_MIN_P) / self.b();
        if !self.fan_affordable(smax) {
            return Ok(());
        }
        self.reserve
            .store(smax.to_bits(), std::sync::atomic::Ordering::Relaxed);
        let h = FAN_STEP_DEG.to_radians();
        let t = (arg / h).round() as i64;
        let half = FAN_POINTS as i64 / 2;
        let kmax = if self.case.flow.mach < 1.0 {
            ((std::f64::consts::PI - 1e-9) / h).floor() as i64
        } else {
            i64::MAX
        };
        for k in (t - half)..=(t + half) {
            if k.abs() <= kmax {
                self.table_at(k as f64 * h, smax)?;
            }
        }
        Ok(())
    }

    /// Whether the FAN_POINTS tables of a fan covering |s_bar| <= smax pay for themselves: building
    /// one costs a kernel evaluation per node, a direct Q(p) one per panel pair, and a root
    /// locus reuses a fan for some tens of points; so tables are built when their node count
    /// is below 8 x the number of panel pairs (the Cartesian part of the table dominates).
    pub fn fan_affordable(&self, smax: f64) -> bool {
        self.table_nodes(smax) <= (8.0 * self.kernel_pairs()).max(50_000.0)
    }

    /// Nodes of a ray table covering |s_bar| <= smax (the Cartesian part, which dominates).
    fn table_nodes(&self, smax: f64) -> f64 {
        let (xmin, xmax, ximax) = self.aic.pair_ranges();
        let h = crate::kernel::table::default_spacing(self.case.flow.mach);
        ((smax * (xmax - xmin) * 1.02) / h + 7.0) * ((smax * ximax * 1.02) / h + 2.0)
    }

    /// Kernel evaluations of one direct Q(p): one per panel pair and image group.
    fn kernel_pairs(&self) -> f64 {
        (self.aic.n * self.aic.n * self.aic.groups.len()) as f64
    }

    /// Whether one ray table for `count` points up to |s_bar| = smax costs fewer kernel
    /// evaluations (its nodes) than evaluating them directly (the panel pairs, per point).
    pub fn table_pays(&self, smax: f64, count: usize) -> bool {
        self.table_nodes(smax) < self.kernel_pairs() * count as f64
    }

    /// Q at each of `points` (in their order) by the fast path. The points are grouped by ray
    /// argument (to 1e-12 rad, as the table cache keys its rays): a ray whose one table, built
    /// for the largest |p| of its group, costs fewer kernel evaluations than its points' direct
    /// evaluations (`table_pays`) takes that table. The points of the other rays (scattered
    /// points of a root-locus or fit grid) share the fan of `q_fan` when its tables (the
    /// distinct nodes of their stencils, all at the size of the largest of their |p|) cost
    /// less than their direct evaluations, else go directly, as p = 0 does. A ray of several
    /// points keeps its own table even where the fan's tables would serve it: the ray table is
    /// the more accurate (off the axis 2-5 times, docs/solver.md). The ray tables are built
    /// before the fan's, every table at a size fixed by the point set, and the points are
    /// solved as one sequence in an order fixed by their values (`solve_order`), each seeded
    /// by the ones before (`krylov::Recycle`), so that each answer depends only on the set of
    /// points given, not on their order.
    pub fn q_points(&self, points: &[C64]) -> Result<Vec<DMatrix<C64>>> {
        Ok(self
            .q_points_with(points, None)?
            .into_iter()
            .map(|(q, _)| q)
            .collect())
    }

    /// `q_points` with the gust column Q_g(p) of `gust` at every point (one more right-hand
    /// side of each solve).
    pub fn q_points_with(
        &self,
        points: &[C64],
        gust: Option<&GustField>,
    ) -> Result<Vec<QWithGust>> {
        self.q_points_each(points, gust, || {})
    }

    /// `q_points_with`, calling `done` after each point (a progress bar).
    pub fn q_points_each(
        &self,
        points: &[C64],
        gust: Option<&GustField>,
        done: impl Fn(),
    ) -> Result<Vec<QWithGust>> {
        for &p in points {
            self.check_point(p)?;
        }
        let plan = self.plan_points(points);
        if let Some(smax) = plan.fan_size {
            self.reserve_fan(smax);
        }
        let mut out: Vec<Option<QWithGust>> = vec![None; points.len()];
        let mut rec = Recycle::default();
        for k in solve_order(points, &plan.paths) {
            let p = points[k];
            let q = match plan.paths[k] {
                PointPath::Ray(phi, smax) => {
                    let t = self.table_at(phi, smax)?;
                    let f = crate::influence::Factor::Table(&t);
                    self.q_in(p, f, gust, Some(&mut rec))?
                }
                PointPath::Direct => self.q_direct_with(p, gust)?,
                PointPath::Fan => self.q_fan_in(p, gust, Some(&mut rec))?,
            };
            out[k] = Some(q);
            done();
        }
        Ok(out
            .into_iter()
            .map(|q| q.expect("every point has a path"))
            .collect())
    }

    /// The path of each point of `q_points` and the fan's table size (|s_bar| max).
    ///
    /// Each ray's cheaper option in kernel evaluations (`table_nodes` of its table against
    /// `kernel_pairs` per point): its own table or direct evaluation. Points alone on their ray
    /// (a scattered root-locus or fit grid) may instead share the fan: it takes them all when
    /// its tables, the distinct nodes of their stencils at the size of the largest of their
    /// |p|, cost fewer evaluations than those points' own options together.
    fn plan_points(&self, points: &[C64]) -> PointPlan {
        let mut groups: Vec<(f64, f64, usize)> = vec![];
        for p in points.iter().filter(|p| p.norm() > 0.0) {
            match groups.iter_mut().find(|g| (g.0 - p.arg()).abs() < 1e-12) {
                Some(g) => {
                    g.1 = g.1.max(p.norm());
                    g.2 += 1;
                }
                None => groups.push((p.arg(), p.norm(), 1)),
            }
        }
        let ray = |p: &C64| groups.iter().find(|g| (g.0 - p.arg()).abs() < 1e-12);
        let own = |&(phi, pmax, count): &(f64, f64, usize)| {
            let smax = pmax / self.b();
            if self.table_pays(smax, count) {
                (PointPath::Ray(phi, smax), self.table_nodes(smax))
            } else {
                (PointPath::Direct, self.kernel_pairs() * count as f64)
            }
        };
        let mut paths: Vec<PointPath> = points
            .iter()
            .map(|p| ray(p).map_or(PointPath::Direct, |g| own(g).0))
            .collect();
        // the points alone on their rays that the fan can serve, and what they cost now
        let alone: Vec<usize> = (0..points.len())
            .filter(|&k| {
                ray(&points[k]).is_some_and(|g| g.2 == 1)
                    && self.fan_stencil(points[k].arg()).is_some()
            })
            .collect();
        let cost_now: f64 = alone
            .iter()
            .filter_map(|&k| ray(&points[k]).map(|g| own(g).1))
            .sum();
        if alone.len() < 2 {
            return PointPlan {
                paths,
                fan_size: None,
            };
        }
        let mut nodes: Vec<i64> = alone
            .iter()
            .filter_map(|&k| self.fan_stencil(points[k].arg()))
            .flat_map(|(ks, _)| ks)
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        let smax = alone
            .iter()
            .map(|&k| points[k].norm())
            .fold(FAN_MIN_P, f64::max)
            / self.b();
        let pays =
            self.fan_affordable(smax) && self.table_nodes(smax) * (nodes.len() as f64) < cost_now;
        if pays {
            for &k in &alone {
                paths[k] = PointPath::Fan;
            }
        }
        PointPlan {
            paths,
            fan_size: pays.then_some(smax),
        }
    }

    /// How `q_points` would serve `points`: (points on their ray's table, those tables,
    /// points by the fan, points by the direct kernel).
    pub fn point_paths(&self, points: &[C64]) -> (usize, usize, usize, usize) {
        let plan = self.plan_points(points);
        let mut rays: Vec<u64> = vec![];
        let (mut on_ray, mut fan, mut direct) = (0, 0, 0);
        for path in &plan.paths {
            match path {
                PointPath::Ray(phi, _) => {
                    on_ray += 1;
                    if !rays.contains(&phi.to_bits()) {
                        rays.push(phi.to_bits());
                    }
                }
                PointPath::Fan => fan += 1,
                PointPath::Direct => direct += 1,
            }
        }
        (on_ray, rays.len(), fan, direct)
    }

    /// Make the fan tables at least |s_bar| = smax large from now on (`q_fan`'s size rule).
    fn reserve_fan(&self, smax: f64) {
        let r = &self.reserve;
        let old = f64::from_bits(r.load(std::sync::atomic::Ordering::Relaxed));
        r.store(
            old.max(smax).to_bits(),
            std::sync::atomic::Ordering::Relaxed,
        );
    }
}

/// How `GafEngine::q_points` evaluates one point.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PointPath {
    /// The table of the point's own ray (arg, |s_bar| max).
    Ray(f64, f64),
    /// The fan of ray tables (`q_fan`).
    Fan,
    /// The direct kernel.
    Direct,
}

/// The order in which `q_points` solves its points, a function of their values and paths
/// only: the points on ray tables ray by ray (by arg p), each ray by |p|, and the direct points
/// by |p|, so that every ray table is built at its planned size before the fan's; then the
/// fan's points as a chain, each the nearest of the rest to the point before (the first
/// nearest to the last point solved). Consecutive points are near each other, so that each
/// solve is seeded and deflated by its neighbours (`krylov::Recycle`).
fn solve_order(points: &[C64], paths: &[PointPath]) -> Vec<usize> {
    let key = |k: &usize| {
        let p = points[*k];
        match paths[*k] {
            PointPath::Ray(phi, _) => (0, phi, p.norm()),
            PointPath::Direct => (1, p.norm(), p.arg()),
            PointPath::Fan => (2, p.norm(), p.arg()),
        }
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(a.cmp(b))
    });
    let first_fan = order
        .iter()
        .position(|&k| paths[k] == PointPath::Fan)
        .unwrap_or(order.len());
    let mut rest = order.split_off(first_fan);
    while !rest.is_empty() {
        let at = order.last().map(|&k| points[k]);
        let next = match at {
            // the nearest; equal distances in the sorted order
            Some(a) => (0..rest.len())
                .min_by(|&i, &j| {
                    (points[rest[i]] - a)
                        .norm()
                        .total_cmp(&(points[rest[j]] - a).norm())
                        .then(i.cmp(&j))
                })
                .unwrap_or(0),
            None => 0,
        };
        order.push(rest.remove(next));
    }
    order
}

/// The paths of the points of one `q_points` call.
struct PointPlan {
    paths: Vec<PointPath>,
    /// |s_bar| max of the fan's tables, when the fan serves some points.
    fan_size: Option<f64>,
}

/// The thread pool that builds Kbar tables (all cores), apart from the global pool whose
/// threads may be waiting for the table (see `GafEngine::table_at`).
fn table_pool() -> &'static rayon::ThreadPool {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| crate::linalg::dedicated_pool("splane-table"))
}

/// Angular step of the fan of ray tables (degrees).
pub const FAN_STEP_DEG: f64 = 1.5;
/// Points of the Lagrange interpolation in arg p. Four points at 1.5 deg leave the arg
/// interpolation below the table's own interpolation error: fan vs direct Q(p) 1.2e-6 of max |Q|
/// at worst on the Ueda wing test points (6 points: 7e-7) and 1e-7 to 2e-7 on the 500-panel
/// flutter benchmark wing up to |p| = 2.5 (6 points: the same), at 4/6 of the assembly cost.
pub const FAN_POINTS: usize = 4;
/// Smallest |p| a fan table covers (tables grow by 1.5 when a larger |p| is asked).
pub const FAN_MIN_P: f64 = 0.25;

impl QSource for GafEngine {
    fn nmodes(&self) -> usize {
        self.modes.names.len()
    }
    fn ref_length(&self) -> f64 {
        self.b()
    }
    /// The fast path: ray tables, interpolated in arg p between rays (see `q_fan`).
    fn q(&self, p: C64) -> Result<DMatrix<C64>> {
        self.q_fan(p)
    }
    fn prepare(&self, pmax: f64, arg: f64) -> Result<()> {
        self.prepare_fan(pmax, arg)
    }
}
