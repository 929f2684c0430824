//! The `[contact]` description of a scenario: wheel and rail profiles, gauge,
//! back-to-back distance, flange back, elastic constants G and ν, friction μ,
//! creep law and Hunt–Crossley contact damping α — the one contact
//! description that `simulate`, `closed-loop`, `critical-speed` (both
//! methods), `contact table|conicity` and the stability demo run with.
//!
//! # Which file decides (vehicle file against scenario)
//! * The scenario's `[contact]` decides the contact: profiles, gauge, flange
//!   back, G, ν, μ, creep law, α, and the back-to-back distance when it sets
//!   `back_to_back_m`.
//! * The vehicle file gives what belongs to the wheelset and is not in
//!   `[contact]`: the nominal rolling radius r₀, the rail inclination, and the
//!   back-to-back distance when `[contact]` leaves it out.
//! * The vehicle file's `wheel_profile`/`rail_profile` name the profiles the
//!   vehicle was designed for; they are not loaded. Where they name other
//!   profiles than `[contact]` (compared case-insensitively, with `UIC60` and
//!   `60E1` the same rail), and where `back_to_back_m` differs from the
//!   vehicle's, [`Scenario::contact_conflicts`] lists the disagreement and
//!   every command prints it as a warning.
//!
//! # Ranges
//! G > 0, μ > 0, gauge > back-to-back > 0, α ≥ 0, and 0 ≤ ν < 0.5: the
//! isotropic bound is −1 < ν < 0.5, but Kalker's creep coefficients
//! (Kalker 1990, *Three-dimensional elastic bodies in rolling contact*,
//! Table E.3, [`crate::contact::kalker`]) are tabulated for 0 ≤ ν ≤ 0.5 only.

use serde::{Deserialize, Serialize};
use track_data::profile::{Inclination, Profile, ProfileKind, ProfileSpec};

use super::Scenario;
use crate::contact::creep::{CreepModel, Fastsim, LinearKalker, Polach, ShenHedrickElkins};
use crate::contact::geometry::{TrackWheelsetDimensions, WheelsetGeometry};
use crate::contact::hertz::Material;
use crate::sim_error::{SimError, SimResult};

/// The creep-force law of `[contact] creep_law` (TOML spelling `linear`,
/// `she`, `polach`, `fastsim`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum CreepLaw {
    /// Kalker's linear theory (unsaturated).
    Linear,
    /// Shen–Hedrick–Elkins saturation of the linear law.
    She,
    /// Polach (1999), constant friction.
    Polach,
    /// Kalker's FASTSIM.
    Fastsim,
}

impl CreepLaw {
    /// Every law, in the order of the TOML spellings.
    pub const ALL: [CreepLaw; 4] = [
        CreepLaw::Linear,
        CreepLaw::She,
        CreepLaw::Polach,
        CreepLaw::Fastsim,
    ];

    /// The TOML spelling.
    pub fn name(self) -> &'static str {
        match self {
            CreepLaw::Linear => "linear",
            CreepLaw::She => "she",
            CreepLaw::Polach => "polach",
            CreepLaw::Fastsim => "fastsim",
        }
    }

    /// The creep-force law with its default settings.
    pub fn model(self) -> CreepModel {
        match self {
            CreepLaw::Linear => CreepModel::Linear(LinearKalker::default()),
            CreepLaw::She => CreepModel::ShenHedrickElkins(ShenHedrickElkins::default()),
            CreepLaw::Polach => CreepModel::Polach(Polach { falling: None }),
            CreepLaw::Fastsim => CreepModel::Fastsim(Fastsim::default()),
        }
    }
}

impl std::fmt::Display for CreepLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for CreepLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<CreepLaw, String> {
        CreepLaw::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("{s:?}: expected linear, she, polach or fastsim"))
    }
}

impl TryFrom<String> for CreepLaw {
    type Error = String;
    fn try_from(s: String) -> Result<CreepLaw, String> {
        s.parse().map_err(|e| format!("contact.creep_law {e}"))
    }
}

impl From<CreepLaw> for String {
    fn from(l: CreepLaw) -> String {
        l.name().to_string()
    }
}

