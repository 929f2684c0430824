//! Linearisation of the wheel/rail contact of one wheelset about the centred
//! position on straight, perfect track: contact geometry slopes from the
//! rigid-contact table of [`WheelsetGeometry`] and creep-force slopes from
//! Kalker's linear theory (or from the slope of a saturated creep law at the
//! static state). The formulas and their sources are in [`super`] (module doc).

use crate::contact::creep::{CreepInput, CreepModel};
use crate::contact::creepage::Creepages;
use crate::contact::geometry::{RigidContact, WheelsetGeometry};
use crate::contact::hertz::{Material, hertz_contact};
use crate::contact::kalker::creep_coefficients;
use crate::sim_error::{SimError, SimResult};

const SOURCE: &str = "stability";

/// How the nonlinear contact-geometry functions of the lateral shift y are
/// turned into slopes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeometryLinearisation {
    /// Least-squares straight line through the origin over |y| ≤ `half_width_m`
    /// (21 samples of the rigid-contact table).
    Range {
        /// Half-width of the range, m.
        half_width_m: f64,
    },
    /// First-harmonic (describing-function) slope for a sinusoidal lateral
    /// motion of amplitude `amplitude_m`: N(A) = (2/(πA)) ∫_{−π/2}^{π/2}
    /// f(A sin θ) sin θ dθ — the quasi-linearisation in the spirit of EN 15302's
    /// equivalent conicity (Gelb & Vander Velde, *Multiple-input describing
    /// functions*, 1968, ch. 2).
    Harmonic {
        /// Amplitude, m.
        amplitude_m: f64,
    },
}

impl GeometryLinearisation {
    /// Checks that the width/amplitude is finite, > 0 and at most 10 mm (flange
    /// contact begins near there for the built-in profiles).
    pub fn validate(&self) -> SimResult<()> {
        let (name, v) = match *self {
            GeometryLinearisation::Range { half_width_m } => ("half_width_m", half_width_m),
            GeometryLinearisation::Harmonic { amplitude_m } => ("amplitude_m", amplitude_m),
        };
        if !(v.is_finite() && v > 0.0 && v <= 0.010) {
            return Err(SimError::invalid(
                SOURCE,
                name,
                format!("{v} m: expected a finite value in (0, 0.010] m"),
            ));
        }
        Ok(())
    }

    fn extent(&self) -> f64 {
        match *self {
            GeometryLinearisation::Range { half_width_m } => half_width_m,
            GeometryLinearisation::Harmonic { amplitude_m } => amplitude_m,
        }
    }

    /// Slope of the odd function sampled as `f` at the symmetric grid `y`.
    fn slope(&self, y: &[f64], f: &[f64]) -> f64 {
        match *self {
            GeometryLinearisation::Range { .. } => {
                let (num, den) = y
                    .iter()
                    .zip(f)
                    .fold((0.0, 0.0), |(n, d), (y, f)| (n + y * f, d + y * y));
                num / den
            }
            GeometryLinearisation::Harmonic { amplitude_m } => {
                // Midpoint rule in θ over (−π/2, π/2); f linearly interpolated.
                const N: usize = 400;
                let h = std::f64::consts::PI / N as f64;
                let mut sum = 0.0;
                for k in 0..N {
                    let th = -std::f64::consts::FRAC_PI_2 + (k as f64 + 0.5) * h;
                    sum += interpolate(y, f, amplitude_m * th.sin()) * th.sin();
                }
                2.0 / (std::f64::consts::PI * amplitude_m) * sum * h
            }
        }
    }
}

fn interpolate(x: &[f64], f: &[f64], at: f64) -> f64 {
    let n = x.len();
    let i = match x.iter().position(|&v| v > at) {
        Some(0) => 0,
        Some(i) => i - 1,
        None => n - 2,
    }
    .min(n - 2);
    let t = (at - x[i]) / (x[i + 1] - x[i]);
    f[i] + t * (f[i + 1] - f[i])
}

