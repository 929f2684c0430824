//! `railtwin simulate`: runs a scenario of the nonlinear forward simulator and
//! writes `truth.csv`, `sensors.csv` (or `.parquet` with `--format parquet`)
//! while it runs, then `manifest.json` (see `sim::run`, `sim::output`,
//! [`crate::streamed_run`]). A run stopped by divergence, flange climb or wheel
//! lift-off still writes what it has, marked `"status": "partial"` in the
//! manifest, and exits non-zero.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use sim::scenario::Scenario;

use crate::streamed_run::{TableFormat, simulate_into};

/// Arguments of `railtwin simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// `default` (the embedded scenario) or a scenario TOML file.
    #[arg(long, default_value = "default")]
    pub scenario: String,
    /// Output folder (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Override the forward speed, m/s.
    #[arg(long)]
    pub speed_mps: Option<f64>,
    /// Override the simulated time, s.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Override the track seed (synthetic tracks).
    #[arg(long)]
    pub seed: Option<u64>,
    /// File format of the truth and sensor tables.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: TableFormat,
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
    /// Replace the results of another run held in `--out` (without it, such a
    /// folder is refused).
    #[arg(long)]
    pub force: bool,
}

/// Runs the command.
pub fn run(a: SimulateArgs) -> Result<()> {
    crate::cli::check_out_folder("--out", &a.out)?;
    let mut sc = Scenario::load_allowing(&a.scenario, a.allow_extreme)?;
    sc.track.allow_short |= a.allow_short_track;
    if let Some(v) = a.speed_mps {
        sc.speed_mps = v;
    }
    if let Some(t) = a.duration_s {
        sc.duration_s = t;
    }
    if let Some(s) = a.seed {
        if sc.track.kind != "synthetic" {
            bail!(
                "--seed applies to synthetic tracks, but the scenario's track is {:?}",
                sc.track.kind
            );
        }
        sc.track.seed = Some(s);
    }
    a.contact.apply(&mut sc)?;
    sc.validate(&format!("{} with the command-line overrides", a.scenario))?;
    crate::memory_budget::check(
        "the simulation's track",
        crate::memory_budget::simulation_bytes(&sc, 0),
        a.max_memory_gb,
    )?;
    let vehicle = vehicle_models::builtin::load(&sc.vehicle)?;
    let (run_sha256, _) = twin::provenance::run_identity(&sc)?;
    twin::provenance::claim_out_folder(&a.out, &run_sha256, a.force, "--out")?;
    super::contact_overrides::report_contact(&sc, &vehicle);
    let bar = crate::progress_bar::progress_bar(
        0,
        "simulating [{bar:40}] {percent:>3} % ({elapsed} elapsed, {eta} left)",
    );
    let mut progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let (tcols, _) = sim::run::table_layout(&sc)?;
    let mut peaks = Peaks::new(&tcols);
    let clock = std::time::Instant::now();
    let result = simulate_into(
        &a.out,
        &sc,
        a.format,
        &mut |row| peaks.add(row),
        &mut progress,
        &[],
    );
    bar.finish_and_clear();
    let out = result?;
    if let Some(s) = out.stop {
        bail!(
            "the run stopped early ({s}); the output in {} is partial",
            a.out.display()
        );
    }
    println!(
        "simulated {:.3} s of {} at {} m/s in {:.1} s: {} samples at {} Hz in {} ({}); {}",
        peaks.last_t_s,
        sc.vehicle,
        sc.speed_mps,
        clock.elapsed().as_secs_f64(),
        peaks.rows,
        sc.output_rate_hz,
        a.out.display(),
        a.format.extension(),
        peaks.describe()
    );
    Ok(())
}

/// The extremes of the truth table shown in the one-line summary: time, the
/// vertical wheel/rail forces Q and the derailment quotients Y/Q.
struct Peaks {
    t: Option<usize>,
    q: Vec<usize>,
    yq: Vec<usize>,
    rows: usize,
    last_t_s: f64,
    q_min_n: f64,
    q_max_n: f64,
    yq_max: f64,
}

impl Peaks {
    fn new(columns: &[sim::output::Column]) -> Self {
        let of = |prefix: &str| -> Vec<usize> {
            columns
                .iter()
                .enumerate()
                .filter(|(_, c)| c.name.starts_with(prefix))
                .map(|(i, _)| i)
                .collect()
        };
        Self {
            t: columns.iter().position(|c| c.name == "t_s"),
            q: of("Q_w"),
            yq: of("YQ_w"),
            rows: 0,
            last_t_s: 0.0,
            q_min_n: f64::INFINITY,
            q_max_n: f64::NEG_INFINITY,
            yq_max: 0.0,
        }
    }

    fn add(&mut self, row: &[Option<f64>]) {
        let at = |i: usize| row.get(i).copied().flatten();
        self.rows += 1;
        if let Some(t) = self.t.and_then(at) {
            self.last_t_s = t;
        }
        for &i in &self.q {
            if let Some(q) = at(i) {
                self.q_min_n = self.q_min_n.min(q);
                self.q_max_n = self.q_max_n.max(q);
            }
        }
        for &i in &self.yq {
            if let Some(x) = at(i) {
                self.yq_max = self.yq_max.max(x.abs());
            }
        }
    }

    fn describe(&self) -> String {
        if self.q_min_n > self.q_max_n {
            return "no wheel/rail forces recorded (truth off)".to_string();
        }
        format!(
            "Q {:.1} to {:.1} kN, largest |Y/Q| {:.3}",
            self.q_min_n * 1e-3,
            self.q_max_n * 1e-3,
            self.yq_max
        )
    }
}
