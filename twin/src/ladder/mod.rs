//! The realism ladder: the closed loop's identification accuracy measured on
//! ever more realistic truths ([`rung`]), for several methods and seeds, in
//! three bands.
//!
//! For each rung × seed the truth is simulated once ([`Rung::scenario`]), the
//! seeded white sensor noise added (`noise_pct` % of each channel's RMS, as in
//! [`crate::closed_loop`]), on T5/T6 the field accelerometer chain applied
//! ([`field_sensors`]), and every method identifies the forces from the same
//! record. The twin is kept honest: it is built from the nominal vehicle of
//! the base scenario, never from the truth's (on T6 the truth vehicle is
//! drawn off it, [`mismatch`]), and it knows nothing of the track model,
//! roughness, defects or sensor chain beyond what a user reads on a sensor's
//! data sheet: on T5/T6 every accelerometer output of the twin gets the
//! chain's AC-coupling high-pass (`IdentifySettings::high_pass`, corner
//! `high_pass_hz` of `iepe-field`), as `identify --data` does for a field
//! record; misalignment, cross-axis sensitivity, scale, bias, drift,
//! quantisation and the dropout stay unknown to it.
//!
//! # Scores
//! Per identified force channel and band, truth and estimate are passed through
//! the same zero-phase low-pass ([`crate::band_limit::low_pass_zero_phase`]) and
//! scored ([`crate::scoring`]): Pearson γ, NRMSE, and the peak error
//! 100·(peak_identified − peak_true)/|peak_true| of the band-limited signals.
//! Bands: `0-20Hz` (the measuring bandwidth of instrumented wheelsets for
//! running safety, UIC 518:2009 / EN 14363:2016 low-pass 20 Hz), `0-100Hz`
//! and `full` (up to the Nyquist frequency of the record).

pub mod field_sensors;
pub mod mismatch;
pub mod rung;
pub mod table;

use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde_json::json;
use sim::accelerometer::AccelerometerSpec;
use sim::scenario::Scenario;
use vehicle_models::{DofSet, Vehicle};

pub use rung::{Rung, SensorModel};

use crate::band_limit::low_pass_zero_phase;
use crate::closed_loop::{SimulatedRun, simulate_with_noise};
use crate::identify::{IdentifySettings, MethodName, identify};
use crate::results::truth_on;
use crate::scoring;

/// A scoring band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScoreBand {
    /// Zero-phase low-pass at this frequency, Hz.
    LowPass(f64),
    /// Unfiltered.
    Full,
}

impl ScoreBand {
    /// The ladder's bands: 0–20 Hz, 0–100 Hz, full.
    pub const LADDER: [ScoreBand; 3] = [
        ScoreBand::LowPass(20.0),
        ScoreBand::LowPass(100.0),
        ScoreBand::Full,
    ];

    /// `0-20Hz`, `0-100Hz`, `full`.
    pub fn name(self) -> String {
        match self {
            ScoreBand::LowPass(f) => format!("0-{f}Hz"),
            ScoreBand::Full => "full".into(),
        }
    }

    fn apply(self, x: &[f64], dt_s: f64) -> Vec<f64> {
        match self {
            ScoreBand::LowPass(f) => low_pass_zero_phase(x, dt_s, f),
            ScoreBand::Full => x.to_vec(),
        }
    }
}

/// Settings of a ladder run.
#[derive(Debug, Clone)]
pub struct LadderSettings {
    /// The T0 scenario the rungs build on (vehicle, speed, duration, geometry).
    pub base: Scenario,
    /// Rungs to run, in ladder order.
    pub rungs: Vec<Rung>,
    /// Methods (each on the same records).
    pub methods: Vec<MethodName>,
    /// Ladder seeds 1..=seeds.
    pub seeds: u64,
    /// White sensor noise, % of each channel's RMS about its mean.
    pub noise_pct: f64,
    /// DOF set of the twin.
    pub dofs: DofSet,
    /// Identification settings besides the method, DOF set and noise.
    pub identify: IdentifySettings,
}

impl LadderSettings {
    /// The default ladder: every rung on the embedded default scenario, `dp`
    /// with the `paper33` twin (the `paper27` twin lacks the bogie and
    /// wheelset surge that the yaw dampers couple to the bogie pitch,
    /// [`vehicle_models::dofs`]), one seed, 5 % noise.
    pub fn default_ladder() -> LadderSettings {
        let dofs = DofSet::Paper33;
        LadderSettings {
            base: Scenario::default_scenario(),
            rungs: Rung::ALL.to_vec(),
            methods: vec![MethodName::Dp],
            seeds: 1,
            noise_pct: 5.0,
            dofs,
            identify: IdentifySettings::default_for(dofs),
        }
    }
}

