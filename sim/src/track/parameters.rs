//! Track parameter sets (TOML, one rail, per rail seat): rail beam, fastener
//! spacing, fastener (pad) stiffness and damping, and the support layer under it;
//! the built-in sets `slab-crts2` and `ballasted-zhai` (`sim/data/track/`, each
//! with its source in a comment) or a user's file, validated field by field.
//!
//! From a set: the continuous beam-on-foundation data of [`super::receptance`]
//! and the per-wheel co-moving values ([`CoMovingParameters`]): vertical from the
//! receptance fit of [`super::fit`]; lateral from the low-frequency expansion of
//! docs/track.md §1.2 (rail on its lateral fastener, rigid base):
//! β_y = (k_y/4EI_z)^¼, k_y = K_y/a; K = 2k_y/β_y, m = 1.5·m_r/β_y, C = 1.5·c_y/(aβ_y).
//!
//! Units: SI (Pa, m⁴, kg/m, m, N/m, N·s/m, kg).

use serde::Deserialize;

use super::fit;
use super::receptance::{BeamFoundation, LumpedVertical};
use crate::sim_error::{SimError, SimResult};

/// The TOML of the built-in set `slab-crts2`.
pub const SLAB_CRTS2: &str = include_str!("../../data/track/slab-crts2.toml");
/// The TOML of the built-in set `ballasted-zhai`.
pub const BALLASTED_ZHAI: &str = include_str!("../../data/track/ballasted-zhai.toml");

/// Rail beam.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailSpec {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Second moment of area about the horizontal axis (vertical bending), m⁴.
    pub second_moment_vertical_m4: f64,
    /// Second moment about the vertical axis (lateral bending), m⁴.
    pub second_moment_lateral_m4: f64,
    /// Mass per metre, kg/m.
    pub mass_per_length_kg_per_m: f64,
}

/// Fastener (rail pad) per rail seat.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FastenerSpec {
    /// Rail-seat spacing a, m.
    pub spacing_m: f64,
    /// Vertical stiffness, N/m.
    pub vertical_stiffness_n_per_m: f64,
    /// Vertical damping, N·s/m.
    pub vertical_damping_ns_per_m: f64,
    /// Lateral stiffness, N/m.
    pub lateral_stiffness_n_per_m: f64,
    /// Lateral damping, N·s/m.
    pub lateral_damping_ns_per_m: f64,
}

/// The support layer (slab or sleeper) per rail seat and its foundation to ground.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Mass per rail seat, kg.
    pub mass_kg: f64,
    /// Foundation stiffness per rail seat, N/m.
    pub stiffness_n_per_m: f64,
    /// Foundation damping per rail seat, N·s/m.
    pub damping_ns_per_m: f64,
}

/// A track parameter set.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackParameters {
    /// Name of the set.
    pub name: String,
    /// Rail.
    pub rail: RailSpec,
    /// Fastener.
    pub fastener: FastenerSpec,
    /// Support layer; absent: the fastener sits on rigid ground.
    #[serde(default)]
    pub support: Option<SupportSpec>,
}

/// Per-wheel values of the co-moving track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoMovingParameters {
    /// Vertical: rail mass on a pad to a support mass on a foundation.
    pub vertical: LumpedVertical,
    /// Largest relative error of the vertical receptance against the beam, 10–300 Hz.
    pub receptance_error: f64,
    /// Lateral rail mass, kg.
    pub lateral_mass: f64,
    /// Lateral stiffness, N/m.
    pub lateral_stiffness: f64,
    /// Lateral damping, N·s/m.
    pub lateral_damping: f64,
}

impl TrackParameters {
    /// A built-in set (`slab-crts2`, `ballasted-zhai`) or a TOML file path.
    pub fn load(name_or_path: &str) -> SimResult<TrackParameters> {
        match name_or_path {
            "slab-crts2" => Self::from_toml_str(SLAB_CRTS2, "built-in track \"slab-crts2\""),
            "ballasted-zhai" => {
                Self::from_toml_str(BALLASTED_ZHAI, "built-in track \"ballasted-zhai\"")
            }
            path => {
                let text = track_data::input_file::read_text_capped(
                    std::path::Path::new(path),
                    track_data::input_file::MAX_TOML_BYTES,
                )
                .map_err(|e| SimError::Io {
                    path: path.to_string(),
                    message: format!(
                        "{e} (track.parameters: expected slab-crts2, ballasted-zhai or a TOML file)"
                    ),
                })?;
                Self::from_toml_str(&text, path)
            }
        }
    }

