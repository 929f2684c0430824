//! External contact-geometry tables: a CSV file with the wheelset's lateral
//! shift y and, per wheel, rolling radius r, contact angle δ and contact
//! position, optionally the Hertz semi-axes a, b and Kalker's coefficients
//! C11, C22, C23, as MBS preprocessors write them (rolling-radius and
//! contact-angle tables versus y).
//!
//! # Columns (units in the header)
//! `y_m` or `y_mm`; per side `left`/`right`: `r_<side>_m|mm`,
//! `angle_<side>_rad|deg`, one contact position `ycp_wheel_<side>_m|mm`,
//! `ycp_rail_<side>_m|mm` or `ycp_track_<side>_m|mm` (wheel or rail profile
//! frame, or track frame), and optionally `a_<side>_m|mm`, `b_<side>_m|mm`,
//! `c11_<side>`, `c22_<side>`, `c23_<side>`. The project's own
//! `railtwin contact table` output reads as it is (its other columns are
//! ignored). Signs as in [`crate::contact`]: y positive to the left, contact
//! angles positive on the left tread and negative on the right one.
//!
//! # Validation
//! y strictly increasing, every value finite, each quantity given for both
//! wheels (a table with one side missing is refused, naming the column), r,
//! a, b > 0. Left/right symmetry is measured, not assumed
//! ([`ContactTable::asymmetry`]): for a symmetric wheelset on symmetric
//! track r_R(y) = r_L(−y) and δ_R(y) = −δ_L(−y).
//!
//! # Interpolation
//! Every column is interpolated by the C² natural cubic spline of
//! [`track_data::spline`] (de Boor 2001, ch. IV); derivatives are the spline's.
//! The linear quantities at the centre are the conicity
//! λ = ½ d(r_L − r_R)/dy and the contact-angle slope ε = ½ d(δ_L + δ_R)/dy
//! (signed angles: δ_R < 0, so δ_L + δ_R is the difference of their
//! magnitudes), both at y = 0.

use std::path::Path;

use track_data::spline::{CubicSpline, EndCondition};

use crate::sim_error::{SimError, SimResult};

/// Which frame the contact positions are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PositionFrame {
    /// Wheel profile frame (`ycp_wheel_*`).
    Wheel,
    /// Rail profile frame (`ycp_rail_*`).
    Rail,
    /// Track frame, lateral distance from the track centre line (`ycp_track_*`).
    Track,
}

/// The columns of one wheel, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelColumns {
    /// Rolling radius, m.
    pub r: Vec<f64>,
    /// Contact angle, rad.
    pub angle: Vec<f64>,
    /// Contact position, m (frame: [`ContactTable::position_frame`]).
    pub position: Vec<f64>,
    /// Hertz semi-axes a, b (m) and Kalker's C11, C22, C23, when given.
    pub hertz: Option<[Vec<f64>; 5]>,
}

/// A validated external contact table.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTable {
    /// Lateral shift of the wheelset, m, strictly increasing.
    pub y: Vec<f64>,
    /// Left and right wheel.
    pub wheels: [WheelColumns; 2],
    /// Frame of the contact positions.
    pub position_frame: PositionFrame,
    /// Where the table was read from (for messages).
    pub source: String,
}

/// Largest left/right asymmetry of a table on its mirrored grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asymmetry {
    /// max |r_R(y) − r_L(−y)|, m.
    pub radius_m: f64,
    /// max |δ_R(y) + δ_L(−y)|, rad.
    pub angle_rad: f64,
}

/// Centre values of a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreValues {
    /// Rolling radii at y = 0, m.
    pub radius_m: [f64; 2],
    /// Contact angles at y = 0, rad.
    pub angle_rad: [f64; 2],
    /// Conicity λ = ½ d(r_L − r_R)/dy at y = 0.
    pub conicity: f64,
    /// Contact-angle slope ε = ½ d(δ_L + δ_R)/dy at y = 0 (signed angles), rad/m.
    pub angle_slope_per_m: f64,
}

const SIDES: [&str; 2] = ["left", "right"];

