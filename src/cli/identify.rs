//! `railtwin identify`: the wheel/rail forces identified from sensor signals
//! with the linear twin ([`twin::identify`]).
//!
//! Two inputs:
//!
//! * `--run DIR`: a simulator run folder, `DIR/sensors.csv` (or
//!   `--sensors-csv`) and `DIR/manifest.json` (vehicle and sample rate); with
//!   `DIR/truth.csv` present, γ and NRMSE per channel go into the summary;
//! * `--data FILE --channels channels.toml`: a measured record (CSV or
//!   Parquet) and its channel map ([`twin::field`]: time base, units,
//!   orientation, AC coupling, spikes and channel health; `--strict` makes a
//!   health finding an error); with `--truth FILE` the scores are in the band
//!   the AC coupling keeps.
//!
//! Writes `identified.csv`, `reconstructed.csv`, `lcurve.csv` and
//! `summary.json` to `--out` (default: the run folder). Bad input (missing or
//! extra sensor columns, NaN/Inf, non-uniform time, a sample rate other than
//! the model's, an unidentifiable sensor set) is an error naming the file,
//! line and column; nothing is written then.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use vehicle_models::{DofSet, SensorGroup};

use twin::band_limit::high_pass_zero_phase;
use twin::field::channel_map::ChannelMap;
use twin::field::read_field_record;
use twin::identify::{
    IdentifySettings, LambdaChoice, MethodName, SensorItem, SensorList, build_twin, identify,
};
use twin::output::write_atomically;
use twin::provenance::VehicleParameters;
use twin::records::{Record, SensorRecord};
use twin::results::{
    channels_json, identification_json, lambda_choice_name, safety_quotients, score_forces,
    score_forces_with, write_identification,
};
use twin::run_folder::{read_manifest, read_table};

/// Options of `railtwin identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Run folder with sensors.csv and manifest.json (a simulator run).
    #[arg(long, required_unless_present = "data", conflicts_with = "data")]
    pub run: Option<PathBuf>,
    /// Measured record: a .csv or .parquet file described by --channels.
    #[arg(long, requires = "channels")]
    pub data: Option<PathBuf>,
    /// Channel map of --data (channels.toml; `railtwin channels template` writes one).
    #[arg(long, requires = "data")]
    pub channels: Option<PathBuf>,
    /// Resample --data to this rate, Hz, with an anti-alias filter (irregular timestamps, or another rate wanted).
    #[arg(long, requires = "data")]
    pub resample_hz: Option<f64>,
    /// True forces of --data on its time base (s from the first sample), to score against.
    #[arg(long, requires = "data")]
    pub truth: Option<PathBuf>,
    /// Vehicle (built-in name or TOML file); default: the manifest's scenario vehicle.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// DOF set of the twin.
    #[arg(long, default_value = "paper27", value_parser = super::dofs_parser())]
    pub dofs: DofSet,
    /// Measured sensors: groups (axlebox, bogie, bogie_end, carbody) or sensor names, each optionally with `.z`, `.y`, `.x` axes
    /// [default: axlebox,bogie,carbody; with --data: every channel of the map the twin has].
    #[arg(long)]
    pub sensors: Option<SensorList>,
    /// Method.
    #[arg(long, default_value = "dp", value_parser = super::method_parser())]
    pub method: MethodName,
    /// Regularization factor: `auto` (L-curve corner), `gcv` (generalized cross-validation, writes gcv.csv), `discrepancy` (residual = assumed noise) or a value.
    #[arg(long, default_value = "auto")]
    pub lambda: LambdaChoice,
    /// Latency of the fixed-lag estimator, s.
    #[arg(long)]
    pub latency_s: Option<f64>,
    /// Assumed sensor noise, % of each channel's RMS (sets the sensor weights λ1).
    #[arg(long, default_value_t = 5.0)]
    pub noise_pct: f64,
    /// Sensor file inside the run folder.
    #[arg(long, default_value = "sensors.csv")]
    pub sensors_csv: String,
    /// With --data: any finding of the channel health checks (saturation, dropout, spike, gravity, RMS) is an error.
    #[arg(long, requires = "data")]
    pub strict: bool,
    /// Output folder (default: the run folder; required with --data).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the discrete problem (Φ, Γ, G, J, weights, y) as JSON.
    #[arg(long)]
    pub export_problem: Option<PathBuf>,
    /// σ of the dummy zero-displacement pseudo-measurements on every
    /// displacement (m) and angle (rad) state of the twin (dp and dp-steady), or `none` [default: 0.01].
    #[arg(long, allow_hyphen_values = true, value_parser = parse_dummy_std)]
    pub dummy_std: Option<DummyStd>,
    /// Refuse an identification whose estimated memory exceeds this, GB [default: half of the machine's memory].
    #[arg(long)]
    pub max_memory_gb: Option<f64>,
}

