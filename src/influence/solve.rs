//! Dense solves of the influence systems C X = W (several right-hand sides at once).
//!
//! High level: `solve_real`, `solve_complex`, `solve_complex_rows` (C row-major, as the
//! unsteady assembly writes it) use a single-precision LU with double-precision iterative
//! refinement, the scheme of LAPACK's dsgesv / zcgesv, and fall back to the double-precision
//! LU (`*_f64`, also public) when the refinement does not converge. Lower layer: `refine`,
//! generic over the working type through `Mixed`.
//!
//! Why: the LU is the O(N^3) part of a Q(s) point. A single-precision LU moves half the bytes
//! and fits twice as many numbers in a SIMD register; `splane bench` prints its cost against the
//! double-precision one. Refinement computes the residual W - C x with the double-precision C,
//! so the answer has the accuracy of a double-precision solve (backward error about eps_64):
//! the step x <- x + LU32^{-1} r contracts the error by about cond(C) eps_32, i.e. it converges
//! while cond(C) is well below 1/eps_32 = 1.7e7. Influence matrices of panel methods are far
//! from that (the diagonal dominates); the tests check an ill-conditioned matrix falls back.
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, inverse, solve};
use faer::perm::PermRef;
use faer::{get_global_parallelism, Mat, MatMut, MatRef};
use rayon::prelude::*;
use std::sync::Mutex;

use super::linalg_pool;
use crate::error::{input, Result};
use crate::C64;

/// Smallest N solved in mixed precision. Below it the LU is a small part of a Q point and the
/// measured gain was within the noise (N = 250 and 490: equal within 20 %, one run each way;
/// N = 1000: 20 % faster; N = 4000: 2.3 times), so small systems keep the plain
/// double-precision LU and its bitwise results.
pub const MIXED_MIN_N: usize = 800;

/// Refinement steps before the fallback (dsgesv / zcgesv: ITERMAX = 30; the influence
/// matrices of the tests need 1-3).
const REFINE_MAX: usize = 30;

/// P A = L U by partial pivoting, L and U packed in the column-major buffer A was copied into
/// (faer's lower layer, `lu_in_place`). The high-level `partial_piv_lu` copies A on one thread
/// and then moves U into a second matrix: more N^2 allocations, and fresh memory is expensive
/// here (its page faults cost about five times a pass over the same bytes: 0.1 s per 128 MB),
/// so the one copy made here is filled by all threads (`par_copy`).
pub struct PackedLu<T> {
    lu: Vec<T>,
    n: usize,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl<T: faer::traits::ComplexField + bytemuck::Zeroable + Copy + Send + Sync> PackedLu<T> {
    /// Factor a copy of the square matrix `a`.
    pub fn factor(a: MatRef<T>) -> PackedLu<T> {
        PackedLu::factor_buffer(par_copy(a, |z| z), a.nrows())
    }

    /// Factor the n x n matrix held column-major in `lu`, in place.
    pub fn factor_buffer(mut lu: Vec<T>, n: usize) -> PackedLu<T> {
        assert_eq!(
            lu.len(),
            n * n,
            "PackedLu: buffer of {} for n = {n}",
            lu.len()
        );
        let par = get_global_parallelism();
        let (mut fwd, mut bwd) = (vec![0usize; n], vec![0usize; n]);
        let req = factor::lu_in_place_scratch::<usize, T>(n, n, par, Default::default());
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut lu, n, n),
            &mut fwd,
            &mut bwd,
            par,
            MemStack::new(&mut MemBuffer::new(req)),
            Default::default(),
        );
        PackedLu { lu, n, fwd, bwd }
    }

    /// The buffer holding the factors, for reuse.
    pub fn into_buffer(self) -> Vec<T> {
        self.lu
    }

    /// Overwrite `rhs` with op(A)^-1 rhs, op(A) = A^T if `transpose` else A.
    pub fn solve_in_place(&self, transpose: bool, rhs: MatMut<T>) {
        let n = self.n;
        let par = get_global_parallelism();
        let perm = PermRef::new_checked(&self.fwd, &self.bwd, n);
        let req = solve::solve_in_place_scratch::<usize, T>(n, rhs.ncols(), par);
        let mut buf = MemBuffer::new(req);
        let stack = MemStack::new(&mut buf);
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        if transpose {
            solve::solve_transpose_in_place(lu, lu, perm, rhs, par, stack);
        } else {
            solve::solve_in_place(lu, lu, perm, rhs, par, stack);
        }
    }
}

