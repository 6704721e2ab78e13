//! The steady, Q(p), fit and state-space steps of `splane run`.
use splane::error::{write_file, Result};
use splane::gaf::{GafEngine, GafFile, GafPoint, NORMALIZATION};
use splane::geometry::Case;
use splane::C64;

use super::args::Args;
use super::report::Report;

pub fn steady_step(
    case: &Case,
    eng: &GafEngine,
    out: &std::path::Path,
    rep: &mut Report,
) -> Result<()> {
    if eng.mesh.symmetry == splane::geometry::Symmetry::Antisymmetric {
        return Ok(());
    }
    let r = splane::steady::solve_alpha(case, &eng.mesh, &eng.aic)?;
    let path = out.join("steady.json");
    write_file(&path, splane::output::to_json(&r, true, "steady.json")?)?;
    rep.file(
        &path,
        "steady loads (CL_alpha, CM_alpha, strips, panel dCp)",
    );
    rep.lines.push(format!(
        "steady: {} panels, CL_alpha = {:.4} /rad, CM_alpha = {:.4} /rad about {:?}",
        eng.mesh.panels.len(),
        r.cl_alpha,
        r.cm_alpha,
        r.ref_point
    ));
    println!("  {}", rep.lines.last().unwrap());
    Ok(())
}

/// Q on the imaginary axis and two rays into the left half plane (damped motion).
pub fn gaf_step(
    case: &Case,
    eng: &GafEngine,
    args: &Args,
    out: &std::path::Path,
    rep: &mut Report,
) -> Result<GafFile> {
    let rays = [90.0, 100.0, 115.0];
    let n = args.npoints;
    let total = rays.len() * n;
    let pb = crate::cli::common::progress(total as u64, "Q(p)");
    let t = std::time::Instant::now();
    let mut ps = vec![];
    for (ir, phi) in rays.iter().enumerate() {
        let dir = C64::from_polar(1.0, f64::to_radians(*phi));
        // the imaginary axis includes p = 0 (needed for an exact steady fit)
        let k0 = if ir == 0 { 0 } else { 1 };
        for k in k0..n {
            ps.push(dir * (args.pmax * k as f64 / (n - 1) as f64));
        }
    }
    // one sequence: each ray through its table, each point seeded by its neighbours
    let qs = eng.q_points_each(&ps, None, || pb.inc(1))?;
    pb.finish_and_clear();
    let points: Vec<GafPoint> = ps
        .iter()
        .zip(&qs)
        .map(|(&p, (q, _))| GafPoint::from_matrix(p, q))
        .collect();
    let g = GafFile {
        case: case.name.clone(),
        mach: case.flow.mach,
        ref_length: case.flow.ref_length,
        modes: eng.modes.names.clone(),
        normalization: NORMALIZATION.into(),
        gust: None,
        points,
    };
    let path = out.join("gaf.json");
    write_file(&path, splane::output::to_json(&g, false, "gaf.json")?)?;
    rep.file(&path, "Q(p) on the rays arg p = 90, 100, 115 deg");
    rep.lines.push(format!(
        "Q(p): {} points on 3 rays up to |p| = {}, {:.2} s",
        g.points.len(),
        args.pmax,
        t.elapsed().as_secs_f64()
    ));
    println!("  {}", rep.lines.last().unwrap());
    let (r, _) = eng.resolution(args.pmax);
    let (reading, _) = eng.resolution_reading();
    rep.lines.push(format!(
        "paneling for the unsteady factor: max |p| d / b = {r:.2} at |p| = {}; {reading}",
        args.pmax
    ));
    println!("  {}", rep.lines.last().unwrap());
    if let Some(note) = eng.chordwise_note() {
        rep.lines
            .push(note.trim_start_matches("note: ").to_string());
        println!("  {}", rep.lines.last().unwrap());
    }
    Ok(g)
}

/// Every HOLDOUT_EVERY-th point of the Q grid is held out of the fit (`fit_step`).
const HOLDOUT_EVERY: usize = 4;

/// Lag-state counts `fit_step` tries, fewest first.
const LAG_CHOICES: [usize; 5] = [2, 3, 4, 6, 8];

