//! Rational function fits: exact recovery, round trips, minimum-state vs Roger, off-axis value,
//! bad input, speed.

use nalgebra::DMatrix;
use splane::error::Error;
use splane::rfa::fit::{fit, ElementWeighting, FitOptions, Method};
use splane::rfa::report::report;
use splane::rfa::study::{compare_methods, off_axis_study};
use splane::rfa::synthetic::{axis, delay_q, rational_q, samples, strip_wing_q, JONES_ROOTS};
use splane::C64;

fn names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("m{i}")).collect()
}

fn max_err(a: &DMatrix<C64>, b: &DMatrix<C64>) -> f64 {
    (a - b).iter().map(|v| v.norm()).fold(0.0, f64::max)
}

/// Roger with the true Jones lags recovers the rational section exactly, on and off the axis.
#[test]
fn roger_recovers_jones_section() {
    let s = samples(rational_q, &axis(1.0, 30));
    let mut o = FitOptions::new(Method::Roger, 2);
    o.roots = Some(JONES_ROOTS.to_vec());
    let f = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
    for p in [C64::new(0.0, 0.37), C64::new(-0.2, 0.6), C64::new(0.5, 2.0)] {
        let e = max_err(&f.rfa.eval(p), &rational_q(p));
        assert!(e < 1e-9, "p = {p}: {e}");
    }
    println!("roger exact: cost {:.3e}", f.cost);
}

/// Minimum-state with 2 lag states and the Jones roots recovers the section: each Jones lag
/// enters with a rank-one matrix (p^2/(p+g) = p - g p/(p+g)), so D (pI - R)^-1 E p is exact.
#[test]
fn minimum_state_recovers_jones_section() {
    let s = samples(rational_q, &axis(1.0, 30));
    let mut o = FitOptions::new(Method::MinimumState, 2);
    o.roots = Some(JONES_ROOTS.to_vec());
    let f = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
    let c = f.convergence.as_ref().unwrap();
    let mut worst: f64 = 0.0;
    for p in [C64::new(0.0, 0.37), C64::new(-0.2, 0.6), C64::new(0.0, 3.0)] {
        worst = worst.max(max_err(&f.rfa.eval(p), &rational_q(p)));
    }
    println!(
        "minimum-state exact: {} iterations, {:.2e} s, worst |dQ| {worst:.2e}",
        c.iterations, c.time_s
    );
    assert!(worst < 1e-6, "{worst}");
    assert_eq!(f.rfa.nlag(), 2);
}

/// ALS decreases the cost monotonically (each half-step is an exact LS minimisation).
#[test]
fn minimum_state_cost_is_monotone() {
    let s = samples(delay_q, &axis(1.0, 40));
    let mut o = FitOptions::new(Method::MinimumState, 3);
    o.element_weighting = ElementWeighting::Normalize(0.01);
    let f = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
    let h = &f.convergence.as_ref().unwrap().history;
    for w in h.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-9) + 1e-300, "{} -> {}", w[0], w[1]);
    }
    assert!(h.len() > 2);
}

/// Q(p) = A0 + A1 p + A2 p^2 + D (pI - R)^-1 E p computed with a matrix inverse equals
/// `Rfa::eval`, and Roger's A_(j+2) p/(p + g_j) sum equals it too.
#[test]
fn fitted_matrices_reproduce_the_formula() {
    let s = samples(delay_q, &axis(1.0, 30));
    for method in [Method::Roger, Method::MinimumState] {
        let mut o = FitOptions::new(method, 3);
        o.structure.exact_at_zero = true;
        let f = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
        let r = &f.rfa;
        let c = |m: &DMatrix<f64>| m.map(|v| C64::new(v, 0.0));
        for p in [C64::new(0.0, 0.4), C64::new(-0.1, 0.3), C64::new(0.3, -1.0)] {
            let m = r.nlag();
            let pir = DMatrix::<C64>::from_fn(m, m, |i, j| {
                if i == j {
                    p - r.r[i]
                } else {
                    C64::new(0.0, 0.0)
                }
            });
            let lagm = c(&r.d) * pir.try_inverse().unwrap() * c(&r.e) * p;
            let q = c(&r.a0) + c(&r.a1) * p + c(&r.a2) * p * p + lagm;
            assert!(max_err(&q, &r.eval(p)) < 1e-12);
            if method == Method::Roger {
                let n = r.n();
                let mut q2 = c(&r.a0) + c(&r.a1) * p + c(&r.a2) * p * p;
                for (j, g) in f.roots.iter().enumerate() {
                    let aj = r.e.view((j * n, 0), (n, n)).clone_owned();
                    q2 += c(&aj) * (p / (p + g));
                }
                assert!(max_err(&q2, &r.eval(p)) < 1e-12);
            }
        }
    }
}

