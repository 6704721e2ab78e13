//! fit.json (format in the `rfa` module docs): writing a fit with its report, and [`load_fit`].

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{input, read_file, write_file, Result};
use crate::C64;

use super::fit::{FitOutcome, RootSearch};
use super::linear::Samples;
use super::report::{element_scale, errors, Report, EPS};
use super::{Convergence, GustTerms, Rfa};
use crate::case::unit_direction;

/// Format tag of fit.json.
pub const FORMAT: &str = "splane-fit/1";

/// One fit or held-out point with data, fitted value and relative errors.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PointRecord {
    pub p: [f64; 2],
    pub set: String,
    #[serde(rename = "Q")]
    pub q: Vec<Vec<[f64; 2]>>,
    #[serde(rename = "Q_fit")]
    pub q_fit: Vec<Vec<[f64; 2]>>,
    pub error: Vec<Vec<f64>>,
    /// Gust column data, fitted value and relative errors (n each), in gust fits only.
    #[serde(rename = "Qg", default, skip_serializing_if = "Option::is_none")]
    pub qg: Option<Vec<[f64; 2]>>,
    #[serde(rename = "Qg_fit", default, skip_serializing_if = "Option::is_none")]
    pub qg_fit: Option<Vec<[f64; 2]>>,
    #[serde(rename = "error_g", default, skip_serializing_if = "Option::is_none")]
    pub error_g: Option<Vec<f64>>,
}

/// fit.json's top-level "gust" block: the gust field the gust column was computed for and the
/// pure delay factored out of its fit.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GustRecord {
    pub direction: [f64; 3],
    pub x0: f64,
    #[serde(default)]
    pub delay: f64,
}

fn one() -> f64 {
    1.0
}

/// fit.json as stored. An unknown key is refused, as in case files: a misspelt field would
/// otherwise be dropped without a word.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitFile {
    #[serde(default)]
    pub format: String,
    #[serde(default)]
    pub method: String,
    #[serde(default)]
    pub case: String,
    #[serde(default)]
    pub mach: f64,
    #[serde(default = "one")]
    pub ref_length: f64,
    #[serde(default)]
    pub p_normalization: String,
    #[serde(default)]
    pub normalization: String,
    pub modes: Vec<String>,
    #[serde(default)]
    pub nstates: usize,
    #[serde(default)]
    pub lag_roots: Vec<f64>,
    #[serde(rename = "A0")]
    pub a0: Vec<Vec<f64>>,
    #[serde(rename = "A1")]
    pub a1: Vec<Vec<f64>>,
    #[serde(rename = "A2")]
    pub a2: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    #[serde(rename = "R")]
    pub r: Vec<f64>,
    #[serde(rename = "E")]
    pub e: Vec<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gust: Option<GustRecord>,
    #[serde(rename = "A0g", default, skip_serializing_if = "Option::is_none")]
    pub a0g: Option<Vec<f64>>,
    #[serde(rename = "A1g", default, skip_serializing_if = "Option::is_none")]
    pub a1g: Option<Vec<f64>>,
    #[serde(rename = "A2g", default, skip_serializing_if = "Option::is_none")]
    pub a2g: Option<Vec<f64>>,
    #[serde(rename = "Eg", default, skip_serializing_if = "Option::is_none")]
    pub eg: Option<Vec<f64>>,
    #[serde(default)]
    pub options: serde_json::Value,
    #[serde(default)]
    pub points: Vec<PointRecord>,
    #[serde(default)]
    pub report: Option<Report>,
    #[serde(default)]
    pub convergence: Option<Convergence>,
    #[serde(default)]
    pub root_search: Option<RootSearch>,
    #[serde(default)]
    pub cost: f64,
    /// Wall seconds of the fit (printed by `splane fit`, never written: the same input gives
    /// the same file on every run).
    #[serde(default, skip_serializing)]
    pub time_s: f64,
    /// Optional flight condition, the FMU's default U and rho (`splane fmu`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
}

/// Row-major arrays of rows.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

