//! Degree-of-freedom sets and the map from body coordinates to model DOFs.
//!
//! A DOF set selects, per body kind, which of the six small-motion
//! coordinates of [`crate::frames::Coord`] are kept; every other coordinate is
//! held at zero (a constraint, not a condensation). Counts below are for one
//! car body, two bogies and four wheelsets:
//! * `paper27`: car body and bogies y, z, roll, pitch, yaw; wheelsets y, z, roll (5 + 10 + 12 = 27);
//! * `vertical10`: car body and bogies z, pitch; wheelsets z (2 + 4 + 4 = 10);
//! * `vertical16`: `vertical10` plus the longitudinal motion of bogies and
//!   wheelsets (car body z, pitch; bogies x, z, pitch; wheelsets x, z:
//!   2 + 6 + 8 = 16). The car body's x stays held (the constant-speed traction
//!   constraint of the simulator). A wheelset's x is its longitudinal motion
//!   rolling without slip (its spin follows, see
//!   [`crate::assembly`]): the track does not hold a free-rolling wheelset
//!   longitudinally, so a longitudinal spring or damper above or below a bogie's
//!   CG (yaw dampers, primary springs) couples its pitch to the longitudinal
//!   mode of bogie and wheelsets instead of adding k_x·h² to its pitch stiffness;
//! * `paper33`: `paper27` plus the longitudinal motion of bogies and wheelsets
//!   (car body y, z, roll, pitch, yaw; bogies x, y, z, roll, pitch, yaw;
//!   wheelsets x, y, z, roll: 5 + 12 + 16 = 33), for the same reason as
//!   `vertical16`: the yaw dampers above the bogie CG couple its pitch to the
//!   surge of bogie and wheelsets;
//! * `full`: car body and bogies all six; wheelsets y, z, roll, yaw — no spin
//!   (pitch) and no longitudinal motion, which the track holds through the
//!   longitudinal creep forces (6 + 12 + 16 = 34).
//!
//! Because omitted coordinates are constrained, a longitudinal spring whose
//! end lies above or below a body's CG adds pitch stiffness k_x·h² in
//! `paper27`/`vertical10` (where bodies cannot move longitudinally).

use nalgebra::{DMatrix, Vector3};

use crate::error::{Result, VehicleError};
use crate::frames::{Coord, point_jacobian_6};
use crate::schema::{BodyKind, Vehicle};

/// A named selection of degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofSet {
    /// The 27-DOF lateral/vertical model of the reference study.
    Paper27,
    /// The classic vertical model.
    Vertical10,
    /// `vertical10` plus bogie and wheelset longitudinal motion (module docs).
    Vertical16,
    /// `paper27` plus bogie and wheelset longitudinal motion (module docs).
    Paper33,
    /// Six DOF for car body and bogies, four for wheelsets.
    Full,
}

impl DofSet {
    /// All sets.
    pub const ALL: [DofSet; 5] = [
        DofSet::Paper27,
        DofSet::Vertical10,
        DofSet::Vertical16,
        DofSet::Paper33,
        DofSet::Full,
    ];

    /// Parses `paper27`, `vertical10`, `vertical16`, `paper33` or `full`.
    pub fn parse(s: &str) -> Result<DofSet> {
        match s {
            "paper27" => Ok(DofSet::Paper27),
            "vertical10" => Ok(DofSet::Vertical10),
            "vertical16" => Ok(DofSet::Vertical16),
            "paper33" => Ok(DofSet::Paper33),
            "full" => Ok(DofSet::Full),
            _ => Err(VehicleError::Model(format!(
                "unknown DOF set {s:?} (expected paper27, vertical10, vertical16, paper33 or full)"
            ))),
        }
    }

