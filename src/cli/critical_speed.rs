//! `railtwin critical-speed`: the critical speed of a vehicle.
//!
//! * `--method nonlinear` (default): the ramp-down method on perfect track
//!   after a lateral disturbance (the method, its defaults and the criterion
//!   for "hunting has decayed" are documented in `sim::stability::ramp_down`).
//! * `--method linear`: the eigenvalues of the running vehicle linearised about
//!   the centred position (`sim::stability`) on a speed grid from the lower to
//!   the higher of `--from-kmh`/`--to-kmh` in steps of `--step-kmh`, the
//!   critical speed refined between the bracketing grid speeds; writes
//!   `DIR/root_locus.csv` and `DIR/root_locus.svg`.
//! * `--method both`: the two, side by side.
//!
//! Contact for both: the default scenario's `[contact]` (S1002 on 60E1 at the
//! vehicle's rail inclination, G = 82 GPa, ν = 0.28, μ = 0.4); the linear
//! method uses Kalker's linear creep coefficients and the geometry linearised
//! harmonically at `--amplitude-mm` (`--contact rigid`, the default), or
//! (`--contact chain`) the wheel/rail forces linearised by central
//! differences of the simulator's own contact chain with the linear Kalker
//! law — every elastic patch, as the simulator sees them
//! (`sim::stability::contact_chain`; `--amplitude-mm` then only sets the
//! descriptive rigid-contact numbers).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use sim::scenario::Scenario;
use sim::stability::ramp_down::{RampSettings, ramp_down};
use sim::stability::{
    GeometryLinearisation, LinearCriticalSpeed, StabilityOptions, WheelRailLinearisation,
    critical_speed, root_locus, root_locus_csv, running_model, speed_grid,
};

use twin::output::write_atomically;

/// Which critical speed to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Eigenvalues of the linearised running vehicle (root locus).
    Linear,
    /// Ramp-down simulation (the nonlinear simulator).
    Nonlinear,
    /// Both, side by side.
    Both,
}

/// Where the linear method's wheel/rail forces come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Contact {
    /// One rigid contact point per wheel (contact tables, Kalker coefficients).
    Rigid,
    /// Central differences of the simulator's contact chain (all elastic patches).
    Chain,
}

/// Arguments of `railtwin critical-speed`.
#[derive(Debug, Args)]
pub struct CriticalSpeedArgs {
    /// Built-in vehicle name or a vehicle TOML file.
    #[arg(long)]
    pub vehicle: String,
    /// Method: linear, nonlinear or both.
    #[arg(long, value_enum, default_value_t = Method::Nonlinear)]
    pub method: Method,
    /// Start speed of the ramp, km/h (the vehicle must hunt there); for the
    /// linear method one end of the speed range.
    #[arg(long, default_value_t = 600.0)]
    pub from_kmh: f64,
    /// End speed of the ramp, km/h (below `--from-kmh`); for the linear method
    /// the other end of the speed range.
    #[arg(long, default_value_t = 100.0)]
    pub to_kmh: f64,
    /// Deceleration of the ramp, m/s² (slower ramps give a less biased result).
    #[arg(long, default_value_t = 0.5)]
    pub deceleration_mps2: f64,
    /// Linear method: speed step of the root locus grid, km/h.
    #[arg(long, default_value_t = 10.0)]
    pub step_kmh: f64,
    /// Linear method: amplitude of the harmonic linearisation of the contact
    /// geometry, mm (3 mm: the reference amplitude of the equivalent conicity
    /// in EN 14363 / UIC 518).
    #[arg(long, default_value_t = 3.0)]
    pub amplitude_mm: f64,
    /// Linear method: wheel/rail linearisation, `rigid` (one rigid contact
    /// point per wheel) or `chain` (the simulator's elastic contact chain,
    /// every loaded patch; needed where a wheel runs on two patches, e.g.
    /// S1002/60E1 at back-to-back 1360 mm).
    #[arg(long, value_enum, default_value_t = Contact::Rigid)]
    pub contact: Contact,
    /// Linear method: output folder for root_locus.csv and root_locus.svg.
    #[arg(long, default_value = "out/critical-speed")]
    pub out: PathBuf,
    /// Allow speeds above 720 km/h (200 m/s, `sim::limits::MAX_SPEED_MPS`).
    #[arg(long)]
    pub allow_extreme: bool,
}

