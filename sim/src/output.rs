//! Output at the sample rate: an anti-alias low-pass before decimation, the truth
//! and sensor columns, and the tables as CSV text or Apache Parquet
//! ([`parquet`]), kept in memory or written while the simulation runs.
//!
//! # Anti-alias filter
//! A linear-phase FIR, a Blackman-windowed sinc with cut-off at the output Nyquist
//! frequency f_s,out/2, applied only at the output instants (polyphase style) and
//! centred on them, so it has **zero delay**: the output sample at t_k = k·D·dt is
//! Σ h_m x[kD − M/2 + m]. The transition band is f_s,out/2 ± 0.1 f_s,out, which
//! with the Blackman window needs M = 5.5/Δf = 27.5·D (rounded up to even) with
//! Δf = 0.2/D in cycles per input sample (Oppenheim & Schafer, *Discrete-Time Signal
//! Processing*, 2nd ed., Table 7.2: Blackman transition 11π/M rad, peak
//! approximation error −74 dB). Components above 0.6 f_s,out, which would alias
//! into 0–0.4 f_s,out, are attenuated by ≥ 74 dB; the pass band 0–0.4 f_s,out is
//! flat to 2e-4. The taps are normalised to a DC gain of exactly 1. Before t = 0 the
//! signal is extended by its first value; the last output samples whose window
//! would reach past the end of the run are not written. Flag channels (flange
//! contact) are not filtered: an output sample is 1 if the flag was set at any
//! step within ±D/2 of it. D = 1 writes every step unfiltered.

use std::io::Write;

use vehicle_models::frames::{Side, derailment_quotient};

use crate::run::{StepRecord, wheel_stem};
use crate::sensors::SensorChannels;

mod line_columns;
pub mod parquet;

/// Steps in the anti-alias filter's window for decimation by `d` (its number
/// of taps, [`anti_alias_taps`]): a run needs at least these before its first
/// output sample.
pub fn anti_alias_window_steps(d: usize) -> usize {
    if d <= 1 {
        1
    } else {
        ((27.5 * d as f64).ceil() as usize).next_multiple_of(2) + 1
    }
}

/// Output samples at the end of a run of `steps` steps that are not written
/// because the filter's window would reach past the run's last step: the
/// samples k·d ≤ steps − 1 number ⌊(steps − 1)/d⌋ + 1, the written ones those
/// with k·d + M/2 ≤ steps − 1.
pub fn trimmed_end_samples(steps: usize, d: usize) -> usize {
    if steps == 0 || d <= 1 {
        return 0;
    }
    let last = steps - 1;
    let half = (anti_alias_window_steps(d) - 1) / 2;
    let all = last / d + 1;
    let written = if last >= half {
        (last - half) / d + 1
    } else {
        0
    };
    all - written
}
pub use line_columns::line_columns;

/// Blackman-windowed sinc low-pass taps (odd length, unit DC gain) for decimation by `d`.
pub fn anti_alias_taps(d: usize) -> Vec<f64> {
    if d <= 1 {
        return vec![1.0];
    }
    let m = ((27.5 * d as f64).ceil() as usize).next_multiple_of(2);
    let fc = 0.5 / d as f64; // cycles per input sample
    let pi = std::f64::consts::PI;
    let mut h: Vec<f64> = (0..=m)
        .map(|i| {
            let k = i as f64 - (m / 2) as f64;
            let sinc = if k == 0.0 {
                2.0 * fc
            } else {
                (2.0 * pi * fc * k).sin() / (pi * k)
            };
            let x = 2.0 * pi * i as f64 / m as f64;
            let w = 0.42 - 0.5 * x.cos() + 0.08 * (2.0 * x).cos();
            sinc * w
        })
        .collect();
    let s: f64 = h.iter().sum();
    for v in &mut h {
        *v /= s;
    }
    h
}

/// Streaming zero-delay FIR decimator of many channels.
///
/// Polyphase in the sense that matters for cost: the input samples are kept in
/// a ring of the filter's length and the weighted sum is formed only for the
/// kept output samples (every `d`-th input), tap by tap from the oldest sample
/// to the newest, the same taps and summation order for every output. Nothing
/// is allocated after construction.
#[derive(Debug, Clone)]
pub struct Decimator {
    taps: Vec<f64>,
    d: usize,
    flags: Vec<bool>,
    /// `taps.len()` rows of `width` values; row `(head + m) % len` is tap m's.
    ring: Vec<f64>,
    /// Ring row of the oldest sample.
    head: usize,
    out: Vec<f64>,
    received: usize,
}