/// Where the creep-force slopes come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CreepSlope {
    /// Kalker's linear theory: F_x = −f11 ξ, F_y = −f22 η − f23 φ,
    /// M_z = f23 η − f33 φ with f11 = G ab C11, f22 = G ab C22,
    /// f23 = G (ab)^{3/2} C23, f33 = G (ab)² C33. Without a C33 (none is
    /// sourced, see [`crate::contact::kalker`]) the spin moment M_z is
    /// neglected altogether, as the simulator's linear law does.
    Kalker {
        /// User-supplied C33, or `None` (spin moment neglected).
        c33: Option<f64>,
    },
    /// The tangent of a creep law at the static state (ξ = η = 0, spin
    /// φ₀ = −sin δ₀ / r₀ of the centred contact), by central differences.
    Saturated(CreepModel),
}

/// The linearised contact of one (left–right symmetric) wheelset. Left-wheel
/// values; the right wheel is the mirror image (y → −y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetLinearisation {
    /// Rolling radius r₀ of the centred contact, m.
    pub rolling_radius: f64,
    /// Lateral distance b of each contact point from the wheelset centre, m.
    pub contact_half_span: f64,
    /// Conicity λ = dr_L/dy = −dr_R/dy (half the slope of Δr = r_L − r_R).
    pub conicity: f64,
    /// Contact angle δ₀ of the left wheel at the centred position, rad (right: −δ₀).
    pub contact_angle: f64,
    /// Contact-angle slope ε = dδ_L/dy = dδ_R/dy, rad/m.
    pub contact_angle_slope: f64,
    /// Wheelset roll per lateral shift σ = dφ/dy on its rigid contact, rad/m.
    pub roll_slope: f64,
    /// Curvature of the wheelset-centre height on its rigid contact, z'' = d²z/dy², 1/m.
    pub centre_height_curvature: f64,
    /// Axle load W = Q_L + Q_R carried by the rails, N.
    pub axle_load: f64,
    /// Creep slopes of the left wheel: ∂(F_x, F_y, M_z)/∂(ξ, η, φ) in the contact
    /// frame (N, N, N·m per unit ξ, η and per 1/m of φ).
    pub creep_jacobian: [[f64; 3]; 3],
    /// Hertz semi-axes (a rolling, b lateral) at the static load, m (0 where
    /// the linearisation was given directly).
    pub semi_axes: (f64, f64),
    /// The wheel/rail terms linearised from the simulator's contact chain
    /// ([`super::contact_chain`]), or `None` (rigid contact). When present the
    /// model uses them *instead of* the terms built from `conicity`,
    /// `contact_angle_slope`, `creep_jacobian` and `centre_height_curvature`;
    /// those fields then hold the rigid-contact equivalents of the chain's
    /// terms (see [`super::WheelRailLinearisation::ContactChain`]), for reports.
    pub wheel_rail: Option<super::contact_chain::WheelRailTerms>,
}

impl WheelsetLinearisation {
    /// The classic cone wheelset with Kalker creep coefficients given directly:
    /// δ₀ = ε = σ = z'' = 0 (no gravitational stiffness, no spin), so that the
    /// equations reduce to those of Wickens (1965) used in the closed forms of
    /// [`super`].
    pub fn cone(
        rolling_radius: f64,
        contact_half_span: f64,
        conicity: f64,
        f11: f64,
        f22: f64,
    ) -> WheelsetLinearisation {
        WheelsetLinearisation {
            rolling_radius,
            contact_half_span,
            conicity,
            contact_angle: 0.0,
            contact_angle_slope: 0.0,
            roll_slope: 0.0,
            centre_height_curvature: 0.0,
            axle_load: 0.0,
            creep_jacobian: [[-f11, 0.0, 0.0], [0.0, -f22, 0.0], [0.0, 0.0, 0.0]],
            semi_axes: (0.0, 0.0),
            wheel_rail: None,
        }
    }

    /// Longitudinal creep coefficient f11 = −∂F_x/∂ξ, N.
    pub fn f11(&self) -> f64 {
        -self.creep_jacobian[0][0]
    }

    /// Lateral creep coefficient f22 = −∂F_y/∂η, N.
    pub fn f22(&self) -> f64 {
        -self.creep_jacobian[1][1]
    }

