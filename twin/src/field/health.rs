//! Channel health of a measured record, checked before identification on
//! every channel in m/s² along +axis (after unit, calibration and sign).
//! Each finding is a warning in the output and in `summary.json`;
//! `--strict` makes any of them an error.
//!
//! * **saturation** (clipping): the channel holds its own largest or smallest
//!   value for at least [`CLIP_MIN_SAMPLES`] consecutive samples. A peak of a
//!   dynamic signal passes its extreme in about one sample; an ADC or
//!   conditioner at the end of its range holds it as long as the signal stays
//!   beyond.
//! * **dropout**: the channel holds one value (a lost buffer is usually
//!   zeros) for at least [`DROPOUT_MIN_S`] s and [`DROPOUT_MIN_SAMPLES`]
//!   samples away from its extremes.
//! * **spike**: an isolated outlier of the robust z-score ([`super::spikes`]);
//!   it is replaced by interpolation and reported.
//! * **gravity**: a DC-coupled vertical (z) channel whose mean differs from
//!   +g_n by more than [`GRAVITY_TOLERANCE_MPS2`]: a level DC accelerometer
//!   reads +9.81 m/s² on average (`vehicle_models::frames`), so a mean of 1
//!   (unit g declared as mps2), −9.81 (mounted z-down, declared up) or 0 (an
//!   AC-coupled sensor declared dc) is a wrong unit, sign or coupling. The
//!   tolerance leaves room for cant (g·cos 10° is 0.15 m/s² below g).
//! * **rms**: the standard deviation of the channel about its mean outside
//!   the plausible range of its sensor group (`twin/data/field/plausible-rms.toml`,
//!   with the sources of its bounds): a wrong unit or scale, or a dead sensor.

use std::collections::BTreeMap;

use anyhow::{Result, anyhow};
use serde::{Deserialize, Serialize};

use super::channel_map::G_N;

/// Shortest hold at the channel's extreme taken as saturation, samples.
pub const CLIP_MIN_SAMPLES: usize = 5;
/// Shortest hold of one value taken as a dropout, s.
pub const DROPOUT_MIN_S: f64 = 0.01;
/// Shortest hold of one value taken as a dropout, samples.
pub const DROPOUT_MIN_SAMPLES: usize = 10;
/// Largest |mean − g_n| of a DC-coupled vertical channel, m/s².
pub const GRAVITY_TOLERANCE_MPS2: f64 = 1.0;

/// The plausible-RMS table (`twin/data/field/plausible-rms.toml`).
pub const PLAUSIBLE_RMS: &str = include_str!("../../data/field/plausible-rms.toml");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RmsFile {
    rms_mps2: BTreeMap<String, [f64; 2]>,
}

/// The plausible RMS range per sensor group, m/s².
pub fn plausible_rms() -> Result<BTreeMap<String, [f64; 2]>> {
    let f: RmsFile = toml::from_str(PLAUSIBLE_RMS)
        .map_err(|e| anyhow!("twin/data/field/plausible-rms.toml: {e}"))?;
    for (g, [lo, hi]) in &f.rms_mps2 {
        if !(lo.is_finite() && hi.is_finite() && *lo > 0.0 && lo < hi) {
            return Err(anyhow!(
                "twin/data/field/plausible-rms.toml, rms_mps2.{g}: [{lo}, {hi}] is not a range 0 < lo < hi"
            ));
        }
    }
    Ok(f.rms_mps2)
}

/// One finding.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Channel (`acc_…` name).
    pub channel: String,
    /// Column of the data file.
    pub column: String,
    /// Check: `saturation`, `dropout`, `spike`, `gravity`, `rms`.
    pub check: &'static str,
    /// What was found and what was expected.
    pub message: String,
}

/// What the checks need to know of a channel.
#[derive(Debug, Clone, Copy)]
pub struct ChannelFacts<'a> {
    /// `acc_…` name.
    pub channel: &'a str,
    /// Column of the data file.
    pub column: &'a str,
    /// Axis.
    pub axis: char,
    /// DC-coupled.
    pub dc: bool,
    /// Sensor group (`axlebox`, `bogie`, `bogie_end`, `carbody`).
    pub group: &'a str,
}

/// Longest run of samples equal to `v`: (start, length).
fn longest_run_of(x: &[f64], v: f64) -> (usize, usize) {
    let (mut best, mut start, mut run) = ((0, 0), 0, 0);
    for (k, &s) in x.iter().enumerate() {
        if s == v {
            if run == 0 {
                start = k;
            }
            run += 1;
            if run > best.1 {
                best = (start, run);
            }
        } else {
            run = 0;
        }
    }
    best
}

/// Longest run of one repeated value that is neither the maximum nor the
/// minimum: (start, length, value).
fn longest_hold(x: &[f64], lo: f64, hi: f64) -> (usize, usize, f64) {
    let mut best = (0, 0, 0.0);
    let mut k = 0;
    while k < x.len() {
        let mut e = k + 1;
        while e < x.len() && x[e] == x[k] {
            e += 1;
        }
        if x[k] != lo && x[k] != hi && e - k > best.1 {
            best = (k, e - k, x[k]);
        }
        k = e;
    }
    best
}

