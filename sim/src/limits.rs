//! The limits of the inputs that size memory and work: checked before anything
//! is allocated, each error naming the field, the value and the limit.
//!
//! * [`MIN_TIME_STEP_S`] = 1e-7 s: two decades below the finest step the
//!   contact needs (the default scenario runs at 1e-4 s and its time-step
//!   convergence tests go down to 1e-5 s); a finer step only adds cost (10 s at
//!   1e-7 s are 10⁸ steps, see [`MAX_STEPS`]).
//! * [`MIN_DX_M`] = 1 µm: three decades below the 1 mm sample spacing of
//!   rail roughness records (EN 15610:2019, *Rail roughness measurement*); a
//!   finer spacing only multiplies the samples.
//! * [`MAX_SPEED_MPS`] = 200 m/s (720 km/h), above the rail speed record of
//!   159.7 m/s (574.8 km/h, TGV V150, 3 April 2007); beyond it only with
//!   `--allow-extreme`.
//! * [`MAX_BAND_RATIO`] = 10⁴ for λ_max/λ_min of a synthetic track: the track
//!   spectra span two decades (TB/T 3352-2014: 2–200 m, docs/track.md §0);
//!   and [`MAX_SYNTHESIS_TERMS`] cosine terms × samples per component (the
//!   cost of the cosine method is one complex rotation per term and sample).
//! * [`MAX_STEPS`] time steps of a run and [`MAX_DECIMATION`] steps per output
//!   sample.
//! * input files are read with a cap on their size
//!   ([`track_data::input_file`]).

use crate::sim_error::{SimError, SimResult};

/// Smallest time step, s.
pub const MIN_TIME_STEP_S: f64 = 1e-7;
/// Smallest sample spacing of a track, m.
pub const MIN_DX_M: f64 = track_data::measured::MIN_DX_M;
/// Largest forward speed without `--allow-extreme`, m/s.
pub const MAX_SPEED_MPS: f64 = 200.0;
/// Smallest forward speed, m/s: the creepages divide by the speed, and below
/// walking pace a rolling-contact model is the wrong tool.
pub const MIN_SPEED_MPS: f64 = 0.1;
/// Range of the wheel/rail shear modulus, Pa: 1 GPa (soft polymers' range
/// ends far below; every wheel and rail steel and cast iron is inside) to
/// 1000 GPa (above tungsten carbide, 270 GPa).
pub const SHEAR_MODULUS_RANGE_PA: (f64, f64) = (1e9, 1e12);
/// Range of the coefficient of friction: above 0 and at most 2 (wheel/rail
/// adhesion stays below 0.6; 2 leaves room for test-rig and sensitivity studies).
pub const FRICTION_RANGE: (f64, f64) = (0.0, 2.0);
/// Range of the track gauge, m: 0.381 m (the narrowest public gauge,
/// 15 in) to 2.0 m (above the broadest, 1.676 m).
pub const GAUGE_RANGE_M: (f64, f64) = (0.381, 2.0);
/// Largest λ_max/λ_min of a synthetic track's wavelength band.
pub const MAX_BAND_RATIO: f64 = 1e4;
/// Largest cosine terms × samples of one synthesized component: minutes of
/// work for the four components, enough for an hour of the default scenario
/// (10⁶ samples × 65 536 cosines = 6.6·10¹⁰).
pub const MAX_SYNTHESIS_TERMS: f64 = 1e11;
/// Largest number of time steps of one run (≈ 10⁵ s of computing at the
/// default scenario's ≈ 1 ms per step).
pub const MAX_STEPS: f64 = 1e8;
/// Largest number of time steps per output sample (1/(time_step_s ×
/// output_rate_hz)): the anti-alias filter keeps 27.5 × that many steps of
/// every channel (`crate::output`), 22 MB for 100 channels at the limit.
pub const MAX_DECIMATION: usize = 1_000;

/// A number as it appears in an error message: plain when short (`0.0139`),
/// else in the shortest scientific form (`1e-7`, `1e300`), else with six
/// significant digits (`3.000000e-1` for 0.1 + 0.2).
pub fn show(v: f64) -> String {
    let plain = format!("{v}");
    let short = format!("{v:e}");
    if plain.len() <= 8 {
        plain
    } else if short.len() <= 12 {
        short
    } else {
        format!("{v:.6e}")
    }
}

/// `Err` naming `field`, its value and the limit when `v < min`.
pub fn at_least(src: &str, field: &str, v: f64, min: f64, unit: &str, why: &str) -> SimResult<()> {
    if v >= min {
        Ok(())
    } else {
        Err(SimError::invalid(
            src,
            field,
            format!(
                "{} {unit} is below the limit {} {unit} ({why})",
                show(v),
                show(min)
            ),
        ))
    }
}

/// `Err` naming `field`, its value and the limit when `v > max`.
pub fn at_most(src: &str, field: &str, v: f64, max: f64, unit: &str, why: &str) -> SimResult<()> {
    if v <= max {
        Ok(())
    } else {
        Err(SimError::invalid(
            src,
            field,
            format!(
                "{} {unit} is above the limit {} {unit} ({why})",
                show(v),
                show(max)
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_shortened_and_short_ones_kept() {
        assert_eq!(show(0.5), "0.5");
        assert_eq!(show(1e-4), "0.0001");
        assert_eq!(show(1e-7), "1e-7");
        assert_eq!(show(1e8), "1e8");
        assert_eq!(show(0.0139), "0.0139");
        assert_eq!(show(1e300), "1e300");
        assert_eq!(show(5e-324), "5e-324");
        assert_eq!(show(1.234_567_890_123e300), "1.234568e300");
        assert_eq!(show(0.1 + 0.2), "3.000000e-1");
        assert_eq!(show(f64::NAN), "NaN");
        assert_eq!(show(f64::INFINITY), "inf");
    }

    #[test]
    fn the_limit_messages_name_field_value_and_limit() {
        let e = at_least("s.toml", "time_step_s", 1e-300, MIN_TIME_STEP_S, "s", "x")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("time_step_s") && e.contains("1e-300") && e.contains("1e-7"),
            "{e}"
        );
        assert!(at_most("s", "speed_mps", 200.0, MAX_SPEED_MPS, "m/s", "x").is_ok());
    }
}