impl Decimator {
    /// Decimation by `d`; `flags[i]` marks channel i as a 0/1 flag (not filtered).
    pub fn new(d: usize, flags: Vec<bool>) -> Decimator {
        let taps = anti_alias_taps(d);
        let width = flags.len();
        Decimator {
            ring: vec![0.0; taps.len() * width],
            out: vec![0.0; width],
            taps,
            d: d.max(1),
            flags,
            head: 0,
            received: 0,
        }
    }

    /// Number of channels.
    pub fn width(&self) -> usize {
        self.flags.len()
    }

    /// Half the filter length (the look-ahead), input samples.
    pub fn half(&self) -> usize {
        self.taps.len() / 2
    }

    /// The ring row holding tap `m`'s sample.
    fn row(&self, m: usize) -> &[f64] {
        let w = self.width();
        let i = (self.head + m) % self.taps.len();
        &self.ring[i * w..(i + 1) * w]
    }

    /// Feeds input sample n = 0, 1, … (`row.len()` = [`Decimator::width`]);
    /// returns an output row when one is complete (its input index is then
    /// `k·d`, with k the number of rows returned before).
    pub fn push(&mut self, row: &[f64]) -> Option<&[f64]> {
        let (w, len, half) = (self.width(), self.taps.len(), self.half());
        assert_eq!(row.len(), w, "Decimator::push: row width");
        if self.received == 0 {
            // Before t = 0 the signal is its first value: the whole ring holds it.
            for i in 0..len {
                self.ring[i * w..(i + 1) * w].copy_from_slice(row);
            }
            self.head = 0;
        } else {
            // Overwrite the oldest row; it becomes the newest.
            let i = self.head;
            self.ring[i * w..(i + 1) * w].copy_from_slice(row);
            self.head = (self.head + 1) % len;
        }
        let n = self.received;
        self.received += 1;
        if n < half || (n - half) % self.d != 0 {
            return None;
        }
        let mut out = std::mem::take(&mut self.out);
        out.iter_mut().for_each(|o| *o = 0.0);
        for m in 0..len {
            let h = self.taps[m];
            for (o, v) in out.iter_mut().zip(self.row(m)) {
                *o += h * v;
            }
        }
        let lo = half.saturating_sub(self.d / 2);
        let hi = (half + self.d / 2).min(len - 1);
        for (c, is_flag) in self.flags.iter().enumerate() {
            if *is_flag {
                let any = (lo..=hi).any(|m| self.row(m)[c] != 0.0);
                out[c] = if any { 1.0 } else { 0.0 };
            }
        }
        self.out = out;
        Some(&self.out)
    }
}

/// Per-wheel base channels (filtered), then derived columns at output.
const WHEEL_BASE: [(&str, &str); 12] = [
    ("Q", "_N"),
    ("Y", "_N"),
    ("N", "_N"),
    ("Fx", "_N"),
    ("Fy", "_N"),
    ("Mz", "_Nm"),
    ("xi", ""),
    ("eta", ""),
    ("phi", "_1pm"),
    ("delta", "_rad"),
    ("ycp", "_m"),
    ("flange", ""),
];

/// Column name and unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Name as in the CSV header.
    pub name: String,
    /// Unit (SI; `1` for dimensionless, `flag` for 0/1).
    pub unit: String,
    /// What it is.
    pub description: String,
}

fn col(name: String, unit: &str, description: &str) -> Column {
    Column {
        name,
        unit: unit.into(),
        description: description.into(),
    }
}

