//! The realism-ladder page (`DIR/report.html` of `closed-loop --case
//! ladder`): γ against rung per channel group (per-wheel Q, P = Q_L + Q_R,
//! H = Y_L + Y_R), one line per method in the 0–20 Hz band and a thin line in
//! the full band, with the published accuracy anchors drawn as reference
//! lines (docs/track.md §5), then the table of group means and the levels of
//! each rung's truth.
//!
//! Anchors: the reference study against SIMPACK on the measured
//! Beijing–Tianjin line, γ 0.6984 vertical and 0.6235 lateral (per wheelset);
//! Chen, Ge & Wang, J. Southwest Jiaotong Univ. 60(2):403 (2025), a
//! square-root cubature Kalman filter on a vertical vehicle–track model with a
//! flexible track: per side 0.747 / 0.720 and L + R sum 0.999 on the full
//! vehicle.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;
use twin::ladder::table::{GROUPS, group_mean};
use twin::ladder::{LadderOutcome, LadderRow, LadderSettings, Rung};
use twin::output::write_atomically;
use twin::scoring::ChannelKind;

use super::plots::{Chart, Mark, palette, render_svg, series};
use super::{STYLE, escape, figure};

/// (label, γ) anchors of a channel group.
fn anchors(kind: ChannelKind) -> Vec<(&'static str, f64)> {
    match kind {
        ChannelKind::WheelVertical => vec![
            ("study vs SIMPACK, vertical 0.70", 0.6984),
            ("Chen 2025 SRCKF, per side 0.747", 0.747),
        ],
        ChannelKind::WheelsetVertical => vec![
            ("study vs SIMPACK, vertical 0.70", 0.6984),
            ("Chen 2025 SRCKF, L+R 0.999", 0.999),
        ],
        ChannelKind::WheelsetLateral => vec![("study vs SIMPACK, lateral 0.62", 0.6235)],
        _ => Vec::new(),
    }
}

fn chart(
    s: &LadderSettings,
    rows: &[&LadderRow],
    rungs: &[Rung],
    kind: ChannelKind,
    title: &str,
) -> Result<String> {
    let mut c = Chart::new(title, "rung (0 = T0 ... 6 = T6; 2.5 = T2b)", "mean gamma");
    let x: Vec<f64> = rungs.iter().map(|r| r.position()).collect();
    for (i, &m) in s.methods.iter().enumerate() {
        let color = palette::CYCLE[i % palette::CYCLE.len()];
        for (band, mark, tag) in [
            ("0-20Hz", Mark::Line, "0-20 Hz"),
            ("full", Mark::ThinLine, "full band"),
        ] {
            let (xs, ys): (Vec<f64>, Vec<f64>) = rungs
                .iter()
                .zip(&x)
                .filter_map(|(r, &xv)| group_mean(rows, *r, m, band, kind).map(|g| (xv, g)))
                .unzip();
            if !xs.is_empty() {
                c.series.push(series(
                    &format!("{} {tag}", m.name()),
                    xs.clone(),
                    ys.clone(),
                    color,
                    mark,
                ));
                c.series.push(series("", xs, ys, color, Mark::Points(3)));
            }
        }
    }
    let (x0, x1) = (0.0, 6.0);
    for (label, g) in anchors(kind) {
        c.series.push(series(
            label,
            vec![x0, x1],
            vec![g, g],
            palette::TRUTH,
            Mark::ThinLine,
        ));
    }
    render_svg(&c)
}

/// The whole ladder page.
pub fn build_ladder_html(s: &LadderSettings, o: &LadderOutcome) -> Result<String> {
    let rows: Vec<&LadderRow> = o.rows().collect();
    let mut rungs: Vec<Rung> = o.runs.iter().map(|r| r.rung).collect();
    rungs.dedup();
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<title>railtwin realism ladder</title>\n");
    let _ = writeln!(h, "<style>{STYLE}</style>\n</head>\n<body>");
    h.push_str("<h1>railtwin realism ladder</h1>\n");
    let _ = writeln!(
        h,
        "<p>Identification accuracy against ever more realistic truths. Twin <code>{}</code> built from the nominal vehicle, sensors <code>{}</code>, {} % white noise, methods {}, seeds 1..{}. γ is Pearson's correlation of identified and true force after the same zero-phase low-pass on both; each point is the mean over the group's channels and the seeds. Thin black lines: published anchors (docs/track.md §5).</p>",
        s.dofs.name(),
        escape(&s.identify.sensors.to_string()),
        s.noise_pct,
        escape(
            &s.methods
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        s.seeds
    );
    h.push_str("<h2>Rungs</h2>\n<table><tr><th>rung</th><th>truth</th><th>axle-box z RMS (m/s²)</th><th>Q standard deviation (kN)</th><th>simulate (s)</th></tr>\n");
    for r in &rungs {
        let runs: Vec<_> = o.runs.iter().filter(|x| x.rung == *r).collect();
        let n = runs.len() as f64;
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.3}</td><td class=\"num\">{:.1}</td></tr>",
            r.name(),
            escape(r.description()),
            runs.iter().map(|x| x.axlebox_z_rms_mps2).sum::<f64>() / n,
            runs.iter().map(|x| x.q_dynamic_sd_n).sum::<f64>() / n / 1e3,
            runs.iter().map(|x| x.simulate_s).sum::<f64>() / n
        );
    }
    h.push_str("</table>\n");
    for k in &o.skipped {
        let _ = writeln!(
            h,
            "<p>{} (seed {}) skipped: {}</p>",
            k.rung.name(),
            k.seed,
            escape(&k.reason)
        );
    }
    h.push_str("<h2>γ against rung</h2>\n<div class=\"grid\">\n");
    for (kind, head) in GROUPS {
        let svg = chart(s, &rows, &rungs, kind, &format!("{head}: mean gamma"))?;
        h.push_str(&figure(
            &svg,
            &format!("{head}: thick lines 0-20 Hz, thin lines full band, one colour per method."),
        ));
    }
    h.push_str(
        "</div>\n<h2>Group means</h2>\n<table><tr><th>rung</th><th>method</th><th>band</th>",
    );
    for (_, head) in GROUPS {
        let _ = write!(h, "<th>{}</th>", escape(head));
    }
    h.push_str("</tr>\n");
    for r in &rungs {
        for m in &s.methods {
            for band in ["0-20Hz", "0-100Hz", "full"] {
                let _ = write!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{band}</td>",
                    r.name(),
                    m.name()
                );
                for (kind, _) in GROUPS {
                    match group_mean(&rows, *r, *m, band, kind) {
                        Some(g) => {
                            let _ = write!(h, "<td class=\"num\" data-value=\"{g}\">{g:.4}</td>");
                        }
                        None => h.push_str("<td class=\"na\">not identified</td>"),
                    }
                }
                h.push_str("</tr>\n");
            }
        }
    }
    h.push_str("</table>\n");
    let _ = writeln!(
        h,
        "<p>Wall time {:.1} s. Every row of the page is in <code>ladder.csv</code>; settings, levels, skipped rungs and the T6 draws in <code>ladder.json</code>.</p>\n</body>\n</html>",
        o.wall_s
    );
    Ok(h)
}

/// Writes `dir/report.html` for a ladder and returns its path.
pub fn write_ladder_report(dir: &Path, s: &LadderSettings, o: &LadderOutcome) -> Result<PathBuf> {
    let html = build_ladder_html(s, o)?;
    let path = dir.join("report.html");
    write_atomically(&path, |w| Ok(w.write_all(html.as_bytes())?))?;
    Ok(path)
}
