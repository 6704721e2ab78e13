//! Influence coefficient matrices.
//!
//! Steady: C_0 and C_p0 per image group (the real strips, then each reflection), assembled by
//! the closed-form strip integrals of `kernel::steady` in parallel over receivers.
//! Unsteady (Cho & Williams 1993, Eq. 5): C(s) = sum over groups g of
//! sign_g [Kbar_p C_0 + D C_p0], with Kbar_p and D = n . grad Kbar_p = (n . xi_hat) dKbar_p/dxi
//! evaluated once per panel pair at the source panel's load point (centroid), xi from the load point to the receiver's control point.
//! When the table(s) cover the mesh, the assembly runs strip pair by strip pair: streamwise flat
//! strips have one (y, z) for all their control points and all their load points, so every pair
//! of two strips has the same xi and `KbarTable::at_strip` shares the sy part of the
//! interpolation among them (the result equals the pair-by-pair one to rounding: test
//! `strip_blocks_match_pairs`).
//! Solves: the dense LU of `crate::linalg`; for large N and few right-hand sides, GMRES
//! preconditioned by C_0 (`krylov`, chosen by its deterministic rule).

use faer::Mat;
use rayon::prelude::*;

use crate::error::Result;
use crate::geometry::images::{source_strips, SourceStrip};
use crate::geometry::Mesh;
use crate::kernel::steady::strip_influence;
use crate::kernel::unsteady::KbarValue;
use crate::kernel::StripGeom;
use crate::C64;

pub mod krylov;
mod near;
mod pair;
pub mod refined;
pub mod subpanel;
pub use pair::Factor;
use pair::{normal_dot_xi_hat, pair_term, same_step, same_yz, separation, x_step};
pub use refined::UnsteadyRule;
#[cfg(test)]
mod tests;

/// Steady matrices of one image group, row-major N x N (row = receiver, column = source panel).
#[derive(Debug, Clone)]
pub struct ImageGroup {
    pub sign: f64,
    pub c0: Vec<f64>,
    pub cp0: Vec<f64>,
    /// Load points (centroids) of the group's source panels.
    pub load: Vec<[f64; 3]>,
    /// Per strip: whether its load points share (y, z) (streamwise flat strips do, to
    /// rounding), so that every pair with a receiver strip of common (y, z) has one xi (that
    /// of the strip's first load point).
    pub uniform: Vec<bool>,
    /// Per strip: the chordwise step of its load points' x if it is constant (`x_step`).
    pub load_dx: Vec<Option<f64>>,
    /// First spanwise moments M_1 of C_0 about the load points, row-major, zero on near-field
    /// pairs (`refined`); empty under the one-point rule.
    pub m1: Vec<f64>,
    /// Per strip: the unit (y, z) direction from side 1 to side 2 of the group's source strip.
    pub dir: Vec<[f64; 2]>,
}

/// The steady influence of a mesh at one Mach number, kept for the unsteady assembly.
#[derive(Debug, Clone)]
pub struct SteadyAic {
    pub n: usize,
    pub mach: f64,
    pub groups: Vec<ImageGroup>,
    /// Control points and normals of the receivers.
    pub ctrl: Vec<[f64; 3]>,
    pub normal: Vec<[f64; 3]>,
    /// Panel ranges of the strips, in order and contiguous (empty if the mesh is not laid out
    /// so: the unsteady assembly then goes pair by pair).
    pub strips: Vec<std::ops::Range<usize>>,
    /// Per strip: whether its control points share (y, z).
    pub ctrl_uniform: Vec<bool>,
    /// Per strip: the chordwise step of its control points' x if it is constant.
    pub ctrl_dx: Vec<Option<f64>>,
    /// How Kbar_p and D are weighted over the sending panel.
    pub rule: UnsteadyRule,
    /// Near-field sub-panels per receiver (`refined`; empty under the one-point rule).
    pub near: refined::NearField,
    /// Strip of each panel.
    pub panel_strip: Vec<usize>,
    /// `pair_ranges`, computed once: the point planner asks for it per point.
    ranges: (f64, f64, f64),
}

