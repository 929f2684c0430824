//! One interface for all force-identification methods: [`solve`] with a
//! [`Method`] returns a [`Solution`] (forces, states, fitted outputs, ±σ,
//! cost terms) in physical units.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::problem::Problem;
pub use crate::tikhonov::CostTerms;
use crate::tikhonov::Lq;
use crate::tikhonov::covariance::{covariance, forward_and_covariance};
use crate::tikhonov::dare::steady_dare;
use crate::tikhonov::riccati::{SteadyTarget, backward, forward, initial_state};
use crate::tikhonov::steady::{SteadySweep, steady_refined};

/// Identification method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Method {
    /// Exact Tikhonov solution by the backward Riccati-type recursion and the
    /// forward pass (O(N n³) time; the gains are not stored per step but
    /// recomputed block by block from checkpoints, O(√N) memory for them,
    /// bit-identical to storing them: `tikhonov::riccati`, "Storage").
    Dp,
    /// Same cost, same exact solution, with the steady-state gains K∞ over the
    /// whole record: the finite record's terminal condition is restored by a
    /// terminal correction of the steady sweep (terminal value zᵀR∞z + sᵀz
    /// with s from one r x r linear system built from the closed-loop Gramian;
    /// derivation in `tikhonov::steady::steady_exact`), so no step needs the time-varying
    /// Riccati recursion and the cost is O(N n²) plus O(n³ log N);
    /// [`Solution::exact_tail_steps`] is 0. Equal to `dp` up to rounding
    /// (1e-10 … 1e-14 relative in the tests).
    ///
    /// Used when σ is not requested and the DARE solution passes its checks
    /// (relative fixed-point residual and invariance defect of the
    /// cost-observable subspace ≤ 1e-13, `tikhonov::dare::DARE_TOL`); with
    /// both ≤ 1e-7 (`tikhonov::steady::REFINE_TOL`) and a given initial state
    /// the sweep is refined iteratively with the gradient of the true cost
    /// (`tikhonov::steady::steady_refined`). Otherwise (σ needs per-step
    /// gains; a free initial state with an inaccurate DARE; a DARE worse than
    /// 1e-7 or a refinement that does not contract, as with nearly
    /// unobservable marginal modes) the exact recursion runs over the tail
    /// until the gains have converged
    /// to `gain_tol` (relative Frobenius norm; agreement with the DARE
    /// solution, or the predicted remaining change of a geometric decay), then
    /// those gains are frozen; the tail length is reported in
    /// [`Solution::exact_tail_steps`]; it is set by the closed-loop damping
    /// (docs/inverse.md §1.6 item 7), not by the record.
    DpSteady {
        /// Relative gain tolerance for leaving the exact tail (e.g. 1e-10).
        gain_tol: f64,
    },
    /// Augmented Kalman filter with a random-walk force model plus RTS
    /// smoother (Lourens et al. 2012). Uses λd⁻¹ as the random-walk covariance
    /// (first-order weights required); λ2 is ignored.
    Akf,
    /// Gillijns–De Moor joint input–state filter with feedthrough (causal, no
    /// force prior; needs rank J = m).
    Gdf,
    /// Online fixed-lag estimator emitting f_{t−L|t} (exact zeroth-order
    /// Tikhonov on the data up to t), latency `lag` samples.
    FixedLag {
        /// Latency L in samples.
        lag: usize,
    },
}

impl Method {
    /// `dp-steady` with the default gain tolerance 1e-9.
    pub fn dp_steady() -> Self {
        Method::DpSteady { gain_tol: 1e-9 }
    }
}

/// Options of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolveOptions {
    /// Method.
    pub method: Method,
    /// Compute the posterior standard deviation of each force (and, for the
    /// DP methods, the influence trace for GCV). Costs O(N n³) extra.
    pub sigma: bool,
}

impl SolveOptions {
    /// `method` without σ.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            sigma: false,
        }
    }
    /// `method` with σ.
    pub fn with_sigma(method: Method) -> Self {
        Self {
            method,
            sigma: true,
        }
    }
}

/// Result of an identification, physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Method used.
    pub method: Method,
    /// Identified forces f_n (m x N).
    pub forces: DMatrix<f64>,
    /// Estimated states x_n (n x N; physical, FOH offset added back).
    pub states: DMatrix<f64>,
    /// Fitted outputs ŷ_n = G x_n + J f_n + J_k u_n (p x N).
    pub outputs: DMatrix<f64>,
    /// Posterior standard deviation of each force (m x N), if requested.
    pub sigma: Option<DMatrix<f64>>,
    /// Cost terms of the returned trajectory under the problem's weights.
    pub cost: CostTerms,
    /// DP methods: value function F_1(x_1) plus prior, equal to `cost.total`
    /// for the exact optimum.
    pub value_function: Option<f64>,
    /// DP methods with σ: trace of the influence matrix ∂ŷ/∂y (for GCV).
    pub influence_trace: Option<f64>,
    /// DP methods: number of final steps solved with exact time-varying gains
    /// (`dp`: N; `dp-steady`: 0 with the terminal-corrected steady sweep,
    /// else the exact tail).
    pub exact_tail_steps: Option<usize>,
}

