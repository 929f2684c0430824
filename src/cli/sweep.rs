//! `railtwin sweep`: plan, run (all cores, a shard, resumable), write and
//! submit the Slurm job array, and collect the catalogue of a sweep file
//! (see [`crate::sweep`]).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};

use crate::sweep::catalogue::Catalogue;
use crate::sweep::estimate::{PILOT_SECONDS, estimate};
use crate::sweep::file::SweepFile;
use crate::sweep::runner::{Shard, run_sweep};
use crate::sweep::slurm::{ArraySettings, script};

/// `railtwin sweep …`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Print the runs and an estimate of time and disk from a short pilot run.
    Plan(PlanArgs),
    /// Run the sweep (or one shard) into a folder, skipping finished runs.
    Run(RunArgs),
    /// Write the sbatch job-array script (one task per shard); submit it with --submit.
    Slurm(SlurmArgs),
    /// Build DIR/catalogue.parquet and DIR/catalogue.csv from a sweep folder.
    Collect(CollectArgs),
}

/// Options of `sweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// Skip the pilot run (no estimate).
    #[arg(long)]
    pub no_pilot: bool,
}

/// Options of `sweep run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// Sweep folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Runs at once (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only shard I of N (0 <= I < N): the runs with index mod N = I.
    #[arg(long)]
    pub shard: Option<String>,
    /// Refuse a sweep whose largest run, times the runs at once, needs more memory than this, GB [default: half of the machine's memory].
    #[arg(long)]
    pub max_memory_gb: Option<f64>,
}

/// Options of `sweep slurm`.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// Sweep folder (shared by the cluster's nodes).
    #[arg(long)]
    pub out: PathBuf,
    /// Number of shards (array tasks); default one per run, at most 1000.
    #[arg(long)]
    pub shards: Option<usize>,
    /// At most K array tasks at once (`%K`).
    #[arg(long)]
    pub array_limit: Option<usize>,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (sbatch --time); default from the pilot estimate.
    #[arg(long)]
    pub time: Option<String>,
    /// Memory per task (sbatch --mem); default from the pilot estimate.
    #[arg(long)]
    pub mem: Option<String>,
    /// Submit the script with sbatch.
    #[arg(long)]
    pub submit: bool,
}

/// Options of `sweep collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Sweep folder.
    pub dir: PathBuf,
}

fn human_bytes(b: f64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut x = b;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < units.len() {
        x /= 1024.0;
        u += 1;
    }
    format!("{x:.1} {}", units[u])
}

/// Runs the command.
pub fn run(c: SweepCommand) -> Result<()> {
    match c {
        SweepCommand::Plan(a) => {
            let f = SweepFile::load(&a.file)?;
            let runs = f.runs()?;
            let keys: Vec<&str> = f.axes.iter().map(|(k, _)| k.as_str()).collect();
            println!("index\tid\tseed\t{}\tstatus", keys.join("\t"));
            for r in &runs {
                let vals: Vec<String> = r.axes.iter().map(|(_, v)| v.to_string()).collect();
                let st = match &r.scenario {
                    Ok(_) => "ok".to_string(),
                    Err(e) => format!("bad parameter: {e}"),
                };
                println!(
                    "{}\t{}\t{}\t{}\t{st}",
                    r.index,
                    r.id,
                    r.seed,
                    vals.join("\t")
                );
            }
            println!("{} runs", runs.len());
            if !a.no_pilot {
                let e = estimate(&runs)?;
                println!(
                    "estimate from a {PILOT_SECONDS} s pilot run: {:.2} wall s per simulated s, {} per simulated s; \
                     all runs: {:.0} s on one core, {} on disk; peak memory of a run {}",
                    e.wall_per_sim_s,
                    human_bytes(e.bytes_per_sim_s),
                    e.total_wall_s,
                    human_bytes(e.total_bytes),
                    human_bytes(e.peak_rss_bytes)
                );
                if f.closed_loop {
                    println!(
                        "(closed loop: the identification comes on top of the simulation time)"
                    );
                }
            }
            Ok(())
        }
        SweepCommand::Run(a) => {
            let f = SweepFile::load(&a.file)?;
            let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
            super::check_out_folder("--out", &a.out)?;
            let runs = f.runs()?;
            let largest = runs
                .iter()
                .filter_map(|r| r.scenario.as_ref().ok())
                .map(|sc| crate::memory_budget::simulation_bytes(sc, 0))
                .fold(0.0, f64::max);
            let jobs = a
                .jobs
                .unwrap_or_else(rayon::current_num_threads)
                .min(runs.len().max(1));
            crate::memory_budget::check(
                &format!(
                    "the sweep ({jobs} runs at once, the largest track {:.2} GB)",
                    largest / 1e9
                ),
                largest * jobs as f64,
                a.max_memory_gb,
            )?;
            let t = run_sweep(&f, &a.out, a.jobs, shard)?;
            println!(
                "{} runs: {} finished before, {} complete, {} failed (folder {})",
                t.runs,
                t.skipped,
                t.complete,
                t.failed,
                a.out.display()
            );
            Ok(())
        }
        SweepCommand::Slurm(a) => {
            let f = SweepFile::load(&a.file)?;
            let runs = f.runs()?;
            let shards = a.shards.unwrap_or(runs.len().min(1000));
            if shards == 0 {
                bail!("--shards 0: at least one shard is needed");
            }
            if a.array_limit == Some(0) {
                bail!("--array-limit 0: at least one task must run at a time");
            }
            let e = estimate(&runs)?;
            std::fs::create_dir_all(a.out.join("logs"))
                .with_context(|| format!("cannot create {}", a.out.display()))?;
            let out = std::path::absolute(&a.out)?;
            let file = std::path::absolute(&a.file)?;
            let program = std::env::current_exe().context("cannot find the railtwin program")?;
            let s = ArraySettings {
                shards,
                array_limit: a.array_limit,
                partition: a.partition,
                time: a.time,
                mem: a.mem,
            };
            let text = script(&program, &file, &out, &s, &e, runs.len());
            let path = out.join("sweep.sbatch");
            twin::output::write_atomically(&path, |w| Ok(w.write_all(text.as_bytes())?))?;
            // the plan exists before any task starts
            crate::sweep::runner::write_plan(&f, &runs, &out)?;
            println!("{}", path.display());
            if a.submit {
                let o = std::process::Command::new("sbatch")
                    .arg("--parsable")
                    .arg(&path)
                    .output()
                    .context("cannot run sbatch (is Slurm installed and on PATH?)")?;
                if !o.status.success() {
                    bail!(
                        "sbatch failed: {}",
                        String::from_utf8_lossy(&o.stderr).trim()
                    );
                }
                let id = String::from_utf8_lossy(&o.stdout).trim().to_string();
                println!("submitted job {id}");
            }
            Ok(())
        }
        SweepCommand::Collect(a) => {
            let c = Catalogue::collect(&a.dir)?;
            c.write_parquet(&a.dir.join("catalogue.parquet"))?;
            c.write_csv(&a.dir.join("catalogue.csv"))?;
            let status = c.text("status").unwrap_or(&[]);
            let count = |s: &str| status.iter().filter(|v| v.as_deref() == Some(s)).count();
            println!(
                "{} runs: {} complete, {} failed, {} missing; {}",
                c.rows,
                count("complete"),
                count("failed"),
                count("missing"),
                a.dir.join("catalogue.parquet").display()
            );
            Ok(())
        }
    }
}