/// Longest simulated ramp of the nonlinear method, s (an hour).
const MAX_RAMP_S: f64 = 3600.0;

/// The speeds and the deceleration against their limits, before any work.
fn check_limits(a: &CriticalSpeedArgs) -> Result<()> {
    use sim::limits::{MAX_SPEED_MPS, show};
    check_speed("from-kmh", a.from_kmh)?;
    check_speed("to-kmh", a.to_kmh)?;
    if !a.allow_extreme {
        for (name, v) in [("from-kmh", a.from_kmh), ("to-kmh", a.to_kmh)] {
            if v > MAX_SPEED_MPS * 3.6 {
                bail!(
                    "--{name} {} km/h: above the limit {} km/h (above the rail speed record); --allow-extreme lifts it",
                    show(v),
                    MAX_SPEED_MPS * 3.6
                );
            }
        }
    }
    if matches!(a.method, Method::Nonlinear | Method::Both) {
        let d = a.deceleration_mps2;
        if !(d.is_finite() && d > 0.0) {
            bail!(
                "--deceleration-mps2 {}: expected a finite deceleration > 0 m/s²",
                show(d)
            );
        }
        let ramp_s = (a.from_kmh - a.to_kmh).abs() / 3.6 / d;
        if ramp_s > MAX_RAMP_S {
            bail!(
                "--deceleration-mps2 {} m/s²: the ramp {} -> {} km/h would take {} s of simulated time, more than the limit {MAX_RAMP_S} s",
                show(d),
                show(a.from_kmh),
                show(a.to_kmh),
                show(ramp_s)
            );
        }
    }
    Ok(())
}

fn check_speed(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        bail!(
            "--{name}: {} is not a finite speed > 0 km/h",
            sim::limits::show(v)
        );
    }
    Ok(())
}

/// The linear analysis: prints its result, writes the root locus, and fails
/// (after writing) when the range does not bracket a crossing.
fn linear(a: &CriticalSpeedArgs) -> Result<LinearCriticalSpeed> {
    check_speed("from-kmh", a.from_kmh)?;
    check_speed("to-kmh", a.to_kmh)?;
    check_speed("step-kmh", a.step_kmh)?;
    if !(a.amplitude_mm.is_finite() && a.amplitude_mm > 0.0 && a.amplitude_mm <= 10.0) {
        bail!("--amplitude-mm: {} mm is not in (0, 10] mm", a.amplitude_mm);
    }
    let clock = std::time::Instant::now();
    let vehicle = vehicle_models::builtin::load(&a.vehicle)?;
    let mut sc = Scenario::default_scenario();
    sc.vehicle = a.vehicle.clone();
    let wheel_rail = match a.contact {
        Contact::Rigid => WheelRailLinearisation::RigidContact,
        Contact::Chain => {
            // The same creep assumption as the rigid method: Kalker's linear law.
            sc.contact.creep_law = "linear".into();
            WheelRailLinearisation::contact_chain()
        }
    };
    let opts = StabilityOptions {
        geometry: GeometryLinearisation::Harmonic {
            amplitude_m: a.amplitude_mm * 1e-3,
        },
        wheel_rail,
        ..Default::default()
    };
    let (model, lin) = running_model(&vehicle, &sc, &opts)?;
    let (lo, hi) = (
        a.from_kmh.min(a.to_kmh) / 3.6,
        a.from_kmh.max(a.to_kmh) / 3.6,
    );
    let speeds = speed_grid(lo, hi, a.step_kmh / 3.6)?;
    let locus = root_locus(&model, &speeds)?;
    let crit = critical_speed(&model, lo, hi, a.step_kmh / 3.6);
    let csv_path = a.out.join("root_locus.csv");
    write_atomically(&csv_path, |w| {
        w.write_all(root_locus_csv(&locus).as_bytes())?;
        Ok(())
    })
    .with_context(|| format!("writing {}", csv_path.display()))?;
    let svg_path = a.out.join("root_locus.svg");
    crate::demos::stability::draw_root_locus(
        &svg_path,
        &format!("{}: root locus", vehicle.name),
        &locus,
        crit.as_ref().ok(),
    )?;
    let l = &lin[0];
    let contact = match a.contact {
        Contact::Rigid => format!("linearised at {:.2} mm amplitude", a.amplitude_mm),
        Contact::Chain => "linearised from the simulator's contact chain (every elastic patch; \
             rigid-contact equivalents of its terms follow)"
            .to_string(),
    };
    let assumptions = format!(
        "S1002/60E1 1:40 {contact} (conicity {:.4}, contact-angle slope {:.2} rad/m, \
         r0 {:.4} m, b {:.4} m), Kalker linear creep f11 {:.3} MN, f22 {:.3} MN (G {:.0} GPa, nu {:.2}), spin moment neglected",
        l.conicity,
        l.contact_angle_slope,
        l.rolling_radius,
        l.contact_half_span,
        l.f11() * 1e-6,
        l.f22() * 1e-6,
        sc.contact.shear_modulus_pa * 1e-9,
        sc.contact.poisson
    );
    let c = crit.with_context(|| {
        format!(
            "vehicle {}: linear analysis ({assumptions}); root locus written to {} and {}",
            a.vehicle,
            csv_path.display(),
            svg_path.display()
        )
    })?;
    let dom: Vec<String> = c
        .mode
        .dominant
        .iter()
        .map(|(n, s)| format!("{n} {:.0} %", 100.0 * s))
        .collect();
    println!(
        "vehicle {}: linear critical speed {:.1} km/h ({:.2} m/s), onset frequency {:.3} Hz, dominant DOFs {}; \
         {assumptions}; bracket {:.1}-{:.1} km/h, {} eigenvalue solutions in {:.2} s; root locus: {}, {}",
        a.vehicle,
        c.speed_mps * 3.6,
        c.speed_mps,
        c.mode.frequency_hz,
        dom.join(", "),
        c.bracket_mps.0 * 3.6,
        c.bracket_mps.1 * 3.6,
        c.evaluations + speeds.len(),
        clock.elapsed().as_secs_f64(),
        csv_path.display(),
        svg_path.display()
    );
    Ok(c)
}