/// The strips' panel ranges if they are contiguous and in panel order.
fn strip_ranges(mesh: &Mesh) -> Vec<std::ops::Range<usize>> {
    let mut next = 0;
    let mut out = Vec::with_capacity(mesh.strips.len());
    for s in &mesh.strips {
        if s.first_panel != next {
            return Vec::new();
        }
        out.push(next..next + s.nchord());
        next += s.nchord();
    }
    if next == mesh.panels.len() {
        out
    } else {
        Vec::new()
    }
}

impl SteadyAic {
    /// Assemble C_0 and C_p0 for every image group (parallel over receivers), with the default
    /// (refined) unsteady rule.
    pub fn assemble(mesh: &Mesh, mach: f64) -> SteadyAic {
        Self::assemble_with(mesh, mach, UnsteadyRule::default())
    }

    /// `assemble` with the given rule for the sending panel's unsteady factor: the refined
    /// rule adds the first moments and the near-field sub-panels (`refined`); C_0 and C_p0
    /// are the same under both.
    pub fn assemble_with(mesh: &Mesh, mach: f64, rule: UnsteadyRule) -> SteadyAic {
        let n = mesh.panels.len();
        let src = source_strips(mesh);
        let ns = mesh.strips.len();
        let ng = src.len() / ns.max(1);
        let ctrl: Vec<[f64; 3]> = mesh.panels.iter().map(|p| p.control).collect();
        let normal: Vec<[f64; 3]> = mesh.panels.iter().map(|p| p.normal).collect();
        let ranges = strip_ranges(mesh);
        let groups: Vec<ImageGroup> = (0..ng)
            .map(|g| {
                let strips: Vec<&SourceStrip> = (0..ns).map(|s| &src[s * ng + g]).collect();
                let (c0, cp0) = assemble_group(mesh, &strips, &ctrl, &normal, mach);
                let load: Vec<[f64; 3]> = mesh
                    .panels
                    .iter()
                    .map(|p| strips[p.strip].map_point(p.centroid))
                    .collect();
                let uniform = ranges.iter().map(|r| same_yz(&load[r.clone()])).collect();
                let load_dx = ranges.iter().map(|r| x_step(&load[r.clone()])).collect();
                let m1 = match rule {
                    UnsteadyRule::OnePoint => Vec::new(),
                    UnsteadyRule::Refined => {
                        refined::group_moments(mesh, &strips, &ctrl, &normal, &c0, &load, mach)
                    }
                };
                let dir = strips.iter().map(|s| refined::strip_direction(s)).collect();
                ImageGroup {
                    m1,
                    dir,
                    sign: strips.first().map(|s| s.sign).unwrap_or(1.0),
                    c0,
                    cp0,
                    load,
                    uniform,
                    load_dx,
                }
            })
            .collect();
        let ctrl_uniform = ranges.iter().map(|r| same_yz(&ctrl[r.clone()])).collect();
        let ctrl_dx = ranges.iter().map(|r| x_step(&ctrl[r.clone()])).collect();
        let near = match rule {
            UnsteadyRule::OnePoint => refined::NearField::default(),
            UnsteadyRule::Refined => refined::NearField {
                rows: (0..n)
                    .into_par_iter()
                    .map(|i| {
                        let (mut pairs, mut subs) = (Vec::new(), Vec::new());
                        for g in 0..ng {
                            let strips: Vec<&SourceStrip> =
                                (0..ns).map(|s| &src[s * ng + g]).collect();
                            refined::near_row(
                                mesh, g, &strips, ctrl[i], normal[i], mach, &mut pairs, &mut subs,
                            );
                        }
                        (pairs, subs)
                    })
                    .collect(),
                shift_invariant: Vec::new(),
            },
        };
        let pairs = pair_ranges(&ctrl, &groups, &near);
        let mut aic = SteadyAic {
            rule,
            ranges: pairs,
            near,
            panel_strip: mesh.panels.iter().map(|p| p.strip).collect(),
            n,
            mach,
            groups,
            ctrl,
            normal,
            strips: ranges,
            ctrl_uniform,
            ctrl_dx,
        };
        if !aic.near.rows.is_empty() {
            aic.near.shift_invariant = (0..aic.strips.len())
                .into_par_iter()
                .map(|sa| aic.near_shift_invariant(sa))
                .collect();
        }
        aic
    }