    /// Checks that every number is finite and r₀, b > 0.
    pub fn validate(&self) -> SimResult<()> {
        let all = [
            ("rolling_radius", self.rolling_radius),
            ("contact_half_span", self.contact_half_span),
            ("conicity", self.conicity),
            ("contact_angle", self.contact_angle),
            ("contact_angle_slope", self.contact_angle_slope),
            ("roll_slope", self.roll_slope),
            ("centre_height_curvature", self.centre_height_curvature),
            ("axle_load", self.axle_load),
        ];
        for (n, v) in all {
            if !v.is_finite() {
                return Err(SimError::invalid(SOURCE, n, format!("{v} is not finite")));
            }
        }
        for (n, v) in [
            ("rolling_radius", self.rolling_radius),
            ("contact_half_span", self.contact_half_span),
        ] {
            if v <= 0.0 {
                return Err(SimError::invalid(SOURCE, n, format!("{v} m: expected > 0")));
            }
        }
        let chain = self.wheel_rail.iter().flat_map(|t| {
            t.stiffness
                .iter()
                .chain(&t.damping_times_speed)
                .flatten()
                .copied()
        });
        let mut chain = chain;
        if chain.any(|v| !v.is_finite()) {
            return Err(SimError::invalid(
                SOURCE,
                "wheel_rail",
                "a contact-chain term is not finite".to_string(),
            ));
        }
        if self.creep_jacobian.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SimError::invalid(
                SOURCE,
                "creep_jacobian",
                "a creep slope is not finite".to_string(),
            ));
        }
        Ok(())
    }
}

/// Linearises the contact of wheelsets with static wheel loads `wheel_loads`
/// (N, the mean of the two wheels of each wheelset) on the rails of `geometry`.
///
/// The rigid-contact table is sampled at 21 shifts over the linearisation
/// range (±A for the harmonic method); r₀, b and δ₀ come from the centred
/// contact, the Hertz ellipse from its curvatures at the normal load
/// N₀ = Q₀ / cos δ₀ of each wheelset.
pub fn linearise_wheelsets(
    geometry: &WheelsetGeometry,
    wheel_loads: &[f64],
    method: GeometryLinearisation,
    creep: CreepSlope,
    material: &Material,
    friction: f64,
) -> SimResult<Vec<WheelsetLinearisation>> {
    method.validate()?;
    material.validate()?;
    if !(friction.is_finite() && friction > 0.0) {
        return Err(SimError::invalid(
            SOURCE,
            "friction",
            format!("{friction}: expected a finite coefficient > 0"),
        ));
    }
    let centred = geometry.rigid_contact(0.0, 1e-9)?;
    let (cl, cr) = (centred.left[0], centred.right[0]);
    let r0 = 0.5 * (cl.rolling_radius + cr.rolling_radius);
    let b = 0.5 * (cl.position.y - cr.position.y);
    let delta0 = 0.5 * (cl.contact_angle - cr.contact_angle);
    const HALF: i32 = 10;
    let ext = method.extent();
    let ys: Vec<f64> = (-HALF..=HALF)
        .map(|k| ext * k as f64 / HALF as f64)
        .collect();
    let table: Vec<RigidContact> = ys
        .iter()
        .map(|&y| {
            if y == 0.0 {
                Ok(centred.clone())
            } else {
                geometry.rigid_contact(y, 1e-9)
            }
        })
        .collect::<Result<_, _>>()?;
    let half_dr: Vec<f64> = table.iter().map(|t| 0.5 * t.delta_r()).collect();
    let mean_delta: Vec<f64> = table
        .iter()
        .map(|t| 0.5 * (t.left[0].contact_angle + t.right[0].contact_angle))
        .collect();
    let roll: Vec<f64> = table.iter().map(|t| t.pose.roll).collect();
    let z: Vec<f64> = table.iter().map(|t| t.pose.z).collect();
    // z'(y) by central differences (one-sided at the ends): an odd function.
    let n = ys.len();
    let dz: Vec<f64> = (0..n)
        .map(|i| {
            let (a, c) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (z[c] - z[a]) / (ys[c] - ys[a])
        })
        .collect();
    let (conicity, eps, sigma, zpp) = (
        method.slope(&ys, &half_dr),
        method.slope(&ys, &mean_delta),
        method.slope(&ys, &roll),
        method.slope(&ys, &dz),
    );
    let (ca, cb) = cl.hertz_curvatures();
    wheel_loads
        .iter()
        .enumerate()
        .map(|(k, &q0)| {
            if !(q0.is_finite() && q0 > 0.0) {
                return Err(SimError::invalid(
                    SOURCE,
                    format!("static wheel load of wheelset {}", k + 1),
                    format!("{q0} N: expected a finite load > 0"),
                ));
            }
            let n0 = q0 / delta0.cos();
            let hz = hertz_contact(ca, cb, n0, material)?;
            let jac = creep_slopes(
                creep,
                hz.a,
                hz.b,
                n0,
                friction,
                material,
                -delta0.sin() / r0,
            )?;
            let lin = WheelsetLinearisation {
                rolling_radius: r0,
                contact_half_span: b,
                conicity,
                contact_angle: delta0,
                contact_angle_slope: eps,
                roll_slope: sigma,
                centre_height_curvature: zpp,
                axle_load: 2.0 * q0,
                creep_jacobian: jac,
                semi_axes: (hz.a, hz.b),
                wheel_rail: None,
            };
            lin.validate()?;
            Ok(lin)
        })
        .collect()
}

