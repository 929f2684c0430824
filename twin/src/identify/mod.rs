//! Force identification of a run with the linear twin: sensor selection,
//! checks of the measured record against the model, the identification
//! problem, the choice of λ, the solve, and virtual sensing.
//!
//! # Deviation form
//! The simulator's reference (design) position is its static equilibrium: every
//! spring carries its static force there as a preload (`sim::multibody`, "Design
//! position and preloads"), and the linear twin of `vehicle-models` is
//! linearised about the same position. The identification therefore runs in
//! deviations from the static state: `δf = f − f₀` with f₀ the static wheel
//! loads of the vehicle (`vehicle_models::statics::static_wheel_loads`; lateral forces 0) and
//! `δy = y − y₀` with y₀ the reading of a level accelerometer at rest (+g on the
//! vertical axis, 0 on the others, `vehicle_models::frames`). Since
//! `A·0 + B f₀ + B_k g = 0` in that position, `δx' = A δx + B δf`,
//! `δy = G δx + J δf` holds exactly and gravity drops out, so the Tikhonov
//! penalty `δfᵀλ2δf` pulls the forces towards the static loads rather than
//! towards zero (a zero-mean penalty would bias every wheel load by its
//! static value).
//!
//! # Weights (docs/inverse.md §1.4, §3)
//! λ1 = diag(1/σᵢ²) with σᵢ the assumed sensor noise, `noise_pct` % of each
//! measured channel's RMS about its mean (the closed loop's noise model,
//! `sim::noise`); λ2 = λ·diag(1/F_ref²) with F_ref the mean static wheel load,
//! the same for every force channel, and λ chosen by the L-curve (`--lambda
//! auto`) or given.
//!
//! # Force prior
//! By default the prior is white (the zeroth-order Tikhonov penalty above).
//! With [`ForcePrior::Autoregressive`] (the lab case) the white identification
//! is followed by a second one in which each force is an AR process fitted to
//! the first estimate and the prior's factor is chosen by leave-out
//! cross-validation ([`crate::force_prior`]).
//!
//! # End effect
//! An input without feedthrough (J column 0, relative degree d ≥ 1) does not
//! influence any output in its last d samples, so Tikhonov returns δf = 0 there
//! (docs/inverse.md §1.6 item 1). Those final samples are **trimmed**: the
//! identified and reconstructed records end d samples before the measurement
//! (d the largest relative degree over the identified inputs; 0 when every
//! input is seen through feedthrough, e.g. with axle-box accelerometers).
//!
//! # Identifiability
//! Before solving, the stacked Markov parameters are checked
//! (`inverse::identifiability`). Inputs that enter the model through identical
//! columns (per-wheel vertical forces of a wheelset without roll, as in
//! `vertical10`) are merged into their sum (`P_ws<k>_N`); any other
//! unidentifiable set is refused with the names of the inputs involved.

mod memory;
mod sensor_naming;
mod settings;
mod sigma_sums;
mod twin_model;

pub use crate::force_prior::ArPriorReport;
use crate::force_prior::with_ar_prior;
pub use memory::*;
pub use sensor_naming::*;
pub use settings::*;
pub(crate) use sigma_sums::*;
pub use twin_model::*;

use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use inverse::identifiability::{IdentifiabilityReport, identifiability, merge_inputs};
use inverse::regularization::{Gcv, LCurve, LambdaSearch, discrepancy, gcv, l_curve};
use inverse::{
    ContinuousModel, DiscreteModel, Hold, InitialState, Method, Problem, Solution, SolveOptions,
    Weights, discretize, reconstruct_outputs, solve,
};
use vehicle_models::frames::STANDARD_GRAVITY;
use vehicle_models::nalgebra::{DMatrix, DVector};
use vehicle_models::{DofSet, SensorGroup, StateSpaceBuilder, Vehicle};

use crate::records::{Record, SensorRecord};

/// One identified (or derived) force channel.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceChannel {
    /// Name as in `truth.csv` (`Q_w1L_N`, `P_ws1_N`, `H_ws1_N`).
    pub name: String,
    /// Values, N (static part included).
    pub values: Vec<f64>,
    /// One standard deviation, N, if computed.
    pub sigma: Option<Vec<f64>>,
}

