//! The TOML form of a line and its validation.
//!
//! ```toml
//! [line]
//! name = "example"
//! # rail_centres_m = 1.5      # e, default: standard gauge
//! # max_cant_m = 0.175        # default: the 175 mm of the Chinese HSR codes (docs/track.md §4)
//! [[line.element]]
//! kind = "straight"
//! length_m = 500
//! [[line.element]]
//! kind = "transition"         # from the previous element's end curvature and cant
//! shape = "cubic-parabola"    # or "clothoid" (default)
//! length_m = 300
//! radius_end_m = 7000         # signed: > 0 turns left; omit for a transition to a straight
//! cant_end_m = 0.107          # ≥ 0, raises the outer rail
//! [[line.element]]
//! kind = "curve"
//! length_m = 1000
//! radius_m = 7000
//! cant_m = 0.107
//! [[line.vertical]]           # optional; the grade is 0 without any
//! kind = "grade"              # constant grade
//! length_m = 2000
//! grade = 0.0
//! [[line.vertical]]
//! kind = "vertical-curve"     # grade linear in s from the previous end
//! length_m = 500
//! grade_end = 0.005
//! ```
//!
//! The first element may start on a curve (a line taken from the middle of a
//! route). Every element is checked and an error names it (`line.element #3 (curve)`):
//! a length that is not > 0, a radius that is zero, not finite or below
//! [`MIN_RADIUS_M`], a cant that is negative or above `max_cant_m`, fields that
//! do not belong to the kind, and joins where the curvature or the cant would
//! jump (a curve must be reached through a transition; the cubic parabola is
//! checked against the radius it was designed for, see [`super::segment`]).
//! A clothoid's `length_m` is its arc length; a cubic parabola's is its length
//! along the tangent at its straight end (the design codes' transition length).

use serde::{Deserialize, Serialize};

use super::{Line, Piece, Segment, VerticalPiece};
use crate::error::{Error, Result};

/// Smallest accepted |radius|, m (a railtwin choice: the track-following frame
/// and the tabulated contact geometry assume R much larger than the gauge).
pub const MIN_RADIUS_M: f64 = 50.0;

/// Largest cubic-parabola ratio X/(2R) accepted (the tangent angle atan(X/(2R))
/// stays below 0.2 rad, where its abscissa solver converges to machine precision).
pub const MAX_CUBIC_PARABOLA_RATIO: f64 = 0.2;

/// Relative tolerance of the curvature at a join.
const JOIN_TOLERANCE: f64 = 1e-9;

fn default_rail_centres() -> f64 {
    super::STANDARD_RAIL_CENTRES_M
}
fn default_max_cant() -> f64 {
    super::DEFAULT_MAX_CANT_M
}

/// The file form of a line: a `[line]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineFile {
    /// The line.
    pub line: LineSpec,
}

/// A line as written in TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Name shown in tables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Distance of the rail centres e, m.
    #[serde(default = "default_rail_centres")]
    pub rail_centres_m: f64,
    /// Largest accepted cant, m.
    #[serde(default = "default_max_cant")]
    pub max_cant_m: f64,
    /// Plan elements in order.
    #[serde(default)]
    pub element: Vec<ElementSpec>,
    /// Vertical pieces in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vertical: Vec<VerticalSpec>,
}

/// One plan element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// `straight`, `transition` or `curve`.
    pub kind: String,
    /// Length, m.
    pub length_m: f64,
    /// Radius of a curve, m (signed: > 0 to the left).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Cant of a curve, m (≥ 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cant_m: Option<f64>,
    /// End radius of a transition, m (signed; absent: ends on a straight).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_end_m: Option<f64>,
    /// End cant of a transition, m (≥ 0; absent: 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cant_end_m: Option<f64>,
    /// Transition shape: `clothoid` (default) or `cubic-parabola`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
}

/// One vertical piece.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalSpec {
    /// `grade` (constant) or `vertical-curve` (grade linear in s).
    pub kind: String,
    /// Length, m.
    pub length_m: f64,
    /// The constant grade (kind `grade`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grade: Option<f64>,
    /// The grade at the end (kind `vertical-curve`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grade_end: Option<f64>,
}

