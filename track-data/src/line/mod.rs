//! The design geometry of a line (its layout) along the distance s: plan
//! (straights, transitions, circular curves), cant and the vertical profile,
//! as data, with the evaluators a simulator needs.
//!
//! ## Signs and units
//! s in m along the running direction. Curvature κ in 1/m, positive when the
//! line turns to the left (towards +y, [`crate`] signs); a radius R = 1/κ is
//! signed the same way. Cant h in m, the height of the outer rail over the inner
//! one, signed like κ: h > 0 raises the right rail, so that the track plane
//! leans to the left. Cant angle φ = asin(h/e) with e the distance of the rail
//! centres (1.5 m for standard gauge, `docs/track.md` §4). Heading θ(s) = ∫κ ds
//! from the start tangent (the plan x axis); plan position (x, y) in m. Grade
//! i = dz/ds (dimensionless) and elevation z(s) = ∫ i ds.
//!
//! ## Pieces
//! The plan is a chain of [`segment::Segment`]s: curvature linear in s
//! (straight, circle, clothoid, survey intervals) or the cubic parabola of the
//! Chinese design codes; the cant is linear in s along every piece (so along a
//! transition it follows the curvature) and the grade is linear in s along
//! every vertical piece (a constant grade, or a parabolic vertical curve of
//! radius L/Δi). Before s = 0 and after the end the line continues with its end
//! curvature, cant and grade.
//!
//! ## Input
//! * TOML ([`spec`]): `[line]` with `[[line.element]]` entries,
//!   `kind = "straight" | "transition" | "curve"`, validated element by element;
//! * a survey CSV ([`survey`]): `s_m,curvature_1pm,cant_m[,grade]`, linear
//!   between rows.
//! * Built-in lines by name ([`builtin`]).

pub mod builtin;
pub mod segment;
pub mod spec;
pub mod survey;

pub use segment::{Segment, Shape};
pub use spec::{ElementSpec, LineSpec, VerticalSpec};

/// Distance of the rail centres e of standard gauge, m (1435 mm gauge plus one
/// rail-head width, 65 mm; `docs/track.md` §4).
pub const STANDARD_RAIL_CENTRES_M: f64 = 1.5;

/// Default largest cant, m: 175 mm, the maximum cant of the Chinese high-speed
/// codes (`docs/track.md` §4).
pub const DEFAULT_MAX_CANT_M: f64 = 0.175;

/// One plan piece of a line with where it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// What the input called it (`line.element[2] (curve)`, `survey.csv:14`).
    pub label: String,
    /// Kind for the layout table: `straight`, `curve`, `clothoid`, `cubic-parabola`, `survey`.
    pub kind: &'static str,
    /// Start s, m.
    pub s0: f64,
    /// Plan geometry.
    pub segment: Segment,
    /// Cant at start and end, m (signed).
    pub cant: [f64; 2],
    /// Heading at the start, rad.
    pub theta0: f64,
    /// Plan position at the start, m.
    pub xy0: [f64; 2],
}

/// One vertical piece: grade linear in s from `grade[0]` to `grade[1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalPiece {
    /// Start s, m.
    pub s0: f64,
    /// Length, m.
    pub length: f64,
    /// Grade at start and end.
    pub grade: [f64; 2],
    /// Elevation at the start, m.
    pub z0: f64,
}

/// The layout of a line, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Name (file stem or built-in name).
    pub name: String,
    /// Distance of the rail centres e, m.
    pub rail_centres_m: f64,
    /// Largest cant the input allowed, m.
    pub max_cant_m: f64,
    pieces: Vec<Piece>,
    vertical: Vec<VerticalPiece>,
    length: f64,
}

impl Line {
    /// A line from its plan pieces (chained: s, heading and position are
    /// accumulated here) and vertical pieces (likewise).
    pub fn from_pieces(
        name: &str,
        rail_centres_m: f64,
        max_cant_m: f64,
        mut pieces: Vec<Piece>,
        mut vertical: Vec<VerticalPiece>,
    ) -> Line {
        let (mut s, mut theta, mut xy) = (0.0, 0.0, [0.0, 0.0]);
        for p in &mut pieces {
            p.s0 = s;
            p.theta0 = theta;
            p.xy0 = xy;
            let l = p.segment.length;
            let [dx, dy] = p.segment.position(l);
            let (sn, cs) = theta.sin_cos();
            xy = [xy[0] + cs * dx - sn * dy, xy[1] + sn * dx + cs * dy];
            theta += p.segment.heading(l);
            s += l;
        }
        let (mut sv, mut z) = (0.0, 0.0);
        for v in &mut vertical {
            v.s0 = sv;
            v.z0 = z;
            z += v.length * 0.5 * (v.grade[0] + v.grade[1]);
            sv += v.length;
        }
        Line {
            name: name.to_string(),
            rail_centres_m,
            max_cant_m,
            pieces,
            vertical,
            length: s,
        }
    }

    /// Total plan length, m.
    pub fn length_m(&self) -> f64 {
        self.length
    }

    /// The plan pieces in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// The vertical pieces in order.
    pub fn vertical_pieces(&self) -> &[VerticalPiece] {
        &self.vertical
    }