/// The result of [`identify`].
#[derive(Debug, Clone)]
pub struct Identification {
    /// Time of the kept samples, s.
    pub t: Vec<f64>,
    /// Identified inputs, then derived wheelset sums `P_ws<k>_N`.
    pub forces: Vec<ForceChannel>,
    /// Reconstructed accelerometer outputs (every sensor of the vehicle): name, values.
    pub reconstructed: Vec<(String, Vec<f64>)>,
    /// Posterior σ of each reconstructed output (same order), when computed
    /// (`dp`/`dp-steady` with σ); empty otherwise. Noise-only, as the forces' σ.
    pub reconstructed_sigma: Vec<(String, Vec<f64>)>,
    /// The L-curve, when λ was chosen automatically.
    pub lcurve: Option<LCurve>,
    /// λ used.
    pub lambda: f64,
    /// Identifiability report of the final input set.
    pub report: IdentifiabilityReport,
    /// The twin used.
    pub twin: Twin,
    /// The problem at the chosen λ (for `--export-problem`).
    pub problem: Problem,
    /// Noise std assumed per measured channel (λ1 = 1/σ²).
    pub noise_std: Vec<f64>,
    /// Samples trimmed at the end (end effect).
    pub trimmed_end: usize,
    /// Measured channel names.
    pub channels: Vec<String>,
    /// Wall-clock seconds: (λ search, final solve).
    pub timings_s: (f64, f64),
    /// Warnings (λ on the grid boundary, ...).
    pub warnings: Vec<String>,
    /// The part of the record the L-curve was evaluated on, (start, length) in
    /// s from the first sample, when it was not the whole record.
    pub lambda_window_s: Option<(f64, f64)>,
    /// Cost terms of the solution at the chosen λ.
    pub cost: inverse::CostTerms,
    /// Estimated physical deviation states δx (n × kept samples).
    pub states: DMatrix<f64>,
    /// Dampers statistically linearized: (name, σ_v m/s, c_eq N·s/m).
    pub linearized_dampers: Vec<(String, f64, f64)>,
    /// The autoregressive force prior, when used (then `lambda` is its factor,
    /// `lcurve` that of the white identification it was fitted to, and no σ
    /// is computed).
    pub ar_prior: Option<ArPriorReport>,
    /// The GCV curve, when λ was chosen by GCV.
    pub gcv: Option<Gcv>,
    /// Whether λ enters the method's cost (false for `gdf`, which has no force
    /// prior: then `lambda` is a placeholder 1 and no L-curve is computed).
    pub lambda_used: bool,
}

/// Checks the columns of a sensor table against the vehicle: every channel
/// in `channels` present, no column that is not a sensor channel of the
/// vehicle (`acc_…_mps2`, or the simulator's optional `disp_…_m`, `vel_…_mps`).
pub fn check_sensor_columns(table: &Record, vehicle: &Vehicle, channels: &[String]) -> Result<()> {
    let known: Vec<String> = vehicle
        .sensors
        .iter()
        .flat_map(|s| {
            ["z", "y", "x"].into_iter().flat_map(move |a| {
                [
                    acc_column(&s.name, a),
                    format!("disp_{}_{a}_m", s.name),
                    format!("vel_{}_{a}_mps", s.name),
                ]
            })
        })
        .collect();
    for n in &table.names {
        if !known.contains(n) {
            bail!(
                "{}: extra column `{n}` is not a sensor channel of vehicle {:?} (expected names like `acc_ab1L_z_mps2`)",
                table.source,
                vehicle.name
            );
        }
    }
    for c in channels {
        if table.column(c).is_none() {
            bail!(
                "{}: missing sensor column `{c}` (asked for by --sensors)",
                table.source
            );
        }
    }
    Ok(())
}

/// Standard deviation about the mean.
pub(crate) fn std_about_mean(x: &[f64]) -> f64 {
    sim::noise::rms_about_mean(x)
}

/// Identifies the forces from the sensor record (sampled uniformly at its
/// `dt_s`). With `linearize_dampers` and a vehicle with
/// nonlinear dampers, a first pass (`dp-steady`, λ = `first_pass_lambda`,
/// no σ) with the slope-at-zero twin estimates each damper's relative-velocity
/// σ_v, and the identification proper uses the statistically linearized twin
/// ([`crate::linearization`]).
pub fn identify(
    vehicle: &Vehicle,
    sensors: &SensorRecord,
    settings: &IdentifySettings,
) -> Result<Identification> {
    match &settings.force_prior {
        ForcePrior::White => identify_white(vehicle, sensors, settings),
        ForcePrior::Autoregressive {
            order,
            held_out,
            cv_grid,
        } => {
            // the white pass only feeds the AR fit: no σ there
            let mut white = settings.clone();
            white.sigma = false;
            let id = identify_white(vehicle, sensors, &white)?;
            with_ar_prior(
                id,
                *order,
                held_out,
                *cv_grid,
                settings.lambda_window_s,
                settings.sigma,
            )
        }
    }
}

