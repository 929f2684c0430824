//! Parsing and validation of a vehicle file: every number finite and of the
//! right sign, every name resolved, the geometry consistent (coincident
//! attachment points within 1 mm, nominal contact points outside the wheel
//! backs), and mirrored elements expanded into their left/right copies.
//! Errors name the source, the field and what was expected.

use super::force_law::DamperLaw;
use super::types::{BodyKind, Element, SensorGroup, Vehicle};
use crate::error::{Result, VehicleError};

/// Geometry tolerance for coincident attachment points, m.
const COINCIDENCE_TOL: f64 = 1e-3;

struct Checker<'a> {
    source: &'a str,
}

/// Largest vehicle file, bytes (64 MiB; a built-in parameter set is a few kB).
pub const MAX_VEHICLE_FILE_BYTES: u64 = 64 << 20;

impl Checker<'_> {
    fn err(&self, field: impl Into<String>, message: impl Into<String>) -> VehicleError {
        VehicleError::Invalid {
            source_name: self.source.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }
    fn finite(&self, field: &str, v: f64) -> Result<()> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.err(field, format!("must be a finite number, got {v}")))
        }
    }
    fn finite3(&self, field: &str, v: &[f64; 3]) -> Result<()> {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok(())
    }
    fn positive(&self, field: &str, v: f64) -> Result<()> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.err(field, format!("must be positive, got {v}")))
        }
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<()> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.err(field, format!("must be zero or positive, got {v}")))
        }
    }
}

impl Vehicle {
    /// Parses and validates a vehicle from TOML text; `source_name` (file path
    /// or built-in name) is used in error messages.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Vehicle> {
        let raw: Vehicle = toml::from_str(text).map_err(|e| VehicleError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        raw.validated(source_name)
    }

    /// Reads, parses and validates a vehicle file of at most
    /// [`MAX_VEHICLE_FILE_BYTES`] (so `/dev/zero` is an error, not an endless read).
    pub fn from_file(path: &std::path::Path) -> Result<Vehicle> {
        let text = read_vehicle_file(path)?;
        Vehicle::from_toml_str(&text, &path.display().to_string())
    }