/// The saturation, dropout, gravity and RMS checks of one channel sampled
/// every `dt_s` (spikes are found separately, [`super::spikes`]).
pub fn check_channel(
    x: &[f64],
    dt_s: f64,
    facts: ChannelFacts,
    rms_ranges: &BTreeMap<String, [f64; 2]>,
) -> Vec<Finding> {
    let mut out = Vec::new();
    let finding = |check: &'static str, message: String| Finding {
        channel: facts.channel.to_string(),
        column: facts.column.to_string(),
        check,
        message,
    };
    let n = x.len();
    if n == 0 {
        return out;
    }
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    for (v, side) in [(hi, "largest"), (lo, "smallest")] {
        let (start, len) = longest_run_of(x, v);
        if len >= CLIP_MIN_SAMPLES && hi > lo {
            out.push(finding(
                "saturation",
                format!(
                    "holds its {side} value {v:.6e} m/s² for {len} consecutive samples from {:.6} s: clipped at the end of the sensor's or the acquisition's range",
                    start as f64 * dt_s
                ),
            ));
        }
    }
    let min_hold = DROPOUT_MIN_SAMPLES.max((DROPOUT_MIN_S / dt_s).ceil() as usize);
    let (start, len, v) = longest_hold(x, lo, hi);
    if len >= min_hold {
        out.push(finding(
            "dropout",
            format!(
                "holds the value {v:.6e} m/s² for {len} samples ({:.4} s) from {:.6} s: a dropout (lost samples) of the acquisition",
                len as f64 * dt_s,
                start as f64 * dt_s
            ),
        ));
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    if facts.dc && facts.axis == 'z' && (mean - G_N).abs() > GRAVITY_TOLERANCE_MPS2 {
        out.push(finding(
            "gravity",
            format!(
                "DC-coupled vertical channel with mean {mean:.4} m/s², expected ≈ +{G_N} (gravity, within {GRAVITY_TOLERANCE_MPS2}): check its unit (g or mps2), orientation (z-down) and coupling (an AC-coupled sensor records no gravity)"
            ),
        ));
    }
    let rms = (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64).sqrt();
    if let Some([rlo, rhi]) = rms_ranges.get(facts.group) {
        if !(rms >= *rlo && rms <= *rhi) {
            out.push(finding(
                "rms",
                format!(
                    "RMS about the mean {rms:.4e} m/s² is outside the plausible [{rlo:e}, {rhi:e}] m/s² of a {} sensor: check its unit and calibration, or whether the sensor is connected",
                    facts.group
                ),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts(axis: char, dc: bool) -> ChannelFacts<'static> {
        ChannelFacts {
            channel: "acc_ab1L_z_mps2",
            column: "CH01",
            axis,
            dc,
            group: "axlebox",
        }
    }

    /// A clean axle-box signal (two tones, an irrational-ratio mix so no value repeats).
    fn clean(n: usize, mean: f64) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 / 2000.0;
                mean + 20.0 * (2.0 * std::f64::consts::PI * 37.0 * t).sin()
                    + 5.0 * (2.0 * std::f64::consts::PI * 151.3 * t + 0.7).sin()
            })
            .collect()
    }

    fn checks(x: &[f64], f: ChannelFacts) -> Vec<&'static str> {
        check_channel(x, 5e-4, f, &plausible_rms().unwrap())
            .iter()
            .map(|f| f.check)
            .collect()
    }

    #[test]
    fn a_clean_channel_passes_every_check() {
        assert!(checks(&clean(8000, G_N), facts('z', true)).is_empty());
        assert!(checks(&clean(8000, 0.0), facts('z', false)).is_empty());
        assert!(checks(&clean(8000, 0.0), facts('y', true)).is_empty());
    }

    #[test]
    fn each_check_fires_on_a_record_made_to_trip_it() {
        // saturation at +40 m/s²
        let x: Vec<f64> = clean(8000, 0.0).iter().map(|v| v.min(20.0)).collect();
        assert_eq!(checks(&x, facts('y', true)), ["saturation"]);
        // a 20 ms dropout to zeros
        let mut x = clean(8000, 0.0);
        x[3000..3040].fill(0.0);
        assert_eq!(checks(&x, facts('y', true)), ["dropout"]);
        // a DC vertical channel in g declared as m/s², one mounted z-down
        // and one AC-coupled declared dc
        for m in [1.0, -G_N, 0.0] {
            let x: Vec<f64> = clean(8000, 0.0).iter().map(|v| v / G_N + m).collect();
            let c = checks(&x, facts('z', true));
            assert!(c.contains(&"gravity"), "mean {m}: {c:?}");
        }
        // a dead channel and one a thousand times too large
        let x: Vec<f64> = clean(8000, 0.0).iter().map(|v| v * 1e-5).collect();
        assert_eq!(checks(&x, facts('y', true)), ["rms"]);
        let x: Vec<f64> = clean(8000, 0.0).iter().map(|v| v * 1e3).collect();
        assert_eq!(checks(&x, facts('y', true)), ["rms"]);
    }
}
