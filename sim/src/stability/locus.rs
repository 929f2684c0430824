//! Root locus (eigenvalues versus speed) and the linear critical speed: the
//! speed at which the largest real part of the running vehicle's eigenvalues
//! crosses zero, bracketed on a speed grid and refined by the Illinois
//! (modified regula falsi) method to 1e-10 relative in speed.

use super::model::{Mode, RunningModel};
use crate::sim_error::{SimError, SimResult};

/// The modes at one speed.
#[derive(Debug, Clone)]
pub struct LocusPoint {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Modes at that speed ([`RunningModel::modes`] order).
    pub modes: Vec<Mode>,
}

/// Header of `root_locus.csv`.
pub const ROOT_LOCUS_HEADER: &str = "speed_mps,mode,re_per_s,im_rad_per_s,f_hz,zeta,dominant_dof";

/// Most speeds of a grid (each an eigenvalue problem of the running vehicle,
/// milliseconds each: seconds for the whole grid).
pub const MAX_GRID_POINTS: usize = 10_000;

/// Speeds `from, from + step, …` up to and including `to` (m/s); at most
/// [`MAX_GRID_POINTS`].
pub fn speed_grid(from_mps: f64, to_mps: f64, step_mps: f64) -> SimResult<Vec<f64>> {
    check_range(from_mps, to_mps, step_mps)?;
    let n = ((to_mps - from_mps) / step_mps + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|i| from_mps + i as f64 * step_mps).collect();
    if to_mps - v[n] > 1e-9 * to_mps {
        v.push(to_mps);
    }
    Ok(v)
}

fn check_range(from_mps: f64, to_mps: f64, step_mps: f64) -> SimResult<()> {
    for (name, v) in [("from", from_mps), ("to", to_mps), ("step", step_mps)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::invalid(
                "stability",
                format!("speed {name}"),
                format!("{v} m/s: expected a finite speed > 0"),
            ));
        }
    }
    let points = (to_mps - from_mps) / step_mps + 1.0;
    if points > MAX_GRID_POINTS as f64 {
        return Err(SimError::invalid(
            "stability",
            "speed step",
            format!(
                "{} m/s over {:.6e}-{:.6e} m/s gives {points:.3e} speeds, more than {MAX_GRID_POINTS} eigenvalue problems",
                crate::limits::show(step_mps),
                from_mps,
                to_mps
            ),
        ));
    }
    if to_mps <= from_mps {
        return Err(SimError::invalid(
            "stability",
            "speed range",
            format!(
                "lowest {:.2} km/h must be below highest {:.2} km/h",
                from_mps * 3.6,
                to_mps * 3.6
            ),
        ));
    }
    Ok(())
}

/// The root locus on `speeds` (m/s).
pub fn root_locus(model: &RunningModel, speeds: &[f64]) -> SimResult<Vec<LocusPoint>> {
    root_locus_with_progress(model, speeds, &mut |_, _| {})
}

/// [`root_locus`], calling `progress(done, speeds.len())` after each speed.
pub fn root_locus_with_progress(
    model: &RunningModel,
    speeds: &[f64],
    progress: &mut dyn FnMut(usize, usize),
) -> SimResult<Vec<LocusPoint>> {
    speeds
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let p = LocusPoint {
                speed_mps: v,
                modes: model.modes(v)?,
            };
            progress(i + 1, speeds.len());
            Ok(p)
        })
        .collect()
}

/// The root locus as CSV text ([`ROOT_LOCUS_HEADER`]; one row per mode and speed).
pub fn root_locus_csv(points: &[LocusPoint]) -> String {
    let mut s = String::from(ROOT_LOCUS_HEADER);
    s.push('\n');
    for p in points {
        for (i, m) in p.modes.iter().enumerate() {
            s.push_str(&format!(
                "{},{},{:.9e},{:.9e},{:.9e},{:.9e},{}\n",
                p.speed_mps,
                i + 1,
                m.eigenvalue.re,
                m.eigenvalue.im,
                m.frequency_hz,
                m.damping_ratio,
                m.dominant_dof()
            ));
        }
    }
    s
}

