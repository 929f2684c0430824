//! The sensors of rungs T5 and T6: the noisy accelerometer record passed
//! through the field IEPE chain of `sim::accelerometer` (AC coupling at
//! 0.5 Hz, mounted resonance, 1° misalignment, 3 % cross-axis sensitivity,
//! ±1 % scale error, bias, slow drift, 16-bit ADC over the group's range, one
//! 50 ms dropout; `sim/data/sensors/iepe-field.toml`).
//!
//! The order is that of a real chain: the white sensor noise of the closed
//! loop is the transducer's own noise, so it is added to the specific force
//! first and then passes the chain with it.

use anyhow::{Context, Result, bail};
use sim::accelerometer::{AccelerometerSpec, FieldRecordReport, TriaxialRecord, apply_field_chain};
use vehicle_models::Vehicle;

use crate::identify::group_name;
use crate::records::SensorRecord;

/// `record` (accelerometer channels `acc_<sensor>_<x|y|z>_mps2`) as the field
/// chain `spec` records it with draws of `seed`; channels that are not
/// accelerometers pass unchanged.
pub fn through_field_chain(
    record: &SensorRecord,
    vehicle: &Vehicle,
    spec: &AccelerometerSpec,
    seed: u64,
) -> Result<(SensorRecord, FieldRecordReport)> {
    let mut sensors = Vec::new();
    let mut slots = Vec::new();
    for s in &vehicle.sensors {
        let idx: Vec<Option<usize>> = ["x", "y", "z"]
            .iter()
            .map(|a| {
                let n = format!("acc_{}_{a}_mps2", s.name);
                record.names.iter().position(|c| *c == n)
            })
            .collect();
        if idx.iter().all(Option::is_none) {
            continue;
        }
        let Some(first) = idx.iter().flatten().next() else {
            continue;
        };
        let n = record.columns[*first].len();
        let group = group_name(s.group).to_string();
        let axes = [0, 1, 2].map(|a| match idx[a] {
            Some(i) => record.columns[i].clone(),
            None => vec![0.0; n],
        });
        sensors.push(TriaxialRecord {
            name: s.name.clone(),
            group,
            axes,
        });
        slots.push(idx);
    }
    if sensors.is_empty() {
        bail!(
            "{}: no accelerometer channel of the vehicle's sensors",
            record.source
        );
    }
    let report = apply_field_chain(&mut sensors, record.dt_s, spec, seed)
        .context("the field accelerometer chain")?;
    let mut out = record.clone();
    out.0.source = format!("{} through the field accelerometer chain", record.source);
    for (s, idx) in sensors.into_iter().zip(slots) {
        for (a, i) in idx.into_iter().enumerate() {
            if let Some(i) = i {
                out.0.columns[i] = s.axes[a].clone();
            }
        }
    }
    Ok((out, report))
}