    /// The set's name.
    pub fn name(self) -> &'static str {
        match self {
            DofSet::Paper27 => "paper27",
            DofSet::Vertical10 => "vertical10",
            DofSet::Vertical16 => "vertical16",
            DofSet::Paper33 => "paper33",
            DofSet::Full => "full",
        }
    }

    /// Coordinates kept for a body of this kind.
    pub fn coords(self, kind: BodyKind) -> &'static [Coord] {
        use Coord::*;
        match (self, kind) {
            (_, BodyKind::Fixed) => &[],
            (DofSet::Paper27, BodyKind::Wheelset) => &[Y, Z, Roll],
            (DofSet::Paper27, _) => &[Y, Z, Roll, Pitch, Yaw],
            (DofSet::Vertical10, BodyKind::Wheelset) => &[Z],
            (DofSet::Vertical10, _) => &[Z, Pitch],
            (DofSet::Vertical16, BodyKind::Wheelset) => &[X, Z],
            (DofSet::Vertical16, BodyKind::Bogie) => &[X, Z, Pitch],
            (DofSet::Vertical16, _) => &[Z, Pitch],
            (DofSet::Paper33, BodyKind::Wheelset) => &[X, Y, Z, Roll],
            (DofSet::Paper33, BodyKind::Bogie) => &[X, Y, Z, Roll, Pitch, Yaw],
            (DofSet::Paper33, _) => &[Y, Z, Roll, Pitch, Yaw],
            (DofSet::Full, BodyKind::Wheelset) => &[Y, Z, Roll, Yaw],
            (DofSet::Full, _) => &[X, Y, Z, Roll, Pitch, Yaw],
        }
    }
}

/// One degree of freedom: a coordinate of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    /// Index of the body in [`Vehicle::bodies`].
    pub body: usize,
    /// Which coordinate.
    pub coord: Coord,
    /// `<body>_<coord>`, e.g. `cb_z`, `ws1_roll`.
    pub name: String,
}

impl Dof {
    /// Unit of the displacement (`m` or `rad`).
    pub fn unit(&self) -> &'static str {
        if self.coord.is_rotation() { "rad" } else { "m" }
    }
    /// Unit of the velocity (`mps` or `radps`).
    pub fn rate_unit(&self) -> &'static str {
        if self.coord.is_rotation() {
            "radps"
        } else {
            "mps"
        }
    }
}

/// The DOFs of a vehicle under a DOF set, with index lookup.
#[derive(Debug, Clone)]
pub struct DofMap {
    /// The DOFs in model order (bodies in file order, coordinates x…yaw).
    pub dofs: Vec<Dof>,
    index: Vec<[Option<usize>; 6]>,
}

impl DofMap {
    /// Builds the map.
    pub fn new(vehicle: &Vehicle, set: DofSet) -> Result<DofMap> {
        let mut dofs = Vec::new();
        let mut index = vec![[None; 6]; vehicle.bodies.len()];
        for (bi, b) in vehicle.bodies.iter().enumerate() {
            for &c in set.coords(b.kind) {
                index[bi][c.index()] = Some(dofs.len());
                dofs.push(Dof {
                    body: bi,
                    coord: c,
                    name: format!("{}_{}", b.name, c.name()),
                });
            }
        }
        if dofs.is_empty() {
            return Err(VehicleError::Model(format!(
                "vehicle {:?} has no degrees of freedom in DOF set {}",
                vehicle.name,
                set.name()
            )));
        }
        Ok(DofMap { dofs, index })
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.dofs.len()
    }

    /// Always false (a map has at least one DOF).
    pub fn is_empty(&self) -> bool {
        self.dofs.is_empty()
    }

    /// Model index of a body coordinate, if kept.
    pub fn index_of(&self, body: usize, coord: Coord) -> Option<usize> {
        self.index[body][coord.index()]
    }

    /// Index of a DOF by name (`cb_z`).
    pub fn by_name(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// 3×n Jacobian of the track-frame displacement of the point at body
    /// coordinates `r` of body `body` (zero for fixed frames).
    pub fn point_jacobian(&self, body: usize, r: &Vector3<f64>) -> DMatrix<f64> {
        let j6 = point_jacobian_6(r);
        let mut j = DMatrix::zeros(3, self.len());
        for c in Coord::ALL {
            if let Some(k) = self.index_of(body, c) {
                j.set_column(k, &j6.column(c.index()));
            }
        }
        j
    }

    /// 3×n Jacobian of the body's small rotation (roll, pitch, yaw).
    pub fn rotation_jacobian(&self, body: usize) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(3, self.len());
        for (row, c) in [Coord::Roll, Coord::Pitch, Coord::Yaw]
            .into_iter()
            .enumerate()
        {
            if let Some(k) = self.index_of(body, c) {
                j[(row, k)] = 1.0;
            }
        }
        j
    }
}