/// The truth columns for `n_ws` wheelsets, in CSV order.
pub fn truth_columns(n_ws: usize) -> Vec<Column> {
    let mut c = vec![col("t_s".into(), "s", "time")];
    for k in 0..n_ws {
        for s in 0..2 {
            let w = wheel_stem(k, s);
            let d = [
                (
                    "N",
                    "vertical force Q of the rail on the wheel, track frame, + up",
                ),
                (
                    "N",
                    "lateral force Y of the rail on the wheel, track frame, + left",
                ),
                ("N", "sum of the normal contact forces"),
                (
                    "N",
                    "longitudinal creep force of the main contact, contact frame",
                ),
                (
                    "N",
                    "lateral creep force of the main contact, contact frame",
                ),
                (
                    "N m",
                    "spin creep moment of the main contact (0 when the creep law gives none: Polach, linear and SHE without C33)",
                ),
                ("1", "longitudinal creepage of the main contact"),
                ("1", "lateral creepage of the main contact"),
                ("1/m", "spin creepage of the main contact"),
                ("rad", "contact angle of the main contact"),
                ("m", "lateral position of the main contact, track frame"),
                ("flag", "1 when any contact has |contact angle| > 30 deg"),
            ];
            for ((stem, suffix), (unit, desc)) in WHEEL_BASE.iter().zip(d) {
                c.push(col(format!("{stem}_{w}{suffix}"), unit, desc));
            }
            c.push(col(
                format!("YQ_{w}"),
                "1",
                "derailment quotient with the flange-side sign (-Y/Q left, +Y/Q right); empty when Q <= 0",
            ));
            c.push(col(
                format!("dQQ_{w}"),
                "1",
                "wheel unloading ratio (Q0 - Q)/Q0, Q0 the static load",
            ));
        }
    }
    for k in 0..n_ws {
        c.push(col(format!("P_ws{}_N", k + 1), "N", "Q_L + Q_R"));
        c.push(col(format!("H_ws{}_N", k + 1), "N", "Y_L + Y_R"));
    }
    c
}

/// The sensor columns for the sensor names, in CSV order (z, y, x per sensor).
pub fn sensor_columns(names: &[String]) -> Vec<Column> {
    sensor_columns_with(names, SensorChannels::default())
}

/// The sensor columns with the optional channels: the accelerometers as in
/// [`sensor_columns`], then (if on) `disp_<name>_<z|y|x>_m` for every sensor,
/// then `vel_<name>_<z|y|x>_mps` (see [`crate::sensors`]).
pub fn sensor_columns_with(names: &[String], channels: SensorChannels) -> Vec<Column> {
    // (on, column prefix, column unit suffix, unit, description), in CSV order
    let kinds = [
        (
            true,
            "acc",
            "mps2",
            "m/s2",
            "specific force (accelerometer reading), sensor frame",
        ),
        (
            channels.displacement,
            "disp",
            "m",
            "m",
            "displacement of the sensor point from its design position, track-following frame",
        ),
        (
            channels.velocity,
            "vel",
            "mps",
            "m/s",
            "velocity of the sensor point, track-following frame",
        ),
    ];
    let mut c = vec![col("t_s".into(), "s", "time")];
    for (on, prefix, suffix, unit, description) in kinds {
        if !on {
            continue;
        }
        for n in names {
            for ax in ["z", "y", "x"] {
                c.push(col(
                    format!("{prefix}_{n}_{ax}_{suffix}"),
                    unit,
                    description,
                ));
            }
        }
    }
    c
}

/// Where a table's rows go as they are produced: a CSV or Parquet file being
/// written ([`CsvSink`], [`parquet::ParquetSink`]). Rows are in the order of the
/// table's columns; `None` is an undefined value (empty CSV field, Parquet null).
pub trait RowSink {
    /// Appends one row.
    fn write_row(&mut self, row: &[Option<f64>]) -> std::io::Result<()>;
    /// Writes what is buffered and the file's footer; no row may follow.
    fn finish(&mut self) -> std::io::Result<()>;
}

/// Decimated truth and sensor rows: kept in memory ([`Recorder::push`]) or
/// handed to two [`RowSink`]s as they are produced ([`Recorder::push_to`]),
/// so that memory does not grow with the duration of the run.
#[derive(Debug, Clone)]
pub struct Recorder {
    truth: Decimator,
    sensors: Decimator,
    n_ws: usize,
    channels: SensorChannels,
    static_loads: Vec<f64>,
    dt_out: f64,
    /// Input buffers of one step (allocated once).
    truth_in: Vec<f64>,
    sensor_in: Vec<f64>,
    /// Output rows being assembled (allocated once).
    truth_out: Vec<Option<f64>>,
    sensor_out: Vec<Option<f64>>,
    /// Rows produced so far.
    truth_count: usize,
    sensor_count: usize,
    /// Truth rows (values in [`truth_columns`] order; `None` = undefined);
    /// filled by [`Recorder::push`] only.
    pub truth_rows: Vec<Vec<Option<f64>>>,
    /// Sensor rows in [`sensor_columns`] order; filled by [`Recorder::push`] only.
    pub sensor_rows: Vec<Vec<f64>>,
    /// Flexible-track channels appended to the truth rows ([`track_columns`]).
    track: Option<Decimator>,
    /// Input and last output of the track channels' filter (allocated once).
    track_in: Vec<f64>,
    track_row: Vec<f64>,
    /// Line channels appended after them ([`line_columns`]).
    line: Option<Decimator>,
    line_row: Vec<f64>,
}

