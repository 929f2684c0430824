//! The rungs of the realism ladder: each one adds one kind of realism to the
//! truth of the rung before it (docs/track.md §7).
//!
//! | rung | truth | what it adds |
//! |---|---|---|
//! | T0 | rigid straight track, 2–200 m geometry (the embedded `default` scenario) | — |
//! | T1 | co-moving flexible track `slab-crts2` (docs/track.md §1.1) | the P2 band, no undamped Hertz line |
//! | T2 | rail roughness EN ISO 3095 (λ 5 mm – 2 m) and a weld every 100 m | short waves and impacts |
//! | T2b | T2 with the CNOSSOS-EU average-network roughness instead | a rougher network |
//! | T3 | T2b plus a 20th-order polygon (20 µm) on `w1L` and a 40 mm flat on `w4R` | wheel out-of-roundness |
//! | T4 | T3 entering a curve: the end of a cubic-parabola transition and the R 7000 m, 175 mm cant curve of the `beijing-tianjin-like` line ([`curve_entry`]) | quasi-static curving |
//! | T5 | T4 recorded by the field accelerometer chain (`sim::accelerometer`, `iepe-field`) | IEPE band limit and phase, misalignment, cross-axis, scale, bias, drift, ADC, a dropout |
//! | T6 | T5 with the truth vehicle's parameters drawn off the twin's ([`super::mismatch`]) | the twin mismatch a user has |
//!
//! Every rung runs at the base scenario's speed and duration, with the time
//! step the track model needs (`TrackModelKind::default_time_step_s`: 1e-4 s
//! rigid, 1e-5 s co-moving). Every random draw of a ladder seed `s` uses `s`
//! itself as its seed, the same for every method: track geometry
//! (`track.seed`), rail roughness (`track.roughness.seed`, whose rails draw
//! from splitmix64(2s) and splitmix64(2s + 1)), the white sensor noise
//! (ChaCha20 streams 1 + channel), the field chain (streams from 10 001 on,
//! `sim::accelerometer`) and the mismatch (stream 0, [`super::mismatch`]).
//! Seed 1's T0 is therefore exactly the default closed loop's truth and
//! noise.

use sim::scenario::{LineRef, Scenario};
use sim::track::TrackModelKind;
use sim::track::roughness::{RoughnessSpec, WeldsSpec, WheelDefectKind, WheelDefectSpec};

/// A rung of the ladder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Rung {
    /// Rigid straight track, 2–200 m geometry.
    T0,
    /// Co-moving flexible track.
    T1,
    /// + EN ISO 3095 rail roughness and welds.
    T2,
    /// T2 with the CNOSSOS-EU average-network roughness.
    T2b,
    /// + wheel out-of-roundness (polygon and flat).
    T3,
    /// + curve with cant.
    T4,
    /// + field accelerometer chain.
    T5,
    /// + twin mismatch.
    T6,
}

/// Which way the sensors are recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorModel {
    /// Ideal accelerometers plus white noise.
    Ideal,
    /// The field IEPE chain after the white noise.
    Field,
}

/// A rung's name (`T0` …) and what it adds, for tables and the report.
impl Rung {
    /// Every rung, in ladder order.
    pub const ALL: [Rung; 8] = [
        Rung::T0,
        Rung::T1,
        Rung::T2,
        Rung::T2b,
        Rung::T3,
        Rung::T4,
        Rung::T5,
        Rung::T6,
    ];

    /// `T0`, `T1`, `T2`, `T2b`, …
    pub fn name(self) -> &'static str {
        match self {
            Rung::T0 => "T0",
            Rung::T1 => "T1",
            Rung::T2 => "T2",
            Rung::T2b => "T2b",
            Rung::T3 => "T3",
            Rung::T4 => "T4",
            Rung::T5 => "T5",
            Rung::T6 => "T6",
        }
    }

    /// Parses a rung name (case-insensitive).
    pub fn parse(s: &str) -> Option<Rung> {
        Rung::ALL
            .into_iter()
            .find(|r| r.name().eq_ignore_ascii_case(s.trim()))
    }

    /// Position on the ladder's axis (T2b shares T2's place + ½).
    pub fn position(self) -> f64 {
        match self {
            Rung::T0 => 0.0,
            Rung::T1 => 1.0,
            Rung::T2 => 2.0,
            Rung::T2b => 2.5,
            Rung::T3 => 3.0,
            Rung::T4 => 4.0,
            Rung::T5 => 5.0,
            Rung::T6 => 6.0,
        }
    }

    /// One line on what the rung's truth is.
    pub fn description(self) -> &'static str {
        match self {
            Rung::T0 => "rigid straight track, 2-200 m geometry (China HSR spectrum)",
            Rung::T1 => "T0 on the co-moving flexible track slab-crts2",
            Rung::T2 => "T1 + EN ISO 3095 rail roughness (5 mm - 2 m) + a weld every 100 m",
            Rung::T2b => "T2 with the CNOSSOS-EU average-network rail roughness",
            Rung::T3 => "T2b + 20th-order polygon (20 um) on w1L + 40 mm flat on w4R",
            Rung::T4 => {
                "T3 entering a curve: transition to R 7000 m, 175 mm cant (beijing-tianjin-like line from s = 1720 m)"
            }
            Rung::T5 => "T4 recorded by the field IEPE accelerometer chain",
            Rung::T6 => "T5 with the truth vehicle's parameters drawn off the twin's",
        }
    }

    /// The sensor model of the rung.
    pub fn sensor_model(self) -> SensorModel {
        if self >= Rung::T5 {
            SensorModel::Field
        } else {
            SensorModel::Ideal
        }
    }

    /// Whether the truth vehicle differs from the twin's.
    pub fn mismatched(self) -> bool {
        self == Rung::T6
    }

    /// The rung's scenario on `base` (the T0 scenario: vehicle, speed,
    /// duration, geometry) for ladder seed `seed`, or the reason the rung cannot
    /// run in this build.
    pub fn scenario(self, base: &Scenario, seed: u64) -> Result<Scenario, String> {
        let mut s = base.clone();
        s.track.seed = Some(seed);
        if self >= Rung::T1 {
            s.track.model = TrackModelKind::CoMoving;
            s.track.parameters = Some("slab-crts2".into());
            s.time_step_s = TrackModelKind::CoMoving.default_time_step_s();
        }
        if self >= Rung::T2 {
            let class = if self == Rung::T2 {
                "iso3095"
            } else {
                "cnossos-average"
            };
            s.track.roughness = Some(RoughnessSpec {
                class: class.into(),
                lambda_min_m: 0.005,
                lambda_max_m: 2.0,
                seed,
            });
            s.track.welds = Some(WeldsSpec {
                spacing_m: Some(100.0),
                first_m: None,
                positions_m: None,
                depth_m: None,
                length_m: None,
                shape: None,
            });
        }
        if self >= Rung::T3 {
            s.wheel_defect = wheel_defects();
        }
        if self >= Rung::T4 && s.line.is_none() {
            s.line = Some(curve_entry());
        }
        Ok(s)
    }
}

