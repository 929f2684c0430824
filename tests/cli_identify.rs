//! `railtwin identify` end to end on a short simulated run: the output files
//! and their columns, the exported problem, and every bad-input class as a
//! clear error naming the column or line, with nothing written.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{assert_fails, copy_run, railtwin, simulate_into, stderr};

/// A 1.5 s run of the default scenario, simulated once for all tests.
fn base_run() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("railtwin-cli-identify-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        simulate_into(&d, 1.5);
        d
    })
}

fn scratch(name: &str) -> PathBuf {
    let d = base_run().with_file_name(format!(
        "railtwin-cli-identify-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    copy_run(base_run(), &d);
    d
}

fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect()
}

/// Rewrites one CSV: `edit(line_index, fields)` for every data line.
fn edit_csv(path: &Path, mut edit: impl FnMut(usize, &mut Vec<String>)) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    for (i, l) in text.lines().enumerate() {
        let mut f: Vec<String> = l.split(',').map(String::from).collect();
        edit(i, &mut f);
        out.push_str(&f.join(","));
        out.push('\n');
    }
    std::fs::write(path, out).unwrap();
}

fn identify_args<'a>(run: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["identify", "--run", run, "--out", out, "--lambda", "1e3"];
    a.extend_from_slice(extra);
    a
}

