//! The closed loop: simulate the truth with the nonlinear simulator, add the
//! seeded sensor noise (`sim::noise`, white Gaussian, % of each channel's RMS
//! about its mean), identify the forces with the linear twin
//! ([`super::identify`]) and score them against the truth ([`super::scoring`]).
//! The reference study's cases are in [`super::cases`].

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use sim::noise::{SensorNoise, add_sensor_noise};
use sim::run::{RunOutcome, run_scenario};
use sim::scenario::Scenario;
use vehicle_models::Vehicle;

use super::band_limit;
use super::cases::Case;
use super::identify::{Identification, identify};
use super::records::{ForceRecord, Record, SensorRecord};
use super::results::{
    channels_json, identification_json, lambda_choice_name, safety_quotients, score_forces_with,
    truth_on, write_identification,
};
use super::run_folder::{write_sensor_rows, write_simulation};
use super::scoring::{self, ChannelScore};

/// A simulated run held in memory: scenario, truth, clean and noisy sensors.
#[derive(Debug, Clone)]
pub struct SimulatedRun {
    /// Scenario as run.
    pub scenario: Scenario,
    /// Vehicle of the scenario.
    pub vehicle: Vehicle,
    /// The simulator's truth (`truth.csv`).
    pub truth: ForceRecord,
    /// Clean sensors (`sensors.csv`).
    pub sensors: SensorRecord,
    /// Noisy sensors (`sensors_noisy.csv`).
    pub noisy: SensorRecord,
    /// Sample interval, s.
    pub dt: f64,
    /// The raw outcome (for writing the folder).
    pub outcome: RunOutcome,
    /// Simulation wall-clock time, s.
    pub simulate_s: f64,
}

fn truth_record(out: &RunOutcome, dt_s: f64) -> ForceRecord {
    let cols = sim::output::truth_columns(out.wheelsets);
    let rows = &out.recorder.truth_rows;
    ForceRecord(Record {
        source: "simulated truth".into(),
        dt_s,
        names: cols[1..].iter().map(|c| c.name.clone()).collect(),
        units: cols[1..].iter().map(|c| c.unit.clone()).collect(),
        t: rows.iter().map(|r| r[0].unwrap_or(f64::NAN)).collect(),
        columns: (1..cols.len())
            .map(|c| rows.iter().map(|r| r[c].unwrap_or(f64::NAN)).collect())
            .collect(),
    })
}

fn sensor_record(
    cols: &[sim::output::Column],
    rows: &[Vec<f64>],
    dt_s: f64,
    source: &str,
) -> SensorRecord {
    SensorRecord(Record {
        source: source.into(),
        dt_s,
        names: cols[1..].iter().map(|c| c.name.clone()).collect(),
        units: cols[1..].iter().map(|c| c.unit.clone()).collect(),
        t: rows.iter().map(|r| r[0]).collect(),
        columns: (1..cols.len())
            .map(|c| rows.iter().map(|r| r[c]).collect())
            .collect(),
    })
}

/// Runs the simulator and adds the sensor noise (`noise_pct` % of RMS, `seed`).
/// A run stopped early is an error (nothing to score against).
pub fn simulate_with_noise(scenario: &Scenario, noise_pct: f64, seed: u64) -> Result<SimulatedRun> {
    let vehicle = vehicle_models::builtin::load(&scenario.vehicle)?;
    let t0 = Instant::now();
    let out = run_scenario(scenario, &mut |_, _| {})?;
    let simulate_s = t0.elapsed().as_secs_f64();
    if let Some(s) = &out.stop {
        bail!("the simulation stopped early ({s}); no closed loop on a partial run");
    }
    let cols = out.sensor_columns();
    let names: Vec<String> = cols[1..].iter().map(|c| c.name.clone()).collect();
    let rows = &out.recorder.sensor_rows;
    let clean: Vec<Vec<f64>> = (1..=names.len())
        .map(|c| rows.iter().map(|r| r[c]).collect())
        .collect();
    let noisy_cols = add_sensor_noise(
        &clean,
        &SensorNoise {
            percent_of_rms: noise_pct,
            bias: None,
            seed,
        },
    )?;
    let noisy_rows: Vec<Vec<f64>> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut v = vec![r[0]];
            v.extend(noisy_cols.iter().map(|c| c[k]));
            v
        })
        .collect();
    let dt = 1.0 / scenario.output_rate_hz;
    let truth = truth_record(&out, dt);
    let sensors = sensor_record(&cols, rows, dt, "simulated sensors");
    let noisy = sensor_record(&cols, &noisy_rows, dt, "simulated noisy sensors");
    Ok(SimulatedRun {
        scenario: scenario.clone(),
        vehicle,
        truth,
        sensors,
        noisy,
        dt,
        outcome: out,
        simulate_s,
    })
}