impl<T: faer::traits::ComplexField + bytemuck::Zeroable + Copy + Send + Sync> PackedLu<T> {
    /// A^-1, column-major: (L U)^-1 by faer's `partial_pivoting::inverse` (the two triangular
    /// inverses and their product, 4/3 N^3 operations beyond the factorization), then the
    /// column permutation. For a matrix applied many times to a few vectors: one product with
    /// it is about three times faster than the two triangular solves (`SteadyPreconditioner`).
    pub fn inverse(&self) -> Mat<T> {
        let n = self.n;
        let par = get_global_parallelism();
        let perm = PermRef::new_checked(&self.fwd, &self.bwd, n);
        let mut out = Mat::<T>::zeros(n, n);
        let mut buf = MemBuffer::new(inverse::inverse_scratch::<usize, T>(n, par));
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        inverse::inverse(out.as_mut(), lu, lu, perm, par, MemStack::new(&mut buf));
        out
    }
}

/// a^T of a square matrix as a column-major buffer, by 64 x 64 blocks (each block's rows and
/// columns stay in cache), output columns in parallel. (faer's `transpose().to_owned()` took
/// 0.33 s at N = 4000, a third of the inverse it followed.)
pub fn transpose<T: Copy + Send + Sync + bytemuck::Zeroable>(a: &Mat<T>) -> Vec<T> {
    const B: usize = 64;
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "transpose: square matrices only");
    let mut out = bytemuck::zeroed_vec::<T>(n * n);
    if n > 0 {
        out.par_chunks_mut(B * n).enumerate().for_each(|(jb, dst)| {
            let j0 = jb * B;
            let nj = dst.len() / n;
            for i0 in (0..n).step_by(B) {
                for dj in 0..nj {
                    // out[i, j0 + dj] = a[j0 + dj, i] for i in the row block
                    let col = &mut dst[dj * n + i0..dj * n + (i0 + B).min(n)];
                    for (di, d) in col.iter_mut().enumerate() {
                        *d = a[(j0 + dj, i0 + di)];
                    }
                }
            }
        });
    }
    out
}

/// Column-major, contiguous copy of `a` with `f` applied to every entry, columns filled in
/// parallel: the fresh buffer (zeroed by the allocator, so not yet touched) is faulted in by
/// every thread. One thread spent 0.13-0.23 s converting a 4000 x 4000 C(s) to single
/// precision, most of it in page faults.
pub fn par_copy<T, U>(a: MatRef<T>, f: impl Fn(T) -> U + Sync) -> Vec<U>
where
    T: Copy + Sync,
    U: bytemuck::Zeroable + Send,
{
    let m = a.nrows();
    let mut out = bytemuck::zeroed_vec::<U>(m * a.ncols());
    if m > 0 {
        out.par_chunks_mut(m).enumerate().for_each(|(j, dst)| {
            for (d, &z) in dst.iter_mut().zip(a.col(j).iter()) {
                *d = f(z);
            }
        });
    }
    out
}

/// A double-precision working type and its single-precision partner.
pub trait Mixed: faer::traits::ComplexField + bytemuck::Zeroable + Copy + Send + Sync {
    type Low: faer::traits::ComplexField + bytemuck::Zeroable + Copy + Send + Sync + 'static;
    fn low(self) -> Self::Low;
    fn high(l: Self::Low) -> Self;
    /// |z|, by sqrt (not hypot: this runs N^2 times)
    fn modulus(self) -> f64;
    fn finite(self) -> bool;
    fn finite_low(l: Self::Low) -> bool;
    fn minus_one() -> Self;
    /// The spare single-precision buffer of this type (`low_copy`, `refine`).
    fn spare_low() -> &'static Mutex<Option<Vec<Self::Low>>>;
}

