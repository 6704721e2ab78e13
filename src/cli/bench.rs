//! `splane bench`: assembly, table and solve costs on rectangular wings of N panels; printed as
//! tables with ratios measured in the same run (these machines are noisy: compare ratios).
use std::time::Instant;

use splane::error::{input, Result};
use splane::gaf::GafEngine;
use splane::geometry::{Case, Mesh};
use splane::influence::krylov::{
    block_rows, iteration_budget, SteadyPreconditioner, GMRES_MAX_ITER,
};
use splane::influence::{Factor, SteadyAic, UnsteadyRule};
use splane::linalg::{solve_complex_rows, solve_complex_rows_f64, solve_real_rows_f64};

#[derive(clap::Args, Default, Debug)]
pub struct Args {
    /// Panel counts to run (default 250,1000,4000)
    #[arg(long, value_delimiter = ',')]
    pub n: Vec<usize>,
    /// Mach number
    #[arg(long, default_value_t = 0.8)]
    pub mach: f64,
    /// The s-plane point p (RE,IM) for the unsteady timings
    #[arg(long, default_value = "-0.2,0.8", allow_hyphen_values = true)]
    pub p: String,
    /// Tip chord over root chord of the wing (1: rectangular; below 1 the strips' chordwise
    /// steps differ and every panel pair's Kbar is interpolated)
    #[arg(long, default_value_t = 1.0)]
    pub taper: f64,
    /// Number of modes (right-hand sides): heave, pitch, then spanwise bending y^2, y^3, ...
    /// and bending-torsion x y^k; the iterative solve's cost grows with it
    #[arg(long, default_value_t = 2)]
    pub modes: usize,
    /// Runs of each per-point timing (assembly, solves, Q point); the median is printed. The
    /// table and C_0's LU, built once per ray and Mach number, are timed once
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Rules for the sending panel's unsteady factor to time, one row each (default
    /// one_point,refined: docs/panel_quadrature.md)
    #[arg(long, value_delimiter = ',')]
    pub rule: Vec<String>,
}

/// The rules named by `--rule`, the default both.
fn rules(names: &[String]) -> Result<Vec<UnsteadyRule>> {
    if names.is_empty() {
        return Ok(vec![UnsteadyRule::OnePoint, UnsteadyRule::Refined]);
    }
    names
        .iter()
        .map(|n| match n.as_str() {
            "one_point" => Ok(UnsteadyRule::OnePoint),
            "refined" => Ok(UnsteadyRule::Refined),
            other => Err(input(format!(
                "--rule: unknown rule '{other}'; give one_point or refined"
            ))),
        })
        .collect()
}

/// Median wall time of `k` runs of `f` (k >= 1) and the last run's result.
fn median_time<T>(k: usize, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let mut times = Vec::with_capacity(k);
    let mut last = None;
    for _ in 0..k.max(1) {
        // the previous run's result freed first, as a sweep over points frees each result
        // before the next
        drop(last.take());
        let t = Instant::now();
        last = Some(f()?);
        times.push(t.elapsed().as_secs_f64());
    }
    Ok((median(times), last.expect("at least one run")))
}

/// `median_time` of `k` runs of `f`, each handed the previous run's result to fill again (C(s)
/// assembled into the previous point's buffer, as `GafEngine` does between points).
fn median_time_reusing<T: Default>(
    k: usize,
    mut f: impl FnMut(T) -> Result<T>,
) -> Result<(f64, T)> {
    let mut times = Vec::with_capacity(k);
    let mut last = T::default();
    for _ in 0..k.max(1) {
        let t = Instant::now();
        last = f(last)?;
        times.push(t.elapsed().as_secs_f64());
    }
    Ok((median(times), last))
}

/// The median of some times (at least one).
fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    let m = times.len() / 2;
    if times.len() % 2 == 1 {
        times[m]
    } else {
        0.5 * (times[m - 1] + times[m])
    }
}