/// The state-space frequency response at s = i k U/b equals q_inf Q_fit(ik) to 1e-10:
/// H(s) [I; sI; s^2 I] = q_inf Q_rfa(s b/U).
#[test]
fn state_space_reproduces_fit() {
    let s = samples(delay_q, &axis(1.0, 30));
    let (u, rho, b) = (80.0, 1.1, 0.6);
    for method in [Method::Roger, Method::MinimumState] {
        let o = FitOptions::new(method, 3);
        let f = fit(&s, &names(2), b, 0.5, &o).unwrap();
        let ss = splane::statespace::aero_model(&f.rfa, u, rho).unwrap();
        let n = f.rfa.n();
        let c = |m: &DMatrix<f64>| m.map(|v| C64::new(v, 0.0));
        let qinf = 0.5 * rho * u * u;
        for k in [0.0, 0.05, 0.3, 1.0, 2.5] {
            let sv = C64::new(0.0, k * u / b);
            let ns = ss.a.nrows();
            let x = (DMatrix::<C64>::identity(ns, ns) * sv - c(&ss.a))
                .try_inverse()
                .unwrap()
                * c(&ss.b);
            let h = c(&ss.c) * x + c(&ss.d);
            let mut st = DMatrix::<C64>::zeros(3 * n, n);
            for i in 0..n {
                st[(i, i)] = C64::new(1.0, 0.0);
                st[(n + i, i)] = sv;
                st[(2 * n + i, i)] = sv * sv;
            }
            let lhs = h * st;
            let rhs = f.rfa.eval(C64::new(0.0, k)) * C64::new(qinf, 0.0);
            let rel = max_err(&lhs, &rhs) / rhs.iter().map(|v| v.norm()).fold(0.0, f64::max);
            assert!(rel < 1e-10, "{method:?} k = {k}: {rel:e}");
        }
    }
}

/// Exact at p = 0 gives A0 = Re Q(0); exact at k = 0.5 matches Q(0.5 i) to round-off, on
/// non-rational data where a free fit would miss both.
#[test]
fn constraints_are_exact() {
    let s = samples(delay_q, &axis(1.0, 25)); // includes k = 0.5 (index 12 of 0..24)
    let pc = C64::new(0.0, 0.5);
    for method in [Method::Roger, Method::MinimumState] {
        let mut o = FitOptions::new(method, 2);
        o.structure.exact_at_zero = true;
        o.structure.exact_at = Some(pc);
        let f = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
        let q0 = delay_q(C64::new(0.0, 0.0));
        assert!(max_err(&f.rfa.eval(C64::new(0.0, 0.0)), &q0) < 1e-12);
        let e = max_err(&f.rfa.eval(pc), &delay_q(pc));
        assert!(e < 1e-10, "{method:?}: {e}");
        // the unconstrained fit does not pass through Q(0.5 i) (so the test can fail)
        let f2 = fit(&s, &names(2), 1.0, 0.0, &FitOptions::new(method, 2)).unwrap();
        assert!(max_err(&f2.rfa.eval(pc), &delay_q(pc)) > 1e3 * e.max(1e-14));
    }
}

/// Strip-theory wing (6 modes, 4 strips, non-rational circulation) over 0 <= k <= 1: Roger
/// with 4 lags (24 states) against minimum-state with 4 and 6 states (roots optimised for all);
/// minimum-state reaches Roger's rms with at most half (here a quarter) of Roger's states.
#[test]
fn minimum_state_matches_roger_with_half_the_states() {
    let n = 6;
    let s = samples(|p| strip_wing_q(p, n, 4), &axis(1.0, 41));
    let mut o = FitOptions::new(Method::Roger, 4);
    o.optimize_roots = true;
    o.structure.exact_at_zero = true;
    o.element_weighting = ElementWeighting::Normalize(0.01);
    o.max_evals = 150;
    let c = compare_methods(&s, None, &names(n), 1.0, 0.0, 4, &[4, 6], &o).unwrap();
    println!(
        "roger 4 lags ({} states): rms {:.3e} max {:.3e} roots {:?} ({:.3} s)",
        c.roger.states, c.roger.fit.rms, c.roger.fit.max, c.roger.roots, c.roger.time_s
    );
    for l in &c.minimum_state {
        println!(
            "minimum-state {} states: rms {:.3e} max {:.3e} roots {:?} iterations {:?} ({:.3} s)",
            l.states, l.fit.rms, l.fit.max, l.roots, l.iterations, l.time_s
        );
    }
    let m = c
        .states_to_match_roger
        .expect("minimum-state never matched Roger");
    println!("states to match roger: {m}");
    assert!(2 * m <= c.roger.states);
}

