//! The channel map of a measured record (`channels.toml`): which column holds
//! the time and in what unit (or the fixed sample rate), and for every
//! accelerometer channel its column, the vehicle sensor and axis it belongs
//! to, its unit, its orientation on the vehicle, its coupling and an optional
//! calibration factor.
//!
//! Minimal file (one DC-coupled vertical axle-box channel in m/s², time in s):
//!
//! ```toml
//! [time]
//! column = "t"
//! unit = "s"
//!
//! [[channel]]
//! column = "AB1L_Z"
//! sensor = "ab1L"
//! axis = "z"
//! ```
//!
//! Every key:
//!
//! * `vehicle` (optional): built-in name or parameter file (a relative path
//!   resolves against the directory of `channels.toml`); `--vehicle` wins;
//! * `[time]`: `column` and `unit` (`s`, `ms`, `epoch_s`, `epoch_ms`), or
//!   `rate_hz` alone for a record without a time column (sample k at k/rate);
//!   `jitter_tolerance` (default 0.1): the largest deviation of one time step
//!   from the record's median step, as a fraction of that step, still taken
//!   as uniform sampling (see [`super::timestamps`]);
//! * `[[channel]]`: `column`; `sensor` (a sensor name of the vehicle, `ab1L`,
//!   `bf1`, `cb1`, …); `axis` (`x`, `y`, `z` of the track-following frame,
//!   `vehicle_models::frames`); `unit` (`mps2` default, or `g` =
//!   9.806 65 m/s²); `orientation` (default: along +axis): the direction in
//!   the vehicle frame (x forward, y left, z up) in which a positive reading
//!   points, as a vector `[x, y, z]` or `"z-down"` (= `[0, 0, -1]`); it must
//!   lie along the channel's axis, the sign is what it changes;
//!   `coupling`: `dc` (default; specific force including gravity, +9.81 m/s²
//!   on a level vertical axis at rest) or `ac` (the dynamic part only, as an
//!   IEPE sensor records it) with `corner_hz`, the −3 dB frequency of the
//!   sensor's first-order high-pass; `calibration` (default 1): a factor
//!   multiplying the column's values before the unit conversion.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// The standard acceleration of gravity g_n, m/s² (3rd CGPM 1901; BIPM, *The
/// International System of Units*, 9th ed. 2019, §2.3.4 note), the factor of
/// the unit `g`.
pub const G_N: f64 = 9.80665;

/// Default jitter tolerance, fraction of the median time step.
pub const DEFAULT_JITTER_TOLERANCE: f64 = 0.1;

/// Unit of a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum TimeUnit {
    /// Seconds from any origin.
    #[serde(rename = "s")]
    Seconds,
    /// Milliseconds from any origin.
    #[serde(rename = "ms")]
    Milliseconds,
    /// Seconds since the Unix epoch.
    #[serde(rename = "epoch_s")]
    EpochSeconds,
    /// Milliseconds since the Unix epoch.
    #[serde(rename = "epoch_ms")]
    EpochMilliseconds,
}

impl TimeUnit {
    /// Seconds per unit.
    pub fn seconds(self) -> f64 {
        match self {
            TimeUnit::Seconds | TimeUnit::EpochSeconds => 1.0,
            TimeUnit::Milliseconds | TimeUnit::EpochMilliseconds => 1e-3,
        }
    }
}

/// The `[time]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Time column.
    pub column: Option<String>,
    /// Its unit.
    pub unit: Option<TimeUnit>,
    /// Fixed sample rate, Hz (no time column).
    pub rate_hz: Option<f64>,
    /// Jitter tolerance, fraction of the median step.
    pub jitter_tolerance: Option<f64>,
}

/// Unit of an acceleration column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
pub enum AccelUnit {
    /// m/s².
    #[serde(rename = "mps2")]
    #[default]
    Mps2,
    /// Standard gravities.
    #[serde(rename = "g")]
    G,
}

impl AccelUnit {
    /// m/s² per unit.
    pub fn factor(self) -> f64 {
        match self {
            AccelUnit::Mps2 => 1.0,
            AccelUnit::G => G_N,
        }
    }
}

/// Coupling of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
pub enum Coupling {
    /// Specific force including gravity.
    #[serde(rename = "dc")]
    #[default]
    Dc,
    /// Dynamic part only (first-order high-pass at `corner_hz`).
    #[serde(rename = "ac")]
    Ac,
}

/// An orientation as written: a vector or a named direction.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum OrientationSpec {
    /// Direction vector in the vehicle frame.
    Vector([f64; 3]),
    /// Named direction (`z-down`).
    Named(String),
}

