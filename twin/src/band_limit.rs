//! Zero-phase band limitation of a scored signal to the excitation band.
//!
//! The closed loop scores with Pearson's γ on the full record after the mean
//! is removed; any filtering is applied identically to truth and estimate and
//! written in the summary. A case that compares a signal whose only
//! excitation is the track may limit both signals to the band the track
//! excites: a track irregularity synthesised for wavelengths λ_min … λ_max and
//! run over at speed V excites f = V/λ_max … V/λ_min (the spatial-to-temporal
//! frequency map f = V/λ of a vehicle running at constant speed V over a
//! fixed spatial profile). Above V/λ_min what the sensors carry is their noise
//! and the vehicle's nonlinear residue, not the response to the track.
//!
//! The filter is an ideal low-pass applied in the frequency domain to the
//! signal's even (mirror) extension of length 2N: the extension has no jump at
//! the record's ends, so the mask adds no wrap-around leakage, and the result
//! is real and zero-phase (a symmetric mask). The same function is applied to
//! truth and estimate, so their γ is the correlation within the band.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// The upper frequency (Hz) a track band of shortest wavelength
/// `lambda_min_m` excites at speed `speed_mps`: f = V / λ_min.
pub fn excitation_upper_frequency_hz(speed_mps: f64, lambda_min_m: f64) -> f64 {
    speed_mps / lambda_min_m
}

/// `signal` (sampled every `dt_s`) with every frequency component above
/// `f_max_hz` removed (ideal zero-phase low-pass on the even extension).
/// A signal shorter than two samples, or `f_max_hz` at or above Nyquist, is
/// returned unchanged.
pub fn low_pass_zero_phase(signal: &[f64], dt_s: f64, f_max_hz: f64) -> Vec<f64> {
    let n = signal.len();
    let nyquist = 0.5 / dt_s;
    if n < 2 || !(f_max_hz < nyquist) {
        return signal.to_vec();
    }
    // Even extension x_0 … x_{N−1}, x_{N−1} … x_0 (period 2N, continuous).
    let m = 2 * n;
    let mut buf: Vec<Complex<f64>> = signal
        .iter()
        .chain(signal.iter().rev())
        .map(|&x| Complex::new(x, 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(m).process(&mut buf);
    // Bin k is k/(m dt) Hz; bins k and m − k are the same frequency.
    let df = 1.0 / (m as f64 * dt_s);
    for (k, c) in buf.iter_mut().enumerate() {
        let k_eff = k.min(m - k);
        if k_eff as f64 * df > f_max_hz {
            *c = Complex::new(0.0, 0.0);
        }
    }
    planner.plan_fft_inverse(m).process(&mut buf);
    let scale = 1.0 / m as f64;
    buf[..n].iter().map(|c| c.re * scale).collect()
}

/// `signal` with every frequency component at or below `f_min_hz` removed:
/// the complement `x − low_pass_zero_phase(x, dt, f_min)` of the same ideal
/// zero-phase filter, so the two bands add up to the signal exactly. It
/// scores an identification from AC-coupled sensors on the band they keep.
pub fn high_pass_zero_phase(signal: &[f64], dt_s: f64, f_min_hz: f64) -> Vec<f64> {
    let low = low_pass_zero_phase(signal, dt_s, f_min_hz);
    signal.iter().zip(&low).map(|(x, l)| x - l).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(n: usize, dt: f64, f: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * dt + phase).sin())
            .collect()
    }

    #[test]
    fn the_excitation_band_of_the_default_track_ends_at_35_hz() {
        // 2 m shortest wavelength at 70 m/s (the default scenario).
        assert!((excitation_upper_frequency_hz(70.0, 2.0) - 35.0).abs() < 1e-12);
    }

    #[test]
    fn a_component_inside_the_band_passes_and_one_above_is_removed() {
        // 2 kHz, 4 s; 10 Hz and 80 Hz on exact bins of the 2N extension are not
        // needed: the even extension has no jump, so leakage stays small.
        let (n, dt) = (8000, 5e-4);
        let low = sine(n, dt, 10.0, 0.3);
        let high = sine(n, dt, 80.0, 1.1);
        let mixed: Vec<f64> = low.iter().zip(&high).map(|(a, b)| a + b).collect();
        let out = low_pass_zero_phase(&mixed, dt, 35.0);
        // Away from the ends (the extension's kink in slope leaks a little).
        let inner = 400..n - 400;
        let err = inner
            .clone()
            .map(|i| (out[i] - low[i]).abs())
            .fold(0.0, f64::max);
        assert!(err < 2e-3, "in-band error {err}");
        // Zero phase and the 80 Hz part gone: the RMS difference from the
        // in-band sine alone (a one-sample shift at 10 Hz, 2 kHz would give
        // 0.022, the unremoved 80 Hz sine 0.71).
        let rms_residue: f64 = (inner
            .clone()
            .map(|i| (out[i] - low[i]).powi(2))
            .sum::<f64>()
            / inner.len() as f64)
            .sqrt();
        assert!(rms_residue < 1e-3, "residue {rms_residue}");
    }

    #[test]
    fn the_filter_is_linear_and_keeps_the_mean() {
        let (n, dt) = (3001, 5e-4);
        let a = sine(n, dt, 3.0, 0.0);
        let b = sine(n, dt, 200.0, 0.5);
        let fa = low_pass_zero_phase(&a, dt, 35.0);
        let fb = low_pass_zero_phase(&b, dt, 35.0);
        let ab: Vec<f64> = a
            .iter()
            .zip(&b)
            .map(|(x, y)| 2.0 * x - 3.0 * y + 5.0)
            .collect();
        let fab = low_pass_zero_phase(&ab, dt, 35.0);
        for i in 0..n {
            let expect = 2.0 * fa[i] - 3.0 * fb[i] + 5.0;
            assert!((fab[i] - expect).abs() < 1e-9, "sample {i}");
        }
    }

    #[test]
    fn a_cut_off_at_or_above_nyquist_returns_the_signal() {
        let x = sine(100, 5e-4, 300.0, 0.2);
        assert_eq!(low_pass_zero_phase(&x, 5e-4, 1000.0), x);
    }
}