    /// Checks every field and expands mirrored elements.
    fn validated(mut self, source: &str) -> Result<Vehicle> {
        let ck = Checker { source };
        let g = &self.wheelset_geometry;
        ck.positive(
            "wheelset_geometry.nominal_rolling_radius",
            g.nominal_rolling_radius,
        )?;
        ck.positive("wheelset_geometry.back_to_back", g.back_to_back)?;
        ck.positive("wheelset_geometry.contact_half_span", g.contact_half_span)?;
        ck.finite("wheelset_geometry.rail_inclination", g.rail_inclination)?;
        // The nominal contact points lie on the treads, outside the wheel backs
        // and within a wheel width (~0.15 m) of them.
        let inner = 0.5 * g.back_to_back;
        if !(g.contact_half_span > inner && g.contact_half_span < inner + 0.15) {
            return Err(ck.err(
                "wheelset_geometry.contact_half_span",
                format!(
                    "must lie on the wheel treads, between back_to_back/2 = {inner} m and {} m, got {}",
                    inner + 0.15,
                    g.contact_half_span
                ),
            ));
        }
        if g.wheel_profile.trim().is_empty() || g.rail_profile.trim().is_empty() {
            return Err(ck.err(
                "wheelset_geometry.wheel_profile/rail_profile",
                "profile names must not be empty",
            ));
        }
        if self.bodies.iter().all(|b| b.kind == BodyKind::Fixed) {
            return Err(ck.err("body", "the vehicle needs at least one moving body"));
        }
        let r0 = g.nominal_rolling_radius;
        for (i, b) in self.bodies.iter().enumerate() {
            let f = format!("body {:?}", b.name);
            if b.name.trim().is_empty() {
                return Err(ck.err(format!("body[{i}].name"), "must not be empty"));
            }
            if self.bodies[..i].iter().any(|o| o.name == b.name) {
                return Err(ck.err(format!("{f}.name"), "duplicate body name"));
            }
            ck.finite3(&format!("{f}.cg"), &b.cg)?;
            if b.kind == BodyKind::Fixed {
                if b.mass.is_some() || b.inertia.is_some() {
                    return Err(ck.err(
                        format!("{f}.mass"),
                        "a fixed frame has prescribed motion and takes no mass or inertia",
                    ));
                }
                continue;
            }
            let mass = b
                .mass
                .ok_or_else(|| ck.err(format!("{f}.mass"), "missing (kg)"))?;
            ck.positive(&format!("{f}.mass"), mass)?;
            let inertia = b.inertia.ok_or_else(|| {
                ck.err(format!("{f}.inertia"), "missing ([Ixx, Iyy, Izz], kg m2)")
            })?;
            for (k, v) in inertia.iter().enumerate() {
                ck.positive(&format!("{f}.inertia[{k}]"), *v)?;
            }
            let [a, bb, c] = inertia;
            if a + bb < c || bb + c < a || a + c < bb {
                return Err(ck.err(
                    format!("{f}.inertia"),
                    format!(
                        "principal inertias must satisfy the triangle inequality (each ≤ sum of the other two), got [{a}, {bb}, {c}]"
                    ),
                ));
            }
            if b.cg[2] <= 0.0 {
                return Err(ck.err(
                    format!("{f}.cg[2]"),
                    format!(
                        "the centre of gravity must lie above the top of rail (z > 0), got {}",
                        b.cg[2]
                    ),
                ));
            }
            if b.kind == BodyKind::Wheelset
                && ((b.cg[1]).abs() > COINCIDENCE_TOL || (b.cg[2] - r0).abs() > COINCIDENCE_TOL)
            {
                return Err(ck.err(
                        format!("{f}.cg"),
                        format!(
                            "a wheelset centre must lie on the track centre line at the nominal rolling radius (y = 0, z = {r0}), got y = {}, z = {}",
                            b.cg[1], b.cg[2]
                        ),
                    ));
            }
            if let Some(l) = b.length {
                ck.positive(&format!("{f}.length"), l)?;
            }
        }
        // Containment: wheelsets inside bogies, bogies inside the car.
        for b in &self.bodies {
            let f = format!("body {:?}", b.name);
            let Some(parent_name) = &b.inside else {
                continue;
            };
            let parent = self
                .bodies
                .iter()
                .find(|p| &p.name == parent_name)
                .ok_or_else(|| {
                    ck.err(
                        format!("{f}.inside"),
                        format!("no body called {parent_name:?}"),
                    )
                })?;
            let ok_kind = matches!(
                (b.kind, parent.kind),
                (BodyKind::Wheelset, BodyKind::Bogie)
                    | (BodyKind::Wheelset, BodyKind::Carbody)
                    | (BodyKind::Bogie, BodyKind::Carbody)
                    | (_, BodyKind::Fixed)
            );
            if !ok_kind {
                return Err(ck.err(
                    format!("{f}.inside"),
                    format!("a {:?} cannot lie inside a {:?}", b.kind, parent.kind),
                ));
            }
            if let Some(l) = parent.length {
                let dx = (b.cg[0] - parent.cg[0]).abs();
                let reach = dx + 0.5 * b.length.unwrap_or(0.0);
                if reach > 0.5 * l + COINCIDENCE_TOL {
                    return Err(ck.err(
                        format!("{f}.cg[0]"),
                        format!(
                            "lies outside {parent_name:?}: it reaches {reach} m from that body's centre, which is only {} m long each way",
                            0.5 * l
                        ),
                    ));
                }
            }
            if b.kind != BodyKind::Fixed
                && parent.kind != BodyKind::Fixed
                && b.cg[2] >= parent.cg[2]
            {
                return Err(ck.err(
                    format!("{f}.cg[2]"),
                    format!(
                        "must lie below the centre of gravity of {parent_name:?} ({} m), got {}",
                        parent.cg[2], b.cg[2]
                    ),
                ));
            }
        }
        let ws = self.wheelsets();
        for w in ws.windows(2) {
            let (a, b) = (&self.bodies[w[0]], &self.bodies[w[1]]);
            if b.cg[0] >= a.cg[0] {
                return Err(ck.err(
                    format!("body {:?}.cg[0]", b.name),
                    format!(
                        "wheelsets must be listed front to rear (x decreasing): {:?} at x = {} follows {:?} at x = {}",
                        b.name, b.cg[0], a.name, a.cg[0]
                    ),
                ));
            }
        }
        // Elements.
        let raw = std::mem::take(&mut self.elements);
        let mut expanded = Vec::new();
        for (i, e) in raw.into_iter().enumerate() {
            self.check_element(&ck, i, &e)?;
            expanded.extend(e.expand());
        }
        for (i, e) in expanded.iter().enumerate() {
            if expanded[..i].iter().any(|o| o.name() == e.name()) {
                return Err(ck.err(
                    format!("element {:?}.name", e.name()),
                    "duplicate element name (after expanding mirror_y into L and R)",
                ));
            }
        }
        self.elements = expanded;
        for d in &self.dead_loads {
            let f = format!("dead_load {:?}", d.name);
            self.moving_body(&ck, &format!("{f}.body"), &d.body)?;
            ck.finite3(&format!("{f}.at"), &d.at)?;
            ck.positive(&format!("{f}.mass"), d.mass)?;
        }
        for (i, s) in self.sensors.iter().enumerate() {
            let f = format!("sensor {:?}", s.name);
            if self.sensors[..i].iter().any(|o| o.name == s.name) {
                return Err(ck.err(format!("{f}.name"), "duplicate sensor name"));
            }
            let bi = self.moving_body(&ck, &format!("{f}.body"), &s.body)?;
            ck.finite3(&format!("{f}.at"), &s.at)?;
            let want = match s.group {
                SensorGroup::Axlebox => BodyKind::Wheelset,
                SensorGroup::Bogie | SensorGroup::BogieEnd => BodyKind::Bogie,
                SensorGroup::Carbody => BodyKind::Carbody,
            };
            if self.bodies[bi].kind != want {
                return Err(ck.err(
                    format!("{f}.body"),
                    format!(
                        "a {:?} sensor must sit on a {:?} body, {:?} is a {:?}",
                        s.group, want, s.body, self.bodies[bi].kind
                    ),
                ));
            }
        }
        Ok(self)
    }

