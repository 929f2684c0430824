//! The subcommands of `railtwin`, one module each. Every command validates its
//! input, says clearly what is wrong and exits non-zero on bad input, and
//! writes its outputs atomically.

use anyhow::Result;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use twin::identify::MethodName;
use vehicle_models::DofSet;

pub mod channels;
pub mod closed_loop;
pub mod contact;
pub mod contact_overrides;
pub mod critical_speed;
pub mod demo;
pub mod identify;
pub mod ladder;
pub mod line;
pub mod model;
pub mod profile;
pub mod report;
pub mod simulate;
pub mod solver_progress;
pub mod sweep;
pub mod track;
pub mod track_receptance;
pub mod vehicle;

/// railtwin: a twin model for railway vehicle dynamics.
///
/// A nonlinear forward simulator produces the "true" wheel/rail forces and the
/// accelerations that sensors on a train would measure; an inverse solver
/// identifies the forces back from the accelerations with a linear model of the
/// same vehicle. All inputs and outputs are in SI units.
#[derive(Debug, Parser)]
#[command(name = "railtwin", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Track irregularities: synthesize profiles from standard spectra, write target PSDs.
    #[command(subcommand)]
    Track(track::TrackCommand),
    /// Line layouts (plan, cant, grade): print the element table, plot curvature and cant.
    #[command(subcommand)]
    Line(line::LineCommand),
    /// Sample wheel and rail profiles (height, slope, curvature) to a CSV file.
    Profile(profile::ProfileArgs),
    /// The linear vehicle model: modal analysis and state-space export.
    #[command(subcommand)]
    Model(model::ModelCommand),
    /// Vehicle parameter sets.
    #[command(subcommand)]
    Vehicle(vehicle::VehicleCommand),
    /// Wheel/rail contact: rigid contact tables, equivalent conicity, creep forces
    #[command(subcommand)]
    Contact(contact::ContactCommand),
    /// Run the nonlinear multibody simulation: true wheel/rail forces and sensor signals.
    Simulate(simulate::SimulateArgs),
    /// Critical speed: nonlinear ramp-down simulation on perfect track after a lateral disturbance (the
    /// speed below which the lateral motion of every wheelset stays under 0.1 mm over 150 m by default,
    /// i.e. where the last wheelset stops hunting, with each wheelset's and each bogie's settling speed,
    /// --method nonlinear), the linearised vehicle's least-damped eigenvalue crossing into the right
    /// half-plane with the wheelset and bogie that dominate the critical mode (--method linear), or
    /// both. Contact: the `[contact]` of --scenario with the override flags.
    CriticalSpeed(critical_speed::CriticalSpeedArgs),
    /// Identify the wheel/rail forces of a run from its (measured or simulated) sensor signals.
    Identify(identify::IdentifyArgs),
    /// Channel maps of measured records (`identify --data`): write a template to edit.
    #[command(subcommand)]
    Channels(channels::ChannelsCommand),
    /// Simulate, add sensor noise, identify the forces and score them (the main job).
    ClosedLoop(closed_loop::ClosedLoopArgs),
    /// Rebuild the self-contained HTML report of an existing closed-loop run.
    Report(report::ReportArgs),
    /// Parameter sweeps: plan, run on all cores or a Slurm cluster, collect the catalogue.
    #[command(subcommand)]
    Sweep(sweep::SweepCommand),
    /// Teaching demos that run in seconds and draw their own plots.
    #[command(subcommand)]
    Demo(demo::DemoCommand),
}

/// The command-line definition: [`Cli`] with negative numbers accepted as
/// option values everywhere (`--speed-mps -1` is the value -1, refused by the
/// command's own check with its message, not an unknown option `-1`).
pub fn command() -> clap::Command {
    fn negative_numbers(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true)
            .mut_subcommands(negative_numbers)
    }
    negative_numbers(<Cli as clap::CommandFactory>::command())
}

/// Parses the process's command line with [`command`]; on a usage error
/// clap prints it and exits (code 2).
pub fn parse() -> Cli {
    use clap::FromArgMatches;
    let matches = command().get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Track(c) => track::run(c),
        Command::Line(c) => line::run(c),
        Command::Profile(a) => profile::run(a),
        Command::Model(c) => model::run(c),
        Command::Vehicle(c) => vehicle::run(c),
        Command::Contact(c) => contact::run(c),
        Command::Simulate(a) => simulate::run(a),
        Command::CriticalSpeed(a) => critical_speed::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Channels(c) => channels::run(c),
        Command::ClosedLoop(a) => closed_loop::run(a),
        Command::Report(a) => report::run(a),
        Command::Sweep(c) => sweep::run(c),
        Command::Demo(c) => demo::run(c),
    }
}

/// `Err` when the output folder `path` of `option` exists and is not a
/// folder (checked before any work, so a long run never ends on it).
pub fn check_out_folder(option: &str, path: &std::path::Path) -> Result<()> {
    if path.exists() && !path.is_dir() {
        anyhow::bail!("{option} {}: exists and is not a folder", path.display());
    }
    Ok(())
}

/// `--dofs`: the DOF sets of `vehicle_models` (listed in the help, any other
/// name refused by clap).
pub fn dofs_parser() -> impl TypedValueParser<Value = DofSet> {
    PossibleValuesParser::new(DofSet::ALL.map(DofSet::name)).try_map(|s| DofSet::parse(&s))
}

/// `--method`: the identification methods of `twin::identify`.
pub fn method_parser() -> impl TypedValueParser<Value = MethodName> {
    PossibleValuesParser::new(MethodName::ALL.map(MethodName::name))
        .try_map(|s| MethodName::parse(&s))
}
