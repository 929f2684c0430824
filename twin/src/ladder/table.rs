//! The ladder's outputs: `ladder.csv` (one row per rung, method, seed,
//! channel and band), `ladder.json` (settings, per-run levels, skipped rungs,
//! the T6 draws, timings) and the compact table printed by the command (mean
//! γ per channel group, over the group's channels and the seeds).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use serde_json::json;

use super::{LadderOutcome, LadderRow, LadderSettings, Rung, ScoreBand};
use crate::identify::MethodName;
use crate::output::write_atomically;
use crate::scoring::ChannelKind;

/// The channel groups of the compact table: (kind, heading).
pub const GROUPS: [(ChannelKind, &str); 3] = [
    (ChannelKind::WheelVertical, "Q wheel"),
    (ChannelKind::WheelsetVertical, "P=QL+QR"),
    (ChannelKind::WheelsetLateral, "H=YL+YR"),
];

/// Header of `ladder.csv`.
pub const CSV_HEADER: &str = "rung,method,seed,channel,band,gamma,nrmse,peak_error_pct,time_s";

/// Mean γ of a channel group on a rung × method × band, over its channels
/// and every seed (`None` when the group was not identified).
pub fn group_mean(
    rows: &[&LadderRow],
    rung: Rung,
    method: MethodName,
    band: &str,
    kind: ChannelKind,
) -> Option<f64> {
    let v: Vec<f64> = group_gammas(rows, rung, method, band, kind).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Minimum γ of a channel group on a rung × method × band.
pub fn group_min(
    rows: &[&LadderRow],
    rung: Rung,
    method: MethodName,
    band: &str,
    kind: ChannelKind,
) -> Option<f64> {
    group_gammas(rows, rung, method, band, kind).reduce(f64::min)
}

/// γ of every channel of a group on a rung × method × band.
fn group_gammas<'a>(
    rows: &'a [&LadderRow],
    rung: Rung,
    method: MethodName,
    band: &'a str,
    kind: ChannelKind,
) -> impl Iterator<Item = f64> + 'a {
    rows.iter()
        .filter(move |r| {
            r.rung == rung
                && r.method == method
                && r.band == band
                && ChannelKind::of(&r.channel) == Some(kind)
        })
        .map(|r| r.gamma)
}

/// Writes `ladder.csv` atomically.
pub fn write_csv(path: &Path, o: &LadderOutcome) -> Result<()> {
    write_atomically(path, |w| {
        writeln!(w, "{CSV_HEADER}")?;
        for r in o.rows() {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{}",
                r.rung.name(),
                r.method.name(),
                r.seed,
                r.channel,
                r.band,
                r.gamma,
                r.nrmse,
                r.peak_error_pct,
                r.time_s
            )?;
        }
        Ok(())
    })
}

/// The content of `ladder.json`.
pub fn summary_json(s: &LadderSettings, o: &LadderOutcome) -> serde_json::Value {
    let rows: Vec<&LadderRow> = o.rows().collect();
    let mut groups = BTreeMap::new();
    for run in &o.runs {
        for &m in &s.methods {
            for band in ScoreBand::LADDER {
                let b = band.name();
                let key = format!("{}/{}/{}", run.rung.name(), m.name(), b);
                if groups.contains_key(&key) {
                    continue;
                }
                let mut g = serde_json::Map::new();
                for (kind, _) in GROUPS {
                    g.insert(
                        kind.name().into(),
                        json!({"mean": group_mean(&rows, run.rung, m, &b, kind),
                               "min": group_min(&rows, run.rung, m, &b, kind)}),
                    );
                }
                groups.insert(key, serde_json::Value::Object(g));
            }
        }
    }
    json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "base_scenario": s.base.to_json(),
        "rungs": s.rungs.iter().map(|r| json!({"rung": r.name(), "truth": r.description()})).collect::<Vec<_>>(),
        "methods": s.methods.iter().map(|m| m.name()).collect::<Vec<_>>(),
        "seeds": s.seeds,
        "seed_streams": "ladder seed s seeds every draw: track geometry, rail roughness, white noise (ChaCha20 streams 1 + channel), field chain (streams from 10001), mismatch (stream 0); twin::ladder::rung",
        "noise_pct": s.noise_pct,
        "dofs": s.dofs.name(),
        "sensors": s.identify.sensors.items(),
        "twin": "built from the base scenario's nominal vehicle; knows nothing of the track model, roughness, defects or the truth's drawn parameters; on T5/T6 its accelerometer outputs get the sensors' AC-coupling high-pass (the data-sheet corner), the other sensor errors stay unknown",
        "bands": ScoreBand::LADDER.iter().map(|b| b.name()).collect::<Vec<_>>(),
        "band_filter": "zero-phase ideal low-pass (FFT of the even extension), applied to truth and estimate alike",
        "gamma_definition": "Pearson correlation on the identified record (means removed), truth matched by t_s",
        "peak_error_definition": "100 (peak identified - peak true) / |peak true|, the largest-magnitude samples of the band-limited signals",
        "group_gamma": groups,
        "runs": o.runs.iter().map(|r| json!({
            "rung": r.rung.name(), "seed": r.seed,
            "axlebox_z_rms_mps2": r.axlebox_z_rms_mps2,
            "q_dynamic_sd_n": r.q_dynamic_sd_n,
            "simulate_s": r.simulate_s,
            "failures": r.failures.iter().map(|(m, e)| json!({"method": m, "error": e})).collect::<Vec<_>>(),
            "mismatch": r.mismatch,
        })).collect::<Vec<_>>(),
        "skipped": o.skipped.iter().map(|k| json!({"rung": k.rung.name(), "seed": k.seed, "reason": k.reason, "failed": k.failed})).collect::<Vec<_>>(),
        "wall_s": o.wall_s,
    })
}