impl LineSpec {
    /// Parses a line file (`[line]` table); `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<LineSpec> {
        let f: LineFile = toml::from_str(text).map_err(|e| {
            Error::parse(
                source,
                0,
                format!("not a valid line file: {}", e.to_string().trim_end()),
            )
        })?;
        Ok(f.line)
    }

    /// Validates and evaluates the line; `source` names it in errors.
    pub fn build(&self, source: &str) -> Result<Line> {
        let field = |name: &str| format!("{source}: line.{name}");
        let e = self.rail_centres_m;
        if !(e.is_finite() && e > 0.0) {
            return Err(Error::invalid(
                field("rail_centres_m"),
                e,
                "a distance > 0 m",
            ));
        }
        let hmax = self.max_cant_m;
        if !(hmax.is_finite() && hmax > 0.0 && hmax < e) {
            return Err(Error::invalid(
                field("max_cant_m"),
                hmax,
                format!("a cant > 0 and below the rail-centre distance {e} m"),
            ));
        }
        if self.element.is_empty() {
            return Err(Error::invalid(
                field("element"),
                "no elements",
                "at least one [[line.element]]",
            ));
        }
        let mut pieces = Vec::with_capacity(self.element.len());
        // Curvature and cant at the end of the previous element (design values).
        let (mut k_prev, mut h_prev) = (0.0f64, 0.0f64);
        let mut prev_label = "the line's start".to_string();
        for (i, el) in self.element.iter().enumerate() {
            let label = format!("line.element #{} ({})", i + 1, el.kind);
            let at = |f: &str| format!("{source}: {label}.{f}");
            let l = el.length_m;
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::invalid(at("length_m"), l, "a length > 0 m"));
            }
            let allowed: &[&str] = match el.kind.as_str() {
                "straight" => &[],
                "curve" => &["radius_m", "cant_m"],
                "transition" => &["radius_end_m", "cant_end_m", "shape"],
                k => {
                    return Err(Error::invalid(
                        format!("{source}: {label}.kind"),
                        format!("{k:?}"),
                        "straight, transition or curve",
                    ));
                }
            };
            for (name, given) in [
                ("radius_m", el.radius_m.is_some()),
                ("cant_m", el.cant_m.is_some()),
                ("radius_end_m", el.radius_end_m.is_some()),
                ("cant_end_m", el.cant_end_m.is_some()),
                ("shape", el.shape.is_some()),
            ] {
                if given && !allowed.contains(&name) {
                    return Err(Error::invalid(
                        at(name),
                        "given",
                        format!(
                            "no {name} on a {} (it takes {})",
                            el.kind,
                            if allowed.is_empty() {
                                "only length_m".to_string()
                            } else {
                                allowed.join(", ")
                            }
                        ),
                    ));
                }
            }
            let radius = |name: &str, r: f64| -> Result<f64> {
                if !r.is_finite() || r.abs() < MIN_RADIUS_M {
                    return Err(Error::invalid(
                        at(name),
                        r,
                        format!(
                            "a radius with |R| ≥ {MIN_RADIUS_M} m, signed (> 0 turns left); a straight has no radius"
                        ),
                    ));
                }
                Ok(r)
            };
            let cant = |name: &str, h: f64| -> Result<f64> {
                if !(h.is_finite() && h >= 0.0 && h <= hmax) {
                    return Err(Error::invalid(
                        at(name),
                        h,
                        format!("a cant between 0 and the line's limit max_cant_m = {hmax} m"),
                    ));
                }
                Ok(h)
            };
            let first = i == 0;
            let join = |k_start: f64, h_start: f64| -> Result<()> {
                if first {
                    // A line may start anywhere, also on a curve.
                    return Ok(());
                }
                let scale = k_start.abs().max(k_prev.abs());
                if (k_start - k_prev).abs() > JOIN_TOLERANCE * scale {
                    return Err(Error::invalid(
                        format!("{source}: {label}"),
                        format!("a start curvature of {k_start:.6e} 1/m"),
                        format!(
                            "the end curvature {k_prev:.6e} 1/m of {prev_label}: the curvature may not jump \
                             (join a straight and a curve with a transition)"
                        ),
                    ));
                }
                if (h_start - h_prev).abs() > 1e-9 {
                    return Err(Error::invalid(
                        format!("{source}: {label}"),
                        format!("a start cant of {h_start} m"),
                        format!(
                            "the end cant {h_prev} m of {prev_label}: the cant may not jump \
                             (change it along a transition)"
                        ),
                    ));
                }
                Ok(())
            };
            let (piece, k_end, h_start, h_end, kind) = match el.kind.as_str() {
                "straight" => {
                    join(0.0, 0.0)?;
                    (Segment::linear(l, 0.0, 0.0), 0.0, 0.0, 0.0, "straight")
                }
                "curve" => {
                    let r = radius(
                        "radius_m",
                        el.radius_m.ok_or_else(|| {
                            Error::invalid(at("radius_m"), "missing", "the curve's radius")
                        })?,
                    )?;
                    let h = r.signum() * cant("cant_m", el.cant_m.unwrap_or(0.0))?;
                    join(1.0 / r, h)?;
                    (Segment::linear(l, 1.0 / r, 1.0 / r), 1.0 / r, h, h, "curve")
                }
                _ => {
                    let r_end = el
                        .radius_end_m
                        .map(|r| radius("radius_end_m", r))
                        .transpose()?;
                    let k_end = r_end.map_or(0.0, |r| 1.0 / r);
                    let h_mag = cant("cant_end_m", el.cant_end_m.unwrap_or(0.0))?;
                    if r_end.is_none() && h_mag != 0.0 {
                        return Err(Error::invalid(
                            at("cant_end_m"),
                            h_mag,
                            "0 at the end of a transition to a straight (no radius_end_m)",
                        ));
                    }
                    let h_end = k_end.signum() * h_mag;
                    let shape = el.shape.as_deref().unwrap_or("clothoid");
                    let seg = match shape {
                        "clothoid" => Segment::linear(l, k_prev, k_end),
                        "cubic-parabola" => {
                            let (r, exit) = match (k_prev == 0.0, r_end) {
                                (true, Some(r)) => (r, false),
                                (false, None) => (1.0 / k_prev, true),
                                _ => {
                                    return Err(Error::invalid(
                                        at("shape"),
                                        "\"cubic-parabola\"",
                                        "a cubic parabola between a straight and a curve \
                                         (use \"clothoid\" between two curves)",
                                    ));
                                }
                            };
                            if l / (2.0 * r.abs()) > MAX_CUBIC_PARABOLA_RATIO {
                                return Err(Error::invalid(
                                    at("length_m"),
                                    l,
                                    format!(
                                        "a cubic parabola with X/(2R) ≤ {MAX_CUBIC_PARABOLA_RATIO} \
                                         (R = {} m)",
                                        r.abs()
                                    ),
                                ));
                            }
                            Segment::cubic_parabola(l, r, exit)
                        }
                        o => {
                            return Err(Error::invalid(
                                at("shape"),
                                format!("{o:?}"),
                                "clothoid or cubic-parabola",
                            ));
                        }
                    };
                    let kind = if shape == "clothoid" {
                        "clothoid"
                    } else {
                        "cubic-parabola"
                    };
                    (seg, k_end, h_prev, h_end, kind)
                }
            };
            pieces.push(Piece {
                label: label.clone(),
                kind,
                s0: 0.0,
                segment: piece,
                cant: [h_start, h_end],
                theta0: 0.0,
                xy0: [0.0, 0.0],
            });
            k_prev = k_end;
            h_prev = h_end;
            prev_label = label;
        }
        let vertical = self.vertical_pieces(source)?;
        let name = self.name.clone().unwrap_or_else(|| source.to_string());
        Ok(Line::from_pieces(&name, e, hmax, pieces, vertical))
    }

    fn vertical_pieces(&self, source: &str) -> Result<Vec<VerticalPiece>> {
        let mut out = Vec::with_capacity(self.vertical.len());
        let mut g_prev: Option<f64> = None;
        for (i, v) in self.vertical.iter().enumerate() {
            let label = format!("line.vertical #{} ({})", i + 1, v.kind);
            let at = |f: &str| format!("{source}: {label}.{f}");
            if !(v.length_m.is_finite() && v.length_m > 0.0) {
                return Err(Error::invalid(at("length_m"), v.length_m, "a length > 0 m"));
            }
            let check = |name: &str, g: f64| -> Result<f64> {
                if !(g.is_finite() && g.abs() <= 0.1) {
                    return Err(Error::invalid(at(name), g, "a grade dz/ds within ±0.1"));
                }
                Ok(g)
            };
            let grade = match (v.kind.as_str(), v.grade, v.grade_end) {
                ("grade", Some(g), None) => {
                    let g = check("grade", g)?;
                    if let Some(p) = g_prev {
                        if (g - p).abs() > 1e-12 {
                            return Err(Error::invalid(
                                at("grade"),
                                g,
                                format!(
                                    "the previous end grade {p}: the grade may not jump (join with a vertical-curve)"
                                ),
                            ));
                        }
                    }
                    [g, g]
                }
                ("vertical-curve", None, Some(g1)) => {
                    [g_prev.unwrap_or(0.0), check("grade_end", g1)?]
                }
                ("grade" | "vertical-curve", _, _) => {
                    return Err(Error::invalid(
                        format!("{source}: {label}"),
                        "the fields given",
                        "kind = \"grade\" with grade, or kind = \"vertical-curve\" with grade_end",
                    ));
                }
                (k, _, _) => {
                    return Err(Error::invalid(
                        at("kind"),
                        format!("{k:?}"),
                        "grade or vertical-curve",
                    ));
                }
            };
            g_prev = Some(grade[1]);
            out.push(VerticalPiece {
                s0: 0.0,
                length: v.length_m,
                grade,
                z0: 0.0,
            });
        }
        Ok(out)
    }
}
