//! `splane bench`: assembly, table and solve costs on rectangular wings of N panels; printed as
//! tables with ratios measured in the same run (these machines are noisy: compare ratios).
use std::time::Instant;

use splane::error::{input, Result};
use splane::gaf::GafEngine;
use splane::geometry::{Case, Mesh};
use splane::influence::{
    solve_complex_rows, solve_complex_rows_f64, solve_real_rows_f64, Factor, SteadyAic,
};
use splane::C64;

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
    /// steps differ and every panel pair's Kbar is interpolated, see README, Benchmarks)
    #[arg(long, default_value_t = 1.0)]
    pub taper: f64,
}

/// A full-span wing of span 4, root chord 1 and the given taper (1: rectangular, AR 4), with
/// about n panels (nc x ns, ns = 2.5 nc).
pub fn bench_case(n: usize, mach: f64, taper: f64) -> Case {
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
    let text = format!(
        r#"{{"name": "bench-{n}", "flow": {{"mach": {mach}, "ref_length": 0.5}},
        "surfaces": [{{"name": "wing", "kind": "wing", "segments": [{segments}]}}],
        "modes": [{{"name": "heave", "kind": "heave"}},
                  {{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}}]}}"#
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
    println!(
        "splane bench: M = {}, taper {}, p = {p}, {} threads (times in s)",
        args.mach,
        args.taper,
        rayon::current_num_threads()
    );
    println!(
        "{:>6} | {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>8} | {:>8} {:>8}",
        "N",
        "st.asm",
        "st.LU64",
        "st.solve",
        "table",
        "C(s)asm",
        "LU64",
        "solve",
        "Q point",
        "Q/st",
        "Q/st 64"
    );
    for n in ns {
        let case = bench_case(n, args.mach, args.taper);
        let mesh = Mesh::build(&case)?;
        let t = Instant::now();
        let aic = SteadyAic::assemble(&mesh, case.flow.mach);
        let t_asm = t.elapsed().as_secs_f64();
        let w = splane::steady::alpha_normalwash(&mesh);
        let t = Instant::now();
        let _ = solve_real_rows_f64(&aic.steady_rows(), aic.n, &w)?;
        let t_sol64 = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let _ = splane::steady::dcp_for_normalwash(&aic, &w)?;
        let t_sol = t.elapsed().as_secs_f64();
        let eng = GafEngine::from_case(&case)?;
        let t = Instant::now();
        let tab = eng.table_for(p, p.norm())?;
        let t_tab = t.elapsed().as_secs_f64();
        let sb = p / case.flow.ref_length;
        let t = Instant::now();
        let rows = eng.aic.unsteady_rows(sb, Factor::Table(&tab))?;
        let t_uasm = t.elapsed().as_secs_f64();
        let np = mesh.panels.len();
        let wc = faer::Mat::from_fn(np, case.modes.len(), |i, j| {
            C64::new(w[(i, 0)], (i + j) as f64 * 1e-3)
        });
        let t = Instant::now();
        let _ = solve_complex_rows_f64(&rows, np, &wc)?;
        let t_lu64 = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let _ = solve_complex_rows(&rows, np, &wc)?;
        let t_lu = t.elapsed().as_secs_f64();
        drop(rows);
        let t = Instant::now();
        let _ = eng.q_table(p, p.norm())?;
        let t_q = t.elapsed().as_secs_f64();
        println!(
            "{:>6} | {:>8.4} {:>8.4} {:>8.4} | {:>8.4} {:>8.4} {:>8.4} {:>8.4} | {:>8.4} | {:>8.3} {:>8.3}",
            np,
            t_asm,
            t_sol64,
            t_sol,
            t_tab,
            t_uasm,
            t_lu64,
            t_lu,
            t_q,
            t_q / (t_asm + t_sol),
            (t_uasm + t_lu64) / (t_asm + t_sol64)
        );
    }
    println!("st.asm: steady C_0, C_p0 assembly; st.LU64: solve of the steady system by a");
    println!(
        "double-precision LU; st.solve: by the default solver (from N = {} a single-precision",
        splane::influence::MIXED_MIN_N
    );
    println!("LU with double-precision refinement, same answer: influence::solve); table: Kbar");
    println!(
        "table for the ray of p (built once per ray, reused for every |p| below its maximum);"
    );
    println!(
        "C(s)asm: unsteady assembly from the table; LU64 / solve: the complex solve both ways;"
    );
    println!(
        "Q point: one Q(p) with the table in place (assembly + default solve + Q). Q/st: Q point"
    );
    println!(
        "over one steady solve (st.asm + st.solve); Q/st 64: the same with double-precision LUs"
    );
    println!("on both sides ((C(s)asm + LU64) / (st.asm + st.LU64)). The seed's claim: 'only");
    println!("marginally more expensive'.");
    Ok(())
}
