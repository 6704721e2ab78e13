//! `splane gaf CASE.json [--p RE,IM]... [--ray PHI_DEG:P_MAX:N]... --out gaf.json`
use std::path::PathBuf;

use splane::error::{input, short, write_file, Result};
use splane::gaf::{GafEngine, GafFile, GafPoint, GustField, NORMALIZATION};
use splane::influence::krylov::{Record, Solver};
use splane::C64;

#[derive(clap::Args, Default, Debug)]
pub struct Args {
    /// Case file (splane JSON or Nastran .bdf)
    pub case: PathBuf,
    /// An s-plane point p = s b / U as RE,IM (repeatable)
    #[arg(long = "p", allow_hyphen_values = true)]
    pub points: Vec<String>,
    /// A ray PHI_DEG:P_MAX:N: N points |p| = P_MAX k/(N-1), k = 0..N-1, at argument PHI_DEG
    /// (90 = imaginary axis) (repeatable)
    #[arg(long = "ray", allow_hyphen_values = true)]
    pub rays: Vec<String>,
    /// Output gaf.json
    #[arg(long, default_value = "gaf.json")]
    pub out: PathBuf,
    /// Evaluate the kernel directly for every panel pair instead of through ray tables (a
    /// check of the tables: 50-200 times slower on large meshes)
    #[arg(long)]
    pub direct: bool,
    /// Solver of the influence systems: auto (GMRES or the LU by a fixed rule of the panel
    /// count, the modes and |p|: docs/solver.md), lu, gmres
    #[arg(long, default_value = "auto")]
    pub solver: String,
    /// Write an SVG plot of Q elements along each ray (file prefix)
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Elements to plot, as I,J (1-based; repeatable; default 1,1)
    #[arg(long = "element")]
    pub elements: Vec<String>,
    /// Add the gust column Q_g(p) per point ("Qg") for the case's "gust" block (default:
    /// vertical gust, x0 at the most upstream leading edge)
    #[arg(long)]
    pub gust: bool,
    /// Evaluate points whose |p| d / b exceeds the paneling limit (slow and inaccurate)
    #[arg(long)]
    pub force_large_p: bool,
}

/// An angle in degrees brought into (-180, 180], so that 540 is the branch cut 180 as it is.
pub fn normalize_degrees(phi: f64) -> f64 {
    let r = phi.rem_euclid(360.0);
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}

/// Parse PHI_DEG:P_MAX:N into its points (the angle normalized into (-180, 180]).
pub fn parse_ray(s: &str) -> Result<(f64, f64, Vec<C64>)> {
    let bad = || {
        input(format!(
            "'--ray {s}' must be PHI_DEG:P_MAX:N, e.g. 90:1.0:11 (imaginary axis, |p| <= 1)"
        ))
    };
    let v: Vec<&str> = s.split(':').collect();
    if v.len() != 3 {
        return Err(bad());
    }
    let phi: f64 = v[0].parse().map_err(|_| bad())?;
    let pmax: f64 = v[1].parse().map_err(|_| bad())?;
    let n: usize = v[2].parse().map_err(|_| bad())?;
    if !phi.is_finite() {
        return Err(input(format!(
            "'--ray {s}': PHI_DEG = {} must be a finite angle in degrees",
            v[0]
        )));
    }
    if !(pmax.is_finite() && pmax > 0.0) {
        return Err(input(format!(
            "'--ray {s}': P_MAX = {} must be a positive number (the largest |p| on the ray)",
            short(pmax)
        )));
    }
    if n < 2 {
        return Err(input(format!(
            "'--ray {s}': N = {n} must be at least 2 (the points run from p = 0 to |p| = P_MAX); \
             for one point use --p RE,IM"
        )));
    }
    let phi = normalize_degrees(phi);
    if phi == 180.0 {
        return Err(input(format!(
            "'--ray {s}': PHI_DEG = {} is 180 deg modulo 360, the negative real axis: the \
             branch cut of the subsonic kernel; use an angle in (-180, 180), e.g. 170",
            v[0]
        )));
    }
    let dir = C64::from_polar(1.0, phi.to_radians());
    let pts = (0..n)
        .map(|k| dir * (pmax * k as f64 / (n - 1) as f64))
        .collect();
    Ok((phi, pmax, pts))
}