/// T4's curve: the built-in `beijing-tianjin-like` line from s = 1720 m, the
/// last 350 m of its first cubic-parabola transition (570 m, to R 7000 m and
/// 175 mm cant) and then the curve itself, so a 10 s run at 70 m/s meets a
/// transition and a curve (docs/track.md §4). A base scenario with its own
/// `[line]` keeps it.
pub fn curve_entry() -> LineRef {
    LineRef {
        name: Some("beijing-tianjin-like".into()),
        file: None,
        start_m: 1720.0,
    }
}

/// T3's wheel out-of-roundness: a 20th-order polygon of 20 µm amplitude on
/// `w1L` (docs/track.md §2.2: dominant orders 10–30 on Chinese EMU wheels
/// [V]; 20th-order amplitudes of 10–50 µm [U], so 20 µm is an assumption, not
/// a measured value) and a 40 mm flat on `w4R` with the worn-flat depth
/// l²/(16 r₀) (an assumed size).
pub fn wheel_defects() -> Vec<WheelDefectSpec> {
    vec![
        WheelDefectSpec {
            wheel: "w1L".into(),
            kind: WheelDefectKind::Polygon,
            order: Some(20),
            amplitude_m: Some(20e-6),
            phase_rad: None,
            length_m: None,
            depth_m: None,
        },
        WheelDefectSpec {
            wheel: "w4R".into(),
            kind: WheelDefectKind::Flat,
            order: None,
            amplitude_m: None,
            phase_rad: None,
            length_m: Some(0.040),
            depth_m: None,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rung_parses_from_its_name_and_the_ladder_is_ordered() {
        for r in Rung::ALL {
            assert_eq!(Rung::parse(r.name()), Some(r));
        }
        assert!(Rung::ALL.windows(2).all(|w| w[0] < w[1]));
        assert!(
            Rung::ALL
                .windows(2)
                .all(|w| w[0].position() < w[1].position())
        );
        assert_eq!(Rung::parse("t9"), None);
    }

    #[test]
    fn each_rung_adds_to_the_scenario_of_the_one_before() {
        let base = Scenario::default_scenario();
        let t0 = Rung::T0.scenario(&base, 1).unwrap();
        assert_eq!(t0, base, "T0 of seed 1 is the default scenario");
        let t1 = Rung::T1.scenario(&base, 1).unwrap();
        assert_eq!(t1.track.model, TrackModelKind::CoMoving);
        assert_eq!(t1.time_step_s, 1e-5);
        let t2 = Rung::T2.scenario(&base, 1).unwrap();
        assert_eq!(t2.track.roughness.as_ref().unwrap().class, "iso3095");
        assert!(t2.track.welds.is_some());
        let t2b = Rung::T2b.scenario(&base, 1).unwrap();
        assert_eq!(
            t2b.track.roughness.as_ref().unwrap().class,
            "cnossos-average"
        );
        let t3 = Rung::T3.scenario(&base, 1).unwrap();
        assert_eq!(t3.wheel_defect.len(), 2);
        let t4 = Rung::T4.scenario(&base, 1).unwrap();
        assert_eq!(t4.line, Some(curve_entry()));
        assert_eq!(Rung::T5.scenario(&base, 1).unwrap(), t4);
        assert_eq!(Rung::T5.sensor_model(), SensorModel::Field);
        assert!(Rung::T6.mismatched() && !Rung::T5.mismatched());
        assert_eq!(
            t2,
            Scenario::realistic_scenario(),
            "the embedded realistic scenario is T2 of seed 1"
        );
        let other = Rung::T2.scenario(&base, 2).unwrap();
        assert_ne!(other.track.seed, t2.track.seed);
        assert_ne!(other.track.roughness, t2.track.roughness);
    }
}
