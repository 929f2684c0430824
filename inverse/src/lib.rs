//! # inverse
//!
//! Identifies the unknown input forces of a linear time-invariant
//! state-space model from measured outputs. The main job: a model, its
//! sampled outputs with noise, the force identified by exact Tikhonov
//! dynamic programming ([`Method::Dp`]) and checked against the truth.
//!
//! ```
//! use inverse::*;
//! use nalgebra::{DMatrix, DVector};
//! // 1200 kg on a 1 MN/m spring: x = [u (m); u' (m/s)], force f (N) in, acceleration (m/s²) out
//! let (m, k) = (1200.0, 1e6);
//! let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / m, 0.0]);
//! let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]);
//! let (g, j) = (a.rows(1, 1).into_owned(), b.rows(1, 1).into_owned());
//! let model = ContinuousModel::unnamed(a, b, g, j).unwrap();
//! let d = discretize(&model, 1e-3, Hold::Zoh).unwrap(); // 1 kHz
//! let n = 2000;
//! let f = DMatrix::from_fn(1, n, |_, i| 1e4 * (0.013 * i as f64).sin());
//! let (_, y) = d.simulate(&DVector::zeros(2), &f, &DMatrix::zeros(0, n)).unwrap();
//! let y = y.map_with_location(|_, i, v| v + 0.05 * (2.3 * i as f64).sin()); // sensor noise
//! // λ1 = 1/σ² for σ = 0.05 m/s², λ2 = (1e-6 /N)² (a weak force prior)
//! let w = Weights::from_noise_std(&[0.05], &[1e-12]).unwrap();
//! let x0 = InitialState::Given(DVector::zeros(2));
//! let pr = Problem::new(d, y, DMatrix::zeros(0, n), w, x0).unwrap();
//! let sol = solve(&pr, &SolveOptions::new(Method::Dp)).unwrap();
//! let err = relative_error(sol.forces.as_slice(), f.as_slice());
//! assert!(err < 0.01, "relative L2 error of the identified force {err}");
//! ```
//!
//! Beyond that: exact sampling (Van Loan ZOH/FOH, [`discretize()`]),
//! Tikhonov-regularized least squares by dynamic programming, exact and
//! steady-state ([`Method::DpSteady`]), with posterior σ; peer estimators
//! (augmented Kalman filter + RTS, Gillijns–De Moor, fixed-lag smoother);
//! regularization-weight choice (L-curve, GCV, discrepancy principle,
//! [`regularization`]) and an identifiability report ([`identifiability`]).
//!
//! Generic over any continuous LTI model ([`ContinuousModel`], from the
//! shared `lti` crate); knows nothing of rapier or of the vehicle models.
//! Formulas: `docs/inverse.md` §1–3 (cited per module).

pub mod discretize;
pub mod error;
pub mod fixed_lag;
pub mod identifiability;
pub mod kalman;
mod matmul;
pub mod model;
pub mod problem;
pub mod problem_import;
pub mod progress;
pub mod regularization;
pub mod solver;
mod tikhonov;

pub use discretize::{DiscreteModel, Hold, auto_scaling, discretize};
pub use error::{InverseError, Result};
pub use model::{ContinuousModel, Scaling};
pub use problem::{DummyDisplacements, InitialState, Problem, Weights};
pub use solver::{
    CostTerms, Method, Solution, SolveOptions, pearson_gamma, reconstruct_outputs, relative_error,
    solve, solve_with_combination_sigma,
};
