//! `railtwin closed-loop --case ladder`: the realism ladder ([`twin::ladder`])
//! on every core, with `ladder.csv`, `ladder.json` and `report.html` (the
//! ladder section, [`crate::report::ladder`]) written to `--out`
//! (default `out/ladder/`) and the compact table printed.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use sim::scenario::Scenario;
use twin::identify::IdentifySettings;
use twin::ladder::{LadderSettings, Rung, run_ladder, table};

use super::closed_loop::ClosedLoopArgs;

/// Runs the ladder of `a` (`--case ladder`).
pub fn run(a: ClosedLoopArgs) -> Result<()> {
    if a.method.is_some() {
        bail!("--case ladder takes --methods (a list), not --method");
    }
    if a.seed != 1 {
        bail!("--case ladder takes --seeds N (seeds 1..=N), not --seed");
    }
    if a.json {
        bail!("--case ladder writes ladder.json; --json is for the single cases");
    }
    let mut s = LadderSettings::default_ladder();
    if let Some(name) = &a.scenario {
        s.base = Scenario::load(name)?;
    }
    if let Some(d) = a.dofs {
        s.dofs = d;
        s.identify = IdentifySettings::default_for(d);
    }
    if let Some(sensors) = &a.sensors {
        s.identify.sensors = sensors.clone();
    }
    if let Some(m) = &a.methods {
        s.methods = m.clone();
        s.methods.dedup();
    }
    if let Some(r) = &a.rungs {
        s.rungs = r
            .iter()
            .map(|n| {
                Rung::parse(n).ok_or_else(|| {
                    anyhow::anyhow!(
                        "--rungs {n:?}: expected one of {}",
                        Rung::ALL.map(Rung::name).join(", ")
                    )
                })
            })
            .collect::<Result<_>>()?;
    }
    s.seeds = a.seeds;
    s.noise_pct = a.noise_pct;
    twin::ladder::validate(&s)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out/ladder"));
    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a folder", out.display());
    }
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create the output folder {}", out.display()))?;
    let jobs = twin::ladder::jobs(&s).len();
    eprintln!(
        "realism ladder: {} rungs x {} seeds = {jobs} simulations, methods {}, twin {}, {} % noise",
        s.rungs.len(),
        s.seeds,
        s.methods
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(","),
        s.dofs.name(),
        s.noise_pct
    );
    let bar = crate::progress_bar::progress_bar(
        jobs as u64,
        "ladder [{bar:40}] {pos}/{len} rung x seed runs ({elapsed} elapsed, ETA {eta})",
    );
    bar.tick();
    let o = run_ladder(&s, &|done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    table::write_csv(&out.join("ladder.csv"), &o)?;
    table::write_json(&out.join("ladder.json"), &s, &o)?;
    print!("{}", table::format_table(&s, &o));
    println!(
        "ladder: {:.1} s on {} threads; folder {}",
        o.wall_s,
        rayon::current_num_threads(),
        out.display()
    );
    match crate::report::ladder::write_ladder_report(&out, &s, &o) {
        Ok(p) => println!("report: {}", p.display()),
        Err(e) => eprintln!("warning: no report written: {e:#}"),
    }
    let failed = o.skipped.iter().filter(|k| k.failed).count();
    if failed > 0 {
        bail!("{failed} rung runs failed (listed above and in ladder.json)");
    }
    Ok(())
}