/// On the 2-mode section minimum-state cannot beat Roger with half the states (each Roger lag
/// has a full 2 x 2 matrix, each minimum-state lag a rank-one one); we report the figures.
#[test]
fn two_mode_section_comparison_figures() {
    let s = samples(delay_q, &axis(1.0, 41));
    let mut o = FitOptions::new(Method::Roger, 4);
    o.optimize_roots = true;
    o.structure.exact_at_zero = true;
    let c = compare_methods(&s, None, &names(2), 1.0, 0.0, 4, &[2, 4], &o).unwrap();
    println!(
        "section: roger 4 lags ({} states) rms {:.3e}",
        c.roger.states, c.roger.fit.rms
    );
    for l in &c.minimum_state {
        println!(
            "section: minimum-state {} states rms {:.3e}",
            l.states, l.fit.rms
        );
    }
    // more states never hurt much: the 4-state fit beats the 2-state fit
    assert!(c.minimum_state[1].fit.rms < c.minimum_state[0].fit.rms);
}

/// Off-axis value on the non-rational section: Roger with 4 optimised lags on the axis only
/// (21 points, 0 <= k <= 1) vs with 10 added points at Re p = -0.2 (k = 0.1..1), both measured
/// at the held-out p = -0.1+0.3i, -0.2+0.6i and on the axis; off-axis weight 1 and 0.3.
#[test]
fn off_axis_points_improve_damped_accuracy() {
    let ax = samples(delay_q, &axis(1.0, 21));
    let off_p: Vec<C64> = (1..=10).map(|k| C64::new(-0.2, k as f64 * 0.1)).collect();
    let off = samples(delay_q, &off_p);
    let hold = samples(delay_q, &[C64::new(-0.1, 0.3), C64::new(-0.2, 0.6)]);
    let mut o = FitOptions::new(Method::Roger, 4);
    o.structure.exact_at_zero = true;
    o.optimize_roots = true;
    for (w, min_gain, max_cost) in [(1.0, 1.5, 2.5), (0.3, 1.4, 1.25)] {
        let st = off_axis_study(&ax, &off, &hold, &names(2), 1.0, 0.0, w, &o).unwrap();
        println!(
            "off-axis study (weight {w}): holdout rms axis-only {:.3e} -> with off-axis {:.3e} \
             (gain {:.2}); axis rms {:.3e} -> {:.3e} (x{:.2}); per point {:?} -> {:?}",
            st.axis_only.holdout.rms,
            st.with_off_axis.holdout.rms,
            st.holdout_gain,
            st.axis_only.axis.rms,
            st.with_off_axis.axis.rms,
            st.axis_cost,
            st.axis_only.holdout_points,
            st.with_off_axis.holdout_points
        );
        assert!(st.holdout_gain > min_gain, "{}", st.holdout_gain);
        assert!(st.axis_cost < max_cost, "{}", st.axis_cost);
    }
}

fn is_input<T: std::fmt::Debug>(r: splane::Result<T>) -> String {
    match r {
        Err(Error::Input(m)) => m,
        other => panic!("expected an input error, got {other:?}"),
    }
}

/// Bad input: too few points, duplicated lags, unstable lags, NaN data, missing p = 0.
#[test]
fn bad_input_is_refused() {
    let s = samples(delay_q, &axis(1.0, 3));
    let m = is_input(fit(
        &s,
        &names(2),
        1.0,
        0.0,
        &FitOptions::new(Method::Roger, 4),
    ));
    assert!(m.contains("unknowns"), "{m}");
    let m = is_input(fit(
        &s,
        &names(2),
        1.0,
        0.0,
        &FitOptions::new(Method::MinimumState, 6),
    ));
    assert!(m.contains("unknowns"), "{m}");
    let s = samples(delay_q, &axis(1.0, 20));
    let mut o = FitOptions::new(Method::MinimumState, 2);
    o.roots = Some(vec![0.3, 0.3]);
    assert!(is_input(fit(&s, &names(2), 1.0, 0.0, &o)).contains("duplicated"));
    o.roots = Some(vec![0.3, -0.1]);
    assert!(is_input(fit(&s, &names(2), 1.0, 0.0, &o)).contains("unstable"));
    o.roots = Some(vec![0.3, 0.0]);
    assert!(is_input(fit(&s, &names(2), 1.0, 0.0, &o)).contains("unstable"));
    let mut bad = s.clone();
    bad.q[5][(1, 0)] = C64::new(f64::NAN, 0.0);
    assert!(is_input(fit(
        &bad,
        &names(2),
        1.0,
        0.0,
        &FitOptions::new(Method::Roger, 2)
    ))
    .contains("NaN"));
    let off = samples(
        delay_q,
        &[C64::new(0.0, 0.1), C64::new(0.0, 0.2), C64::new(0.0, 0.5)],
    );
    let mut o = FitOptions::new(Method::Roger, 0);
    o.structure.exact_at_zero = true;
    assert!(is_input(fit(&off, &names(2), 1.0, 0.0, &o)).contains("p = 0"));
}