    fn moving_body(&self, ck: &Checker, field: &str, name: &str) -> Result<usize> {
        let i = self
            .body_index(name)
            .ok_or_else(|| ck.err(field, format!("no body called {name:?}")))?;
        if self.bodies[i].kind == BodyKind::Fixed {
            return Err(ck.err(
                field,
                format!("{name:?} is a fixed frame; this needs a moving body"),
            ));
        }
        Ok(i)
    }

    fn check_element(&self, ck: &Checker, i: usize, e: &Element) -> Result<()> {
        let f = format!("element {:?}", e.name());
        if e.name().trim().is_empty() {
            return Err(ck.err(format!("element[{i}].name"), "must not be empty"));
        }
        let (a, b) = e.bodies();
        let ia = self
            .body_index(a)
            .ok_or_else(|| ck.err(format!("{f}.body_a"), format!("no body called {a:?}")))?;
        let ib = self
            .body_index(b)
            .ok_or_else(|| ck.err(format!("{f}.body_b"), format!("no body called {b:?}")))?;
        if ia == ib {
            return Err(ck.err(
                format!("{f}.body_b"),
                "an element must connect two different bodies",
            ));
        }
        if self.bodies[ia].kind == BodyKind::Fixed && self.bodies[ib].kind == BodyKind::Fixed {
            return Err(ck.err(
                format!("{f}.body_b"),
                "an element between two fixed frames does nothing",
            ));
        }
        if let Some((pa, pb)) = e.points() {
            ck.finite3(&format!("{f}.at_a"), &pa)?;
            ck.finite3(&format!("{f}.at_b"), &pb)?;
            if e.mirror_flag() && (pa[1] < 0.0 || pb[1] < 0.0 || (pa[1] == 0.0 && pb[1] == 0.0)) {
                return Err(ck.err(
                    format!("{f}.at_a[1]"),
                    "with mirror_y = true give the left (+y) copy: y must be positive at both ends",
                ));
            }
            let ca = self.bodies[ia].cg;
            let cb = self.bodies[ib].cg;
            let d: Vec<f64> = (0..3).map(|k| (cb[k] + pb[k]) - (ca[k] + pa[k])).collect();
            let along = match e {
                Element::Damper { axis, .. } => Some(axis.index()),
                _ => None,
            };
            let off: f64 = (0..3)
                .filter(|&k| Some(k) != along)
                .map(|k| d[k] * d[k])
                .sum::<f64>()
                .sqrt();
            if off > COINCIDENCE_TOL {
                return Err(ck.err(
                    format!("{f}.at_b"),
                    format!(
                        "the two attachment points must coincide in the reference state{} (check the body coordinates), they are {:.4} m apart",
                        if along.is_some() { " apart from an offset along the damper axis" } else { "" },
                        off
                    ),
                ));
            }
        }
        match e {
            Element::SpringDamper {
                stiffness, damping, ..
            } => {
                for k in 0..3 {
                    ck.non_negative(&format!("{f}.stiffness[{k}]"), stiffness[k])?;
                    ck.non_negative(&format!("{f}.damping[{k}]"), damping[k])?;
                }
                if stiffness.iter().chain(damping.iter()).all(|v| *v == 0.0) {
                    return Err(ck.err(
                        format!("{f}.stiffness"),
                        "all stiffnesses and dampings are zero",
                    ));
                }
            }
            Element::Damper {
                characteristic,
                series_stiffness,
                ..
            } => {
                match *characteristic {
                    DamperLaw::Linear { c } => ck.positive(&format!("{f}.characteristic.c"), c)?,
                    DamperLaw::Bilinear {
                        c_low,
                        knee_velocity,
                        c_high,
                    } => {
                        ck.positive(&format!("{f}.characteristic.c_low"), c_low)?;
                        ck.positive(&format!("{f}.characteristic.knee_velocity"), knee_velocity)?;
                        ck.non_negative(&format!("{f}.characteristic.c_high"), c_high)?;
                    }
                    DamperLaw::BlowOff {
                        c_low,
                        blow_off_force,
                        c_high,
                    } => {
                        ck.positive(&format!("{f}.characteristic.c_low"), c_low)?;
                        ck.positive(
                            &format!("{f}.characteristic.blow_off_force"),
                            blow_off_force,
                        )?;
                        ck.non_negative(&format!("{f}.characteristic.c_high"), c_high)?;
                    }
                }
                if let Some(k) = series_stiffness {
                    ck.positive(&format!("{f}.series_stiffness"), *k)?;
                }
            }
            Element::BumpStop {
                clearance,
                force_table,
                ..
            } => {
                ck.non_negative(&format!("{f}.clearance"), *clearance)?;
                if force_table.is_empty() {
                    return Err(ck.err(
                        format!("{f}.force_table"),
                        "needs at least one (displacement, force) pair",
                    ));
                }
                let mut prev = [*clearance, 0.0];
                for (k, p) in force_table.iter().enumerate() {
                    ck.finite(&format!("{f}.force_table[{k}][0]"), p[0])?;
                    ck.finite(&format!("{f}.force_table[{k}][1]"), p[1])?;
                    if p[0] <= prev[0] || p[1] < prev[1] {
                        return Err(ck.err(
                            format!("{f}.force_table[{k}]"),
                            format!(
                                "displacements must increase beyond the clearance and forces must not decrease: ({}, {}) after ({}, {})",
                                p[0], p[1], prev[0], prev[1]
                            ),
                        ));
                    }
                    prev = *p;
                }
            }
            Element::RotationalSpring {
                stiffness, damping, ..
            } => {
                for k in 0..3 {
                    ck.non_negative(&format!("{f}.stiffness[{k}]"), stiffness[k])?;
                    ck.non_negative(&format!("{f}.damping[{k}]"), damping[k])?;
                }
                if stiffness.iter().chain(damping.iter()).all(|v| *v == 0.0) {
                    return Err(ck.err(
                        format!("{f}.stiffness"),
                        "all stiffnesses and dampings are zero",
                    ));
                }
            }
            Element::AntiRollBar { roll_stiffness, .. } => {
                ck.positive(&format!("{f}.roll_stiffness"), *roll_stiffness)?;
            }
        }
        Ok(())
    }
}

/// The text of a vehicle file of at most [`MAX_VEHICLE_FILE_BYTES`] (so
/// `/dev/zero` is an error, not an endless read), UTF-8.
pub fn read_vehicle_file(path: &std::path::Path) -> Result<String> {
    use std::io::Read;
    let io = |e: std::io::Error| VehicleError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_VEHICLE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_VEHICLE_FILE_BYTES {
        return Err(VehicleError::Io {
            path: path.display().to_string(),
            message: format!(
                "larger than {} MiB, the limit for a vehicle file",
                MAX_VEHICLE_FILE_BYTES >> 20
            ),
        });
    }
    let text = String::from_utf8(bytes).map_err(|e| VehicleError::Io {
        path: path.display().to_string(),
        message: format!("not UTF-8 text ({e})"),
    })?;
    Ok(text)
}
