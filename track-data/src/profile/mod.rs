//! Wheel and rail profiles as smooth curves with height, slope and curvature.
//!
//! Built in: the S1002 wheel from its analytic definition (UIC 510-2 /
//! EN 13715, [`s1002`]) and the 60E1 (UIC60) rail head from its arcs
//! (EN 13674-1, [`rail_60e1`]), the rail upright or inclined 1:N. Any other
//! profile (measured or worn wheels, LMA, CHN60, …) is read from a two-column
//! CSV file ([`csv`]).
//!
//! # Frames and signs
//!
//! Every profile lives in its own 2-D profile frame:
//!
//! * lateral coordinate **y (m), positive towards the field side** (outward,
//!   away from the track centre); vertical **z (m), positive up**. The contact
//!   code mirrors the frame for the left and right wheels;
//! * **wheel**: origin at the tape circle (nominal rolling circle, 70 mm from
//!   the flange back for S1002). The surface is z(y) = −F(S)/1000 with
//!   y = S/1000 m, F the radius increment r(S) − r0 in mm, so the flange hangs
//!   below z = 0 at negative y and the rolling radius at y is r0 − z(y). The
//!   wheel's material lies above its curve;
//! * **rail**: origin at the top of the head on the centre line of the upright
//!   rail (the crown), z = 0 there, gauge face at negative y; the material lies
//!   below the curve. An inclination 1:N tilts the rail towards the track
//!   centre: the upright curve is rotated by atan(1/N) about the origin, so the
//!   field side rises and the slope at the origin becomes +1/N, matching the
//!   wheel's coning. **The origin stays at the rotated crown**, which is no
//!   longer the highest point (for 60E1 at 1:40 the top moves 7.5 mm towards the
//!   field side and 0.094 mm up; see [`Profile::highest_point`]);
//! * **slope** = dz/dy; **curvature** κ = z''/(1 + z'²)^{3/2} in 1/m, positive
//!   when the curve bends upward (its centre of curvature lies on the +z side).
//!   So a convex rail head has κ < 0 (the 60E1 crown: −1/0.3 m), and a wheel
//!   that is convex towards the rail has κ > 0 (the S1002 flange tip, R12:
//!   +1/0.012 m), a hollow wheel κ < 0 (the S1002 R13 flange-root throat:
//!   −1/0.013 m; the S1002 tread at the tape circle: −3.1 1/m, a shallow
//!   hollow of 320 mm radius). Hertz principal curvatures (convex positive) are
//!   therefore −κ for the rail and +κ for the wheel.
//!
//! # Representation
//!
//! A profile is a C² interpolating cubic spline of z(y) ([`CubicSpline`]). The
//! analytic profiles are sampled on uniform knots every [`KNOT_STEP`] (0.02 mm),
//! so evaluation finds its interval in O(1) and slope and curvature are
//! continuous everywhere, also across the joins of the analytic sections, whose
//! curvature steps the spline smooths over a few hundredths of a millimetre.
//! File profiles are splined through their own points (natural ends); uniformly
//! spaced files also get O(1) lookup, others a binary search.
//!
//! Each profile has a [`domain`](Profile::domain) on which it is a single-valued
//! function with bounded slope: S1002 from S = −69.5 mm (the flange back's
//! vertical tangent at −70 mm is left out) to +60 mm; upright 60E1 from flank
//! to flank 30 mm below the top (|y| ≤ 36.785 mm, the flanks with slope ∓20);
//! an inclined rail keeps the part around the crown where the rotated curve
//! still has |slope| ≤ [`MAX_INCLINED_SLOPE`] = 20 (on the gauge side this ends
//! on the R13 corner arc: 14.9 mm below the origin at 1:40, 15.4 mm at 1:20).
//! Outside its domain a profile is continued by its end tangent (curvature 0).
//!
//! ```
//! use track_data::profile::{Inclination, Profile};
//! let wheel = Profile::s1002();
//! let p = wheel.evaluate(0.0);
//! assert!(p.z.abs() < 1e-12); // tape circle
//! let rail = Profile::rail_60e1().inclined("1:40".parse::<Inclination>().unwrap()).unwrap();
//! assert!((rail.evaluate(0.0).slope - 1.0 / 40.0).abs() < 1e-6);
//! ```

pub mod csv;
pub mod rail_60e1;
pub mod s1002;

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

pub use rail_60e1::{
    Rail60E1Geometry, rail_60e1_geometry, rail_60e1_height, rail_60e1_height_and_slope,
};
pub use s1002::{
    S1002_PROFILE_START_MM, S1002_SECTION_JOINS_MM, S1002Section, s1002_radius_increment_mm,
    s1002_radius_increment_slope,
};

