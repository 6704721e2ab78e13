//! The preconditioner of GMRES: C_0 in single precision carrying the wake's convected phase,
//! M = D_r C_0 D_s (module `krylov`), applied through C_0's explicit inverse.
use faer::Mat;
use rayon::prelude::*;

use crate::influence::SteadyAic;
use crate::linalg::{linalg_pool, PackedLu};
use crate::C64;

/// Largest |Re s_bar| |x - x_c| for which the phase factors are used; beyond it they would
/// spread the scaling by more than e^15 and the preconditioner falls back to C_0 alone.
const PHASE_MAX: f64 = 15.0;

/// C_0^-1 in single precision for M^-1, and the x of the receivers and sources.
///
/// M^-1 is applied as one matrix product with the explicit inverse (`inv_times`), never by
/// triangular solves with the LU: a product reads the 4 N^2 bytes of the inverse once for all
/// columns, in parallel over rows with each sum in a fixed order (the same bits on every run),
/// where the triangular solves are sequential in the row order. The inverse costs about two
/// LUs of C_0 once per Mach number.
pub struct SteadyPreconditioner {
    n: usize,
    /// C_0^-1, row-major n x n
    inv: Vec<f32>,
    /// x_i - x_c of the receivers' control points
    x_ctrl: Vec<f64>,
    /// x_j - x_c of the sources' load points
    x_load: Vec<f64>,
}

impl SteadyPreconditioner {
    /// The inverse of the steady influence (image groups summed) from its single-precision LU,
    /// None when it is singular or beyond single precision's range. Single precision is enough
    /// for a preconditioner: its error only costs iterations (flexible GMRES keeps the
    /// preconditioned vectors, so the answer does not depend on the preconditioner being
    /// exactly linear); the answer's accuracy comes from C(s) itself.
    pub fn new(aic: &SteadyAic) -> Option<SteadyPreconditioner> {
        let n = aic.n;
        let rows = aic.steady_rows();
        if n == 0 || !rows.iter().all(|c| (*c as f32).is_finite()) {
            return None;
        }
        let low: Vec<f32> = rows.par_iter().map(|&c| c as f32).collect();
        drop(rows);
        let lu = linalg_pool().install(|| PackedLu::factor_buffer(low, n));
        // a singular C_0 shows as a non-finite solve
        let mut probe = Mat::<f32>::from_fn(n, 1, |i, _| 1.0 + i as f32 / n as f32);
        linalg_pool().install(|| lu.solve_in_place(true, probe.as_mut()));
        if !probe.col(0).iter().all(|v| v.is_finite()) {
            return None;
        }
        // The row-major C_0 read column-major is C_0^T, so the LU's inverse is C_0^-T
        // column-major, i.e. C_0^-1 row-major. (A non-finite inverse would only cost the
        // fallback to the LU: the solver's explicit residual check.)
        let inverse = linalg_pool().install(|| lu.inverse());
        let inv: Vec<f32> = (0..n)
            .flat_map(|j| inverse.col_as_slice(j).to_vec())
            .collect();
        drop(inverse);
        drop(lu);
        let xs: Vec<f64> = aic.ctrl.iter().map(|p| p[0]).collect();
        let xl: Vec<f64> = aic.groups[0].load.iter().map(|p| p[0]).collect();
        let xc = (xs.iter().sum::<f64>() + xl.iter().sum::<f64>()) / (2 * n) as f64;
        Some(SteadyPreconditioner {
            n,
            inv,
            x_ctrl: xs.iter().map(|x| x - xc).collect(),
            x_load: xl.iter().map(|x| x - xc).collect(),
        })
    }

