//! Measured records in: a data file (CSV or Parquet) and its channel map
//! (`channels.toml`, [`channel_map`]) turned into the [`SensorRecord`] the
//! twin is identified from, in SI units and the vehicle's frame, on a
//! uniform time base, with what was found on the way.
//!
//! For every mapped channel, in this order:
//!
//! 1. value in m/s² along +axis = sign · calibration · unit factor · column
//!    value ([`channel_map`]);
//! 2. spikes found and replaced by interpolation ([`spikes`]), then the
//!    channel health checks ([`health`]: saturation, dropout, gravity, RMS);
//! 3. time base: the timestamps analysed for offset, jitter and gaps
//!    ([`timestamps`]), or k/rate for a fixed rate; the record is placed on
//!    the uniform grid t_k = k·Δt from its first sample, or resampled to
//!    `--resample-hz` ([`resample`]).
//!
//! AC-coupled channels keep their coupling: the twin's outputs for them are
//! high-passed the same way ([`ac_coupling`]), so the identification needs
//! neither gravity nor the slow part of the signal the sensor lost.
//!
//! A CSV file has a header line of column names and numeric fields; a
//! Parquet file holds DOUBLE columns (`sim::output::parquet`). Columns that
//! the map does not name are ignored.

pub mod ac_coupling;
pub mod channel_map;
pub mod health;
pub mod resample;
pub mod spikes;
pub mod timestamps;

use std::path::Path;

use anyhow::{Context, Result, bail};

use vehicle_models::Vehicle;

use crate::identify::{group_name, sensor_names};
use crate::records::{Record, SensorRecord};
use channel_map::{ChannelMap, TimeBase};
use health::{ChannelFacts, Finding};
use spikes::Spike;
use timestamps::TimeAxis;

/// A measured record ready for the twin, and what was found reading it.
#[derive(Debug, Clone)]
pub struct FieldRecord {
    /// Channels `acc_<sensor>_<axis>_mps2`, m/s², on the uniform time base
    /// (s from the first sample).
    pub record: SensorRecord,
    /// The timestamps (or `None` for a fixed rate).
    pub time: Option<TimeAxis>,
    /// The rate resampled to, Hz, if any.
    pub resampled_hz: Option<f64>,
    /// AC-coupled channels (`acc_…` name, high-pass corner Hz).
    pub high_pass: Vec<(String, f64)>,
    /// Spikes interpolated, per channel (`acc_…` name).
    pub spikes: Vec<(String, Vec<Spike>)>,
    /// Health findings of every channel, spikes included ([`health`]).
    pub findings: Vec<Finding>,
    /// Column of the data file of each channel (`acc_…` name, column).
    pub columns: Vec<(String, String)>,
}

/// The columns of a data file (CSV or Parquet, by extension).
pub fn read_columns(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("csv") => {
            let t = crate::run_folder::read_named_columns(path)?;
            Ok((t.names, t.columns))
        }
        Some("parquet") => {
            let t = sim::output::parquet::read_parquet(path)?;
            let mut cols = vec![Vec::with_capacity(t.rows.len()); t.names.len()];
            for (i, row) in t.rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    match v {
                        Some(x) if x.is_finite() => cols[c].push(*x),
                        _ => bail!(
                            "{}, row {}, column `{}`: {} where a finite number is expected",
                            path.display(),
                            i + 1,
                            t.names[c],
                            v.map(|x| x.to_string()).unwrap_or_else(|| "null".into())
                        ),
                    }
                }
            }
            Ok((t.names, cols))
        }
        _ => bail!(
            "{}: unknown data file type; expected a .csv or .parquet file",
            path.display()
        ),
    }
}