use crate::error::{Error, Result};
use crate::spline::{CubicSpline, EndCondition};

/// Knot spacing of the built-in and inclined profiles, m (0.02 mm).
pub const KNOT_STEP: f64 = 2e-5;

/// Largest |dz/dy| kept when a rail is inclined (that of the 60E1 1:20 flank, 87.1°).
pub const MAX_INCLINED_SLOPE: f64 = 20.0;

/// Whether a profile is a wheel or a rail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    Wheel,
    Rail,
}

impl fmt::Display for ProfileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ProfileKind::Wheel => "wheel",
            ProfileKind::Rail => "rail",
        })
    }
}

/// A point of a profile with its local geometry (SI units, profile frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Lateral position, m.
    pub y: f64,
    /// Height, m.
    pub z: f64,
    /// dz/dy.
    pub slope: f64,
    /// z''/(1 + z'²)^{3/2}, 1/m; positive when the curve bends upward.
    pub curvature: f64,
}

/// Rail inclination (cant of the rail towards the track centre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inclination {
    /// No inclination.
    Upright,
    /// Inclined 1:N, i.e. rotated by atan(1/N) (1:40 and 1:20 are usual).
    OneIn(f64),
}

impl Inclination {
    /// Rotation angle, rad: atan(1/N), 0 for upright (1:40 → 0.024995 rad).
    pub fn angle_rad(self) -> f64 {
        match self {
            Inclination::Upright => 0.0,
            Inclination::OneIn(n) => (1.0 / n).atan(),
        }
    }
}

impl fmt::Display for Inclination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Inclination::Upright => f.write_str("none"),
            Inclination::OneIn(n) => write!(f, "1:{n}"),
        }
    }
}

impl FromStr for Inclination {
    type Err = Error;

    /// Accepts `none` (or `upright`) and `1:N` with N ≥ 1, e.g. `1:40`, `1:20`.
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        if t == "none" || t == "upright" {
            return Ok(Inclination::Upright);
        }
        let expected = "none, 1:40, 1:20 or 1:N with a number N ≥ 1";
        let n = t
            .strip_prefix("1:")
            .and_then(|n| n.trim().parse::<f64>().ok())
            .ok_or_else(|| Error::invalid("rail inclination", s, expected))?;
        if !(n.is_finite() && n >= 1.0) {
            return Err(Error::invalid("rail inclination", s, expected));
        }
        Ok(Inclination::OneIn(n))
    }
}

/// A profile named on the command line: a built-in one or a CSV file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ProfileSpec {
    /// The analytic S1002 wheel (`s1002`).
    S1002,
    /// The 60E1 rail (`60e1`, also `uic60`).
    Rail60E1,
    /// A CSV profile file (anything else).
    File(PathBuf),
}

impl FromStr for ProfileSpec {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim();
        match t.to_ascii_lowercase().as_str() {
            "" => Err(Error::invalid(
                "profile",
                "an empty name",
                "s1002, 60e1, uic60 or a CSV file path",
            )),
            "s1002" => Ok(ProfileSpec::S1002),
            "60e1" | "uic60" => Ok(ProfileSpec::Rail60E1),
            _ => Ok(ProfileSpec::File(PathBuf::from(t))),
        }
    }
}

impl ProfileSpec {
    /// Builds the profile; a built-in must be of the requested kind.
    pub fn load(&self, kind: ProfileKind) -> Result<Profile> {
        let check = |builtin: ProfileKind, name: &str| {
            if builtin == kind {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("{kind} profile"),
                    name,
                    format!("a {kind} profile or a CSV file ({name} is a {builtin} profile)"),
                ))
            }
        };
        match self {
            ProfileSpec::S1002 => check(ProfileKind::Wheel, "s1002").map(|_| Profile::s1002()),
            ProfileSpec::Rail60E1 => check(ProfileKind::Rail, "60e1").map(|_| Profile::rail_60e1()),
            ProfileSpec::File(path) => Profile::from_csv_path(path, kind),
        }
    }
}

/// Exact upright shape: height (m) and slope at y (m).
type Shape = fn(f64) -> (f64, f64);

/// A wheel or rail profile: a smooth single-valued curve z(y) in its profile frame.
#[derive(Debug, Clone)]
pub struct Profile {
    name: String,
    kind: ProfileKind,
    spline: CubicSpline,
    /// The analytic upright shape, when there is one; inclining uses it rather
    /// than the spline.
    shape: Option<Shape>,
    inclination: Inclination,
}

