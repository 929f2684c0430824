//! Resampling a channel onto a uniform grid of rate R (`--resample-hz`).
//!
//! 1. Anti-alias: when R is below the record's own rate 1/h (h the median
//!    step), every component above 0.45·R (90 % of the new Nyquist
//!    frequency R/2) is removed with the zero-phase ideal low-pass of
//!    [`crate::band_limit::low_pass_zero_phase`] (mirror extension, no
//!    wrap-around), the samples taken as spaced by h. For timestamps within
//!    the jitter tolerance this is the filter of the record as sampled; for
//!    irregular ones it is the filter of the samples as a sequence, which
//!    moves each frequency by at most the relative step deviation.
//! 2. Interpolation: linear between the two samples around each new time
//!    j/R, 0 ≤ j/R ≤ the last timestamp, using the actual timestamps.
//!
//! A gap in the timestamps is refused before resampling (interpolating
//! across it would invent the missing part, [`super::timestamps`]).

/// Fraction of the new Nyquist frequency kept by the anti-alias filter.
pub const ANTI_ALIAS_FRACTION: f64 = 0.9;

/// The new grid: times j/R from 0 to the last of `t` (s from the first sample).
pub fn grid(t: &[f64], rate_hz: f64) -> Vec<f64> {
    let last = t.last().copied().unwrap_or(0.0);
    let n = (last * rate_hz + 1e-9).floor() as usize + 1;
    (0..n).map(|j| j as f64 / rate_hz).collect()
}

/// `x` sampled at times `t` (increasing, s), anti-alias filtered when
/// `rate_hz` is below 1/`median_step_s`, then interpolated onto [`grid`].
pub fn resample(t: &[f64], x: &[f64], median_step_s: f64, rate_hz: f64) -> Vec<f64> {
    let cut = ANTI_ALIAS_FRACTION * 0.5 * rate_hz;
    let filtered;
    let src = if rate_hz < 1.0 / median_step_s {
        filtered = crate::band_limit::low_pass_zero_phase(x, median_step_s, cut);
        &filtered
    } else {
        x
    };
    let g = grid(t, rate_hz);
    let mut out = Vec::with_capacity(g.len());
    let mut k = 0;
    for tj in g {
        while k + 2 < t.len() && t[k + 1] < tj {
            k += 1;
        }
        let (ta, tb) = (t[k], t[k + 1]);
        let w = ((tj - ta) / (tb - ta)).clamp(0.0, 1.0);
        out.push(src[k] + w * (src[k + 1] - src[k]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 5 Hz + 900 Hz at 5120 Hz resampled to 1024 Hz: the 900 Hz component
    /// (above the new Nyquist 512 Hz) is gone rather than aliased to
    /// 1024 − 900 = 124 Hz, the 5 Hz one kept to the accuracy of linear
    /// interpolation (error ≤ (ωΔ)²/8 of the amplitude).
    #[test]
    fn components_above_the_new_nyquist_are_removed_not_aliased() {
        let fs = 5120.0;
        let t: Vec<f64> = (0..5120).map(|k| k as f64 / fs).collect();
        let w = |f: f64, t: f64| (2.0 * std::f64::consts::PI * f * t).sin();
        let x: Vec<f64> = t.iter().map(|&t| w(5.0, t) + w(900.0, t)).collect();
        let y = resample(&t, &x, 1.0 / fs, 1024.0);
        let g = grid(&t, 1024.0);
        assert_eq!(g.len(), 1024);
        // away from the ends, the resampled signal is the 5 Hz tone alone
        let err = g
            .iter()
            .zip(&y)
            .skip(100)
            .take(824)
            .map(|(&t, &v)| (v - w(5.0, t)).abs())
            .fold(0.0, f64::max);
        // plus the leakage of the mirror extension's slope kink at the ends
        let bound = (2.0 * std::f64::consts::PI * 5.0 / fs).powi(2) / 8.0 + 3e-3;
        assert!(
            err < bound,
            "error {err} > {bound} (an aliased tone: error 1)"
        );
    }

    #[test]
    fn irregular_times_are_interpolated_on_their_own_timestamps() {
        let t = [0.0, 0.9e-3, 2.1e-3, 3.0e-3, 4.0e-3];
        let x: Vec<f64> = t.iter().map(|t| 2.0 * t + 1.0).collect();
        let y = resample(&t, &x, 1e-3, 2000.0);
        for (j, v) in y.iter().enumerate() {
            let tj = j as f64 / 2000.0;
            assert!((v - (2.0 * tj + 1.0)).abs() < 1e-12, "{j}: {v}");
        }
    }
}
