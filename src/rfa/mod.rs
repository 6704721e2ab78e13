//! Rational function approximations of Q(p) (Roger; Karpel minimum-state), in one common form
//!
//!   Q(p) ~ A0 + A1 p + A2 p^2 + D (p I - R)^(-1) E p,      R = diag(r), r_j < 0,
//!
//! Roger's p/(p + g_j) A_(j+2) terms are the special case D = [I I ...], r = -g_j (n each),
//! E = [A_3; A_4; ...]. p = s b / U is nondimensional; the matrices are nondimensional in the
//! sense of gaf.json (Q in case length units, per unit dynamic pressure).
//!
//! # fit.json (written by `splane fit`, read by [`load_fit`])
//! ```text
//! { "format": "splane-fit/1",
//!   "method": "roger" | "minimum-state",
//!   "case": str, "mach": float,
//!   "ref_length": float,                       // b
//!   "p_normalization": "p = s b / U",          // s the Laplace variable, U the airspeed
//!   "normalization": str,                      // what Q is divided by (copied from gaf.json)
//!   "modes": [str, ...],                       // n, matrix order as in gaf.json
//!   "nstates": m,                              // lag states (Roger: n x number of roots)
//!   "lag_roots": [g_1, ...],                   // distinct g_j > 0 of p/(p + g_j); poles p = -g_j
//!   "A0", "A1", "A2": [[float] x n] x n,       // row-major arrays of rows
//!   "D": [[float] x m] x n, "R": [float] x m (all < 0, the diagonal), "E": [[float] x n] x m,
//!   "gust": { "direction": [dx, dy, dz], "x0": float, "delay": float },  // gust fits only:
//!   "A0g", "A1g", "A2g": [float] x n, "Eg": [float] x m,                 // see GustTerms
//!   "options": { "p2", "exact_at_zero", "exact_at": [re, im] | null, "weighting",
//!                "optimize_roots", "roots_rule", ... },
//!   "points": [ { "p": [re, im], "set": "fit" | "holdout",
//!                 "Q": [[[re, im]]], "Q_fit": [[[re, im]]],     // n x n
//!                 "error": [[float]],                            // relative error, see below
//!                 "Qg", "Qg_fit": [[re, im]] x n, "error_g": [float] x n } ],  // gust fits only
//!   "report": { "error_definition": str, "eps": float,
//!               "fit": Stats, "holdout": Stats | null },
//!   "convergence": { "iterations", "converged", "history": [J...] } | null,
//!   "root_search": { "evaluations", "initial_roots", "initial_cost", "final_cost" } | null,
//!   "cost": float }                            // weighted LS cost J at the solution
//! Stats = { "rms", "max", "max_abs", "worst": { "i", "j", "row", "col", "max" },
//!           "element_max": [[float]], "element_rms": [[float]], "npoints" }
//! ```
//! The relative error of element (i, j) at point p_k is
//! `e_kij = |Q_fit,ij(p_k) - Q_ij(p_k)| / max(max_(fit points) |Q_ij|, eps max_(fit points, all ij) |Q|)`,
//! eps = 0.01 (so tiny elements are measured against 1% of the largest); "rms" is the root mean
//! square of e over all points and elements of the set, "max" its maximum, "max_abs" the largest
//! |Q_fit - Q| divided by the largest |Q| of the fit points.
//! Only "modes", "ref_length", "A0", "A1", "A2", "D", "R", "E" are required by [`load_fit`];
//! a file with a "gust" block must also give "A0g", "A1g", "A2g" and "Eg" (a file without one
//! loads with [`Rfa::gust`] None).
//!
//! The evaluation in both methods weights the squared residual by (w_k W_ij)^2, w_k per point and
//! W_ij per element ([`linear::Weights`]).

pub mod file;
pub mod fit;
pub mod gust;
pub mod linear;
pub mod minimum_state;
pub mod optimize;
pub mod report;
pub mod roger;
pub mod study;
pub mod synthetic;

pub use file::{load_fit, FitFile};
pub use fit::{fit, FitOptions, FitOutcome, Method};
pub use linear::{Samples, Structure, Weights};
pub use splane_model::rfa::{GustTerms, Rfa};

/// Minimum-state alternating least squares report.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Convergence {
    pub iterations: usize,
    pub converged: bool,
    /// Weighted cost J = sum (w_k W_ij)^2 |Q_fit - Q|^2: [0] at the start, then after each
    /// iteration.
    pub history: Vec<f64>,
    /// Wall seconds (printed by `splane fit`, never written: a file is the same on every run).
    #[serde(default, skip_serializing)]
    pub time_s: f64,
}
