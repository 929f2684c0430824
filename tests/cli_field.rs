//! `railtwin identify --data FILE --channels channels.toml` on a simulator run
//! converted to the form a field data-acquisition system records it in:
//! renamed columns, values in g, every channel AC-coupled with a 0.5 Hz
//! first-order high-pass (the field chain of `sim::accelerometer`, exact
//! continuous response), two vertical channels mounted z-down, Unix-epoch
//! millisecond timestamps with ±1 µs jitter and one 5000 m/s² spike. The
//! forces identified from it must match, per wheelset, those identified from
//! the run's own sensors, both scored in the band the AC coupling keeps; with
//! `--strict` the spike's warning is an error and nothing is written.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{railtwin, simulate_into, stderr};
use sim::accelerometer::{AccelerometerSpec, TriaxialRecord, apply_field_chain};
use twin::band_limit::high_pass_zero_phase;
use twin::run_folder::{read_named_columns, read_table};

const CORNER_HZ: f64 = 0.5;
const G_N: f64 = 9.80665;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("railtwin-cli-field-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Only the AC coupling of the field chain (every other effect off).
fn ac_only() -> AccelerometerSpec {
    AccelerometerSpec {
        high_pass_hz: CORNER_HZ,
        resonance_hz: 0.0,
        resonance_damping: 0.0,
        misalignment_deg: 0.0,
        cross_axis_sensitivity: 0.0,
        scale_error: 0.0,
        bias_std_mps2: 0.0,
        drift_std_mps2: 0.0,
        drift_time_s: 1.0,
        adc_bits: 0,
        range_mps2: BTreeMap::new(),
        dropout_count: 0,
        dropout_s: 0.0,
    }
}

/// Writes `field.csv` and `channels.toml` into `out` from the run's
/// `sensors.csv`; returns the time step of the run.
fn field_form(run: &Path, out: &Path) -> f64 {
    std::fs::create_dir_all(out).unwrap();
    let s = read_table(&run.join("sensors.csv"), false).unwrap();
    let dt = (s.t[s.t.len() - 1] - s.t[0]) / (s.t.len() - 1) as f64;
    // triaxial sensors from the acc_<sensor>_<axis>_mps2 columns
    let mut sensors: Vec<(String, [Option<usize>; 3])> = Vec::new();
    for (i, n) in s.names.iter().enumerate() {
        let Some((sensor, axis)) = n
            .strip_prefix("acc_")
            .and_then(|r| r.strip_suffix("_mps2"))
            .and_then(|r| r.rsplit_once('_'))
        else {
            continue;
        };
        let a = match axis {
            "x" => 0,
            "y" => 1,
            _ => 2,
        };
        match sensors.iter_mut().find(|(s, _)| s == sensor) {
            Some((_, ax)) => ax[a] = Some(i),
            None => {
                let mut ax = [None; 3];
                ax[a] = Some(i);
                sensors.push((sensor.to_string(), ax));
            }
        }
    }
    let n = s.t.len();
    let mut tri: Vec<TriaxialRecord> = sensors
        .iter()
        .map(|(name, ax)| TriaxialRecord {
            name: name.clone(),
            group: "any".into(),
            axes: ax.map(|c| c.map_or(vec![0.0; n], |c| s.columns[c].clone())),
        })
        .collect();
    apply_field_chain(&mut tri, dt, &ac_only(), 1).unwrap();
    // columns CH01…, in g, two vertical channels z-down, one spike
    let z_down = ["acc_ab1L_z_mps2", "acc_bf1_z_mps2"];
    let spiked = "acc_ab2R_z_mps2";
    let mut header = vec!["timestamp_ms".to_string()];
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut toml = String::from(
        "vehicle = \"crh380a\"\n[time]\ncolumn = \"timestamp_ms\"\nunit = \"epoch_ms\"\n",
    );
    for (k, (name, ax)) in sensors.iter().enumerate() {
        for (a, c) in ax.iter().enumerate() {
            if c.is_none() {
                continue;
            }
            let axis = ["x", "y", "z"][a];
            let acc = format!("acc_{name}_{axis}_mps2");
            let col = format!("CH{:02}", cols.len() + 1);
            let sign = if z_down.contains(&acc.as_str()) {
                -1.0
            } else {
                1.0
            };
            let mut v: Vec<f64> = tri[k].axes[a].iter().map(|x| sign * x / G_N).collect();
            if acc == spiked {
                v[n / 2] += 5000.0 / G_N;
            }
            toml.push_str(&format!(
                "[[channel]]\ncolumn = \"{col}\"\nsensor = \"{name}\"\naxis = \"{axis}\"\nunit = \"g\"\ncoupling = \"ac\"\ncorner_hz = {CORNER_HZ}\n{}",
                if sign < 0.0 { "orientation = \"z-down\"\n" } else { "" }
            ));
            header.push(col);
            cols.push(v);
        }
    }
    assert!(cols.len() >= 20, "{} channels", cols.len());
    let epoch_ms = 1.766e12;
    let mut text = header.join(",") + "\n";
    for k in 0..n {
        // ±1 µs jitter, a fixed pattern
        let jitter_ms = 1e-3 * (((k * 7919) % 201) as f64 - 100.0) / 100.0;
        text.push_str(&format!("{:.4}", epoch_ms + s.t[k] * 1e3 + jitter_ms));
        for c in &cols {
            text.push_str(&format!(",{}", c[k]));
        }
        text.push('\n');
    }
    std::fs::write(out.join("field.csv"), text).unwrap();
    std::fs::write(out.join("channels.toml"), toml).unwrap();
    dt
}

/// γ of every P_ws<k>_N of `identified.csv` against truth, both high-passed
/// at the corner (zero-phase, identically).
fn band_gammas(id_dir: &Path, truth: &Path, dt: f64) -> Vec<(String, f64)> {
    let id = read_named_columns(&id_dir.join("identified.csv")).unwrap();
    let tr = read_table(truth, true).unwrap();
    let t = id.column("t_s").unwrap();
    let rows: Vec<usize> = t.iter().map(|&x| (x / dt).round() as usize).collect();
    id.names
        .iter()
        .filter(|n| n.starts_with("P_ws") && !n.ends_with("_sigma"))
        .map(|n| {
            let est = high_pass_zero_phase(id.column(n).unwrap(), dt, CORNER_HZ);
            let full = tr.column(n).unwrap();
            let tru: Vec<f64> = rows.iter().map(|&r| full[r]).collect();
            let tru = high_pass_zero_phase(&tru, dt, CORNER_HZ);
            (n.clone(), inverse::pearson_gamma(&est, &tru).unwrap())
        })
        .collect()
}

#[test]
fn a_field_form_record_identifies_the_wheelset_forces_of_the_original_sensors() {
    let run = dir("run");
    simulate_into(&run, 2.5);
    let field = dir("data");
    let dt = field_form(&run, &field);
    let reference = run.join("id-ref");
    let o = railtwin(&[
        "identify",
        "--run",
        run.to_str().unwrap(),
        "--out",
        reference.to_str().unwrap(),
        "--lambda",
        "1e3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // identify --data/--channels of the field form into `out`, with `extra`
    let from_field = |out: &Path, extra: &[&str]| {
        let (data, channels) = (field.join("field.csv"), field.join("channels.toml"));
        let mut args = vec![
            "identify",
            "--data",
            data.to_str().unwrap(),
            "--channels",
            channels.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--lambda",
            "1e3",
        ];
        args.extend_from_slice(extra);
        railtwin(&args)
    };
    let out = field.join("id");
    let truth_arg = run.join("truth.csv");
    let o = from_field(&out, &["--truth", truth_arg.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    // the spike was found and said so
    assert!(
        err.contains("acc_ab2R_z_mps2 (column") && err.contains("spike: spike of 1 sample"),
        "no spike warning: {err}"
    );
    let truth = run.join("truth.csv");
    let want = band_gammas(&reference, &truth, dt);
    let got = band_gammas(&out, &truth, dt);
    assert_eq!(want.len(), 4);
    for ((n, g0), (_, g1)) in want.iter().zip(&got) {
        eprintln!("{n}: gamma from the run's sensors {g0:.4}, from the field record {g1:.4}");
        assert!((g0 - g1).abs() < 0.01, "{n}: {g0} vs {g1}");
        assert!(*g0 > 0.8, "{n}: reference γ {g0}");
    }
    // the summary states the band and the same scores
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["score_band_hz"]["low"], CORNER_HZ);
    for (n, g1) in &got {
        let s = summary["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == n.as_str())
            .unwrap();
        assert!((s["gamma"].as_f64().unwrap() - g1).abs() < 1e-9, "{n}");
    }
    let jitter = summary["time"]["max_jitter_s"].as_f64().unwrap();
    assert!(jitter > 0.5e-6 && jitter < 2e-6, "jitter {jitter}");
    // --strict turns the spike warning into an error before any result.
    let strict = field.join("id-strict");
    let o = from_field(&strict, &["--strict"]);
    let err = stderr(&o);
    assert!(!o.status.success(), "--strict passed: {err}");
    assert!(
        err.contains("--strict") && err.contains("acc_ab2R_z_mps2"),
        "{err}"
    );
    assert!(!strict.join("identified.csv").exists());
    assert!(!strict.join("summary.json").exists());
}