/// Which tables a step completed a row of.
#[derive(Debug, Clone, Copy)]
struct Produced {
    truth: bool,
    sensors: bool,
}

impl Recorder {
    /// For decimation `d`, time step `dt`, `n_ws` wheelsets, `n_sensors` sensors.
    pub fn new(
        d: usize,
        dt: f64,
        n_ws: usize,
        n_sensors: usize,
        static_loads: Vec<f64>,
    ) -> Recorder {
        let mut flags = Vec::new();
        for _ in 0..2 * n_ws {
            for (stem, _) in WHEEL_BASE {
                flags.push(stem == "flange");
            }
        }
        let n_truth = flags.len();
        Recorder {
            truth: Decimator::new(d, flags),
            sensors: Decimator::new(d, vec![false; 3 * n_sensors]),
            n_ws,
            channels: SensorChannels::default(),
            static_loads,
            dt_out: d as f64 * dt,
            truth_in: Vec::with_capacity(n_truth),
            sensor_in: Vec::with_capacity(3 * n_sensors),
            truth_out: Vec::with_capacity(truth_columns(n_ws).len()),
            sensor_out: Vec::with_capacity(1 + 3 * n_sensors),
            truth_count: 0,
            sensor_count: 0,
            truth_rows: Vec::new(),
            sensor_rows: Vec::new(),
            track: None,
            track_in: Vec::new(),
            track_row: Vec::new(),
            line: None,
            line_row: Vec::new(),
        }
    }

    /// Also records the optional `channels` (from [`StepRecord::motions`]) after
    /// the accelerometers of each sensor row, in [`sensor_columns_with`] order,
    /// through the same anti-alias filter.
    pub fn with_channels(mut self, channels: SensorChannels) -> Recorder {
        let n = self.sensors.width();
        let extra = n * (channels.displacement as usize + channels.velocity as usize);
        self.sensors = Decimator::new(self.sensors.d, vec![false; n + extra]);
        self.sensor_in = Vec::with_capacity(n + extra);
        self.sensor_out = Vec::with_capacity(1 + n + extra);
        self.channels = channels;
        self
    }

    /// Truth and sensor rows produced so far.
    pub fn rows(&self) -> (usize, usize) {
        (self.truth_count, self.sensor_count)
    }

    /// Feeds one step, keeping the rows in [`Recorder::truth_rows`] and
    /// [`Recorder::sensor_rows`].
    pub fn push(&mut self, r: &StepRecord) {
        let p = self.advance(r);
        if p.truth {
            self.truth_rows.push(self.truth_out.clone());
        }
        if p.sensors {
            let row = self.sensor_out.iter().map(|v| v.unwrap_or(f64::NAN));
            self.sensor_rows.push(row.collect());
        }
    }

    /// Feeds one step, handing completed rows to `truth` and `sensors`
    /// (nothing is kept; no allocation).
    pub fn push_to(
        &mut self,
        r: &StepRecord,
        truth: &mut dyn RowSink,
        sensors: &mut dyn RowSink,
    ) -> std::io::Result<()> {
        let p = self.advance(r);
        if p.truth {
            truth.write_row(&self.truth_out)?;
        }
        if p.sensors {
            sensors.write_row(&self.sensor_out)?;
        }
        Ok(())
    }

