//! The closed-loop cases: the default identification and the reference
//! study's two cases.
//!
//! * `default`: the realistic truth (the embedded `realistic` scenario, rung
//!   T2 of the realism ladder [`super::ladder`]: co-moving flexible track,
//!   ISO 3095 rail roughness, welds), `paper33` twin, axle-box, bogie-frame
//!   and car-body accelerometers (all axes), every wheelset's Q per wheel,
//!   P = Q_L + Q_R and H.
//! * `ideal`: the same identification with the `paper27` twin on the ideal
//!   truth (the embedded `default` scenario, rung T0: rigid straight track,
//!   2–200 m geometry).
//! * `lab` (laboratory-style virtual sensing): `vertical16` twin (the study's
//!   `vertical10` plus bogie and wheelset longitudinal motion, see
//!   **Bogie pitch** below); measured are
//!   the vertical accelerations ([`LAB_SENSORS`]) of the car body (`cb1`,
//!   `cb2`), both bogie frames at their CG (`bf1`, `bf2`) and at both ends on
//!   the frame centreline above the axles (`bf1a`, `bf1b`, `bf2a`, `bf2b`, group
//!   `bogie_end`, as a test rig fits them: with one sensor per frame its pitch
//!   is not measured and the frame's two wheelsets cannot be told apart, P3/P4
//!   γ 0.72), and the first wheelset's axle boxes (`ab1L`, `ab1R`; in
//!   the vertical sets both read the wheelset's vertical motion); the wheelset
//!   vertical forces are identified (per-wheel forces merge into P, since
//!   the twin has no roll) and the fourth wheelset's axle-box vertical
//!   acceleration is reconstructed and compared with the simulated one (the
//!   study reached γ = 0.9756). summary.json lists the sensor items
//!   (`sensors`) and the resolved channels (`sensor_channels`).
//!
//!   **Force prior.** The wheelset forces are not white: the track excites
//!   them in a band (2–200 m wavelengths, 0.35–35 Hz at 70 m/s), and the
//!   fourth axle box's acceleration (61 % of its power at 20–40 Hz) depends on
//!   P4 in that band, which only the bogie frame sees. The white Tikhonov
//!   prior (L-curve λ) both shrinks that band and lets noise through above it
//!   (ab4 γ 0.963). The lab case therefore re-identifies with an
//!   autoregressive prior ([`super::force_prior`], [`lab_force_prior`]): each
//!   P is an AR([`LAB_AR_ORDER`]) process fitted by Yule–Walker to the white
//!   identification (empirical Bayes), appended as shaping-filter states to
//!   the sampled twin, and the factor on the innovations' prior is chosen by
//!   leave-out cross-validation: the measured first axle box (`ab1L`,
//!   `ab1R`) is left out and predicted from the other sensors — the measured
//!   counterpart of the virtual fourth axle box — on the same 2 s central
//!   window as the L-curve. Measured at 5 % noise on the default scenario
//!   (noise seeds 1, 2, 3): ab4 γ 0.9754, 0.9756 (0.97557), 0.9751 (white
//!   prior 0.963), P1–P4 γ 0.983–0.994 (white 0.969–0.992). The limit is the
//!   twin, not the prior: the same AR prior fitted to the *true* forces gives
//!   at best 0.976, and the linear twin driven by the true forces reproduces
//!   ab4 with γ 0.991 and the bogie-frame end sensors with γ 0.981–0.987
//!   (the mismatch, 1.3–1.9 % of their power at 10–20 Hz, bogie pitch, is
//!   ten times the in-band sensor noise). (These figures are for the
//!   `vertical10` twin; see **Bogie pitch**.) summary.json records the AR models,
//!   the cross-validation curve and the chosen factor
//!   (`identification.force_prior`, `lambda.choice` = `leave-out
//!   cross-validation`); no ±σ bands are computed with this prior.
//!
//!   **Scoring band.** The lab case scores truth and estimate alike after a
//!   zero-phase low-pass at the upper edge of the band the synthetic track
//!   excites, V/λ_min ([`Case::score_band_limit_hz`]: 35 Hz by default), as
//!   the scoring rules allow for a filter written in the summary (`filter`, with
//!   the unfiltered values in `gamma_unfiltered`). ab4 γ 0.9786 / 0.9782 /
//!   0.9781 (noise seeds 1, 2, 3), 0.9749 with track seed 2 (`vertical10`).
//!
//!   **Bogie pitch.** The `vertical10` twin holds bogies and wheelsets
//!   longitudinally. The simulator does not: the car body is held at constant
//!   speed, but a free-rolling wheelset meets no longitudinal resistance from
//!   the track beyond the spin-up creep force −(I_y/r₀²)ẍ (measured on a run:
//!   the creep force Fx is 0.36 of m·ẍ in 10–20 Hz, I_y/(m r₀²) = 0.359), so
//!   bogie frame and wheelsets surge on the yaw dampers' series stiffness,
//!   and the yaw dampers, 0.29 m above the frame CG, couple that surge to the
//!   frame pitch (undamped ≈ 13.5 Hz). Driven by the true forces, the `vertical10` twin
//!   reproduces the frame-end sensors with γ 0.981–0.987; with the yaw
//!   dampers moved to the frame CG height in both models the pitch γ is
//!   0.9993, so the coupling is the cause (the primary dampers' nonlinearity
//!   is not: with linear primary dampers in the simulator it stays 0.984).
//!   `vertical16` adds those DOFs (wheelset mass m + I_y/r₀²,
//!   [`vehicle_models::assembly::wheelset_longitudinal_mass`]): frame-end γ
//!   0.9959–0.9968 with the simulator's nonlinear dampers, 0.9998 with
//!   linear ones. Lab case ab4 γ (5 % noise, noise seed 1, track seeds 1–4,
//!   with the default dummy displacements): 0.9907, 0.9912, 0.9920, 0.9939
//!   band-limited (unfiltered 0.9878, 0.9886, 0.9892, 0.9891; without dummies
//!   0.9913 / 0.9885 on track seed 1), P1–P4 0.991–0.999.
//! * `highspeed`: `paper27` twin at the scenario's speed (70 m/s by default)
//!   with the axle-box accelerations as the only measurements; the third
//!   wheelset's vertical and lateral forces are the study's comparison (it
//!   reached γ 0.6984 and 0.6235 against SIMPACK), all wheelsets are scored.

