//! `railtwin closed-loop`: simulate → sensor noise → identify → score, with
//! the run folder of the project's contract written to `--out`
//! (default `out/closed-loop/`) and the HTML report last
//! (see [`twin::closed_loop`] and [`twin::cases`]); `--case ladder` runs the
//! realism ladder ([`twin::ladder`], default folder `out/ladder/`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use sim::scenario::Scenario;
use vehicle_models::DofSet;

use clap::builder::PossibleValuesParser;
use twin::cases::Case;
use twin::closed_loop::{ClosedLoopSettings, format_table, run_and_write};
use twin::identify::{IdentifySettings, MethodName, SensorList};

/// Options of `railtwin closed-loop`.
#[derive(Debug, Args)]
pub struct ClosedLoopArgs {
    /// Scenario: `realistic` or `default` (embedded) or a TOML file [default: `realistic` for the default case, `default` (the ideal truth) for the ideal, lab and highspeed cases and as the ladder's base].
    #[arg(long)]
    pub scenario: Option<String>,
    /// Sensor noise: standard deviation in % of each channel's RMS about its mean.
    #[arg(long, default_value_t = 5.0)]
    pub noise_pct: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// DOF set of the twin (default, ideal and ladder cases) [default: paper33; ideal: paper27].
    #[arg(long, value_parser = super::dofs_parser())]
    pub dofs: Option<DofSet>,
    /// Measured sensors: groups (axlebox, bogie, bogie_end, carbody) or sensor names, optionally `.z`/`.y`/`.x` (default case) [default: axlebox,bogie,carbody].
    #[arg(long)]
    pub sensors: Option<SensorList>,
    /// Identification method: dp, dp-steady or akf (default case) [default: dp].
    #[arg(long, value_parser = super::method_parser())]
    pub method: Option<MethodName>,
    /// Case: default (realistic truth), ideal (rung T0), lab (vertical16 virtual sensing), highspeed (paper27, axle boxes only) or ladder (every rung of the realism ladder × methods × seeds).
    #[arg(long, default_value = "default", value_parser = PossibleValuesParser::new(CASES))]
    pub case: String,
    /// Ladder: identification methods, comma-separated (dp, dp-steady, fixed-lag, akf) [default: dp].
    #[arg(long, value_delimiter = ',', value_parser = super::method_parser())]
    pub methods: Option<Vec<MethodName>>,
    /// Ladder: number of seeds (1..=N; each seeds the track, roughness, noise, sensor chain and mismatch).
    #[arg(long, default_value_t = 1)]
    pub seeds: u64,
    /// Ladder: rungs to run, comma-separated (T0, T1, T2, T2b, T3, T4, T5, T6) [default: all].
    #[arg(long, value_delimiter = ',')]
    pub rungs: Option<Vec<String>>,
    /// Output folder [default: out/closed-loop, or out/ladder for the ladder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the results of another run held in `--out` (without it, such a
    /// folder is refused).
    #[arg(long)]
    pub force: bool,
    /// Print summary.json on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Allow a speed above 200 m/s (`sim::limits::MAX_SPEED_MPS`).
    #[arg(long)]
    pub allow_extreme: bool,
    /// Accept a measured track shorter than the run (held at its end values, with a warning in the manifest).
    #[arg(long)]
    pub allow_short_track: bool,
    /// Refuse a run whose estimated memory exceeds this, GB [default: half of the machine's memory].
    #[arg(long)]
    pub max_memory_gb: Option<f64>,
    /// Overrides of the scenario's `[contact]`.
    #[command(flatten)]
    pub contact: super::contact_overrides::ContactOverrideArgs,
}

/// `--case` values: the closed-loop cases of [`twin::cases`] and `ladder`.
const CASES: [&str; 5] = ["default", "ideal", "lab", "highspeed", "ladder"];

/// Runs the command.
pub fn run(a: ClosedLoopArgs) -> Result<()> {
    if a.case == "ladder" {
        return super::ladder::run(a);
    }
    if a.methods.is_some() || a.rungs.is_some() || a.seeds != 1 {
        bail!("--methods, --rungs and --seeds belong to --case ladder");
    }
    if !(a.noise_pct.is_finite() && a.noise_pct >= 0.0) {
        bail!(
            "--noise-pct {}: expected a finite percentage >= 0",
            a.noise_pct
        );
    }
    let default_dofs = if a.case == "ideal" {
        DofSet::Paper27
    } else {
        DofSet::Paper33
    };
    let defaults = IdentifySettings::default_for(default_dofs);
    let method = a.method.unwrap_or(defaults.method);
    if matches!(method, MethodName::FixedLag | MethodName::Gdf) {
        bail!(
            "--method {}: the closed loop runs dp, dp-steady or akf; use `railtwin identify` for {}",
            method.name(),
            method.name()
        );
    }
    if !matches!(a.case.as_str(), "default" | "ideal")
        && (a.dofs.is_some() || a.sensors.is_some() || a.method.is_some())
    {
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
    let scenario_name = a.scenario.clone().unwrap_or_else(|| {
        if a.case == "default" {
            "realistic".into()
        } else {
            "default".into()
        }
    });
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/closed-loop"));
    super::check_out_folder("--out", &out)?;
    let mut scenario = Scenario::load_allowing(&scenario_name, a.allow_extreme)?;
    scenario.track.allow_short |= a.allow_short_track;
    check_memory(&case, &scenario, a.max_memory_gb)?;
    if a.contact.overrides().any() {
        a.contact.apply(&mut scenario)?;
        scenario.validate(&format!("{scenario_name} with the command-line overrides"))?;
    }
    let vehicle = vehicle_models::builtin::load(&scenario.vehicle)?;
    let (run_sha256, _) = twin::provenance::run_identity(&scenario)?;
    twin::provenance::claim_out_folder(&out, &run_sha256, a.force, "--out")?;
    super::contact_overrides::report_contact(&scenario, &vehicle);
    let s = ClosedLoopSettings {
        case,
        scenario_name,
        scenario,
        noise_pct: a.noise_pct,
        seed: a.seed,
    };
    let o = super::solver_progress::with_solver_bar(|| run_and_write(&s, &out))?;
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
        println!("run folder: {}", out.display());
    }
    for w in &o.identification.warnings {
        eprintln!("warning: {w}");
    }
    match crate::report::write_report(&out) {
        Ok(p) => {
            if !a.json {
                println!("report: {}", p.display());
            }
        }
        Err(e) => eprintln!("warning: no report written: {e:#}"),
    }
    Ok(())
}

/// The memory of the in-memory run and of its identification against the
/// budget ([`crate::memory_budget`]), before either starts.
fn check_memory(case: &Case, sc: &Scenario, max_memory_gb: Option<f64>) -> Result<()> {
    let (truth, sensors) = sim::run::table_layout(sc)?;
    // Sensor columns: three axes per sensor plus the time column, kept twice
    // (clean and noisy).
    let columns = truth.len() + 2 * (3 * sensors.len() + 1);
    let sim_bytes = crate::memory_budget::simulation_bytes(sc, columns);
    let vehicle = vehicle_models::builtin::load(&sc.vehicle)?;
    let samples = (sc.duration_s * sc.output_rate_hz).round() as usize + 1;
    let id = twin::identify::estimate_memory(
        &vehicle,
        &case.identify_settings(),
        samples,
        1.0 / sc.output_rate_hz,
    )?;
    crate::memory_budget::check(
        &format!(
            "the closed loop (simulation {:.2} GB, identification {id})",
            sim_bytes / 1e9
        ),
        sim_bytes + id.bytes,
        max_memory_gb,
    )
}
