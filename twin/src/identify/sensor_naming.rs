//! Sensor naming: a sensor list (groups such as `axlebox`, or sensor names of
//! the vehicle, each optionally with axes) resolved into accelerometer
//! channel names `acc_<sensor>_<axis>_mps2`, and the reading y₀ of a level
//! accelerometer at rest (m/s², +g on the vertical axis; `vehicle_models::frames`).

use super::*;

/// The accelerometer column name of a sensor axis (`acc_ab1L_z_mps2`).
pub fn acc_column(sensor: &str, axis: &str) -> String {
    format!("acc_{sensor}_{axis}_mps2")
}

/// One item of a sensor list: a sensor group (`axlebox`, `bogie`,
/// `bogie_end`, `carbody`) or a sensor name of the vehicle (`ab1L`), with the
/// axes to keep (`z`, `zy`, …; all three when `None`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensorItem {
    /// Group or sensor name.
    pub what: String,
    /// Axes among x, y, z, or `None` for all the twin has.
    pub axes: Option<String>,
}

impl std::fmt::Display for SensorItem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.axes {
            Some(a) => write!(f, "{}.{a}", self.what),
            None => write!(f, "{}", self.what),
        }
    }
}

/// The measured sensors of an identification: comma-separated items, each a
/// group or a sensor name, optionally followed by `.` and the axes to keep
/// (`carbody.z`, `ab1L.zy`). Parsing checks the syntax; the names are
/// checked against a vehicle by [`resolve_sensor_axes`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensorList(pub Vec<SensorItem>);

impl SensorList {
    /// All axes of the given groups.
    pub fn groups(groups: &[SensorGroup]) -> SensorList {
        SensorList(
            groups
                .iter()
                .map(|g| SensorItem {
                    what: group_name(*g).to_string(),
                    axes: None,
                })
                .collect(),
        )
    }

    /// The items as written (`["carbody.z", "ab1L.z"]`, summary.json's `sensors`).
    pub fn items(&self) -> Vec<String> {
        self.0.iter().map(|i| i.to_string()).collect()
    }
}

/// The sensor-list name of a group (as `SensorGroup::parse` reads it; also
/// the vehicle file's and the data tables' spelling).
pub fn group_name(g: SensorGroup) -> &'static str {
    match g {
        SensorGroup::Axlebox => "axlebox",
        SensorGroup::Bogie => "bogie",
        SensorGroup::BogieEnd => "bogie_end",
        SensorGroup::Carbody => "carbody",
    }
}

impl std::fmt::Display for SensorList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.items().join(","))
    }
}

impl std::str::FromStr for SensorList {
    type Err = anyhow::Error;
    fn from_str(list: &str) -> Result<SensorList> {
        let mut items = Vec::new();
        for item in list.split(',').map(str::trim) {
            if item.is_empty() {
                bail!("--sensors {list:?}: empty item");
            }
            let (what, axes) = match item.split_once('.') {
                Some((w, a)) => (w, Some(a.to_string())),
                None => (item, None),
            };
            if let Some(a) = &axes {
                if a.is_empty() || !a.chars().all(|c| "xyz".contains(c)) {
                    bail!("--sensors item {item:?}: axes after '.' must be letters among x, y, z");
                }
            }
            items.push(SensorItem {
                what: what.to_string(),
                axes,
            });
        }
        Ok(SensorList(items))
    }
}

/// Resolves a sensor list into accelerometer channel names (in vehicle file
/// order, axes z, y, x).
///
/// ```
/// let v = vehicle_models::builtin::load_builtin("crh380a").unwrap();
/// let list: twin::identify::SensorList = "bogie.z,ab1L.z".parse().unwrap();
/// let ch = twin::identify::resolve_sensors(&list, &v).unwrap();
/// assert_eq!(ch, ["acc_ab1L_z_mps2", "acc_bf1_z_mps2", "acc_bf2_z_mps2"]);
/// ```
pub fn resolve_sensors(list: &SensorList, vehicle: &Vehicle) -> Result<Vec<String>> {
    Ok(resolve_sensor_axes(list, vehicle)?
        .into_iter()
        .map(|(c, _)| c)
        .collect())
}

/// As [`resolve_sensors`], with a flag per channel: true when its axis was
/// named explicitly (`ab1L.z`), false when implied by a bare item (then an
/// axis the twin does not have is skipped rather than refused).
pub fn resolve_sensor_axes(list: &SensorList, vehicle: &Vehicle) -> Result<Vec<(String, bool)>> {
    let mut wanted: Vec<(String, String, bool)> = Vec::new(); // (sensor, axes, explicit)
    for it in &list.0 {
        let item = it.to_string();
        let what = it.what.as_str();
        let (axes, explicit) = match &it.axes {
            Some(a) => (a.clone(), true),
            None => ("zyx".to_string(), false),
        };
        let names: Vec<String> = if let Some(g) = SensorGroup::parse(what) {
            let n: Vec<String> = vehicle
                .sensors
                .iter()
                .filter(|s| s.group == g)
                .map(|s| s.name.clone())
                .collect();
            if n.is_empty() {
                bail!(
                    "--sensors item {item:?}: vehicle {:?} has no {what} sensors",
                    vehicle.name
                );
            }
            n
        } else if vehicle.sensors.iter().any(|s| s.name == what) {
            vec![what.to_string()]
        } else {
            bail!(
                "--sensors item {item:?}: neither a sensor group (axlebox, bogie, bogie_end, carbody) nor a sensor of vehicle {:?} ({})",
                vehicle.name,
                sensor_names(vehicle)
            );
        };
        for n in names {
            match wanted.iter_mut().find(|w| w.0 == n) {
                Some(w) => {
                    w.1.push_str(&axes);
                    w.2 |= explicit;
                }
                None => wanted.push((n, axes.clone(), explicit)),
            }
        }
    }
    let mut out = Vec::new();
    for s in &vehicle.sensors {
        if let Some((_, axes, explicit)) = wanted.iter().find(|w| w.0 == s.name) {
            for ax in ["z", "y", "x"] {
                if axes.contains(ax) {
                    out.push((acc_column(&s.name, ax), *explicit));
                }
            }
        }
    }
    Ok(out)
}

/// The reading of a level accelerometer at rest (+g vertical), the y₀ of the
/// deviation form.
pub fn rest_reading(output_name: &str) -> f64 {
    if output_name.starts_with("acc_") && output_name.ends_with("_z_mps2") {
        STANDARD_GRAVITY
    } else {
        0.0
    }
}

/// The vehicle's sensor names, comma-separated (for messages).
pub fn sensor_names(vehicle: &Vehicle) -> String {
    vehicle
        .sensors
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
