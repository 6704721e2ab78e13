//! Block flexible GCR for C(s) X = W: every column's residual is minimised over one search
//! space shared by all columns, which a sequence of nearby points seeds and deflates from the
//! points solved before (`Recycle`).
//!
//! Why a shared space: the right-hand sides of one point (the modes' normalwashes) excite the
//! same slowly converging part of the spectrum of C M^-1 (the unsteady part of the kernel the
//! steady preconditioner leaves out), so a direction found for one column serves the others.
//! On the AR 4 bench wing (N = 1000, 4 modes, 50 points on the imaginary axis up to
//! |p| = 1.2) separate Krylov spaces took 18.6 passes over C(s) a point, the shared one 13.4
//! (docs/solver.md).
//!
//! Why recycling: along a ray or a root-locus grid the answers X(p) vary smoothly with p.
//! (1) Seeds: each column's answer extrapolated from the nearest points solved before
//! (Lagrange in the complex p, `Recycle::seeds`) enters the space as the pair (y, C y), its
//! product taken in the same pass as the first search directions. (2) Deflation: the
//! previous point's space (Z, Q = C' Z, C' its matrix) turns a new direction v into
//! Z Q^H v + M^-1 (v - Q Q^H v): on the part of v the old space resolves, the old answer
//! operator, which is nearly exact because C(s) changed little; elsewhere the steady
//! preconditioner. Both only choose search directions: the minimisation is against the
//! point's own C(s), so the answer meets the same tolerance either way. Together they bring
//! the same sequence to 7.8 passes a point.
//!
//! The method (flexible GCR, Eisenstat, Elman & Schultz 1983; with the search directions
//! z = P(r) of the residuals it spans the space of flexible GMRES, Saad 1993): the space holds
//! pairs (z_k, q_k = C z_k) with the q_k orthonormal (classical Gram-Schmidt, twice); each
//! column keeps x_j and r_j = w_j - C x_j with r_j orthogonal to every q_k, i.e. x_j minimises
//! ||w_j - C x|| over the span of the z_k. A new pair adds alpha = q^H r_j: x_j += alpha z,
//! r_j -= alpha q. The answer is accepted only after an explicit residual W - C X in double
//! precision meets 10 GMRES_TOL.
use faer::Mat;
use rayon::prelude::*;

use super::preconditioner::SteadyPreconditioner;
use super::product::rows_times;
use super::GMRES_TOL;
use crate::C64;

/// A new direction whose image keeps less than this share of its norm after the
/// orthogonalisation is dependent on the space and is dropped.
const DROP: f64 = 1e-10;

/// Entries per parallel task of the vector updates.
const CHUNK: usize = 512;