/// One `[[channel]]` entry as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Column of the data file.
    pub column: String,
    /// Sensor name of the vehicle.
    pub sensor: String,
    /// Axis `x`, `y` or `z`.
    pub axis: String,
    /// Unit.
    #[serde(default)]
    pub unit: AccelUnit,
    /// Orientation (default +axis).
    pub orientation: Option<OrientationSpec>,
    /// Coupling.
    #[serde(default)]
    pub coupling: Coupling,
    /// High-pass corner of an AC-coupled channel, Hz.
    pub corner_hz: Option<f64>,
    /// Calibration factor (default 1).
    pub calibration: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    vehicle: Option<String>,
    time: TimeSpec,
    #[serde(default)]
    channel: Vec<ChannelSpec>,
}

/// How the sample times are given.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeBase {
    /// A column in a unit.
    Column {
        /// Column name.
        column: String,
        /// Unit.
        unit: TimeUnit,
    },
    /// A fixed rate, Hz.
    Rate(f64),
}

/// One validated channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Column of the data file.
    pub column: String,
    /// Sensor name of the vehicle.
    pub sensor: String,
    /// Axis `x`, `y` or `z`.
    pub axis: char,
    /// m/s² per column unit, calibration included.
    pub factor: f64,
    /// +1 when a positive reading points along +axis, −1 when along −axis.
    pub sign: f64,
    /// `Some(f_c)` Hz for an AC-coupled channel.
    pub ac_corner_hz: Option<f64>,
    /// Unit as written (`mps2`, `g`).
    pub unit: AccelUnit,
}

impl Channel {
    /// The run-folder column name of the channel (`acc_ab1L_z_mps2`).
    pub fn acc_name(&self) -> String {
        crate::identify::acc_column(&self.sensor, &self.axis.to_string())
    }
}

/// A validated channel map.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelMap {
    /// The file it was read from.
    pub path: PathBuf,
    /// Vehicle named in the file, relative paths resolved against its directory.
    pub vehicle: Option<String>,
    /// Time base.
    pub time: TimeBase,
    /// Jitter tolerance, fraction of the median step.
    pub jitter_tolerance: f64,
    /// Channels in file order.
    pub channels: Vec<Channel>,
}

impl ChannelMap {
    /// Reads and validates `channels.toml`.
    pub fn from_file(path: &Path) -> Result<ChannelMap> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        ChannelMap::from_toml_str(&text, path)
    }

    /// Parses and validates the text of a channel map; `path` names it in
    /// errors and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<ChannelMap> {
        let src = path.display();
        let f: FileSpec = toml::from_str(text).map_err(|e| anyhow::anyhow!("{src}: {e}"))?;
        let time = match (&f.time.column, f.time.unit, f.time.rate_hz) {
            (Some(c), Some(u), None) => TimeBase::Column {
                column: c.clone(),
                unit: u,
            },
            (None, None, Some(r)) if r.is_finite() && r > 0.0 => TimeBase::Rate(r),
            (None, None, Some(r)) => {
                bail!("{src}: [time] rate_hz = {r}: expected a finite rate > 0 Hz")
            }
            (Some(_), None, _) => {
                bail!("{src}: [time] has `column` but no `unit` (s, ms, epoch_s or epoch_ms)")
            }
            (None, Some(_), _) => bail!("{src}: [time] has `unit` but no `column`"),
            _ => bail!(
                "{src}: [time] needs either `column` and `unit` (s, ms, epoch_s, epoch_ms) or `rate_hz` alone"
            ),
        };
        let jitter_tolerance = f.time.jitter_tolerance.unwrap_or(DEFAULT_JITTER_TOLERANCE);
        if !(jitter_tolerance.is_finite() && jitter_tolerance > 0.0 && jitter_tolerance < 0.5) {
            bail!(
                "{src}: [time] jitter_tolerance = {jitter_tolerance}: expected a fraction of the median step in (0, 0.5)"
            );
        }
        if f.channel.is_empty() {
            bail!("{src}: no [[channel]] entry; at least one accelerometer channel is needed");
        }
        let mut channels: Vec<Channel> = Vec::with_capacity(f.channel.len());
        for (i, c) in f.channel.iter().enumerate() {
            let ch = validate_channel(c).map_err(|e| {
                anyhow::anyhow!("{src}: [[channel]] {} (column {:?}): {e}", i + 1, c.column)
            })?;
            if let TimeBase::Column { column, .. } = &time {
                if &ch.column == column {
                    bail!(
                        "{src}: [[channel]] {}: column {:?} is the time column",
                        i + 1,
                        ch.column
                    );
                }
            }
            if let Some(o) = channels.iter().find(|o| o.acc_name() == ch.acc_name()) {
                bail!(
                    "{src}: [[channel]] {}: sensor {} axis {} is already given by column {:?}",
                    i + 1,
                    ch.sensor,
                    ch.axis,
                    o.column
                );
            }
            channels.push(ch);
        }
        let vehicle = f.vehicle.map(|v| resolve_relative(&v, path));
        Ok(ChannelMap {
            path: path.to_path_buf(),
            vehicle,
            time,
            jitter_tolerance,
            channels,
        })
    }
}

