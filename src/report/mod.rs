//! The self-contained HTML report of a closed-loop run (`DIR/report.html`).
//!
//! Read from the run folder only (see [`data::RUN_FILES`]); one page with
//! inline SVG charts (plotters, [`plots`]), no scripts, no network, no fonts:
//! * the scenario (from manifest.json) and the run settings (summary.json);
//! * the γ table of summary.json (γ is Pearson's correlation, the reference
//!   study's eq. 18, computed by the pipeline; shown here as written there);
//! * per wheelset, the time histories of P (or the per-wheel Q) and H, true
//!   versus identified with the identified ± σ band (`<name>_sigma` columns);
//! * scatter plots of identified versus true forces with the line y = x;
//! * the L-curve (lcurve.csv, ρ against η, log–log) with the chosen corner;
//! * the track irregularity PSD: the scenario's track re-synthesized with
//!   track-data from its spectrum, seed and band, estimated with Welch's method
//!   (track_data::welch) against the target spectrum;
//! * the derailment quotient Y/Q over time with the flange-side sign of
//!   vehicle_models::frames (−Y_L/Q_L, +Y_R/Q_R), the maximum over the wheels.
//!
//! Every number of summary.json that the page shows is written in a
//! `data-value` attribute with Rust's shortest round-trip formatting, next to
//! its rounded display, so a test can check the page against the summary.

pub mod data;
mod gamma_table;
mod history;
pub mod ladder;
mod lcurve;
pub mod plots;
mod quotient;
mod scatter;
mod scenario;
mod track_psd;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use track_data::spectra::{Component, Spectrum};
use track_data::wavenumber::SpatialFrequency;
use vehicle_models::frames::{Side, derailment_quotient};

use data::Run;
use gamma_table::*;
use history::*;
use lcurve::*;
use plots::{Band, Chart, Mark, min_max_decimate, palette, render_svg, series};
use quotient::*;
use scatter::*;
use scenario::*;
use track_psd::*;
pub use track_psd::{PsdCurve, TrackPsd, track_psd_curves};
use twin::output::write_atomically;
use twin::run_folder::Table;

/// Writes `dir/report.html` from the files of a closed-loop run folder and
/// returns its path.
///
/// Errors name the missing or malformed file (and line/column for CSV data).
pub fn write_report(dir: &Path) -> Result<PathBuf> {
    let run = Run::read(dir)?;
    let html = build_html(&run)?;
    let path = dir.join("report.html");
    write_atomically(&path, |w| Ok(w.write_all(html.as_bytes())?))?;
    Ok(path)
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// A number of summary.json as a table cell: exact value in `data-value`,
/// `decimals` digits after the point shown (scientific notation below 1e-3 and from 1e6).
fn num_cell(field: &str, v: f64, decimals: usize) -> String {
    let shown = if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:.decimals$e}")
    } else {
        format!("{v:.decimals$}")
    };
    format!(
        "<td class=\"num\" data-field=\"{}\" data-value=\"{v}\">{shown}</td>",
        escape(field)
    )
}

/// A number cell as [`num_cell`], or "not identified" (no `data-field`) when
/// summary.json has `null` there.
fn opt_num_cell(field: &str, v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(v) => num_cell(field, v, decimals),
        None => "<td class=\"na\">not identified</td>".to_string(),
    }
}

/// Number of wheelsets: the `P_ws<k>_N` columns of truth.csv.
fn wheelset_count(truth: &Table) -> usize {
    (1..)
        .take_while(|k| truth.column(&format!("P_ws{k}_N")).is_some())
        .count()
}

pub(crate) fn figure(svg: &str, caption: &str) -> String {
    format!("<figure>{svg}<figcaption>{caption}</figcaption></figure>\n")
}

pub(crate) const STYLE: &str = "body{font-family:sans-serif;max-width:1180px;margin:1em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:1.6em}\
table{border-collapse:collapse;margin:0.5em 0}th,td{border:1px solid #ccc;padding:2px 8px;text-align:left}\
td.num{text-align:right;font-variant-numeric:tabular-nums}table.kv th{background:#f4f4f4}\
figure{margin:0.4em;display:inline-block;vertical-align:top}figcaption{font-size:0.85em;color:#555;max-width:560px}\
svg{max-width:100%;height:auto}.grid{display:flex;flex-wrap:wrap}pre{font-size:0.8em;background:#f8f8f8;padding:0.5em}";

