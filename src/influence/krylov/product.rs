//! The product C(s) X of the iterative solve: a row-parallel, cache-tiled complex
//! matrix-vector product for several columns at once, with an AVX2 + FMA build of the inner
//! sums chosen at run time.
//!
//! Why this layout: with a handful of columns the product is bound by arithmetic, not by
//! reading C(s) (at N = 4000 one column costs about 8 ms, each further one about 2), so the
//! inner sums must keep the multiply-add units busy. A group of GROUP rows is read in tiles
//! that stay in the first-level cache while every column passes over them; the columns are
//! read in their natural interleaved (re, im) layout, 16 N bytes each, so that all of them
//! stay in the second-level cache, and the swapped (im, re) copy a complex product needs is
//! made in registers. Every y_ij is summed by one thread in a fixed order: the same bits on
//! every run, whatever the number of threads.
use rayon::prelude::*;

use crate::C64;

/// Rows whose tiles are read together (4 x 2 accumulators and three working registers fit
/// AVX2's sixteen).
const GROUP: usize = 4;
/// Reals per tile of a row: GROUP tiles (16 KB) stay in the first-level cache.
const TILE: usize = 512;

/// Lane sums of one (row, column): p over a_t x_t and q over a_t swap(x)_t, lanes
/// (even, odd, even, odd) of t (`finish`).
type Acc = [[f64; 4]; 2];

/// y_j = C x_j for every column x_j, C row-major N x N (`a`, row = receiver).
pub fn rows_times(a: &[C64], n: usize, x: &[Vec<C64>]) -> Vec<Vec<C64>> {
    rows_times_with(Kernel::detect(), a, n, x)
}

/// Which build of the inner sums (`group_tile`) runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Kernel {
    /// AVX2 + FMA intrinsics, 4-wide
    Avx2,
    /// the baseline target's plain body
    Plain,
}

impl Kernel {
    fn detect() -> Kernel {
        if crate::simd::avx2_fma() {
            Kernel::Avx2
        } else {
            Kernel::Plain
        }
    }
}

/// `rows_times` with the given build of the inner sums (tests compare the two).
pub(super) fn rows_times_with(
    kernel: Kernel,
    a: &[C64],
    n: usize,
    x: &[Vec<C64>],
) -> Vec<Vec<C64>> {
    let m = x.len();
    if m == 0 || n == 0 || a.len() != n * n || x.iter().any(|c| c.len() != n) {
        return vec![vec![]; m];
    }
    let flat: &[f64] = bytemuck::cast_slice(a);
    let cols: Vec<&[f64]> = x.iter().map(|c| bytemuck::cast_slice(c)).collect();
    let len = 2 * n;
    let mut y = vec![C64::new(0.0, 0.0); n * m];
    y.par_chunks_mut(GROUP * m)
        .enumerate()
        .for_each(|(gi, yc)| {
            let r0 = gi * GROUP;
            let nr = yc.len() / m;
            // a short last group repeats its last row (its sums are not stored)
            let rows: [&[f64]; GROUP] = std::array::from_fn(|r| {
                let i = (r0 + r.min(nr - 1)) * len;
                &flat[i..i + len]
            });
            let mut acc: Vec<[Acc; GROUP]> = vec![[[[0.0; 4]; 2]; GROUP]; m];
            for t0 in (0..len).step_by(TILE) {
                let t1 = (t0 + TILE).min(len);
                let tile: [&[f64]; GROUP] = std::array::from_fn(|r| &rows[r][t0..t1]);
                for (acc_j, col) in acc.iter_mut().zip(&cols) {
                    group_tile(kernel, &tile, &col[t0..t1], acc_j);
                }
            }
            for (r, out) in yc.chunks_mut(m).enumerate() {
                for (o, acc_j) in out.iter_mut().zip(&acc) {
                    *o = finish(&acc_j[r]);
                }
            }
        });
    (0..m)
        .map(|j| (0..n).map(|i| y[i * m + j]).collect())
        .collect()
}

