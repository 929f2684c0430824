//! `railtwin report --run DIR` against run folders fabricated here by the
//! run-folder contract (truth.csv, identified.csv, lcurve.csv, summary.json,
//! manifest.json): the page parses as HTML, every chart has data, the numbers
//! shown are those of summary.json, the track PSD follows its target, and a
//! folder missing a file is refused with the file named.

mod common;
use common::*;

use std::fmt::Write as _;
use std::path::Path;

const N_WS: usize = 4;
const RATE: f64 = 2000.0;
const ROWS: usize = 2000;
/// identified.csv is trimmed by this many rows at each end (the contract allows it).
const TRIM: usize = 7;

fn true_force(k: usize, s: usize, t: f64) -> (f64, f64) {
    let q = 70e3 + 4e3 * (2.0 * std::f64::consts::PI * (3.0 + k as f64) * t + s as f64).sin();
    let y = 3e3
        * (2.0 * std::f64::consts::PI * 1.3 * t + k as f64).sin()
        * if s == 0 { 1.0 } else { 0.8 };
    (q, y)
}

/// Writes a complete run folder into `dir`.
fn fabricate(dir: &Path, with_gamma_column: bool) -> serde_json::Value {
    let t = |i: usize| i as f64 / RATE;
    // truth.csv
    let mut h = String::from("t_s");
    for k in 1..=N_WS {
        for s in ["L", "R"] {
            let _ = write!(h, ",Q_w{k}{s}_N,Y_w{k}{s}_N,YQ_w{k}{s}");
        }
    }
    for k in 1..=N_WS {
        let _ = write!(h, ",P_ws{k}_N,H_ws{k}_N");
    }
    let mut truth = h + "\n";
    for i in 0..ROWS {
        let _ = write!(truth, "{}", t(i));
        let (mut p, mut hh) = (vec![0.0; N_WS], vec![0.0; N_WS]);
        for k in 0..N_WS {
            for s in 0..2 {
                let (q, y) = true_force(k, s, t(i));
                p[k] += q;
                hh[k] += y;
                let yq = if s == 0 { -y / q } else { y / q };
                let _ = write!(truth, ",{q},{y},{yq}");
            }
        }
        for k in 0..N_WS {
            let _ = write!(truth, ",{},{}", p[k], hh[k]);
        }
        truth.push('\n');
    }
    std::fs::write(dir.join("truth.csv"), truth).unwrap();
    // identified.csv: truth plus a deterministic error, σ columns, trimmed ends
    let mut h = String::from("t_s");
    for k in 1..=N_WS {
        for s in ["L", "R"] {
            let _ = write!(h, ",Q_w{k}{s}_N,Q_w{k}{s}_N_sigma");
        }
        let _ = write!(h, ",P_ws{k}_N,P_ws{k}_N_sigma,H_ws{k}_N,H_ws{k}_N_sigma");
    }
    let mut id = h + "\n";
    for i in TRIM..ROWS - TRIM {
        let tt = t(i);
        let e = 800.0 * (2.0 * std::f64::consts::PI * 17.0 * tt).sin();
        let _ = write!(id, "{tt}");
        for k in 0..N_WS {
            let (mut p, mut hh) = (0.0, 0.0);
            for s in 0..2 {
                let (q, y) = true_force(k, s, tt);
                p += q;
                hh += y;
                let _ = write!(id, ",{},{}", q + e, 900.0);
            }
            let _ = write!(id, ",{},{},{},{}", p + e, 1200.0, hh - 0.5 * e, 400.0);
        }
        id.push('\n');
    }
    std::fs::write(dir.join("identified.csv"), id).unwrap();
    // lcurve.csv: ρ rises and η falls with λ; the corner in the middle
    let mut lc = String::from("lambda,residual_norm,solution_norm,chosen");
    if with_gamma_column {
        lc.push_str(",gamma_mean");
    }
    lc.push('\n');
    for i in 0..21 {
        let l = 10f64.powf(-9.0 + 0.3 * i as f64);
        let x = (i as f64 - 10.0) / 3.0;
        let rho = 1.0 + 10f64.powf(x);
        let eta = 1.0 + 10f64.powf(-x);
        let _ = write!(lc, "{l},{rho},{eta},{}", if i == 10 { 1 } else { 0 });
        if with_gamma_column {
            let _ = write!(lc, ",{}", 0.99 - 0.001 * (i as f64 - 10.0).powi(2));
        }
        lc.push('\n');
    }
    std::fs::write(dir.join("lcurve.csv"), lc).unwrap();
    // summary.json
    let mut channels = Vec::new();
    for k in 1..=N_WS {
        for s in ["L", "R"] {
            channels.push(serde_json::json!({"name": format!("Q_w{k}{s}_N"), "kind": "wheel_vertical",
                "gamma": 0.9512345678 + 0.001 * k as f64, "nrmse": 0.1234567, "peak_true": 74012.345, "peak_identified": 74755.5}));
        }
        channels.push(serde_json::json!({"name": format!("P_ws{k}_N"), "kind": "wheelset_vertical",
            "gamma": 0.98765 - 0.0001 * k as f64, "nrmse": 0.0456, "peak_true": 148000.25, "peak_identified": 148700.0}));
        channels.push(
            serde_json::json!({"name": format!("H_ws{k}_N"), "kind": "wheelset_lateral",
            "gamma": 0.91234, "nrmse": 0.3, "peak_true": 5400.0, "peak_identified": 5100.75}),
        );
    }
    let summary = serde_json::json!({
        "railtwin_version": "0.1.0", "case": "default", "scenario_name": "default",
        "seed": 1, "noise_pct": 5.0, "method": "dp", "dofs": "paper27",
        "sensors": ["axlebox", "bogie", "carbody"],
        "lambda": {"choice": "l-curve", "value": 1.0e-6},
        "filter": "none", "channels": channels,
        "derailment_quotient": {"max_true": 0.0971234, "max_identified": 0.0905},
        "unloading_ratio": {"max_true": 0.1200001, "max_identified": 0.11},
        "timings_s": {"simulate": 1.1, "identify": 2.0}
    });
    std::fs::write(
        dir.join("summary.json"),
        serde_json::to_string_pretty(&summary).unwrap(),
    )
    .unwrap();
    // manifest.json: the default scenario
    let mut sc = sim::scenario::Scenario::default_scenario();
    // the run of the default scenario is 10 s; truth.csv here holds its first second
    sc.duration_s = 10.0;
    let manifest =
        serde_json::json!({"scenario": sc.to_json(), "seed": 1, "railtwin_version": "0.1.0"});
    std::fs::write(
        dir.join("manifest.json"),
        serde_json::to_string_pretty(&manifest).unwrap(),
    )
    .unwrap();
    summary
}