fn norm(v: &[C64]) -> f64 {
    v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// <u, v> = sum conj(u) v
fn inner(u: &[C64], v: &[C64]) -> C64 {
    u.iter().zip(v).map(|(a, b)| a.conj() * b).sum()
}

/// h_k = <q_k, v> for every vector of `qs` (parallel over k, each sum in order).
fn inners(qs: &[Vec<C64>], v: &[C64]) -> Vec<C64> {
    qs.par_iter().map(|q| inner(q, v)).collect()
}

/// v -= sum_k h_k a_k (parallel over chunks of v, each entry summed in the order of k).
fn subtract(v: &mut [C64], a: &[Vec<C64>], h: &[C64]) {
    v.par_chunks_mut(CHUNK).enumerate().for_each(|(c, part)| {
        let o = c * CHUNK;
        for (ak, hk) in a.iter().zip(h) {
            for (x, y) in part.iter_mut().zip(&ak[o..]) {
                *x -= hk * y;
            }
        }
    });
}

/// A search space: pairs (z_k, q_k = C z_k), the q_k orthonormal.
#[derive(Default, Clone)]
pub struct Space {
    z: Vec<Vec<C64>>,
    q: Vec<Vec<C64>>,
}

impl Space {
    /// Orthogonalise (z, u = C z) against the space (classical Gram-Schmidt twice, the same
    /// combination applied to z) and add it normalised, unless it is dependent (DROP).
    fn add(&mut self, mut z: Vec<C64>, mut u: Vec<C64>) -> bool {
        let before = norm(&u);
        if before == 0.0 || !before.is_finite() {
            return false;
        }
        let mut total = vec![C64::new(0.0, 0.0); self.q.len()];
        for _ in 0..2 {
            let h = inners(&self.q, &u);
            subtract(&mut u, &self.q, &h);
            total.iter_mut().zip(&h).for_each(|(t, hk)| *t += hk);
        }
        let after = norm(&u);
        if after <= DROP * before {
            return false;
        }
        subtract(&mut z, &self.z, &total);
        z.iter_mut().chain(u.iter_mut()).for_each(|a| *a /= after);
        self.z.push(z);
        self.q.push(u);
        true
    }

    /// The deflated direction of v: Z Q^H v + M^-1 (v - Q Q^H v), returned as the part
    /// Z Q^H v and the rest v - Q Q^H v (which the caller preconditions).
    fn deflate(&self, v: &[C64]) -> (Vec<C64>, Vec<C64>) {
        let h = inners(&self.q, v);
        let mut rest = v.to_vec();
        subtract(&mut rest, &self.q, &h);
        let mut known = vec![C64::new(0.0, 0.0); v.len()];
        let minus: Vec<C64> = h.iter().map(|x| -x).collect();
        subtract(&mut known, &self.z, &minus);
        (known, rest)
    }
}

/// One column: its answer, its residual and the norm of its right-hand side.
struct Column {
    x: Vec<C64>,
    r: Vec<C64>,
    w_norm: f64,
}

impl Column {
    fn done(&self) -> bool {
        norm(&self.r) <= GMRES_TOL * self.w_norm
    }

    /// Take the newest pair of the space: alpha = q^H r, x += alpha z, r -= alpha q.
    fn take(&mut self, z: &[C64], q: &[C64]) {
        let alpha = inner(q, &self.r);
        self.x.iter_mut().zip(z).for_each(|(a, b)| *a += alpha * b);
        self.r.iter_mut().zip(q).for_each(|(a, b)| *a -= alpha * b);
    }
}

/// The outcome of `block_rows`: the answer (None when some column is not within GMRES_TOL
/// after the cap, or the explicit residual still misses 10 GMRES_TOL after REPLACEMENTS
/// replacements), the passes over C(s) for search directions, and the space (for the next
/// point's deflation).
pub struct BlockSolve {
    pub x: Option<Mat<C64>>,
    pub passes: usize,
    pub space: Space,
}

/// Solve C X = W, C row-major at `sbar`, by block flexible GCR preconditioned with `pre`
/// (module doc), the space seeded with `seeds` (any vectors of length N; dependent ones are
/// dropped) and the directions deflated by `previous` (another point's space), at most
/// `max_iter` passes.
#[allow(clippy::too_many_arguments)]
pub fn block_rows(
    rows: &[C64],
    n: usize,
    w: &Mat<C64>,
    pre: &SteadyPreconditioner,
    sbar: C64,
    max_iter: usize,
    seeds: &[Vec<C64>],
    previous: Option<&Space>,
) -> BlockSolve {
    let mut space = Space::default();
    if pre.n() != n || w.nrows() != n || rows.len() != n * n {
        return BlockSolve {
            x: None,
            passes: 0,
            space,
        };
    }
    let phases = pre.phases(sbar);
    let mut cols: Vec<Column> = (0..w.ncols())
        .map(|j| {
            let r: Vec<C64> = w.col(j).iter().copied().collect();
            Column {
                x: vec![C64::new(0.0, 0.0); n],
                w_norm: norm(&r),
                r,
            }
        })
        .collect();
    let mut pending: Vec<Vec<C64>> = seeds.iter().filter(|s| s.len() == n).cloned().collect();
    let mut passes = 0;
    for replaced in 0..=REPLACEMENTS {
        loop {
            let open: Vec<&Column> = cols.iter().filter(|c| !c.done()).collect();
            if open.is_empty() {
                break;
            }
            if passes == max_iter {
                return BlockSolve {
                    x: None,
                    passes,
                    space,
                };
            }
            passes += 1;
            let v: Vec<Vec<C64>> = open
                .iter()
                .map(|c| {
                    let s = norm(&c.r);
                    c.r.iter().map(|a| a / s).collect()
                })
                .collect();
            let mut z = std::mem::take(&mut pending);
            z.extend(directions(pre, &phases, &v, previous));
            let az = rows_times(rows, n, &z);
            for (zk, uk) in z.into_iter().zip(az) {
                if space.add(zk, uk) {
                    let (zs, qs) = (&space.z[space.z.len() - 1], &space.q[space.q.len() - 1]);
                    cols.par_iter_mut().for_each(|c| c.take(zs, qs));
                }
            }
        }
        // the explicit residual: accept, or replace the updated residuals by it and go on
        let x: Vec<Vec<C64>> = cols.iter().map(|c| c.x.clone()).collect();
        let cx = rows_times(rows, n, &x);
        let mut ok = true;
        for (j, (c, cj)) in cols.iter_mut().zip(&cx).enumerate() {
            c.r = w.col(j).iter().zip(cj).map(|(a, b)| a - b).collect();
            let r = norm(&c.r);
            ok &= r.is_finite() && r <= 10.0 * GMRES_TOL * c.w_norm;
        }
        if ok {
            return BlockSolve {
                x: Some(Mat::from_fn(n, x.len(), |i, j| x[j][i])),
                passes,
                space,
            };
        }
        if replaced == REPLACEMENTS || cols.iter().any(|c| !norm(&c.r).is_finite()) {
            break;
        }
        // the true residuals against the space: x += Z Q^H r, r -= Q Q^H r
        for c in cols.iter_mut() {
            for (zk, qk) in space.z.iter().zip(&space.q) {
                c.take(zk, qk);
            }
        }
    }
    BlockSolve {
        x: None,
        passes,
        space,
    }
}

/// Times the updated residuals may be replaced by the explicit ones (`block_rows`). The pairs
/// (z, C z) carry the rounding of their orthogonalisation, larger for a direction that was
/// nearly dependent on the space, so the updated residual can stray from the true one by
/// more than GMRES_TOL; after a replacement the corrections are small and so is their error.
const REPLACEMENTS: usize = 2;

/// The search directions of the normalised residuals v: M^-1 v, or deflated by the previous
/// point's space (module doc).
fn directions(
    pre: &SteadyPreconditioner,
    phases: &(Vec<C64>, Vec<C64>),
    v: &[Vec<C64>],
    previous: Option<&Space>,
) -> Vec<Vec<C64>> {
    match previous.filter(|s| !s.q.is_empty() && s.q[0].len() == pre.n()) {
        None => pre.apply(phases, v),
        Some(old) => {
            let (known, rest): (Vec<_>, Vec<_>) = v.iter().map(|vj| old.deflate(vj)).unzip();
            pre.apply(phases, &rest)
                .into_iter()
                .zip(known)
                .map(|(a, b)| a.iter().zip(&b).map(|(x, y)| x + y).collect())
                .collect()
        }
    }
}

/// Most solved points `Recycle` keeps, and most of them one extrapolation uses.
const HISTORY: usize = 8;
const EXTRAPOLATION_POINTS: usize = 5;
/// Largest sum of |Lagrange weights| an extrapolation may have (nodes far from the point
/// relative to their spread amplify their rounding); beyond it fewer, nearer nodes are used.
const WEIGHT_LIMIT: f64 = 100.0;

/// What the points of one sequence leave for the next ones (`GafEngine::q_points`): the
/// answers of the last HISTORY points and the last point's search space. A sequence is solved
/// in a fixed order, so its answers depend only on its points.
#[derive(Default)]
pub struct Recycle {
    answers: Vec<(C64, Vec<Vec<C64>>)>,
    space: Option<Space>,
}

impl Recycle {
    /// Each column's answer at `sbar` extrapolated (Lagrange in the complex s_bar) from the
    /// nearest kept answers with `m` columns (at most EXTRAPOLATION_POINTS, fewer while the
    /// weights exceed WEIGHT_LIMIT); empty when none is kept.
    pub(super) fn seeds(&self, sbar: C64, m: usize) -> Vec<Vec<C64>> {
        let mut sorted: Vec<&(C64, Vec<Vec<C64>>)> =
            self.answers.iter().filter(|a| a.1.len() == m).collect();
        // nearest first, equal distances in the order kept; each node once
        sorted.sort_by(|a, b| (a.0 - sbar).norm().total_cmp(&(b.0 - sbar).norm()));
        let mut near: Vec<&(C64, Vec<Vec<C64>>)> = Vec::with_capacity(sorted.len());
        for a in sorted {
            if near.iter().all(|b| b.0 != a.0) {
                near.push(a);
            }
        }
        let mut l = near.len().min(EXTRAPOLATION_POINTS);
        while l > 0 {
            let nodes: Vec<C64> = near[..l].iter().map(|a| a.0).collect();
            let w = lagrange_weights(&nodes, sbar);
            if l == 1 || w.iter().map(|x| x.norm()).sum::<f64>() <= WEIGHT_LIMIT {
                // (the sum is NaN, so not within the limit, for non-finite weights)
                return (0..m)
                    .map(|j| {
                        let mut y = vec![C64::new(0.0, 0.0); near[0].1[j].len()];
                        for (a, wa) in near[..l].iter().zip(&w) {
                            y.iter_mut().zip(&a.1[j]).for_each(|(s, v)| *s += wa * v);
                        }
                        y
                    })
                    .collect();
            }
            l -= 1;
        }
        Vec::new()
    }

    /// The last point's space.
    pub(super) fn space(&self) -> Option<&Space> {
        self.space.as_ref()
    }

    /// Keep the answer of `sbar` and the space of its solve (None: solved by the LU).
    pub fn keep(&mut self, sbar: C64, x: &Mat<C64>, space: Option<Space>) {
        let cols = (0..x.ncols())
            .map(|j| x.col(j).iter().copied().collect())
            .collect();
        self.answers.push((sbar, cols));
        if self.answers.len() > HISTORY {
            self.answers.remove(0);
        }
        self.space = space;
    }
}

/// Lagrange weights of the distinct nodes t_a at t: prod_{b != a} (t - t_b) / (t_a - t_b).
fn lagrange_weights(nodes: &[C64], t: C64) -> Vec<C64> {
    (0..nodes.len())
        .map(|a| {
            nodes
                .iter()
                .enumerate()
                .filter(|&(b, _)| b != a)
                .map(|(_, &tb)| (t - tb) / (nodes[a] - tb))
                .product()
        })
        .collect()
}