/// sum a_t x_t = (sum ar xr - ai xi, sum ar xi + ai xr): the real part from the even lanes of
/// p minus its odd lanes, the imaginary part from all lanes of q.
fn finish(acc: &Acc) -> C64 {
    let (p, q) = (acc[0], acc[1]);
    C64::new(p[0] - p[1] + p[2] - p[3], q.iter().sum())
}

/// Add one tile of GROUP rows times one column to the rows' accumulators (all slices of
/// one even length: whole complex numbers).
#[inline]
fn group_tile(kernel: Kernel, rows: &[&[f64]; GROUP], x: &[f64], acc: &mut [Acc; GROUP]) {
    assert!(rows.iter().all(|r| r.len() == x.len()) && x.len().is_multiple_of(2));
    match kernel {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Kernel::detect` chose it, so the processor has AVX2 and FMA; lengths
        // asserted
        Kernel::Avx2 if crate::simd::avx2_fma() => unsafe { group_tile_avx2(rows, x, acc) },
        _ => group_tile_plain(rows, x, acc),
    }
}

/// `group_tile` with AVX2 and FMA intrinsics: the 2 GROUP accumulators stay in registers over
/// the tile; each column load is swapped in-lane once and feeds 2 GROUP multiply-adds.
///
/// # Safety
/// The processor has AVX2 and FMA, and every slice has the length of `x`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn group_tile_avx2(rows: &[&[f64]; GROUP], x: &[f64], acc: &mut [Acc; GROUP]) {
    use std::arch::x86_64::*;
    let len = x.len();
    let full = len - len % 4;
    // SAFETY (all loads and stores): o + 4 <= full <= len for every slice; each accumulator
    // holds 4 f64
    unsafe {
        let mut p: [__m256d; GROUP] = std::array::from_fn(|r| _mm256_loadu_pd(acc[r][0].as_ptr()));
        let mut q: [__m256d; GROUP] = std::array::from_fn(|r| _mm256_loadu_pd(acc[r][1].as_ptr()));
        for o in (0..full).step_by(4) {
            let xv = _mm256_loadu_pd(x.as_ptr().add(o));
            let xs = _mm256_permute_pd(xv, 0b0101);
            for r in 0..GROUP {
                let at = _mm256_loadu_pd(rows[r].as_ptr().add(o));
                p[r] = _mm256_fmadd_pd(at, xv, p[r]);
                q[r] = _mm256_fmadd_pd(at, xs, q[r]);
            }
        }
        for r in 0..GROUP {
            _mm256_storeu_pd(acc[r][0].as_mut_ptr(), p[r]);
            _mm256_storeu_pd(acc[r][1].as_mut_ptr(), q[r]);
        }
    }
    tail(rows, x, acc, full);
}

/// `group_tile` in plain code (the baseline target), the same lanes as the AVX2 build.
fn group_tile_plain(rows: &[&[f64]; GROUP], x: &[f64], acc: &mut [Acc; GROUP]) {
    let full = x.len() - x.len() % 4;
    for (row, a) in rows.iter().zip(acc.iter_mut()) {
        for o in (0..full).step_by(4) {
            for l in 0..4 {
                a[0][l] += row[o + l] * x[o + l];
                a[1][l] += row[o + l] * x[o + (l ^ 1)];
            }
        }
    }
    tail(rows, x, acc, full);
}

/// The last complex entry of a tile whose length is 2 mod 4, into lanes 0 and 1.
#[inline(always)]
fn tail(rows: &[&[f64]; GROUP], x: &[f64], acc: &mut [Acc; GROUP], full: usize) {
    if full < x.len() {
        for (row, a) in rows.iter().zip(acc.iter_mut()) {
            for l in 0..2 {
                a[0][l] += row[full + l] * x[full + l];
                a[1][l] += row[full + l] * x[full + (l ^ 1)];
            }
        }
    }
}
