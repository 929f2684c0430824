//! The memory an identification needs, estimated before any of it is
//! allocated, from the twin's sizes (n states, m forces, p measured channels)
//! and the record's N samples. Counted in f64 values (8 bytes):
//!
//! * the record and the results: y (p × N), the identified forces, their σ and
//!   the reconstruction (m, m, p × N), the states (n × N), each about four
//!   times (the record as read, the problem and the solver's scaled data
//!   vectors; the solution, its assembly, the reconstruction of every output
//!   with its σ and the output tables): 4·(2p + 2m + n)·N. Measured with `dp`
//!   on the `paper27` twin (n = 58, m = 12, p = 24) at 2 kHz: 3.6–4.1 kB per
//!   sample (README, "Benchmarks"), this count 4.2 kB;
//! * `dp`: the exact pass's checkpoints and one block of recomputed gains,
//!   2·√(N·(n² + n)·(m·n + m² + m)) (`inverse::tikhonov::riccati`, "Storage"):
//!   it grows with √N, 73 MB for an hour at 2 kHz with the `paper27` twin;
//! * `dp-steady`, `gdf`: the backward sweep's gains and weight inverses
//!   (m·n + m² per sample);
//! * `akf`: the augmented filter's predicted covariances ((n + m)² per sample,
//!   `inverse::kalman`);
//! * `fixed-lag`: the window matrices of every lag step (n² + m·n + 2m² per
//!   step, `inverse::fixed_lag`) on top of the dp-like record arrays.
//!
//! The AR force prior augments the state by its order × m.

use anyhow::Result;
use vehicle_models::Vehicle;

use super::{ForcePrior, IdentifySettings, MethodName, build_twin, resolve_sensor_axes};

/// The estimate and the sizes it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryEstimate {
    /// Estimated peak of the identification's arrays, bytes.
    pub bytes: f64,
    /// States, forces, measured channels of the twin.
    pub sizes: (usize, usize, usize),
    /// Samples of the record and lag steps (fixed-lag).
    pub samples: usize,
    /// Lag steps (fixed-lag; 0 otherwise).
    pub lag_steps: usize,
}

impl std::fmt::Display for MemoryEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (n, m, p) = self.sizes;
        write!(
            f,
            "{:.2} GB for {} samples of a twin with {n} states, {m} forces, {p} channels",
            self.bytes / 1e9,
            self.samples
        )?;
        if self.lag_steps > 0 {
            write!(f, " and {} lag steps", self.lag_steps)?;
        }
        Ok(())
    }
}

/// The f64 values of the arrays for the sizes (see the module doc).
pub fn estimated_values(
    method: MethodName,
    (n, m, p): (usize, usize, usize),
    samples: usize,
    lag_steps: usize,
) -> f64 {
    let (n, m, p, nn, lag) = (
        n as f64,
        m as f64,
        p as f64,
        samples as f64,
        lag_steps as f64,
    );
    let record = 4.0 * (2.0 * p + 2.0 * m + n) * nn;
    let per_sample = match method {
        MethodName::Dp => 0.0,
        MethodName::DpSteady | MethodName::Gdf => m * n + m * m,
        MethodName::Akf => (n + m) * (n + m),
        MethodName::FixedLag => 0.0,
    };
    let window = if method == MethodName::FixedLag {
        lag * (n * n + m * n + 2.0 * m * m)
    } else {
        0.0
    };
    let checkpoints = if method == MethodName::Dp {
        2.0 * (nn * (n * n + n) * (m * n + m * m + m)).sqrt()
    } else {
        0.0
    };
    record + per_sample * nn + window + checkpoints
}

/// The memory [`super::identify`] needs for `samples` samples at `dt_s` with
/// `settings` on `vehicle` (builds the twin, which is cheap, to know its sizes).
pub fn estimate_memory(
    vehicle: &Vehicle,
    settings: &IdentifySettings,
    samples: usize,
    dt_s: f64,
) -> Result<MemoryEstimate> {
    let wanted = resolve_sensor_axes(&settings.sensors, vehicle)?;
    let (twin, channels) = build_twin(vehicle, settings.dofs, &wanted)?;
    let mut n = twin.model.n_states();
    let m = twin.model.n_inputs();
    let p = channels.len();
    if let ForcePrior::Autoregressive { order, .. } = &settings.force_prior {
        n += order * m;
    }
    let lag_steps = match (settings.method, settings.latency_s) {
        (MethodName::FixedLag, Some(l)) if l.is_finite() && l >= 0.0 => {
            (l / dt_s).round().min(samples as f64) as usize
        }
        _ => 0,
    };
    let values = estimated_values(settings.method, (n, m, p), samples, lag_steps);
    Ok(MemoryEstimate {
        bytes: 8.0 * values,
        sizes: (n, m, p),
        samples,
        lag_steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_grows_with_samples_and_lag_as_the_arrays_do() {
        let s = (54, 8, 30);
        let a = estimated_values(MethodName::DpSteady, s, 1000, 0);
        assert_eq!(estimated_values(MethodName::DpSteady, s, 2000, 0), 2.0 * a);
        // dp: the record arrays grow with N, the checkpoints with √N
        let d1 = estimated_values(MethodName::Dp, s, 10_000, 0);
        let d4 = estimated_values(MethodName::Dp, s, 40_000, 0);
        let record = 4.0 * (2.0 * 30.0 + 2.0 * 8.0 + 54.0);
        let ck = 2.0 * ((54.0 * 54.0 + 54.0) * (8.0 * 54.0 + 64.0 + 8.0) * 10_000.0f64).sqrt();
        assert!((d1 - (record * 10_000.0 + ck)).abs() <= 1e-9 * d1);
        assert!((d4 - (record * 40_000.0 + 2.0 * ck)).abs() <= 1e-9 * d4);
        assert!(d1 < a * 10.0, "dp stores no gains per sample");
        let f0 = estimated_values(MethodName::FixedLag, s, 1000, 0);
        let f1 = estimated_values(MethodName::FixedLag, s, 1000, 100);
        assert_eq!(f1 - f0, 100.0 * (54.0 * 54.0 + 8.0 * 54.0 + 2.0 * 64.0));
        assert!(estimated_values(MethodName::Akf, s, 1000, 0) > a);
    }
}
