//! One piece of a line's plan geometry along its arc length u ∈ [0, L]:
//! curvature κ(u), heading change Δθ(u) = ∫₀ᵘ κ and the plan position in the
//! piece's own start frame (x along the start tangent, y to its left).
//!
//! * **Linear curvature** (straight, circular curve, clothoid, and every interval
//!   of a survey file): κ(u) = κ₀ + (κ₁ − κ₀)·u/L, Δθ = κ₀u + (κ₁ − κ₀)u²/(2L).
//!   The clothoid is the curve whose curvature is linear in arc length
//!   (Esveld 2001, *Modern Railway Track*, §2.4 "transition curves").
//! * **Cubic parabola** (the transition of the Chinese line-design codes,
//!   TB 10621-2014 §3.1.5 as quoted in `docs/track.md` §4): the plan curve
//!   y = x³/(6·R·X) for 0 ≤ x ≤ X in the frame of the tangent at its
//!   zero-curvature end, X = `length_m` the transition length measured along that
//!   tangent, R the radius of the circular curve it leads to. Exact, not linearised:
//!   heading θ(x) = atan(x²/(2RX)), curvature κ(x) = (x/(RX))/(1 + (x²/(2RX))²)^{3/2},
//!   arc length S(x) = ∫₀ˣ √(1 + (t²/(2RX))²) dt. It therefore ends at the
//!   curvature (1/R)/(1 + (X/(2R))²)^{3/2}, 0.07 % below 1/R for X = 300 m,
//!   R = 7000 m: the small curvature step of the cubic parabola at the circle.
//!   An exit transition (curve to straight) is the same curve run backwards.
//!
//! Plan positions of straights and circles are closed forms; those of the other
//! linear-curvature pieces are integrated from the heading
//! by composite 8-point Gauss–Legendre quadrature (panels of at most
//! [`PANEL_M`]); those of the cubic parabola are its closed form, with its arc
//! length by the same quadrature rule and x(u) by Newton's method on S(x) = u.

/// Longest quadrature panel, m: with 8 Gauss points and the heading varying by
/// at most 0.1 rad over a panel at R ≥ 250 m, the error is far below 1e-12 m.
pub const PANEL_M: f64 = 25.0;

/// Gauss–Legendre nodes on [−1, 1], 8 points (Abramowitz & Stegun 1964, Table 25.4).
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_2,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];
/// The weights of [`GL_X`] (same table).
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_3,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// ∫ₐᵇ f by one 8-point Gauss–Legendre panel.
fn gauss(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    GL_X.iter()
        .zip(&GL_W)
        .map(|(x, w)| w * f(m + h * x))
        .sum::<f64>()
        * h
}

/// The shape of a piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Curvature linear in arc length (straight, circle, clothoid, survey interval).
    LinearCurvature,
    /// Cubic parabola y = x³/(6·C), C = R·X; `exit`: run from the curve to the
    /// straight. `sign` = ±1: to the left / right.
    CubicParabola {
        /// R·X, m².
        c: f64,
        /// Transition length along the tangent X, m.
        x_end: f64,
        /// From the curve to the straight.
        exit: bool,
        /// +1 to the left, −1 to the right.
        sign: f64,
    },
}

/// A piece of plan geometry of arc length `length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Arc length L, m.
    pub length: f64,
    /// Curvature at u = 0 and u = L, 1/m (+ to the left).
    pub kappa: [f64; 2],
    /// Shape.
    pub shape: Shape,
}

/// Arc length of the cubic parabola y = x³/(6c) from 0 to x.
pub fn cubic_parabola_arc_length(c: f64, x: f64) -> f64 {
    gauss(0.0, x, |t| (1.0 + (t * t / (2.0 * c)).powi(2)).sqrt())
}

/// The abscissa x of the cubic parabola y = x³/(6c) at arc length w (Newton on
/// S(x) = w; 6 iterations from x = w reach machine precision for x²/(2c) ≤ 0.2).
pub fn cubic_parabola_abscissa(c: f64, w: f64) -> f64 {
    let mut x = w;
    for _ in 0..6 {
        let slope = (1.0 + (x * x / (2.0 * c)).powi(2)).sqrt();
        x -= (cubic_parabola_arc_length(c, x) - w) / slope;
    }
    x
}

/// Curvature of y = x³/(6c) at abscissa x, 1/m.
pub fn cubic_parabola_curvature(c: f64, x: f64) -> f64 {
    let p = x * x / (2.0 * c);
    (x / c) / (1.0 + p * p).powf(1.5)
}

impl Segment {
    /// A piece with curvature linear in arc length from `k0` to `k1`.
    pub fn linear(length: f64, k0: f64, k1: f64) -> Segment {
        Segment {
            length,
            kappa: [k0, k1],
            shape: Shape::LinearCurvature,
        }
    }