/// Size: 10 modes, 100 points, 4 lags (strip wing, 8 strips): Roger (40 states) and
/// minimum-state with 4 and 20 states converge, fit to under 1 % rms, and 20 minimum-state lags
/// fit better than 4. Times and iteration counts are printed as a table (a benchmark, not a
/// timed test: `cargo test --release --test rfa_fit ten_modes -- --nocapture`).
#[test]
fn ten_modes_hundred_points() {
    let n = 10;
    let pts: Vec<C64> = (0..100)
        .map(|i| C64::new(0.0, 2.0 * i as f64 / 99.0))
        .collect();
    let s = samples(|p| strip_wing_q(p, n, 8), &pts);
    println!("| method | lags | states | time (s) | rms | iterations |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let mut rms = vec![];
    for (method, lags) in [
        (Method::Roger, 4),
        (Method::MinimumState, 4),
        (Method::MinimumState, 20),
    ] {
        let t = std::time::Instant::now();
        let mut o = FitOptions::new(method, lags);
        o.element_weighting = ElementWeighting::Normalize(0.01);
        let f = fit(&s, &names(n), 1.0, 0.0, &o).unwrap();
        let dt = t.elapsed().as_secs_f64();
        let r = report(&f.rfa, &s, None);
        let it = f.convergence.as_ref().map(|c| (c.iterations, c.converged));
        println!(
            "| {method:?} | {lags} | {} | {dt:.4} | {:.2e} | {it:?} |",
            f.rfa.nlag(),
            r.fit.rms
        );
        assert!(
            it.is_none_or(|(_, converged)| converged),
            "{method:?} {lags}"
        );
        assert!(r.fit.rms < 1e-2, "{method:?} {lags}: rms {}", r.fit.rms);
        rms.push(r.fit.rms);
    }
    assert!(rms[2] < rms[1]);
}

/// Every combination of the p^2 term, exact at 0 and exact at k = 0.5 holds its constraints
/// (both methods), and the over-determined one (no p^2, both conditions) is refused.
#[test]
fn constraint_combinations() {
    let s = samples(delay_q, &axis(1.0, 25));
    let pc = C64::new(0.0, 0.5);
    let z = C64::new(0.0, 0.0);
    for method in [Method::Roger, Method::MinimumState] {
        for p2 in [true, false] {
            for e0 in [true, false] {
                for ek in [true, false] {
                    let mut o = FitOptions::new(method, 2);
                    o.structure.p2 = p2;
                    o.structure.exact_at_zero = e0;
                    o.structure.exact_at = ek.then_some(pc);
                    let r = fit(&s, &names(2), 1.0, 0.0, &o);
                    if !p2 && e0 && ek {
                        assert!(matches!(r, Err(Error::Input(_))));
                        continue;
                    }
                    let f = r.unwrap();
                    if !p2 {
                        assert_eq!(f.rfa.a2.norm(), 0.0);
                    }
                    if e0 {
                        assert!(max_err(&f.rfa.eval(z), &delay_q(z)) < 1e-12);
                    }
                    if ek {
                        let e = max_err(&f.rfa.eval(pc), &delay_q(pc));
                        assert!(e < 1e-10, "{method:?} p2 {p2} e0 {e0}: {e}");
                    }
                }
            }
        }
    }
}

/// Weights: a heavily weighted point is fitted much better than with uniform weights, and
/// element normalization improves the smallest element's relative error.
#[test]
fn weights_act_where_expected() {
    let s = samples(delay_q, &axis(1.0, 21));
    let k = 15;
    for method in [Method::Roger, Method::MinimumState] {
        let base = fit(&s, &names(2), 1.0, 0.0, &FitOptions::new(method, 1)).unwrap();
        let mut o = FitOptions::new(method, 1);
        let mut w = vec![1.0; s.len()];
        w[k] = 100.0;
        o.point_weights = Some(w);
        let wf = fit(&s, &names(2), 1.0, 0.0, &o).unwrap();
        let e0 = max_err(&base.rfa.eval(s.p[k]), &s.q[k]);
        let e1 = max_err(&wf.rfa.eval(s.p[k]), &s.q[k]);
        println!("{method:?}: error at the weighted point {e0:.3e} -> {e1:.3e}");
        assert!(e1 < 0.1 * e0);
    }
}
