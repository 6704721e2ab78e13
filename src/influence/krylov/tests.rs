use super::policy::GMRES_SHARE;
use super::product::{rows_times_with, Kernel};
use super::*;
use crate::gaf::GafEngine;
use crate::geometry::Case;
use crate::influence::Factor;
use crate::linalg::solve_complex_rows;
use crate::linalg::tests::rel;
use crate::C64;
use faer::Mat;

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

/// Uniform numbers in [-0.5, 0.5) from a 64-bit linear congruential generator: the same
/// test matrices on every run.
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// The tiled, vectorized block product against the plain sum, by each build of the inner
/// sums this processor can run (AVX2, plain), on sizes that are not multiples of the lanes,
/// the tile, the row groups or the column pairs (n = 603: rows of 1206 reals, two tiles, the
/// second with a tail of 6; 1, 2 and 3 columns).
#[test]
fn rows_times_matches_plain_product() {
    let mut next = uniform(1);
    let mut kernels = vec![Kernel::Plain];
    if crate::simd::avx2_fma() {
        kernels.push(Kernel::Avx2);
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

/// The iterative solve gives the LU's answer (to 1e-10 relative; GMRES_TOL is on the
/// residual) on meshes with image groups (ground effect), a pylon, a duct with vane, the
/// Table 1 wing and a supersonic wing, in both half planes, within 40 passes.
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
        let s = block_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER, &[], None);
        let its = s.passes;
        let x = s.x.unwrap();
        let lu = solve_complex_rows(&rows, n, &w).unwrap();
        let d = rel(&x, &lu);
        assert!(d < 1e-10 && its <= 40, "{file}: {its} passes, {d:.2e}");
    }
}

/// A zero right-hand side gives zero (its column takes no step); too few passes give None
/// (the caller's fallback), as does a preconditioner of another size.
#[test]
fn gmres_columns_and_giving_up() {
    let eng = engine("rect_ar4.json", None);
    let n = eng.aic.n;
    let sb = C64::new(0.0, 0.8) / eng.b();
    let rows = eng.aic.unsteady_rows(sb, Factor::Direct).unwrap();
    let mut w = eng.normalwash(sb);
    w.col_mut(1).fill(C64::new(0.0, 0.0));
    let pre = SteadyPreconditioner::new(&eng.aic).unwrap();
    let solve = |pre: &SteadyPreconditioner, cap| block_rows(&rows, n, &w, pre, sb, cap, &[], None);
    let x = solve(&pre, GMRES_MAX_ITER).x.unwrap();
    assert!(x.col(1).iter().all(|z| *z == C64::new(0.0, 0.0)));
    assert!(rel(&x, &solve_complex_rows(&rows, n, &w).unwrap()) < 1e-10);
    assert!(solve(&pre, 2).x.is_none());
    let other = SteadyPreconditioner::new(&engine("swept_wing.json", None).aic).unwrap();
    assert!(solve(&other, GMRES_MAX_ITER).x.is_none());
}

/// Recycling along a ray (`Recycle`: seeds extrapolated from the points before, directions
/// deflated by the previous point's space) keeps every answer within 1e-10 of the LU's and
/// takes fewer passes than solving each point alone: on the 1980-panel wing with three modes,
/// twelve points p = 0.08 k i (C(s) from the ray's table).
#[test]
fn recycling_along_a_ray_keeps_the_answer_and_saves_passes() {
    let eng = engine_from(&three_mode_wing(), "wing-1980");
    let n = eng.aic.n;
    let pre = SteadyPreconditioner::new(&eng.aic).unwrap();
    let table = eng.table_for(C64::new(0.0, 0.96), 0.96).unwrap();
    let mut rec = Recycle::default();
    let (mut alone, mut recycled) = (0, 0);
    for k in 1..=12 {
        let sb = C64::new(0.0, 0.08 * k as f64) / eng.b();
        let rows = eng.aic.unsteady_rows(sb, Factor::Table(&table)).unwrap();
        let w = eng.normalwash(sb);
        let lu = solve_complex_rows(&rows, n, &w).unwrap();
        let one = block_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER, &[], None);
        let seeds = rec.seeds(sb, w.ncols());
        assert_eq!(seeds.len(), if k == 1 { 0 } else { w.ncols() });
        let s = block_rows(&rows, n, &w, &pre, sb, GMRES_MAX_ITER, &seeds, rec.space());
        let x = s.x.unwrap();
        let d = rel(&x, &lu);
        assert!(
            d < 1e-10,
            "point {k}: recycled answer off the LU's by {d:.2e}"
        );
        assert!(rel(&one.x.unwrap(), &lu) < 1e-10);
        alone += one.passes;
        recycled += s.passes;
        rec.keep(sb, &x, Some(s.space));
    }
    eprintln!("{recycled} passes recycled against {alone} alone");
    assert!(
        (recycled as f64) < 0.8 * alone as f64,
        "{recycled} passes recycled against {alone} alone"
    );
}

