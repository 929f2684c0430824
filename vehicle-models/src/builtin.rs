//! The parameter sets embedded in the binary. Each file in `data/vehicles/`
//! carries the source of every number in its comments.

use crate::error::{Result, VehicleError};
use crate::schema::Vehicle;

/// Name of the default vehicle.
pub const DEFAULT_VEHICLE: &str = "crh380a";

/// (name, TOML text) of every built-in vehicle.
pub const BUILTIN_VEHICLES: [(&str, &str); 4] = [
    // Published CRH380A set (docs/rail.md §4.2), with its nonlinear dampers.
    ("crh380a", include_str!("../data/vehicles/crh380a.toml")),
    // Manchester Benchmark Vehicle 1 (Iwnicki 1998; docs/rail.md §4.1).
    (
        "manchester-coach",
        include_str!("../data/vehicles/manchester-coach.toml"),
    ),
    // Single wheelset on lateral and yaw springs (dytsi Cooperrider values).
    ("wheelset", include_str!("../data/vehicles/wheelset.toml")),
    // Manchester front bogie under a fixed frame with half the car-body weight.
    ("bogie", include_str!("../data/vehicles/bogie.toml")),
];

/// Names of the built-in vehicles.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN_VEHICLES.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of a built-in vehicle, comments included.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN_VEHICLES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}

/// Parses and validates a built-in vehicle.
pub fn load_builtin(name: &str) -> Result<Vehicle> {
    let text = builtin_text(name).ok_or_else(|| VehicleError::UnknownVehicle {
        name: name.to_string(),
        also: String::new(),
        available: builtin_names().join(", "),
    })?;
    Vehicle::from_toml_str(text, &format!("built-in vehicle {name:?}"))
}

/// The TOML text that [`load`] parses for `name_or_path` (a built-in's
/// embedded file or the file's contents, at most
/// [`crate::schema::MAX_VEHICLE_FILE_BYTES`]), with the name errors use.
pub fn source_text(name_or_path: &str) -> Result<(String, String)> {
    if let Some(t) = builtin_text(name_or_path) {
        return Ok((format!("built-in vehicle {name_or_path:?}"), t.to_string()));
    }
    let path = std::path::Path::new(name_or_path);
    if !path.exists() {
        return Err(VehicleError::UnknownVehicle {
            name: name_or_path.to_string(),
            also: ", and not an existing file either".to_string(),
            available: builtin_names().join(", "),
        });
    }
    let text = crate::schema::read_vehicle_file(path)?;
    Ok((path.display().to_string(), text))
}

/// Loads a built-in vehicle by name, or else a vehicle file by path.
pub fn load(name_or_path: &str) -> Result<Vehicle> {
    if builtin_text(name_or_path).is_some() {
        return load_builtin(name_or_path);
    }
    let path = std::path::Path::new(name_or_path);
    if path.exists() {
        return Vehicle::from_file(path);
    }
    Err(VehicleError::UnknownVehicle {
        name: name_or_path.to_string(),
        also: ", and not an existing file either".to_string(),
        available: builtin_names().join(", "),
    })
}