    /// Filters one step; a completed row is left in `truth_out`/`sensor_out`.
    fn advance(&mut self, r: &StepRecord) -> Produced {
        let track_ready = self.push_track(r);
        let line_ready = self.push_line(r);
        let base = &mut self.truth_in;
        base.clear();
        for ws in &r.wheelsets {
            for w in &ws.wheels {
                base.extend_from_slice(&[
                    w.q,
                    w.y,
                    w.normal_force,
                    w.creep_fx,
                    w.creep_fy,
                    w.creep_mz,
                    w.xi,
                    w.eta,
                    w.phi,
                    w.contact_angle,
                    w.contact_y,
                    if w.flange { 1.0 } else { 0.0 },
                ]);
            }
        }
        let mut produced = Produced {
            truth: false,
            sensors: false,
        };
        if let Some(b) = self.truth.push(&self.truth_in) {
            let row = &mut self.truth_out;
            row.clear();
            row.push(Some(self.truth_count as f64 * self.dt_out));
            let nb = WHEEL_BASE.len();
            for j in 0..2 * self.n_ws {
                let v = &b[j * nb..(j + 1) * nb];
                row.extend(v.iter().map(|x| Some(*x)));
                let side = if j % 2 == 0 { Side::Left } else { Side::Right };
                row.push(derailment_quotient(side, v[1], v[0]));
                let q0 = self.static_loads[j];
                row.push(Some((q0 - v[0]) / q0));
            }
            for k in 0..self.n_ws {
                let (l, rr) = (&b[2 * k * nb..], &b[(2 * k + 1) * nb..]);
                row.push(Some(l[0] + rr[0]));
                row.push(Some(l[1] + rr[1]));
            }
            if track_ready {
                row.extend(self.track_row.iter().map(|x| Some(*x)));
            }
            if line_ready {
                row.extend(self.line_row.iter().map(|x| Some(*x)));
            }
            self.truth_count += 1;
            produced.truth = true;
        }
        let s = &mut self.sensor_in;
        s.clear();
        s.extend(r.sensors.iter().flat_map(|f| [f.0.z, f.0.y, f.0.x]));
        if self.channels.displacement {
            s.extend(r.motions.iter().flat_map(|m| {
                let d = m.displacement;
                [d.z, d.y, d.x]
            }));
        }
        if self.channels.velocity {
            s.extend(r.motions.iter().flat_map(|m| {
                let v = m.velocity;
                [v.z, v.y, v.x]
            }));
        }
        if let Some(row) = self.sensors.push(&self.sensor_in) {
            let v = &mut self.sensor_out;
            v.clear();
            v.push(Some(self.sensor_count as f64 * self.dt_out));
            v.extend(row.iter().map(|x| Some(*x)));
            self.sensor_count += 1;
            produced.sensors = true;
        }
        produced
    }
}

/// Writes the CSV header line of `columns`.
pub fn write_csv_header(w: &mut dyn Write, columns: &[Column]) -> std::io::Result<()> {
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))
}

/// Writes one CSV row: numbers in Rust's shortest round-trip form, undefined
/// values as empty fields.
pub fn write_csv_row(w: &mut dyn Write, row: &[Option<f64>]) -> std::io::Result<()> {
    let mut first = true;
    for v in row {
        if !first {
            w.write_all(b",")?;
        }
        first = false;
        if let Some(x) = v {
            write!(w, "{x:e}")?;
        }
    }
    writeln!(w)
}

// ---- Flexible-track truth columns (appended to the truth rows) ----

/// Per-wheel channels of the flexible track: (column stem, unit suffix, unit, description).
const TRACK_BASE: [(&str, &str, &str, &str); 6] = [
    (
        "rail",
        "_z_m",
        "m",
        "vertical rail displacement under the wheel, + up, from the unloaded rail",
    ),
    (
        "rail",
        "_y_m",
        "m",
        "lateral rail displacement under the wheel, + left",
    ),
    (
        "support",
        "_z_m",
        "m",
        "vertical displacement of the support (slab/sleeper) mass",
    ),
    ("pad", "_z_N", "N", "vertical pad force on the rail, + up"),
    (
        "pad",
        "_y_N",
        "N",
        "lateral fastener force on the rail, + left",
    ),
    (
        "foundation",
        "_z_N",
        "N",
        "vertical foundation force on the support, + up",
    ),
];

/// The flexible-track columns for `n_ws` wheelsets (`rail_w1L_z_m`, …), in CSV
/// order after [`truth_columns`].
pub fn track_columns(n_ws: usize) -> Vec<Column> {
    let mut c = Vec::new();
    for k in 0..n_ws {
        for s in 0..2 {
            let w = wheel_stem(k, s);
            for (stem, suffix, unit, desc) in TRACK_BASE {
                c.push(col(format!("{stem}_{w}{suffix}"), unit, desc));
            }
        }
    }
    c
}

impl Recorder {
    /// Also records the flexible track's channels ([`track_columns`], from
    /// [`StepRecord::track`]) at the end of each truth row, through the same filter.
    pub fn with_track(mut self, on: bool) -> Recorder {
        let width = TRACK_BASE.len() * 2 * self.n_ws;
        self.track = on.then(|| Decimator::new(self.truth.d, vec![false; width]));
        self.track_in = Vec::with_capacity(width);
        self.track_row = Vec::with_capacity(width);
        if on {
            self.truth_out.reserve(width);
        }
        self
    }

