//! The linear twin in deviation form: the vehicle's state space with every
//! accelerometer as an output, the measured rows, the static forces f₀, and
//! the merging of per-wheel inputs the measurements cannot separate
//! (`inverse::identifiability`).

use super::*;

/// The linear twin in deviation form with every accelerometer of the vehicle
/// as an output, and the rows that are measured.
#[derive(Debug, Clone)]
pub struct Twin {
    /// Continuous model δx' = A δx + B δf, δy = G δx + J δf (all vehicle sensors;
    /// inputs after merging).
    pub model: ContinuousModel,
    /// Rows of `model` that are measured, in the order of the measured channels.
    pub measured: Vec<usize>,
    /// Static value f₀ of each input of `model`, N.
    pub static_forces: Vec<f64>,
    /// Mean static wheel load, N (force scale of λ2).
    pub reference_force: f64,
    /// Merges done for identifiability (`P_ws1_N = Q_w1L_N + Q_w1R_N`).
    pub merges: Vec<String>,
    /// Outputs passed through an AC coupling's high-pass (row, corner Hz;
    /// `crate::field::ac_coupling`); their filter states follow the vehicle's.
    pub high_passed: Vec<(usize, f64)>,
}

impl Twin {
    /// The reading at rest of output `row` in deviation form: 0 for an
    /// AC-coupled output, else [`rest_reading`] of its name.
    pub fn rest_reading_of(&self, row: usize) -> f64 {
        if self.high_passed.iter().any(|(r, _)| *r == row) {
            0.0
        } else {
            rest_reading(&self.model.output_names[row])
        }
    }

    /// Number of the vehicle's own states (without AC-coupling filter states).
    pub fn vehicle_states(&self) -> usize {
        self.model.a.nrows() - self.high_passed.len()
    }

    /// The twin with the outputs named in `channels` (name, corner Hz)
    /// high-passed as the AC coupling of their sensors
    /// (`crate::field::ac_coupling`); names that are not outputs are ignored.
    pub fn with_ac_coupling(mut self, channels: &[(String, f64)]) -> Result<Twin> {
        let rows: Vec<(usize, f64)> = channels
            .iter()
            .filter_map(|(c, fc)| {
                self.model
                    .output_names
                    .iter()
                    .position(|o| o == c)
                    .map(|r| (r, *fc))
            })
            .collect();
        if rows.is_empty() {
            return Ok(self);
        }
        self.model = crate::field::ac_coupling::high_pass_outputs(&self.model, &rows)?;
        self.high_passed.extend(rows);
        Ok(self)
    }
}

/// Builds the twin of `vehicle` for the measured channels `channels`
/// (accelerometer column names); errors if a channel is not an output of the
/// twin (e.g. a lateral axis in `vertical10`).
pub fn build_twin(
    vehicle: &Vehicle,
    dofs: DofSet,
    channels: &[(String, bool)],
) -> Result<(Twin, Vec<String>)> {
    let mut b = StateSpaceBuilder::new(vehicle, dofs);
    for g in SensorGroup::ALL {
        if vehicle.sensors.iter().any(|s| s.group == g) {
            b = b.sensor_groups(&[g])?;
        }
    }
    let ss = b.build()?;
    let n = ss.a.nrows();
    let p = ss.g.nrows();
    let model = ContinuousModel::new(
        ss.a,
        ss.b,
        DMatrix::zeros(n, 0),
        ss.g,
        ss.j,
        DMatrix::zeros(p, 0),
        ss.state_names,
        ss.input_names,
        Vec::new(),
        ss.output_names,
    )?;
    let mut measured = Vec::new();
    let mut kept = Vec::new();
    for (c, explicit) in channels {
        if !explicit && c.ends_with("_x_mps2") && !longitudinal_dof(vehicle, dofs, c) {
            // the body cannot move longitudinally in this DOF set: its x reading
            // would be modelled by the pitch tilt alone (module docs)
            continue;
        }
        match model.output_names.iter().position(|o| o == c) {
            Some(i) => {
                measured.push(i);
                kept.push(c.clone());
            }
            None if !explicit => {}
            None => bail!(
                "sensor channel `{c}` is not an output of the {} twin (that axis does not move in this DOF set); drop it from --sensors (e.g. `carbody.z`)",
                dofs.name()
            ),
        }
    }
    let q0 = vehicle_models::statics::static_wheel_loads(vehicle, STANDARD_GRAVITY)?;
    let reference_force = q0.iter().sum::<f64>() / q0.len() as f64;
    let static_forces = model
        .input_names
        .iter()
        .map(|name| static_force(name, &q0))
        .collect::<Result<Vec<f64>>>()?;
    if measured.is_empty() {
        bail!(
            "no measured channel is an output of the {} twin",
            dofs.name()
        );
    }
    Ok((
        Twin {
            model,
            measured,
            static_forces,
            reference_force,
            merges: Vec::new(),
            high_passed: Vec::new(),
        },
        kept,
    ))
}