    /// The steady AIC C(0) = sum_g sign_g C_0,g as a faer matrix.
    pub fn steady_matrix(&self) -> Mat<f64> {
        let n = self.n;
        faer::MatRef::from_column_major_slice(&self.steady_rows(), n, n)
            .transpose()
            .to_owned()
    }

    /// C(0) = sum_g sign_g C_0,g row-major (row = receiver), as `solve_real_rows` takes it:
    /// borrowed when there is one group of sign +1 (no image), else summed in parallel. (The
    /// copies `steady_matrix` makes cost as much as the LU at N = 4000: the page faults of fresh
    /// memory cost more than a pass over the same bytes.)
    pub fn steady_rows(&self) -> std::borrow::Cow<'_, [f64]> {
        let n = self.n;
        match self.groups.as_slice() {
            [g] if g.sign == 1.0 => std::borrow::Cow::Borrowed(&g.c0),
            groups => {
                let mut rows = vec![0.0; n * n];
                rows.par_chunks_mut(n).enumerate().for_each(|(i, row)| {
                    for g in groups {
                        for (r, c) in row.iter_mut().zip(&g.c0[i * n..(i + 1) * n]) {
                            *r += g.sign * c;
                        }
                    }
                });
                std::borrow::Cow::Owned(rows)
            }
        }
    }

    /// C(s) (Cho & Williams 1993, Eq. 5) at s_bar = s / U.
    pub fn unsteady_matrix(&self, sbar: C64, factor: Factor) -> Result<Mat<C64>> {
        let n = self.n;
        let rows = self.unsteady_rows(sbar, factor)?;
        // row-major C read column-major is C^T; faer's copy of the transposed view is blocked
        // (an element-wise strided copy cost as much as the assembly at N = 4000)
        Ok(faer::MatRef::from_column_major_slice(&rows, n, n)
            .transpose()
            .to_owned())
    }

    /// C(s) row-major (row = receiver), assembled in parallel over receivers.
    pub fn unsteady_rows(&self, sbar: C64, factor: Factor) -> Result<Vec<C64>> {
        self.unsteady_rows_in(sbar, factor, Vec::new())
    }

    /// `unsteady_rows` written into `buf` (zeroed in parallel) when it holds N^2 entries, else
    /// into a fresh buffer. Reusing the previous point's buffer saves its page faults: the
    /// first touch of fresh memory costs several times a zeroing pass over the same bytes, and
    /// C(s) is 256 MB at N = 4000.
    pub fn unsteady_rows_in(&self, sbar: C64, factor: Factor, buf: Vec<C64>) -> Result<Vec<C64>> {
        let n = self.n;
        let zero = C64::new(0.0, 0.0);
        let (x0, x1, ximax) = self.pair_ranges();
        // every pair inside the table(s): interpolate without per-pair checks
        let covered = sbar != zero && factor.covers((x0, x1), ximax, sbar);
        // the strip-block path writes every entry with its first image group (`strip_rows`),
        // so a used buffer need not be zeroed first (a pass over 16 N^2 bytes)
        let strip_path = covered && !self.strips.is_empty();
        let mut rows = if buf.len() == n * n && n > 0 {
            let mut buf = buf;
            if !strip_path {
                buf.par_chunks_mut(n).for_each(|r| r.fill(zero));
            }
            buf
        } else {
            vec![zero; n * n]
        };
        if sbar == C64::new(0.0, 0.0) {
            for g in &self.groups {
                for (r, c) in rows.iter_mut().zip(&g.c0) {
                    r.re += g.sign * c;
                }
            }
            return Ok(rows);
        }
        if covered {
            let a = factor.moduli(sbar);
            if self.strips.is_empty() {
                rows.par_chunks_mut(n)
                    .enumerate()
                    .try_for_each(|(i, row)| {
                        self.row_with(i, row, |x, xi| Ok(factor.at(&a, x, xi)))
                    })?;
            } else {
                // receiver strip by receiver strip: the rows of one strip are contiguous
                let mut chunks = Vec::with_capacity(self.strips.len());
                let mut rest = &mut rows[..];
                for r in &self.strips {
                    let (c, tail) = rest.split_at_mut(r.len() * n);
                    chunks.push(c);
                    rest = tail;
                }
                chunks.into_par_iter().enumerate().for_each(|(sa, chunk)| {
                    self.strip_rows(sa, chunk, &factor, &a);
                    self.near_strip_rows(sa, chunk, &factor, &a);
                });
            }
        } else {
            rows.par_chunks_mut(n)
                .enumerate()
                .try_for_each(|(i, row)| {
                    self.row_with(i, row, |x, xi| factor.eval(x, xi, sbar, self.mach))
                })?;
        }
        Ok(rows)
    }

    /// Row i of C(s): receiver i against every source panel of every group, Kbar_p and
    /// dKbar_p/dxi from `kb(X, xi)`.
    #[inline]
    fn row_with<F>(&self, i: usize, row: &mut [C64], kb: F) -> Result<()>
    where
        F: Fn(f64, f64) -> Result<KbarValue>,
    {
        let n = self.n;
        let (xc, ni) = (self.ctrl[i], self.normal[i]);
        for g in &self.groups {
            let (c0, cp0) = (&g.c0[i * n..(i + 1) * n], &g.cp0[i * n..(i + 1) * n]);
            for (j, r) in row.iter_mut().enumerate() {
                let (x, xi, dy, dz) = separation(xc, g.load[j]);
                let v = kb(x, xi)?;
                *r += (pair_term(v, xi, dy, dz, ni, c0[j], cp0[j])
                    + self.moment_term(g, i, j, v, xi, dy, dz))
                    * g.sign;
            }
        }
        self.near_correction(i, row, kb)
    }

    /// The rows of receiver strip `sa` (`chunk`, row-major), after `Factor::covers`: the pairs
    /// of two strips that share xi go through `Factor::at_strip` as one block, others pair by
    /// pair through `Factor::at`. The first image group's terms overwrite the entries (the
    /// strips cover every column), the others' add to them.
    fn strip_rows(&self, sa: usize, chunk: &mut [C64], factor: &Factor, a: &[f64]) {
        let n = self.n;
        let ra = self.strips[sa].clone();
        let (mut xs, mut vals, mut tmp) = (Vec::new(), Vec::new(), Vec::new());
        for (gi, g) in self.groups.iter().enumerate() {
            let assign = gi == 0;
            for (sb, rb) in self.strips.iter().enumerate() {
                if !(self.ctrl_uniform[sa] && g.uniform[sb]) {
                    self.block_by_pairs(g, ra.clone(), rb.clone(), chunk, factor, a, assign);
                    continue;
                }
                let (_, xi, dy, dz) = separation(self.ctrl[ra.start], g.load[rb.start]);
                let (na, nb) = (ra.len(), rb.len());
                // equal chordwise steps: Kbar at the na + nb - 1 separations X(i - j), each
                // taken from a pair that has it (i - j = d: (d, 0) or (0, -d)); else per pair
                let toeplitz = na > 1 && nb > 1 && same_step(self.ctrl_dx[sa], g.load_dx[sb]);
                xs.clear();
                if toeplitz {
                    let x =
                        |i: usize, j: usize| self.ctrl[ra.start + i][0] - g.load[rb.start + j][0];
                    xs.extend((1..nb).rev().map(|j| x(0, j)));
                    xs.extend((0..na).map(|i| x(i, 0)));
                } else {
                    for i in ra.clone() {
                        xs.extend(rb.clone().map(|j| self.ctrl[i][0] - g.load[j][0]));
                    }
                }
                vals.resize(xs.len(), KbarValue::default());
                factor.at_strip(a, xi, &xs, &mut vals, &mut tmp);
                for (ii, i) in ra.clone().enumerate() {
                    let row = &mut chunk[ii * n..(ii + 1) * n];
                    let (c0, cp0) = (&g.c0[i * n..(i + 1) * n], &g.cp0[i * n..(i + 1) * n]);
                    // n . xi_hat of Eq. 4 is the same for the whole row block; pair (ii, jj)
                    // is vals[ii + nb - 1 - jj] (Toeplitz) or vals[ii nb + jj]
                    let nx = normal_dot_xi_hat(xi, dy, dz, self.normal[i]);
                    let (kb, reversed) = if toeplitz {
                        (&vals[ii..ii + nb], true)
                    } else {
                        (&vals[ii * nb..(ii + 1) * nb], false)
                    };
                    let (c0, cp0) = (&c0[rb.clone()], &cp0[rb.clone()]);
                    // the far-field moment term (`refined`): dKbar/deta = dKbar/dxi dxi/deta
                    let m1 = (!g.m1.is_empty()).then(|| &g.m1[i * n + rb.start..i * n + rb.end]);
                    let gm = g.sign * refined::dxi_deta(xi, dy, dz, g.dir[sb]);
                    let terms = RowTerms {
                        assign,
                        kb,
                        reversed,
                        c0,
                        cp0,
                        m1,
                        gm,
                        sign: g.sign,
                        nx,
                    };
                    terms.add_to(&mut row[rb.clone()]);
                }
            }
        }
    }

    /// The block of receiver strip `ra` (rows `chunk`) and source strip `rb` of group `g`,
    /// pair by pair (strips whose points do not share (y, z)), overwriting the entries if
    /// `assign`, else adding to them.
    #[allow(clippy::too_many_arguments)]
    fn block_by_pairs(
        &self,
        g: &ImageGroup,
        ra: std::ops::Range<usize>,
        rb: std::ops::Range<usize>,
        chunk: &mut [C64],
        factor: &Factor,
        a: &[f64],
        assign: bool,
    ) {
        let n = self.n;
        for (ii, i) in ra.enumerate() {
            let row = &mut chunk[ii * n..(ii + 1) * n];
            let (c0, cp0) = (&g.c0[i * n..(i + 1) * n], &g.cp0[i * n..(i + 1) * n]);
            for j in rb.clone() {
                let (x, xi, dy, dz) = separation(self.ctrl[i], g.load[j]);
                let kb = factor.at(a, x, xi);
                let t = (pair_term(kb, xi, dy, dz, self.normal[i], c0[j], cp0[j])
                    + self.moment_term(g, i, j, kb, xi, dy, dz))
                    * g.sign;
                row[j] = if assign { t } else { row[j] + t };
            }
        }
    }

    /// Ranges of X and xi over all (receiver, load point) pairs, to size a table.
    pub fn pair_ranges(&self) -> (f64, f64, f64) {
        self.ranges
    }
}

