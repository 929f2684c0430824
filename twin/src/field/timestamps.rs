//! Sample times of a measured record: offset, sample interval, jitter and gaps.
//!
//! Timestamps are taken relative to the first one, in the column's own unit
//! before scaling to seconds (t_k − t_0 of two epoch values is exact in
//! floating point, so an epoch offset of 1.7·10⁹ s costs no resolution beyond
//! the file's). With h the median of the steps t_k − t_{k−1}:
//!
//! * a step ≤ 0 is an error (time must increase);
//! * a step above 1.5 h is a **gap** (≈ step/h − 1 samples missing), reported
//!   with its time and length;
//! * a step that differs from h by more than `jitter_tolerance`·h (default
//!   0.1) is **irregular**;
//! * a record without gaps and irregular steps is uniformly sampled: the
//!   acquisition's clock ticks uniformly and the timestamps carry jitter.
//!   Its interval Δt and origin a are the least-squares fit t_k ≈ a + k·Δt
//!   over all samples (the median alone would carry one step's jitter), and
//!   the largest |t_k − a − k·Δt| is reported as the jitter.
//!
//! A record with gaps is refused (the twin needs a contiguous record: split
//! it at the gaps); an irregular one is refused unless it is resampled
//! (`--resample-hz`, [`super::resample`]).

use anyhow::{Result, bail};
use serde::Serialize;

/// A gap in the timestamps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// Data row (1-based) after which the gap starts.
    pub after_row: usize,
    /// Time of that row from the first sample, s.
    pub at_s: f64,
    /// Length of the step, s.
    pub step_s: f64,
    /// Samples missing at the median step.
    pub missing_samples: usize,
}

/// What the timestamps of a record say.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeAxis {
    /// First timestamp as written, in seconds of its unit (epoch seconds for
    /// `epoch_s`/`epoch_ms`).
    pub origin_s: f64,
    /// Median step, s.
    pub median_step_s: f64,
    /// Least-squares sample interval, s (the median step when the record is
    /// not uniform).
    pub dt_s: f64,
    /// Offset a of the fitted grid from the first timestamp, s.
    pub grid_offset_s: f64,
    /// Largest deviation of a timestamp from the fitted grid, s.
    pub max_jitter_s: f64,
    /// Largest |step − h|/h over the steps that are not gaps.
    pub max_step_deviation: f64,
    /// Steps outside the jitter tolerance that are not gaps.
    pub irregular_steps: usize,
    /// The first of them: (row, step s).
    pub first_irregular: Option<(usize, f64)>,
    /// Gaps.
    pub gaps: Vec<Gap>,
    /// Times from the first timestamp, s.
    #[serde(skip)]
    pub relative_s: Vec<f64>,
}

/// Analyses the timestamps `raw` (in units of `seconds_per_unit` s);
/// `source` names the file and column in errors.
pub fn analyse(
    raw: &[f64],
    seconds_per_unit: f64,
    tolerance: f64,
    source: &str,
) -> Result<TimeAxis> {
    let n = raw.len();
    if n < 2 {
        bail!("{source}: {n} samples; at least 2 are needed to know the sample rate");
    }
    let t0 = raw[0];
    let relative_s: Vec<f64> = raw.iter().map(|t| (t - t0) * seconds_per_unit).collect();
    let mut steps: Vec<f64> = Vec::with_capacity(n - 1);
    for k in 1..n {
        let d = relative_s[k] - relative_s[k - 1];
        if !(d > 0.0) {
            bail!(
                "{source}, row {}: time {} does not increase from the previous row ({})",
                k + 1,
                raw[k],
                raw[k - 1]
            );
        }
        steps.push(d);
    }
    let h = median(&steps);
    let mut gaps = Vec::new();
    let mut irregular_steps = 0;
    let mut first_irregular = None;
    let mut max_step_deviation: f64 = 0.0;
    for (i, &d) in steps.iter().enumerate() {
        if d > 1.5 * h {
            gaps.push(Gap {
                after_row: i + 1,
                at_s: relative_s[i],
                step_s: d,
                missing_samples: ((d / h).round() as usize).saturating_sub(1),
            });
            continue;
        }
        let dev = (d - h).abs() / h;
        max_step_deviation = max_step_deviation.max(dev);
        if dev > tolerance {
            irregular_steps += 1;
            first_irregular.get_or_insert((i + 2, d));
        }
    }
    let (dt_s, grid_offset_s, max_jitter_s) = if gaps.is_empty() {
        fit_grid(&relative_s)
    } else {
        (h, 0.0, f64::NAN)
    };
    Ok(TimeAxis {
        origin_s: t0 * seconds_per_unit,
        median_step_s: h,
        dt_s,
        grid_offset_s,
        max_jitter_s,
        max_step_deviation,
        irregular_steps,
        first_irregular,
        gaps,
        relative_s,
    })
}