/// One row of `ladder.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct LadderRow {
    /// Rung.
    pub rung: Rung,
    /// Method.
    pub method: MethodName,
    /// Ladder seed.
    pub seed: u64,
    /// Force channel (`Q_w1L_N`, …).
    pub channel: String,
    /// Band name.
    pub band: String,
    /// Pearson γ.
    pub gamma: f64,
    /// NRMSE.
    pub nrmse: f64,
    /// Peak error, %.
    pub peak_error_pct: f64,
    /// Identification wall time of the method on this record, s.
    pub time_s: f64,
}

/// What one rung × seed produced.
#[derive(Debug, Clone)]
pub struct RungRun {
    /// Rung.
    pub rung: Rung,
    /// Ladder seed.
    pub seed: u64,
    /// Axle-box vertical acceleration RMS about the mean over every axle box,
    /// m/s², of the record the twin is given (noise and, on T5/T6, the field
    /// chain included).
    pub axlebox_z_rms_mps2: f64,
    /// Dynamic wheel load: standard deviation of Q over every wheel, N.
    pub q_dynamic_sd_n: f64,
    /// Simulation wall time, s.
    pub simulate_s: f64,
    /// Rows (every method, channel and band).
    pub rows: Vec<LadderRow>,
    /// Failures of single methods (method, message).
    pub failures: Vec<(String, String)>,
    /// The drawn truth mismatch (T6), as JSON.
    pub mismatch: Option<serde_json::Value>,
}

/// A rung that was not run, or whose simulation failed, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// Rung.
    pub rung: Rung,
    /// Ladder seed.
    pub seed: u64,
    /// Why.
    pub reason: String,
    /// True when the rung ran and failed (the simulation stopped or diverged),
    /// false when it cannot run in this build.
    pub failed: bool,
}

/// Everything a ladder run produced.
#[derive(Debug, Clone)]
pub struct LadderOutcome {
    /// Runs, in rung then seed order.
    pub runs: Vec<RungRun>,
    /// Rungs that could not run.
    pub skipped: Vec<Skipped>,
    /// Wall-clock time of the whole ladder, s.
    pub wall_s: f64,
}

impl LadderOutcome {
    /// Every row, in rung, seed, method, channel, band order.
    pub fn rows(&self) -> impl Iterator<Item = &LadderRow> {
        self.runs.iter().flat_map(|r| r.rows.iter())
    }
}

/// The jobs of a ladder: (rung, seed) pairs in ladder order.
pub fn jobs(s: &LadderSettings) -> Vec<(Rung, u64)> {
    let mut rungs = s.rungs.clone();
    rungs.sort();
    rungs.dedup();
    rungs
        .into_iter()
        .flat_map(|r| (1..=s.seeds).map(move |k| (r, k)))
        .collect()
}