/// [`identify`] with the white prior (the first pass of the AR prior).
pub(crate) fn identify_white(
    vehicle: &Vehicle,
    sensors: &SensorRecord,
    settings: &IdentifySettings,
) -> Result<Identification> {
    use crate::linearization::{damper_velocity_std, has_nonlinear_dampers, linearized_vehicle};
    if !(settings.linearize_dampers && has_nonlinear_dampers(vehicle)) {
        return identify_once(vehicle, sensors, settings);
    }
    let mut first = settings.clone();
    first.sigma = false;
    first.method = MethodName::DpSteady;
    first.lambda = LambdaChoice::Value(settings.first_pass_lambda);
    let t0 = Instant::now();
    let id1 = identify_once(vehicle, sensors, &first)?;
    let sigma_v = damper_velocity_std(vehicle, settings.dofs, &id1.states)?;
    // the first pass's records are not needed past σ_v
    drop(id1);
    let (linear, changed) = linearized_vehicle(vehicle, &sigma_v);
    let t_first = t0.elapsed().as_secs_f64();
    let mut id = identify_once(&linear, sensors, settings)?;
    id.linearized_dampers = changed;
    id.timings_s.0 += t_first;
    Ok(id)
}

/// One identification with the twin of `vehicle` as it is.
pub fn identify_once(
    vehicle: &Vehicle,
    sensors: &SensorRecord,
    settings: &IdentifySettings,
) -> Result<Identification> {
    let dt = sensors.dt_s;
    let wanted = resolve_sensor_axes(&settings.sensors, vehicle)?;
    let (twin, channels) = build_twin(vehicle, settings.dofs, &wanted)?;
    let twin = twin.with_ac_coupling(&settings.high_pass)?;
    check_sensor_columns(sensors, vehicle, &channels)?;
    let n_steps = sensors.t.len();
    // measured deviations δy (p x N) and the assumed noise
    let p = channels.len();
    let mut y = DMatrix::zeros(p, n_steps);
    let mut noise_std = Vec::with_capacity(p);
    for (i, c) in channels.iter().enumerate() {
        let col = sensors.column(c).expect("checked");
        let y0 = twin.rest_reading_of(twin.measured[i]);
        for (k, v) in col.iter().enumerate() {
            y[(i, k)] = v - y0;
        }
        let s = 0.01 * settings.noise_pct * std_about_mean(col);
        if !(s > 0.0 && s.is_finite()) {
            bail!(
                "{}: column `{c}` is constant, so its noise level ({} % of its RMS) is zero; a constant accelerometer cannot be weighted",
                sensors.source,
                settings.noise_pct
            );
        }
        noise_std.push(s);
    }
    let l1 = DVector::from_iterator(p, noise_std.iter().map(|s| 1.0 / (s * s)));
    let (twin, report) = make_identifiable(twin, dt, &l1)?;
    let measured_model = twin.model.select_outputs(&twin.measured)?;
    let disc: DiscreteModel = discretize(&measured_model, dt, Hold::Zoh)?;
    let m = disc.n_inputs();
    let shape = vec![1.0 / (twin.reference_force * twin.reference_force); m];
    let mut weights = Weights::from_noise_std(&noise_std, &shape)?;
    if settings.method == MethodName::Akf {
        weights.lambda_diff = Some(weights.lambda2.clone());
        weights.lambda2 = DMatrix::zeros(m, m);
    }
    let n = disc.n_states();
    let initial = if settings.method.needs_initial_prior() {
        initial_state_prior(&disc.state_names)?
    } else {
        InitialState::Free {
            mean: DVector::zeros(n),
            information: DMatrix::zeros(n, n),
        }
    };
    let mut base = Problem::new(
        disc.clone(),
        y,
        DMatrix::zeros(0, n_steps),
        weights,
        initial,
    )?;
    let dummy_std = settings
        .dummy_std
        .filter(|_| settings.method.supports_dummies());
    if let Some(sd) = dummy_std {
        check_dummy_std(sd)?;
        let dd =
            inverse::DummyDisplacements::by_suffix(&disc.state_names, &[("_m", sd), ("_rad", sd)])?;
        base = base.with_dummy_displacements(dd)?;
    }
    let method = match settings.method {
        MethodName::Dp => Method::Dp,
        MethodName::DpSteady => Method::dp_steady(),
        MethodName::Akf => Method::Akf,
        MethodName::Gdf => {
            if report.rank_feedthrough < m {
                bail!(
                    "method gdf needs every force seen through feedthrough (rank J = {} < {m} inputs with these sensors); use dp",
                    report.rank_feedthrough
                );
            }
            Method::Gdf
        }
        MethodName::FixedLag => {
            let l = settings
                .latency_s
                .ok_or_else(|| anyhow!("method fixed-lag needs --latency-s"))?;
            if !(l.is_finite() && l >= 0.0) {
                bail!("--latency-s {l}: expected a finite latency >= 0 s");
            }
            // A lag beyond the record has no data to look ahead to; its window
            // matrices would only fill memory.
            let record_s = (n_steps.saturating_sub(1)) as f64 * dt;
            if l > record_s {
                bail!(
                    "--latency-s {}: longer than the record ({} s, {n_steps} samples of {})",
                    sim::limits::show(l),
                    sim::limits::show(record_s),
                    sensors.source
                );
            }
            Method::FixedLag {
                lag: (l / dt).round() as usize,
            }
        }
    };
    let mut warnings = Vec::new();
    let mut lambda_window_s = None;
    let t0 = Instant::now();
    let lambda_used = settings.method != MethodName::Gdf;
    let mut gcv_curve = None;
    let (lambda, lcurve) = match settings.lambda {
        // gdf has no force prior: λ would not change its result
        _ if !lambda_used => (1.0, None),
        LambdaChoice::Value(v) => (v, None),
        choice => {
            let (lo, hi, pts) = settings.lambda_grid;
            let mut opts = LambdaSearch::new(lo, hi);
            opts.points = pts;
            opts.refinements = 2;
            opts.method = if settings.method == MethodName::Akf {
                Method::Akf
            } else {
                Method::dp_steady()
            };
            let (windowed, cut) = central_window(&base, settings.lambda_window_s);
            lambda_window_s = cut;
            match choice {
                LambdaChoice::Gcv => {
                    let g = gcv(&windowed, &opts).context("GCV")?;
                    if g.on_boundary {
                        warnings.push(format!(
                            "GCV minimum at the boundary of the λ grid [{lo:.3e}, {hi:.3e}]: λ = {:.3e}",
                            g.lambda
                        ));
                    }
                    let l = g.lambda;
                    gcv_curve = Some(g);
                    (l, None)
                }
                LambdaChoice::Discrepancy => (
                    discrepancy(&windowed, 1.0, lo, hi, opts.method).context(
                        "discrepancy principle: the whitened residual must reach the assumed noise level (--noise-pct) somewhere on the λ grid; with model error it can stay above it at every λ — then use --lambda auto or gcv, or a larger --noise-pct",
                    )?,
                    None,
                ),
                _ => {
                    let lc = l_curve(&windowed, &opts).context("L-curve")?;
                    warnings.extend(lc.warnings.iter().cloned());
                    (lc.corner, Some(lc))
                }
            }
        }
    };
    let t_search = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let problem = base.with_lambda_factor(lambda);
    let want_sigma = settings.sigma
        && matches!(
            settings.method,
            MethodName::Dp | MethodName::DpSteady | MethodName::Akf
        );
    let opts = if want_sigma {
        SolveOptions::with_sigma(method)
    } else {
        SolveOptions::new(method)
    };
    let pairs = wheel_pairs(&twin.model.input_names);
    let mut reconstructed_sigma = Vec::new();
    let (sol, sum_sigma) =
        if want_sigma && matches!(settings.method, MethodName::Dp | MethodName::DpSteady) {
            // in the same covariance pass: σ of the wheelset sums Q_L + Q_R and
            // of every reconstructed output G x + J f of the twin
            let (m, n) = (problem.model.n_inputs(), problem.model.n_states());
            let np = pairs.len();
            let no = twin.model.output_names.len();
            let mut e = DMatrix::zeros(np + no, n);
            let mut f = DMatrix::zeros(np + no, m);
            for (k, (l, r, _)) in pairs.iter().enumerate() {
                f[(k, *l)] = 1.0;
                f[(k, *r)] = 1.0;
            }
            e.rows_mut(np, no).copy_from(&twin.model.g);
            f.rows_mut(np, no).copy_from(&twin.model.j);
            let (sol, cs) = inverse::solve_with_combination_sigma(&problem, method, &e, &f)
                .context("identification")?;
            let sums = pairs
                .iter()
                .enumerate()
                .map(|(k, (_, _, ws))| (ws.clone(), cs.row(k).iter().copied().collect()))
                .collect();
            reconstructed_sigma = output_sigma(&twin, &cs.rows(np, no).into_owned());
            (sol, sums)
        } else {
            let sol = solve(&problem, &opts).context("identification")?;
            // σ of the wheelset sums: the same cost in sum/difference coordinates
            let sums = if want_sigma {
                sum_sigmas(&problem, &twin, opts)?
            } else {
                Vec::new()
            };
            (sol, sums)
        };
    let t_solve = t1.elapsed().as_secs_f64();
    let trimmed_end = report
        .relative_degree
        .iter()
        .map(|d| d.unwrap_or(0))
        .max()
        .unwrap_or(0);
    let keep = n_steps - trimmed_end;
    let n_vehicle = twin.vehicle_states();
    let forces = force_channels(&twin, &sol, keep, &sum_sigma);
    let reconstructed = reconstruct(&twin, &sol, keep)?;
    for (_, v) in &mut reconstructed_sigma {
        v.truncate(keep);
    }
    Ok(Identification {
        t: sensors.t[..keep].to_vec(),
        forces,
        reconstructed,
        reconstructed_sigma,
        lcurve,
        lambda,
        report,
        twin,
        problem,
        noise_std,
        trimmed_end,
        channels,
        timings_s: (t_search, t_solve),
        warnings,
        lambda_window_s,
        cost: sol.cost,
        states: sol.states.view((0, 0), (n_vehicle, keep)).into_owned(),
        linearized_dampers: Vec::new(),
        ar_prior: None,
        gcv: gcv_curve,
        lambda_used,
    })
}