/// The linear critical speed and the mode that goes unstable there.
#[derive(Debug, Clone)]
pub struct LinearCriticalSpeed {
    /// Critical speed, m/s.
    pub speed_mps: f64,
    /// The mode at the critical speed (its real part is ≈ 0).
    pub mode: Mode,
    /// Grid speeds that bracket the crossing (stable, unstable), m/s.
    pub bracket_mps: (f64, f64),
    /// Evaluations of the eigenvalues in the search.
    pub evaluations: usize,
}

fn describe_mode(m: &Mode) -> String {
    let shares: Vec<String> = m
        .dominant
        .iter()
        .map(|(n, s)| format!("{n} {:.0} %", 100.0 * s))
        .collect();
    format!(
        "s = {:.4} {:+.4}i 1/s, f = {:.3} Hz, ζ = {:.4}, dominant {}",
        m.eigenvalue.re,
        m.eigenvalue.im,
        m.frequency_hz,
        m.damping_ratio,
        shares.join(", ")
    )
}

/// Finds the lowest speed in [`from_mps`, `to_mps`] at which the largest real
/// part of the eigenvalues crosses zero from below: the grid of spacing
/// `step_mps` brackets the first crossing, the Illinois method refines it.
///
/// A range that does not bracket a crossing is an error that says so and
/// describes the least-damped mode at both ends.
pub fn critical_speed(
    model: &RunningModel,
    from_mps: f64,
    to_mps: f64,
    step_mps: f64,
) -> SimResult<LinearCriticalSpeed> {
    let grid = speed_grid(from_mps, to_mps, step_mps)?;
    let mut evaluations = 0usize;
    let mut g = |v: f64| -> SimResult<f64> {
        evaluations += 1;
        model.max_real_part(v)
    };
    let mut prev = (grid[0], g(grid[0])?);
    if prev.1 >= 0.0 {
        let m = model.least_damped(grid[0])?;
        return Err(SimError::invalid(
            "stability",
            "speed range",
            format!(
                "the vehicle is already unstable at the lowest speed {:.2} km/h ({}): the range does not bracket a crossing (lower the lowest speed)",
                grid[0] * 3.6,
                describe_mode(&m)
            ),
        ));
    }
    let mut bracket = None;
    for &v in &grid[1..] {
        let gv = g(v)?;
        if gv >= 0.0 {
            bracket = Some((prev, (v, gv)));
            break;
        }
        prev = (v, gv);
    }
    let Some(((mut a, mut fa), (mut b, mut fb))) = bracket else {
        let lo = model.least_damped(grid[0])?;
        let hi = model.least_damped(*grid.last().expect("grid is not empty"))?;
        return Err(SimError::invalid(
            "stability",
            "speed range",
            format!(
                "no eigenvalue crosses into the right half-plane between {:.2} and {:.2} km/h: the range does not bracket a crossing; \
                 least-damped mode at {:.2} km/h: {}; at {:.2} km/h: {}",
                grid[0] * 3.6,
                grid.last().unwrap_or(&0.0) * 3.6,
                grid[0] * 3.6,
                describe_mode(&lo),
                grid.last().unwrap_or(&0.0) * 3.6,
                describe_mode(&hi)
            ),
        ));
    };
    let bracket_mps = (a, b);
    // Illinois: regula falsi with the retained end's value halved.
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a) <= 1e-10 * b {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let fc = g(c)?;
        if fc >= 0.0 {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        if fc == 0.0 {
            break;
        }
    }
    let speed = 0.5 * (a + b);
    let mode = model.least_damped(speed)?;
    Ok(LinearCriticalSpeed {
        speed_mps: speed,
        mode,
        bracket_mps,
        evaluations,
    })
}