    /// A cubic-parabola transition of tangent length `x_end` to (entry) or from
    /// (exit) a curve of signed radius `radius` (+ to the left).
    pub fn cubic_parabola(x_end: f64, radius: f64, exit: bool) -> Segment {
        let c = radius.abs() * x_end;
        let sign = radius.signum();
        let k_end = sign * cubic_parabola_curvature(c, x_end);
        let length = cubic_parabola_arc_length(c, x_end);
        Segment {
            length,
            kappa: if exit { [k_end, 0.0] } else { [0.0, k_end] },
            shape: Shape::CubicParabola {
                c,
                x_end,
                exit,
                sign,
            },
        }
    }

    /// Curvature at u, 1/m.
    pub fn curvature(&self, u: f64) -> f64 {
        match self.shape {
            Shape::LinearCurvature => {
                self.kappa[0] + (self.kappa[1] - self.kappa[0]) * u / self.length
            }
            Shape::CubicParabola { c, exit, sign, .. } => {
                let w = if exit { self.length - u } else { u };
                sign * cubic_parabola_curvature(c, cubic_parabola_abscissa(c, w.max(0.0)))
            }
        }
    }

    /// dκ/du at u, 1/m².
    pub fn curvature_rate(&self, u: f64) -> f64 {
        match self.shape {
            Shape::LinearCurvature => (self.kappa[1] - self.kappa[0]) / self.length,
            Shape::CubicParabola { c, exit, sign, .. } => {
                let w = if exit { self.length - u } else { u };
                let x = cubic_parabola_abscissa(c, w.max(0.0));
                let p = x * x / (2.0 * c);
                let q = 1.0 + p * p;
                // dκ/dx = (1/c)·q^{-3/2} − (x/c)·(3/2)q^{-5/2}·2p·(x/c), dx/dw = q^{-1/2}.
                let dk_dx = (1.0 / c) * q.powf(-1.5) - 3.0 * p * (x / c) * (x / c) * q.powf(-2.5);
                let d = sign * dk_dx / q.sqrt();
                if exit { -d } else { d }
            }
        }
    }

    /// Heading change from the piece's start, rad.
    pub fn heading(&self, u: f64) -> f64 {
        match self.shape {
            Shape::LinearCurvature => {
                self.kappa[0] * u + (self.kappa[1] - self.kappa[0]) * u * u / (2.0 * self.length)
            }
            Shape::CubicParabola {
                c,
                x_end,
                exit,
                sign,
            } => {
                let theta =
                    |w: f64| (cubic_parabola_abscissa(c, w.max(0.0)).powi(2) / (2.0 * c)).atan();
                if exit {
                    let total = (x_end * x_end / (2.0 * c)).atan();
                    sign * (total - theta(self.length - u))
                } else {
                    sign * theta(u)
                }
            }
        }
    }

    /// Plan position at u in the piece's start frame, m: ∫₀ᵘ (cos Δθ, sin Δθ)
    /// (closed form for the cubic parabola).
    pub fn position(&self, u: f64) -> [f64; 2] {
        if u == 0.0 {
            return [0.0, 0.0];
        }
        if let Shape::CubicParabola {
            c,
            x_end,
            exit,
            sign,
        } = self.shape
        {
            let on_curve = |x: f64| [x, sign * x * x * x / (6.0 * c)];
            if !exit {
                return on_curve(cubic_parabola_abscissa(c, u.max(0.0)));
            }
            // Behind the zero-curvature end by w the curve lies at (−x, σ·y) in
            // the end's frame; the start (w = S) is at (−X, σ·Y) with heading
            // −σ·atan(X²/(2c)); rotate into the start frame.
            let x = cubic_parabola_abscissa(c, (self.length - u).max(0.0));
            let ([px, py], [sx, sy]) = (on_curve(x), on_curve(x_end));
            let (dx, dy) = (-px + sx, py - sy);
            let rot = sign * (x_end * x_end / (2.0 * c)).atan();
            let (s, co) = rot.sin_cos();
            return [co * dx - s * dy, s * dx + co * dy];
        }
        if self.kappa[0] == self.kappa[1] {
            // Straight or circle: x = sin(κu)/κ, y = 2·sin²(κu/2)/κ.
            let k = self.kappa[0];
            if k == 0.0 {
                return [u, 0.0];
            }
            let a = k * u;
            return [a.sin() / k, 2.0 * (0.5 * a).sin().powi(2) / k];
        }
        let panels = (u.abs() / PANEL_M).ceil().max(1.0) as usize;
        let h = u / panels as f64;
        let mut p = [0.0, 0.0];
        for k in 0..panels {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            p[0] += gauss(a, b, |v| self.heading(v).cos());
            p[1] += gauss(a, b, |v| self.heading(v).sin());
        }
        p
    }
}