/// Contact settings. A `[contact]` section may give any subset of the keys;
/// the others take the values of [`ContactSpec::default`] (S1002 on 60E1,
/// flange back −70 mm, gauge 1435 mm, SHE creep law, μ 0.4, G 82 GPa, ν 0.28),
/// and every command prints the values it runs with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSpec {
    /// `s1002` or a wheel-profile CSV.
    pub wheel_profile: String,
    /// `60e1` or a rail-profile CSV (inclined by the vehicle's rail inclination).
    pub rail_profile: String,
    /// Flange-back position in the wheel profile frame, m.
    pub flange_back_m: f64,
    /// Track gauge, m.
    pub gauge_m: f64,
    /// Back-to-back distance of the wheels, m (default: the vehicle file's
    /// `wheelset_geometry.back_to_back`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_to_back_m: Option<f64>,
    /// `linear`, `she`, `polach` or `fastsim`.
    pub creep_law: CreepLaw,
    /// Coefficient of friction.
    pub friction: f64,
    /// Hunt–Crossley contact damping α, s/m.
    #[serde(default = "default_alpha")]
    pub damping_alpha_s_per_m: f64,
    /// Shear modulus G of wheel and rail steel, Pa (default 82 GPa, the value of
    /// CONTACT's Manchester benchmark input `examples/mbench_a22_left.inp`).
    #[serde(default = "default_shear_modulus")]
    pub shear_modulus_pa: f64,
    /// Poisson's ratio ν of wheel and rail steel (default 0.28, same source).
    #[serde(default = "default_poisson")]
    pub poisson: f64,
}

fn default_shear_modulus() -> f64 {
    Material::steel().shear_modulus
}
fn default_poisson() -> f64 {
    Material::steel().poisson
}
fn default_alpha() -> f64 {
    crate::wheel_rail::CONTACT_DAMPING_ALPHA
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            wheel_profile: "s1002".into(),
            rail_profile: "60e1".into(),
            flange_back_m: -0.070,
            gauge_m: 1.435,
            back_to_back_m: None,
            creep_law: CreepLaw::She,
            friction: 0.4,
            damping_alpha_s_per_m: default_alpha(),
            shear_modulus_pa: default_shear_modulus(),
            poisson: default_poisson(),
        }
    }
}

/// Command-line overrides of `[contact]` (`None`: keep the scenario's value).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactOverrides {
    /// `--shear-modulus-pa`, Pa.
    pub shear_modulus_pa: Option<f64>,
    /// `--poisson`.
    pub poisson: Option<f64>,
    /// `--friction`.
    pub friction: Option<f64>,
    /// `--creep-law`.
    pub creep_law: Option<CreepLaw>,
    /// `--back-to-back-mm`, mm.
    pub back_to_back_mm: Option<f64>,
    /// `--gauge-mm`, mm.
    pub gauge_mm: Option<f64>,
}

impl ContactOverrides {
    /// Whether any override is set.
    pub fn any(&self) -> bool {
        *self != ContactOverrides::default()
    }

    /// Sets the given values in `c`, then checks them, naming the flag of a
    /// bad one (the other fields are checked by [`ContactSpec::validate`]).
    pub fn apply(&self, c: &mut ContactSpec) -> SimResult<()> {
        if let Some(v) = self.shear_modulus_pa {
            c.shear_modulus_pa = v;
        }
        if let Some(v) = self.poisson {
            c.poisson = v;
        }
        if let Some(v) = self.friction {
            c.friction = v;
        }
        if let Some(v) = self.creep_law {
            c.creep_law = v;
        }
        if let Some(v) = self.back_to_back_mm {
            c.back_to_back_m = Some(v * 1e-3);
        }
        if let Some(v) = self.gauge_mm {
            c.gauge_m = v * 1e-3;
        }
        c.validate_fields("command line", |field: &'static str| match field {
            "contact.shear_modulus_pa" if self.shear_modulus_pa.is_some() => "--shear-modulus-pa",
            "contact.poisson" if self.poisson.is_some() => "--poisson",
            "contact.friction" if self.friction.is_some() => "--friction",
            "contact.back_to_back_m" if self.back_to_back_mm.is_some() => "--back-to-back-mm",
            "contact.gauge_m" if self.gauge_mm.is_some() => "--gauge-mm",
            other => other,
        })
    }
}

impl ContactSpec {
    /// Checks every field; `src` names the scenario in the error.
    pub fn validate(&self, src: &str) -> SimResult<()> {
        self.validate_fields(src, |field| field)
    }