fn run_report(dir: &Path) -> String {
    let o = railtwin(&["report", "--run", dir.to_str().unwrap()]);
    assert!(o.status.success(), "report failed: {}", stderr(&o));
    std::fs::read_to_string(dir.join("report.html")).unwrap()
}

/// The numbers of a `points="x,y x,y …"` attribute.
fn points_of(tag: &tl::HTMLTag) -> Vec<(f64, f64)> {
    let Some(Some(p)) = tag.attributes().get("points") else {
        return Vec::new();
    };
    p.as_utf8_str()
        .split_whitespace()
        .map(|xy| {
            let (x, y) = xy.split_once(',').expect("x,y pair");
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

#[test]
fn report_parses_has_data_in_every_chart_and_shows_the_summary_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let summary = fabricate(dir.path(), true);
    let html = run_report(dir.path());
    let dom = tl::parse(&html, tl::ParserOptions::default()).expect("report.html parses as HTML");
    let parser = dom.parser();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // self-contained: no scripts, no external resources
    assert!(dom.query_selector("script").unwrap().next().is_none());
    assert!(dom.query_selector("link").unwrap().next().is_none());
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http") && !html.contains("url(")
    );

    // every chart: 4 wheelsets × (P, H) histories, 2 detail windows, 2 scatter,
    // L-curve + γ(λ), 4 PSD components, 1 derailment quotient
    let svgs: Vec<_> = dom.query_selector("svg").unwrap().collect();
    assert_eq!(svgs.len(), 2 * N_WS + 2 + 2 + 2 + 4 + 1, "number of charts");
    for (i, h) in svgs.iter().enumerate() {
        let svg = h.get(parser).unwrap().as_tag().unwrap();
        let longest = svg
            .query_selector(parser, "polyline")
            .unwrap()
            .map(|p| points_of(p.get(parser).unwrap().as_tag().unwrap()).len())
            .max()
            .unwrap_or(0);
        let circles = svg.query_selector(parser, "circle").unwrap().count();
        assert!(
            longest >= 20 || circles >= 100,
            "chart {i} has no data: longest polyline {longest} points, {circles} circles"
        );
    }
    // the time-history charts carry a ±σ band
    let polygons = dom.query_selector("polygon").unwrap().count();
    assert!(polygons >= 2 * N_WS, "{polygons} bands");

    // every number of summary.json shown is the summary's own value
    let mut seen = 0;
    for h in dom.query_selector("[data-field]").unwrap() {
        let tag = h.get(parser).unwrap().as_tag().unwrap();
        let field = tag
            .attributes()
            .get("data-field")
            .unwrap()
            .unwrap()
            .as_utf8_str()
            .to_string();
        let shown: f64 = tag
            .attributes()
            .get("data-value")
            .unwrap()
            .unwrap()
            .as_utf8_str()
            .parse()
            .unwrap();
        let pointer = format!("/{}", field.replace('.', "/"));
        let want = summary
            .pointer(&pointer)
            .unwrap_or_else(|| panic!("{field} not in summary"))
            .as_f64()
            .unwrap();
        assert_eq!(shown, want, "{field}");
        // the visible text is that value rounded, not some other number
        let shown_text = tag.inner_text(parser).trim().to_string();
        let text: f64 = shown_text
            .parse()
            .unwrap_or_else(|_| panic!("{field}: {shown_text:?}"));
        // half a unit of the last digit shown
        let (mantissa, exponent) = match shown_text.split_once('e') {
            Some((m, e)) => (m, e.parse::<i32>().unwrap()),
            None => (shown_text.as_str(), 0),
        };
        let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
        let half_unit = 0.5 * 10f64.powi(exponent - decimals) * (1.0 + 1e-9);
        assert!(
            (text - want).abs() <= half_unit,
            "{field}: shown {shown_text} for {want}"
        );
        seen += 1;
    }
    let n_channels = summary["channels"].as_array().unwrap().len();
    // 4 numbers per channel, 4 safety maxima, λ, noise %, seed
    assert_eq!(seen, 4 * n_channels + 4 + 3);
    for c in summary["channels"].as_array().unwrap() {
        assert!(html.contains(&format!("<td>{}</td>", c["name"].as_str().unwrap())));
    }
}

#[test]
fn track_psd_charts_hold_the_welch_estimate_and_the_target() {
    // The agreement of the two curves is tested on the data in the report
    // module's unit tests; here: each PSD chart draws both, over the same
    // frequencies, and the page states the re-synthesized track.
    let dir = tempfile::tempdir().unwrap();
    fabricate(dir.path(), false);
    let html = run_report(dir.path());
    let dom = tl::parse(&html, tl::ParserOptions::default()).unwrap();
    let parser = dom.parser();
    let svgs: Vec<_> = dom.query_selector("svg").unwrap().collect();
    // without gamma_mean: 8 histories, 2 details, 2 scatter, 1 L-curve, then the 4 PSDs
    assert_eq!(svgs.len(), 2 * N_WS + 2 + 2 + 1 + 4 + 1);
    for h in &svgs[2 * N_WS + 5..2 * N_WS + 9] {
        let svg = h.get(parser).unwrap().as_tag().unwrap();
        let lines: Vec<Vec<(f64, f64)>> = svg
            .query_selector(parser, "polyline")
            .unwrap()
            .map(|p| points_of(p.get(parser).unwrap().as_tag().unwrap()))
            .filter(|p| p.len() > 10)
            .collect();
        assert_eq!(lines.len(), 2, "Welch and target");
        let xs = |l: &Vec<(f64, f64)>| l.iter().map(|p| p.0).collect::<Vec<_>>();
        assert_eq!(xs(&lines[0]), xs(&lines[1]));
    }
    assert!(html.contains("china-hsr") && html.contains("seed 1"));
}

#[test]
fn report_is_rebuilt_identically_and_by_the_library_call() {
    let dir = tempfile::tempdir().unwrap();
    fabricate(dir.path(), true);
    let a = run_report(dir.path());
    std::fs::remove_file(dir.path().join("report.html")).unwrap();
    let p = railtwin::report::write_report(dir.path()).unwrap();
    assert_eq!(p, dir.path().join("report.html"));
    assert_eq!(
        a,
        std::fs::read_to_string(p).unwrap(),
        "same inputs, same page"
    );
}

/// The lab case identifies only wheelset sums P: its summary.json has
/// `derailment_quotient` and `unloading_ratio` = null (and a pair may hold a
/// null member). The page is still written and says "not identified" there.
#[test]
fn null_safety_quotients_are_shown_as_not_identified() {
    let dir = tempfile::tempdir().unwrap();
    let mut summary = fabricate(dir.path(), true);
    summary["derailment_quotient"] = serde_json::Value::Null;
    summary["unloading_ratio"] = serde_json::json!({"max_true": 0.1200001, "max_identified": null});
    std::fs::write(
        dir.path().join("summary.json"),
        serde_json::to_string_pretty(&summary).unwrap(),
    )
    .unwrap();
    let html = run_report(dir.path());
    let dom = tl::parse(&html, tl::ParserOptions::default()).expect("report.html parses as HTML");
    let parser = dom.parser();
    let table = dom
        .get_element_by_id("safety-table")
        .expect("safety table")
        .get(parser)
        .unwrap()
        .inner_text(parser)
        .to_string();
    assert_eq!(table.matches("not identified").count(), 3, "{table}");
    // the one number present is the summary's, the null ones carry no data-field
    assert!(html.contains("data-field=\"unloading_ratio.max_true\" data-value=\"0.1200001\""));
    for f in [
        "derailment_quotient.max_true",
        "derailment_quotient.max_identified",
        "unloading_ratio.max_identified",
    ] {
        assert!(!html.contains(&format!("data-field=\"{f}\"")), "{f}");
    }
}

#[test]
fn a_run_folder_missing_a_file_is_refused_naming_it() {
    for f in [
        "summary.json",
        "manifest.json",
        "truth.csv",
        "identified.csv",
        "lcurve.csv",
    ] {
        let dir = tempfile::tempdir().unwrap();
        fabricate(dir.path(), false);
        std::fs::remove_file(dir.path().join(f)).unwrap();
        assert_fails(
            &["report", "--run", dir.path().to_str().unwrap()],
            &dir.path().join("report.html"),
            &[f, "lacks"],
        );
    }
}

#[test]
fn malformed_run_files_are_refused_with_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    fabricate(dir.path(), false);
    let p = dir.path().join("identified.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<&str> = lines[4].split(',').collect();
    f[3] = "abc";
    lines[4] = f.join(",");
    std::fs::write(&p, lines.join("\n")).unwrap();
    let out = dir.path().join("report.html");
    assert_fails(
        &["report", "--run", dir.path().to_str().unwrap()],
        &out,
        &["identified.csv", "line 5", "Q_w1R_N", "abc"],
    );
    // a summary without the γ table
    fabricate(dir.path(), false);
    let s = dir.path().join("summary.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("channels");
    std::fs::write(&s, v.to_string()).unwrap();
    assert_fails(
        &["report", "--run", dir.path().to_str().unwrap()],
        &out,
        &["summary.json", "channels"],
    );
    // an L-curve with no chosen row
    fabricate(dir.path(), false);
    let l = dir.path().join("lcurve.csv");
    let t = std::fs::read_to_string(&l).unwrap().replace(",1\n", ",0\n");
    std::fs::write(&l, t).unwrap();
    assert_fails(
        &["report", "--run", dir.path().to_str().unwrap()],
        &out,
        &["lcurve.csv", "chosen"],
    );
}

/// The simulator leaves `YQ_w<k><s>` empty while a wheel is unloaded: such
/// empty truth fields are read as undefined, not refused, and the page is the
/// one of the same run with the values there (the report forms Y/Q from Y and Q).
#[test]
fn empty_truth_fields_are_read_as_undefined() {
    let dir = tempfile::tempdir().unwrap();
    fabricate(dir.path(), false);
    let full = run_report(dir.path());
    let p = dir.path().join("truth.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let header: Vec<String> = lines[0].split(',').map(String::from).collect();
    let yq = header.iter().position(|c| c == "YQ_w2R").unwrap();
    for line in lines.iter_mut().skip(100).take(50) {
        let mut f: Vec<&str> = line.split(',').collect();
        f[yq] = "";
        *line = f.join(",");
    }
    assert!(lines[120].contains(",,"));
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    assert_eq!(run_report(dir.path()), full);
}

/// An identification of another run (its `run_sha256` differs from the
/// manifest's) is refused before a page is drawn; the same hash passes.
#[test]
fn truth_and_identification_of_different_runs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut summary = fabricate(dir.path(), true);
    let manifest_path = dir.path().join("manifest.json");
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    manifest["run_sha256"] = "a".repeat(64).into();
    std::fs::write(&manifest_path, manifest.to_string()).unwrap();
    summary["run_sha256"] = "b".repeat(64).into();
    std::fs::write(dir.path().join("summary.json"), summary.to_string()).unwrap();
    let o = railtwin(&["report", "--run", dir.path().to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("not of one run") && e.contains("bbbbbbbbbbbb"),
        "{e}"
    );
    assert!(!dir.path().join("report.html").exists());
    summary["run_sha256"] = "a".repeat(64).into();
    std::fs::write(dir.path().join("summary.json"), summary.to_string()).unwrap();
    run_report(dir.path());
}