/// Reads `data` as described by `map` (module docs) for `vehicle` (whose
/// sensors the map must name); `resample_hz` puts the record on a uniform
/// grid of that rate.
pub fn read_field_record(
    data: &Path,
    map: &ChannelMap,
    vehicle: &Vehicle,
    resample_hz: Option<f64>,
) -> Result<FieldRecord> {
    let mut groups = Vec::with_capacity(map.channels.len());
    for c in &map.channels {
        match vehicle.sensors.iter().find(|s| s.name == c.sensor) {
            Some(s) => groups.push(group_name(s.group)),
            None => bail!(
                "{}: channel of column {:?}: sensor {:?} is not a sensor of vehicle {:?} ({})",
                map.path.display(),
                c.column,
                c.sensor,
                vehicle.name,
                sensor_names(vehicle)
            ),
        }
    }
    let rms_ranges = health::plausible_rms()?;
    let (names, mut columns) = read_columns(data)?;
    let src = data.display().to_string();
    let mut take = |name: &str, what: &str| -> Result<Vec<f64>> {
        match names.iter().position(|n| n == name) {
            Some(i) => Ok(std::mem::take(&mut columns[i])),
            None => bail!(
                "{src}: no column `{name}` ({what} in {}); the file has {}",
                map.path.display(),
                names.join(", ")
            ),
        }
    };
    let n_rows;
    let time = match &map.time {
        TimeBase::Column { column, unit } => {
            let raw = take(column, "the time column")?;
            n_rows = raw.len();
            let ax = timestamps::analyse(
                &raw,
                unit.seconds(),
                map.jitter_tolerance,
                &format!("{src}, column `{column}`"),
            )?;
            Some(ax)
        }
        TimeBase::Rate(_) => {
            n_rows = usize::MAX;
            None
        }
    };
    let mut out_names = Vec::new();
    let mut out_cols = Vec::new();
    let mut high_pass = Vec::new();
    let mut all_spikes = Vec::new();
    let mut col_names = Vec::new();
    let mut findings = Vec::new();
    let step = match (&time, &map.time) {
        (Some(ax), _) => ax.median_step_s,
        (None, TimeBase::Rate(r)) => 1.0 / r,
        (None, TimeBase::Column { .. }) => f64::NAN,
    };
    for (ch, group) in map.channels.iter().zip(&groups) {
        let mut x = take(&ch.column, &format!("channel {} {}", ch.sensor, ch.axis))?;
        if n_rows != usize::MAX && x.len() != n_rows {
            bail!(
                "{src}: column `{}` has {} values, the time column {n_rows}",
                ch.column,
                x.len()
            );
        }
        let k = ch.sign * ch.factor;
        for v in &mut x {
            *v *= k;
        }
        let s = spikes::find_spikes(&x);
        spikes::interpolate_spikes(&mut x, &s);
        let name = ch.acc_name();
        for sp in &s {
            findings.push(Finding {
                channel: name.clone(),
                column: ch.column.clone(),
                check: "spike",
                message: format!(
                    "spike of {} sample(s) at {:.6} s (robust z-score {:.0}) replaced by interpolation",
                    sp.len,
                    sp.start as f64 * step,
                    sp.z
                ),
            });
        }
        findings.extend(health::check_channel(
            &x,
            step,
            ChannelFacts {
                channel: &name,
                column: &ch.column,
                axis: ch.axis,
                dc: ch.ac_corner_hz.is_none(),
                group,
            },
            &rms_ranges,
        ));
        if !s.is_empty() {
            all_spikes.push((name.clone(), s));
        }
        if let Some(fc) = ch.ac_corner_hz {
            high_pass.push((name.clone(), fc));
        }
        col_names.push((name.clone(), ch.column.clone()));
        out_names.push(name);
        out_cols.push(x);
    }
    let n = out_cols[0].len();
    let (dt, t, cols) = match (&time, &map.time, resample_hz) {
        (_, _, Some(r)) if !(r.is_finite() && r > 0.0) => {
            bail!("--resample-hz {r}: expected a finite rate > 0 Hz")
        }
        (Some(ax), _, Some(r)) => {
            ax.contiguous(&src)?;
            let cols: Vec<Vec<f64>> = out_cols
                .iter()
                .map(|x| resample::resample(&ax.relative_s, x, ax.median_step_s, r))
                .collect();
            (1.0 / r, resample::grid(&ax.relative_s, r), cols)
        }
        (None, TimeBase::Rate(rate), Some(r)) => {
            let t: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
            let cols: Vec<Vec<f64>> = out_cols
                .iter()
                .map(|x| resample::resample(&t, x, 1.0 / rate, r))
                .collect();
            (1.0 / r, resample::grid(&t, r), cols)
        }
        (Some(ax), _, None) => {
            let dt = ax
                .uniform(&src, map.jitter_tolerance)
                .context("the timestamps")?;
            (dt, (0..n).map(|k| k as f64 * dt).collect(), out_cols)
        }
        (None, TimeBase::Rate(rate), None) => {
            let dt = 1.0 / rate;
            (dt, (0..n).map(|k| k as f64 * dt).collect(), out_cols)
        }
        (None, TimeBase::Column { .. }, _) => unreachable!("a time column is analysed above"),
    };
    let units = vec!["m/s2".to_string(); out_names.len()];
    let record = Record::new(src, dt, t, out_names, units, cols)?;
    Ok(FieldRecord {
        record: SensorRecord(record),
        time,
        resampled_hz: resample_hz,
        high_pass,
        spikes: all_spikes,
        findings,
        columns: col_names,
    })
}
