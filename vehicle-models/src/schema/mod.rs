//! The vehicle description: a serde/TOML schema and its validation.
//!
//! # Units (stated once for the whole schema)
//! SI throughout: lengths m, masses kg, inertias kg·m², translational
//! stiffness N/m, damping N·s/m, rotational stiffness N·m/rad, velocities m/s,
//! forces N. Positions are in the track-following frame of [`crate::frames`]
//! (x forward, y left, z up, z = 0 at the top of rail) for body centres of
//! gravity, and in **body coordinates** (relative to the body's centre of
//! gravity, axes parallel to the track frame in the reference state) for
//! attachment points and sensors.
//!
//! # Layout of a file
//! ```toml
//! name = "my-coach"
//! description = "…"
//! [wheelset_geometry]      # nominal_rolling_radius, back_to_back, contact_half_span, profiles
//! [[body]]                 # name, kind (carbody|bogie|wheelset|fixed), mass, inertia, cg, length, inside
//! [[element]]              # kind = spring_damper | damper | bump_stop | rotational_spring | anti_roll_bar
//! [[dead_load]]            # a weight without inertia (e.g. a car-body share on a single bogie)
//! [[sensor]]               # name, group (axlebox|bogie|bogie_end|carbody), body, at
//! ```
//! Elements with `mirror_y = true` are given once for the left side (y ≥ 0)
//! and expanded on load into `<name>L` and `<name>R` (y negated at both ends).
//! Element axes are parallel to the track-frame axes (no inclined elements).
//!
//! Wheelset bodies must be listed front to rear (x decreasing); their order
//! gives the numbers 1, 2, … used in input names (`Q_w1L_N`, `H_ws1_N`).
//!
//! # Files
//! * [`types`] — the schema's data types (vehicle, bodies, elements, dead
//!   loads, sensors) and their plain accessors.
//! * [`force_law`] — the nonlinear force characteristics of dampers and bump
//!   stops.
//! * [`validation`] — parsing a file and checking every field (names, signs,
//!   geometry), with the expansion of mirrored elements.

pub mod force_law;
pub mod types;
pub mod validation;

pub use force_law::DamperLaw;
pub use types::{
    Axis, Body, BodyKind, DeadLoad, Element, Sensor, SensorGroup, Vehicle, WheelsetGeometry,
};
pub use validation::{MAX_VEHICLE_FILE_BYTES, read_vehicle_file};
