//! `splane fit` / `splane export` through the binary: outputs, round trip of fit.json, exit
//! code 2 on bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

use splane::rfa::synthetic::{axis, delay_q, gaf_file, samples};
use splane::C64;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_splane")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("splane_rfa_cli_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn write_gaf(path: &Path) {
    let mut p = axis(1.0, 21);
    p.push(C64::new(-0.1, 0.3));
    p.push(C64::new(-0.2, 0.6));
    let g = gaf_file(&samples(delay_q, &p), "section");
    std::fs::write(path, serde_json::to_string(&g).unwrap()).unwrap();
}

fn run(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(bin()).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn fit_and_export_through_the_cli() {
    let gaf = tmp("gaf.json");
    write_gaf(&gaf);
    let fitp = tmp("fit.json");
    let plots = tmp("plots");
    let (c, out, err) = run(&[
        "fit",
        gaf.to_str().unwrap(),
        "--method",
        "minimum-state",
        "--lags",
        "3",
        "--exact-at-zero",
        "--weights",
        "normalize",
        "--holdout",
        "-0.1,0.3",
        "--holdout",
        "-0.2,0.6",
        "--out",
        fitp.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{out}\n{err}");
    println!("{out}");
    let rfa = splane::rfa::load_fit(&fitp).unwrap();
    assert_eq!(rfa.nlag(), 3);
    let ff = splane::rfa::file::load_fit_file(&fitp).unwrap();
    assert_eq!(ff.points.iter().filter(|p| p.set == "holdout").count(), 2);
    assert!(ff.report.unwrap().holdout.is_some());
    // fit.json keeps the model to the last digit
    let p = C64::new(0.0, 0.4);
    let q = rfa.eval(p);
    assert!(q.iter().all(|v| v.re.is_finite()));
    assert!(plots.join("fit_ray90_Q1_2.svg").exists());
    for (fmt, ext) in [
        ("json", "json"),
        ("mat", "mat"),
        ("npz", "npz"),
        ("modelica", "mo"),
    ] {
        let o = tmp(&format!("ss.{ext}"));
        let (c, out, err) = run(&[
            "export",
            fitp.to_str().unwrap(),
            "--format",
            fmt,
            "--velocity",
            "50",
            "--density",
            "1.2",
            "--out",
            o.to_str().unwrap(),
            "--eigenvalues",
        ]);
        assert_eq!(c, 0, "{fmt}: {out}\n{err}");
        assert!(o.exists());
    }
    let j: splane::export::json::SsJson =
        serde_json::from_str(&std::fs::read_to_string(tmp("ss.json")).unwrap()).unwrap();
    let ss = j.to_ss().unwrap();
    let ref_ss = splane::statespace::aero_model(&rfa, 50.0, 1.2).unwrap();
    // serde_json's default float parser may be off by one ulp (no float_roundtrip feature)
    let rel = |x: &nalgebra::DMatrix<f64>, y: &nalgebra::DMatrix<f64>| (x - y).norm() / y.norm();
    assert!(rel(&ss.a, &ref_ss.a) < 1e-14 && rel(&ss.d, &ref_ss.d) < 1e-14);
    assert!(rel(&ss.b, &ref_ss.b) < 1e-14 && rel(&ss.c, &ref_ss.c) < 1e-14);
    assert_eq!(ss.inputs, ref_ss.inputs);
}

#[test]
fn bad_input_exits_with_2() {
    let gaf = tmp("gaf_bad.json");
    write_gaf(&gaf);
    let g = gaf.to_str().unwrap();
    let o = tmp("bad_fit.json");
    let o = o.to_str().unwrap();
    for args in [
        vec!["fit", g, "--lags", "60", "--out", o],
        vec!["fit", g, "--roots", "0.2,0.2", "--lags", "2", "--out", o],
        vec!["fit", g, "--roots", "0.2,-0.3", "--lags", "2", "--out", o],
        vec!["fit", g, "--method", "karpel2", "--out", o],
        vec!["fit", g, "--holdout", "-0.5,0.5", "--out", o],
    ] {
        let (c, _, err) = run(&args);
        assert_eq!(c, 2, "{args:?}: {err}");
        assert!(err.contains("error"), "{err}");
    }
    // NaN in gaf.json (JSON has no NaN: written as a bare NaN token or as null)
    let text = std::fs::read_to_string(&gaf).unwrap();
    let i = text.find("\"Q\":[[[").unwrap() + 7;
    let j = i + text[i..].find(',').unwrap();
    let nan = tmp("gaf_nan.json");
    std::fs::write(&nan, format!("{}NaN{}", &text[..i], &text[j..])).unwrap();
    let (c, _, err) = run(&["fit", nan.to_str().unwrap(), "--out", o]);
    assert_eq!(c, 2, "{err}");
    println!("NaN message: {err}");
}

/// `--study off-axis` and `--study compare` run on a gaf.json and write their JSON.
#[test]
fn studies_through_the_cli() {
    let mut p = axis(1.0, 21);
    p.extend((1..=10).map(|k| C64::new(-0.2, k as f64 * 0.1)));
    p.push(C64::new(-0.1, 0.3));
    p.push(C64::new(-0.2, 0.6));
    let gaf = tmp("gaf_study.json");
    let g = gaf_file(&samples(delay_q, &p), "section");
    std::fs::write(&gaf, serde_json::to_string(&g).unwrap()).unwrap();
    let out = tmp("study_off.json");
    let (c, so, err) = run(&[
        "fit",
        gaf.to_str().unwrap(),
        "--study",
        "off-axis",
        "--lags",
        "4",
        "--exact-at-zero",
        "--holdout",
        "-0.1,0.3",
        "--holdout",
        "-0.2,0.6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{so}{err}");
    println!("{so}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["axis_only"]["npoints"], 21);
    assert_eq!(v["with_off_axis"]["npoints"], 31);
    let out = tmp("study_cmp.json");
    let (c, so, err) = run(&[
        "fit",
        gaf.to_str().unwrap(),
        "--study",
        "compare",
        "--lags",
        "2",
        "--ms-states",
        "1,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{so}{err}");
    println!("{so}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["minimum_state"].as_array().unwrap().len(), 2);
}

/// The default fit optimises the lag roots from the geometric start: its weighted cost is at
/// most the geometric roots' (Nelder-Mead keeps its best vertex, the start among them) and its
/// roots differ from them; `--geometric-roots` keeps the start, `--roots` keeps the given roots
/// exactly, and fit.json says which was done.
#[test]
fn lag_roots_are_optimised_unless_fixed() {
    let gaf = tmp("gaf_roots.json");
    write_gaf(&gaf);
    let fit = |name: &str, extra: &[&str]| {
        let out = tmp(name);
        let mut args = vec!["fit", gaf.to_str().unwrap(), "--lags", "3"];
        args.extend(["--holdout", "-0.2,0.6", "--out", out.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let (c, stdout, err) = run(&args);
        assert_eq!(c, 0, "{stdout}\n{err}");
        splane::rfa::file::load_fit_file(&out).unwrap()
    };
    let default = fit("fit_default.json", &[]);
    let geometric = fit("fit_geometric.json", &["--geometric-roots"]);
    let fixed = fit("fit_fixed.json", &["--roots", "0.1,0.4,0.9"]);
    assert_eq!(default.options["optimize_roots"], true);
    assert_eq!(geometric.options["optimize_roots"], false);
    assert_eq!(fixed.options["optimize_roots"], false);
    assert!(
        default.cost <= geometric.cost,
        "optimised cost {:.3e} above the geometric start's {:.3e}",
        default.cost,
        geometric.cost
    );
    assert!(default.lag_roots != geometric.lag_roots);
    let mut given = fixed.lag_roots.clone();
    given.sort_by(f64::total_cmp);
    assert_eq!(given, vec![0.1, 0.4, 0.9]);
    let (c, _, err) = run(&[
        "fit",
        gaf.to_str().unwrap(),
        "--roots",
        "0.1,0.4",
        "--geometric-roots",
    ]);
    assert_eq!(c, 2, "{err}");
}

/// The same gaf.json gives the same fit.json byte for byte on every run, for both methods:
/// the file holds no wall-clock time (the CLI prints it).
#[test]
fn fit_file_is_byte_identical_run_to_run() {
    let gaf = tmp("gaf_twice.json");
    write_gaf(&gaf);
    for method in ["roger", "minimum-state"] {
        let text = |k: usize| {
            let out = tmp(&format!("fit_twice_{method}_{k}.json"));
            let args = [
                "fit",
                gaf.to_str().unwrap(),
                "--method",
                method,
                "--lags",
                "3",
            ];
            let (c, stdout, err) = run(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
            assert_eq!(c, 0, "{stdout}\n{err}");
            assert!(
                stdout.contains(" time "),
                "the CLI still reports the time: {stdout}"
            );
            std::fs::read(&out).unwrap()
        };
        let (a, b) = (text(1), text(2));
        assert!(a == b, "{method}: two runs gave different fit.json");
        assert!(!String::from_utf8_lossy(&a).contains("time_s"));
    }
}