/// The last single-precision LU buffer of each type, for the next `refine`: a fresh 128 MB
/// copy (complex, N = 4000) is faulted in page by page, about 0.1 s, every Q point solved by
/// the LU and every steady solve (64 MB). One per type is kept (up to 128 + 64 MB at
/// N = 4000; a point solved alongside allocates its own).
static SPARE_F32: Mutex<Option<Vec<f32>>> = Mutex::new(None);
static SPARE_C32: Mutex<Option<Vec<num_complex::Complex<f32>>>> = Mutex::new(None);

/// Take the spare buffer of type T::Low if it holds exactly `len` entries (a buffer of
/// another size is dropped).
fn take_spare<T: Mixed>(len: usize) -> Option<Vec<T::Low>> {
    let spare = T::spare_low()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .take()?;
    (spare.len() == len).then_some(spare)
}

/// Keep `buf` as the spare of its type.
fn keep_spare<T: Mixed>(buf: Vec<T::Low>) {
    *T::spare_low().lock().unwrap_or_else(|e| e.into_inner()) = Some(buf);
}

impl Mixed for f64 {
    type Low = f32;
    fn low(self) -> f32 {
        self as f32
    }
    fn high(l: f32) -> f64 {
        l as f64
    }
    fn modulus(self) -> f64 {
        self.abs()
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn finite_low(l: f32) -> bool {
        l.is_finite()
    }
    fn minus_one() -> f64 {
        -1.0
    }
    fn spare_low() -> &'static Mutex<Option<Vec<f32>>> {
        &SPARE_F32
    }
}

impl Mixed for C64 {
    type Low = num_complex::Complex<f32>;
    fn low(self) -> Self::Low {
        num_complex::Complex::new(self.re as f32, self.im as f32)
    }
    fn high(l: Self::Low) -> C64 {
        C64::new(l.re as f64, l.im as f64)
    }
    fn modulus(self) -> f64 {
        (self.re * self.re + self.im * self.im).sqrt()
    }
    fn finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
    fn finite_low(l: Self::Low) -> bool {
        l.re.is_finite() && l.im.is_finite()
    }
    fn minus_one() -> C64 {
        C64::new(-1.0, 0.0)
    }
    fn spare_low() -> &'static Mutex<Option<Vec<Self::Low>>> {
        &SPARE_C32
    }
}

/// Solve op(A) X = W, op(A) = A^T if `transpose` else A, A column-major (contiguous
/// columns), by a single-precision LU of A and double-precision refinement (module doc).
/// Stops as dsgesv / zcgesv do, when every column has ||r||_inf <= ||x||_inf ||A||_inf eps
/// sqrt(N); None when that is not reached within REFINE_MAX steps, when a step fails to halve
/// the worst column's residual (the refinement stalls: cond(A) eps_32 is near 1), or when single
/// precision over- or underflows. Runs on the calling thread pool.
pub fn refine<T: Mixed>(a: MatRef<T>, transpose: bool, w: &Mat<T>) -> Option<Mat<T>> {
    let n = a.nrows();
    if n == 0 || n != a.ncols() || a.row_stride() != 1 {
        return None;
    }
    // (callers skip N < MIXED_MIN_N; `refine` itself takes any N)
    let (a32, col_sums) = low_copy(a)?;
    let lu = PackedLu::factor_buffer(a32, n);
    let x = refine_with(a, transpose, w, &lu, col_sums);
    keep_spare::<T>(lu.into_buffer());
    x
}

