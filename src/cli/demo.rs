//! `railtwin demo …`: teaching demos that run in seconds, print what they show
//! and where the numbers come from, and write their SVG charts to `--out`
//! (default `out/demo/`). The computations live in [`crate::demos`].

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};

/// The teaching demos.
#[derive(Debug, Subcommand)]
pub enum DemoCommand {
    /// Free wheelset kinematic oscillation in the simulator against Klingel's wavelength.
    Hunting(DemoArgs),
    /// Δr(y) and EN 15302 equivalent conicity of S1002 on 60E1 at 1:40 and 1:20.
    Conicity(DemoArgs),
    /// Track irregularity spectra side by side, with a synthesized sample's Welch PSD.
    Spectra(DemoArgs),
    /// The L-curve of a small force identification (vertical10), with γ at each λ.
    Lcurve(DemoArgs),
    /// Root locus of the running vehicle (linear stability).
    Stability(StabilityDemoArgs),
    /// A wheel over a rail weld on rigid vs co-moving flexible track: Q and axle-box acceleration, P2 marked.
    P2(DemoArgs),
}

/// Options shared by the demos.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder for the SVG chart(s).
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
}

/// Options of the stability demo.
#[derive(Debug, Args)]
pub struct StabilityDemoArgs {
    #[command(flatten)]
    pub demo: DemoArgs,
    /// Scenario TOML file (or `default`) whose `[contact]` the root loci use
    /// (its vehicle, track and speed are not used).
    #[arg(long, default_value = "default")]
    pub scenario: String,
    /// Overrides of the scenario's `[contact]`.
    #[command(flatten)]
    pub contact: super::contact_overrides::ContactOverrideArgs,
}

/// Runs one demo and prints its explanation.
pub fn run(c: DemoCommand) -> Result<()> {
    let text = match c {
        DemoCommand::Hunting(a) => crate::demos::hunting::run(&a.out)?,
        DemoCommand::Conicity(a) => crate::demos::conicity::run(&a.out)?,
        DemoCommand::Spectra(a) => crate::demos::spectra::run(&a.out)?,
        DemoCommand::Lcurve(a) => crate::demos::lcurve::run(&a.out)?,
        DemoCommand::Stability(a) => {
            let mut sc = sim::scenario::Scenario::load(&a.scenario)?;
            a.contact.apply(&mut sc)?;
            crate::demos::stability::run(&a.demo.out, &sc)?
        }
        DemoCommand::P2(a) => crate::demos::p2::run(&a.out)?,
    };
    print!("{text}");
    Ok(())
}
