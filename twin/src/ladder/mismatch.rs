//! The twin mismatch of rung T6: the truth vehicle's parameters drawn off the
//! nominal ones the twin uses, as a user's real vehicle differs from its data
//! sheet.
//!
//! Per body, the mass and the three principal inertias scale by one factor
//! 1 + 0.05·u; per suspension element (each side of a mirrored pair on its own),
//! every stiffness (spring-dampers, rotational springs, anti-roll bars, damper
//! series stiffnesses) by 1 + 0.15·u and every damping (viscous coefficients,
//! the slopes and blow-off force of a damper characteristic) by 1 + 0.25·u,
//! with u uniform in [−1, 1) from a ChaCha20 stream of the mismatch seed, drawn
//! in file order (bodies, then elements; stiffness before damping). The wheels
//! are worn: the nominal rolling radius is 5 mm smaller (the wheel profile
//! keeps its shape) and the whole vehicle sits 5 mm lower. Bump stops keep
//! their tables.
//!
//! The ranges are those of a user who builds the twin from design data:
//! masses ±5 % (equipment and payload), suspension stiffness ±15 % (rubber
//! and air-spring tolerances), damping ±25 % (damper tolerance and
//! temperature). The contact-stiffness part of the mismatch (a twin linearised
//! at another normal load) has no counterpart in this twin: its inputs are the
//! wheel/rail forces themselves, so no contact stiffness enters it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use serde::Serialize;
use vehicle_models::Vehicle;
use vehicle_models::schema::{DamperLaw, Element};

/// The relative ranges of the draws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MismatchRanges {
    /// Masses and inertias, ± fraction.
    pub mass: f64,
    /// Stiffnesses, ± fraction.
    pub stiffness: f64,
    /// Dampings, ± fraction.
    pub damping: f64,
    /// Wear of the rolling radius, m (subtracted).
    pub wheel_wear_m: f64,
}

impl Default for MismatchRanges {
    fn default() -> Self {
        MismatchRanges {
            mass: 0.05,
            stiffness: 0.15,
            damping: 0.25,
            wheel_wear_m: 0.005,
        }
    }
}

/// One drawn factor, for the record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Draw {
    /// Body or element name.
    pub name: String,
    /// `mass`, `stiffness` or `damping`.
    pub what: &'static str,
    /// The factor applied.
    pub factor: f64,
}

fn scale_damper(law: &mut DamperLaw, f: f64) {
    match law {
        DamperLaw::Linear { c } => *c *= f,
        DamperLaw::Bilinear { c_low, c_high, .. } => {
            *c_low *= f;
            *c_high *= f;
        }
        DamperLaw::BlowOff {
            c_low,
            blow_off_force,
            c_high,
        } => {
            *c_low *= f;
            *blow_off_force *= f;
            *c_high *= f;
        }
    }
}

/// The truth vehicle of rung T6: `nominal` with the draws of `seed` applied,
/// and the draws.
pub fn mismatched_vehicle(
    nominal: &Vehicle,
    ranges: &MismatchRanges,
    seed: u64,
) -> (Vehicle, Vec<Draw>) {
    let mut rng = ChaCha20Rng::seed_from_u64(seed);
    // u = 2·U − 1 with U the top 53 bits of a draw over 2⁵³ (uniform in [0, 1)).
    let mut u = move || 2.0 * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64) - 1.0;
    let mut v = nominal.clone();
    let mut draws = Vec::new();
    for b in &mut v.bodies {
        let Some(m) = b.mass.as_mut() else { continue };
        let f = 1.0 + ranges.mass * u();
        *m *= f;
        if let Some(i) = b.inertia.as_mut() {
            i.iter_mut().for_each(|x| *x *= f);
        }
        draws.push(Draw {
            name: b.name.clone(),
            what: "mass",
            factor: f,
        });
    }
    for e in &mut v.elements {
        let name = e.name().to_string();
        let mut record = |what, f| {
            draws.push(Draw {
                name: name.clone(),
                what,
                factor: f,
            })
        };
        match e {
            Element::SpringDamper {
                stiffness, damping, ..
            }
            | Element::RotationalSpring {
                stiffness, damping, ..
            } => {
                let fk = 1.0 + ranges.stiffness * u();
                let fc = 1.0 + ranges.damping * u();
                stiffness.iter_mut().for_each(|k| *k *= fk);
                damping.iter_mut().for_each(|c| *c *= fc);
                record("stiffness", fk);
                record("damping", fc);
            }
            Element::Damper {
                characteristic,
                series_stiffness,
                ..
            } => {
                let fk = 1.0 + ranges.stiffness * u();
                let fc = 1.0 + ranges.damping * u();
                if let Some(k) = series_stiffness.as_mut() {
                    *k *= fk;
                    record("stiffness", fk);
                }
                scale_damper(characteristic, fc);
                record("damping", fc);
            }
            Element::AntiRollBar { roll_stiffness, .. } => {
                let fk = 1.0 + ranges.stiffness * u();
                *roll_stiffness *= fk;
                record("stiffness", fk);
            }
            Element::BumpStop { .. } => {}
        }
    }
    // Worn wheels lower the whole vehicle: every body's CG by the wear (the
    // suspension geometry in body coordinates is unchanged).
    v.wheelset_geometry.nominal_rolling_radius -= ranges.wheel_wear_m;
    for b in &mut v.bodies {
        b.cg[2] -= ranges.wheel_wear_m;
    }
    draws.push(Draw {
        name: "wheelset_geometry.nominal_rolling_radius".into(),
        what: "wear_m",
        factor: -ranges.wheel_wear_m,
    });
    (v, draws)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_stay_in_their_ranges_are_seeded_and_the_vehicle_stays_valid() {
        let nominal = vehicle_models::builtin::load("crh380a").unwrap();
        let r = MismatchRanges::default();
        let (a, da) = mismatched_vehicle(&nominal, &r, 7);
        let (b, db) = mismatched_vehicle(&nominal, &r, 7);
        let (_, dc) = mismatched_vehicle(&nominal, &r, 8);
        assert_eq!(a, b);
        assert_eq!(da, db);
        assert_ne!(da, dc);
        for d in &da {
            let lim = match d.what {
                "mass" => r.mass,
                "stiffness" => r.stiffness,
                "damping" => r.damping,
                _ => continue,
            };
            assert!((d.factor - 1.0).abs() <= lim + 1e-15, "{d:?}");
        }
        assert!(da.iter().any(|d| d.what == "damping"));
        assert!(
            (nominal.wheelset_geometry.nominal_rolling_radius
                - a.wheelset_geometry.nominal_rolling_radius
                - 0.005)
                .abs()
                < 1e-15
        );
        // The drawn vehicle survives its own file format and validation.
        let text = toml::to_string(&a).unwrap();
        let back = Vehicle::from_toml_str(&text, "drawn").unwrap();
        assert_eq!(back.bodies.len(), a.bodies.len());
        assert_eq!(back.bodies[0].mass, a.bodies[0].mass);
    }
}