/// The refinement loop of `refine` with A's single-precision LU and column sums.
fn refine_with<T: Mixed>(
    a: MatRef<T>,
    transpose: bool,
    w: &Mat<T>,
    lu: &PackedLu<T::Low>,
    col_sums: Vec<f64>,
) -> Option<Mat<T>> {
    let n = a.nrows();
    // ||op(A)||_inf: the rows of A^T are the columns of A
    let norm = if transpose {
        col_sums.into_iter().fold(0.0, f64::max)
    } else {
        max_row_sum(a)
    };
    let cte = norm * f64::EPSILON * (n as f64).sqrt();
    let solve32 = |r: &Mat<T>| {
        let mut d = Mat::<T::Low>::from_fn(n, r.ncols(), |i, j| r[(i, j)].low());
        lu.solve_in_place(transpose, d.as_mut());
        Mat::<T>::from_fn(n, r.ncols(), |i, j| T::high(d[(i, j)]))
    };
    let op = if transpose { a.transpose() } else { a };
    let mut x = solve32(w);
    let mut last = f64::INFINITY;
    for _ in 0..REFINE_MAX {
        // r = W - op(A) x in double precision
        let mut r = w.clone();
        faer::linalg::matmul::matmul(
            r.as_mut(),
            faer::Accum::Add,
            op,
            x.as_ref(),
            T::minus_one(),
            get_global_parallelism(),
        );
        let worst = worst_residual(&x, &r, cte);
        if worst <= 1.0 {
            return Some(x);
        }
        // each step shrinks the residual by about cond(A) eps_32; stalling (or NaN) ends here
        if worst.is_nan() || worst >= 0.5 * last {
            return None;
        }
        last = worst;
        x += solve32(&r);
    }
    None
}

/// The single-precision copy of A (column-major, contiguous, filled in parallel as in
/// `par_copy`, into the spare buffer when it has A's size: every entry is written) and A's
/// column sums of |a_ij|, in one pass over A; None when an entry is beyond single precision's
/// range.
fn low_copy<T: Mixed>(a: MatRef<T>) -> Option<(Vec<T::Low>, Vec<f64>)> {
    let m = a.nrows();
    if m == 0 {
        return Some((vec![], vec![0.0; a.ncols()]));
    }
    let len = m * a.ncols();
    let mut low = take_spare::<T>(len).unwrap_or_else(|| bytemuck::zeroed_vec::<T::Low>(len));
    let mut sums = vec![0.0; a.ncols()];
    let finite = low
        .par_chunks_mut(m)
        .zip(sums.par_iter_mut())
        .enumerate()
        .all(|(j, (dst, sum))| {
            let mut ok = true;
            for (d, &z) in dst.iter_mut().zip(a.col(j).iter()) {
                *d = z.low();
                ok &= T::finite_low(*d);
                *sum += z.modulus();
            }
            ok
        });
    finite.then_some((low, sums))
}

/// ||A||_inf, the largest row sum of |a_ij|, by columns in parallel.
fn max_row_sum<T: Mixed>(a: MatRef<T>) -> f64 {
    let n = a.nrows();
    let add_col = |mut sums: Vec<f64>, j: usize| {
        for (s, z) in sums.iter_mut().zip(a.col(j).iter()) {
            *s += z.modulus();
        }
        sums
    };
    let add = |mut x: Vec<f64>, y: Vec<f64>| {
        x.iter_mut().zip(&y).for_each(|(a, b)| *a += b);
        x
    };
    (0..a.ncols())
        .into_par_iter()
        .fold(|| vec![0.0; n], add_col)
        .reduce(|| vec![0.0; n], add)
        .into_iter()
        .fold(0.0, f64::max)
}

/// Max over columns of ||r_j||_inf / (||x_j||_inf cte) (infinite when x is not finite).
fn worst_residual<T: Mixed>(x: &Mat<T>, r: &Mat<T>, cte: f64) -> f64 {
    (0..x.ncols())
        .map(|j| {
            if !x.col(j).iter().all(|z| z.finite()) {
                return f64::INFINITY;
            }
            let xn = x.col(j).iter().map(|z| z.modulus()).fold(0.0, f64::max);
            let rn = r.col(j).iter().map(|z| z.modulus()).fold(0.0, f64::max);
            if rn == 0.0 {
                0.0
            } else {
                rn / (xn * cte)
            }
        })
        .fold(0.0, f64::max)
}