/// Writes `ladder.json` atomically.
pub fn write_json(path: &Path, s: &LadderSettings, o: &LadderOutcome) -> Result<()> {
    let v = summary_json(s, o);
    write_atomically(path, |w| {
        serde_json::to_writer_pretty(&mut *w, &v)?;
        writeln!(w)?;
        Ok(())
    })
}

/// The compact table: one line per rung × method, the mean γ of each channel
/// group in 0–20 Hz and full band, and the levels of the truth.
pub fn format_table(s: &LadderSettings, o: &LadderOutcome) -> String {
    use std::fmt::Write as _;
    let rows: Vec<&LadderRow> = o.rows().collect();
    let mut t = String::new();
    let _ = write!(t, "{:<5} {:<10}", "rung", "method");
    for (_, h) in GROUPS {
        let _ = write!(t, " {:>9} {:>9}", format!("{h}"), "");
    }
    let _ = writeln!(t, " {:>10} {:>9}", "ab z RMS", "Q sd");
    let _ = write!(t, "{:<5} {:<10}", "", "");
    for _ in GROUPS {
        let _ = write!(t, " {:>9} {:>9}", "0-20Hz", "full");
    }
    let _ = writeln!(t, " {:>10} {:>9}", "m/s2", "kN");
    let mut rungs: Vec<Rung> = o.runs.iter().map(|r| r.rung).collect();
    rungs.dedup();
    for rung in rungs {
        let runs: Vec<_> = o.runs.iter().filter(|r| r.rung == rung).collect();
        let n = runs.len() as f64;
        let ab = runs.iter().map(|r| r.axlebox_z_rms_mps2).sum::<f64>() / n;
        let q = runs.iter().map(|r| r.q_dynamic_sd_n).sum::<f64>() / n / 1e3;
        for &m in &s.methods {
            let _ = write!(t, "{:<5} {:<10}", rung.name(), m.name());
            for (kind, _) in GROUPS {
                for b in ["0-20Hz", "full"] {
                    match group_mean(&rows, rung, m, b, kind) {
                        Some(g) => {
                            let _ = write!(t, " {g:>9.4}");
                        }
                        None => {
                            let _ = write!(t, " {:>9}", "-");
                        }
                    }
                }
            }
            let _ = writeln!(t, " {ab:>10.3} {q:>9.3}");
        }
    }
    for k in &o.skipped {
        let _ = writeln!(
            t,
            "{} (seed {}) {}: {}",
            k.rung.name(),
            k.seed,
            if k.failed { "FAILED" } else { "skipped" },
            k.reason
        );
    }
    for r in &o.runs {
        for (m, e) in &r.failures {
            let _ = writeln!(t, "{} seed {} {m} failed: {e}", r.rung.name(), r.seed);
        }
    }
    t
}
