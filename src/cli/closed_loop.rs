//! `railtwin closed-loop`: simulate → sensor noise → identify → score, with
//! the run folder of the project's contract written to `--out`
//! (default `out/closed-loop/`) and the HTML report last
//! (see [`twin::closed_loop`] and [`twin::cases`]).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use sim::scenario::Scenario;
use vehicle_models::DofSet;

use clap::builder::PossibleValuesParser;
use twin::cases::{CASE_NAMES, Case};
use twin::closed_loop::{ClosedLoopSettings, format_table, run_and_write};
use twin::identify::{IdentifySettings, MethodName, SensorList};

/// Options of `railtwin closed-loop`.
#[derive(Debug, Args)]
pub struct ClosedLoopArgs {
    /// Scenario: `default` (embedded) or a TOML file.
    #[arg(long, default_value = "default")]
    pub scenario: String,
    /// Sensor noise: standard deviation in % of each channel's RMS about its mean.
    #[arg(long, default_value_t = 5.0)]
    pub noise_pct: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// DOF set of the twin (default case) [default: paper27].
    #[arg(long, value_parser = super::dofs_parser())]
    pub dofs: Option<DofSet>,
    /// Measured sensors: groups (axlebox, bogie, bogie_end, carbody) or sensor names, optionally `.z`/`.y`/`.x` (default case) [default: axlebox,bogie,carbody].
    #[arg(long)]
    pub sensors: Option<SensorList>,
    /// Identification method: dp, dp-steady or akf (default case) [default: dp].
    #[arg(long, value_parser = super::method_parser())]
    pub method: Option<MethodName>,
    /// Case: default, lab (vertical16 virtual sensing) or highspeed (paper27, axle boxes only).
    #[arg(long, default_value = "default", value_parser = PossibleValuesParser::new(CASE_NAMES))]
    pub case: String,
    /// Output folder.
    #[arg(long, default_value = "out/closed-loop")]
    pub out: PathBuf,
    /// Print summary.json on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Overrides of the scenario's `[contact]`.
    #[command(flatten)]
    pub contact: super::contact_overrides::ContactOverrideArgs,
}

/// Runs the command.
pub fn run(a: ClosedLoopArgs) -> Result<()> {
    if !(a.noise_pct.is_finite() && a.noise_pct >= 0.0) {
        bail!(
            "--noise-pct {}: expected a finite percentage >= 0",
            a.noise_pct
        );
    }
    let defaults = IdentifySettings::default_for(DofSet::Paper27);
    let method = a.method.unwrap_or(defaults.method);
    if matches!(method, MethodName::FixedLag | MethodName::Gdf) {
        bail!(
            "--method {}: the closed loop runs dp, dp-steady or akf; use `railtwin identify` for {}",
            method.name(),
            method.name()
        );
    }
    if a.case != "default" && (a.dofs.is_some() || a.sensors.is_some() || a.method.is_some()) {
        bail!(
            "--case {} fixes the DOF set, sensors and method; drop --dofs/--sensors/--method",
            a.case
        );
    }
    let case = Case::parse(
        &a.case,
        a.dofs.unwrap_or(defaults.dofs),
        a.sensors.clone().unwrap_or(defaults.sensors),
        method,
    )?;
    let mut scenario = Scenario::load(&a.scenario)?;
    if a.contact.overrides().any() {
        a.contact.apply(&mut scenario)?;
        scenario.validate(&format!("{} with the command-line overrides", a.scenario))?;
    }
    let vehicle = vehicle_models::builtin::load(&scenario.vehicle)?;
    super::contact_overrides::report_contact(&scenario, &vehicle);
    let s = ClosedLoopSettings {
        case,
        scenario_name: a.scenario.clone(),
        scenario,
        noise_pct: a.noise_pct,
        seed: a.seed,
    };
    let o = run_and_write(&s, &a.out)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&o.summary)?);
    } else {
        println!(
            "closed loop ({} case, {} % noise, seed {}): λ = {:.3e}, simulate {:.1} s, identify {:.1} s",
            s.case.name(),
            s.noise_pct,
            s.seed,
            o.identification.lambda,
            o.run.simulate_s,
            o.identification.timings_s.0 + o.identification.timings_s.1
        );
        print!("{}", format_table(&o.scores));
        println!("run folder: {}", a.out.display());
    }
    for w in &o.identification.warnings {
        eprintln!("warning: {w}");
    }
    match crate::report::write_report(&a.out) {
        Ok(p) => {
            if !a.json {
                println!("report: {}", p.display());
            }
        }
        Err(e) => eprintln!("warning: no report written: {e:#}"),
    }
    Ok(())
}
