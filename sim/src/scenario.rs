//! A simulation scenario: vehicle, track, speed, duration, time step, output rate,
//! contact (profiles, creep law, friction), initial disturbance, outputs and stop
//! limits, read from TOML (serde) and validated field by field.
//!
//! The embedded default ([`DEFAULT_SCENARIO`], `sim/data/scenarios/default.toml`)
//! is the `crh380a` at 70 m/s on the Chinese HSR spectrum (2–200 m), seed 1, 10 s,
//! dt = 1e-4 s, 2 kHz output.

use serde::{Deserialize, Serialize};
use track_data::irregularity::TrackIrregularity;
use track_data::spectra::{Spectrum, WavelengthBand};
use track_data::synthesis::{SynthesisOptions, synthesize};

use crate::sim_error::{SimError, SimResult};
use crate::track::TrackModelKind;
use crate::track::roughness::{RoughnessSpec, WeldsSpec, WheelDefectSpec};

mod contact;
pub use contact::{ContactOverrides, ContactSpec, CreepLaw};

/// The TOML text of the default scenario.
pub const DEFAULT_SCENARIO: &str = include_str!("../data/scenarios/default.toml");

/// The TOML text of the realistic scenario: the default one on the co-moving
/// `slab-crts2` track with EN ISO 3095 rail roughness and welds every 100 m
/// (rung T2 of the realism ladder, docs/track.md §7).
pub const REALISTIC_SCENARIO: &str = include_str!("../data/scenarios/realistic.toml");

/// Built-in scenarios besides `default`: (name, TOML text).
pub const BUILTIN_SCENARIOS: &[(&str, &str)] = &[
    ("realistic", REALISTIC_SCENARIO),
    (
        "beijing-tianjin-like",
        include_str!("../data/scenarios/beijing-tianjin-like.toml"),
    ),
];

/// A scenario as read from TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Built-in vehicle name or vehicle file path.
    pub vehicle: String,
    /// Forward speed V, m/s.
    pub speed_mps: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Fixed time step, s.
    #[serde(default = "default_dt")]
    pub time_step_s: f64,
    /// Output sample rate, Hz (1/dt must be an integer multiple of it).
    #[serde(default = "default_rate")]
    pub output_rate_hz: f64,
    /// Track.
    pub track: TrackSpec,
    /// Contact.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Initial disturbance.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Which outputs to write.
    #[serde(default)]
    pub output: OutputSpec,
    /// When to stop a run as failed.
    #[serde(default)]
    pub limits: LimitSpec,
    /// The designed line the track follows (`[line]`; none: straight track).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<LineRef>,
    /// Wheel defects (`[[wheel_defect]]`: polygon or flat on one wheel).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wheel_defect: Vec<WheelDefectSpec>,
}

fn default_dt() -> f64 {
    1e-4
}
fn default_rate() -> f64 {
    2000.0
}

/// The track of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// `perfect`, `synthetic` or `measured`.
    pub kind: String,
    /// Spectrum name (synthetic), e.g. `china-hsr`.
    #[serde(default)]
    pub spectrum: Option<String>,
    /// Random seed (synthetic).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Wavelength band [λ_min, λ_max], m (synthetic; default: the spectrum's).
    #[serde(default)]
    pub band_m: Option<[f64; 2]>,
    /// Sample spacing, m (synthetic: default λ_min/8; measured: resampling step).
    #[serde(default)]
    pub dx_m: Option<f64>,
    /// Measured irregularity CSV file (measured). Track position x = 0 lies under
    /// the rear wheelset at t = 0 (x grows in the running direction); outside the
    /// file's range the track holds its end values.
    #[serde(default)]
    pub file: Option<String>,
    /// A measured track shorter than the run is accepted (held at its end
    /// values beyond, with a warning in the manifest) instead of refused
    /// (`--allow-short-track`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_short: bool,
    /// Length over which the irregularities are ramped in under the rear wheelset, m.
    #[serde(default = "default_fade")]
    pub fade_in_m: f64,
    /// Track model under the wheels: `rigid` (default), `co-moving` or `discrete-beam`.
    #[serde(default, skip_serializing_if = "TrackModelKind::is_rigid")]
    pub model: TrackModelKind,
    /// Track parameter set of a flexible model: `slab-crts2`, `ballasted-zhai` or a
    /// TOML file ([`crate::track::parameters`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<String>,
    /// Short-wave rail roughness ([`crate::track::roughness`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness: Option<RoughnessSpec>,
    /// Rail welds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub welds: Option<WeldsSpec>,
}

