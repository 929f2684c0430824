//! `railtwin profile`: sample a wheel and a rail profile (height, slope and
//! curvature in the profile frames of `track_data::profile`) to one CSV file.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use track_data::profile::{Inclination, Profile, ProfileKind, ProfileSpec};

use twin::output::write_atomically;

/// Options of `railtwin profile`.
///
/// Both profiles are written in their own profile frame: y lateral (m),
/// positive towards the field side; z vertical (m), positive up. The wheel's
/// origin is the tape circle (its rolling radius is r0 − z); the rail's origin
/// is the crown of the upright rail. Columns: part,y_m,z_m,slope,curvature_per_m
/// (part = wheel or rail; slope = dz/dy; curvature = z''/(1+z'²)^{3/2}).
#[derive(Debug, Args)]
pub struct ProfileArgs {
    /// Wheel profile: `s1002` or a CSV file with header y_mm,z_mm or y_m,z_m.
    #[arg(long, default_value = "s1002")]
    pub wheel: String,
    /// Rail profile: `60e1` (alias `uic60`) or a CSV file with header y_mm,z_mm or y_m,z_m.
    #[arg(long, default_value = "60e1")]
    pub rail: String,
    /// Rail inclination: none, 1:40, 1:20 or 1:N.
    #[arg(long, default_value = "none")]
    pub inclination: String,
    /// Sampling step along y, in mm.
    #[arg(long = "step-mm", default_value_t = 0.5)]
    pub step_mm: f64,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Loads a built-in or file profile of the given kind.
pub fn load_profile(spec: &str, kind: ProfileKind) -> Result<Profile> {
    let spec: ProfileSpec = spec.parse()?;
    Ok(spec.load(kind)?)
}

/// Smallest sampling step, mm (1 µm: 150 000 points over a 150 mm wide
/// profile; a finer step only multiplies the output).
const MIN_STEP_MM: f64 = 1e-3;

pub fn run(a: ProfileArgs) -> Result<()> {
    if !(a.step_mm.is_finite() && a.step_mm >= MIN_STEP_MM) {
        bail!(
            "invalid --step-mm: got {}, expected a step of at least {MIN_STEP_MM} mm",
            sim::limits::show(a.step_mm)
        );
    }
    let inclination: Inclination = a.inclination.parse()?;
    let wheel = load_profile(&a.wheel, ProfileKind::Wheel).context("loading the wheel profile")?;
    let rail = load_profile(&a.rail, ProfileKind::Rail)
        .context("loading the rail profile")?
        .inclined(inclination)
        .context("inclining the rail profile")?;
    let step_m = a.step_mm * 1e-3;
    write_atomically(&a.out, |w| {
        writeln!(w, "part,y_m,z_m,slope,curvature_per_m")?;
        for (part, profile) in [("wheel", &wheel), ("rail", &rail)] {
            for p in profile.sample(step_m) {
                writeln!(
                    w,
                    "{part},{:e},{:e},{:e},{:e}",
                    p.y, p.z, p.slope, p.curvature
                )?;
            }
        }
        Ok(())
    })?;
    eprintln!(
        "wrote wheel '{}' and rail '{}' ({}) to {}",
        wheel.name(),
        rail.name(),
        a.inclination,
        a.out.display()
    );
    Ok(())
}
