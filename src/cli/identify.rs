//! `railtwin identify`: the wheel/rail forces of a run identified from its
//! sensor signals with the linear twin ([`twin::identify`]).
//!
//! Reads `RUN/sensors.csv` (or `--sensors-csv`) and `RUN/manifest.json`
//! (vehicle and sample rate; from the simulator, or written by hand for a
//! user's measurements in the same format) and writes `identified.csv`,
//! `reconstructed.csv`, `lcurve.csv` and `summary.json` to `--out` (default
//! RUN); with `RUN/truth.csv` present, γ and NRMSE per channel go into the
//! summary. Bad input (missing or extra sensor columns, NaN/Inf, non-uniform
//! time, a sample rate other than the model's, an unidentifiable sensor set)
//! is an error naming the file, line and column; nothing is written then.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use vehicle_models::DofSet;

use twin::identify::{IdentifySettings, LambdaChoice, MethodName, SensorList, identify};
use twin::output::write_atomically;
use twin::records::{Record, SensorRecord};
use twin::results::{
    channels_json, identification_json, lambda_choice_name, safety_quotients, score_forces,
    write_identification,
};
use twin::run_folder::{read_manifest, read_table};

/// Options of `railtwin identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Run folder with sensors.csv and manifest.json.
    #[arg(long)]
    pub run: PathBuf,
    /// Vehicle (built-in name or TOML file); default: the manifest's scenario vehicle.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// DOF set of the twin.
    #[arg(long, default_value = "paper27", value_parser = super::dofs_parser())]
    pub dofs: DofSet,
    /// Measured sensors: groups (axlebox, bogie, bogie_end, carbody) or sensor names, each optionally with `.z`, `.y`, `.x` axes.
    #[arg(long, default_value = "axlebox,bogie,carbody")]
    pub sensors: SensorList,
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
    /// Output folder (default: the run folder).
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
    let (dofs, method, lambda) = (a.dofs, a.method, a.lambda);
    if !(a.noise_pct.is_finite() && a.noise_pct > 0.0) {
        bail!(
            "--noise-pct {}: expected a finite percentage > 0",
            a.noise_pct
        );
    }
    if a.latency_s.is_some() && method != MethodName::FixedLag {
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
    let manifest = read_manifest(&a.run.join("manifest.json"))?;
    let vehicle_name = a
        .vehicle
        .clone()
        .unwrap_or_else(|| manifest.scenario.vehicle.clone());
    let vehicle = vehicle_models::builtin::load(&vehicle_name)
        .with_context(|| format!("vehicle {vehicle_name:?}"))?;
    let sensors_path = a.run.join(&a.sensors_csv);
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
    let mut settings = IdentifySettings::default_for(dofs);
    settings.sensors = a.sensors.clone();
    settings.method = method;
    settings.lambda = lambda;
    settings.latency_s = a.latency_s;
    settings.noise_pct = a.noise_pct;
    if let Some(DummyStd(d)) = a.dummy_std {
        settings.dummy_std = d;
    }
    let estimate = twin::identify::estimate_memory(&vehicle, &settings, record.t.len(), dt)?;
    crate::memory_budget::check(
        &format!("the identification ({estimate})"),
        estimate.bytes,
        a.max_memory_gb,
    )?;
    let id = identify(&vehicle, &record, &settings)?;
    let out = a.out.clone().unwrap_or_else(|| a.run.clone());
    let lambda_choice = lambda_choice_name(&id, &settings.lambda);
    let mut summary = serde_json::json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "run": a.run.display().to_string(),
        "sensors_file": a.sensors_csv,
        "vehicle": vehicle_name,
        "dofs": dofs.name(),
        "sensors": a.sensors.items(),
        "method": method.name(),
        "lambda": {"choice": lambda_choice, "value": id.lambda_used.then_some(id.lambda)},
        "filter": "none",
        "timings_s": {"identify": id.timings_s.0 + id.timings_s.1},
        "identification": identification_json(&id, method.name(), lambda_choice),
    });
    let truth_path = a.run.join("truth.csv");
    if truth_path.exists() {
        let truth = Record::from_table(read_table(&truth_path, true)?)?;
        let scores = score_forces(&id, &truth);
        let (dq, unl) = safety_quotients(&id, &truth);
        summary["channels"] = channels_json(&scores);
        summary["derailment_quotient"] = dq;
        summary["unloading_ratio"] = unl;
        for s in &scores {
            println!("{:<12} gamma {:.4}  NRMSE {:.4}", s.name, s.gamma, s.nrmse);
        }
    }
    for w in &id.warnings {
        eprintln!("warning: {w}");
    }
    write_identification(&out, &id)?;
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