/// Runs the command.
pub fn run(a: IdentifyArgs) -> Result<()> {
    if !(a.noise_pct.is_finite() && a.noise_pct > 0.0) {
        bail!(
            "--noise-pct {}: expected a finite percentage > 0",
            a.noise_pct
        );
    }
    if a.latency_s.is_some() && a.method != MethodName::FixedLag {
        bail!("--latency-s applies to --method fixed-lag only");
    }
    if let Some(o) = &a.out {
        super::check_out_folder("--out", o)?;
    }
    if let Some(p) = &a.export_problem {
        if p.is_dir() {
            bail!(
                "--export-problem {}: is a folder; expected the path of the JSON file to write",
                p.display()
            );
        }
    }
    match (&a.run, &a.data) {
        (Some(run), None) => identify_run(&a, run),
        (None, Some(data)) => identify_data(&a, data),
        _ => {
            bail!("give either --run DIR (a simulator run) or --data FILE --channels channels.toml")
        }
    }
}

/// The settings common to both inputs.
fn settings_of(a: &IdentifyArgs, sensors: SensorList) -> IdentifySettings {
    let mut settings = IdentifySettings::default_for(a.dofs);
    settings.sensors = sensors;
    settings.method = a.method;
    settings.lambda = a.lambda;
    settings.latency_s = a.latency_s;
    settings.noise_pct = a.noise_pct;
    if let Some(DummyStd(d)) = a.dummy_std {
        settings.dummy_std = d;
    }
    settings
}

/// `identify --run DIR`: a simulator run folder.
fn identify_run(a: &IdentifyArgs, run: &Path) -> Result<()> {
    let manifest_path = run.join("manifest.json");
    let manifest = read_manifest(&manifest_path)?;
    let what = manifest_path.display().to_string();
    let embedded = VehicleParameters::from_manifest(&manifest.json, &what)?;
    // The vehicle: --vehicle, else the parameter set embedded in the run's
    // manifest (what the run was made with), else the name it gives.
    let (vehicle_name, vehicle, vehicle_sha256) = match (&a.vehicle, &embedded) {
        (Some(v), emb) => {
            let p = VehicleParameters::of(v).with_context(|| format!("--vehicle {v:?}"))?;
            let vehicle = p.vehicle(&format!("--vehicle {v:?}"))?;
            match emb {
                Some(e) if e.sha256 != p.sha256 => eprintln!(
                    "note: vehicle {v:?} from --vehicle (sha256 {}); the run was made with another parameter set ({}, sha256 {})",
                    short(&p.sha256),
                    e.source,
                    short(&e.sha256)
                ),
                _ => eprintln!(
                    "vehicle: {v:?} from --vehicle (sha256 {})",
                    short(&p.sha256)
                ),
            }
            (v.clone(), vehicle, p.sha256)
        }
        (None, Some(e)) => {
            eprintln!(
                "vehicle: the parameter set embedded in {what} ({}, sha256 {})",
                e.source,
                short(&e.sha256)
            );
            (
                manifest.scenario.vehicle.clone(),
                e.vehicle(&what)?,
                e.sha256.clone(),
            )
        }
        (None, None) => {
            let v = manifest.scenario.vehicle.clone();
            let p = VehicleParameters::of(&v).with_context(|| format!("vehicle {v:?}"))?;
            eprintln!(
                "note: {what} embeds no vehicle parameters; vehicle {v:?} is read as it is now (sha256 {})",
                short(&p.sha256)
            );
            (v.clone(), p.vehicle(&v)?, p.sha256)
        }
    };
    let sensors_path = run.join(&a.sensors_csv);
    let record = SensorRecord::from_table(read_table(&sensors_path, false)?)?;
    let dt = record.dt_s;
    let rate = manifest.scenario.output_rate_hz;
    if (dt * rate - 1.0).abs() > 1e-6 {
        bail!(
            "{}, column `t_s`: sample rate {:.6} Hz does not match the model's {rate} Hz (manifest.json `scenario.output_rate_hz`)",
            sensors_path.display(),
            1.0 / dt
        );
    }
    let sensors = a.sensors.clone().unwrap_or_else(default_sensors);
    let settings = settings_of(a, sensors.clone());
    let estimate = twin::identify::estimate_memory(&vehicle, &settings, record.t.len(), dt)?;
    crate::memory_budget::check(
        &format!("the identification ({estimate})"),
        estimate.bytes,
        a.max_memory_gb,
    )?;
    let id = super::solver_progress::with_solver_bar(|| identify(&vehicle, &record, &settings))?;
    let out = a.out.clone().unwrap_or_else(|| run.to_path_buf());
    let mut summary = serde_json::json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "run": run.display().to_string(),
        "sensors_file": a.sensors_csv,
        "vehicle": vehicle_name,
        "vehicle_sha256": vehicle_sha256,
        "run_sha256": manifest.json.get("run_sha256").cloned().unwrap_or(serde_json::Value::Null),
    });
    let truth_path = run.join("truth.csv");
    let truth = if truth_path.exists() {
        Some(Record::from_table(read_table(&truth_path, true)?)?)
    } else {
        None
    };
    finish(
        a,
        &id,
        &settings,
        summary.as_object_mut(),
        truth.as_ref(),
        None,
        &out,
    )
}

