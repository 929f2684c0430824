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
//! Contact for both: the `[contact]` of `--scenario` (default: the embedded
//! scenario's, S1002 on 60E1 at the vehicle's rail inclination, G = 82 GPa,
//! ν = 0.28, μ = 0.4, SHE creep law) with the overrides `--shear-modulus-pa`,
//! `--poisson`, `--friction`, `--creep-law`, `--back-to-back-mm`, `--gauge-mm`;
//! the values used are printed. The nonlinear method runs the scenario's creep
//! law; the linear method uses Kalker's linear creep coefficients and the geometry linearised
//! harmonically at `--amplitude-mm` (`--contact rigid`, the default), or
//! (`--contact chain`) the wheel/rail forces linearised by central
//! differences of the simulator's own contact chain with the linear Kalker
//! law — every elastic patch, as the simulator sees them
//! (`sim::stability::contact_chain`; `--amplitude-mm` then only sets the
//! descriptive rigid-contact numbers).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use sim::scenario::{CreepLaw, Scenario};
use sim::stability::ramp_down::{RampSettings, ramp_down_with_progress};
use sim::stability::running_gear::running_gear;
use sim::stability::{
    GeometryLinearisation, LinearCriticalSpeed, StabilityOptions, WheelRailLinearisation,
    critical_speed, root_locus_csv, root_locus_with_progress, running_model, speed_grid,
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
    /// Built-in vehicle name or a vehicle TOML file (default: the vehicle of
    /// `--scenario`, or of the embedded default scenario, crh380a).
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Scenario TOML file (or `default`) whose `[contact]` both methods use;
    /// its track, speed and duration are not used.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Overrides of the scenario's `[contact]`.
    #[command(flatten)]
    pub contact_overrides: super::contact_overrides::ContactOverrideArgs,
    /// Method: linear, nonlinear or both.
    #[arg(long, value_enum, default_value_t = Method::Nonlinear)]
    pub method: Method,
    /// Start speed of the ramp, km/h (the vehicle must hunt there); for the
    /// linear method one end of the speed range [default: 600].
    #[arg(long, allow_negative_numbers = true)]
    pub from_kmh: Option<f64>,
    /// End speed of the ramp, km/h (below `--from-kmh`); for the linear method
    /// the other end of the speed range [default: 100].
    #[arg(long, allow_negative_numbers = true)]
    pub to_kmh: Option<f64>,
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

/// The speed range asked for when `--from-kmh`/`--to-kmh` are not given, km/h
/// (the range of today's high-speed service with a margin, below the
/// 720 km/h limit).
const DEFAULT_RANGE_KMH: (f64, f64) = (600.0, 100.0);

/// The speed range of a run, km/h.
#[derive(Debug, Clone, Copy)]
struct Range {
    from_kmh: f64,
    to_kmh: f64,
    /// Neither end was given: the question is "what is the critical speed of
    /// this vehicle?", and a vehicle stable over the whole default range is an
    /// answer (the critical speed lies above it), not an error. A range the
    /// user gave must bracket the critical speed.
    default: bool,
}

impl Range {
    fn of(a: &CriticalSpeedArgs) -> Self {
        Self {
            from_kmh: a.from_kmh.unwrap_or(DEFAULT_RANGE_KMH.0),
            to_kmh: a.to_kmh.unwrap_or(DEFAULT_RANGE_KMH.1),
            default: a.from_kmh.is_none() && a.to_kmh.is_none(),
        }
    }
}

/// The speeds and the deceleration against their limits, before any work.
fn check_limits(a: &CriticalSpeedArgs) -> Result<()> {
    use sim::limits::{MAX_SPEED_MPS, show};
    let r = Range::of(a);
    check_speed("from-kmh", r.from_kmh)?;
    check_speed("to-kmh", r.to_kmh)?;
    if !a.allow_extreme {
        for (name, v) in [("from-kmh", r.from_kmh), ("to-kmh", r.to_kmh)] {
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
        let ramp_s = (r.from_kmh - r.to_kmh).abs() / 3.6 / d;
        if ramp_s > MAX_RAMP_S {
            bail!(
                "--deceleration-mps2 {} m/s²: the ramp {} -> {} km/h would take {} s of simulated time, more than the limit {MAX_RAMP_S} s",
                show(d),
                show(r.from_kmh),
                show(r.to_kmh),
                show(ramp_s)
            );
        }
    }
    Ok(())
}

/// The scenario (contact) and vehicle of the run, with the overrides applied;
/// prints the contact values and any vehicle/scenario disagreement.
fn contact_scenario(a: &CriticalSpeedArgs) -> Result<(Scenario, vehicle_models::Vehicle)> {
    let mut sc = match &a.scenario {
        Some(s) => Scenario::load(s)?,
        None => Scenario::default_scenario(),
    };
    if let Some(v) = &a.vehicle {
        sc.vehicle = v.clone();
    }
    a.contact_overrides.apply(&mut sc)?;
    sc.contact.validate(
        a.scenario
            .as_deref()
            .unwrap_or("built-in scenario \"default\""),
    )?;
    let vehicle = vehicle_models::builtin::load(&sc.vehicle)?;
    Ok((sc, vehicle))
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

/// The share of a mode's kinetic energy per wheelset and per bogie (frame
/// and its wheelsets), the largest of each named first, and the car body.
fn mode_by_running_gear(vehicle: &vehicle_models::Vehicle, shares: &[(String, f64)]) -> String {
    let share = |name: &str| {
        shares
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |(_, s)| *s)
    };
    let ws: Vec<(String, f64)> = vehicle
        .wheelsets()
        .iter()
        .map(|&w| {
            let n = vehicle.bodies[w].name.clone();
            let s = share(&n);
            (n, s)
        })
        .collect();
    let gear = running_gear(vehicle);
    let mut parts = Vec::new();
    if let Some((n, s)) = ws.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        parts.push(format!("dominated by wheelset {n} ({:.0} %)", 100.0 * s));
    }
    let bogies: Vec<(String, f64)> = gear
        .iter()
        .filter(|g| g.is_bogie)
        .map(|g| {
            let s = share(&g.name) + g.wheelsets.iter().map(|&k| ws[k].1).sum::<f64>();
            (g.name.clone(), s)
        })
        .collect();
    if let Some((n, s)) = bogies.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        parts.push(format!(
            "bogie {n} with its wheelsets {:.0} % (bogies: {})",
            100.0 * s,
            bogies
                .iter()
                .map(|(n, s)| format!("{n} {:.0} %", 100.0 * s))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let carbody: f64 = vehicle
        .bodies
        .iter()
        .filter(|b| b.kind == vehicle_models::schema::BodyKind::Carbody)
        .map(|b| share(&b.name))
        .sum();
    if vehicle
        .bodies
        .iter()
        .any(|b| b.kind == vehicle_models::schema::BodyKind::Carbody)
    {
        parts.push(format!("car body {:.0} %", 100.0 * carbody));
    }
    parts.join(", ")
}

/// The linear analysis: prints its result, writes the root locus, and fails
/// (after writing) when the range does not bracket a crossing.
fn linear(a: &CriticalSpeedArgs) -> Result<Option<LinearCriticalSpeed>> {
    let range = Range::of(a);
    check_speed("from-kmh", range.from_kmh)?;
    check_speed("to-kmh", range.to_kmh)?;
    check_speed("step-kmh", a.step_kmh)?;
    if !(a.amplitude_mm.is_finite() && a.amplitude_mm > 0.0 && a.amplitude_mm <= 10.0) {
        bail!("--amplitude-mm: {} mm is not in (0, 10] mm", a.amplitude_mm);
    }
    let clock = std::time::Instant::now();
    let (mut sc, vehicle) = contact_scenario(a)?;
    super::contact_overrides::report_contact(&sc, &vehicle);
    if sc.contact.creep_law != CreepLaw::Linear {
        eprintln!(
            "note: the linear method uses Kalker's linear creep coefficients, not the {} law",
            sc.contact.creep_law
        );
    }
    let wheel_rail = match a.contact {
        Contact::Rigid => WheelRailLinearisation::RigidContact,
        Contact::Chain => {
            // The same creep assumption as the rigid method: Kalker's linear law.
            sc.contact.creep_law = CreepLaw::Linear;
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
        range.from_kmh.min(range.to_kmh) / 3.6,
        range.from_kmh.max(range.to_kmh) / 3.6,
    );
    let speeds = speed_grid(lo, hi, a.step_kmh / 3.6)?;
    let bar = crate::progress_bar::progress_bar(
        speeds.len() as u64,
        "root locus [{bar:40}] {pos}/{len} speeds ({elapsed} elapsed, {eta} left)",
    );
    let locus = root_locus_with_progress(&model, &speeds, &mut |done, _| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let locus = locus?;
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
        "{} on {} {contact} (conicity {:.4}, contact-angle slope {:.2} rad/m, \
         r0 {:.4} m, b {:.4} m), Kalker linear creep f11 {:.3} MN, f22 {:.3} MN (G {:.1} GPa, nu {:.2}), spin moment neglected",
        sc.contact.wheel_profile,
        sc.contact.rail_profile,
        l.conicity,
        l.contact_angle_slope,
        l.rolling_radius,
        l.contact_half_span,
        l.f11() * 1e-6,
        l.f22() * 1e-6,
        sc.contact.shear_modulus_pa * 1e-9,
        sc.contact.poisson
    );
    if crit.is_err() && range.default && stable_throughout(&locus) {
        let top = locus.last().and_then(|p| least_damped(&p.modes));
        println!(
            "vehicle {}: no linear critical speed up to {:.1} km/h: every mode is damped over the \
             default range {:.1}-{:.1} km/h, so the critical speed lies above it (give a wider range with \
             --from-kmh/--to-kmh, above 720 km/h with --allow-extreme); least-damped mode at {:.1} km/h: {}; {assumptions}; \
             root locus: {}, {}",
            sc.vehicle,
            hi * 3.6,
            lo * 3.6,
            hi * 3.6,
            hi * 3.6,
            top.map_or("none".to_string(), describe),
            csv_path.display(),
            svg_path.display()
        );
        return Ok(None);
    }
    let c = crit.with_context(|| {
        format!(
            "vehicle {}: linear analysis ({assumptions}); root locus written to {} and {}",
            sc.vehicle,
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
    let by = mode_by_running_gear(&vehicle, &c.mode.body_shares);
    println!(
        "vehicle {}: linear critical speed {:.1} km/h ({:.2} m/s), onset frequency {:.3} Hz, dominant DOFs {}; \
         critical mode's kinetic energy {by}; {assumptions}; bracket {:.1}-{:.1} km/h, {} eigenvalue solutions in {:.2} s; root locus: {}, {}",
        sc.vehicle,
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
    Ok(Some(c))
}

/// Every mode at every speed of the locus has a negative real part.
fn stable_throughout(locus: &[sim::stability::LocusPoint]) -> bool {
    locus
        .iter()
        .all(|p| p.modes.iter().all(|m| m.eigenvalue.re < 0.0))
}

/// The mode with the largest real part.
fn least_damped(modes: &[sim::stability::Mode]) -> Option<&sim::stability::Mode> {
    modes
        .iter()
        .max_by(|x, y| x.eigenvalue.re.total_cmp(&y.eigenvalue.re))
}

/// A mode in one phrase: eigenvalue, frequency, damping ratio, dominant DOF.
fn describe(m: &sim::stability::Mode) -> String {
    format!(
        "s = {:.4} {:+.4}i 1/s, f = {:.3} Hz, zeta = {:.4}, dominant {}",
        m.eigenvalue.re,
        m.eigenvalue.im,
        m.frequency_hz,
        m.damping_ratio,
        m.dominant_dof()
    )
}

fn nonlinear(a: &CriticalSpeedArgs) -> Result<Option<f64>> {
    let range = Range::of(a);
    let (sc, vehicle) = contact_scenario(a)?;
    super::contact_overrides::report_contact(&sc, &vehicle);
    let mut s = RampSettings::new(&sc.vehicle, range.from_kmh / 3.6, range.to_kmh / 3.6);
    s.deceleration_mps2 = a.deceleration_mps2;
    s.contact = sc.contact.clone();
    let clock = std::time::Instant::now();
    let bar = crate::progress_bar::progress_bar(
        0,
        "ramp-down [{bar:40}] {percent:>3} % of the ramp ({elapsed} elapsed, at most {eta} left)",
    );
    let ramp = ramp_down_with_progress(&s, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let r = match ramp {
        Ok(r) => r,
        // The start speed is checked before the run, so a "from" error of the
        // ramp is the disturbance decaying at the start speed.
        Err(sim::SimError::Invalid { field, message, .. }) if range.default && field == "from" => {
            println!(
                "vehicle {}: no nonlinear critical speed up to {:.1} km/h, the start of the default ramp: {message}; \
                 {:.1} s of wall time",
                sc.vehicle,
                range.from_kmh,
                clock.elapsed().as_secs_f64()
            );
            return Ok(None);
        }
        Err(e) => return Err(e.into()),
    };
    let show = |x: &sim::stability::ramp_down::Settling| {
        let v = x
            .speed_mps
            .map_or("never above the threshold".to_string(), |v| {
                format!("{:.1} km/h", v * 3.6)
            });
        format!("{} {v} (max {:.2} mm)", x.name, x.max_lateral_m * 1e3)
    };
    let per_ws: Vec<String> = r.wheelsets.iter().map(show).collect();
    let per_bogie: Vec<String> = r
        .bogies
        .iter()
        .map(|b| format!("{} [{}]", show(b), b.wheelsets.join(", ")))
        .collect();
    println!(
        "vehicle {}: nonlinear critical speed {:.1} km/h ({:.2} m/s), where the last wheelset stops hunting; \
         ramp {:.0} -> {:.0} km/h at {} m/s², \
         hunting envelope of every wheelset below {:.2} mm over {:.0} m \
         (largest amplitude on the ramp {:.2} mm); {:.1} s simulated in {:.1} s\n  \
         wheelsets settle at: {}\n  bogies settle at: {}",
        sc.vehicle,
        r.speed_mps * 3.6,
        r.speed_mps,
        range.from_kmh,
        range.to_kmh,
        s.deceleration_mps2,
        s.threshold_m * 1e3,
        s.window_m,
        r.max_lateral_m * 1e3,
        r.trace.last().map_or(0.0, |x| x.t),
        clock.elapsed().as_secs_f64(),
        per_ws.join(", "),
        per_bogie.join(", ")
    );
    Ok(Some(r.speed_mps))
}

/// Runs the command.
pub fn run(a: CriticalSpeedArgs) -> Result<()> {
    check_limits(&a)?;
    match a.method {
        Method::Linear => linear(&a).map(|_| ()),
        Method::Nonlinear => nonlinear(&a).map(|_| ()),
        Method::Both => {
            let name = contact_scenario(&a)?.0.vehicle;
            let lin = linear(&a);
            let non = nonlinear(&a);
            let range = Range::of(&a);
            let top = range.from_kmh.max(range.to_kmh);
            let show = |r: &Result<Option<f64>>| match r {
                Ok(Some(v)) => format!("{:.1} km/h", v * 3.6),
                Ok(None) => format!("above {top:.1} km/h"),
                Err(e) => format!("none ({})", e.root_cause()),
            };
            let lin_v = lin
                .as_ref()
                .map(|c| c.as_ref().map(|c| c.speed_mps))
                .map_err(|e| anyhow::anyhow!("{e:#}"));
            let non_v = non
                .as_ref()
                .map(|v| *v)
                .map_err(|e| anyhow::anyhow!("{e:#}"));
            println!(
                "vehicle {}: linear {} | nonlinear {}",
                name,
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