fn three_mode_wing() -> String {
    WING_1980.replace(
        r#""modes": [{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}]"#,
        r#""modes": [{"name": "heave", "kind": "heave"},
            {"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]},
            {"name": "bend", "kind": "polynomial", "direction": [0, 0, 1],
             "terms": [{"c": 1, "x": 0, "y": 2, "z": 0}]}]"#,
    )
}

/// The seeds are the Lagrange extrapolation in s_bar of the kept answers: exact for answers
/// that are polynomials of degree below the number of nodes (here cubic, five nodes, complex
/// nodes off a line); the nearest distinct nodes are used, repeated points once; with the
/// nodes far beyond their spread (weights above WEIGHT_LIMIT) fewer nodes are used, down to
/// the nearest answer alone.
#[test]
fn seeds_extrapolate_the_kept_answers() {
    let f = |t: C64, i: usize| (t * t * t) * 0.3 - t * (i as f64) + C64::new(1.0, 2.0 * i as f64);
    let n = 6;
    let mut rec = Recycle::default();
    let nodes = [
        C64::new(0.0, 0.1),
        C64::new(0.05, 0.2),
        C64::new(-0.02, 0.3),
        C64::new(0.01, 0.4),
        C64::new(0.0, 0.5),
        C64::new(0.0, 0.5),
    ];
    for &t in &nodes {
        let x = Mat::from_fn(n, 2, |i, j| f(t, i) * (j + 1) as f64);
        rec.keep(t, &x, None);
    }
    let at = C64::new(0.02, 0.6);
    let s = rec.seeds(at, 2);
    for (j, col) in s.iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            let want = f(at, i) * (j + 1) as f64;
            assert!(
                (v - want).norm() < 1e-12 * want.norm(),
                "{i} {j}: {v} {want}"
            );
        }
    }
    assert!(
        rec.seeds(at, 3).is_empty(),
        "no kept answer has three columns"
    );
    // far away (|p| = 40 against nodes 0.1 apart): two nodes already weigh 791 in all, so
    // the nearest answer alone
    let s = rec.seeds(C64::new(0.0, 40.0), 2);
    for (j, col) in s.iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            assert_eq!(*v, f(C64::new(0.0, 0.5), i) * (j + 1) as f64);
        }
    }
}

/// The preconditioner's product with the single-precision inverse (`inv_times`, the plain
/// build and the AVX2 one when the processor has it) against the sum in double precision, on
/// sizes off the tile, the row group and the 8 lanes (n = 1037: two tiles, the second with a
/// tail of 5; 2 and 6 columns).
#[test]
fn inverse_product_matches_plain_sum() {
    let mut uniform = uniform(7);
    let mut next = || uniform() as f32;
    for (n, m) in [(1037, 2), (1037, 6), (5, 2)] {
        let a: Vec<f32> = (0..n * n).map(|_| next()).collect();
        let b: Vec<Vec<f32>> = (0..m).map(|_| (0..n).map(|_| next()).collect()).collect();
        for avx2 in [false, crate::simd::avx2_fma()] {
            let y = super::preconditioner::inv_times_with(avx2, &a, n, &b);
            for j in 0..m {
                for i in 0..n {
                    let want: f64 = (0..n).map(|k| a[i * n + k] as f64 * b[j][k] as f64).sum();
                    let d = (y[j][i] as f64 - want).abs();
                    assert!(d < 1e-4, "avx2 {avx2} n {n} row {i} column {j}: {d:.1e}");
                }
            }
        }
    }
}