impl Profile {
    /// The S1002 wheel (UIC 510-2 / EN 13715) on S ∈ [−69.5, 60] mm, splined
    /// from the analytic F(S) on 0.02 mm knots with the analytic end slopes (the
    /// definition's 1e-4 mm value steps at two joins are blended out, see
    /// [`s1002::S1002_JOIN_BLEND_HALF_WIDTH_MM`]).
    pub fn s1002() -> Profile {
        let s0 = S1002_PROFILE_START_MM;
        let s1 = s1002::S1002_FIELD_END_MM;
        let h_mm = KNOT_STEP * 1e3;
        let n = ((s1 - s0) / h_mm).round() as usize;
        let s: Vec<f64> = (0..=n)
            .map(|i| s0 + (s1 - s0) * i as f64 / n as f64)
            .collect();
        let y = s.iter().map(|&s| s * 1e-3).collect();
        let z = s
            .iter()
            .map(|&s| -s1002::s1002_radius_increment_blended_mm(s) * 1e-3)
            .collect();
        let end = EndCondition::Clamped {
            start_slope: -s1002_radius_increment_slope(s0),
            end_slope: -s1002_radius_increment_slope(s1),
        };
        let spline = CubicSpline::new(y, z, end).expect("S1002 knots are finite and increasing");
        Profile {
            name: "S1002".into(),
            kind: ProfileKind::Wheel,
            spline,
            shape: None,
            inclination: Inclination::Upright,
        }
    }

    /// The upright 60E1 rail head (EN 13674-1) from flank to flank, 30 mm below
    /// the top, splined from its arcs on ≈0.02 mm knots.
    pub fn rail_60e1() -> Profile {
        let y_end = rail_60e1_geometry().flank_bottom.0 * 1e-3;
        let spline = sample_shape(rail_60e1_height_and_slope, -y_end, y_end);
        Profile {
            name: "60E1".into(),
            kind: ProfileKind::Rail,
            spline,
            shape: Some(rail_60e1_height_and_slope),
            inclination: Inclination::Upright,
        }
    }

    /// A profile through the given points `(y, z)` in m, y strictly increasing
    /// (natural spline ends). At least [`csv::MIN_PROFILE_POINTS`] points.
    pub fn from_points(
        name: impl Into<String>,
        kind: ProfileKind,
        points: &[(f64, f64)],
    ) -> Result<Profile> {
        let name = name.into();
        if points.len() < csv::MIN_PROFILE_POINTS {
            return Err(Error::invalid(
                format!("profile {name}"),
                format!("{} points", points.len()),
                format!("at least {}", csv::MIN_PROFILE_POINTS),
            ));
        }
        let (y, z) = points.iter().copied().unzip();
        let spline = CubicSpline::new(y, z, EndCondition::Natural)?;
        Ok(Profile {
            name,
            kind,
            spline,
            shape: None,
            inclination: Inclination::Upright,
        })
    }

    /// Reads a profile from CSV text (format in [`csv`]); `source_name` names it
    /// in errors and becomes the profile's name.
    pub fn from_csv_str(text: &str, source_name: &str, kind: ProfileKind) -> Result<Profile> {
        let points = csv::parse_profile_points(text, Path::new(source_name))?;
        Profile::from_points(source_name, kind, &points)
    }

    /// Reads a profile from a CSV file (format in [`csv`]).
    pub fn from_csv_path(path: impl AsRef<Path>, kind: ProfileKind) -> Result<Profile> {
        let path = path.as_ref();
        let text = crate::input_file::read_text_capped(path, crate::input_file::MAX_CSV_BYTES)
            .map_err(|source| Error::Io {
                path: path.to_path_buf(),
                source,
            })?;
        let points = csv::parse_profile_points(&text, path)?;
        Profile::from_points(path.display().to_string(), kind, &points)
    }

    /// The profile's name (`S1002`, `60E1`, `60E1 inclined 1:40`, or the file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Wheel or rail.
    pub fn kind(&self) -> ProfileKind {
        self.kind
    }

    /// The rail inclination applied to this profile (upright for wheels and files).
    pub fn inclination(&self) -> Inclination {
        self.inclination
    }

    /// The lateral range `(y_min, y_max)` in m on which the profile is defined.
    pub fn domain(&self) -> (f64, f64) {
        self.spline.domain()
    }

    /// Whether y (m) lies in the [`domain`](Self::domain).
    pub fn contains(&self, y: f64) -> bool {
        let (a, b) = self.domain();
        (a..=b).contains(&y)
    }

