//! Reading back a problem written by [`Problem::export_json`] (format
//! `railtwin-inverse-problem-1`), so an exported identification can be solved
//! again, elsewhere or later, with the same numbers.
//!
//! Everything is checked before a solver sees it: the format tag, each
//! matrix's `{nrows, ncols, data}` (the data length equals nrows·ncols, every
//! entry finite), the shapes of Φ (n×n), Γ (n×m), Γ_k (n×k), G (p×n), J (p×m),
//! J_k (p×k) against the name lists, 0 < dt ≤ 1 h, and then the record,
//! weights and initial state by [`Problem::new`] (which also chooses the
//! scaling again, by [`crate::auto_scaling`], as the export does not carry it).
//!
//! An FOH export is in the solver's ξ coordinates without the state change
//! back to x (`hold = "foh-xi-form"`): the imported model solves for the same
//! forces, and its states are ξ.

use nalgebra::DMatrix;
use serde::Deserialize;

use crate::discretize::{DiscreteModel, Hold};
use crate::error::{InverseError, Result};
use crate::problem::{DummyDisplacements, InitialState, Problem, Weights};

/// The format tag of [`Problem::export_json`].
pub const EXPORT_FORMAT: &str = "railtwin-inverse-problem-1";

/// Longest sample interval accepted, s.
const MAX_DT_S: f64 = 3600.0;

#[derive(Deserialize)]
struct Mat {
    nrows: usize,
    ncols: usize,
    data: Vec<f64>,
}

#[derive(Deserialize)]
struct Export {
    format: String,
    dt: f64,
    hold: String,
    phi: Mat,
    gamma: Mat,
    gamma_k: Mat,
    g: Mat,
    j: Mat,
    jk: Mat,
    state_names: Vec<String>,
    input_names: Vec<String>,
    known_input_names: Vec<String>,
    output_names: Vec<String>,
    lambda1: Mat,
    lambda2: Mat,
    lambda_diff: Option<Mat>,
    initial: InitialState,
    y: Mat,
    u: Mat,
    dummy_displacements: Option<DummyDisplacements>,
}

fn invalid(source: &str, field: &str, reason: impl Into<String>) -> InverseError {
    InverseError::Invalid {
        field: format!("{source}: {field}"),
        reason: reason.into(),
    }
}

/// The matrix `m` named `field`, of `rows` x `cols` (`None`: any).
fn matrix(
    source: &str,
    field: &str,
    m: Mat,
    rows: Option<usize>,
    cols: Option<usize>,
) -> Result<DMatrix<f64>> {
    let len = m.nrows.checked_mul(m.ncols);
    if len != Some(m.data.len()) {
        return Err(invalid(
            source,
            field,
            format!(
                "{} x {} but {} values in data",
                m.nrows,
                m.ncols,
                m.data.len()
            ),
        ));
    }
    for (want, got, what) in [(rows, m.nrows, "rows"), (cols, m.ncols, "columns")] {
        if let Some(w) = want.filter(|&w| w != got) {
            return Err(invalid(
                source,
                field,
                format!("{got} {what}, expected {w} (from the name lists)"),
            ));
        }
    }
    if let Some(i) = m.data.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            source,
            field,
            format!(
                "entry ({}, {}) is {}; expected finite values",
                i % m.nrows.max(1),
                i / m.nrows.max(1),
                m.data[i]
            ),
        ));
    }
    Ok(DMatrix::from_vec(m.nrows, m.ncols, m.data))
}