use anyhow::{Result, bail};
use vehicle_models::{DofSet, SensorGroup};

use super::identify::{ForcePrior, IdentifySettings, MethodName, SensorItem, SensorList};

/// The lab case's measured channels: car body (both sensors), both bogie
/// frames at their CG and at both ends above the axles (group `bogie_end`, so
/// each frame's pitch is measured and its two wheelsets can be told apart),
/// and the first wheelset's axle boxes, all vertical.
pub const LAB_SENSORS: &str = "carbody.z,bogie.z,bogie_end.z,ab1L.z,ab1R.z";

/// [`LAB_SENSORS`] as a sensor list.
pub fn lab_sensors() -> SensorList {
    let item = |what: &str| SensorItem {
        what: what.to_string(),
        axes: Some("z".to_string()),
    };
    SensorList(
        ["carbody", "bogie", "bogie_end", "ab1L", "ab1R"]
            .map(item)
            .to_vec(),
    )
}

/// AR order of the lab case's force prior ([`lab_force_prior`]).
pub const LAB_AR_ORDER: usize = 8;

/// The lab case's force prior: AR([`LAB_AR_ORDER`]) per wheelset force,
/// fitted to the white identification, its factor chosen by leaving out the
/// measured axle boxes of the first wheelset (`ab1L`, `ab1R`) and predicting
/// them — the measured counterpart of the virtual fourth axle box — over
/// factors 0.1…10⁴ of `diag(1/σ_w²)`.
pub fn lab_force_prior() -> ForcePrior {
    ForcePrior::Autoregressive {
        order: LAB_AR_ORDER,
        held_out: vec!["acc_ab1L_z_mps2".into(), "acc_ab1R_z_mps2".into()],
        cv_grid: (0.1, 1e4, 11),
    }
}

/// The names of the closed-loop cases ([`Case::parse`]).
pub const CASE_NAMES: [&str; 4] = ["default", "ideal", "lab", "highspeed"];

/// A closed-loop case.
#[derive(Debug, Clone, PartialEq)]
pub enum Case {
    /// The default identification, with its options.
    Default {
        /// DOF set.
        dofs: DofSet,
        /// Sensor list.
        sensors: SensorList,
        /// Method.
        method: MethodName,
    },
    /// The default identification on the ideal truth (rung T0 of the
    /// realism ladder: rigid straight track, the embedded `default`
    /// scenario), with its options.
    Ideal {
        /// DOF set.
        dofs: DofSet,
        /// Sensor list.
        sensors: SensorList,
        /// Method.
        method: MethodName,
    },
    /// Laboratory-style virtual sensing.
    Lab,
    /// High-speed application.
    Highspeed,
}

