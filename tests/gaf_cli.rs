//! `splane gaf` on a large mesh: the summary line names the solver (GMRES preconditioned by
//! C_0, `influence::krylov`) and the points it served.
use std::process::Command;

#[test]
fn gaf_reports_the_iterative_solver() {
    let dir = std::env::temp_dir().join(format!("splane-gafcli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("wing.json");
    // 1980 panels, one mode: the iteration budget allows GMRES (iteration_budget >= 25)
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
    assert!(
        stdout.contains("solver: GMRES preconditioned by C_0 at 3 points"),
        "{stdout}"
    );
    let file = splane::gaf::GafFile::load(&out).unwrap();
    assert_eq!(file.points.len(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}
