//! `splane gaf`: the same bytes on every run, the solver rule and its override (GMRES
//! preconditioned by C_0, `influence::krylov`), isolated points through the ray tables; and
//! `splane bench`.
use std::process::Command;

/// A 1980-panel wing with one mode: GMRES serves |p| <= 1.3 under the rule, the LU beyond.
const WING_1980: &str = r#"{"name": "wing-1980", "flow": {"mach": 0.5, "ref_length": 0.5},
    "surfaces": [{"name": "wing", "kind": "wing", "segments": [{"root_le": [0, -2, 0],
      "root_chord": 1, "tip_le": [0, 2, 0], "tip_chord": 1, "nchord": 30, "nspan": 66}]}],
    "modes": [{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}]}"#;

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("splane-gafcli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn gaf(args: &[&str]) -> (String, String) {
    let run = Command::new(env!("CARGO_BIN_EXE_splane"))
        .arg("gaf")
        .args(args)
        .output()
        .expect("run splane");
    let stdout = String::from_utf8_lossy(&run.stdout).to_string();
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "{stderr}");
    (stdout, stderr)
}

/// Two runs of `splane gaf` on a mesh where GMRES (three points) and the mixed LU (one point
/// beyond GMRES's reach) both serve write byte-identical gaf.json files: the solver is chosen
/// by a fixed rule, never by timings; the summary line names the solver and its points. The
/// same holds with `--solver gmres` (GMRES at every point it converges at, from the same
/// start and with the same iteration cap on every run).
#[test]
fn gaf_is_byte_identical_run_to_run() {
    let dir = scratch("same");
    let case = dir.join("wing.json");
    std::fs::write(&case, WING_1980).unwrap();
    for solver in ["auto", "gmres"] {
        let mut files = vec![];
        for k in 0..2 {
            let out = dir.join(format!("gaf-{solver}-{k}.json"));
            let (stdout, _) = gaf(&[
                case.to_str().unwrap(),
                "--ray",
                "90:1:3",
                "--p",
                "-0.3,2.0",
                "--solver",
                solver,
                "--out",
                out.to_str().unwrap(),
            ]);
            let expect = match solver {
                "auto" => "solver (auto): GMRES preconditioned by C_0 at 3 points",
                _ => "solver (gmres): GMRES preconditioned by C_0 at ",
            };
            assert!(stdout.contains(expect), "{stdout}");
            if solver == "auto" {
                assert!(stdout.contains("the LU at 1"), "{stdout}");
            }
            files.push(std::fs::read(&out).unwrap());
        }
        assert!(
            files[0] == files[1],
            "two runs with --solver {solver} wrote different gaf.json"
        );
        let file = splane::gaf::GafFile::load(&dir.join(format!("gaf-{solver}-0.json"))).unwrap();
        assert_eq!(file.points.len(), 4);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--solver lu` and `--solver gmres` override the rule and agree with each other to 1e-10 of
/// max |Q| (GMRES_TOL is 1e-12 on the residual); a misspelt solver is refused with exit code 2.
#[test]
fn solver_flag_overrides_the_rule() {
    let dir = scratch("flag");
    let case = dir.join("wing.json");
    std::fs::write(&case, WING_1980).unwrap();
    let mut qs = vec![];
    for s in ["lu", "gmres"] {
        let out = dir.join(format!("{s}.json"));
        let (stdout, _) = gaf(&[
            case.to_str().unwrap(),
            "--p",
            "-0.2,0.6",
            "--solver",
            s,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            stdout.contains("GMRES preconditioned by C_0 at 1 points"),
            s == "gmres"
        );
        let g = splane::gaf::GafFile::load(&out).unwrap();
        qs.push(g.points[0].matrix());
    }
    let d = (&qs[0] - &qs[1])
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    let m = qs[0].iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(d > 0.0 && d < 1e-10 * m, "{:.2e}", d / m);
    let run = Command::new(env!("CARGO_BIN_EXE_splane"))
        .args([
            "gaf",
            case.to_str().unwrap(),
            "--p",
            "0,1",
            "--solver",
            "fast",
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--solver fast"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 400-panel full-span wing with two modes: one table pays for a single point.
const WING_400: &str = r#"{"name": "wing-400", "flow": {"mach": 0.5, "ref_length": 0.5},
    "surfaces": [{"name": "wing", "kind": "wing", "segments": [{"root_le": [0, -2, 0],
      "root_chord": 1, "tip_le": [0, 2, 0], "tip_chord": 1, "nchord": 10, "nspan": 40}]}],
    "modes": [{"name": "heave", "kind": "heave"},
              {"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}]}"#;

/// Isolated `--p` points take the ray tables: four imaginary-axis points equal the same points
/// of a `--ray` (one table of the same size) to 1e-12 of max |Q|, where the direct kernel
/// differs from both by the table's interpolation error (above 1e-9, below 1e-5); an off-axis
/// point with its own ray matches `--direct` to 1e-5.
#[test]
fn isolated_points_take_the_table_path() {
    let dir = scratch("points");
    let case = dir.join("wing.json");
    std::fs::write(&case, WING_400).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![case.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        gaf(&args);
        splane::gaf::GafFile::load(&out).unwrap()
    };
    let pts = ["0,0.1", "0,0.4", "0,0.7", "0,1.0"];
    let mut args = vec![];
    for p in &pts {
        args.extend(["--p", *p]);
    }
    args.extend(["--p", "-0.15,0.45"]);
    let single = run("p.json", &args);
    let mut direct_args = args.clone();
    direct_args.push("--direct");
    let direct = run("direct.json", &direct_args);
    let ray = run("ray.json", &["--ray", "90:1.0:11"]);
    let big = |a: &splane::gaf::GafPoint, b: &splane::gaf::GafPoint| {
        let (a, b) = (a.matrix(), b.matrix());
        let d = (&a - &b).iter().map(|z| z.norm()).fold(0.0, f64::max);
        d / b.iter().map(|z| z.norm()).fold(0.0, f64::max)
    };
    for (k, j) in [(0, 1), (1, 4), (2, 7), (3, 10)] {
        assert!((single.points[k].p() - ray.points[j].p()).norm() < 1e-12);
        let e_ray = big(&single.points[k], &ray.points[j]);
        let e_direct = big(&single.points[k], &direct.points[k]);
        assert!(e_ray < 1e-12, "point {k}: {e_ray:.2e} from the ray");
        assert!(
            e_direct > 1e-9 && e_direct < 1e-5,
            "point {k}: {e_direct:.2e} from direct"
        );
    }
    let e = big(&single.points[4], &direct.points[4]);
    assert!(e > 1e-9 && e < 1e-5, "off-axis point: {e:.2e} from direct");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Scattered off-axis points, each alone on its ray, share the fan of ray tables when its
/// tables cost less than one table per point (ten points over 3 degrees of arg p at |p| = 0.6:
/// six fan tables instead of ten), while the two points of one ray among them (arg p = 101.3
/// degrees) keep their own, more accurate, table: each equals the direct kernel to 1e-5 of
/// max |Q| (the tables' and the arg interpolation's error, above 1e-9), and the points given
/// in reverse order give the same bits.
#[test]
fn scattered_points_share_the_fan() {
    let dir = scratch("fan");
    let case = dir.join("wing.json");
    std::fs::write(&case, WING_400).unwrap();
    let mut pts: Vec<String> = (0..10)
        .map(|k| {
            let p = splane::C64::from_polar(0.6, (100.1 + 0.33 * k as f64).to_radians());
            format!("{:.6},{:.6}", p.re, p.im)
        })
        .collect();
    pts.push("-0.06,0.3".into());
    pts.push("-0.12,0.6".into());
    let run = |name: &str, pts: &[&String], extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![case.to_str().unwrap(), "--out", out.to_str().unwrap()];
        for p in pts {
            args.extend(["--p", p.as_str()]);
        }
        args.extend_from_slice(extra);
        let (stdout, _) = gaf(&args);
        (stdout, splane::gaf::GafFile::load(&out).unwrap())
    };
    let forward: Vec<&String> = pts.iter().collect();
    let (stdout, fan) = run("fan.json", &forward, &[]);
    assert!(stdout.contains("10 by the fan of ray tables"), "{stdout}");
    assert!(stdout.contains("2 points on 1 ray tables"), "{stdout}");
    assert!(stdout.contains("7 Kbar tables"), "{stdout}");
    let backward: Vec<&String> = pts.iter().rev().collect();
    let (_, rev) = run("rev.json", &backward, &[]);
    for (k, a) in fan.points.iter().enumerate() {
        let b = &rev.points[pts.len() - 1 - k];
        assert!(
            a.p() == b.p() && a.matrix() == b.matrix(),
            "point {k} depends on the order"
        );
    }
    let (_, direct) = run("direct.json", &[&pts[0], &pts[9], &pts[11]], &["--direct"]);
    for (k, j) in [(0, 0), (9, 1), (11, 2)] {
        let (a, b) = (fan.points[k].matrix(), direct.points[j].matrix());
        let d = (&a - &b).iter().map(|z| z.norm()).fold(0.0, f64::max);
        let e = d / b.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(e > 1e-9 && e < 1e-5, "point {k}: {e:.2e} from direct");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `splane bench` on a small tapered wing (the general strip path) prints one row of timings
/// and ratios, all finite and non-negative; `--repeat 0` and a taper outside (0, 1] are refused
/// with exit code 2. (A smoke test: no time is asserted.)
#[test]
fn bench_prints_a_row_and_refuses_bad_options() {
    let bench = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_splane"))
            .arg("bench")
            .args(args)
            .output()
            .expect("run splane")
    };
    let run = bench(&["--n", "60", "--taper", "0.5", "--repeat", "2"]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("median of 2"), "{stdout}");
    // one row per rule: "N rule | ..."
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|c| c.parse::<usize>().is_ok())
        })
        .collect();
    assert_eq!(
        rows.len(),
        2,
        "no rows of timings for both rules in {stdout}"
    );
    assert!(
        rows[0].contains("one_point") && rows[1].contains("refined"),
        "{stdout}"
    );
    for row in rows {
        let numbers: Vec<f64> = row
            .split(['|', ' '])
            .filter_map(|w| w.parse::<f64>().ok())
            .collect();
        // N, 3 steady, set-up, table, C0 pre, 4 unsteady solves, its, LU/it, model, Q point,
        // 2 ratios
        assert_eq!(numbers.len(), 17, "{row}");
        assert!(numbers.iter().all(|v| v.is_finite() && *v >= 0.0), "{row}");
    }
    for bad in [&["--repeat", "0"][..], &["--taper", "1.5"][..]] {
        let run = bench(&[&["--n", "60"][..], bad].concat());
        assert_eq!(run.status.code(), Some(2), "{bad:?}");
        assert!(!String::from_utf8_lossy(&run.stderr).is_empty(), "{bad:?}");
    }
}
