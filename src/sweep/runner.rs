//! Running a sweep: every run of a shard on N threads, each into
//! `DIR/runs/<id>/` (the simulator's tables in Parquet, or the closed-loop
//! run folder), then that run's record `run.json`, written last and
//! atomically. A run is finished when its `run.json` exists: it says
//! `complete` or `failed` (divergence, flange climb, wheel lift-off, a bad
//! parameter, or another error, with the message). A sweep started again
//! skips finished runs, so a killed sweep resumes where it stopped; a failure
//! never stops the other runs.
//!
//! Shard `I/N` (0 ≤ I < N) is the runs whose index i has i mod N = I: N
//! disjoint subsets covering the sweep, interleaved so that the shards of a
//! crossed sweep get similar mixes of runs.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use sim::run::StopReason;

use super::file::{Run, SweepFile};
use super::statistics::TruthStatistics;
use crate::streamed_run::{TableFormat, simulate_into};
use twin::output::write_atomically;

/// The record of one finished run (`run.json`).
pub const RUN_RECORD: &str = "run.json";
/// The list of the sweep's runs (`plan.json` in the sweep folder).
pub const PLAN: &str = "plan.json";

/// A shard `I/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which (0-based).
    pub index: usize,
    /// Of how many.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || anyhow::anyhow!("--shard {s:?}: expected I/N with integers 0 <= I < N");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether run `index` belongs to the shard.
    pub fn has(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// The folder of run `id` in the sweep folder `out`.
pub fn run_dir(out: &Path, id: &str) -> PathBuf {
    out.join("runs").join(id)
}

/// The run's record if it is finished.
pub fn finished(out: &Path, id: &str) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(run_dir(out, id).join(RUN_RECORD)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    match v.get("status").and_then(|s| s.as_str()) {
        Some("complete") | Some("failed") => Some(v),
        _ => None,
    }
}

fn axes_json(run: &Run) -> serde_json::Value {
    serde_json::Value::Object(run.axes.iter().cloned().collect())
}

/// Writes `plan.json`: the sweep file's path and every run (index, id, seed, axes).
pub fn write_plan(file: &SweepFile, runs: &[Run], out: &Path) -> Result<()> {
    let list: Vec<serde_json::Value> = runs
        .iter()
        .map(|r| serde_json::json!({"index": r.index, "id": r.id, "seed": r.seed.to_string(), "axes": axes_json(r)}))
        .collect();
    let axes: Vec<&String> = file.axes.iter().map(|(k, _)| k).collect();
    let doc = serde_json::json!({
        "sweep_file": file.path.display().to_string(),
        "sweep_seed": file.seed,
        "closed_loop": file.closed_loop,
        "axes": axes,
        "runs": list,
    });
    write_atomically(&out.join(PLAN), |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)?;
        Ok(())
    })
}

/// What a sweep did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepTally {
    /// Runs in the shard.
    pub runs: usize,
    /// Finished before (skipped).
    pub skipped: usize,
    /// Complete now.
    pub complete: usize,
    /// Failed now.
    pub failed: usize,
}

fn failure_of(stop: &StopReason) -> &'static str {
    match stop {
        StopReason::Divergence { .. } => "divergence",
        StopReason::FlangeClimb { .. } => "flange_climb",
        StopReason::LiftOff { .. } => "lift_off",
        StopReason::Implausible { .. } => "implausible",
    }
}