/// The default `--sensors` of a run folder.
fn default_sensors() -> SensorList {
    SensorList::groups(&[
        SensorGroup::Axlebox,
        SensorGroup::Bogie,
        SensorGroup::Carbody,
    ])
}

/// `identify --data FILE --channels channels.toml`: a measured record.
fn identify_data(a: &IdentifyArgs, data: &Path) -> Result<()> {
    let map_path = a
        .channels
        .as_ref()
        .ok_or_else(|| anyhow!("--data needs --channels channels.toml"))?;
    let out = a
        .out
        .clone()
        .ok_or_else(|| anyhow!("--data needs --out DIR (there is no run folder to write into)"))?;
    let map = ChannelMap::from_file(map_path)?;
    let vehicle_name = match (&a.vehicle, &map.vehicle) {
        (Some(v), _) => v.clone(),
        (None, Some(v)) => v.clone(),
        (None, None) => bail!(
            "no vehicle: give --vehicle NAME|FILE or `vehicle = ...` in {}",
            map_path.display()
        ),
    };
    let vehicle = vehicle_models::builtin::load(&vehicle_name)
        .with_context(|| format!("vehicle {vehicle_name:?}"))?;
    let field = read_field_record(data, &map, &vehicle, a.resample_hz)?;
    // the channels the twin of this DOF set has (a body without longitudinal
    // freedom has no x channel); the others are reported and left out
    let all: Vec<(String, bool)> = field
        .record
        .names
        .iter()
        .map(|n| (n.clone(), false))
        .collect();
    let (_, kept) = build_twin(&vehicle, a.dofs, &all)?;
    let mut warnings = Vec::new();
    for (name, column) in &field.columns {
        if !kept.contains(name) {
            warnings.push(format!(
                "column {column:?} ({name}) not used: the {} twin has no such output",
                a.dofs.name()
            ));
        }
    }
    let health: Vec<String> = field
        .findings
        .iter()
        .map(|f| {
            format!(
                "{} (column {:?}), {}: {}",
                f.channel, f.column, f.check, f.message
            )
        })
        .collect();
    if a.strict && !health.is_empty() {
        bail!(
            "--strict: the channel health checks of {} found {} problem(s):\n  {}",
            data.display(),
            health.len(),
            health.join("\n  ")
        );
    }
    warnings.extend(health);
    let mut record = field.record.0.clone();
    let keep_idx: Vec<usize> = (0..record.names.len())
        .filter(|&i| kept.contains(&record.names[i]))
        .collect();
    record.names = keep_idx.iter().map(|&i| record.names[i].clone()).collect();
    record.units = keep_idx.iter().map(|&i| record.units[i].clone()).collect();
    record.columns = keep_idx
        .iter()
        .map(|&i| std::mem::take(&mut record.columns[i]))
        .collect();
    let sensors = match &a.sensors {
        Some(s) => s.clone(),
        None => SensorList(
            kept.iter()
                .filter_map(|c| {
                    let (sensor, axis) = c
                        .strip_prefix("acc_")?
                        .strip_suffix("_mps2")?
                        .rsplit_once('_')?;
                    Some(SensorItem {
                        what: sensor.to_string(),
                        axes: Some(axis.to_string()),
                    })
                })
                .collect(),
        ),
    };
    let mut settings = settings_of(a, sensors);
    settings.high_pass = field.high_pass.clone();
    let id = super::solver_progress::with_solver_bar(|| {
        identify(&vehicle, &SensorRecord(record), &settings)
    })?;
    let truth = match &a.truth {
        Some(p) => Some(Record::from_table(read_table(p, true)?)?),
        None => None,
    };
    let band_low = field
        .high_pass
        .iter()
        .map(|(_, f)| *f)
        .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.max(f))));
    let mut summary = serde_json::json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "data": data.display().to_string(),
        "channels_file": map_path.display().to_string(),
        "vehicle": vehicle_name,
        "time": field.time.as_ref().map(|t| serde_json::to_value(t).unwrap_or_default()),
        "resample_hz": field.resampled_hz,
        "sample_interval_s": field.record.dt_s,
        "channel_map": map.channels.iter().map(|c| serde_json::json!({
            "column": c.column, "channel": c.acc_name(), "factor_mps2_per_unit": c.factor,
            "sign": c.sign, "coupling": if c.ac_corner_hz.is_some() { "ac" } else { "dc" },
            "corner_hz": c.ac_corner_hz,
        })).collect::<Vec<_>>(),
        "health": field.findings,
        "field_warnings": warnings,
    });
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    finish(
        a,
        &id,
        &settings,
        summary.as_object_mut(),
        truth.as_ref(),
        band_low,
        &out,
    )
}