fn default_fade() -> f64 {
    20.0
}

/// `[line]`: a built-in line (`name`) or a line file (`file`: TOML or survey
/// CSV, [`track_data::line`]), and where on it the run starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineRef {
    /// Built-in line name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Line file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Line position s under the rear wheelset at t = 0 (track x = 0), m.
    #[serde(default)]
    pub start_m: f64,
}

impl LineRef {
    /// Loads the line; errors name `line.name` / `line.file` in `src`.
    pub fn load(&self, src: &str) -> SimResult<track_data::line::Line> {
        let which = match (&self.name, &self.file) {
            (Some(n), None) => n,
            (None, Some(f)) => f,
            _ => {
                return Err(SimError::invalid(
                    src,
                    "line",
                    "give exactly one of line.name (a built-in line) and line.file (TOML or CSV)",
                ));
            }
        };
        let field = if self.name.is_some() {
            "line.name"
        } else {
            "line.file"
        };
        track_data::line::builtin::load(which)
            .map_err(|e| SimError::invalid(src, field, e.to_string()))
    }
}

/// Initial disturbance.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Lateral offset of every wheelset at t = 0, m (e.g. for hunting tests).
    #[serde(default)]
    pub lateral_offset_m: f64,
}

/// Which outputs to write.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write `truth.csv`.
    #[serde(default = "yes")]
    pub truth: bool,
    /// Write `sensors.csv`.
    #[serde(default = "yes")]
    pub sensors: bool,
    /// Add displacement sensors (`disp_<sensor>_<axis>_m`, from the design
    /// position, track-following frame) to `sensors.csv`; off by default.
    #[serde(default)]
    pub displacement: bool,
    /// Add velocity sensors (`vel_<sensor>_<axis>_mps`) to `sensors.csv`; off
    /// by default.
    #[serde(default)]
    pub velocity: bool,
}

fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            truth: true,
            sensors: true,
            displacement: false,
            velocity: false,
        }
    }
}

/// Length of track beyond speed × duration that a run may use (the vehicle's
/// wheelbase and the 10 m margin of [`crate::run::Simulation::track_length`];
/// the longest built-in vehicle spans 17.5 m between its outer wheelsets), m.
pub const TRACK_MARGIN_M: f64 = 100.0;

/// Stop criteria (railtwin choices, documented in [`crate::run`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    /// Lateral wheelset displacement relative to the rails that counts as flange climb, m.
    #[serde(default = "default_climb")]
    pub flange_climb_lateral_m: f64,
    /// Longest time a wheel may be without contact, s.
    #[serde(default = "default_lift")]
    pub lift_off_duration_s: f64,
    /// Allow a speed above [`crate::limits::MAX_SPEED_MPS`] (`--allow-extreme`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_extreme: bool,
}

fn default_climb() -> f64 {
    0.015
}
fn default_lift() -> f64 {
    0.05
}

impl Default for LimitSpec {
    fn default() -> Self {
        LimitSpec {
            flange_climb_lateral_m: default_climb(),
            lift_off_duration_s: default_lift(),
            allow_extreme: false,
        }
    }
}

impl Scenario {
    /// Parses and validates a scenario; `source_name` is used in messages.
    pub fn from_toml_str(text: &str, source_name: &str) -> SimResult<Scenario> {
        Scenario::from_toml_str_allowing(text, source_name, false)
    }