/// Identify the forces of `problem` with the chosen method.
///
/// Without feedthrough (J = 0, ZOH) the last force f_N influences no output,
/// so every Tikhonov method returns exactly f_N = 0 (end effect; trim or pad
/// the record, docs/inverse.md §1.6 item 1).
///
/// A solution that is not finite (data or weights so large that double
/// precision overflows, e.g. a sample of 1e308 m/s²) is an error, never a
/// result.
pub fn solve(problem: &Problem, opts: &SolveOptions) -> Result<Solution> {
    finite(solve_method(problem, opts)?, problem.y.amax())
}

/// The solution when its forces, states, outputs and σ are finite.
fn finite(sol: Solution, y_max: f64) -> Result<Solution> {
    let parts = [
        ("forces", Some(&sol.forces)),
        ("states", Some(&sol.states)),
        ("outputs", Some(&sol.outputs)),
        ("sigma", sol.sigma.as_ref()),
    ];
    for (name, m) in parts {
        if let Some(m) = m {
            if let Some(i) = m.iter().position(|v| !v.is_finite()) {
                let rows = m.nrows().max(1);
                return Err(crate::error::InverseError::Invalid {
                    field: format!("solution {name}"),
                    reason: format!(
                        "non-finite value at row {}, step {}: the data or the weights overflow double precision (largest |y| {:e})",
                        i % rows,
                        i / rows,
                        y_max
                    ),
                });
            }
        }
    }
    Ok(sol)
}

fn solve_method(problem: &Problem, opts: &SolveOptions) -> Result<Solution> {
    if problem.dummy.is_some()
        && matches!(
            opts.method,
            Method::Akf | Method::Gdf | Method::FixedLag { .. }
        )
    {
        return Err(crate::error::InverseError::Invalid {
            field: "method".into(),
            reason: format!(
                "{:?} does not implement dummy displacement measurements; use dp or dp-steady, or build the problem without them",
                opts.method
            ),
        });
    }
    let lq = Lq::from_problem(problem)?;
    match opts.method {
        Method::Dp => solve_dp(problem, &lq, opts, None),
        Method::DpSteady { gain_tol } => {
            let dare = steady_dare(&lq).ok();
            if let (Some(d), false) = (dare.as_ref(), opts.sigma) {
                if let Some(sweep) = steady_refined(&lq, d)? {
                    return solve_steady_exact(problem, &lq, opts, sweep);
                }
            }
            // with σ (the covariance pass needs per-step gains), or when the
            // DARE is not accurate enough for the terminal correction: the
            // exact recursion over the tail until the gains have converged,
            // then frozen gains. The DARE only speeds up the switch; if it
            // fails the geometric convergence test alone decides (the frozen
            // gains are exact gains).
            let k_inf = dare.map(|d| d.k);
            solve_dp(
                problem,
                &lq,
                opts,
                Some(SteadyTarget {
                    k_inf,
                    tol: gain_tol,
                }),
            )
        }
        Method::Akf => crate::kalman::solve_akf(problem, &lq, opts),
        Method::Gdf => crate::kalman::solve_gdf(problem, &lq, opts),
        Method::FixedLag { lag } => crate::fixed_lag::fixed_lag_solve(problem, lag),
    }
}

fn solve_steady_exact(
    problem: &Problem,
    lq: &Lq,
    opts: &SolveOptions,
    sweep: SteadySweep,
) -> Result<Solution> {
    let SteadySweep {
        zs,
        fs,
        fit,
        cost,
        value,
    } = sweep;
    let mut sol = if lq.nz == lq.nx && !lq.has_known_response && problem.model.foh_offset.is_none()
    {
        // the states are z itself: unscale the sweep's buffers in place
        assemble_owned(problem, opts.method, zs, fs, fit, cost)
    } else {
        assemble_with_fit(problem, lq, opts.method, &zs, &fs, Some(fit), None, cost)?
    };
    sol.value_function = Some(value);
    sol.exact_tail_steps = Some(0);
    Ok(sol)
}

fn solve_dp(
    problem: &Problem,
    lq: &Lq,
    opts: &SolveOptions,
    steady: Option<SteadyTarget>,
) -> Result<Solution> {
    Ok(solve_dp_combos(problem, lq, opts, steady, None)?.0)
}