fn cplx_rows(m: &DMatrix<C64>) -> Vec<Vec<[f64; 2]>> {
    (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| [m[(i, j)].re, m[(i, j)].im])
                .collect()
        })
        .collect()
}

/// Matrix from rows, checking the shape (`what` names it in messages).
fn matrix(v: &[Vec<f64>], nr: usize, nc: usize, what: &str, origin: &str) -> Result<DMatrix<f64>> {
    if v.len() != nr || v.iter().any(|r| r.len() != nc) {
        return Err(input(format!(
            "{origin}: {what} must be {nr} x {nc} (rows of {nc} numbers)"
        )));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(input(format!(
            "{origin}: {what} has a NaN or infinite entry"
        )));
    }
    Ok(DMatrix::from_fn(nr, nc, |i, j| v[i][j]))
}

/// Vector of `len` finite numbers (`what` names it in messages).
fn vector(v: &[f64], len: usize, what: &str, origin: &str) -> Result<DVector<f64>> {
    if v.len() != len {
        return Err(input(format!(
            "{origin}: {what} must have {len} numbers, not {}",
            v.len()
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(input(format!(
            "{origin}: {what} has a NaN or infinite entry"
        )));
    }
    Ok(DVector::from_column_slice(v))
}

impl FitFile {
    /// The gust column stored in the file (None when the file has no "gust" block).
    fn gust_terms(&self, n: usize, m: usize, origin: &str) -> Result<Option<GustTerms>> {
        let Some(g) = &self.gust else {
            return Ok(None);
        };
        let need = |v: &Option<Vec<f64>>, len: usize, what: &str| match v {
            Some(v) => vector(v, len, what, origin),
            None => Err(input(format!(
                "{origin}: the \"gust\" block needs \"{what}\" ({len} numbers)"
            ))),
        };
        if !(g.x0.is_finite() && g.delay.is_finite() && g.delay >= 0.0) {
            return Err(input(format!(
                "{origin}: gust x0 = {} and delay = {} must be finite, delay >= 0",
                g.x0, g.delay
            )));
        }
        Ok(Some(GustTerms {
            direction: unit_direction(g.direction, &format!("{origin}: gust"))?,
            x0: g.x0,
            delay: g.delay,
            a0: need(&self.a0g, n, "A0g")?,
            a1: need(&self.a1g, n, "A1g")?,
            a2: need(&self.a2g, n, "A2g")?,
            e: need(&self.eg, m, "Eg")?,
        }))
    }

    /// The common-form model stored in the file, with shape and stability checks.
    pub fn to_rfa(&self, origin: &str) -> Result<Rfa> {
        let n = self.modes.len();
        let m = self.r.len();
        if n == 0 {
            return Err(input(format!("{origin}: fit has no modes")));
        }
        for (j, &r) in self.r.iter().enumerate() {
            if !(r.is_finite() && r < 0.0) {
                return Err(input(format!(
                    "{origin}: R[{j}] = {}: lag roots must be finite and negative (stable)",
                    crate::error::short(r)
                )));
            }
        }
        if !(self.ref_length.is_finite() && self.ref_length > 0.0) {
            return Err(input(format!(
                "{origin}: ref_length = {} must be positive",
                crate::error::short(self.ref_length)
            )));
        }
        // an n x 0 D is written as n empty rows
        Ok(Rfa {
            method: self.method.clone(),
            modes: self.modes.clone(),
            ref_length: self.ref_length,
            mach: self.mach,
            a0: matrix(&self.a0, n, n, "A0", origin)?,
            a1: matrix(&self.a1, n, n, "A1", origin)?,
            a2: matrix(&self.a2, n, n, "A2", origin)?,
            d: matrix(&self.d, n, m, "D", origin)?,
            r: self.r.clone(),
            e: matrix(&self.e, m, n, "E", origin)?,
            gust: self.gust_terms(n, m, origin)?,
        })
    }

    /// Assemble fit.json from a fit, its fit / held-out samples, report and options record.
    pub fn new(
        out: &FitOutcome,
        case: &str,
        normalization: &str,
        fit: &Samples,
        holdout: &Samples,
        report: Report,
        options: serde_json::Value,
    ) -> FitFile {
        let rfa = &out.rfa;
        let scale = element_scale(fit, EPS);
        let mut points = vec![];
        for (set, s) in [("fit", fit), ("holdout", holdout)] {
            let e = errors(rfa, s, &scale);
            for (k, (&p, q)) in s.p.iter().zip(&s.q).enumerate() {
                points.push(PointRecord {
                    p: [p.re, p.im],
                    set: set.into(),
                    q: cplx_rows(q),
                    q_fit: cplx_rows(&rfa.eval(p)),
                    error: rows(&e[k]),
                    qg: None,
                    qg_fit: None,
                    error_g: None,
                });
            }
        }
        let mut g = out.roots.clone();
        g.sort_by(|a, b| a.total_cmp(b));
        FitFile {
            format: FORMAT.into(),
            method: rfa.method.clone(),
            case: case.into(),
            mach: rfa.mach,
            ref_length: rfa.ref_length,
            p_normalization: "p = s b / U".into(),
            normalization: normalization.into(),
            modes: rfa.modes.clone(),
            nstates: rfa.nlag(),
            lag_roots: g,
            a0: rows(&rfa.a0),
            a1: rows(&rfa.a1),
            a2: rows(&rfa.a2),
            d: rows(&rfa.d),
            r: rfa.r.clone(),
            e: rows(&rfa.e),
            gust: rfa.gust.as_ref().map(|g| GustRecord {
                direction: g.direction,
                x0: g.x0,
                delay: g.delay,
            }),
            a0g: rfa.gust.as_ref().map(|g| g.a0.iter().copied().collect()),
            a1g: rfa.gust.as_ref().map(|g| g.a1.iter().copied().collect()),
            a2g: rfa.gust.as_ref().map(|g| g.a2.iter().copied().collect()),
            eg: rfa.gust.as_ref().map(|g| g.e.iter().copied().collect()),
            options,
            points,
            report: Some(report),
            convergence: out.convergence.clone(),
            root_search: out.root_search.clone(),
            cost: out.cost,
            time_s: out.time_s,
            velocity: None,
            density: None,
        }
    }

    /// Fill the points' "Qg", "Qg_fit" and "error_g" from the gust data of the fit and
    /// held-out sets, in the order `new` wrote the points (fit, then held out).
    pub fn add_gust_points(
        &mut self,
        rfa: &Rfa,
        sets: [(&super::gust::GustSamples, &Vec<DVector<f64>>); 2],
    ) {
        let recs = sets
            .into_iter()
            .flat_map(|(s, e)| s.p.iter().zip(&s.qg).zip(e.iter()));
        for (pt, ((&p, q), e)) in self.points.iter_mut().zip(recs) {
            let c = |v: &DVector<C64>| v.iter().map(|z| [z.re, z.im]).collect();
            pt.qg = Some(c(q));
            pt.qg_fit = rfa.eval_gust(p).map(|f| c(&f));
            pt.error_g = Some(e.iter().copied().collect());
        }
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        let text = crate::output::to_json(self, true, "fit.json")?;
        write_file(path, text)
    }
}

/// Read fit.json and return the fitted model (checked: shapes, finite values, R < 0).
pub fn load_fit(path: &Path) -> Result<Rfa> {
    load_fit_file(path)?.to_rfa(&path.display().to_string())
}

/// Read fit.json as stored (with points and report).
pub fn load_fit_file(path: &Path) -> Result<FitFile> {
    let text = read_file(path)?;
    serde_json::from_str(&text).map_err(|e| {
        input(format!(
            "{}: invalid fit.json: {e} (see splane::rfa docs, fit.json)",
            path.display()
        ))
    })
}

/// Fit the points of `g` not listed in `holdout` (indices into g.points) and assemble
/// fit.json with the report on fit and held-out points (the library form of `splane fit`);
/// with `o.gust`, the gust column too (`rfa::gust`), which g must hold.
pub fn fit_gaf(
    g: &crate::gaf::file::GafFile,
    o: &super::fit::FitOptions,
    holdout: &[usize],
    options: serde_json::Value,
) -> Result<(FitOutcome, FitFile, Samples, Samples)> {
    let idx = |keep: bool| -> Vec<usize> {
        (0..g.points.len())
            .filter(|i| holdout.contains(i) != keep)
            .collect()
    };
    let pick = |keep: bool| {
        let idx = idx(keep);
        Samples {
            p: idx.iter().map(|&i| g.points[i].p()).collect(),
            q: idx.iter().map(|&i| g.points[i].matrix()).collect(),
        }
    };
    let (fs, hs) = (pick(true), pick(false));
    let gust = match &o.gust {
        Some(go) => Some((
            go,
            gust_samples(g, &idx(true))?,
            gust_samples(g, &idx(false))?,
        )),
        None => None,
    };
    let mut out = super::fit::fit(&fs, &g.modes, g.ref_length, g.mach, o)?;
    let mut search = None;
    if let Some((go, gf, _)) = &gust {
        let field = g.gust.ok_or_else(|| no_gust(g))?;
        let f = super::gust::fit_with_gust(&mut out, &fs, o, gf, field, go)?;
        out.rfa.gust = Some(f.terms);
        search = f.search;
    }
    let mut rep = super::report::report(&out.rfa, &fs, Some(&hs));
    let mut file_gust = None;
    if let Some((_, gf, gh)) = &gust {
        let scale = super::gust::row_scale(gf, EPS);
        let (ef, eh) = (
            super::gust::gust_errors(&out.rfa, gf, &scale),
            super::gust::gust_errors(&out.rfa, gh, &scale),
        );
        let (fit_rms, fit_max) = super::report::column_stats(&rep.fit, &ef);
        let hold = rep
            .holdout
            .as_ref()
            .map(|h| super::report::column_stats(h, &eh));
        let mut columns = g.modes.clone();
        columns.push("gust".into());
        rep.columns = Some(super::report::ColumnReport {
            columns,
            fit_rms,
            fit_max,
            holdout_rms: hold.as_ref().map(|h| h.0.clone()),
            holdout_max: hold.map(|h| h.1),
            gust_delay: out.rfa.gust.as_ref().map(|t| t.delay).unwrap_or(0.0),
            delay_search: search,
        });
        file_gust = Some((gf.clone(), ef, gh.clone(), eh));
    }
    let mut file = FitFile::new(&out, &g.case, &g.normalization, &fs, &hs, rep, options);
    if let Some((gf, ef, gh, eh)) = file_gust {
        file.add_gust_points(&out.rfa, [(&gf, &ef), (&gh, &eh)]);
    }
    Ok((out, file, fs, hs))
}

/// The error of a gust fit asked of a gaf.json without gust columns.
fn no_gust(g: &crate::gaf::GafFile) -> crate::error::Error {
    input(format!(
        "gaf.json of case '{}' has no gust columns (\"gust\" block and per-point \"Qg\"): \
         compute them with splane gaf CASE --gust, or fit without --gust",
        g.case
    ))
}

/// The gust data of the points `idx` of g (every point must hold "Qg").
fn gust_samples(g: &crate::gaf::GafFile, idx: &[usize]) -> Result<super::gust::GustSamples> {
    if g.gust.is_none() {
        return Err(no_gust(g));
    }
    let mut qg = vec![];
    for &i in idx {
        qg.push(g.points[i].gust_vector().ok_or_else(|| {
            input(format!(
                "gaf.json point {i} (p = {:?}) has no \"Qg\" although the file has a \"gust\" \
                 block: recompute the file with splane gaf CASE --gust",
                g.points[i].p
            ))
        })?);
    }
    Ok(super::gust::GustSamples {
        p: idx.iter().map(|&i| g.points[i].p()).collect(),
        qg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn toy(gust: bool) -> Rfa {
        let (n, m) = (2, 3);
        Rfa {
            method: "minimum-state".into(),
            modes: vec!["a".into(), "b".into()],
            ref_length: 0.5,
            mach: 0.3,
            a0: DMatrix::from_fn(n, n, |i, j| (i + 2 * j) as f64 * 0.3 - 0.1),
            a1: DMatrix::from_fn(n, n, |i, j| (i * j) as f64 * 0.2 + 0.05),
            a2: DMatrix::from_fn(n, n, |i, j| (i + j) as f64 * -0.01),
            d: DMatrix::from_fn(n, m, |i, j| (i + j) as f64 * 0.4 - 0.3),
            r: vec![-0.1, -0.4, -1.3],
            e: DMatrix::from_fn(m, n, |i, j| (2 * i + j) as f64 * 0.1 - 0.2),
            gust: gust.then(|| GustTerms {
                direction: [0.0, 0.0, 1.0],
                x0: -0.25,
                delay: 0.7,
                a0: DVector::from_vec(vec![1.5, -0.2]),
                a1: DVector::from_vec(vec![0.3, 0.1]),
                a2: DVector::from_vec(vec![0.0, 0.0]),
                e: DVector::from_vec(vec![0.2, -0.5, 0.9]),
            }),
        }
    }

    fn roundtrip(r: &Rfa) -> (FitFile, Rfa) {
        let out = FitOutcome {
            rfa: r.clone(),
            roots: r.r.iter().map(|x| -x).collect(),
            cost: 0.0,
            convergence: None,
            root_search: None,
            weights: crate::rfa::Weights::uniform(0, 2),
            time_s: 0.0,
        };
        let s = Samples {
            p: vec![],
            q: vec![],
        };
        let f = FitFile::new(
            &out,
            "toy",
            "",
            &s,
            &s,
            Report::default(),
            serde_json::Value::Null,
        );
        let text = serde_json::to_string(&f).unwrap();
        let back: FitFile = serde_json::from_str(&text).unwrap();
        let rfa = back.to_rfa("toy").unwrap();
        (back, rfa)
    }

    /// The gust terms survive fit.json; a fit without them loads with gust None.
    #[test]
    fn gust_terms_roundtrip() {
        let r = toy(true);
        let (_, back) = roundtrip(&r);
        assert_eq!(back.gust, r.gust);
        let (f, back) = roundtrip(&toy(false));
        assert!(back.gust.is_none() && f.a0g.is_none());
        let text = serde_json::to_string(&f).unwrap();
        assert!(!text.contains("A0g") && !text.contains("\"gust\""));
    }

    /// eval_gust against the formula written out at one point.
    #[test]
    fn eval_gust_formula() {
        let r = toy(true);
        let g = r.gust.clone().unwrap();
        let p = C64::new(-0.2, 0.8);
        let q = r.eval_gust(p).unwrap();
        for i in 0..2 {
            let mut want = C64::new(g.a0[i], 0.0) + g.a1[i] * p + g.a2[i] * p * p;
            for j in 0..3 {
                want += r.d[(i, j)] * g.e[j] * p / (p - r.r[j]);
            }
            want *= (-p * g.delay).exp();
            assert!((q[i] - want).norm() < 1e-14 * want.norm());
        }
        assert!(toy(false).eval_gust(p).is_none());
    }

    /// A gust block with a missing vector or a zero direction is refused with its name.
    #[test]
    fn gust_block_checked() {
        let (f, _) = roundtrip(&toy(true));
        let mut g = f.clone();
        g.eg = None;
        let e = g.to_rfa("x").unwrap_err().to_string();
        assert!(e.contains("Eg"), "{e}");
        let mut g = f.clone();
        g.gust.as_mut().unwrap().direction = [0.0; 3];
        let e = g.to_rfa("x").unwrap_err().to_string();
        assert!(e.contains("direction"), "{e}");
        let mut g = f;
        g.a1g = Some(vec![1.0]);
        let e = g.to_rfa("x").unwrap_err().to_string();
        assert!(e.contains("A1g must have 2"), "{e}");
    }
}