impl TimeAxis {
    /// The sample interval of a uniformly sampled record; an error listing
    /// the gaps, or the first irregular step, otherwise.
    pub fn uniform(&self, source: &str, tolerance: f64) -> Result<f64> {
        self.contiguous(source)?;
        if let Some((row, d)) = self.first_irregular {
            bail!(
                "{source}: irregular sampling: {} steps differ from the median step {:.6e} s by more than the jitter tolerance {tolerance} of it, the first at row {row} ({d:.6e} s); resample with --resample-hz R or raise [time] jitter_tolerance",
                self.irregular_steps,
                self.median_step_s
            );
        }
        Ok(self.dt_s)
    }

    /// An error listing the gaps, if any.
    pub fn contiguous(&self, source: &str) -> Result<()> {
        if self.gaps.is_empty() {
            return Ok(());
        }
        let list: Vec<String> = self
            .gaps
            .iter()
            .take(5)
            .map(|g| {
                format!(
                    "after row {} at {:.6} s: {:.6} s (≈ {} samples missing)",
                    g.after_row, g.at_s, g.step_s, g.missing_samples
                )
            })
            .collect();
        bail!(
            "{source}: {} gap(s) in the timestamps (steps above 1.5 × the median step {:.6e} s): {}{}; the twin needs a contiguous record — split it at the gaps",
            self.gaps.len(),
            self.median_step_s,
            list.join("; "),
            if self.gaps.len() > 5 { "; …" } else { "" }
        )
    }
}

/// The median of `x` (not empty).
pub fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let m = *m;
    if v.len() % 2 == 1 {
        m
    } else {
        let lo = v[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo + m)
    }
}

/// Least-squares t_k ≈ a + k·Δt: (Δt, a, max |t_k − a − kΔt|).
fn fit_grid(t: &[f64]) -> (f64, f64, f64) {
    let n = t.len() as f64;
    let kbar = 0.5 * (n - 1.0);
    let tbar = t.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &tk) in t.iter().enumerate() {
        let dk = k as f64 - kbar;
        sxy += dk * (tk - tbar);
        sxx += dk * dk;
    }
    let dt = sxy / sxx;
    let a = tbar - dt * kbar;
    let jitter = t
        .iter()
        .enumerate()
        .map(|(k, &tk)| (tk - a - k as f64 * dt).abs())
        .fold(0.0, f64::max);
    (dt, a, jitter)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Epoch milliseconds at 2 kHz with ±1 µs jitter: uniform, the fitted
    /// interval within 1e-9 of the clock's and the jitter found.
    #[test]
    fn epoch_milliseconds_with_microsecond_jitter_are_uniform() {
        let (dt, t0) = (0.5, 1.766e12); // ms
        let raw: Vec<f64> = (0..4000)
            .map(|k| t0 + k as f64 * dt + if k % 2 == 0 { 1e-3 } else { -1e-3 })
            .collect();
        let ax = analyse(&raw, 1e-3, 0.1, "f.csv").unwrap();
        let h = ax.uniform("f.csv", 0.1).unwrap();
        assert!((h - 5e-4).abs() < 1e-12, "{h}");
        assert!((ax.max_jitter_s - 1e-6).abs() < 1e-7, "{}", ax.max_jitter_s);
        assert!((ax.origin_s - 1.766e9).abs() < 1e-3);
    }

    #[test]
    fn gaps_and_irregular_steps_are_reported() {
        let mut t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
        for v in &mut t[50..] {
            *v += 5e-3; // 5 samples lost after row 50
        }
        let ax = analyse(&t, 1.0, 0.1, "f.csv").unwrap();
        assert_eq!(ax.gaps.len(), 1);
        assert_eq!((ax.gaps[0].after_row, ax.gaps[0].missing_samples), (50, 5));
        let e = ax.uniform("f.csv", 0.1).unwrap_err().to_string();
        assert!(e.contains("gap") && e.contains("after row 50"), "{e}");
        let mut t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
        t[30] += 3e-4;
        let ax = analyse(&t, 1.0, 0.1, "f.csv").unwrap();
        assert!(ax.gaps.is_empty());
        let e = ax.uniform("f.csv", 0.1).unwrap_err().to_string();
        assert!(e.contains("irregular") && e.contains("row 31"), "{e}");
        let e = analyse(&[0.0, 1.0, 1.0], 1.0, 0.1, "f.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 3") && e.contains("does not increase"),
            "{e}"
        );
    }
}