/// [`solve_dp`], with σ of the scaled combinations `combos` when given.
fn solve_dp_combos(
    problem: &Problem,
    lq: &Lq,
    opts: &SolveOptions,
    steady: Option<SteadyTarget>,
    combos: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
) -> Result<(Solution, Option<DMatrix<f64>>)> {
    let bw = backward(lq, opts.sigma, steady)?;
    let (z1, p1, prior) = initial_state(lq, &bw);
    let value_of = |z1: &nalgebra::DVector<f64>| z1.dot(&(&bw.r1 * z1)) + z1.dot(&bw.s1) + bw.q1;
    let ((zs, fs, cost), (sigma, trace, csig)) = if opts.sigma && bw.checkpoints.is_some() {
        // one sweep over the recomputed blocks for both passes
        let (fw, (s, t, c)) = forward_and_covariance(lq, &bw, &z1, prior, &p1, combos)?;
        (fw, (Some(s), Some(t), c))
    } else if opts.sigma {
        let fw = forward(lq, &bw, &z1, prior)?;
        let (s, t, c) = covariance(lq, &bw, &p1, combos)?;
        (fw, (Some(s), Some(t), c))
    } else {
        (forward(lq, &bw, &z1, prior)?, (None, None, None))
    };
    let value = value_of(&z1) + prior;
    let mut sol = assemble(problem, lq, opts.method, &zs, &fs, sigma, cost)?;
    sol.value_function = Some(value);
    sol.influence_trace = trace;
    sol.exact_tail_steps = Some(bw.exact_steps(lq));
    Ok((sol, csig))
}

/// [`solve`] with ±σ (`dp` or `dp-steady`), and also the posterior standard
/// deviation of the linear combinations `e·x_n + f·f_n` of the states and
/// forces at every step (q x N, physical units): row r of `e` (q x
/// n_states) and of `f` (q x n_inputs) define combination r. Examples: the
/// sum of two wheel forces (`e = 0`, `f` = two ones), a force of a
/// shaping-filter model that lives partly in the states, or a model output
/// `G x + J f` (virtual sensing). Same smoother view as [`Solution::sigma`]
/// (docs/inverse.md §1.7); the states are the solver-form states of the
/// model (for FOH the `ξ` coordinates).
pub fn solve_with_combination_sigma(
    problem: &Problem,
    method: Method,
    e: &DMatrix<f64>,
    f: &DMatrix<f64>,
) -> Result<(Solution, DMatrix<f64>)> {
    let (n, m) = (problem.model.n_states(), problem.model.n_inputs());
    if e.ncols() != n || f.ncols() != m || e.nrows() != f.nrows() {
        return Err(crate::error::InverseError::Invalid {
            field: "combinations".into(),
            reason: format!(
                "e is {}x{} and f is {}x{}; expected q x {n} and q x {m}",
                e.nrows(),
                e.ncols(),
                f.nrows(),
                f.ncols()
            ),
        });
    }
    let opts = SolveOptions::with_sigma(method);
    let steady = match method {
        Method::Dp => None,
        Method::DpSteady { gain_tol } => Some(SteadyTarget {
            k_inf: None,
            tol: gain_tol,
        }),
        other => {
            return Err(crate::error::InverseError::Invalid {
                field: "method".into(),
                reason: format!("combination σ is implemented for dp and dp-steady, not {other:?}"),
            });
        }
    };
    let lq = Lq::from_problem(problem)?;
    // scaled coordinates: x = S_x x_s, f = S_f f_s; z = [x; f_{n−1}] pads e
    let s = &problem.scaling;
    let q = e.nrows();
    let mut es = DMatrix::zeros(q, lq.nz);
    for r in 0..q {
        for c in 0..n {
            es[(r, c)] = e[(r, c)] * s.state[c];
        }
    }
    let mut fs = f.clone();
    for r in 0..q {
        for c in 0..m {
            fs[(r, c)] *= s.input[c];
        }
    }
    let (sol, csig) = solve_dp_combos(problem, &lq, &opts, steady, Some((&es, &fs)))?;
    let csig = csig.ok_or_else(|| crate::error::InverseError::Invalid {
        field: "combinations".into(),
        reason: "the covariance pass returned no combination σ".into(),
    })?;
    Ok((sol, csig))
}

/// Turn scaled z-trajectories into a physical [`Solution`].
pub(crate) fn assemble(
    problem: &Problem,
    lq: &Lq,
    method: Method,
    zs: &DMatrix<f64>,
    fs: &DMatrix<f64>,
    sigma_scaled: Option<DMatrix<f64>>,
    cost: CostTerms,
) -> Result<Solution> {
    assemble_with_fit(problem, lq, method, zs, fs, None, sigma_scaled, cost)
}