fn nonlinear(a: &CriticalSpeedArgs) -> Result<f64> {
    let mut s = RampSettings::new(&a.vehicle, a.from_kmh / 3.6, a.to_kmh / 3.6);
    s.deceleration_mps2 = a.deceleration_mps2;
    let clock = std::time::Instant::now();
    let r = ramp_down(&s)?;
    println!(
        "vehicle {}: nonlinear critical speed {:.1} km/h ({:.2} m/s); ramp {:.0} -> {:.0} km/h at {} m/s², \
         hunting envelope of the leading wheelset below {:.2} mm over {:.0} m \
         (largest amplitude on the ramp {:.2} mm); {:.1} s simulated in {:.1} s",
        a.vehicle,
        r.speed_mps * 3.6,
        r.speed_mps,
        a.from_kmh,
        a.to_kmh,
        s.deceleration_mps2,
        s.threshold_m * 1e3,
        s.window_m,
        r.max_lateral_m * 1e3,
        r.trace.last().map_or(0.0, |x| x.t),
        clock.elapsed().as_secs_f64()
    );
    Ok(r.speed_mps)
}

/// Runs the command.
pub fn run(a: CriticalSpeedArgs) -> Result<()> {
    check_limits(&a)?;
    match a.method {
        Method::Linear => linear(&a).map(|_| ()),
        Method::Nonlinear => nonlinear(&a).map(|_| ()),
        Method::Both => {
            let lin = linear(&a);
            let non = nonlinear(&a);
            let show = |r: &Result<f64>| match r {
                Ok(v) => format!("{:.1} km/h", v * 3.6),
                Err(e) => format!("none ({})", e.root_cause()),
            };
            let lin_v = lin
                .as_ref()
                .map(|c| c.speed_mps)
                .map_err(|e| anyhow::anyhow!("{e:#}"));
            let non_v = non
                .as_ref()
                .map(|v| *v)
                .map_err(|e| anyhow::anyhow!("{e:#}"));
            println!(
                "vehicle {}: linear {} | nonlinear {}",
                a.vehicle,
                show(&lin_v),
                show(&non_v)
            );
            if let Err(e) = lin {
                eprintln!("linear: {e:#}");
            }
            non.map(|_| ())
        }
    }
}