pub fn run(args: &Args) -> Result<()> {
    splane::output::refuse_input(&args.out, &[&args.case])?;
    let case = super::common::load_case(&args.case)?;
    splane::output::refuse_input(&args.out, &[])?;
    // the plotted elements are checked before any computation
    let elements = plot_elements(&args.elements, case.modes.len())?;
    let mut rays = vec![];
    for r in &args.rays {
        rays.push(parse_ray(r)?);
    }
    let mut single = vec![];
    for p in &args.points {
        single.push(super::common::parse_complex(p)?);
    }
    if rays.is_empty() && single.is_empty() {
        return Err(input(
            "give at least one --p RE,IM or --ray PHI_DEG:P_MAX:N (see splane gaf --help)",
        ));
    }
    let solver = Solver::parse(&args.solver)?;
    let t_setup = std::time::Instant::now();
    let mut eng = GafEngine::from_case(&case)?;
    let setup = t_setup.elapsed().as_secs_f64();
    eng.set_solver(solver);
    eng.allow_large_p = args.force_large_p;
    let gust = if args.gust {
        Some(GustField::of_case(&case, &eng.mesh)?)
    } else {
        None
    };
    let mut pmax = 0.0f64;
    for p in rays.iter().flat_map(|r| r.2.iter()).chain(&single) {
        eng.check_point(*p)?;
        pmax = pmax.max(p.norm());
    }
    for note in [
        eng.mach_note(),
        eng.resolution_note(pmax),
        eng.chordwise_note(),
    ]
    .into_iter()
    .flatten()
    {
        eprintln!("{note}");
    }
    // rays first, then the single points, each through its ray's table (`q_points`)
    let all: Vec<C64> = rays
        .iter()
        .flat_map(|r| r.2.iter().copied())
        .chain(single.iter().copied())
        .collect();
    let total = all.len();
    let paths = (!args.direct).then(|| eng.point_paths(&all));
    let t0 = std::time::Instant::now();
    let qs = if args.direct {
        let pb = super::common::progress(total as u64, "Q(p)");
        let qs = all
            .iter()
            .map(|&p| {
                pb.inc(1);
                eng.q_direct_with(p, gust.as_ref())
            })
            .collect::<Result<Vec<_>>>()?;
        pb.finish_and_clear();
        qs
    } else {
        let pb = super::common::progress(total as u64, "Q(p)");
        let qs = eng.q_points_each(&all, gust.as_ref(), || pb.inc(1))?;
        pb.finish_and_clear();
        qs
    };
    let points = all
        .iter()
        .zip(qs)
        .map(|(&p, (q, qg))| point(p, &q, qg))
        .collect();
    let file = GafFile {
        case: case.name.clone(),
        mach: case.flow.mach,
        ref_length: case.flow.ref_length,
        modes: eng.modes.names.clone(),
        normalization: NORMALIZATION.into(),
        gust,
        points,
    };
    let text = splane::output::to_json(&file, false, "gaf.json")?;
    write_file(&args.out, text)?;
    println!(
        "{} points, {} panels, {} modes, {:.2} s -> {}",
        total,
        eng.mesh.panels.len(),
        eng.modes.names.len(),
        t0.elapsed().as_secs_f64(),
        args.out.display()
    );
    let (ntables, t_tables) = eng.table_record();
    let t_points = (t0.elapsed().as_secs_f64() - t_tables).max(0.0);
    let (t_asm, t_solve) = eng.point_record();
    println!(
        "time: setup (mesh, modes, steady influence matrices) {setup:.2} s; {ntables} Kbar \
         tables {t_tables:.2} s; the points {t_points:.2} s ({:.3} s per point: C(s) assembly \
         {:.3} s, solve {:.3} s)",
        t_points / total.max(1) as f64,
        t_asm / total.max(1) as f64,
        t_solve / total.max(1) as f64
    );
    if let Some((on_ray, rays, fan, direct)) = paths {
        println!(
            "paths: {on_ray} points on {rays} ray tables, {fan} by the fan of ray tables, \
             {direct} by the direct kernel"
        );
    }
    let Record {
        solves,
        iterations,
        fallbacks,
        lu,
    } = eng.iterative_record();
    if solves + fallbacks > 0 {
        let ran_out = if fallbacks > 0 {
            format!(" ({fallbacks} after GMRES ran out of iterations)")
        } else {
            String::new()
        };
        println!(
            "solver ({}): GMRES preconditioned by C_0 at {solves} points ({:.1} iterations \
             each), the LU at {}{ran_out}",
            solver.name(),
            iterations as f64 / solves.max(1) as f64,
            lu + fallbacks
        );
    }
    if let Some(prefix) = &args.plot {
        plot_rays(&file, &rays, &elements, prefix)?;
    }
    Ok(())
}

/// A gaf.json point with its gust column when there is one.
fn point(p: C64, q: &nalgebra::DMatrix<C64>, qg: Option<nalgebra::DVector<C64>>) -> GafPoint {
    let pt = GafPoint::from_matrix(p, q);
    match qg {
        Some(g) => pt.with_gust(&g),
        None => pt,
    }
}

/// The `--element I,J` list as 0-based pairs (default 1,1), each within the `n` modes.
fn plot_elements(elements: &[String], n: usize) -> Result<Vec<(usize, usize)>> {
    let mut els = vec![];
    for e in elements {
        let v: Vec<usize> = e.split(',').filter_map(|x| x.trim().parse().ok()).collect();
        if v.len() != 2 || v[0] == 0 || v[1] == 0 || v[0] > n || v[1] > n {
            return Err(input(format!(
                "--element {e}: need I,J with 1 <= I, J <= {n}"
            )));
        }
        els.push((v[0] - 1, v[1] - 1));
    }
    if els.is_empty() {
        els.push((0, 0));
    }
    Ok(els)
}

/// SVG plots of chosen Q elements (Re, Im) against |p| along each ray.
fn plot_rays(
    file: &GafFile,
    rays: &[(f64, f64, Vec<C64>)],
    els: &[(usize, usize)],
    prefix: &std::path::Path,
) -> Result<()> {
    use splane::plot::{Figure, Series, Style};
    let mut k0 = 0;
    for (phi, _, pts) in rays {
        let seg = &file.points[k0..k0 + pts.len()];
        k0 += pts.len();
        let mut f = Figure::new(
            &format!("{}: Q(p) along arg p = {phi} deg", file.case),
            "|p|",
            "Q element",
        );
        let r: Vec<f64> = seg.iter().map(|p| p.p().norm()).collect();
        for &(i, j) in els {
            let nm = format!("{}{}", i + 1, j + 1);
            f.add(Series::new(
                &format!("Re Q{nm}"),
                r.clone(),
                seg.iter().map(|p| p.q[i][j][0]).collect(),
                Style::LineMarkers,
            ));
            f.add(Series::new(
                &format!("Im Q{nm}"),
                r.clone(),
                seg.iter().map(|p| p.q[i][j][1]).collect(),
                Style::Dashed,
            ));
        }
        let path = std::path::PathBuf::from(format!("{}_ray{}.svg", prefix.display(), phi));
        f.save(&path)?;
        println!("plot {}", path.display());
    }
    Ok(())
}