/// The ranges of `SteadyAic::pair_ranges` from the receivers, the load points and the
/// near-field sub-panels.
fn pair_ranges(
    ctrl: &[[f64; 3]],
    groups: &[ImageGroup],
    near: &refined::NearField,
) -> (f64, f64, f64) {
    let mut xmin = f64::INFINITY;
    let mut xmax = f64::NEG_INFINITY;
    let mut ximax = 0.0f64;
    // bounding boxes suffice: X range from x extents, xi bounded by the yz diameter
    let (mut cx, mut lx) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    let mut pts_yz: Vec<[f64; 2]> = vec![];
    for c in ctrl {
        cx = (cx.0.min(c[0]), cx.1.max(c[0]));
        pts_yz.push([c[1], c[2]]);
    }
    for g in groups {
        for l in &g.load {
            lx = (lx.0.min(l[0]), lx.1.max(l[0]));
            pts_yz.push([l[1], l[2]]);
        }
    }
    for (_, subs) in &near.rows {
        for s in subs {
            lx = (lx.0.min(s.load[0]), lx.1.max(s.load[0]));
            pts_yz.push([s.load[1], s.load[2]]);
        }
    }
    xmin = xmin.min(cx.0 - lx.1);
    xmax = xmax.max(cx.1 - lx.0);
    let (mut y0, mut y1, mut z0, mut z1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in &pts_yz {
        y0 = y0.min(p[0]);
        y1 = y1.max(p[0]);
        z0 = z0.min(p[1]);
        z1 = z1.max(p[1]);
    }
    ximax = ximax.max((y1 - y0).hypot(z1 - z0));
    (xmin, xmax, ximax)
}

/// One receiver's pairs with a source strip that shares xi (Cho & Williams 1993, Eq. 5):
/// row_j += sign (Kbar_j C_0,j + (n . xi_hat) dKbar_j/dxi C_p0,j), Kbar_j = kb[j] or, reversed,
/// kb[len - 1 - j]; with `assign`, row_j = the same terms.
struct RowTerms<'a> {
    assign: bool,
    kb: &'a [KbarValue],
    reversed: bool,
    c0: &'a [f64],
    cp0: &'a [f64],
    /// First moments M_1 and sign dxi/deta of the refined rule (None: one-point rule).
    m1: Option<&'a [f64]>,
    gm: f64,
    sign: f64,
    nx: f64,
}