#[test]
fn identify_writes_the_contract_files_and_the_problem() {
    let run = scratch("ok");
    let out = run.join("id");
    let prob = run.join("problem.json");
    let o = railtwin(&identify_args(
        run.to_str().unwrap(),
        out.to_str().unwrap(),
        &["--export-problem", prob.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    // identified.csv: t_s, then truth names each followed by its _sigma
    let h = header(&out.join("identified.csv"));
    let truth = header(&run.join("truth.csv"));
    assert_eq!(h[0], "t_s");
    for pair in h[1..].chunks(2) {
        assert!(
            truth.contains(&pair[0]),
            "{} is not a truth column",
            pair[0]
        );
        assert_eq!(pair[1], format!("{}_sigma", pair[0]));
    }
    for n in ["Q_w1L_N", "Q_w4R_N", "P_ws2_N", "H_ws3_N"] {
        assert!(h.iter().any(|c| c == n), "{n} missing from {h:?}");
    }
    // reconstructed.csv has the sensor names of sensors.csv, each followed
    // by its posterior σ
    let sensors = header(&run.join("sensors.csv"));
    let rec = header(&out.join("reconstructed.csv"));
    for pair in rec[1..].chunks(2) {
        assert!(sensors.contains(&pair[0]), "{rec:?}");
        assert_eq!(pair[1], format!("{}_sigma", pair[0]));
    }
    // the posterior σ of a measured channel's fit never exceeds that
    // channel's noise σ (Cov ŷ = A H⁻¹ Aᵀ ≤ A (AᵀWA)⁻¹ Aᵀ, whose weighted
    // diagonal is at most 1)
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = &summary["identification"]["weights"];
    let measured: Vec<String> = serde_json::from_value(w["measured_channels"].clone()).unwrap();
    let noise: Vec<f64> = serde_json::from_value(w["noise_std"].clone()).unwrap();
    let text = std::fs::read_to_string(out.join("reconstructed.csv")).unwrap();
    let mut checked = 0;
    for (ch, sd) in measured.iter().zip(&noise) {
        let col = rec
            .iter()
            .position(|c| *c == format!("{ch}_sigma"))
            .unwrap();
        for line in text.lines().skip(1) {
            let v: f64 = line.split(',').nth(col).unwrap().parse().unwrap();
            assert!(
                v > 0.0 && v <= sd * (1.0 + 1e-9),
                "{ch}: σ_fit {v} vs noise {sd}"
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
    // lcurve.csv: one chosen row at the given λ
    let lc = std::fs::read_to_string(out.join("lcurve.csv")).unwrap();
    assert_eq!(
        lc.lines().next().unwrap(),
        "lambda,residual_norm,solution_norm,chosen"
    );
    assert_eq!(lc.lines().count(), 2);
    assert!(lc.lines().nth(1).unwrap().starts_with("1e3,"));
    // summary: γ per channel against truth.csv; the clean 1.5 s record gives
    // wheelset sums well above the study's 0.6984
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let p1 = s["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "P_ws1_N")
        .unwrap();
    assert!(p1["gamma"].as_f64().unwrap() > 0.95, "{p1}");
    assert_eq!(s["identification"]["identifiability"]["identifiable"], true);
    // the exported problem: y = measured acceleration − g on a vertical channel
    let pj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&prob).unwrap()).unwrap();
    let names: Vec<String> = serde_json::from_value(pj["output_names"].clone()).unwrap();
    let n = pj["phi"]["nrows"].as_u64().unwrap();
    assert_eq!(pj["phi"]["ncols"].as_u64().unwrap(), n);
    let p = pj["y"]["nrows"].as_u64().unwrap() as usize;
    assert_eq!(p, names.len());
    let row = names.iter().position(|c| c == "acc_ab1L_z_mps2").unwrap();
    let sens = std::fs::read_to_string(run.join("sensors.csv")).unwrap();
    let col = sensors.iter().position(|c| c == "acc_ab1L_z_mps2").unwrap();
    let first: f64 = sens
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .parse()
        .unwrap();
    let y0 = pj["y"]["data"][row].as_f64().unwrap(); // column-major: sample 0, output `row`
    assert!((y0 - (first - 9.81)).abs() < 1e-12, "{y0} vs {first}");
}

#[test]
fn missing_and_extra_sensor_columns_are_named() {
    let run = scratch("cols");
    let out = run.join("id");
    let h = header(&run.join("sensors.csv"));
    let drop = h.iter().position(|c| c == "acc_ab2R_z_mps2").unwrap();
    edit_csv(&run.join("sensors.csv"), |_, f| {
        f.remove(drop);
    });
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["missing sensor column `acc_ab2R_z_mps2`"],
    );
    let run = scratch("extra");
    edit_csv(&run.join("sensors.csv"), |i, f| {
        f.push(if i == 0 {
            "acc_roof_z_mps2".into()
        } else {
            "0".into()
        })
    });
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["extra column `acc_roof_z_mps2`"],
    );
}

#[test]
fn non_finite_samples_and_non_uniform_time_are_located() {
    let run = scratch("nan");
    let out = run.join("id");
    let h = header(&run.join("sensors.csv"));
    let c = h.iter().position(|c| c == "acc_bf1_y_mps2").unwrap();
    edit_csv(&run.join("sensors.csv"), |i, f| {
        if i == 100 {
            f[c] = "NaN".into();
        }
    });
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["line 101", "column `acc_bf1_y_mps2`", "not a finite number"],
    );
    let run = scratch("inf");
    edit_csv(&run.join("sensors.csv"), |i, f| {
        if i == 7 {
            f[c] = "inf".into();
        }
    });
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["line 8", "acc_bf1_y_mps2"],
    );
    let run = scratch("time");
    edit_csv(&run.join("sensors.csv"), |i, f| {
        if i == 50 {
            let t: f64 = f[0].parse().unwrap();
            f[0] = format!("{:e}", t + 2e-4);
        }
    });
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["line 51", "column `t_s`", "non-uniform time"],
    );
}

#[test]
fn a_sample_rate_other_than_the_models_is_refused() {
    let run = scratch("rate");
    let out = run.join("id");
    let m = std::fs::read_to_string(run.join("manifest.json")).unwrap();
    let mut j: serde_json::Value = serde_json::from_str(&m).unwrap();
    j["scenario"]["output_rate_hz"] = serde_json::json!(1000.0);
    std::fs::write(run.join("manifest.json"), j.to_string()).unwrap();
    assert_fails(
        &identify_args(run.to_str().unwrap(), out.to_str().unwrap(), &[]),
        &out,
        &["sample rate 2000", "1000 Hz", "output_rate_hz"],
    );
}

#[test]
fn an_unidentifiable_sensor_set_is_refused_with_the_inputs_named() {
    let run = scratch("unident");
    let out = run.join("id");
    // car-body accelerometers alone: wheelsets of a bogie act on the car body
    // only through their bogie, so the forces cannot be separated
    assert_fails(
        &identify_args(
            run.to_str().unwrap(),
            out.to_str().unwrap(),
            &["--sensors", "carbody"],
        ),
        &out,
        &["cannot identify", "Q_w1L_N"],
    );
    // a bad option value is named too
    assert_fails(
        &identify_args(
            run.to_str().unwrap(),
            out.to_str().unwrap(),
            &["--sensors", "roof"],
        ),
        &out,
        &["--sensors item \"roof\""],
    );
}