/// The whole page.
pub fn build_html(run: &Run) -> Result<String> {
    let rows = run.matched_rows()?;
    let n_ws = wheelset_count(&run.truth);
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(
        h,
        "<title>railtwin closed-loop report: {}</title>",
        escape(&run.summary.case)
    );
    let _ = writeln!(h, "<style>{STYLE}</style>\n</head>\n<body>");
    let _ = writeln!(
        h,
        "<h1>railtwin closed loop: case {}, scenario {}</h1>",
        escape(&run.summary.case),
        escape(&run.summary.scenario_name)
    );
    h.push_str("<p>The nonlinear simulator gives the true wheel/rail forces and the sensor signals; white noise is added to the sensors; the forces are identified from the noisy signals with the linear vehicle model and compared with the truth. γ is Pearson's correlation of identified and true record after the mean is removed.</p>\n");
    h.push_str("<h2 id=\"scenario\">Scenario and settings</h2>\n");
    h.push_str(&scenario_section(run));
    h.push_str("<h2 id=\"gamma\">Scores</h2>\n");
    h.push_str(&gamma_table(run));

    h.push_str("<h2 id=\"histories\">Time histories</h2>\n<p>Black: truth; blue: identified (drawn below the truth); shaded: identified ± one standard deviation (where the run wrote σ). Long records are drawn with the minimum and maximum of each of 1500 intervals.</p>\n<div class=\"grid\">");
    let mut vert = Vec::new();
    let mut lat = Vec::new();
    for k in 1..=n_ws {
        let p = format!("P_ws{k}_N");
        let mut names = Vec::new();
        if run.identified.column(&p).is_some() {
            names.push((p, true));
        } else {
            for s in ["L", "R"] {
                names.push((format!("Q_w{k}{s}_N"), true));
            }
        }
        names.push((format!("H_ws{k}_N"), false));
        for (name, is_vert) in names {
            if let Some(m) = matched(run, &rows, &name)? {
                h.push_str(&figure(&history_chart(&name, &m)?, &escape(&name)));
                if is_vert {
                    vert.push((name, m));
                } else {
                    lat.push((name, m));
                }
            }
        }
    }
    h.push_str("</div>\n");
    // a one-second window of the first vertical and lateral channel, where the
    // two curves can be told apart
    let details: Vec<&(String, Matched)> = vert.iter().take(1).chain(lat.iter().take(1)).collect();
    if !details.is_empty() {
        h.push_str(
            "<p>Detail: the one second in the middle of the record.</p>\n<div class=\"grid\">",
        );
        for (name, m) in details {
            let w = window(m, 1.0);
            h.push_str(&figure(
                &history_chart(name, &w)?,
                &format!("{} (detail)", escape(name)),
            ));
        }
        h.push_str("</div>\n");
    }
    if vert.is_empty() && lat.is_empty() {
        anyhow::bail!(
            "{}: none of the force columns P_ws<k>_N, Q_w<k>L_N/Q_w<k>R_N or H_ws<k>_N of truth.csv are identified",
            run.identified.path.display()
        );
    }
    h.push_str("<h2 id=\"scatter\">Identified against true</h2>\n<div class=\"grid\">");
    if !vert.is_empty() {
        h.push_str(&figure(
            &scatter_chart("vertical forces", "(kN)", &vert)?,
            "Vertical forces, every channel; the line is y = x.",
        ));
    }
    if !lat.is_empty() {
        h.push_str(&figure(
            &scatter_chart("lateral forces H", "(kN)", &lat)?,
            "Wheelset lateral forces; the line is y = x.",
        ));
    }
    h.push_str("</div>\n");

    h.push_str("<h2 id=\"lcurve\">Regularization: the L-curve</h2>\n");
    h.push_str(&lcurve_section(run)?);

    h.push_str("<h2 id=\"track\">Track irregularities against the target spectrum</h2>\n");
    h.push_str(&track_psd(run)?);

    h.push_str("<h2 id=\"derailment\">Derailment quotient</h2>\n");
    match quotient_chart(run, &rows, n_ws)? {
        Some((svg, how)) => h.push_str(&figure(
            &svg,
            &format!(
                "Y/Q with the flange-side sign (−Y<sub>L</sub>/Q<sub>L</sub>, +Y<sub>R</sub>/Q<sub>R</sub>, vehicle_models::frames), maximum over the wheels at each time. True: the simulated per-wheel forces; {}.",
                escape(&how)
            ),
        )),
        None => h.push_str("<p>The run folder has no per-wheel forces to form Y/Q from.</p>\n"),
    }
    h.push_str("</body>\n</html>\n");
    Ok(h)
}

/// The summary's `filter` in words: `"none"`, or "kind, up to f Hz (reason)".
fn filter_text(filter: &serde_json::Value) -> String {
    match filter {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Object(m) => {
            let text = |k: &str| m.get(k).and_then(|v| v.as_str()).unwrap_or("");
            match m.get("f_max_hz").and_then(|v| v.as_f64()) {
                Some(f) => format!("{}, up to {f} Hz ({})", text("kind"), text("reason")),
                None => text("kind").to_string(),
            }
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn re_synthesized_track_psd_follows_its_target() {
        // Welch estimates of a random profile scatter about the target; the
        // mean of log10(S_welch/S_target) over the band is near 0 for a
        // correct synthesis (a factor-2 error in variance gives 0.30). The
        // bound 0.1 (26 %) allows the Welch scatter of the default scenario's ≈ 800 m record.
        let mut sc = sim::scenario::Scenario::default_scenario();
        let p = track_psd_curves(&sc).unwrap().unwrap();
        assert_eq!(p.spectrum.name(), "china-hsr");
        for c in &p.curves {
            assert!(c.frequency_per_m.len() >= 10, "{}", c.component);
            let m: f64 = c
                .welch
                .iter()
                .zip(&c.target)
                .map(|(w, t)| (w / t).log10())
                .sum::<f64>()
                / c.welch.len() as f64;
            eprintln!(
                "{}: mean log10 ratio {m:+.3} over {} bins",
                c.component,
                c.welch.len()
            );
            assert!(m.abs() < 0.1, "{}: {m}", c.component);
        }
        sc.track.kind = "perfect".into();
        assert!(track_psd_curves(&sc).unwrap().is_none());
    }

    #[test]
    fn escape_handles_markup() {
        assert_eq!(
            escape("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;"
        );
    }
}