/// A full-span wing of span 4, root chord 1 and the given taper (1: rectangular, AR 4), with
/// about n panels (nc x ns, ns = 2.5 nc).
/// Modes: heave, pitch about the quarter chord, then y^2, x y^2, y^3, x y^3, ... (`nmodes` in
/// all).
pub fn bench_case(n: usize, mach: f64, taper: f64, nmodes: usize) -> Case {
    let nc = ((n as f64 / 2.5).sqrt().round() as usize).max(2);
    let ns = (n / nc).max(2);
    let segments = if taper == 1.0 {
        format!(
            r#"{{"root_le": [0, -2, 0], "root_chord": 1, "tip_le": [0, 2, 0], "tip_chord": 1,
               "nchord": {nc}, "nspan": {ns}}}"#
        )
    } else {
        // left tip to root, root to right tip
        let (nl, nr) = (ns / 2, ns - ns / 2);
        format!(
            r#"{{"root_le": [0, -2, 0], "root_chord": {taper}, "tip_le": [0, 0, 0],
               "tip_chord": 1, "nchord": {nc}, "nspan": {nl}}},
               {{"root_le": [0, 0, 0], "root_chord": 1, "tip_le": [0, 2, 0],
               "tip_chord": {taper}, "nchord": {nc}, "nspan": {nr}}}"#
        )
    };
    let mut modes = vec![
        r#"{"name": "heave", "kind": "heave"}"#.to_string(),
        r#"{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}"#.to_string(),
    ];
    for k in 2..nmodes {
        let (py, px) = (2 + (k - 2) / 2, (k - 2) % 2);
        modes.push(format!(
            r#"{{"name": "m{k}", "kind": "polynomial", "direction": [0, 0, 1],
               "terms": [{{"c": 1, "x": {px}, "y": {py}, "z": 0}}]}}"#
        ));
    }
    modes.truncate(nmodes.max(1));
    let modes = modes.join(",");
    let text = format!(
        r#"{{"name": "bench-{n}", "flow": {{"mach": {mach}, "ref_length": 0.5}},
        "surfaces": [{{"name": "wing", "kind": "wing", "segments": [{segments}]}}],
        "modes": [{modes}]}}"#
    );
    Case::from_json(&text, "bench").expect("bench case is valid")
}