/// A column found in the header: its index and the factor to SI.
fn find(header: &[String], stem: &str, units: &[(&str, f64)]) -> Option<(usize, f64)> {
    units.iter().find_map(|(u, f)| {
        let name = if u.is_empty() {
            stem.to_string()
        } else {
            format!("{stem}_{u}")
        };
        header.iter().position(|h| *h == name).map(|i| (i, *f))
    })
}

const LENGTH: [(&str, f64); 2] = [("m", 1.0), ("mm", 1e-3)];
const ANGLE: [(&str, f64); 2] = [("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)];
const PLAIN: [(&str, f64); 1] = [("", 1.0)];

impl ContactTable {
    /// Reads and validates a table file.
    pub fn load(path: &Path) -> SimResult<ContactTable> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        ContactTable::from_csv_str(&text, &path.display().to_string())
    }

    /// Parses and validates CSV text; lines starting with `#` are comments.
    pub fn from_csv_str(text: &str, source: &str) -> SimResult<ContactTable> {
        let bad = |line: usize, msg: String| SimError::invalid(source, format!("line {line}"), msg);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hline, htext) = lines
            .next()
            .ok_or_else(|| SimError::invalid(source, "header", "the file has no header line"))?;
        let header: Vec<String> = htext.split(',').map(|h| h.trim().to_string()).collect();
        let need = |stem: &str, units: &[(&str, f64)]| -> SimResult<(usize, f64)> {
            find(&header, stem, units).ok_or_else(|| {
                let spellings: Vec<String> =
                    units.iter().map(|(u, _)| format!("{stem}_{u}")).collect();
                bad(
                    hline,
                    format!(
                        "no column {} (a contact table needs y and, for both wheels, r, angle and a contact position)",
                        spellings.join(" or ")
                    ),
                )
            })
        };
        let y_col = need("y", &LENGTH)?;
        let mut frame = None;
        let mut cols = Vec::new();
        for side in SIDES {
            let r = need(&format!("r_{side}"), &LENGTH)?;
            let angle = need(&format!("angle_{side}"), &ANGLE)?;
            let (pos, f) = [
                ("wheel", PositionFrame::Wheel),
                ("rail", PositionFrame::Rail),
                ("track", PositionFrame::Track),
            ]
            .into_iter()
            .find_map(|(n, fr)| find(&header, &format!("ycp_{n}_{side}"), &LENGTH).map(|c| (c, fr)))
            .ok_or_else(|| {
                bad(
                    hline,
                    format!(
                        "no contact position of the {side} wheel (ycp_wheel_{side}_m, ycp_rail_{side}_m or ycp_track_{side}_m)"
                    ),
                )
            })?;
            if frame.is_some_and(|fr| fr != f) {
                return Err(bad(
                    hline,
                    "the contact positions of the two wheels are in different frames".into(),
                ));
            }
            frame = Some(f);
            let hertz_cols = [
                find(&header, &format!("a_{side}"), &LENGTH),
                find(&header, &format!("b_{side}"), &LENGTH),
                find(&header, &format!("c11_{side}"), &PLAIN),
                find(&header, &format!("c22_{side}"), &PLAIN),
                find(&header, &format!("c23_{side}"), &PLAIN),
            ];
            cols.push((r, angle, pos, hertz_cols));
        }
        // Optional Hertz columns: all five for both wheels, or none.
        let given: Vec<bool> = cols
            .iter()
            .flat_map(|c| c.3.iter().map(|x| x.is_some()))
            .collect();
        let with_hertz = given.iter().all(|&g| g);
        if !with_hertz && given.iter().any(|&g| g) {
            let missing: Vec<String> = SIDES
                .iter()
                .flat_map(|s| {
                    ["a", "b", "c11", "c22", "c23"]
                        .iter()
                        .map(move |q| format!("{q}_{s}"))
                })
                .zip(&given)
                .filter(|(_, g)| !**g)
                .map(|(n, _)| n)
                .collect();
            return Err(bad(
                hline,
                format!(
                    "Hertz/Kalker columns are given only in part: missing {} (give a, b, c11, c22, c23 for both wheels, or none)",
                    missing.join(", ")
                ),
            ));
        }
        let ncols = header.len();
        let mut y = Vec::new();
        let mut data: Vec<Vec<f64>> = vec![Vec::new(); 2 * 8];
        for (ln, l) in lines {
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            if cells.len() != ncols {
                return Err(bad(
                    ln,
                    format!("{} fields, the header has {ncols}", cells.len()),
                ));
            }
            let num = |(i, f): (usize, f64)| -> SimResult<f64> {
                match cells[i].parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v * f),
                    _ => Err(bad(
                        ln,
                        format!("{} is {:?}, expected a finite number", header[i], cells[i]),
                    )),
                }
            };
            let yv = num(y_col)?;
            if let Some(&prev) = y.last() {
                if yv <= prev {
                    return Err(bad(
                        ln,
                        format!("y = {yv} m does not increase (previous {prev} m)"),
                    ));
                }
            }
            y.push(yv);
            for (s, c) in cols.iter().enumerate() {
                let base = 8 * s;
                data[base].push(num(c.0)?);
                data[base + 1].push(num(c.1)?);
                data[base + 2].push(num(c.2)?);
                if with_hertz {
                    for (q, h) in c.3.iter().enumerate() {
                        if let Some(h) = h {
                            data[base + 3 + q].push(num(*h)?);
                        }
                    }
                }
                for (k, name) in [(0, "r"), (3, "a"), (4, "b")] {
                    if let Some(&v) = data[base + k].last() {
                        if (k == 0 || with_hertz) && v <= 0.0 {
                            return Err(bad(
                                ln,
                                format!("{name}_{} = {v} m, expected > 0", SIDES[s]),
                            ));
                        }
                    }
                }
            }
        }
        if y.len() < 4 {
            return Err(SimError::invalid(
                source,
                "rows",
                format!("{} data rows, a spline table needs at least 4", y.len()),
            ));
        }
        let mut it = data.into_iter();
        let mut wheel = || {
            let r = it.next().unwrap_or_default();
            let angle = it.next().unwrap_or_default();
            let position = it.next().unwrap_or_default();
            let h: Vec<Vec<f64>> = (0..5).map(|_| it.next().unwrap_or_default()).collect();
            let hertz = with_hertz.then(|| {
                [
                    h[0].clone(),
                    h[1].clone(),
                    h[2].clone(),
                    h[3].clone(),
                    h[4].clone(),
                ]
            });
            WheelColumns {
                r,
                angle,
                position,
                hertz,
            }
        };
        let left = wheel();
        let right = wheel();
        Ok(ContactTable {
            y,
            wheels: [left, right],
            position_frame: frame.unwrap_or(PositionFrame::Wheel),
            source: source.to_string(),
        })
    }

    /// The range of y covered, m.
    pub fn range(&self) -> (f64, f64) {
        (self.y[0], self.y[self.y.len() - 1])
    }

    /// Errors naming the table unless it covers |y| ≤ `half_range_m`.
    pub fn check_covers(&self, half_range_m: f64) -> SimResult<()> {
        let (lo, hi) = self.range();
        if lo > -half_range_m || hi < half_range_m {
            return Err(SimError::invalid(
                self.source.clone(),
                "y range",
                format!(
                    "the table covers y = {:.3}…{:.3} mm, the use needs ±{:.3} mm",
                    lo * 1e3,
                    hi * 1e3,
                    half_range_m * 1e3
                ),
            ));
        }
        Ok(())
    }

    fn spline(&self, v: &[f64]) -> SimResult<CubicSpline> {
        CubicSpline::new(self.y.clone(), v.to_vec(), EndCondition::Natural)
            .map_err(|e| SimError::invalid(self.source.clone(), "spline", e.to_string()))
    }

    /// The left/right asymmetry on the part of the grid that is its own mirror
    /// (y_i = −y_{n−1−i} within 1e-9 m); `None` if the grid is not symmetric.
    pub fn asymmetry(&self) -> Option<Asymmetry> {
        let n = self.y.len();
        if (0..n).any(|i| (self.y[i] + self.y[n - 1 - i]).abs() > 1e-9) {
            return None;
        }
        let [l, r] = &self.wheels;
        let mut a = Asymmetry {
            radius_m: 0.0,
            angle_rad: 0.0,
        };
        for i in 0..n {
            let j = n - 1 - i;
            a.radius_m = a.radius_m.max((r.r[i] - l.r[j]).abs());
            a.angle_rad = a.angle_rad.max((r.angle[i] + l.angle[j]).abs());
        }
        Some(a)
    }

    /// Radii, contact angles and their slopes at y = 0 (splines, module doc).
    pub fn centre(&self) -> SimResult<CentreValues> {
        self.check_covers(0.0)?;
        let [l, r] = &self.wheels;
        let (rl, rr) = (
            self.spline(&l.r)?.evaluate(0.0),
            self.spline(&r.r)?.evaluate(0.0),
        );
        let (al, ar) = (
            self.spline(&l.angle)?.evaluate(0.0),
            self.spline(&r.angle)?.evaluate(0.0),
        );
        Ok(CentreValues {
            radius_m: [rl.value, rr.value],
            angle_rad: [al.value, ar.value],
            conicity: 0.5 * (rl.first_derivative - rr.first_derivative),
            angle_slope_per_m: 0.5 * (al.first_derivative + ar.first_derivative),
        })
    }

    /// Δr(y) = r_L − r_R on the table's grid (for the EN 15302 conicity).
    pub fn delta_r(&self) -> (Vec<f64>, Vec<f64>) {
        let [l, r] = &self.wheels;
        (
            self.y.clone(),
            l.r.iter().zip(&r.r).map(|(a, b)| a - b).collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coned wheelset: r = r0 ± λ y, δ = ±(δ0 + ε y) on both sides.
    fn cone(lambda: f64, extra: &str) -> String {
        let mut t = format!(
            "# test cone\ny_mm,r_left_m,r_right_m,angle_left_rad,angle_right_rad,ycp_wheel_left_mm,ycp_wheel_right_mm{extra}\n"
        );
        for i in -10..=10 {
            let y = i as f64 * 1e-3;
            t.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                y * 1e3,
                0.46 + lambda * y,
                0.46 - lambda * y,
                0.05 + 2.0 * y,
                -(0.05 - 2.0 * y),
                -y * 1e3,
                y * 1e3
            ));
        }
        t
    }

    #[test]
    fn a_cone_table_gives_its_conicity_and_angle_slope() {
        let t = ContactTable::from_csv_str(&cone(0.2, ""), "cone.csv").unwrap();
        let c = t.centre().unwrap();
        assert!((c.conicity - 0.2).abs() < 1e-9, "{c:?}");
        assert!((c.angle_slope_per_m - 2.0).abs() < 1e-9, "{c:?}");
        assert!((c.angle_rad[0] - 0.05).abs() < 1e-12);
        let a = t.asymmetry().unwrap();
        assert!(a.radius_m < 1e-12 && a.angle_rad < 1e-12, "{a:?}");
        assert!(t.check_covers(0.01).is_ok());
        let e = t.check_covers(0.012).unwrap_err().to_string();
        assert!(e.contains("cone.csv") && e.contains("±12.000 mm"), "{e}");
    }

    #[test]
    fn bad_tables_name_the_column_or_line() {
        let good = cone(0.2, "");
        let e = ContactTable::from_csv_str(&good.replace("r_right_m", "r_rite_m"), "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r_right_m") && e.contains("t.csv"), "{e}");
        let lines: Vec<&str> = good.lines().collect();
        let mut swapped = lines.clone();
        swapped.swap(5, 6);
        let e = ContactTable::from_csv_str(&swapped.join("\n"), "t.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 7") && e.contains("does not increase"),
            "{e}"
        );
        let nan = good.replacen("0.46,", "NaN,", 1);
        let e = ContactTable::from_csv_str(&nan, "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r_left_m") && e.contains("finite"), "{e}");
        let e = ContactTable::from_csv_str(&cone(0.2, ",a_left_m"), "t.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("only in part") && e.contains("c23_right") && !e.contains("a_left,"),
            "{e}"
        );
    }
}