    /// [`Scenario::from_toml_str`]; with `allow_extreme` (`--allow-extreme`)
    /// `limits.allow_extreme` is set before the scenario is validated.
    pub fn from_toml_str_allowing(
        text: &str,
        source_name: &str,
        allow_extreme: bool,
    ) -> SimResult<Scenario> {
        let parse_error = |e: toml::de::Error| SimError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string().trim_end().to_string(),
        };
        let mut s: Scenario = toml::from_str(text).map_err(parse_error)?;
        // Without `time_step_s` the step is the track model's default.
        let table: toml::Table = toml::from_str(text).map_err(parse_error)?;
        if !table.contains_key("time_step_s") {
            s.time_step_s = s.track.model.default_time_step_s();
        }
        s.limits.allow_extreme |= allow_extreme;
        s.validate(source_name)?;
        Ok(s)
    }

    /// The embedded default scenario.
    pub fn default_scenario() -> Scenario {
        Scenario::from_toml_str(DEFAULT_SCENARIO, "built-in scenario \"default\"")
            .expect("the embedded default scenario is valid (tested)")
    }

    /// The embedded realistic scenario ([`REALISTIC_SCENARIO`]).
    pub fn realistic_scenario() -> Scenario {
        Scenario::from_toml_str(REALISTIC_SCENARIO, "built-in scenario \"realistic\"")
            .expect("the embedded realistic scenario is valid (tested)")
    }

    /// `default`, a name of [`BUILTIN_SCENARIOS`] or a scenario file path.
    pub fn load(name_or_path: &str) -> SimResult<Scenario> {
        Scenario::load_allowing(name_or_path, false)
    }

    /// [`Scenario::load`]; with `allow_extreme` (`--allow-extreme`) the speed
    /// limit [`crate::limits::MAX_SPEED_MPS`] is lifted.
    pub fn load_allowing(name_or_path: &str, allow_extreme: bool) -> SimResult<Scenario> {
        if name_or_path == "default" {
            let mut s = Scenario::default_scenario();
            s.limits.allow_extreme |= allow_extreme;
            return Ok(s);
        }
        if let Some((name, text)) = BUILTIN_SCENARIOS.iter().find(|(n, _)| *n == name_or_path) {
            let mut s = Scenario::from_toml_str(text, &format!("built-in scenario {name:?}"))?;
            s.limits.allow_extreme |= allow_extreme;
            return Ok(s);
        }
        let text = track_data::input_file::read_text_capped(
            std::path::Path::new(name_or_path),
            track_data::input_file::MAX_TOML_BYTES,
        )
        .map_err(|e| SimError::Io {
            path: name_or_path.to_string(),
            message: e.to_string(),
        })?;
        Scenario::from_toml_str_allowing(&text, name_or_path, allow_extreme)
    }

    /// Serialises the scenario as run (for the manifest).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a scenario always serialises")
    }

    /// Number of time steps per output sample.
    pub fn decimation(&self) -> usize {
        (1.0 / (self.time_step_s * self.output_rate_hz)).round() as usize
    }

    /// Number of time steps of the run.
    pub fn step_count(&self) -> usize {
        (self.duration_s / self.time_step_s).round() as usize
    }

    /// Checks every field.
    pub fn validate(&self, src: &str) -> SimResult<()> {
        let bad = |field: &str, msg: String| Err(SimError::invalid(src, field, msg));
        let pos = |field: &str, v: f64| -> SimResult<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(
                    src,
                    field,
                    format!("must be a finite number > 0, got {v}"),
                ))
            }
        };
        if self.vehicle.trim().is_empty() {
            return bad("vehicle", "must name a built-in vehicle or a file".into());
        }
        pos("speed_mps", self.speed_mps)?;
        pos("duration_s", self.duration_s)?;
        pos("time_step_s", self.time_step_s)?;
        pos("output_rate_hz", self.output_rate_hz)?;
        use crate::limits::{self, at_least, at_most};
        at_least(
            src,
            "speed_mps",
            self.speed_mps,
            limits::MIN_SPEED_MPS,
            "m/s",
            "the creepages divide by the speed",
        )?;
        at_least(
            src,
            "time_step_s",
            self.time_step_s,
            limits::MIN_TIME_STEP_S,
            "s",
            "a finer step only adds cost",
        )?;
        if !self.limits.allow_extreme {
            at_most(
                src,
                "speed_mps",
                self.speed_mps,
                limits::MAX_SPEED_MPS,
                "m/s",
                "above the rail speed record; --allow-extreme or `[limits] allow_extreme = true` lifts it",
            )?;
        }
        at_most(
            src,
            "duration_s",
            self.duration_s / self.time_step_s,
            limits::MAX_STEPS,
            "time steps",
            "duration_s / time_step_s",
        )?;
        if self.time_step_s > 1e-3 {
            return bad(
                "time_step_s",
                format!(
                    "{} s is too coarse for wheel/rail contact (at most 1e-3 s)",
                    self.time_step_s
                ),
            );
        }
        let ratio = 1.0 / (self.time_step_s * self.output_rate_hz);
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
            return bad(
                "output_rate_hz",
                format!(
                    "1/time_step_s = {} Hz must be an integer multiple (≥ 1) of the output rate {} Hz",
                    1.0 / self.time_step_s,
                    self.output_rate_hz
                ),
            );
        }
        at_most(
            src,
            "output_rate_hz",
            self.decimation() as f64,
            limits::MAX_DECIMATION as f64,
            "time steps per output sample",
            "the anti-alias filter holds 27.5 × that many steps of every channel",
        )?;
        if self.step_count() < 1 {
            return bad("duration_s", "shorter than one time step".into());
        }
        // The zero-delay anti-alias filter needs its whole window of steps
        // before the first output sample can be written (crate::output).
        let window = crate::output::anti_alias_window_steps(self.decimation());
        if self.step_count() < window {
            return bad(
                "duration_s",
                format!(
                    "{} s is too short to fill the anti-alias filter: at least {} steps = {} s at time_step_s {} s and output_rate_hz {} Hz",
                    limits::show(self.duration_s),
                    window,
                    limits::show(window as f64 * self.time_step_s),
                    limits::show(self.time_step_s),
                    limits::show(self.output_rate_hz)
                ),
            );
        }
        let t = &self.track;
        // The sample spacing of a synthetic or measured track record.
        let check_dx = || -> SimResult<()> {
            if let Some(dx) = t.dx_m {
                pos("track.dx_m", dx)?;
                at_least(
                    src,
                    "track.dx_m",
                    dx,
                    limits::MIN_DX_M,
                    "m",
                    "finer than any track record",
                )?;
            }
            Ok(())
        };
        match t.kind.as_str() {
            "perfect" => {}
            "synthetic" => {
                let spec = self.spectrum(src)?;
                if t.seed.is_none() {
                    return bad("track.seed", "a synthetic track needs a seed".into());
                }
                let band = self.band(spec);
                band.validate()
                    .map_err(|e| SimError::invalid(src, "track.band_m", format!("{e}")))?;
                at_most(
                    src,
                    "track.band_m",
                    band.lambda_max_m / band.lambda_min_m,
                    limits::MAX_BAND_RATIO,
                    "(λ_max/λ_min)",
                    "wider than any track spectrum",
                )?;
                check_dx()?;
                self.check_synthesis_work(src, band)?;
            }
            "measured" => {
                if t.file.is_none() {
                    return bad("track.file", "a measured track needs a CSV file".into());
                }
                check_dx()?;
            }
            k => {
                return bad(
                    "track.kind",
                    format!("{k:?}: expected perfect, synthetic or measured"),
                );
            }
        }
        match t.model {
            TrackModelKind::Rigid => {
                if t.parameters.is_some() {
                    return bad(
                        "track.parameters",
                        "a rigid track has no parameter set (set track.model = \"co-moving\")"
                            .into(),
                    );
                }
            }
            TrackModelKind::CoMoving => {
                let Some(p) = t.parameters.as_deref() else {
                    return bad(
                        "track.parameters",
                        "a co-moving track needs a parameter set: slab-crts2, ballasted-zhai or a TOML file".into(),
                    );
                };
                crate::track::parameters::TrackParameters::load(p)?;
            }
            TrackModelKind::DiscreteBeam => {
                return bad(
                    "track.model",
                    "\"discrete-beam\" is not available yet: expected rigid or co-moving".into(),
                );
            }
        }
        if !(t.fade_in_m.is_finite() && t.fade_in_m >= 0.0) {
            return bad(
                "track.fade_in_m",
                format!("must be ≥ 0 m, got {}", t.fade_in_m),
            );
        }
        self.contact.validate(src)?;
        if !self.initial.lateral_offset_m.is_finite() || self.initial.lateral_offset_m.abs() > 0.02
        {
            return bad(
                "initial.lateral_offset_m",
                format!(
                    "must lie within ±0.02 m, got {}",
                    self.initial.lateral_offset_m
                ),
            );
        }
        if let Some(l) = &self.line {
            if !(l.start_m.is_finite() && l.start_m >= 0.0) {
                return bad("line.start_m", format!("must be ≥ 0 m, got {}", l.start_m));
            }
            l.load(src)?;
        }
        pos(
            "limits.flange_climb_lateral_m",
            self.limits.flange_climb_lateral_m,
        )?;
        pos(
            "limits.lift_off_duration_s",
            self.limits.lift_off_duration_s,
        )?;
        Ok(())
    }

    /// The samples and cosine terms the synthetic track implies, before it is
    /// synthesised: the track covers the run (speed × duration plus at most
    /// [`TRACK_MARGIN_M`] for the vehicle and the run-in) and at least λ_max.
    fn check_synthesis_work(&self, src: &str, band: WavelengthBand) -> SimResult<()> {
        use crate::limits::{self, at_most};
        let dx = self.track.dx_m.unwrap_or(band.lambda_min_m / 8.0);
        let length = (self.speed_mps * self.duration_s + TRACK_MARGIN_M).max(band.lambda_max_m);
        let samples = length / dx + 1.0;
        at_most(
            src,
            "track.dx_m",
            samples,
            track_data::synthesis::MAX_SAMPLES as f64,
            "samples",
            "track length / dx",
        )?;
        let (f_lo, f_hi) = band.frequency_range();
        let cosines = (samples * dx * (f_hi - f_lo)).clamp(
            track_data::synthesis::MIN_COSINES as f64,
            track_data::synthesis::MAX_COSINES as f64,
        );
        at_most(
            src,
            "track.band_m",
            samples * cosines,
            limits::MAX_SYNTHESIS_TERMS,
            "cosine terms × samples",
            "the synthesis work of the band over the run's track length",
        )
    }

    /// Whether the measured `track` reaches `x_needed_m` (where the front
    /// wheelset is at the end of the run; the track origin is under the rear
    /// wheelset at t = 0): `Ok(None)` if so, an error if not, or with
    /// `track.allow_short` the warning the run's manifest carries.
    pub fn check_track_coverage(
        &self,
        track: &TrackIrregularity,
        x_needed_m: f64,
    ) -> SimResult<Option<String>> {
        let end = track.x_m(track.len().saturating_sub(1));
        if end >= x_needed_m {
            return Ok(None);
        }
        let file = self.track.file.as_deref().unwrap_or("");
        let what = format!(
            "the measured track {file} ends at x = {end:.1} m, but the run reaches x = {x_needed_m:.1} m ({:.1} m short)",
            x_needed_m - end
        );
        if self.track.allow_short {
            Ok(Some(format!("{what}: held at its end values beyond")))
        } else {
            Err(SimError::invalid(
                "scenario",
                "track.file",
                format!(
                    "{what}; shorten duration_s, or set track.allow_short = true (--allow-short-track) to hold its end values"
                ),
            ))
        }
    }

    /// The wavelength band a synthetic track is synthesised in (`track.band_m`,
    /// or the spectrum's default band); `None` for perfect and measured track
    /// (a measured file's content has no declared band).
    pub fn synthetic_band(&self) -> Option<WavelengthBand> {
        if self.track.kind != "synthetic" {
            return None;
        }
        Some(self.band(self.spectrum("scenario").ok()?))
    }

    /// The synthetic track's spectrum (`track.spectrum`); `src` names the
    /// scenario in the error.
    fn spectrum(&self, src: &str) -> SimResult<Spectrum> {
        self.track
            .spectrum
            .as_deref()
            .unwrap_or("")
            .parse()
            .map_err(|e| SimError::invalid(src, "track.spectrum", format!("{e}")))
    }

    fn band(&self, spec: Spectrum) -> WavelengthBand {
        match self.track.band_m {
            Some([lo, hi]) => WavelengthBand {
                lambda_min_m: lo,
                lambda_max_m: hi,
            },
            None => spec.default_band(),
        }
    }

    /// The track irregularities covering [0, length_m] of track (None for perfect track).
    pub fn irregularities(&self, length_m: f64) -> SimResult<Option<TrackIrregularity>> {
        let t = &self.track;
        match t.kind.as_str() {
            "synthetic" => {
                let spec = self.spectrum("scenario")?;
                let band = self.band(spec);
                let mut o = SynthesisOptions::new(
                    spec,
                    length_m.max(band.lambda_max_m),
                    t.dx_m.unwrap_or(band.lambda_min_m / 8.0),
                    t.seed.unwrap_or(0),
                );
                o.band = band;
                Ok(Some(synthesize(&o)?))
            }
            "measured" => {
                let f = t.file.as_deref().unwrap_or("");
                Ok(Some(track_data::measured::read_measured_csv(
                    std::path::Path::new(f),
                    t.dx_m,
                )?))
            }
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scenario_is_the_crh380a_at_70_mps_on_china_hsr_track() {
        let s = Scenario::default_scenario();
        assert_eq!(s.vehicle, "crh380a");
        assert_eq!(s.speed_mps, 70.0);
        assert_eq!(s.duration_s, 10.0);
        assert_eq!(s.time_step_s, 1e-4);
        assert_eq!(s.output_rate_hz, 2000.0);
        assert_eq!(s.track.spectrum.as_deref(), Some("china-hsr"));
        assert_eq!(s.track.band_m, Some([2.0, 200.0]));
        assert_eq!(s.track.seed, Some(1));
        assert_eq!(s.decimation(), 5);
        assert_eq!(s.step_count(), 100_000);
        let band = s.synthetic_band().expect("synthetic track");
        assert_eq!((band.lambda_min_m, band.lambda_max_m), (2.0, 200.0));
        let mut perfect = s.clone();
        perfect.track.kind = "perfect".into();
        assert!(perfect.synthetic_band().is_none());
    }

    #[test]
    fn inputs_that_size_the_work_are_bounded_before_anything_is_allocated() {
        let with = |from: &str, to: &str| {
            let t = DEFAULT_SCENARIO.replace(from, to);
            assert_ne!(t, DEFAULT_SCENARIO, "{from:?} is in the default scenario");
            Scenario::from_toml_str(&t, "test.toml")
        };
        let err = |from: &str, to: &str| with(from, to).unwrap_err().to_string();
        for dt in ["1e-300", "5e-324", "1e-104", "1e-8"] {
            let e = err("time_step_s = 1e-4", &format!("time_step_s = {dt}"));
            assert!(e.contains("time_step_s") && e.contains("1e-7"), "{e}");
            assert!(e.len() < 300, "short message: {e}");
        }
        let e = err("speed_mps = 70.0", "speed_mps = 555.0");
        assert!(
            e.contains("speed_mps") && e.contains("555") && e.contains("200"),
            "{e}"
        );
        let t = format!("{DEFAULT_SCENARIO}\n[limits]\nallow_extreme = true\n")
            .replace("speed_mps = 70.0", "speed_mps = 555.0");
        let s = Scenario::from_toml_str(&t, "test.toml").unwrap();
        assert!(s.limits.allow_extreme && s.speed_mps == 555.0);
        assert!(s.to_json().to_string().contains("allow_extreme"));
        // Not set: not written (the manifests of ordinary runs are unchanged).
        let json = Scenario::default_scenario().to_json().to_string();
        assert!(!json.contains("allow_extreme"), "{json}");
        let e = err("band_m = [2.0, 200.0]", "band_m = [2.0, 200000.0]");
        assert!(e.contains("track.band_m") && e.contains("100000"), "{e}");
        let e = err("duration_s = 10.0", "duration_s = 6000.0");
        assert!(
            e.contains("track.band_m") && e.contains("cosine terms"),
            "{e}"
        );
        let e = err("dx_m = 0.25", "dx_m = 1e-9");
        assert!(e.contains("track.dx_m") && e.contains("1e-9"), "{e}");
        let e = err("dx_m = 0.25", "dx_m = 1e-6");
        assert!(e.contains("track.dx_m") && e.contains("samples"), "{e}");
        let e = err("duration_s = 10.0", "duration_s = 0.002");
        assert!(
            e.contains("duration_s") && e.contains("anti-alias") && e.contains("139 steps"),
            "{e}"
        );
        let e = err("duration_s = 10.0", "duration_s = 1e300");
        assert!(e.contains("duration_s") && e.contains("time steps"), "{e}");
        let e = err("output_rate_hz = 2000.0", "output_rate_hz = 1.0");
        assert!(e.contains("output_rate_hz") && e.contains("10000"), "{e}");
        with("duration_s = 10.0", "duration_s = 3600.0").unwrap();
        // Just inside every limit is accepted.
        with("duration_s = 10.0", "duration_s = 0.0139").unwrap();
        with("speed_mps = 70.0", "speed_mps = 200.0").unwrap();
    }

    #[test]
    fn bad_scenarios_name_the_field() {
        let with = |from: &str, to: &str| {
            Scenario::from_toml_str(&DEFAULT_SCENARIO.replace(from, to), "test.toml")
                .unwrap_err()
                .to_string()
        };
        let e = with("output_rate_hz = 2000.0", "output_rate_hz = 3000.0");
        assert!(
            e.contains("test.toml") && e.contains("output_rate_hz"),
            "{e}"
        );
        let e = with("speed_mps = 70.0", "speed_mps = -1.0");
        assert!(e.contains("speed_mps") && e.contains("-1"), "{e}");
        let e = with("creep_law = \"she\"", "creep_law = \"magic\"");
        assert!(
            e.contains("contact.creep_law") && e.contains("magic"),
            "{e}"
        );
        let e = with("spectrum = \"china-hsr\"", "spectrum = \"moon\"");
        assert!(e.contains("track.spectrum"), "{e}");
        let e = with("seed = 1", "seed = 1\ncolour = 3");
        assert!(e.contains("colour") && e.contains("line"), "{e}");
        let e = with("lateral_offset_m = 0.0", "lateral_offset_m = 0.5");
        assert!(e.contains("initial.lateral_offset_m"), "{e}");
        let e = with("friction = 0.4", "friction = 0.4\npoisson = 0.7");
        assert!(e.contains("contact.poisson") && e.contains("0.7"), "{e}");
        let e = with("friction = 0.4", "friction = 0.4\nshear_modulus_pa = 0.0");
        assert!(e.contains("contact.shear_modulus_pa"), "{e}");
        let e = with(
            "fade_in_m = 20.0",
            "fade_in_m = 20.0\nmodel = \"discrete-beam\"",
        );
        assert!(
            e.contains("track.model") && e.contains("not available"),
            "{e}"
        );
        let e = with(
            "fade_in_m = 20.0",
            "fade_in_m = 20.0\nmodel = \"co-moving\"",
        );
        assert!(e.contains("track.parameters"), "{e}");
        let e = with("fade_in_m = 20.0", "fade_in_m = 20.0\nmodel = \"springy\"");
        assert!(e.contains("springy") && e.contains("co-moving"), "{e}");
    }

    #[test]
    fn the_default_time_step_follows_the_track_model() {
        let flex = DEFAULT_SCENARIO
            .replace("time_step_s = 1e-4\n", "")
            .replace(
                "fade_in_m = 20.0",
                "fade_in_m = 20.0\nmodel = \"co-moving\"\nparameters = \"slab-crts2\"",
            );
        let s = Scenario::from_toml_str(&flex, "flex.toml").unwrap();
        assert_eq!(
            s.time_step_s,
            TrackModelKind::CoMoving.default_time_step_s()
        );
        let rigid = DEFAULT_SCENARIO.replace("time_step_s = 1e-4\n", "");
        let s = Scenario::from_toml_str(&rigid, "rigid.toml").unwrap();
        assert_eq!(s.time_step_s, 1e-4);
    }
}