/// Runs the ladder on every core (rayon; one job per rung × seed) and calls
/// `done(job, total)` as each job ends. Nothing is written; a rung that
/// cannot run, or whose simulation fails, is listed in
/// [`LadderOutcome::skipped`] with the reason, and the other jobs go on.
pub fn run_ladder(
    s: &LadderSettings,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<LadderOutcome> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    validate(s)?;
    let t0 = Instant::now();
    let nominal = vehicle_models::builtin::load(&s.base.vehicle)
        .with_context(|| format!("the base scenario's vehicle {:?}", s.base.vehicle))?;
    let jobs = jobs(s);
    let count = AtomicUsize::new(0);
    let results: Vec<Result<std::result::Result<RungRun, Skipped>>> = jobs
        .par_iter()
        .map(|&(rung, seed)| {
            let r = run_job(s, &nominal, rung, seed);
            done(count.fetch_add(1, Ordering::SeqCst) + 1, jobs.len());
            r
        })
        .collect();
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    for (r, &(rung, seed)) in results.into_iter().zip(&jobs) {
        match r {
            Ok(Ok(run)) => runs.push(run),
            Ok(Err(sk)) => skipped.push(sk),
            Err(e) => skipped.push(Skipped {
                rung,
                seed,
                reason: format!("{e:#}"),
                failed: true,
            }),
        }
    }
    Ok(LadderOutcome {
        runs,
        skipped,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// Checks the settings (rungs, methods, seeds 1..=1000, noise) before any
/// work; [`run_ladder`] calls it too.
pub fn validate(s: &LadderSettings) -> Result<()> {
    if s.rungs.is_empty() {
        bail!("the ladder has no rungs");
    }
    if s.methods.is_empty() {
        bail!("the ladder has no methods");
    }
    if !(1..=1000).contains(&s.seeds) {
        bail!("--seeds {}: expected 1 to 1000", s.seeds);
    }
    if !(s.noise_pct.is_finite() && s.noise_pct >= 0.0) {
        bail!(
            "--noise-pct {}: expected a finite percentage >= 0",
            s.noise_pct
        );
    }
    if let Some(m) = s.methods.iter().find(|m| **m == MethodName::Gdf) {
        bail!(
            "method {}: the ladder scores dp, dp-steady, fixed-lag and akf (gdf has no force prior to compare)",
            m.name()
        );
    }
    Ok(())
}

fn run_job(
    s: &LadderSettings,
    nominal: &Vehicle,
    rung: Rung,
    seed: u64,
) -> Result<std::result::Result<RungRun, Skipped>> {
    let mut scenario = match rung.scenario(&s.base, seed) {
        Ok(sc) => sc,
        Err(reason) => {
            return Ok(Err(Skipped {
                rung,
                seed,
                reason,
                failed: false,
            }));
        }
    };
    let ctx = || format!("rung {} seed {seed}", rung.name());
    // T6: the truth runs the drawn vehicle, written where the simulator reads
    // vehicle files; the twin keeps `nominal`.
    let _vehicle_dir;
    let mut mismatch_json = None;
    if rung.mismatched() {
        let (truth_vehicle, draws) =
            mismatch::mismatched_vehicle(nominal, &mismatch::MismatchRanges::default(), seed);
        let dir = tempfile::tempdir().with_context(ctx)?;
        let path = dir.path().join("truth-vehicle.toml");
        std::fs::write(&path, toml::to_string(&truth_vehicle)?).with_context(ctx)?;
        scenario.vehicle = path.to_string_lossy().into_owned();
        mismatch_json = Some(json!({
            "ranges": mismatch::MismatchRanges::default(),
            "seed": seed,
            "draws": draws,
        }));
        _vehicle_dir = Some(dir);
    }
    let run = simulate_with_noise(&scenario, s.noise_pct, seed).with_context(ctx)?;
    let chain = AccelerometerSpec::iepe_field();
    let (measured, high_pass) = match rung.sensor_model() {
        SensorModel::Ideal => (run.noisy.clone(), Vec::new()),
        SensorModel::Field => {
            let rec = field_sensors::through_field_chain(&run.noisy, nominal, &chain, seed)
                .with_context(ctx)?
                .0;
            // A user knows the coupling corner of their sensors (data sheet):
            // the twin's outputs get the same high-pass.
            let hp = rec
                .names
                .iter()
                .filter(|n| n.starts_with("acc_"))
                .map(|n| (n.clone(), chain.high_pass_hz))
                .collect();
            (rec, hp)
        }
    };
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for &method in &s.methods {
        let mut settings = s.identify.clone();
        settings.dofs = s.dofs;
        settings.method = method;
        settings.noise_pct = s.noise_pct.max(0.1);
        settings.high_pass.clone_from(&high_pass);
        let t = Instant::now();
        match identify(nominal, &measured, &settings) {
            Ok(id) => {
                let time_s = t.elapsed().as_secs_f64();
                rows.extend(score_bands(&id, &run, rung, method, seed, time_s));
            }
            Err(e) => failures.push((method.name().to_string(), format!("{e:#}"))),
        }
    }
    Ok(Ok(RungRun {
        rung,
        seed,
        axlebox_z_rms_mps2: axlebox_z_rms(&measured),
        q_dynamic_sd_n: q_dynamic_sd(&run),
        simulate_s: run.simulate_s,
        rows,
        failures,
        mismatch: mismatch_json,
    }))
}

fn score_bands(
    id: &crate::identify::Identification,
    run: &SimulatedRun,
    rung: Rung,
    method: MethodName,
    seed: u64,
    time_s: f64,
) -> Vec<LadderRow> {
    let mut rows = Vec::new();
    for f in &id.forces {
        let Some(tr) = truth_on(&id.t, &run.truth, &f.name) else {
            continue;
        };
        for band in ScoreBand::LADDER {
            let (e, t) = (band.apply(&f.values, run.dt), band.apply(&tr, run.dt));
            let Some(sc) = scoring::score(&f.name, &e, &t) else {
                continue;
            };
            rows.push(LadderRow {
                rung,
                method,
                seed,
                channel: f.name.clone(),
                band: band.name(),
                gamma: sc.gamma,
                nrmse: sc.nrmse,
                peak_error_pct: 100.0 * (sc.peak_identified - sc.peak_true) / sc.peak_true.abs(),
                time_s,
            });
        }
    }
    rows
}

fn sd(x: &[f64]) -> f64 {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt()
}

/// RMS about the mean of every `acc_ab*_z_mps2` channel, pooled.
fn axlebox_z_rms(rec: &crate::records::SensorRecord) -> f64 {
    pooled(&rec.names, &rec.columns, |n| {
        n.starts_with("acc_ab") && n.ends_with("_z_mps2")
    })
}

/// Standard deviation of every `Q_w*_N` truth channel, pooled.
fn q_dynamic_sd(run: &SimulatedRun) -> f64 {
    pooled(&run.truth.names, &run.truth.columns, |n| {
        n.starts_with("Q_w") && n.ends_with("_N")
    })
}

fn pooled(names: &[String], cols: &[Vec<f64>], pick: impl Fn(&str) -> bool) -> f64 {
    let v: Vec<f64> = names
        .iter()
        .zip(cols)
        .filter(|(n, _)| pick(n))
        .map(|(_, c)| sd(c).powi(2))
        .collect();
    (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt()
}
