//! The memory budget of a command (`--max-memory-gb`): the commands that size
//! big work (simulate, identify, closed-loop, sweep run) estimate the memory of
//! their arrays before allocating any and refuse a run beyond the budget, with
//! a message naming the option, its value, the estimate and what it is made of.
//!
//! The default budget is half of the machine's memory (`MemTotal` of
//! `/proc/meminfo`; 8 GB where it cannot be read), so that a mistyped value
//! never takes a shared node down.
//!
//! The simulator's estimate ([`simulation_bytes`]): the synthesized or
//! measured track (four components, each with its samples and the three
//! arrays of its cubic spline: 32 bytes per sample and component) and, for a
//! run kept in memory (closed-loop), its output rows (8 bytes per column and
//! row). The identification's estimate is [`twin::identify::estimate_memory`].

use anyhow::{Result, bail};
use sim::scenario::{Scenario, TRACK_MARGIN_M};

/// Default budget where the machine's memory cannot be read, bytes.
const FALLBACK_BYTES: f64 = 8e9;

/// The machine's memory, bytes (`MemTotal`), if it can be read.
pub fn machine_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The budget in bytes: `--max-memory-gb` if given (checked: finite, > 0),
/// else half of the machine's memory.
pub fn budget_bytes(max_memory_gb: Option<f64>) -> Result<f64> {
    match max_memory_gb {
        Some(g) if g.is_finite() && g > 0.0 => Ok(g * 1e9),
        Some(g) => bail!("--max-memory-gb {g}: expected a finite size > 0 GB"),
        None => Ok(0.5 * machine_bytes().unwrap_or(2.0 * FALLBACK_BYTES)),
    }
}

/// `Err` when `estimate_bytes` exceeds the budget; `what` says what was estimated.
pub fn check(what: &str, estimate_bytes: f64, max_memory_gb: Option<f64>) -> Result<()> {
    let budget = budget_bytes(max_memory_gb)?;
    if estimate_bytes > budget {
        let source = match max_memory_gb {
            Some(g) => format!("--max-memory-gb {g}"),
            None => format!(
                "the default --max-memory-gb {:.1} (half of this machine's memory)",
                budget / 1e9
            ),
        };
        bail!(
            "{what} needs an estimated {:.2} GB, beyond {source}; shorten the run, coarsen the sampling or raise --max-memory-gb",
            estimate_bytes / 1e9
        );
    }
    Ok(())
}

/// Samples of the scenario's track arrays (0 for perfect track). A measured
/// track's samples are known only once its file is read; they are estimated
/// from `dx_m` over the run when it is given, else not counted here (the file's
/// own size is capped by `track_data::input_file`).
pub fn track_samples(sc: &Scenario) -> f64 {
    let run_length = sc.speed_mps * sc.duration_s + TRACK_MARGIN_M;
    match sc.track.kind.as_str() {
        "synthetic" => match sc.synthetic_band() {
            Some(band) => {
                let dx = sc.track.dx_m.unwrap_or(band.lambda_min_m / 8.0);
                run_length.max(band.lambda_max_m) / dx + 1.0
            }
            None => 0.0,
        },
        "measured" => sc.track.dx_m.map_or(0.0, |dx| run_length / dx + 1.0),
        _ => 0.0,
    }
}

/// The simulator's arrays for `sc`, bytes; `in_memory_columns` is the number
/// of truth plus sensor columns when the rows are kept in memory (0 when they
/// are streamed to files).
pub fn simulation_bytes(sc: &Scenario, in_memory_columns: usize) -> f64 {
    let track = track_samples(sc) * 4.0 * 4.0 * 8.0;
    let rows = sc.duration_s * sc.output_rate_hz + 1.0;
    track + rows * in_memory_columns as f64 * 8.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_refuses_beyond_the_limit_and_names_the_option() {
        check("x", 1e9, Some(2.0)).unwrap();
        let e = check("the run", 3e9, Some(2.0)).unwrap_err().to_string();
        assert!(
            e.contains("--max-memory-gb 2") && e.contains("3.00 GB") && e.contains("the run"),
            "{e}"
        );
        for bad in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
            assert!(budget_bytes(Some(bad)).is_err(), "{bad}");
        }
        assert!(budget_bytes(None).unwrap() > 1e8);
    }

    #[test]
    fn the_default_scenario_fits_in_a_few_megabytes() {
        let sc = Scenario::default_scenario();
        // 700 m + 100 m at 0.25 m: 3201 samples.
        assert_eq!(track_samples(&sc), 3201.0);
        let b = simulation_bytes(&sc, 100);
        assert!(b > 1e6 && b < 2e7, "{b}");
    }
}
