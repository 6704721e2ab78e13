//! The strip-block unsteady assembly against the pair-by-pair one.
use super::*;
use crate::gaf::GafEngine;
use crate::geometry::Case;

fn engine(file: &str) -> GafEngine {
    let path = format!("{}/modes/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    GafEngine::from_case(&Case::from_json(&text, file).unwrap()).unwrap()
}

fn max_diff(a: &[C64], b: &[C64]) -> (f64, f64) {
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    (d, a.iter().map(|x| x.norm()).fold(0.0, f64::max))
}

/// Strip blocks (`at_strip`, with and without the equal-step shortcut) and pair by pair
/// (`at`) give the same C(s) to rounding, from one table and from a fan, on meshes with image groups (ground effect: 4 groups), a pylon
/// (vertical strips) and a duct (a ring of inclined strips), in both half planes; and with some
/// strips marked non-uniform (the mixed path).
#[test]
fn strip_blocks_match_pairs() {
    for file in [
        "rect_ar4_ground0.5.json",
        "swept_wing_pylon.json",
        "duct_vane.json",
    ] {
        let eng = engine(file);
        // the block path is really taken: every strip of these flat-strip meshes is uniform
        let ns = eng.aic.strips.len();
        assert!(ns > 0 && eng.aic.ctrl_uniform.iter().all(|&u| u), "{file}");
        assert!(
            eng.aic.groups.iter().all(|g| g.uniform.iter().all(|&u| u)),
            "{file}"
        );
        // and the refined rule's shift-invariant near field (`near_toeplitz`): on every strip
        // of the rectangular wing, on some of the others (a tapered wing's strips are not)
        let shifted = eng.aic.near.shift_invariant.iter().filter(|&&b| b).count();
        eprintln!("{file}: near field shift invariant on {shifted} of {ns} strips");
        assert!(shifted > 0, "{file}: {shifted} of {ns}");
        if file.starts_with("rect") {
            assert_eq!(shifted, ns, "{file}");
        }
        // and the equal-step shortcut too: some strip pairs share a chordwise step
        let steps = |d: &[Option<f64>]| d.iter().filter(|d| d.is_some()).count();
        assert!(steps(&eng.aic.ctrl_dx) > ns / 2, "{file}");
        assert!(steps(&eng.aic.groups[0].load_dx) > ns / 2, "{file}");
        for p in [
            C64::new(0.05, 0.6),
            C64::new(-0.3, 0.9),
            C64::new(-0.2, -0.4),
        ] {
            let sb = p / eng.b();
            let tab = eng.table_for(p, p.norm()).unwrap();
            let blocks = eng.aic.unsteady_rows(sb, Factor::Table(&tab)).unwrap();
            let mut pairs = eng.aic.clone();
            pairs.strips.clear();
            let by_pair = pairs.unsteady_rows(sb, Factor::Table(&tab)).unwrap();
            let (d, m) = max_diff(&blocks, &by_pair);
            eprintln!("{file} p {p}: blocks vs pairs {:.1e} of max {m:.2}", d / m);
            assert!(d <= 1e-13 * m, "{file} p {p}: {d:e} of {m}");
            // and without the equal-step (Toeplitz) shortcut: every strip pair's na nb
            // separations interpolated one by one
            let mut no_steps = eng.aic.clone();
            no_steps.ctrl_dx.iter_mut().for_each(|d| *d = None);
            let full = no_steps.unsteady_rows(sb, Factor::Table(&tab)).unwrap();
            let (d, _) = max_diff(&blocks, &full);
            assert!(d <= 1e-13 * m, "{file} p {p}: Toeplitz {d:e} of {m}");
            let mut mixed = eng.aic.clone();
            for u in mixed.ctrl_uniform.iter_mut().step_by(3) {
                *u = false;
            }
            for d in mixed.ctrl_dx.iter_mut().step_by(2) {
                *d = None;
            }
            for g in &mut mixed.groups {
                for u in g.uniform.iter_mut().skip(1).step_by(4) {
                    *u = false;
                }
            }
            let m2 = mixed.unsteady_rows(sb, Factor::Table(&tab)).unwrap();
            assert!(
                max_diff(&m2, &by_pair).0 <= 1e-13 * m,
                "{file} p {p}: mixed"
            );
            // a fan of two rays
            let t2 = eng
                .table_for(p * C64::from_polar(1.0, 0.02), p.norm())
                .unwrap();
            let tables = [tab.clone(), t2];
            let sbs = [sb, sb * C64::from_polar(1.0, 0.02)];
            let fan = || Factor::Fan {
                tables: &tables,
                weights: &[0.7, 0.3],
                sbar: &sbs,
            };
            let fb = eng.aic.unsteady_rows(sb, fan()).unwrap();
            let fp = pairs.unsteady_rows(sb, fan()).unwrap();
            let (d, m) = max_diff(&fb, &fp);
            assert!(d <= 1e-13 * m, "{file} p {p} fan: {d:e} of {m}");
        }
    }
}

/// `steady_rows` is C(0) = sum_g sign_g C_0,g row-major: summed (antisymmetric motion in
/// ground effect: four image groups, two of sign -1) and borrowed for a single group (a mesh without images), both equal
/// to the unsteady assembly at s = 0 and to `steady_matrix` element by element.
#[test]
fn steady_rows_is_the_signed_group_sum() {
    for (file, sym, ngroups) in [
        ("rect_ar4_ground0.5.json", "\"antisymmetric\"", 4),
        ("duct_vane.json", "", 1),
    ] {
        let path = format!("{}/modes/{file}", env!("CARGO_MANIFEST_DIR"));
        let mut text = std::fs::read_to_string(&path).unwrap();
        if !sym.is_empty() {
            text = text.replace("\"symmetric\"", sym);
        }
        let eng = GafEngine::from_case(&Case::from_json(&text, file).unwrap()).unwrap();
        let aic = &eng.aic;
        let n = aic.n;
        assert_eq!(aic.groups.len(), ngroups, "{file}");
        let rows = aic.steady_rows();
        assert_eq!(
            matches!(rows, std::borrow::Cow::Borrowed(_)),
            ngroups == 1,
            "{file}"
        );
        if ngroups > 1 {
            assert!(aic.groups.iter().any(|g| g.sign < 0.0), "{file}");
        }
        let at0 = aic
            .unsteady_rows(C64::new(0.0, 0.0), Factor::Direct)
            .unwrap();
        let m = aic.steady_matrix();
        for i in 0..n {
            for j in 0..n {
                let sum: f64 = aic.groups.iter().map(|g| g.sign * g.c0[i * n + j]).sum();
                let r = rows[i * n + j];
                assert!(
                    (r - sum).abs() <= 1e-15 * (1.0 + sum.abs()),
                    "{file} {i} {j}"
                );
                assert!((r - at0[i * n + j].re).abs() <= 1e-15 * (1.0 + r.abs()));
                assert_eq!(r, m[(i, j)], "{file} {i} {j}");
            }
        }
    }
}

/// `RowTerms::add_to` (as dispatched: AVX2 + FMA here when the processor has them) and its
/// baseline build add sign (Kbar_j C_0,j + nx dKbar_j/dxi C_p0,j) to each element, with Kbar
/// in order and reversed (the equal-step path), as written out term by term; with `assign`
/// the same terms replace the elements.
#[test]
fn row_terms_match_the_formula() {
    let n = 13;
    let kb: Vec<KbarValue> = (0..n)
        .map(|j| KbarValue {
            k: C64::new(1.0 - 0.1 * j as f64, 0.3 * j as f64),
            dk_dxi: C64::new(0.02 * j as f64, -0.5 + 0.07 * j as f64),
        })
        .collect();
    let c0: Vec<f64> = (0..n).map(|j| (j as f64 * 0.37).sin()).collect();
    let cp0: Vec<f64> = (0..n).map(|j| (j as f64 * 0.73).cos()).collect();
    for (reversed, assign) in [(false, false), (true, false), (false, true), (true, true)] {
        let terms = RowTerms {
            assign,
            kb: &kb,
            reversed,
            c0: &c0,
            cp0: &cp0,
            m1: None,
            gm: 0.0,
            sign: -1.0,
            nx: 0.6,
        };
        let start: Vec<C64> = (0..n).map(|j| C64::new(j as f64, 1.0)).collect();
        let (mut fast, mut base) = (start.clone(), start.clone());
        terms.add_to(&mut fast);
        if assign {
            terms.add_to_body::<true>(&mut base);
        } else {
            terms.add_to_body::<false>(&mut base);
        }
        for j in 0..n {
            let k = if reversed { kb[n - 1 - j] } else { kb[j] };
            let before = if assign { C64::new(0.0, 0.0) } else { start[j] };
            let want = before - (k.k * c0[j] + k.dk_dxi * (0.6 * cp0[j]));
            assert!((fast[j] - want).norm() < 1e-14, "{reversed} {j}");
            assert!((base[j] - want).norm() < 1e-14, "{reversed} {j}");
        }
    }
}

/// C(s) assembled into a used buffer (`unsteady_rows_in`, as `GafEngine` does between
/// points) equals a fresh assembly exactly, for the table and the direct paths, on a mesh with
/// image groups (whose rows are sums, so a buffer not zeroed would show); through the engine,
/// Q after another point equals a fresh engine's Q.
#[test]
fn reused_buffers_give_fresh_results() {
    let eng = engine("rect_ar4_ground0.5.json");
    let (p1, p2) = (C64::new(-0.1, 0.5), C64::new(0.2, 0.3));
    let tab = eng.table_for(p2, p2.norm()).unwrap();
    let sb = |p: C64| p / eng.b();
    for table in [true, false] {
        let f = || {
            if table {
                Factor::Table(&tab)
            } else {
                Factor::Direct
            }
        };
        let used = eng.aic.unsteady_rows(sb(p1), Factor::Direct).unwrap();
        let again = eng.aic.unsteady_rows_in(sb(p2), f(), used).unwrap();
        let fresh = eng.aic.unsteady_rows(sb(p2), f()).unwrap();
        assert!(again == fresh, "table {table}");
    }
    // a buffer of the wrong size is replaced
    let small = vec![C64::new(1.0, 0.0); 7];
    let r = eng
        .aic
        .unsteady_rows_in(sb(p2), Factor::Direct, small)
        .unwrap();
    assert!(r == eng.aic.unsteady_rows(sb(p2), Factor::Direct).unwrap());
    eng.q_table(p1, 1.0).unwrap();
    let q = eng.q_table(p2, 1.0).unwrap();
    let q_fresh = engine("rect_ar4_ground0.5.json").q_table(p2, 1.0).unwrap();
    assert!(q == q_fresh, "{}", (&q - &q_fresh).norm());
}

/// The refined rule is exact at s = 0 bit for bit: with Kbar_p = 1 and D = 0 at every point
/// (the s = 0 values) the far-field moment and near-field terms add exactly zero, so each row
/// equals the one-point rule's and sum_g sign C_0 (no s = 0 shortcut involved); C_0 and C_p0
/// are the same arrays under both rules. On image groups (ground), a pylon and a duct.
#[test]
fn refined_rule_is_exact_at_zero() {
    let unit = |_: f64, _: f64| {
        Ok(KbarValue {
            k: C64::new(1.0, 0.0),
            dk_dxi: C64::new(0.0, 0.0),
        })
    };
    for file in [
        "rect_ar4_ground0.5.json",
        "swept_wing_pylon.json",
        "duct_vane.json",
    ] {
        let eng = engine(file);
        let refined = &eng.aic;
        assert_eq!(refined.rule, UnsteadyRule::Refined, "the default");
        let one = SteadyAic::assemble_with(&eng.mesh, eng.aic.mach, UnsteadyRule::OnePoint);
        assert!(!refined.near.rows.is_empty() && refined.groups[0].m1.len() == one.n * one.n);
        assert!(one.near.rows.is_empty() && one.groups[0].m1.is_empty());
        for (a, b) in refined.groups.iter().zip(&one.groups) {
            assert!(a.c0 == b.c0 && a.cp0 == b.cp0, "{file}");
        }
        let n = one.n;
        let (mut r, mut o) = (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n]);
        for i in 0..n {
            r.fill(C64::new(0.0, 0.0));
            o.fill(C64::new(0.0, 0.0));
            refined.row_with(i, &mut r, unit).unwrap();
            one.row_with(i, &mut o, unit).unwrap();
            for j in 0..n {
                assert_eq!(r[j].re.to_bits(), o[j].re.to_bits(), "{file} {i} {j}");
                assert_eq!(r[j].im, 0.0, "{file} {i} {j}");
            }
        }
        let z = C64::new(0.0, 0.0);
        assert!(
            refined.unsteady_rows(z, Factor::Direct).unwrap()
                == one.unsteady_rows(z, Factor::Direct).unwrap()
        );
    }
}