/// Dummy displacements are on by default for dp (recorded in summary.json),
/// `--dummy-std none` removes them, `akf` runs without them (it does not
/// implement them) and a σ that is not a finite positive number is refused.
#[test]
fn dummy_displacements_default_option_and_methods_without_them() {
    let run = scratch("dummy");
    let read = |out: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    };
    let r = run.to_str().unwrap();
    let cases: [(&str, &[&str], bool); 4] = [
        ("dp-default", &[], true),
        ("dp-none", &["--dummy-std", "none"], false),
        ("dp-5mm", &["--dummy-std", "0.005"], true),
        ("akf", &["--method", "akf"], false),
    ];
    for (name, extra, with) in cases {
        let out = run.join(name);
        let o = railtwin(&identify_args(r, out.to_str().unwrap(), extra));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let d = &read(&out)["identification"]["dummy_displacements"];
        assert_eq!(!d.is_null(), with, "{name}: {d}");
        if with {
            let std = d["std"].as_array().unwrap();
            let want = if name == "dp-5mm" { 0.005 } else { 0.01 };
            assert!(
                !std.is_empty() && std.iter().all(|v| v.as_f64() == Some(want)),
                "{d}"
            );
            let states: Vec<&str> = d["states"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            assert!(
                states.contains(&"ws1_y_m") && states.contains(&"cb_roll_rad"),
                "{states:?}"
            );
            assert!(
                states
                    .iter()
                    .all(|s| s.ends_with("_m") || s.ends_with("_rad")),
                "{states:?}"
            );
        }
    }
    for bad in ["0", "-0.01", "nan", "ten"] {
        let out = run.join("bad");
        let args = identify_args(r, out.to_str().unwrap(), &["--dummy-std", bad]);
        assert_fails(&args, &out, &["--dummy-std", "finite σ > 0"]);
    }
}