impl SimulatedRun {
    /// Writes `truth.csv`, `sensors.csv`, `manifest.json` and `sensors_noisy.csv`.
    pub fn write(&self, dir: &Path, noise_pct: f64, seed: u64) -> Result<()> {
        let mut sc = self.scenario.clone();
        sc.output.truth = true;
        sc.output.sensors = true;
        write_simulation(
            dir,
            &sc,
            &self.outcome,
            &[(
                "sensor_noise",
                serde_json::json!({"file": "sensors_noisy.csv", "percent_of_rms": noise_pct, "seed": seed,
                                   "model": "white Gaussian, std = percent/100 x channel RMS about its mean, one ChaCha20 stream per channel (sim::noise)"}),
            )],
        )?;
        let mut cols = vec!["t_s".to_string()];
        cols.extend(self.noisy.names.iter().cloned());
        let rows: Vec<Vec<f64>> = (0..self.noisy.t.len())
            .map(|k| {
                let mut v = vec![self.noisy.t[k]];
                v.extend(self.noisy.columns.iter().map(|c| c[k]));
                v
            })
            .collect();
        let scols: Vec<sim::output::Column> = cols
            .iter()
            .map(|n| sim::output::Column {
                name: n.clone(),
                unit: "m/s2".into(),
                description: String::new(),
            })
            .collect();
        write_sensor_rows(&dir.join("sensors_noisy.csv"), &scols, &rows)
    }
}

/// Scores of a closed-loop identification.
#[derive(Debug, Clone)]
pub struct Scores {
    /// Force channels (identified order), then virtual-sensing accelerations.
    pub channels: Vec<ChannelScore>,
    /// Derailment quotient JSON (see [`safety_quotients`]).
    pub derailment_quotient: serde_json::Value,
    /// Unloading ratio JSON.
    pub unloading_ratio: serde_json::Value,
}

/// Scores the identified forces against the truth and the reconstructed
/// outputs named in `virtual_channels` against the clean simulated sensors.
pub fn score_run(
    id: &Identification,
    run: &SimulatedRun,
    virtual_channels: &[(String, Vec<String>)],
) -> Scores {
    score_run_filtered(id, run, virtual_channels, None)
}

/// The band limit a case scores with: every scored signal, truth and estimate
/// alike, low-passed at `f_max_hz` ([`band_limit::low_pass_zero_phase`])
/// before γ and NRMSE.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoreFilter {
    /// Upper frequency kept, Hz.
    pub f_max_hz: f64,
    /// Sample interval of the scored signals, s.
    pub dt_s: f64,
}

impl ScoreFilter {
    fn apply(&self, x: &[f64]) -> Vec<f64> {
        band_limit::low_pass_zero_phase(x, self.dt_s, self.f_max_hz)
    }

    /// The record of the filter in summary.json.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "kind": "zero-phase ideal low-pass (FFT of the even extension of the record)",
            "f_max_hz": self.f_max_hz,
            "reason": "upper edge of the track excitation band, V / lambda_min of the synthetic track",
            "applies_to": "every scored channel, truth and estimate alike, before the mean is removed",
        })
    }
}

/// [`score_run`], with every truth and estimate passed through `filter` first
/// (`None`: unfiltered).
pub fn score_run_filtered(
    id: &Identification,
    run: &SimulatedRun,
    virtual_channels: &[(String, Vec<String>)],
    filter: Option<&ScoreFilter>,
) -> Scores {
    let prep = |x: &[f64]| match filter {
        Some(f) => f.apply(x),
        None => x.to_vec(),
    };
    let mut channels = score_forces_with(id, &run.truth, &prep);
    for (name, parts) in virtual_channels {
        let mut est = vec![0.0; id.t.len()];
        let mut tr = vec![0.0; id.t.len()];
        let mut ok = true;
        for p in parts {
            match (
                id.reconstructed.iter().find(|(n, _)| n == p),
                truth_on(&id.t, &run.sensors, p),
            ) {
                (Some((_, e)), Some(t)) => {
                    for k in 0..est.len() {
                        est[k] += e[k] / parts.len() as f64;
                        tr[k] += t[k] / parts.len() as f64;
                    }
                }
                _ => ok = false,
            }
        }
        if ok {
            if let Some(s) = scoring::score(name, &prep(&est), &prep(&tr)) {
                channels.push(s);
            }
        }
    }
    let (dq, unl) = safety_quotients(id, &run.truth);
    Scores {
        channels,
        derailment_quotient: dq,
        unloading_ratio: unl,
    }
}

/// Settings of a closed-loop run.
#[derive(Debug, Clone)]
pub struct ClosedLoopSettings {
    /// The case (DOF set, sensors, channels scored).
    pub case: Case,
    /// What `--scenario` said (`default` or a file).
    pub scenario_name: String,
    /// The scenario to run.
    pub scenario: Scenario,
    /// Sensor noise, % of RMS.
    pub noise_pct: f64,
    /// Noise seed.
    pub seed: u64,
}

/// Everything a closed-loop run produced.
#[derive(Debug, Clone)]
pub struct ClosedLoopOutcome {
    /// The simulated run.
    pub run: SimulatedRun,
    /// The identification.
    pub identification: Identification,
    /// The scores.
    pub scores: Scores,
    /// `summary.json` content.
    pub summary: serde_json::Value,
}