/// No sub-panel edge of the near field passes through a receiver on its own strip: every
/// control point lies inside one spanwise sub-panel of its own strip, at least a quarter of
/// the sub-panel width from its edges (the count is odd and the points are at midspan).
#[test]
fn own_control_point_is_inside_a_sub_panel() {
    for file in ["rect_ar4.json", "swept_wing_pylon.json", "duct_vane.json"] {
        let eng = engine(file);
        let mesh = &eng.mesh;
        for (i, p) in mesh.panels.iter().enumerate() {
            let s = &mesh.strips[p.strip];
            let c = eng.aic.ctrl[i];
            let (a, b) = (s.yz[0], s.yz[1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let t = ((c[1] - a[0]) * d[0] + (c[2] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
            let u = t * refined::NEAR_SUB as f64;
            let off = u - u.floor();
            assert!((0.25..=0.75).contains(&off), "{file} panel {i}: t = {t}");
        }
    }
}

/// The refined rule against the sub-panel reference (every sending panel split 9 x 3, each
/// sub-panel with its own Kbar_p and D): its error is under half the one-point rule's on a wing
/// of wide strips and on the duct-vane case (closed, nonplanar; measured: a tenth and a
/// quarter). The reference's chordwise sub-panels hold an error neither rule removes (the
/// chordwise variation of Kbar_p over a panel), hence the duct-vane's smaller gain.
#[test]
fn refined_rule_approaches_the_sub_panel_reference() {
    let wide = r#"{"name": "wide", "flow": {"mach": 0.0, "ref_length": 1.0},
        "symmetry": "symmetric", "surfaces": [{"name": "wing", "kind": "wing", "segments": [{
        "root_le": [0, 0, 0], "root_chord": 2.0, "tip_le": [0, 6, 0], "tip_chord": 2.0,
        "nchord": 4, "nspan": 6}]}],
        "modes": [{"name": "plunge", "kind": "heave"}]}"#;
    let cases = [
        GafEngine::from_case(&Case::from_json(wide, "wide").unwrap()).unwrap(),
        engine("duct_vane.json"),
    ];
    for eng in &cases {
        let one = SteadyAic::assemble_with(&eng.mesh, eng.aic.mach, UnsteadyRule::OnePoint);
        for p in [C64::new(0.0, 0.5), C64::new(0.2, 0.5)] {
            let sb = p / eng.b();
            // twice |p|: the range of |s| X then covers the reference's chordwise sub-panels
            let t = eng.table_for(p, 2.0 * p.norm()).unwrap();
            let f = Factor::Table(&t);
            let reference =
                subpanel::unsteady_rows_subdivided(&eng.aic, &eng.mesh, sb, &f, 9, 3).unwrap();
            let (e_new, m) = max_diff(
                &eng.aic.unsteady_rows(sb, Factor::Direct).unwrap(),
                &reference,
            );
            let (e_old, _) = max_diff(&one.unsteady_rows(sb, Factor::Direct).unwrap(), &reference);
            eprintln!(
                "{} p {p}: one-point {:.2e}, refined {:.2e} of max {m:.2}",
                eng.case.name,
                e_old / m,
                e_new / m
            );
            assert!(e_new < 0.5 * e_old, "{}: {e_new} vs {e_old}", eng.case.name);
        }
    }
}