impl RowTerms<'_> {
    /// Add the terms to `row` (compiled for AVX2 + FMA when the processor has them:
    /// `crate::simd`).
    fn add_to(&self, row: &mut [C64]) {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2_fma() {
            // SAFETY: the processor has the features the function is compiled for
            return unsafe {
                if self.assign {
                    self.add_to_avx2::<true>(row)
                } else {
                    self.add_to_avx2::<false>(row)
                }
            };
        }
        if self.assign {
            self.add_to_body::<true>(row)
        } else {
            self.add_to_body::<false>(row)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn add_to_avx2<const ASSIGN: bool>(&self, row: &mut [C64]) {
        self.add_to_body::<ASSIGN>(row)
    }

    #[inline(always)]
    fn add_to_body<const ASSIGN: bool>(&self, row: &mut [C64]) {
        // r = t (the first image group) or r += t
        let put = |r: &mut C64, t: C64| *r = if ASSIGN { t } else { *r + t };
        let (s, d) = (self.sign, self.sign * self.nx);
        if let Some(m1) = self.m1 {
            if self.gm != 0.0 || d != 0.0 {
                let gm = self.gm;
                let pairs = row.iter_mut().zip(self.c0).zip(self.cp0).zip(m1);
                if self.reversed {
                    for ((((r, &c), &cp), &m), kb) in pairs.zip(self.kb.iter().rev()) {
                        put(r, kb.k * (c * s) + kb.dk_dxi * (d * cp + gm * m));
                    }
                } else {
                    for ((((r, &c), &cp), &m), kb) in pairs.zip(self.kb) {
                        put(r, kb.k * (c * s) + kb.dk_dxi * (d * cp + gm * m));
                    }
                }
                return;
            }
        }
        let pairs = row.iter_mut().zip(self.c0).zip(self.cp0);
        if d == 0.0 {
            // on the axis (xi = 0): Kbar C_0 only, as `pair_term`
            let kb = |j: usize| {
                self.kb[if self.reversed {
                    self.kb.len() - 1 - j
                } else {
                    j
                }]
            };
            for (j, ((r, &c), _)) in pairs.enumerate() {
                put(r, kb(j).k * (c * s));
            }
        } else if self.reversed {
            for (((r, &c), &cp), kb) in pairs.zip(self.kb.iter().rev()) {
                put(r, kb.k * (c * s) + kb.dk_dxi * (d * cp));
            }
        } else {
            for (((r, &c), &cp), kb) in pairs.zip(self.kb) {
                put(r, kb.k * (c * s) + kb.dk_dxi * (d * cp));
            }
        }
    }
}

impl SteadyAic {
    /// The refined rule's far-field term dKbar_p/deta M_1 of pair (i, j) in group `g`
    /// (`refined`), zero under the one-point rule.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn moment_term(
        &self,
        g: &ImageGroup,
        i: usize,
        j: usize,
        kb: KbarValue,
        xi: f64,
        dy: f64,
        dz: f64,
    ) -> C64 {
        if g.m1.is_empty() {
            return C64::new(0.0, 0.0);
        }
        let e = g.dir[self.panel_strip[j]];
        kb.dk_dxi * (refined::dxi_deta(xi, dy, dz, e) * g.m1[i * self.n + j])
    }
}

/// Steady C_0, C_p0 of one group of source strips at every receiver (row-major).
fn assemble_group(
    mesh: &Mesh,
    strips: &[&SourceStrip],
    ctrl: &[[f64; 3]],
    normal: &[[f64; 3]],
    mach: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = mesh.panels.len();
    let mut c0 = vec![0.0; n * n];
    let mut cp0 = vec![0.0; n * n];
    c0.par_chunks_mut(n)
        .zip(cp0.par_chunks_mut(n))
        .enumerate()
        .for_each(|(i, (r0, rp))| {
            for (s, real) in strips.iter().zip(&mesh.strips) {
                let nc = real.nchord();
                let a = real.first_panel;
                let geom = StripGeom { yz: s.yz, x: &s.x };
                strip_influence(
                    geom,
                    ctrl[i],
                    normal[i],
                    mach,
                    &mut r0[a..a + nc],
                    &mut rp[a..a + nc],
                );
            }
        });
    (c0, cp0)
}