/// The rule: the LU for small meshes and for many right-hand sides at large |p|, GMRES where
/// the expected iterations fit GMRES_SHARE of the budget (capped there); `lu` and `gmres`
/// override it; the budget grows with N and falls with m.
#[test]
fn the_rule_depends_on_n_modes_and_p_only() {
    assert_eq!(choose(Solver::Auto, 250, 1, 0.1), Choice::Lu);
    assert_eq!(choose(Solver::Auto, GMRES_MIN_N - 1, 1, 0.0), Choice::Lu);
    let b = iteration_budget(4000, 4);
    assert_eq!(choose(Solver::Auto, 4000, 4, 0.5), Choice::Gmres(b));
    // the largest |p| GMRES takes at N = 4000 with four modes
    let (e0, slope) = (
        expected_iterations(0.0),
        expected_iterations(1.0) - expected_iterations(0.0),
    );
    let pmax = (GMRES_SHARE * b as f64 - e0) / slope;
    assert_eq!(choose(Solver::Auto, 4000, 4, pmax - 1e-9), Choice::Gmres(b));
    assert_eq!(choose(Solver::Auto, 4000, 4, pmax + 1e-9), Choice::Lu);
    assert_eq!(choose(Solver::Lu, 4000, 1, 0.1), Choice::Lu);
    assert_eq!(
        choose(Solver::Gmres, 10, 20, 5.0),
        Choice::Gmres(GMRES_MAX_ITER)
    );
    assert!(iteration_budget(250, 2) < iteration_budget(1000, 2));
    assert!(iteration_budget(1000, 2) < iteration_budget(4000, 2));
    assert!(iteration_budget(4000, 10) < iteration_budget(4000, 2));
    assert_eq!(iteration_budget(100_000, 1), GMRES_MAX_ITER);
    for s in ["auto", "lu", "gmres"] {
        assert_eq!(Solver::parse(s).unwrap().name(), s);
    }
    assert!(Solver::parse("fast")
        .unwrap_err()
        .to_string()
        .contains("auto"));
}

/// Through the engine: a wing of 1980 panels and one mode is solved by GMRES (the rule takes
/// it) and Q equals the LU's to 1e-10 of max |Q|, on a table point; with `Solver::Lu` the LU
/// is used, and a second engine repeats the GMRES answer bit for bit.
#[test]
fn engine_solves_large_systems_iteratively() {
    let eng = engine_from(WING_1980, "wing-1980");
    assert_eq!(eng.aic.n, 1980);
    let p = C64::new(-0.1, 0.6);
    assert!(matches!(
        choose(Solver::Auto, 1980, 1, p.norm()),
        Choice::Gmres(_)
    ));
    let qi = eng.q_table(p, 1.0).unwrap();
    let r = eng.iterative_record();
    assert!(
        r.solves == 1 && r.fallbacks == 0 && r.iterations > 0 && r.lu == 0,
        "{r:?}"
    );
    eng.set_solver(Solver::Lu);
    let ql = eng.q_table(p, 1.0).unwrap();
    let r = eng.iterative_record();
    assert!(r.solves == 1 && r.lu == 1, "{r:?}");
    let d = (&qi - &ql).iter().map(|z| z.norm()).fold(0.0, f64::max);
    let s = ql.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(d < 1e-10 * s, "{:.2e}", d / s);
    let again = engine_from(WING_1980, "wing-1980").q_table(p, 1.0).unwrap();
    assert!(again == qi, "a second engine differs from the first");
}