/// [`assemble_with_fit`] for zeroth-order weights without known inputs and
/// with ZOH (states = z, outputs = fit): the buffers are unscaled in place
/// instead of copied.
fn assemble_owned(
    problem: &Problem,
    method: Method,
    mut states: DMatrix<f64>,
    mut forces: DMatrix<f64>,
    mut outputs: DMatrix<f64>,
    cost: CostTerms,
) -> Solution {
    let s = &problem.scaling;
    let unscale = |m: &mut DMatrix<f64>, sc: &nalgebra::DVector<f64>| {
        for mut col in m.column_iter_mut() {
            for (v, f) in col.iter_mut().zip(sc.iter()) {
                *v *= f;
            }
        }
    };
    unscale(&mut forces, &s.input);
    unscale(&mut states, &s.state);
    unscale(&mut outputs, &s.output);
    Solution {
        method,
        forces,
        states,
        outputs,
        sigma: None,
        cost,
        value_function: None,
        influence_trace: None,
        exact_tail_steps: None,
    }
}

/// [`assemble`] with the scaled fit `Gz z + J f` when it is already known.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble_with_fit(
    problem: &Problem,
    lq: &Lq,
    method: Method,
    zs: &DMatrix<f64>,
    fs: &DMatrix<f64>,
    fit: Option<DMatrix<f64>>,
    sigma_scaled: Option<DMatrix<f64>>,
    cost: CostTerms,
) -> Result<Solution> {
    let s = &problem.scaling;
    let nx = lq.nx;
    let nn = lq.n_steps;
    // scaled fitted outputs: Gz z + J f + (known-input response)
    let yhat_s = match (fit, lq.has_known_response) {
        (Some(f), true) => f + &lq.yu,
        (Some(f), false) => f,
        (None, true) => &lq.gz * zs + &lq.j * fs + &lq.yu,
        (None, false) => &lq.gz * zs + &lq.j * fs,
    };
    let xs_s = if lq.has_known_response {
        zs.rows(0, nx) + &lq.xu
    } else {
        zs.rows(0, nx).into_owned()
    };
    let mut forces = fs.clone();
    let mut xs = xs_s;
    let mut outputs = yhat_s;
    // undo the scaling row by row (column by column in memory)
    let unscale = |m: &mut DMatrix<f64>, sc: &nalgebra::DVector<f64>| {
        for mut col in m.column_iter_mut() {
            for (v, f) in col.iter_mut().zip(sc.iter()) {
                *v *= f;
            }
        }
    };
    unscale(&mut forces, &s.input);
    unscale(&mut xs, &s.state);
    unscale(&mut outputs, &s.output);
    let sigma = sigma_scaled.map(|mut sg| {
        for c in 0..nn {
            for i in 0..lq.m {
                sg[(i, c)] *= s.input[i];
            }
        }
        sg
    });
    let states = if problem.model.foh_offset.is_none() {
        xs
    } else {
        problem.model.physical_states(&xs, &forces, &problem.u)
    };
    Ok(Solution {
        method,
        forces,
        states,
        outputs,
        sigma,
        cost,
        value_function: None,
        influence_trace: None,
        exact_tail_steps: None,
    })
}

/// Virtual sensing: any output `y_v = G_v x + J_v f + J_kv u` of the model
/// (e.g. an unmeasured axle box) reconstructed from identified states and
/// forces. `g_v` (q x n), `j_v` (q x m), `jk_v` (q x k, or q x 0).
pub fn reconstruct_outputs(
    solution: &Solution,
    u: &DMatrix<f64>,
    g_v: &DMatrix<f64>,
    j_v: &DMatrix<f64>,
    jk_v: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let (n, nn) = solution.states.shape();
    let m = solution.forces.nrows();
    let q = g_v.nrows();
    crate::error::check_shape("g_v", g_v, q, n)?;
    crate::error::check_shape("j_v", j_v, q, m)?;
    let mut y = g_v * &solution.states + j_v * &solution.forces;
    if jk_v.ncols() > 0 {
        crate::error::check_shape("u", u, jk_v.ncols(), nn)?;
        y += jk_v * u;
    }
    Ok(y)
}

/// Helper: Pearson correlation γ between two equally long series (the score
/// of the reference study). Returns `None` when either series is constant.
pub fn pearson_gamma(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() || a.len() < 2 {
        return None;
    }
    let n = a.len() as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa == 0.0 || sbb == 0.0 {
        return None;
    }
    Some(sab / (saa * sbb).sqrt())
}

/// Helper: relative RMS error ‖est − truth‖₂ / ‖truth‖₂.
pub fn relative_error(est: &[f64], truth: &[f64]) -> f64 {
    let num: f64 = est.iter().zip(truth).map(|(e, t)| (e - t) * (e - t)).sum();
    let den: f64 = truth.iter().map(|t| t * t).sum();
    (num / den).sqrt()
}
