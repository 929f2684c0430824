//! The command-line overrides of a scenario's `[contact]` shared by
//! `simulate`, `closed-loop`, `critical-speed`, `contact table|conicity` and
//! `demo stability` (`sim::scenario::ContactOverrides`; which file decides
//! where the vehicle file and the scenario disagree is documented in
//! `sim::scenario::contact`).

use anyhow::Result;
use clap::{Args, ValueEnum};
use sim::scenario::{ContactOverrides, CreepLaw, Scenario};

/// The creep-force law (the spellings of `[contact] creep_law`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CreepLawArg {
    /// Kalker's linear theory (unsaturated).
    Linear,
    /// Shen–Hedrick–Elkins saturation of the linear law.
    She,
    /// Polach (1999), constant friction.
    Polach,
    /// Kalker's FASTSIM.
    Fastsim,
}

impl From<CreepLawArg> for CreepLaw {
    fn from(a: CreepLawArg) -> CreepLaw {
        match a {
            CreepLawArg::Linear => CreepLaw::Linear,
            CreepLawArg::She => CreepLaw::She,
            CreepLawArg::Polach => CreepLaw::Polach,
            CreepLawArg::Fastsim => CreepLaw::Fastsim,
        }
    }
}

/// Overrides of the scenario's `[contact]` (unset: the scenario's value).
#[derive(Debug, Clone, Default, Args)]
pub struct ContactOverrideArgs {
    /// Override `[contact] shear_modulus_pa`: shear modulus G of wheel and rail, Pa (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub shear_modulus_pa: Option<f64>,
    /// Override `[contact] poisson`: Poisson's ratio ν, in [0, 0.5).
    #[arg(long, allow_negative_numbers = true)]
    pub poisson: Option<f64>,
    /// Override `[contact] friction`: coefficient of friction μ (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub friction: Option<f64>,
    /// Override `[contact] creep_law`.
    #[arg(long, value_enum)]
    pub creep_law: Option<CreepLawArg>,
    /// Override the back-to-back distance of the wheels, mm (default: the vehicle file's).
    #[arg(long = "back-to-back-mm", allow_negative_numbers = true)]
    pub back_to_back_mm: Option<f64>,
    /// Override `[contact] gauge_m`: track gauge in mm, 14 mm below the top of rail.
    #[arg(long = "gauge-mm", allow_negative_numbers = true)]
    pub gauge_mm: Option<f64>,
}

impl ContactOverrideArgs {
    /// The overrides as `sim` takes them.
    pub fn overrides(&self) -> ContactOverrides {
        ContactOverrides {
            shear_modulus_pa: self.shear_modulus_pa,
            poisson: self.poisson,
            friction: self.friction,
            creep_law: self.creep_law.map(CreepLaw::from),
            back_to_back_mm: self.back_to_back_mm,
            gauge_mm: self.gauge_mm,
        }
    }

    /// Applies the overrides to `sc` (errors name the flag).
    pub fn apply(&self, sc: &mut Scenario) -> Result<()> {
        self.overrides().apply(&mut sc.contact)?;
        Ok(())
    }
}

/// Prints on stderr the contact values `sc` runs `vehicle` with, and a
/// warning for every disagreement between the vehicle file and the scenario.
pub fn report_contact(sc: &Scenario, vehicle: &vehicle_models::Vehicle) {
    eprintln!("{}", sc.contact_summary(vehicle));
    let conflicts = sc.contact_conflicts(vehicle);
    if !conflicts.is_empty() {
        // One line, so that a run's own message stays within a few lines.
        eprintln!("warning: {}", conflicts.join("; "));
    }
}