/// A name that is a relative path existing next to `file` resolves against
/// `file`'s directory; anything else (a built-in name, an absolute path) is
/// returned as written.
pub fn resolve_relative(name: &str, file: &Path) -> String {
    let p = Path::new(name);
    if p.is_absolute() {
        return name.to_string();
    }
    let dir = file.parent().unwrap_or(Path::new(""));
    let joined = dir.join(p);
    if joined.exists() {
        joined.display().to_string()
    } else {
        name.to_string()
    }
}

fn validate_channel(c: &ChannelSpec) -> Result<Channel> {
    let axis = match c.axis.as_str() {
        "x" => 'x',
        "y" => 'y',
        "z" => 'z',
        a => bail!("axis {a:?}: expected x, y or z"),
    };
    let e = match axis {
        'x' => 0,
        'y' => 1,
        _ => 2,
    };
    let dir = match &c.orientation {
        None => {
            let mut d = [0.0; 3];
            d[e] = 1.0;
            d
        }
        Some(OrientationSpec::Named(n)) if n == "z-down" => [0.0, 0.0, -1.0],
        Some(OrientationSpec::Named(n)) if n == "z-up" => [0.0, 0.0, 1.0],
        Some(OrientationSpec::Named(n)) => {
            bail!("orientation {n:?}: expected \"z-down\", \"z-up\" or a vector [x, y, z]")
        }
        Some(OrientationSpec::Vector(v)) => *v,
    };
    let norm = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        bail!("orientation {dir:?}: expected a finite non-zero vector");
    }
    let along = dir[e] / norm;
    // a direction off the axis would read a mix of axes, which is not one
    // channel of the twin: only the sign of the axis is accepted
    if (along.abs() - 1.0).abs() > 1e-9 {
        bail!(
            "orientation {dir:?} is not along the {axis} axis (cosine {along:.6}); give the axis the sensor measures along and its sign (e.g. [0, 0, -1] or \"z-down\" for axis z)"
        );
    }
    let ac_corner_hz = match (c.coupling, c.corner_hz) {
        (Coupling::Dc, None) => None,
        (Coupling::Dc, Some(_)) => bail!("corner_hz is given but coupling is dc"),
        (Coupling::Ac, Some(f)) if f.is_finite() && f > 0.0 && f < 100.0 => Some(f),
        (Coupling::Ac, Some(f)) => {
            bail!("corner_hz = {f}: expected a high-pass corner in (0, 100) Hz")
        }
        (Coupling::Ac, None) => bail!(
            "coupling = \"ac\" needs corner_hz, the −3 dB frequency of the sensor's high-pass (data sheet or calibration)"
        ),
    };
    let cal = c.calibration.unwrap_or(1.0);
    if !(cal.is_finite() && cal != 0.0) {
        bail!("calibration = {cal}: expected a finite non-zero factor");
    }
    Ok(Channel {
        column: c.column.clone(),
        sensor: c.sensor.clone(),
        axis,
        factor: cal * c.unit.factor(),
        sign: along.signum(),
        ac_corner_hz,
        unit: c.unit,
    })
}