impl Case {
    /// `default`, `ideal`, `lab` or `highspeed` (the default and ideal cases
    /// with the given options).
    pub fn parse(
        name: &str,
        dofs: DofSet,
        sensors: SensorList,
        method: MethodName,
    ) -> Result<Case> {
        Ok(match name {
            "default" => Case::Default {
                dofs,
                sensors,
                method,
            },
            "ideal" => Case::Ideal {
                dofs,
                sensors,
                method,
            },
            "lab" => Case::Lab,
            "highspeed" => Case::Highspeed,
            _ => bail!("unknown case {name:?}: expected default, ideal, lab or highspeed"),
        })
    }

    /// Name in the summary.
    pub fn name(&self) -> &'static str {
        match self {
            Case::Default { .. } => "default",
            Case::Ideal { .. } => "ideal",
            Case::Lab => "lab",
            Case::Highspeed => "highspeed",
        }
    }

    /// The identification settings of the case.
    pub fn identify_settings(&self) -> IdentifySettings {
        match self {
            Case::Default {
                dofs,
                sensors,
                method,
            }
            | Case::Ideal {
                dofs,
                sensors,
                method,
            } => {
                let mut s = IdentifySettings::default_for(*dofs);
                s.sensors = sensors.clone();
                s.method = *method;
                s
            }
            Case::Lab => {
                let mut s = IdentifySettings::default_for(DofSet::Vertical16);
                s.sensors = lab_sensors();
                s.force_prior = lab_force_prior();
                s
            }
            Case::Highspeed => {
                let mut s = IdentifySettings::default_for(DofSet::Paper27);
                s.sensors = SensorList::groups(&[SensorGroup::Axlebox]);
                s
            }
        }
    }

    /// Reconstructed outputs scored against the simulated sensors (virtual
    /// sensing): (score name, the sensor channels averaged). The lab case
    /// scores the physical channels a field test measures, each axle box of
    /// the fourth wheelset on each side (`acc_ab4L_z_mps2`, `acc_ab4R_z_mps2`),
    /// and beside them, under its own name `acc_ab4_z_mps2`, the mean of the
    /// two sides: the vertical twins have no wheelset roll, so that mean is
    /// all they can predict.
    pub fn virtual_channels(&self) -> Vec<(String, Vec<String>)> {
        match self {
            Case::Lab => vec![
                (
                    "acc_ab4_z_mps2".into(),
                    vec!["acc_ab4L_z_mps2".into(), "acc_ab4R_z_mps2".into()],
                ),
                ("acc_ab4L_z_mps2".into(), vec!["acc_ab4L_z_mps2".into()]),
                ("acc_ab4R_z_mps2".into(), vec!["acc_ab4R_z_mps2".into()]),
            ],
            _ => Vec::new(),
        }
    }

    /// The band limit the case scores with (Hz), applied identically to truth
    /// and estimate ([`super::closed_loop::ScoreFilter`]): the lab case
    /// compares signals whose only excitation is the track, so it scores
    /// within the band a synthetic track excites, up to V/λ_min
    /// ([`super::band_limit::excitation_upper_frequency_hz`]; 35 Hz for the
    /// default 2–200 m band at 70 m/s). `None` (unfiltered) for the other
    /// cases and for perfect or measured track.
    pub fn score_band_limit_hz(&self, scenario: &sim::scenario::Scenario) -> Option<f64> {
        match self {
            Case::Lab => scenario.synthetic_band().map(|b| {
                super::band_limit::excitation_upper_frequency_hz(scenario.speed_mps, b.lambda_min_m)
            }),
            _ => None,
        }
    }

    /// A one-line description for the summary.
    pub fn note(&self) -> Option<&'static str> {
        match self {
            Case::Default { .. } => None,
            Case::Ideal { .. } => Some(
                "ideal truth: rung T0 of the realism ladder (rigid straight track, 2-200 m geometry); the default case runs the realistic truth",
            ),
            Case::Lab => Some(
                "laboratory-style virtual sensing: vertical16 twin (vertical10 + bogie and wheelset longitudinal), car-body (cb1, cb2) + bogie-frame CG (bf1, bf2) and ends above the axles (bf1a, bf1b, bf2a, bf2b) + first axle box (ab1L, ab1R) vertical accelerations measured, fourth axle box vertical acceleration reconstructed (study: gamma 0.9756)",
            ),
            Case::Highspeed => Some(
                "high-speed application: paper27 twin, axle-box accelerations only; third wheelset vertical and lateral forces are the study's comparison (study vs SIMPACK: gamma 0.6984 vertical, 0.6235 lateral)",
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lab_sensor_list_reads_as_its_written_form() {
        assert_eq!(lab_sensors().to_string(), LAB_SENSORS);
        assert_eq!(LAB_SENSORS.parse::<SensorList>().unwrap(), lab_sensors());
    }
}