    /// [`ContactSpec::validate`] with the field names mapped by `name` (to name
    /// a command-line flag instead of the TOML key).
    fn validate_fields(
        &self,
        src: &str,
        name: impl Fn(&'static str) -> &'static str,
    ) -> SimResult<()> {
        let bad = |field: &'static str, msg: String| Err(SimError::invalid(src, name(field), msg));
        let pos = |field: &'static str, v: f64| -> SimResult<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(
                    field,
                    format!("must be a finite number > 0, got {}", show(v)),
                )
            }
        };
        use crate::limits::{FRICTION_RANGE, GAUGE_RANGE_M, SHEAR_MODULUS_RANGE_PA, show};
        let within = |field: &'static str, v: f64, (lo, hi): (f64, f64), unit: &str| {
            if v > lo && v <= hi {
                Ok(())
            } else {
                bad(
                    field,
                    format!(
                        "{} {unit} is outside ({}, {}] {unit}",
                        show(v),
                        show(lo),
                        show(hi)
                    ),
                )
            }
        };
        pos("contact.friction", self.friction)?;
        within("contact.friction", self.friction, FRICTION_RANGE, "")?;
        pos("contact.gauge_m", self.gauge_m)?;
        within("contact.gauge_m", self.gauge_m, GAUGE_RANGE_M, "m")?;
        if let Some(b) = self.back_to_back_m {
            pos("contact.back_to_back_m", b)?;
            // Gauge minus back-to-back is the two flange thicknesses plus the
            // play between them: 2 × (22–33 mm; a new S1002 flange is 32.5 mm)
            // plus a few mm, so 0.15 m bounds every real wheelset.
            if b < self.gauge_m - 0.15 {
                return bad(
                    "contact.back_to_back_m",
                    format!(
                        "{} mm is more than 150 mm below the gauge {} mm (two flanges and their play)",
                        show(b * 1e3),
                        show(self.gauge_m * 1e3)
                    ),
                );
            }
            if b >= self.gauge_m {
                return bad(
                    "contact.back_to_back_m",
                    format!(
                        "{} mm must be below the gauge {} mm",
                        show(b * 1e3),
                        show(self.gauge_m * 1e3)
                    ),
                );
            }
        }
        if !self.flange_back_m.is_finite() {
            return bad("contact.flange_back_m", "must be finite".into());
        }
        if !(self.damping_alpha_s_per_m.is_finite() && self.damping_alpha_s_per_m >= 0.0) {
            return bad(
                "contact.damping_alpha_s_per_m",
                format!("must be ≥ 0, got {}", self.damping_alpha_s_per_m),
            );
        }
        pos("contact.shear_modulus_pa", self.shear_modulus_pa)?;
        within(
            "contact.shear_modulus_pa",
            self.shear_modulus_pa,
            SHEAR_MODULUS_RANGE_PA,
            "Pa",
        )?;
        if !(self.poisson.is_finite() && (0.0..0.5).contains(&self.poisson)) {
            return bad(
                "contact.poisson",
                format!(
                    "must lie in [0, 0.5) (the range of Kalker's creep coefficients), got {}",
                    self.poisson
                ),
            );
        }
        Ok(())
    }

    /// The elastic constants (`shear_modulus_pa`, `poisson`).
    pub fn material(&self) -> Material {
        Material {
            shear_modulus: self.shear_modulus_pa,
            poisson: self.poisson,
        }
    }
}

/// The canonical name of a built-in profile (`60e1` and `uic60` are one rail),
/// or the name itself in lower case.
fn canonical_profile(name: &str) -> String {
    let n = name.trim().to_ascii_lowercase();
    match n.as_str() {
        "uic60" | "60e1" => "60e1".to_string(),
        _ => n,
    }
}

impl Scenario {
    /// The elastic constants of `[contact]` (`shear_modulus_pa`, `poisson`).
    pub fn material(&self) -> Material {
        self.contact.material()
    }

    /// The wheel/rail contact of `[contact]` on `geometry` (material, creep
    /// law, friction, Hunt–Crossley α): what the simulator runs with.
    pub fn wheel_rail(
        &self,
        geometry: WheelsetGeometry,
    ) -> SimResult<crate::wheel_rail::WheelRail> {
        Ok(crate::wheel_rail::WheelRail {
            geometry,
            material: self.material(),
            creep: self.creep_model(),
            mu: self.contact.friction,
            damping_alpha: self.contact.damping_alpha_s_per_m,
        })
    }

    /// The creep-force law named by `contact.creep_law`.
    pub fn creep_model(&self) -> CreepModel {
        self.contact.creep_law.model()
    }