/// A channel map to edit: one channel per axis of every sensor of `vehicle`
/// in `sensors` (twin channel names `acc_<sensor>_<axis>_mps2` as columns),
/// time in s, DC-coupled, m/s², along +axis; comments say what to change.
pub fn template(
    vehicle_name: &str,
    vehicle: &vehicle_models::Vehicle,
    channels: &[String],
) -> String {
    let mut s = String::new();
    s.push_str(
        "# Channel map of a measured record for `railtwin identify --data FILE --channels THIS`.\n",
    );
    s.push_str(
        "# Edit `column` to the names in your file; every key is described in the railtwin\n",
    );
    s.push_str("# README, \"Your own measurements\".\n");
    s.push_str(&format!("vehicle = {vehicle_name:?}\n\n"));
    s.push_str("[time]\n");
    s.push_str("column = \"t_s\"\n");
    s.push_str("unit = \"s\"              # s | ms | epoch_s | epoch_ms  (or drop both and give rate_hz = ...)\n");
    s.push_str(&format!(
        "jitter_tolerance = {DEFAULT_JITTER_TOLERANCE}   # largest step deviation from the median step, fraction of it\n"
    ));
    for c in channels {
        let Some((sensor, axis)) = c
            .strip_prefix("acc_")
            .and_then(|r| r.strip_suffix("_mps2"))
            .and_then(|r| r.rsplit_once('_'))
        else {
            continue;
        };
        let group = vehicle
            .sensors
            .iter()
            .find(|x| x.name == sensor)
            .map(|x| format!("{:?}", x.group).to_lowercase())
            .unwrap_or_default();
        s.push_str(&format!(
            "\n[[channel]]   # {group} sensor {sensor}, axis {axis}\n"
        ));
        s.push_str(&format!("column = {c:?}\n"));
        s.push_str(&format!("sensor = {sensor:?}\n"));
        s.push_str(&format!("axis = {axis:?}\n"));
        s.push_str("unit = \"mps2\"           # mps2 | g\n");
        let o = match axis {
            "x" => "[1.0, 0.0, 0.0]",
            "y" => "[0.0, 1.0, 0.0]",
            _ => "[0.0, 0.0, 1.0]",
        };
        s.push_str(&format!(
            "orientation = {o}   # direction of a positive reading (x forward, y left, z up); \"z-down\" for a sensor mounted upside down\n"
        ));
        s.push_str("coupling = \"dc\"         # dc (with gravity) | ac (IEPE: add corner_hz = 0.5, the high-pass corner)\n");
        s.push_str("calibration = 1.0        # factor on the column's values\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ChannelMap> {
        ChannelMap::from_toml_str(text, Path::new("dir/channels.toml"))
    }

    #[test]
    fn the_minimal_file_reads_with_its_defaults() {
        let m = parse(
            "[time]\ncolumn = \"t\"\nunit = \"s\"\n[[channel]]\ncolumn = \"A\"\nsensor = \"ab1L\"\naxis = \"z\"\n",
        )
        .unwrap();
        assert_eq!(m.jitter_tolerance, DEFAULT_JITTER_TOLERANCE);
        let c = &m.channels[0];
        assert_eq!((c.factor, c.sign, c.ac_corner_hz), (1.0, 1.0, None));
        assert_eq!(c.acc_name(), "acc_ab1L_z_mps2");
    }

    #[test]
    fn units_orientation_coupling_and_calibration_combine() {
        let m = parse(
            "[time]\nrate_hz = 5120\n[[channel]]\ncolumn = \"A\"\nsensor = \"ab1L\"\naxis = \"z\"\nunit = \"g\"\norientation = \"z-down\"\ncoupling = \"ac\"\ncorner_hz = 0.5\ncalibration = 1.02\n[[channel]]\ncolumn = \"B\"\nsensor = \"ab1L\"\naxis = \"y\"\norientation = [0, -2, 0]\n",
        )
        .unwrap();
        assert_eq!(m.time, TimeBase::Rate(5120.0));
        let a = &m.channels[0];
        assert!((a.factor - 1.02 * 9.80665).abs() < 1e-15);
        assert_eq!((a.sign, a.ac_corner_hz), (-1.0, Some(0.5)));
        assert_eq!(m.channels[1].sign, -1.0);
    }

    #[test]
    fn bad_entries_are_named() {
        let head = "[time]\ncolumn = \"t\"\nunit = \"s\"\n[[channel]]\ncolumn = \"A\"\nsensor = \"ab1L\"\n";
        let cases = [
            ("axis = \"w\"\n", "axis \"w\""),
            (
                "axis = \"z\"\norientation = [0, 1, 1]\n",
                "not along the z axis",
            ),
            ("axis = \"z\"\ncoupling = \"ac\"\n", "needs corner_hz"),
            ("axis = \"z\"\ncalibration = 0\n", "calibration = 0"),
            ("axis = \"z\"\nunit = \"mg\"\n", "unknown variant"),
        ];
        for (tail, frag) in cases {
            let e = parse(&format!("{head}{tail}")).unwrap_err().to_string();
            assert!(
                e.contains("channels.toml") && e.contains(frag),
                "{tail}: {e}"
            );
        }
        let e = parse(
            "[time]\ncolumn = \"t\"\n[[channel]]\ncolumn = \"A\"\nsensor = \"a\"\naxis = \"z\"\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("no `unit`"), "{e}");
        let e = parse(&format!(
            "{head}axis = \"z\"\n[[channel]]\ncolumn = \"B\"\nsensor = \"ab1L\"\naxis = \"z\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("already given by column \"A\""), "{e}");
    }
}