    /// Height, slope and curvature at y (m). Outside the domain the end tangent
    /// is continued (curvature 0).
    pub fn evaluate(&self, y: f64) -> ProfilePoint {
        let (a, b) = self.domain();
        let inside = |t: f64| {
            let p = self.spline.evaluate(t);
            let slope = p.first_derivative;
            let q = 1.0 + slope * slope;
            ProfilePoint {
                y: t,
                z: p.value,
                slope,
                curvature: p.second_derivative / (q * q.sqrt()),
            }
        };
        if y < a || y > b {
            let end = inside(if y < a { a } else { b });
            ProfilePoint {
                y,
                z: end.z + end.slope * (y - end.y),
                slope: end.slope,
                curvature: 0.0,
            }
        } else {
            inside(y)
        }
    }

    /// Height z (m) at y (m).
    pub fn height(&self, y: f64) -> f64 {
        self.evaluate(y).z
    }

    /// Points from the start of the domain every `step_m` (the last one at the
    /// domain's end). Steps that are not positive and finite, or would give more
    /// than ten million points, are replaced by the smallest allowed one.
    pub fn sample(&self, step_m: f64) -> Vec<ProfilePoint> {
        let (a, b) = self.domain();
        let min_step = (b - a) / 1e7;
        let step = if step_m.is_finite() && step_m >= min_step {
            step_m
        } else {
            min_step
        };
        let n = ((b - a) / step + 1e-9).floor() as usize;
        let mut out: Vec<ProfilePoint> = (0..=n)
            .map(|i| self.evaluate(a + i as f64 * step))
            .collect();
        if b - (a + n as f64 * step) > 1e-9 * step {
            out.push(self.evaluate(b));
        }
        out
    }

    /// The highest point of the profile (for a rail, the top of rail from which
    /// the gauge is measured 14 mm down; for a wheel, the field-side end).
    pub fn highest_point(&self) -> ProfilePoint {
        let x = self.spline.knots();
        let v = self.spline.values();
        let i = (0..v.len()).fold(0, |best, k| if v[k] > v[best] { k } else { best });
        if i == 0 || i == v.len() - 1 {
            // Maximum at an end: it is the top unless the slope points inward.
            let p = self.evaluate(x[i]);
            let interior = (i == 0 && p.slope > 0.0) || (i > 0 && p.slope < 0.0);
            if !interior {
                return p;
            }
        }
        // The slope changes sign within the neighbouring intervals: bisect on it.
        let (mut lo, mut hi) = (x[i.saturating_sub(1)], x[(i + 1).min(x.len() - 1)]);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.spline.evaluate(mid).first_derivative > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.evaluate(0.5 * (lo + hi))
    }

    /// The rail inclined 1:N towards the track centre: the upright curve is
    /// rotated by atan(1/N) about the origin (the crown), and the part around
    /// the crown where the rotated curve is single-valued with
    /// |slope| ≤ [`MAX_INCLINED_SLOPE`] is kept and resampled on 0.02 mm knots.
    ///
    /// Errors for wheels, for a profile that is already inclined, and for a rail
    /// whose domain does not contain the crown y = 0.
    pub fn inclined(&self, inclination: Inclination) -> Result<Profile> {
        let n = match inclination {
            Inclination::Upright => return Ok(self.clone()),
            Inclination::OneIn(n) => n,
        };
        if !(n.is_finite() && n >= 1.0) {
            return Err(Error::invalid(
                "rail inclination",
                inclination,
                "1:N with a number N ≥ 1",
            ));
        }
        if self.kind != ProfileKind::Rail {
            return Err(Error::invalid(
                format!("inclination of {}", self.name),
                inclination,
                "none: only rail profiles are inclined",
            ));
        }
        if self.inclination != Inclination::Upright {
            return Err(Error::invalid(
                format!("inclination of {}", self.name),
                inclination,
                format!(
                    "none: the profile is already inclined {}; incline the upright profile",
                    self.inclination
                ),
            ));
        }
        if !self.contains(0.0) {
            let (a, b) = self.domain();
            return Err(Error::invalid(
                format!("domain of rail profile {}", self.name),
                format!("[{a}, {b}] m"),
                "a range containing the crown y = 0 (the rail origin)",
            ));
        }
        let shape = |u: f64| match self.shape {
            Some(f) => f(u),
            None => {
                let p = self.spline.evaluate(u);
                (p.value, p.first_derivative)
            }
        };
        let spline = rotate_shape(&shape, self.domain(), inclination.angle_rad())?;
        Ok(Profile {
            name: format!("{} inclined {}", self.name, inclination),
            kind: self.kind,
            spline,
            shape: None,
            inclination,
        })
    }
}