pub(crate) fn force_channels(
    twin: &Twin,
    sol: &Solution,
    keep: usize,
    sum_sigma: &[(String, Vec<f64>)],
) -> Vec<ForceChannel> {
    let names = &twin.model.input_names;
    let mut out: Vec<ForceChannel> = names
        .iter()
        .enumerate()
        .map(|(i, n)| ForceChannel {
            name: n.clone(),
            values: (0..keep)
                .map(|k| sol.forces[(i, k)] + twin.static_forces[i])
                .collect(),
            sigma: sol
                .sigma
                .as_ref()
                .map(|s| (0..keep).map(|k| s[(i, k)]).collect()),
        })
        .collect();
    for (l, r, ws) in wheel_pairs(names) {
        let values = (0..keep)
            .map(|k| out[l].values[k] + out[r].values[k])
            .collect();
        let sigma = sum_sigma
            .iter()
            .find(|s| s.0 == ws)
            .map(|s| s.1[..keep].to_vec());
        out.push(ForceChannel {
            name: format!("P_{ws}_N"),
            values,
            sigma,
        });
    }
    out
}

/// The central `window_s` seconds of `problem`'s record (at least 2 samples;
/// the whole record when it is not longer), and (start, length) in s when
/// the record was cut.
pub(crate) fn central_window(problem: &Problem, window_s: f64) -> (Problem, Option<(f64, f64)>) {
    let (n_steps, dt) = (problem.n_steps(), problem.model.dt);
    let win = ((window_s / dt).round() as usize).clamp(2, n_steps);
    if win >= n_steps {
        return (problem.clone(), None);
    }
    let start = (n_steps - win) / 2;
    let mut w = problem.clone();
    w.y = problem.y.columns(start, win).into_owned();
    w.u = problem.u.columns(start, win).into_owned();
    (w, Some((start as f64 * dt, win as f64 * dt)))
}

/// (output name, σ series) from the rows of `sigma` in the twin's output order.
pub(crate) fn output_sigma(twin: &Twin, sigma: &DMatrix<f64>) -> Vec<(String, Vec<f64>)> {
    twin.model
        .output_names
        .iter()
        .enumerate()
        .map(|(i, name)| (name.clone(), sigma.row(i).iter().copied().collect()))
        .collect()
}

pub(crate) fn reconstruct(
    twin: &Twin,
    sol: &Solution,
    keep: usize,
) -> Result<Vec<(String, Vec<f64>)>> {
    let m = &twin.model;
    let y = reconstruct_outputs(sol, &DMatrix::zeros(0, 0), &m.g, &m.j, &m.jk)?;
    Ok(m.output_names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let y0 = twin.rest_reading_of(i);
            (name.clone(), (0..keep).map(|k| y[(i, k)] + y0).collect())
        })
        .collect())
}