/// Scores (when a truth is given), summary.json, the output files and the
/// messages; `band_low_hz`: the scores are for the band above it (both
/// truth and estimate high-passed identically, zero-phase).
fn finish(
    a: &IdentifyArgs,
    id: &twin::identify::Identification,
    settings: &IdentifySettings,
    head: Option<&mut serde_json::Map<String, serde_json::Value>>,
    truth: Option<&Record>,
    band_low_hz: Option<f64>,
    out: &Path,
) -> Result<()> {
    let method = settings.method;
    let lambda_choice = lambda_choice_name(id, &settings.lambda);
    let mut summary = serde_json::Value::Object(head.cloned().unwrap_or_default());
    summary["dofs"] = a.dofs.name().into();
    summary["sensors"] = settings.sensors.items().into();
    summary["method"] = method.name().into();
    summary["lambda"] =
        serde_json::json!({"choice": lambda_choice, "value": id.lambda_used.then_some(id.lambda)});
    summary["filter"] = "none".into();
    summary["timings_s"] = serde_json::json!({"identify": id.timings_s.0 + id.timings_s.1});
    summary["identification"] = identification_json(id, method.name(), lambda_choice);
    if !settings.high_pass.is_empty() {
        summary["coupling"] = serde_json::json!({
            "ac_channels": settings.high_pass.iter().map(|(n, f)| serde_json::json!({"channel": n, "corner_hz": f})).collect::<Vec<_>>(),
            "description": "AC-coupled channels: the twin's outputs for them pass through the same first-order high-pass s/(s + 2 pi f_c); their reading at rest is 0 (no gravity)",
        });
    }
    if let Some(truth) = truth {
        let dt = id.problem.model.dt;
        let scores = match band_low_hz {
            Some(f) => score_forces_with(id, truth, &|x: &[f64]| high_pass_zero_phase(x, dt, f)),
            None => score_forces(id, truth),
        };
        let (dq, unl) = safety_quotients(id, truth);
        summary["channels"] = channels_json(&scores);
        summary["score_band_hz"] = serde_json::json!({"low": band_low_hz.unwrap_or(0.0), "high": 0.5 / dt,
            "description": "scores of truth and estimate in this band (an AC-coupled sensor carries nothing below its corner); both high-passed identically, zero-phase"});
        summary["derailment_quotient"] = dq;
        summary["unloading_ratio"] = unl;
        for s in &scores {
            println!("{:<12} gamma {:.4}  NRMSE {:.4}", s.name, s.gamma, s.nrmse);
        }
    }
    for w in &id.warnings {
        eprintln!("warning: {w}");
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_identification(out, id)?;
    write_atomically(&out.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)?;
        Ok(())
    })?;
    if let Some(p) = &a.export_problem {
        let json = id.problem.export_json()?;
        write_atomically(p, |w| {
            w.write_all(json.as_bytes())?;
            Ok(())
        })?;
    }
    let lambda_text = if id.lambda_used {
        format!("λ = {:.3e}", id.lambda)
    } else {
        "no λ: gdf has no force prior".to_string()
    };
    println!(
        "identified {} channels with {} ({lambda_text}); written to {}",
        id.forces.len(),
        method.name(),
        out.display()
    );
    Ok(())
}

/// The value of `--dummy-std`: σ (m and rad), or `None` for `none`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DummyStd(pub Option<f64>);

/// `--dummy-std`: `none` or a finite σ > 0 (m and rad).
fn parse_dummy_std(s: &str) -> Result<DummyStd> {
    if s == "none" {
        return Ok(DummyStd(None));
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => {
            twin::identify::check_dummy_std(v)?;
            Ok(DummyStd(Some(v)))
        }
        _ => bail!(
            "--dummy-std {s:?}: expected `none` or a finite σ > 0 (m for displacements, rad for angles)"
        ),
    }
}

/// The first 12 hex digits of a hash, for messages.
fn short(sha256: &str) -> &str {
    sha256.get(..12).unwrap_or(sha256)
}