    /// The wheel and (inclined) rail profiles.
    pub fn profiles(&self, rail_inclination_rad: f64) -> SimResult<(Profile, Profile)> {
        let spec = |s: &str, field: &str| -> SimResult<ProfileSpec> {
            s.parse()
                .map_err(|e| SimError::invalid("scenario", field, format!("{e}")))
        };
        let wheel =
            spec(&self.contact.wheel_profile, "contact.wheel_profile")?.load(ProfileKind::Wheel)?;
        let rail =
            spec(&self.contact.rail_profile, "contact.rail_profile")?.load(ProfileKind::Rail)?;
        let rail = if rail_inclination_rad.abs() > 0.0 {
            rail.inclined(Inclination::OneIn(1.0 / rail_inclination_rad.tan()))?
        } else {
            rail
        };
        Ok((wheel, rail))
    }

    /// The back-to-back distance the contact uses: `[contact] back_to_back_m`,
    /// else the vehicle file's, m.
    pub fn back_to_back_m(&self, vehicle: &vehicle_models::schema::Vehicle) -> f64 {
        self.contact
            .back_to_back_m
            .unwrap_or(vehicle.wheelset_geometry.back_to_back)
    }

    /// The contact geometry of `vehicle`'s wheelsets on this scenario's rails:
    /// the scenario's profiles, gauge, flange back (and back-to-back distance
    /// if set) with the vehicle's rail inclination, nominal rolling radius (and
    /// back-to-back distance otherwise). Used by the simulator and by the
    /// linear stability analysis, so both see the same contact.
    pub fn wheelset_geometry(
        &self,
        vehicle: &vehicle_models::schema::Vehicle,
    ) -> SimResult<WheelsetGeometry> {
        let geo = &vehicle.wheelset_geometry;
        let (wheel, rail) = self.profiles(geo.rail_inclination)?;
        let dims = TrackWheelsetDimensions {
            gauge: self.contact.gauge_m,
            // The gauge is measured 14 mm below the running surface (EN 13848-1).
            gauge_height: 0.014,
            back_to_back: self.back_to_back_m(vehicle),
            flange_back_y: self.contact.flange_back_m,
            nominal_radius: geo.nominal_rolling_radius,
        };
        Ok(WheelsetGeometry::new(&wheel, &rail, dims)?)
    }

    /// Where the vehicle file and `[contact]` disagree (module doc: the
    /// scenario decides; each line says what is used).
    pub fn contact_conflicts(&self, vehicle: &vehicle_models::schema::Vehicle) -> Vec<String> {
        let geo = &vehicle.wheelset_geometry;
        let mut out = Vec::new();
        for (what, in_vehicle, in_scenario) in [
            ("wheel", &geo.wheel_profile, &self.contact.wheel_profile),
            ("rail", &geo.rail_profile, &self.contact.rail_profile),
        ] {
            if canonical_profile(in_vehicle) != canonical_profile(in_scenario) {
                out.push(format!(
                    "vehicle {} names the {what} profile {in_vehicle:?}, the scenario's [contact] \
                     {what}_profile is {in_scenario:?}: the scenario's is used",
                    vehicle.name
                ));
            }
        }
        if let Some(b) = self.contact.back_to_back_m {
            if b != geo.back_to_back {
                out.push(format!(
                    "vehicle {} has back-to-back {:.1} mm, [contact] back_to_back_m {:.1} mm: \
                     the scenario's is used",
                    vehicle.name,
                    geo.back_to_back * 1e3,
                    b * 1e3
                ));
            }
        }
        out
    }