/// The error of a solve whose answer is not finite (a singular or overflowing system).
fn check_finite<T: Mixed>(x: Mat<T>, what: &str) -> Result<Mat<T>> {
    if x.col_iter().all(|c| c.iter().all(|z| z.finite())) {
        Ok(x)
    } else {
        Err(input(format!(
            "the {what} is singular: check for coincident or overlapping panels"
        )))
    }
}

/// Solve op(C) X = W (op as in `refine`), C column-major: mixed precision from N =
/// MIXED_MIN_N, else (or when the refinement gives up) the double-precision LU; `what` names
/// the matrix in the singular-system error.
fn solve_with<T: Mixed>(c: MatRef<T>, transpose: bool, w: &Mat<T>, what: &str) -> Result<Mat<T>> {
    if c.nrows() >= MIXED_MIN_N {
        if let Some(x) = linalg_pool().install(|| refine(c, transpose, w)) {
            return Ok(x);
        }
    }
    lu_f64(c, transpose, w, what)
}

/// Solve op(C) X = W (op as in `refine`) by a double-precision partial-pivoting LU of a copy
/// of C as stored (for op = transpose, the LU of C and a transposed solve: no strided copy).
fn lu_f64<T: Mixed>(c: MatRef<T>, transpose: bool, w: &Mat<T>, what: &str) -> Result<Mat<T>> {
    let x = linalg_pool().install(|| {
        let mut x = w.clone();
        PackedLu::factor(c).solve_in_place(transpose, x.as_mut());
        x
    });
    check_finite(x, what)
}

const AIC: &str = "influence matrix";
const STEADY_AIC: &str = "steady influence matrix";

/// Solve C X = W, C given row-major (row = receiver): mixed precision (module doc) from
/// N = MIXED_MIN_N. The column-major reading of row-major C is C^T, so no copy is made.
pub fn solve_complex_rows(rows: &[C64], n: usize, w: &Mat<C64>) -> Result<Mat<C64>> {
    solve_with(MatRef::from_column_major_slice(rows, n, n), true, w, AIC)
}

/// Solve C X = W, C row-major, by the double-precision LU only.
pub fn solve_complex_rows_f64(rows: &[C64], n: usize, w: &Mat<C64>) -> Result<Mat<C64>> {
    lu_f64(MatRef::from_column_major_slice(rows, n, n), true, w, AIC)
}

/// Solve C X = W: mixed precision from N = MIXED_MIN_N.
pub fn solve_complex(c: Mat<C64>, w: &Mat<C64>) -> Result<Mat<C64>> {
    solve_with(c.as_ref(), false, w, AIC)
}

/// Solve C X = W by the double-precision LU only.
pub fn solve_complex_f64(c: Mat<C64>, w: &Mat<C64>) -> Result<Mat<C64>> {
    lu_f64(c.as_ref(), false, w, AIC)
}

/// Solve the real system C X = W, C row-major (`SteadyAic::steady_rows`): mixed precision
/// from N = MIXED_MIN_N, no copy of C beyond the LU's own.
pub fn solve_real_rows(rows: &[f64], n: usize, w: &Mat<f64>) -> Result<Mat<f64>> {
    solve_with(
        MatRef::from_column_major_slice(rows, n, n),
        true,
        w,
        STEADY_AIC,
    )
}

/// Solve the real system C X = W, C row-major, by the double-precision LU only.
pub fn solve_real_rows_f64(rows: &[f64], n: usize, w: &Mat<f64>) -> Result<Mat<f64>> {
    lu_f64(
        MatRef::from_column_major_slice(rows, n, n),
        true,
        w,
        STEADY_AIC,
    )
}

/// Solve the real system C X = W: mixed precision from N = MIXED_MIN_N.
pub fn solve_real(c: Mat<f64>, w: &Mat<f64>) -> Result<Mat<f64>> {
    solve_with(c.as_ref(), false, w, STEADY_AIC)
}

/// Solve the real system C X = W by the double-precision LU only.
pub fn solve_real_f64(c: Mat<f64>, w: &Mat<f64>) -> Result<Mat<f64>> {
    lu_f64(c.as_ref(), false, w, STEADY_AIC)
}

#[cfg(test)]
pub(crate) mod tests;