/// The creep slopes of the left wheel for ellipse (a, b), normal force N₀ and
/// static spin φ₀.
fn creep_slopes(
    creep: CreepSlope,
    a: f64,
    b: f64,
    n0: f64,
    friction: f64,
    material: &Material,
    phi0: f64,
) -> SimResult<[[f64; 3]; 3]> {
    match creep {
        CreepSlope::Kalker { c33 } => {
            let k = creep_coefficients(a / b, material.poisson)?;
            let g = material.shear_modulus;
            let ab = a * b;
            let f11 = g * ab * k.c11;
            let f22 = g * ab * k.c22;
            let f23 = g * ab.powf(1.5) * k.c23;
            match c33 {
                Some(c33) => {
                    if !(c33.is_finite() && c33 > 0.0) {
                        return Err(SimError::invalid(
                            SOURCE,
                            "C33",
                            format!("{c33}: expected a finite value > 0"),
                        ));
                    }
                    let f33 = g * ab * ab * c33;
                    Ok([[-f11, 0.0, 0.0], [0.0, -f22, -f23], [0.0, f23, -f33]])
                }
                None => Ok([[-f11, 0.0, 0.0], [0.0, -f22, -f23], [0.0, 0.0, 0.0]]),
            }
        }
        CreepSlope::Saturated(model) => {
            creep_law_jacobian(&model, a, b, n0, friction, material, phi0)
        }
    }
}

/// ∂(F_x, F_y, M_z)/∂(ξ, η, φ) of `model` at (0, 0, φ₀) by central differences
/// (steps 1e-7 in ξ and η, 1e-6 /m in φ: well inside the linear range of the
/// saturation, whose creepage scale is μN/f11 ≈ 4e-3). A law that cannot give
/// M_z contributes none, as in the simulator.
fn creep_law_jacobian(
    model: &CreepModel,
    a: f64,
    b: f64,
    normal_force: f64,
    mu: f64,
    material: &Material,
    phi0: f64,
) -> SimResult<[[f64; 3]; 3]> {
    let eval = |xi: f64, eta: f64, phi: f64| -> SimResult<[f64; 3]> {
        let f = model.forces(&CreepInput {
            a,
            b,
            normal_force,
            mu,
            material: *material,
            creepages: Creepages { xi, eta, phi },
            rolling_speed: 1.0,
        })?;
        Ok([f.fx, f.fy, f.mz.unwrap_or(0.0)])
    };
    let steps = [1e-7, 1e-7, 1e-6];
    let mut jac = [[0.0; 3]; 3];
    for (j, &h) in steps.iter().enumerate() {
        let mut p = [0.0, 0.0, phi0];
        let mut m = p;
        p[j] += h;
        m[j] -= h;
        let fp = eval(p[0], p[1], p[2])?;
        let fm = eval(m[0], m[1], m[2])?;
        for i in 0..3 {
            jac[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Ok(jac)
}