    /// One line with every contact value this scenario runs `vehicle` with.
    pub fn contact_summary(&self, vehicle: &vehicle_models::schema::Vehicle) -> String {
        let c = &self.contact;
        let geo = &vehicle.wheelset_geometry;
        let incl = if geo.rail_inclination.abs() > 0.0 {
            format!("1:{:.0}", 1.0 / geo.rail_inclination.tan())
        } else {
            "no inclination".to_string()
        };
        format!(
            "contact: wheel {} on rail {} at {incl}, gauge {:.1} mm, back-to-back {:.1} mm ({}), \
             flange back {:.1} mm, r0 {:.4} m (vehicle), G {:.1} GPa, nu {}, mu {}, creep law {}, \
             contact damping {} s/m",
            c.wheel_profile,
            c.rail_profile,
            c.gauge_m * 1e3,
            self.back_to_back_m(vehicle) * 1e3,
            if c.back_to_back_m.is_some() {
                "scenario"
            } else {
                "vehicle"
            },
            c.flange_back_m * 1e3,
            geo.nominal_rolling_radius,
            c.shear_modulus_pa * 1e-9,
            c.poisson,
            c.friction,
            c.creep_law,
            c.damping_alpha_s_per_m
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn creep_law_keeps_its_toml_spelling() {
        for l in CreepLaw::ALL {
            let s: String = l.into();
            assert_eq!(s.parse::<CreepLaw>().unwrap(), l);
            assert_eq!(CreepLaw::try_from(s).unwrap(), l);
        }
        let e = "magic".parse::<CreepLaw>().unwrap_err();
        assert!(e.contains("magic") && e.contains("fastsim"), "{e}");
    }

    #[test]
    fn a_partial_section_takes_the_documented_defaults_for_the_rest() {
        let c: ContactSpec = toml::from_str("friction = 0.3\ncreep_law = \"polach\"").unwrap();
        let d = ContactSpec::default();
        assert_eq!(c.friction, 0.3);
        assert_eq!(c.creep_law, CreepLaw::Polach);
        assert_eq!(
            ContactSpec {
                friction: d.friction,
                creep_law: d.creep_law,
                ..c.clone()
            },
            d
        );
        c.validate("test").unwrap();
        // A misspelt key is still an error naming it.
        let e = toml::from_str::<ContactSpec>("fricton = 0.3").unwrap_err();
        assert!(e.to_string().contains("fricton"), "{e}");
    }

    #[test]
    fn overrides_are_applied_and_bad_ones_name_the_flag() {
        let mut c = ContactSpec::default();
        let o = ContactOverrides {
            shear_modulus_pa: Some(80e9),
            poisson: Some(0.3),
            friction: Some(0.15),
            creep_law: Some(CreepLaw::Linear),
            back_to_back_mm: Some(1360.0),
            gauge_mm: Some(1435.0),
        };
        o.apply(&mut c).unwrap();
        assert_eq!(c.shear_modulus_pa, 80e9);
        assert_eq!(c.poisson, 0.3);
        assert_eq!(c.friction, 0.15);
        assert_eq!(c.creep_law, CreepLaw::Linear);
        assert!((c.back_to_back_m.unwrap() - 1.360).abs() < 1e-15);
        assert!((c.gauge_m - 1.435).abs() < 1e-15);
        let err = |o: ContactOverrides| {
            o.apply(&mut ContactSpec::default())
                .unwrap_err()
                .to_string()
        };
        let none = ContactOverrides::default();
        let e = err(ContactOverrides {
            shear_modulus_pa: Some(0.0),
            ..none
        });
        assert!(e.contains("--shear-modulus-pa"), "{e}");
        let e = err(ContactOverrides {
            poisson: Some(0.5),
            ..none
        });
        assert!(e.contains("--poisson") && e.contains("0.5"), "{e}");
        let e = err(ContactOverrides {
            poisson: Some(-0.1),
            ..none
        });
        assert!(e.contains("--poisson"), "{e}");
        let e = err(ContactOverrides {
            friction: Some(-0.1),
            ..none
        });
        assert!(e.contains("--friction"), "{e}");
        let e = err(ContactOverrides {
            back_to_back_mm: Some(1440.0),
            ..none
        });
        assert!(
            e.contains("--back-to-back-mm") && e.contains("gauge"),
            "{e}"
        );
        let e = err(ContactOverrides {
            gauge_mm: Some(f64::NAN),
            ..none
        });
        assert!(e.contains("--gauge-mm"), "{e}");
    }

    #[test]
    fn vehicle_and_scenario_disagreements_are_listed() {
        let sc = Scenario::default_scenario();
        // The bogie names S1002 on UIC60: the same as s1002 on 60e1.
        let bogie = vehicle_models::builtin::load("bogie").unwrap();
        assert!(sc.contact_conflicts(&bogie).is_empty());
        // The CRH380A names LMA on CHN60, not built in.
        let crh = vehicle_models::builtin::load("crh380a").unwrap();
        let w = sc.contact_conflicts(&crh);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].contains("LMA") && w[0].contains("s1002"), "{w:?}");
        assert!(w[1].contains("CHN60") && w[1].contains("60e1"), "{w:?}");
        let mut sc2 = sc.clone();
        sc2.contact.back_to_back_m = Some(1.353);
        let w = sc2.contact_conflicts(&bogie);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("1353.0 mm"), "{w:?}");
        let g = sc2.wheelset_geometry(&bogie).unwrap();
        assert_eq!(g.dimensions().back_to_back, 1.353);
        let s = sc2.contact_summary(&bogie);
        assert!(
            s.contains("back-to-back 1353.0 mm (scenario)") && s.contains("G 82.0 GPa"),
            "{s}"
        );
    }
}