/// Minimum-state fit with optimised lag roots, exact at p = 0, on the grid less every
/// HOLDOUT_EVERY-th point: with `--lags` that many states, else the fewest of LAG_CHOICES
/// whose largest relative error at the held-out points (`rfa::report::errors`, the element
/// scale of the fit points) meets `--target-error`, the smallest error when none does. A
/// held-out error measures what the state space does between the points it was fitted to,
/// which the fit error cannot: more lags always lower the latter.
pub fn fit_step(
    gaf: &GafFile,
    args: &Args,
    out: &std::path::Path,
    rep: &mut Report,
) -> Result<splane::rfa::Rfa> {
    use splane::rfa::fit::{FitOptions, Method};
    let hold: Vec<usize> = (0..gaf.points.len())
        .filter(|i| i % HOLDOUT_EVERY == HOLDOUT_EVERY - 1)
        .collect();
    let choices = match args.lags {
        Some(l) => vec![l],
        None => LAG_CHOICES.to_vec(),
    };
    let mut tried = vec![];
    let mut best: Option<(f64, usize, _)> = None;
    for lags in choices {
        let mut o = FitOptions::optimized(Method::MinimumState, lags);
        o.structure.exact_at_zero = true;
        let fitted = splane::rfa::file::fit_gaf(gaf, &o, &hold, serde_json::Value::Null)?;
        let err = fitted
            .1
            .report
            .as_ref()
            .and_then(|r| r.holdout.as_ref())
            .map_or(f64::INFINITY, |h| h.max);
        tried.push(serde_json::json!({"lags": lags, "holdout_max": err}));
        if best.as_ref().is_none_or(|b| err < b.0) {
            best = Some((err, lags, fitted));
        }
        if err <= args.target_error {
            break;
        }
    }
    let (err, lags, (res, mut file, fs, hs)) = best.expect("at least one lag count");
    let chosen = match args.lags {
        Some(_) => "given by --lags".to_string(),
        None if err <= args.target_error => {
            format!("the fewest meeting --target-error {}", args.target_error)
        }
        None => format!(
            "the best of {LAG_CHOICES:?}: none meets --target-error {}",
            args.target_error
        ),
    };
    let held = held_out_errors(&res.rfa, &fs, &hs);
    file.options = serde_json::json!({"from": "splane run", "lags": lags, "lags_rule": chosen,
        "target_error": args.target_error, "holdout": format!("every:{HOLDOUT_EVERY}"),
        "tried": tried, "holdout_points": held.iter().map(|(p, e)|
            serde_json::json!({"p": [p.re, p.im], "max_error": e})).collect::<Vec<_>>()});
    let path = out.join("fit.json");
    file.save(&path)?;
    rep.file(&path, "minimum-state fit (matrices, lag roots, errors)");
    let plots = splane::rfa::report::plot_rays(&res.rfa, &fs, &out.join("fit_plots"))?;
    if let Some(p) = plots.first() {
        rep.file(
            p,
            &format!(
                "fitted vs computed Q elements ({} SVG files in fit_plots/)",
                plots.len()
            ),
        );
    }
    let (rms, max) = file
        .report
        .as_ref()
        .map(|r| (r.fit.rms, r.fit.max))
        .unwrap_or((f64::NAN, f64::NAN));
    rep.lines.push(format!(
        "fit: minimum-state, {lags} lag states ({chosen}), optimised roots {:?}; {} fit \
         points: RMS error {rms:.2e}, max {max:.2e}; {} held-out points (every \
         {HOLDOUT_EVERY}th of the grid): max error {err:.2e}",
        res.rfa
            .r
            .iter()
            .map(|r| format!("{r:.3}"))
            .collect::<Vec<_>>(),
        fs.p.len(),
        hs.p.len()
    ));
    println!("  {}", rep.lines.last().unwrap());
    rep.lines.push(format!(
        "held-out points (p: max relative element error): {}",
        held.iter()
            .map(|(p, e)| format!("{:.3}{:+.3}i: {e:.2e}", p.re, p.im))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    Ok(res.rfa)
}

/// The largest relative element error (`rfa::report::errors`, scaled by the fit points) at
/// each held-out point.
fn held_out_errors(
    rfa: &splane::rfa::Rfa,
    fit: &splane::rfa::linear::Samples,
    held: &splane::rfa::linear::Samples,
) -> Vec<(C64, f64)> {
    use splane::rfa::report::{element_scale, errors, EPS};
    let scale = element_scale(fit, EPS);
    held.p
        .iter()
        .zip(errors(rfa, held, &scale))
        .map(|(&p, e)| (p, e.iter().copied().fold(0.0, f64::max)))
        .collect()
}

pub fn export_step(
    case: &Case,
    rfa: &splane::rfa::Rfa,
    out: &std::path::Path,
    rep: &mut Report,
) -> Result<()> {
    use splane::export::Format;
    let u = case.flow.velocity.unwrap_or(100.0);
    let rho = case.flow.density.unwrap_or(1.225);
    let ss = splane::statespace::aero_model(rfa, u, rho)?;
    for (f, ext) in [
        (Format::Json, "json"),
        (Format::Mat, "mat"),
        (Format::Npz, "npz"),
        (Format::Modelica, "mo"),
    ] {
        let path = out.join(format!("aero_ss.{ext}"));
        splane::export::write(&ss, f, &path, "SplaneAero")?;
        rep.file(
            &path,
            &format!("aero state space at U = {u}, rho = {rho} ({ext})"),
        );
    }
    rep.lines.push(format!(
        "state space: {} states, {} inputs, {} outputs at U = {u}, rho = {rho}",
        ss.a.nrows(),
        ss.b.ncols(),
        ss.c.nrows()
    ));
    println!("  {}", rep.lines.last().unwrap());
    Ok(())
}