    /// Parses and validates a set; `source` names it in messages.
    pub fn from_toml_str(text: &str, source: &str) -> SimResult<TrackParameters> {
        let p: TrackParameters = toml::from_str(text).map_err(|e| SimError::Parse {
            source_name: source.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        p.validate(source)?;
        Ok(p)
    }

    /// Every number finite and > 0 (dampings ≥ 0).
    pub fn validate(&self, source: &str) -> SimResult<()> {
        let pos = |field: &str, v: f64| -> SimResult<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(
                    source,
                    field,
                    format!("must be a finite number > 0, got {v}"),
                ))
            }
        };
        let nonneg = |field: &str, v: f64| -> SimResult<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(
                    source,
                    field,
                    format!("must be a finite number ≥ 0, got {v}"),
                ))
            }
        };
        let r = &self.rail;
        pos("rail.youngs_modulus_pa", r.youngs_modulus_pa)?;
        pos(
            "rail.second_moment_vertical_m4",
            r.second_moment_vertical_m4,
        )?;
        pos("rail.second_moment_lateral_m4", r.second_moment_lateral_m4)?;
        pos("rail.mass_per_length_kg_per_m", r.mass_per_length_kg_per_m)?;
        let f = &self.fastener;
        pos("fastener.spacing_m", f.spacing_m)?;
        pos(
            "fastener.vertical_stiffness_n_per_m",
            f.vertical_stiffness_n_per_m,
        )?;
        nonneg(
            "fastener.vertical_damping_ns_per_m",
            f.vertical_damping_ns_per_m,
        )?;
        pos(
            "fastener.lateral_stiffness_n_per_m",
            f.lateral_stiffness_n_per_m,
        )?;
        nonneg(
            "fastener.lateral_damping_ns_per_m",
            f.lateral_damping_ns_per_m,
        )?;
        if let Some(s) = &self.support {
            pos("support.mass_kg", s.mass_kg)?;
            pos("support.stiffness_n_per_m", s.stiffness_n_per_m)?;
            nonneg("support.damping_ns_per_m", s.damping_ns_per_m)?;
        }
        Ok(())
    }

    /// The vertical beam-on-foundation data.
    pub fn vertical_beam(&self) -> BeamFoundation {
        BeamFoundation {
            ei: self.rail.youngs_modulus_pa * self.rail.second_moment_vertical_m4,
            mass_per_m: self.rail.mass_per_length_kg_per_m,
            spacing: self.fastener.spacing_m,
            pad: (
                self.fastener.vertical_stiffness_n_per_m,
                self.fastener.vertical_damping_ns_per_m,
            ),
            support: self
                .support
                .map(|s| (s.mass_kg, s.stiffness_n_per_m, s.damping_ns_per_m)),
        }
    }

    /// The lateral beam-on-foundation data (lateral fastener on rigid ground).
    pub fn lateral_beam(&self) -> BeamFoundation {
        BeamFoundation {
            ei: self.rail.youngs_modulus_pa * self.rail.second_moment_lateral_m4,
            mass_per_m: self.rail.mass_per_length_kg_per_m,
            spacing: self.fastener.spacing_m,
            pad: (
                self.fastener.lateral_stiffness_n_per_m,
                self.fastener.lateral_damping_ns_per_m,
            ),
            support: None,
        }
    }

    /// The per-wheel co-moving values (vertical fitted, lateral expanded).
    pub fn co_moving(&self) -> CoMovingParameters {
        let (vertical, receptance_error) = fit::fit(&self.vertical_beam());
        let lat = fit::expansion(&self.lateral_beam());
        CoMovingParameters {
            vertical,
            receptance_error,
            lateral_mass: lat.rail_mass,
            lateral_stiffness: lat.pad.0,
            lateral_damping: lat.pad.1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_sets_load_and_bad_fields_are_named() {
        for n in ["slab-crts2", "ballasted-zhai"] {
            let p = TrackParameters::load(n).unwrap();
            assert_eq!(p.name, n);
        }
        let bad = SLAB_CRTS2.replace("spacing_m = 0.65", "spacing_m = -0.65");
        let e = TrackParameters::from_toml_str(&bad, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.toml") && e.contains("fastener.spacing_m"),
            "{e}"
        );
        let bad = SLAB_CRTS2.replace("mass_kg = 414.4", "mass_kg = 414.4\ncolour = 1");
        let e = TrackParameters::from_toml_str(&bad, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
        let e = TrackParameters::load("/no/such/track.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("track.parameters"), "{e}");
    }

    #[test]
    fn lateral_point_stiffness_is_the_expansion_of_docs_track_1_2() {
        // docs/track.md §1.2: fastener 15 MN/m at 0.63 m, I_z 5.24e-6 m⁴ → β 1.533, K₀ 31 MN/m.
        let mut p = TrackParameters::load("slab-crts2").unwrap();
        p.fastener.spacing_m = 0.63;
        p.rail.second_moment_lateral_m4 = 5.24e-6;
        let c = p.co_moving();
        assert!((p.lateral_beam().beta() - 1.533).abs() < 0.002);
        assert!(
            (c.lateral_stiffness - 31e6).abs() < 0.5e6,
            "{}",
            c.lateral_stiffness
        );
    }
}