/// Runs one run into its folder and writes its record; returns the record.
pub fn run_one(file: &SweepFile, run: &Run, out: &Path) -> Result<serde_json::Value> {
    let dir = run_dir(out, &run.id);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let t0 = Instant::now();
    let mut record = serde_json::json!({
        "id": run.id,
        "index": run.index,
        "seed": run.seed.to_string(),
        "axes": axes_json(run),
        "closed_loop": file.closed_loop,
    });
    let (status, failure, stats, gamma) = match &run.scenario {
        Err(e) => ("failed", Some(("bad_parameter", e.clone())), None, None),
        Ok(sc) if file.closed_loop => match closed_loop(file, run, sc, &dir) {
            Ok((s, g)) => ("complete", None, Some(s), Some(g)),
            Err(e) => ("failed", Some(("error", format!("{e:#}"))), None, None),
        },
        Ok(sc) => {
            let (truth_columns, _) = sim::run::table_layout(sc)?;
            let names: Vec<String> = truth_columns.into_iter().map(|c| c.name).collect();
            let mut st = TruthStatistics::new(&names);
            let extra = [(
                "sweep_run",
                serde_json::json!({"id": run.id, "seed": run.seed.to_string()}),
            )];
            match simulate_into(
                &dir,
                sc,
                TableFormat::Parquet,
                &mut |row| st.push(row),
                &mut |_, _| {},
                &extra,
            ) {
                Ok(r) => match &r.stop {
                    None => ("complete", None, Some(st.to_json()), None),
                    Some(s) => (
                        "failed",
                        Some((failure_of(s), s.to_string())),
                        Some(st.to_json()),
                        None,
                    ),
                },
                Err(e) => ("failed", Some(("error", format!("{e:#}"))), None, None),
            }
        }
    };
    record["status"] = status.into();
    record["failure"] = match failure {
        Some((kind, message)) => serde_json::json!({"kind": kind, "message": message}),
        None => serde_json::Value::Null,
    };
    record["wall_s"] = t0.elapsed().as_secs_f64().into();
    record["statistics"] = stats.map_or(serde_json::Value::Null, serde_json::Value::Object);
    record["gamma"] = gamma.map_or(serde_json::Value::Null, serde_json::Value::Object);
    write_atomically(&dir.join(RUN_RECORD), |w| {
        serde_json::to_writer_pretty(&mut *w, &record)?;
        writeln!(w)?;
        Ok(())
    })?;
    Ok(record)
}

type Map = serde_json::Map<String, serde_json::Value>;

/// The default closed loop on the run's scenario, noise and seed: the truth
/// statistics and γ per scored channel.
fn closed_loop(
    _file: &SweepFile,
    run: &Run,
    sc: &sim::scenario::Scenario,
    dir: &Path,
) -> Result<(Map, Map)> {
    use twin::cases::Case;
    use twin::closed_loop::{ClosedLoopSettings, run_and_write};
    use twin::identify::MethodName;
    let settings = ClosedLoopSettings {
        case: Case::parse(
            "default",
            vehicle_models::DofSet::parse("paper27")?,
            "axlebox,bogie,carbody".parse()?,
            MethodName::Dp,
        )?,
        scenario_name: "sweep".into(),
        scenario: sc.clone(),
        noise_pct: run.noise_pct,
        seed: run.seed,
    };
    let o = run_and_write(&settings, dir)?;
    let truth = &o.run.truth;
    let mut names = vec!["t_s".to_string()];
    names.extend(truth.names.iter().cloned());
    let mut st = TruthStatistics::new(&names);
    let opt = |x: f64| if x.is_nan() { None } else { Some(x) };
    let mut row = Vec::with_capacity(names.len());
    for k in 0..truth.t.len() {
        row.clear();
        row.push(Some(truth.t[k]));
        row.extend(truth.columns.iter().map(|c| opt(c[k])));
        st.push(&row);
    }
    let gamma: Map = o
        .scores
        .channels
        .iter()
        .map(|c| (c.name.clone(), serde_json::json!(c.gamma)))
        .collect();
    Ok((st.to_json(), gamma))
}

/// Runs the runs of `shard` (all without one) not yet finished in `out` on
/// `jobs` threads (all cores without), with one progress bar.
pub fn run_sweep(
    file: &SweepFile,
    out: &Path,
    jobs: Option<usize>,
    shard: Option<Shard>,
) -> Result<SweepTally> {
    let runs = file.runs()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_plan(file, &runs, out)?;
    let mine: Vec<&Run> = runs
        .iter()
        .filter(|r| shard.is_none_or(|s| s.has(r.index)))
        .collect();
    let todo: Vec<&Run> = mine
        .iter()
        .copied()
        .filter(|r| finished(out, &r.id).is_none())
        .collect();
    let mut tally = SweepTally {
        runs: mine.len(),
        skipped: mine.len() - todo.len(),
        ..SweepTally::default()
    };
    let jobs = match jobs {
        Some(0) => bail!("--jobs 0: at least one job is needed"),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("cannot start the worker threads")?;
    let bar = crate::progress_bar::progress_bar(
        todo.len() as u64,
        "sweep [{bar:40}] {pos}/{len} runs, {msg} ({elapsed} elapsed, ETA {eta})",
    );
    bar.set_message("0 failed");
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<bool>> = pool.install(|| {
        todo.par_iter()
            .map(|r| {
                let rec = run_one(file, r, out)?;
                let ok = rec["status"] == "complete";
                if !ok {
                    let f = failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    bar.set_message(format!("{f} failed"));
                }
                bar.inc(1);
                Ok(ok)
            })
            .collect()
    });
    bar.finish_and_clear();
    for r in results {
        if r? {
            tally.complete += 1;
        } else {
            tally.failed += 1;
        }
    }
    Ok(tally)
}