impl Problem {
    /// The problem of an [`Problem::export_json`] text; `source` names it in
    /// errors (e.g. the file path). See the module doc for what is checked.
    pub fn from_export_json(text: &str, source: &str) -> Result<Problem> {
        let e: Export = serde_json::from_str(text)
            .map_err(|err| invalid(source, "JSON", format!("not a problem export: {err}")))?;
        if e.format != EXPORT_FORMAT {
            return Err(invalid(
                source,
                "format",
                format!("{:?}; expected {EXPORT_FORMAT:?}", e.format),
            ));
        }
        let hold = match e.hold.as_str() {
            "zoh" => Hold::Zoh,
            "foh-xi-form" => Hold::Foh,
            other => {
                return Err(invalid(
                    source,
                    "hold",
                    format!("{other:?}; expected \"zoh\" or \"foh-xi-form\""),
                ));
            }
        };
        if !(e.dt.is_finite() && e.dt > 0.0 && e.dt <= MAX_DT_S) {
            return Err(invalid(
                source,
                "dt",
                format!("{} s; expected 0 < dt <= {MAX_DT_S} s", e.dt),
            ));
        }
        let (n, m, k, p) = (
            e.state_names.len(),
            e.input_names.len(),
            e.known_input_names.len(),
            e.output_names.len(),
        );
        let model = DiscreteModel {
            phi: matrix(source, "phi", e.phi, Some(n), Some(n))?,
            gamma: matrix(source, "gamma", e.gamma, Some(n), Some(m))?,
            gamma_k: matrix(source, "gamma_k", e.gamma_k, Some(n), Some(k))?,
            g: matrix(source, "g", e.g, Some(p), Some(n))?,
            j: matrix(source, "j", e.j, Some(p), Some(m))?,
            jk: matrix(source, "jk", e.jk, Some(p), Some(k))?,
            dt: e.dt,
            hold,
            foh_offset: None,
            state_names: e.state_names,
            input_names: e.input_names,
            known_input_names: e.known_input_names,
            output_names: e.output_names,
        };
        let weights = Weights {
            lambda1: matrix(source, "lambda1", e.lambda1, Some(p), Some(p))?,
            lambda2: matrix(source, "lambda2", e.lambda2, Some(m), Some(m))?,
            lambda_diff: e
                .lambda_diff
                .map(|d| matrix(source, "lambda_diff", d, Some(m), Some(m)))
                .transpose()?,
        };
        let y = matrix(source, "y", e.y, Some(p), None)?;
        let u = matrix(source, "u", e.u, Some(k), Some(y.ncols()))?;
        let problem = Problem::new(model, y, u, weights, e.initial)?;
        match e.dummy_displacements {
            Some(d) => problem.with_dummy_displacements(d),
            None => Ok(problem),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ContinuousModel, SolveOptions, discretize, solve};

    /// A 1-DOF oscillator (k 1e4 N/m, c 20 N·s/m, m 1 kg) with an acceleration
    /// and a displacement sensor, 200 samples of a sine force.
    fn problem() -> Problem {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e4, -20.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 2, &[-1e4, -20.0, 1.0, 0.0]);
        let d = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        let cm = ContinuousModel::new(
            a,
            b,
            DMatrix::zeros(2, 0),
            c,
            d,
            DMatrix::zeros(2, 0),
            vec!["x_m".into(), "v_m/s".into()],
            vec!["f_N".into()],
            vec![],
            vec!["acc_mps2".into(), "x_m".into()],
        )
        .unwrap();
        let dm = discretize(&cm, 1e-3, Hold::Zoh).unwrap();
        let n = 200;
        let y = DMatrix::from_fn(2, n, |r, c| {
            let t = c as f64 * 1e-3;
            if r == 0 {
                (60.0 * t).sin()
            } else {
                1e-4 * (60.0 * t).sin()
            }
        });
        Problem::new(
            dm,
            y,
            DMatrix::zeros(0, n),
            Weights::from_noise_std(&[0.01, 1e-6], &[1e-8]).unwrap(),
            InitialState::Given(nalgebra::DVector::zeros(2)),
        )
        .unwrap()
    }

    #[test]
    fn an_export_reads_back_to_the_same_problem_and_forces() {
        let p = problem();
        let q = Problem::from_export_json(&p.export_json().unwrap(), "test.json").unwrap();
        assert_eq!(p, q);
        let opts = SolveOptions::new(crate::Method::Dp);
        let (a, b) = (solve(&p, &opts).unwrap(), solve(&q, &opts).unwrap());
        assert_eq!(a.forces, b.forces);
    }

    /// Found by the exported-problem fuzz target: a finite but huge sample
    /// passed validation and the solver returned non-finite forces.
    #[test]
    fn a_sample_of_1e308_is_an_error_not_a_result() {
        let mut p = problem();
        p.y[(0, 0)] = 1e308;
        let e = solve(&p, &SolveOptions::new(crate::Method::Dp)).unwrap_err();
        assert!(e.to_string().contains("overflow double precision"), "{e}");
    }

    #[test]
    fn bad_exports_are_refused_naming_the_field() {
        let text = problem().export_json().unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let cases: [(&str, serde_json::Value, &str); 4] = [
            ("format", "other".into(), "format"),
            ("dt", (-1.0).into(), "dt"),
            (
                "phi",
                serde_json::json!({"nrows": 2, "ncols": 2, "data": [1.0, 0.0, 0.0]}),
                "phi",
            ),
            (
                "g",
                serde_json::json!({"nrows": 3, "ncols": 2, "data": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}),
                "g",
            ),
        ];
        for (key, bad, field) in cases {
            let old = v[key].clone();
            v[key] = bad;
            let e = Problem::from_export_json(&v.to_string(), "p.json").unwrap_err();
            assert!(e.to_string().contains(&format!("p.json: {field}")), "{e}");
            v[key] = old;
        }
        let e = Problem::from_export_json("[1, 2", "p.json").unwrap_err();
        assert!(e.to_string().contains("p.json"), "{e}");
    }
}