pub fn run(args: &Args) -> Result<()> {
    let ns = if args.n.is_empty() {
        vec![250, 1000, 4000]
    } else {
        args.n.clone()
    };
    let p = super::common::parse_complex(&args.p)?;
    if ns.iter().any(|&n| n < 8) {
        return Err(input("--n: panel counts must be at least 8"));
    }
    if !(args.taper > 0.0 && args.taper <= 1.0) {
        return Err(input("--taper: give a ratio in (0, 1]"));
    }
    if args.modes == 0 {
        return Err(input("--modes: give at least 1"));
    }
    if args.repeat == 0 {
        return Err(input("--repeat: give at least 1 run per timing"));
    }
    let rules = rules(&args.rule)?;
    println!(
        "splane bench: M = {}, taper {}, p = {p}, {} modes, {} threads (times in s, median of {})",
        args.mach,
        args.taper,
        args.modes,
        rayon::current_num_threads(),
        args.repeat
    );
    println!(
        "{:>6} {:>9} | {:>7} {:>7} {:>7} {:>7} | {:>7} {:>7} | {:>7} {:>7} {:>7} {:>7} {:>4} {:>5} {:>5} | {:>7} | {:>6} {:>6}",
        "N",
        "rule",
        "st.asm",
        "st.LU64",
        "st.sol",
        "asm",
        "table",
        "C0 pre",
        "C(s)asm",
        "LU64",
        "LU",
        "GMRES",
        "its",
        "LU/it",
        "model",
        "Q point",
        "Q/st",
        "Q/stLU"
    );
    for (n, &rule) in ns.iter().flat_map(|&n| rules.iter().map(move |r| (n, r))) {
        let mut case = bench_case(n, args.mach, args.taper, args.modes);
        case.flow.unsteady_rule = Some(rule);
        let mesh = Mesh::build(&case)?;
        let k = args.repeat;
        let steady = || SteadyAic::assemble_with(&mesh, case.flow.mach, UnsteadyRule::OnePoint);
        let (t_asm, aic) = median_time(k, || Ok(steady()))?;
        let w = splane::steady::alpha_normalwash(&mesh);
        let (t_sol64, _) = median_time(k, || solve_real_rows_f64(&aic.steady_rows(), aic.n, &w))?;
        let (t_sol, _) = median_time(k, || splane::steady::dcp_for_normalwash(&aic, &w))?;
        drop(aic);
        let t = Instant::now();
        let eng = GafEngine::from_case(&case)?;
        let t_rule = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let tab = eng.table_for(p, p.norm())?;
        let t_tab = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let pre = SteadyPreconditioner::new(&eng.aic);
        let t_pre = t.elapsed().as_secs_f64();
        let sb = p / case.flow.ref_length;
        let (t_uasm, rows) = median_time_reusing(k, |buf| {
            eng.aic.unsteady_rows_in(sb, Factor::Table(&tab), buf)
        })?;
        let np = mesh.panels.len();
        let wc = eng.normalwash(sb);
        let (t_lu64, _) = median_time(k, || solve_complex_rows_f64(&rows, np, &wc))?;
        let (t_lu, _) = median_time(k, || solve_complex_rows(&rows, np, &wc))?;
        let (t_gm, its) = median_time(k, || {
            Ok(pre
                .as_ref()
                .map(|pre| block_rows(&rows, np, &wc, pre, sb, GMRES_MAX_ITER, &[], None))
                .and_then(|s| s.x.map(|_| s.passes)))
        })?;
        drop(rows);
        drop(pre);
        // the engine's own choice of solver (krylov::choose), its preconditioner built once
        // and one untimed point first (fresh buffers)
        eng.preconditioner();
        eng.q_table(p, p.norm())?;
        let (t_q, _) = median_time(k, || eng.q_table(p, p.norm()))?;
        // iterations in one LU, measured and by the rule's cost model
        let per_lu = its.map_or("-".to_string(), |k| {
            format!("{:.1}", t_lu * k as f64 / t_gm)
        });
        let model = iteration_budget(np, args.modes);
        let its = its.map_or("-".to_string(), |k| k.to_string());
        println!(
            "{:>6} {:>9} | {:>7.4} {:>7.4} {:>7.4} {:>7.4} | {:>7.4} {:>7.4} | {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>4} {:>5} {:>5} | {:>7.4} | {:>6.3} {:>6.3}",
            np,
            match rule {
                UnsteadyRule::OnePoint => "one_point",
                UnsteadyRule::Refined => "refined",
            },
            t_asm,
            t_sol64,
            t_sol,
            t_rule,
            t_tab,
            t_pre,
            t_uasm,
            t_lu64,
            t_lu,
            t_gm,
            its,
            per_lu,
            model,
            t_q,
            t_q / (t_asm + t_sol),
            (t_uasm + t_lu) / (t_asm + t_sol)
        );
    }
    let mixed = format!(
        "double-precision LU; st.sol: by the default solver (from N = {} a single-",
        splane::linalg::MIXED_MIN_N
    );
    let legend = [
        "rule: the sending panel's unsteady factor (flow.unsteady_rule); st.asm: steady C_0,",
        "C_p0 assembly (as `splane steady`); asm: the engine's set-up under the rule (mesh,",
        "modes, C_0, C_p0 and the rule's data, once per Mach number); st.LU64: solve of the",
        "steady system by a",
        &mixed,
        "precision LU with double-precision refinement, same answer: influence::solve); table:",
        "Kbar table for the ray of p (built once per ray, reused for every |p| below its",
        "maximum); C0 pre: the iterative solve's preconditioner, the single-precision LU of",
        "C_0 and its explicit inverse (built once per Mach number); C(s)asm: unsteady assembly",
        "from the table; LU64, LU: the complex solve by the double-precision LU and by the",
        "mixed one; GMRES, its: by GMRES preconditioned with C_0 and the wake's phase",
        "(influence::krylov) and its iterations; LU/it: iterations in the time of one LU,",
        "measured (LU x its / GMRES); model: the same by the cost model of the solver rule",
        "(krylov::iteration_budget, docs/solver.md); Q point: one Q(p) with table and",
        "preconditioner in place, by the solver the rule picks (krylov::choose).",
        "Q/st: Q point over one steady solve (st.asm + st.sol); Q/stLU: the",
        "same with the LU ((C(s)asm + LU) / (st.asm + st.sol)). The paper's claim: 'only",
        "marginally more expensive'. Per-point times are medians of --repeat runs (the first",
        "run of each also pays one-off costs: fresh pages, thread start; C(s) is assembled into",
        "the previous run's buffer, as the engine does between points); table and C0 pre are",
        "built once.",
    ];
    for l in legend {
        println!("{l}");
    }
    Ok(())
}