    /// The number of unknowns.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The diagonal phase factors 1 / D_r and 1 / D_s at s_bar (all 1 when PHASE_MAX is
    /// exceeded).
    pub(super) fn phases(&self, sbar: C64) -> (Vec<C64>, Vec<C64>) {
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
    /// all columns as 2 m real columns of one product with C_0^-1.
    pub(super) fn apply(&self, phases: &(Vec<C64>, Vec<C64>), v: &[Vec<C64>]) -> Vec<Vec<C64>> {
        let b: Vec<Vec<f32>> = v
            .iter()
            .flat_map(|col| {
                let z: Vec<C64> = col.iter().zip(&phases.0).map(|(a, d)| a * d).collect();
                [
                    z.iter().map(|c| c.re as f32).collect(),
                    z.iter().map(|c| c.im as f32).collect(),
                ]
            })
            .collect();
        let x = inv_times(&self.inv, self.n, &b);
        x.chunks(2)
            .map(|pair| {
                (0..self.n)
                    .map(|i| C64::new(pair[0][i] as f64, pair[1][i] as f64) * phases.1[i])
                    .collect()
            })
            .collect()
    }
}

/// Rows of the inverse read together, and reals per tile of a row (GROUP tiles, 16 KB, stay
/// in the first-level cache while every pair of columns passes over them).
const GROUP: usize = 4;
const TILE: usize = 1024;

/// y_j = A b_j for an even number of real columns b_j, A row-major n x n in single
/// precision: parallel over groups of rows, each sum in a fixed order (8 lanes, then the
/// lanes in order).
pub(super) fn inv_times(a: &[f32], n: usize, b: &[Vec<f32>]) -> Vec<Vec<f32>> {
    inv_times_with(crate::simd::avx2_fma(), a, n, b)
}

/// `inv_times` by AVX2 + FMA where `avx2` (tests compare it with the plain build).
pub(super) fn inv_times_with(avx2: bool, a: &[f32], n: usize, b: &[Vec<f32>]) -> Vec<Vec<f32>> {
    let m = b.len();
    if m == 0
        || n == 0
        || a.len() != n * n
        || !m.is_multiple_of(2)
        || b.iter().any(|c| c.len() != n)
    {
        return vec![vec![0.0; n]; m];
    }
    let mut y = vec![0.0f32; n * m];
    y.par_chunks_mut(GROUP * m)
        .enumerate()
        .for_each(|(gi, yc)| {
            let r0 = gi * GROUP;
            let nr = yc.len() / m;
            let rows: [&[f32]; GROUP] = std::array::from_fn(|r| {
                let i = (r0 + r.min(nr - 1)) * n;
                &a[i..i + n]
            });
            // per column pair: [column][row] lanes
            let mut acc = vec![[[[0.0f32; 8]; GROUP]; 2]; m / 2];
            for t0 in (0..n).step_by(TILE) {
                let t1 = (t0 + TILE).min(n);
                let tile: [&[f32]; GROUP] = std::array::from_fn(|r| &rows[r][t0..t1]);
                for (acc_j, pair) in acc.iter_mut().zip(b.chunks(2)) {
                    pair_tile(avx2, &tile, [&pair[0][t0..t1], &pair[1][t0..t1]], acc_j);
                }
            }
            for (r, out) in yc.chunks_mut(m).enumerate() {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = acc[k / 2][k % 2][r].iter().sum();
                }
            }
        });
    (0..m)
        .map(|j| (0..n).map(|i| y[i * m + j]).collect())
        .collect()
}

type PairAcc = [[[f32; 8]; GROUP]; 2];

/// One tile of GROUP rows times two columns into the lane sums, by AVX2 + FMA where `avx2`
/// (the processor has them), else plain code.
#[inline]
fn pair_tile(avx2: bool, rows: &[&[f32]; GROUP], cols: [&[f32]; 2], acc: &mut PairAcc) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: the processor has AVX2 and FMA (`avx2`); all slices have one length
        return unsafe { pair_tile_avx2(rows, cols, acc) };
    }
    let _ = avx2;
    pair_tile_plain(rows, cols, acc)
}

/// One tile of GROUP rows times two columns into the lane sums (AVX2 + FMA, 8-wide).
///
/// # Safety
/// The processor has AVX2 and FMA, and every slice has the length of `cols[0]`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn pair_tile_avx2(rows: &[&[f32]; GROUP], cols: [&[f32]; 2], acc: &mut PairAcc) {
    use std::arch::x86_64::*;
    let len = cols[0].len();
    assert!(rows.iter().chain(&cols).all(|s| s.len() == len));
    let full = len - len % 8;
    // SAFETY (all loads and stores): o + 8 <= full <= len for every slice; each accumulator
    // holds 8 f32
    unsafe {
        let mut s: [[__m256; GROUP]; 2] =
            std::array::from_fn(|c| std::array::from_fn(|r| _mm256_loadu_ps(acc[c][r].as_ptr())));
        for o in (0..full).step_by(8) {
            let b0 = _mm256_loadu_ps(cols[0].as_ptr().add(o));
            let b1 = _mm256_loadu_ps(cols[1].as_ptr().add(o));
            for r in 0..GROUP {
                let at = _mm256_loadu_ps(rows[r].as_ptr().add(o));
                s[0][r] = _mm256_fmadd_ps(at, b0, s[0][r]);
                s[1][r] = _mm256_fmadd_ps(at, b1, s[1][r]);
            }
        }
        for c in 0..2 {
            for r in 0..GROUP {
                _mm256_storeu_ps(acc[c][r].as_mut_ptr(), s[c][r]);
            }
        }
    }
    pair_tail(rows, cols, acc, full);
}

/// `pair_tile_avx2` in plain code, the same lanes.
fn pair_tile_plain(rows: &[&[f32]; GROUP], cols: [&[f32]; 2], acc: &mut PairAcc) {
    let full = cols[0].len() - cols[0].len() % 8;
    for (c, col) in cols.iter().enumerate() {
        for (r, row) in rows.iter().enumerate() {
            for o in (0..full).step_by(8) {
                for l in 0..8 {
                    acc[c][r][l] = row[o + l].mul_add(col[o + l], acc[c][r][l]);
                }
            }
        }
    }
    pair_tail(rows, cols, acc, full);
}

/// Entries t >= full of a tile into lanes t - full.
fn pair_tail(rows: &[&[f32]; GROUP], cols: [&[f32]; 2], acc: &mut PairAcc, full: usize) {
    for (c, col) in cols.iter().enumerate() {
        for (r, row) in rows.iter().enumerate() {
            for t in full..col.len() {
                acc[c][r][t - full] = row[t].mul_add(col[t], acc[c][r][t - full]);
            }
        }
    }
}