    /// The piece holding s, or the extension before / after the line:
    /// (piece, u) with u = s − s0 (u < 0 before the first piece, u > L after
    /// the last).
    fn locate(&self, s: f64) -> (&Piece, f64) {
        let i = self.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1);
        let p = &self.pieces[i];
        (p, s - p.s0)
    }

    /// Curvature κ(s), 1/m.
    pub fn curvature(&self, s: f64) -> f64 {
        let (p, u) = self.locate(s);
        let l = p.segment.length;
        if u < 0.0 {
            p.segment.kappa[0]
        } else if u > l {
            p.segment.kappa[1]
        } else {
            p.segment.curvature(u)
        }
    }

    /// dκ/ds at s, 1/m² (zero outside the line).
    pub fn curvature_rate(&self, s: f64) -> f64 {
        let (p, u) = self.locate(s);
        if u < 0.0 || u > p.segment.length {
            0.0
        } else {
            p.segment.curvature_rate(u)
        }
    }

    /// Cant h(s), m (signed like κ).
    pub fn cant(&self, s: f64) -> f64 {
        let (p, u) = self.locate(s);
        let t = (u / p.segment.length).clamp(0.0, 1.0);
        p.cant[0] + (p.cant[1] - p.cant[0]) * t
    }

    /// dh/ds at s (zero outside the line).
    pub fn cant_rate(&self, s: f64) -> f64 {
        let (p, u) = self.locate(s);
        if u < 0.0 || u > p.segment.length {
            0.0
        } else {
            (p.cant[1] - p.cant[0]) / p.segment.length
        }
    }

    /// Cant angle φ(s) = asin(h/e), rad.
    pub fn cant_angle(&self, s: f64) -> f64 {
        (self.cant(s) / self.rail_centres_m).asin()
    }

    /// dφ/ds, rad/m.
    pub fn cant_angle_rate(&self, s: f64) -> f64 {
        let e = self.rail_centres_m;
        let h = self.cant(s);
        self.cant_rate(s) / (e * (1.0 - (h / e).powi(2)).sqrt())
    }

    /// Heading θ(s), rad.
    pub fn heading(&self, s: f64) -> f64 {
        let (p, u) = self.locate(s);
        let l = p.segment.length;
        if u < 0.0 {
            p.theta0 + p.segment.kappa[0] * u
        } else if u > l {
            p.theta0 + p.segment.heading(l) + p.segment.kappa[1] * (u - l)
        } else {
            p.theta0 + p.segment.heading(u)
        }
    }

    /// Plan position (x, y) at s, m.
    pub fn plan(&self, s: f64) -> [f64; 2] {
        let (p, u) = self.locate(s);
        let l = p.segment.length;
        let (local, theta_base, xy_base) = if u < 0.0 {
            (
                Segment::linear(-u, p.segment.kappa[0], p.segment.kappa[0]).position(u),
                p.theta0,
                p.xy0,
            )
        } else if u > l {
            let [dx, dy] = p.segment.position(l);
            let (sn, cs) = p.theta0.sin_cos();
            let end = [p.xy0[0] + cs * dx - sn * dy, p.xy0[1] + sn * dx + cs * dy];
            let k = p.segment.kappa[1];
            (
                Segment::linear(u - l, k, k).position(u - l),
                p.theta0 + p.segment.heading(l),
                end,
            )
        } else {
            (p.segment.position(u), p.theta0, p.xy0)
        };
        let (sn, cs) = theta_base.sin_cos();
        [
            xy_base[0] + cs * local[0] - sn * local[1],
            xy_base[1] + sn * local[0] + cs * local[1],
        ]
    }

    /// The vertical piece holding s and u = s − s0 (None without a vertical profile).
    fn locate_vertical(&self, s: f64) -> Option<(&VerticalPiece, f64)> {
        if self.vertical.is_empty() {
            return None;
        }
        let i = self
            .vertical
            .partition_point(|v| v.s0 <= s)
            .saturating_sub(1);
        let v = &self.vertical[i];
        Some((v, s - v.s0))
    }

    /// Grade i(s) = dz/ds.
    pub fn grade(&self, s: f64) -> f64 {
        match self.locate_vertical(s) {
            None => 0.0,
            Some((v, u)) => {
                let t = (u / v.length).clamp(0.0, 1.0);
                v.grade[0] + (v.grade[1] - v.grade[0]) * t
            }
        }
    }

    /// di/ds at s, 1/m: the curvature of the vertical profile (zero outside it).
    pub fn grade_rate(&self, s: f64) -> f64 {
        match self.locate_vertical(s) {
            Some((v, u)) if u >= 0.0 && u <= v.length => (v.grade[1] - v.grade[0]) / v.length,
            _ => 0.0,
        }
    }

    /// Elevation z(s), m, from z = 0 at s = 0.
    pub fn elevation(&self, s: f64) -> f64 {
        match self.locate_vertical(s) {
            None => 0.0,
            Some((v, u)) => {
                let l = v.length;
                if u < 0.0 {
                    v.z0 + v.grade[0] * u
                } else if u > l {
                    v.z0 + l * 0.5 * (v.grade[0] + v.grade[1]) + v.grade[1] * (u - l)
                } else {
                    v.z0 + v.grade[0] * u + (v.grade[1] - v.grade[0]) * u * u / (2.0 * l)
                }
            }
        }
    }
}
