//! `splane gaf` on a large mesh: the summary line names the solver (GMRES preconditioned by
//! C_0, `influence::krylov`) and the points it served.
use std::process::Command;

#[test]
fn gaf_reports_the_iterative_solver() {
    let dir = std::env::temp_dir().join(format!("splane-gafcli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("wing.json");
    // 1980 panels, one mode: the prior iteration budget allows GMRES (iteration_budget >= 25)
    std::fs::write(
        &case,
        r#"{"name": "wing-1980", "flow": {"mach": 0.5, "ref_length": 0.5},
        "surfaces": [{"name": "wing", "kind": "wing", "segments": [{"root_le": [0, -2, 0],
          "root_chord": 1, "tip_le": [0, 2, 0], "tip_chord": 1, "nchord": 30, "nspan": 66}]}],
        "modes": [{"name": "pitch", "kind": "pitch", "point": [0.25, 0, 0]}]}"#,
    )
    .unwrap();
    let out = dir.join("gaf.json");
    let run = Command::new(env!("CARGO_BIN_EXE_splane"))
        .args(["gaf", case.to_str().unwrap(), "--ray", "90:1:3"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .expect("run splane");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // GMRES at every point, or at all but one where the LU is timed against it
    // (`krylov::Costs::needs_lu_timing`)
    assert!(
        stdout.contains("solver: GMRES preconditioned by C_0 at 3 points")
            || stdout.contains("solver: GMRES preconditioned by C_0 at 2 points")
                && stdout.contains("1 to time the LU against GMRES"),
        "{stdout}"
    );
    let file = splane::gaf::GafFile::load(&out).unwrap();
    assert_eq!(file.points.len(), 3);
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
    let row = stdout
        .lines()
        .find(|l| {
            l.split('|')
                .next()
                .is_some_and(|c| c.trim().parse::<usize>().is_ok())
        })
        .unwrap_or_else(|| panic!("no row of timings in {stdout}"));
    let numbers: Vec<f64> = row
        .split(['|', ' '])
        .filter_map(|w| w.parse::<f64>().ok())
        .collect();
    // N, 3 steady, table, C0 LU, C0 inv, 4 unsteady solves, its, Q point, 2 ratios
    assert_eq!(numbers.len(), 15, "{row}");
    assert!(numbers.iter().all(|v| v.is_finite() && *v >= 0.0), "{row}");
    for bad in [&["--repeat", "0"][..], &["--taper", "1.5"][..]] {
        let run = bench(&[&["--n", "60"][..], bad].concat());
        assert_eq!(run.status.code(), Some(2), "{bad:?}");
        assert!(!String::from_utf8_lossy(&run.stderr).is_empty(), "{bad:?}");
    }
}