/// Runs the whole loop in memory and writes nothing.
pub fn run_in_memory(s: &ClosedLoopSettings) -> Result<ClosedLoopOutcome> {
    let run = simulate_with_noise(&s.scenario, s.noise_pct, s.seed)?;
    let mut settings = s.case.identify_settings();
    settings.noise_pct = s.noise_pct.max(0.1);
    let id = identify(&run.vehicle, &run.noisy, &settings)
        .context("identification of the noisy sensor signals")?;
    let filter = s
        .case
        .score_band_limit_hz(&s.scenario)
        .map(|f_max_hz| ScoreFilter {
            f_max_hz,
            dt_s: run.dt,
        });
    let scores = score_run_filtered(&id, &run, &s.case.virtual_channels(), filter.as_ref());
    // With a band limit, the unfiltered γ of every channel is recorded too.
    let unfiltered = filter.map(|_| {
        score_run(&id, &run, &s.case.virtual_channels())
            .channels
            .iter()
            .map(|c| (c.name.clone(), serde_json::json!(c.gamma)))
            .collect::<serde_json::Map<_, _>>()
    });
    let lambda_choice = lambda_choice_name(&id, &settings.lambda);
    let (run_sha256, vehicle_sha256) = crate::provenance::run_identity(&s.scenario)?;
    let mut summary = serde_json::json!({
        "railtwin_version": env!("CARGO_PKG_VERSION"),
        "run_sha256": run_sha256,
        "vehicle_sha256": vehicle_sha256,
        "case": s.case.name(),
        "scenario_name": s.scenario_name,
        "seed": s.seed,
        "noise_pct": s.noise_pct,
        "method": settings.method.name(),
        "dofs": settings.dofs.name(),
        "sensors": settings.sensors.items(),
        "sensor_channels": id.channels,
        "lambda": {"choice": lambda_choice, "value": id.lambda},
        "filter": match &filter { Some(f) => f.to_json(), None => serde_json::json!("none") },
        "gamma_unfiltered": unfiltered,
        "force_prior": match &id.ar_prior {
            Some(a) => format!("autoregressive AR({}) per force, factor by leave-out cross-validation on {}", a.order, a.held_out.join(",")),
            None => "white (zeroth-order Tikhonov)".to_string(),
        },
        "gamma_definition": "Pearson correlation on the full identified record (means removed), truth matched by t_s",
        "channels": channels_json(&scores.channels),
        "derailment_quotient": scores.derailment_quotient,
        "unloading_ratio": scores.unloading_ratio,
        "timings_s": {"simulate": run.simulate_s, "identify": id.timings_s.0 + id.timings_s.1,
                      "lambda_search": id.timings_s.0, "solve": id.timings_s.1},
        "identification": identification_json(&id, settings.method.name(), lambda_choice),
    });
    if let Some(note) = s.case.note() {
        summary["case_note"] = serde_json::Value::String(note.into());
    }
    Ok(ClosedLoopOutcome {
        run,
        identification: id,
        scores,
        summary,
    })
}

/// Runs the loop and writes the whole run folder (without the report).
pub fn run_and_write(s: &ClosedLoopSettings, dir: &Path) -> Result<ClosedLoopOutcome> {
    let o = run_in_memory(s)?;
    o.run.write(dir, s.noise_pct, s.seed)?;
    write_identification(dir, &o.identification)?;
    crate::output::write_atomically(&dir.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &o.summary)?;
        writeln!(w)?;
        Ok(())
    })?;
    Ok(o)
}

/// The printed table: channel, γ, NRMSE, peak true, peak identified, then the
/// maximum Y/Q and ΔQ/Q₀ true vs identified.
pub fn format_table(scores: &Scores) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<18} {:>8} {:>8} {:>14} {:>16}",
        "channel", "gamma", "NRMSE", "peak true", "peak identified"
    );
    for c in &scores.channels {
        let _ = writeln!(
            s,
            "{:<18} {:>8.4} {:>8.4} {:>14.6e} {:>16.6e}",
            c.name, c.gamma, c.nrmse, c.peak_true, c.peak_identified
        );
    }
    let num = |v: &serde_json::Value, k: &str| v.get(k).and_then(|x| x.as_f64());
    if let (Some(t), Some(i)) = (
        num(&scores.derailment_quotient, "max_true"),
        num(&scores.derailment_quotient, "max_identified"),
    ) {
        let e = num(&scores.derailment_quotient, "max_true_same_estimate").unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "max Y/Q      true {t:.4} (|H|/Q estimate on true forces {e:.4}), identified |H|/Q {i:.4}"
        );
    }
    if let (Some(t), Some(i)) = (
        num(&scores.unloading_ratio, "max_true"),
        num(&scores.unloading_ratio, "max_identified"),
    ) {
        let _ = writeln!(s, "max dQ/Q0    true {t:.4}, identified {i:.4}");
    }
    s
}