/// Whether the body carrying the accelerometer of channel `acc_<s>_x_mps2`
/// has its longitudinal coordinate in the DOF set.
pub(crate) fn longitudinal_dof(vehicle: &Vehicle, dofs: DofSet, channel: &str) -> bool {
    let Some(stem) = channel
        .strip_prefix("acc_")
        .and_then(|r| r.strip_suffix("_x_mps2"))
    else {
        return false;
    };
    vehicle
        .sensors
        .iter()
        .find(|s| s.name == stem)
        .and_then(|s| vehicle.body_index(&s.body))
        .map(|b| {
            dofs.coords(vehicle.bodies[b].kind)
                .contains(&vehicle_models::frames::Coord::X)
        })
        .unwrap_or(false)
}

/// f₀ of an input name (`Q_w<k><L|R>_N`: static wheel load; `P_ws<k>_N`: their
/// sum; `H_ws<k>_N`, `Mz_ws<k>_Nm`: 0).
pub(crate) fn static_force(name: &str, q0: &[f64]) -> Result<f64> {
    let num = |s: &str| -> Result<usize> {
        s.parse::<usize>()
            .map_err(|_| anyhow!("unexpected input name `{name}`"))
    };
    if let Some(rest) = name.strip_prefix("Q_w").and_then(|r| r.strip_suffix("_N")) {
        let (k, side) = rest.split_at(rest.len() - 1);
        let k = num(k)?;
        let i = 2 * (k - 1) + usize::from(side == "R");
        return q0
            .get(i)
            .copied()
            .ok_or_else(|| anyhow!("no static load for `{name}`"));
    }
    if let Some(k) = name.strip_prefix("P_ws").and_then(|r| r.strip_suffix("_N")) {
        let k = num(k)?;
        return Ok(q0[2 * (k - 1)] + q0[2 * (k - 1) + 1]);
    }
    Ok(0.0)
}

/// Whether columns `a` and `b` of `m` are equal to 1e-12 of its largest entry.
pub(crate) fn same_columns(m: &DMatrix<f64>, a: usize, b: usize) -> bool {
    let tol = 1e-12 * m.amax();
    (0..m.nrows()).all(|i| (m[(i, a)] - m[(i, b)]).abs() <= tol)
}

/// Merges the two wheels of every wheelset whose per-wheel vertical inputs
/// enter the twin through identical columns of B and J (no roll in the DOF
/// set, as in `vertical10`): a structural test, exact whatever the data.
pub(crate) fn merge_identical_wheel_pairs(mut twin: Twin) -> Result<Twin> {
    loop {
        let names = twin.model.input_names.clone();
        let Some((ia, ib, ws)) = wheel_pairs(&names).into_iter().find(|(a, b, _)| {
            same_columns(&twin.model.b, *a, *b) && same_columns(&twin.model.j, *a, *b)
        }) else {
            return Ok(twin);
        };
        let name = format!("P_{ws}_N");
        let m = merge_inputs(&twin.model, &[ia, ib], &name)?;
        let f0 = twin.static_forces[ia] + twin.static_forces[ib];
        twin.static_forces.remove(ib);
        twin.static_forces[ia] = f0;
        twin.model = m;
        twin.merges.push(format!(
            "{name} = {} + {} (the two wheels enter through identical columns: no roll in the model)",
            names[ia], names[ib]
        ));
    }
}

/// Merges every pair of per-wheel vertical inputs the measured outputs cannot
/// separate into their wheelset sum (first the pairs that enter through
/// identical columns, then those the identifiability check finds
/// inseparable); refuses any other unidentifiable set.
/// Returns the merged twin and the final identifiability report.
pub fn make_identifiable(
    twin: Twin,
    dt: f64,
    lambda1: &DVector<f64>,
) -> Result<(Twin, IdentifiabilityReport)> {
    let mut twin = merge_identical_wheel_pairs(twin)?;
    for _ in 0..64 {
        let measured = twin.model.select_outputs(&twin.measured)?;
        let disc = discretize(&measured, dt, Hold::Zoh)?;
        let rep = identifiability(&disc, lambda1)?;
        if rep.identifiable {
            return Ok((twin, rep));
        }
        let mut merged = false;
        for g in &rep.inseparable {
            if let [a, b] = g.inputs.as_slice() {
                let pair = a
                    .strip_prefix("Q_w")
                    .zip(b.strip_prefix("Q_w"))
                    .and_then(|(x, y)| {
                        let (x, y) = (x.strip_suffix("L_N")?, y.strip_suffix("R_N")?);
                        (x == y).then(|| x.to_string())
                    });
                if let Some(k) = pair {
                    let ia = twin.model.input_names.iter().position(|n| n == a).unwrap();
                    let ib = twin.model.input_names.iter().position(|n| n == b).unwrap();
                    let name = format!("P_ws{k}_N");
                    if let Ok(m) = merge_inputs(&twin.model, &[ia, ib], &name) {
                        let f0 = twin.static_forces[ia] + twin.static_forces[ib];
                        twin.static_forces.remove(ib);
                        twin.static_forces[ia] = f0;
                        twin.model = m;
                        twin.merges.push(format!(
                            "{name} = {a} + {b} (the two wheels enter through identical columns: no roll in the model or unmeasured)"
                        ));
                        merged = true;
                        break;
                    }
                }
            }
        }
        if !merged {
            bail!(
                "the chosen sensors cannot identify the wheel/rail forces: {}; add sensors (e.g. both axle boxes of every wheelset) or use another DOF set",
                rep.messages.join("; ")
            );
        }
    }
    bail!("identifiability: too many merges")
}