/// Clamped spline of an exact shape on uniform knots no wider than [`KNOT_STEP`].
fn sample_shape(shape: impl Fn(f64) -> (f64, f64), a: f64, b: f64) -> CubicSpline {
    let n = ((b - a) / KNOT_STEP).ceil() as usize;
    let y: Vec<f64> = (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
    let z = y.iter().map(|&t| shape(t).0).collect();
    let end = EndCondition::Clamped {
        start_slope: shape(a).1,
        end_slope: shape(b).1,
    };
    CubicSpline::new(y, z, end).expect("profile knots are finite and increasing")
}

/// Rotates the curve z = shape(u) on `domain` by `theta` (counter-clockwise in
/// y–z) about the origin and splines the single-valued part around u = 0.
fn rotate_shape(
    shape: &dyn Fn(f64) -> (f64, f64),
    domain: (f64, f64),
    theta: f64,
) -> Result<CubicSpline> {
    let (sn, cs) = theta.sin_cos();
    let t = theta.tan();
    // The rotated curve at parameter u: y' = u cosθ − z sinθ, z' = u sinθ + z cosθ,
    // dy'/du = cosθ (1 − z' tanθ), dz'/dy' = (z' + tanθ)/(1 − z' tanθ).
    let rotated_slope = |u: f64| {
        let d = shape(u).1;
        (d + t) / (1.0 - d * t)
    };
    let keeps = |u: f64| {
        let d = shape(u).1;
        let den = 1.0 - d * t;
        den > 0.0 && (d + t).abs() <= MAX_INCLINED_SLOPE * den
    };
    // Walk out from the crown to the first point that fails, then bisect.
    let reach = |end: f64| -> f64 {
        let step = KNOT_STEP / 4.0 * end.signum();
        let mut ok = 0.0;
        loop {
            let next = ok + step;
            if (next - end) * end.signum() >= 0.0 {
                return if keeps(end) {
                    end
                } else {
                    bisect_keep(&keeps, ok, end)
                };
            }
            if !keeps(next) {
                return bisect_keep(&keeps, ok, next);
            }
            ok = next;
        }
    };
    if !keeps(0.0) {
        return Err(Error::invalid(
            "rail inclination",
            format!("1:{}", 1.0 / t),
            format!("a rotated crown slope within ±{MAX_INCLINED_SLOPE}"),
        ));
    }
    let (u_lo, u_hi) = (reach(domain.0), reach(domain.1));
    let rot_y = |u: f64| u * cs - shape(u).0 * sn;
    let rot_z = |u: f64| u * sn + shape(u).0 * cs;
    let (y_lo, y_hi) = (rot_y(u_lo), rot_y(u_hi));
    let n = ((y_hi - y_lo) / KNOT_STEP).ceil().max(1.0) as usize;
    let mut ys = Vec::with_capacity(n + 1);
    let mut zs = Vec::with_capacity(n + 1);
    let mut u_prev = u_lo;
    for i in 0..=n {
        let yk = y_lo + (y_hi - y_lo) * i as f64 / n as f64;
        let u = match i {
            0 => u_lo,
            _ if i == n => u_hi,
            _ => solve_monotone(&rot_y, &|u| cs - shape(u).1 * sn, yk, u_prev, u_hi),
        };
        u_prev = u;
        ys.push(yk);
        zs.push(rot_z(u));
    }
    let end = EndCondition::Clamped {
        start_slope: rotated_slope(u_lo),
        end_slope: rotated_slope(u_hi),
    };
    CubicSpline::new(ys, zs, end)
}

/// Last u between `ok` (kept) and `bad` (not kept) that is kept, by bisection.
fn bisect_keep(keeps: &dyn Fn(f64) -> bool, mut ok: f64, mut bad: f64) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (ok + bad);
        if mid == ok || mid == bad {
            break;
        }
        if keeps(mid) {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    ok
}

/// Solves f(u) = target for increasing f on [lo, hi] (safeguarded Newton).
fn solve_monotone(
    f: &dyn Fn(f64) -> f64,
    df: &dyn Fn(f64) -> f64,
    target: f64,
    mut lo: f64,
    mut hi: f64,
) -> f64 {
    let mut u = lo;
    for _ in 0..100 {
        let r = f(u) - target;
        if r == 0.0 {
            return u;
        }
        if r < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let d = df(u);
        let mut next = u - r / d;
        let newton_ok = d > 0.0 && next > lo && next < hi;
        if !newton_ok {
            next = 0.5 * (lo + hi);
        }
        if (next - u).abs() <= 1e-16 + 1e-15 * u.abs() {
            return next;
        }
        u = next;
    }
    u
}