/// gdf has no force prior: λ is not used, so `--lambda auto` runs no
/// L-curve, summary.json says so (value null) and lcurve.csv has its header
/// only; the forces are the same as with a given λ.
#[test]
fn gdf_records_that_lambda_is_not_used() {
    let run = scratch("gdf");
    let r = run.to_str().unwrap();
    let mut forces = Vec::new();
    for (name, lambda) in [("auto", "auto"), ("given", "1e3")] {
        let out = run.join(name);
        let o = railtwin(&[
            "identify",
            "--run",
            r,
            "--out",
            out.to_str().unwrap(),
            "--method",
            "gdf",
            "--lambda",
            lambda,
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(
            s["lambda"]["choice"], "not used (gdf has no force prior)",
            "{s}"
        );
        assert!(s["lambda"]["value"].is_null(), "{}", s["lambda"]);
        assert!(s["identification"]["lambda"]["value"].is_null());
        let lc = std::fs::read_to_string(out.join("lcurve.csv")).unwrap();
        assert_eq!(
            lc.lines().collect::<Vec<_>>(),
            ["lambda,residual_norm,solution_norm,chosen"]
        );
        forces.push(std::fs::read_to_string(out.join("identified.csv")).unwrap());
    }
    assert_eq!(forces[0], forces[1]);
}

/// `--lambda gcv` chooses λ by generalized cross-validation and writes the
/// curve to gcv.csv; `--lambda discrepancy` finds the λ whose residual equals
/// the assumed noise, or says why it cannot (the twin's residual stays above
/// a too small assumed noise at every λ), writing nothing then.
#[test]
fn gcv_and_discrepancy_choose_lambda() {
    let run = scratch("gcv");
    let r = run.to_str().unwrap();
    let read = |out: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    };
    // GCV
    let out = run.join("gcv");
    let o = railtwin(&[
        "identify",
        "--run",
        r,
        "--out",
        out.to_str().unwrap(),
        "--lambda",
        "gcv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read(&out);
    assert_eq!(s["lambda"]["choice"], "gcv");
    let lambda = s["lambda"]["value"].as_f64().unwrap();
    let g = std::fs::read_to_string(out.join("gcv.csv")).unwrap();
    assert_eq!(
        g.lines().next().unwrap(),
        "lambda,gcv,influence_trace,chosen"
    );
    let rows: Vec<Vec<f64>> = g
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 11, "{} rows", rows.len());
    let chosen: Vec<&Vec<f64>> = rows.iter().filter(|r| r[3] == 1.0).collect();
    assert_eq!(chosen.len(), 1);
    assert_eq!(chosen[0][0], lambda);
    // the chosen point is the minimum of the curve
    assert!(rows.iter().all(|r| r[1] >= chosen[0][1]), "{rows:?}");
    // discrepancy: reachable with a generous assumed noise
    let out = run.join("disc");
    let o = railtwin(&[
        "identify",
        "--run",
        r,
        "--out",
        out.to_str().unwrap(),
        "--lambda",
        "discrepancy",
        "--noise-pct",
        "20",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read(&out);
    assert_eq!(s["lambda"]["choice"], "discrepancy");
    let l = s["lambda"]["value"].as_f64().unwrap();
    assert!((1e-3..=1e7).contains(&l), "{l}");
    // ... and not with a tiny one: a clear error, nothing written
    let out = run.join("disc-tiny");
    assert_fails(
        &[
            "identify",
            "--run",
            r,
            "--out",
            out.to_str().unwrap(),
            "--lambda",
            "discrepancy",
            "--noise-pct",
            "0.01",
        ],
        &out,
        &["discrepancy principle", "--noise-pct"],
    );
}

/// The run's manifest embeds the vehicle text it was made with: editing the
/// vehicle file afterwards does not change what `identify --run` computes,
/// `--vehicle` with the edited file says that it differs, and an edited
/// embedded text is refused by its hash.
#[test]
fn identify_uses_the_vehicle_the_run_was_made_with() {
    let dir = scratch("embedded-vehicle");
    std::fs::create_dir_all(&dir).unwrap();
    let vehicle = dir.join("car.toml");
    let text = vehicle_models::builtin::builtin_text("crh380a").unwrap();
    std::fs::write(&vehicle, text).unwrap();
    let scenario = sim::scenario::DEFAULT_SCENARIO
        .replacen(
            "vehicle = \"crh380a\"",
            &format!("vehicle = {:?}", vehicle.display().to_string()),
            1,
        )
        .replacen("duration_s = 10.0", "duration_s = 0.3", 1);
    std::fs::write(dir.join("scenario.toml"), scenario).unwrap();
    let run = dir.join("run");
    let o = railtwin(&[
        "simulate",
        "--scenario",
        dir.join("scenario.toml").to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let identified = |out: &str, extra: &[&str]| {
        let out = dir.join(out);
        let mut args = vec![
            "identify",
            "--run",
            run.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--lambda",
            "1",
        ];
        args.extend_from_slice(extra);
        let o = railtwin(&args);
        (
            o.status.success(),
            stderr(&o),
            std::fs::read(out.join("identified.csv")).ok(),
        )
    };
    let (ok, err, before) = identified("id-before", &[]);
    assert!(ok, "{err}");
    assert!(err.contains("the parameter set embedded in"), "{err}");
    // the car body 10 % heavier in the file
    std::fs::write(
        &vehicle,
        text.replacen("mass = 43862.5", "mass = 48248.75", 1),
    )
    .unwrap();
    let (ok, err, after) = identified("id-after", &[]);
    assert!(ok, "{err}");
    assert_eq!(before, after, "the edited file changed the identification");
    let (ok, err, edited) = identified("id-edited", &["--vehicle", vehicle.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        err.contains("the run was made with another parameter set"),
        "{err}"
    );
    assert_ne!(before, edited);
    // the summary names the run and the vehicle by their hashes
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("id-after").join("summary.json")).unwrap(),
    )
    .unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(summary["run_sha256"], manifest["run_sha256"]);
    assert_eq!(
        summary["vehicle_sha256"],
        manifest["vehicle_parameters"]["sha256"]
    );
    // an edited embedded text is refused
    let mut m = manifest.clone();
    m["vehicle_parameters"]["toml"] = text.replacen("mass = 43862.5", "mass = 1.0", 1).into();
    std::fs::write(run.join("manifest.json"), m.to_string()).unwrap();
    let (ok, err, _) = identified("id-tampered", &[]);
    assert!(!ok);
    assert!(err.contains("was edited"), "{err}");
}