    /// Feeds the track channels of one step to their filter; true when an
    /// output row is complete (then in `track_row`).
    fn push_track(&mut self, r: &StepRecord) -> bool {
        let Some(dec) = self.track.as_mut() else {
            return false;
        };
        let v = &mut self.track_in;
        v.clear();
        for t in &r.track {
            v.extend_from_slice(&[
                t.rail_z,
                t.rail_y,
                t.support_z,
                t.pad_z,
                t.pad_y,
                t.foundation_z,
            ]);
        }
        match dec.push(&self.track_in) {
            Some(out) => {
                self.track_row.clear();
                self.track_row.extend_from_slice(out);
                true
            }
            None => false,
        }
    }
}

/// Writes a CSV with `columns` as header; numbers in Rust's shortest round-trip
/// form, undefined values as empty fields.
pub fn write_csv(
    w: &mut dyn Write,
    columns: &[Column],
    rows: impl Iterator<Item = Vec<Option<f64>>>,
) -> std::io::Result<()> {
    write_csv_header(w, columns)?;
    for row in rows {
        write_csv_row(w, &row)?;
    }
    Ok(())
}

/// A CSV table written row by row ([`write_csv_header`], [`write_csv_row`]).
pub struct CsvSink<W: Write> {
    w: W,
}

impl<W: Write> CsvSink<W> {
    /// Writes the header of `columns` to `w`.
    pub fn new(mut w: W, columns: &[Column]) -> std::io::Result<CsvSink<W>> {
        write_csv_header(&mut w, columns)?;
        Ok(CsvSink { w })
    }

    /// The writer, after [`RowSink::finish`].
    pub fn into_inner(self) -> W {
        self.w
    }
}

impl<W: Write> RowSink for CsvSink<W> {
    fn write_row(&mut self, row: &[Option<f64>]) -> std::io::Result<()> {
        write_csv_row(&mut self.w, row)
    }

    fn finish(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decimated_amplitude(f_hz: f64) -> f64 {
        // 10 kHz in, 2 kHz out; amplitude of the output after the start.
        let (fs, d) = (10_000.0, 5);
        let mut dec = Decimator::new(d, vec![false]);
        let mut out = Vec::new();
        for n in 0..20_000 {
            let x = (2.0 * std::f64::consts::PI * f_hz * n as f64 / fs).sin();
            if let Some(r) = dec.push(&[x]) {
                out.push(r[0]);
            }
        }
        // Amplitude by projection on sin/cos at the output instants t_k = k/2000.
        let f_alias = if f_hz > 1000.0 { 2000.0 - f_hz } else { f_hz };
        let (mut a, mut b) = (0.0, 0.0);
        let m = 3000;
        for (k, y) in out.iter().enumerate().skip(500).take(m) {
            let ph = 2.0 * std::f64::consts::PI * f_alias * k as f64 / 2000.0;
            a += y * ph.sin();
            b += y * ph.cos();
        }
        2.0 * a.hypot(b) / m as f64
    }

    #[test]
    fn the_filter_window_is_the_number_of_taps() {
        for d in [1, 2, 5, 7, 25, 1000] {
            assert_eq!(
                anti_alias_window_steps(d),
                anti_alias_taps(d).len(),
                "d = {d}"
            );
        }
        // 10 s at 1e-4 s and 2 kHz: 20 000 samples, the last 13 (6.5 ms) not written.
        assert_eq!(trimmed_end_samples(100_000, 5), 13);
        assert_eq!(trimmed_end_samples(100_000, 1), 0);
    }

    #[test]
    fn anti_alias_filter_passes_the_band_and_stops_aliases() {
        let h = anti_alias_taps(5);
        assert_eq!(h.len() % 2, 1);
        assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        // 600 Hz = 0.3 f_out passes (Blackman pass-band ripple ≈ 2e-4).
        let pass = decimated_amplitude(600.0);
        assert!((pass - 1.0).abs() < 1e-3, "{pass}");
        // 1400 Hz = 0.7 f_out would alias onto 600 Hz: ≥ 74 dB down.
        let stop = decimated_amplitude(1400.0);
        assert!(stop < 2e-4, "{stop}");
        // Zero delay: a slow ramp comes out on its own time stamps.
        let mut dec = Decimator::new(5, vec![false]);
        let mut k = 0;
        for n in 0..2000 {
            if let Some(r) = dec.push(&[n as f64 * 1e-3]) {
                if k > 20 {
                    assert!((r[0] - (5 * k) as f64 * 1e-3).abs() < 1e-12);
                }
                k += 1;
            }
        }
    }
}
