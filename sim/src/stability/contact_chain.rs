//! Linearisation of the wheel/rail forces of one wheelset **as the simulator
//! computes them**: central finite differences of the simulator's own contact
//! chain ([`crate::wheel_rail::WheelRail`]: online contact points, elastic
//! Hertz contact at every loaded patch, creepages from the wheel-material
//! velocities, the scenario's creep law) about the centred, statically loaded,
//! freely rolling wheelset on straight perfect track.
//!
//! Unlike the rigid-contact linearisation of [`super::linearisation`], which
//! assumes one contact point per wheel, this sees every patch the elastic
//! contact loads: with S1002 on 60E1 1:40 at back-to-back 1360 mm the
//! simulator's contact carries two patches per wheel at the centre (the gap to
//! the second point is smaller than the Hertz approach), whose combined
//! yaw moment per lateral shift is 1.43 × that of the single rigid point,
//! with f11 1.08 × and f22 1.15 × (sim/tests/stability_contact_chain.rs).
//! (The 1.6 × of an earlier measurement held the spin at V/r of the rigid
//! contact: with two patches at different radii that is not free rolling,
//! every patch then carries a static longitudinal creepage, and the
//! simulator's free wheelset does settle at the free-rolling spin,
//! sim/tests/stability_contact_terms.rs.)
//!
//! ## The quasi-static wheelset
//! The wheelset's vertical and roll motions on the contact stiffness
//! (≈ 1 GN/m per wheel, hundreds of Hz) are much faster than hunting (< 10 Hz),
//! so they are held quasi-statically: at each pose (lateral shift y, yaw ψ)
//! the height z and roll φ are solved by Newton's method so that the rails
//! carry the axle load W (ΣF_z = W) with no roll moment (M_x = 0) — the
//! elastic counterpart of the rigid-contact constraint of [`super`] (the roll
//! moment that the primary suspension or the gyroscopic coupling put on the
//! wheelset is small against the contact's roll stiffness, ≈ 1e-3, and is
//! mapped on y by the model with σ, as the other roll moments). The spin
//! Ω₀ is that of free rolling at the centred pose (M_y = 0: no traction) and
//! is kept for the perturbed poses: spin perturbations are even in (y, ψ) and
//! decouple to first order ([`super`], "Coordinates").
//!
//! ## The terms
//! With the wheelset's reduced coordinates q = (y, ψ) of [`super::model`]
//! (roll slaved as φ = σ y, σ = dφ/dy of the quasi-static equilibrium), the
//! generalized contact forces are Q_y = F_y + σ M_x and Q_ψ = M_z (F, M the
//! total contact force and moment about the wheelset centre, track frame;
//! M_x = 0 to the Newton tolerance at every equilibrium below, so Q_y = F_y).
//! The linear model needs
//!
//! * K_wr = −∂Q/∂(y, ψ): central differences between the equilibria at ±h_y
//!   and ±h_ψ (this includes the creep stiffness, the gravitational stiffness
//!   of the normal forces and the rotation/load change of the static spin
//!   creep forces, for all patches);
//! * C_wr·V = −V ∂Q/∂(ẏ, ψ̇) about the centred pose, with the roll rate
//!   σ ẏ that the reduced coordinates give ẏ, and height and roll re-solved
//!   with the rates present: the roll moment of the creep forces (≈ r₀ F_y
//!   about the centre) is carried by the contact itself, as in the simulator,
//!   where the wheelset's roll on the contact stiffness is fast. (Mapping that
//!   moment with σ instead, Q_y = F_y + σ M_x at a fixed pose as a rigid
//!   constraint would, gives a lateral creep damping 2.3 % larger at 1360 mm;
//!   the fixed pose without it, 0.4 % smaller: sim/tests/stability_contact_terms.rs.)
//!   For a creep law that depends
//!   on the creepages only (all laws of [`crate::contact::creep`]: creepages
//!   are velocities divided by V) K_wr and C_wr·V do not depend on V, which
//!   is the structure K_c + C_c/V of [`super::model`]; the terms are evaluated
//!   at one reference speed and the independence is checked in the tests.
//!
//! ## Roll moments on the wheelset
//! The linear model keeps the wheelset roll slaved, φ = σ y, and a rigid
//! contact constraint would pass a roll moment M applied to the wheelset
//! (inertia I_x φ̈, gyroscopic I_y Ω ψ̇, primary suspension) to the lateral
//! equation as σ M (virtual work). The elastic contact does something else:
//! M rolls the wheelset by M/K_φ (K_φ = −∂M_x/∂φ, ≈ 2.4e9 N·m/rad), which
//! changes the contact forces by ∂(F_y, M_z)/∂φ · M/K_φ. So the chain also
//! gives the roll-moment map κ = (∂F_y/∂φ, ∂M_z/∂φ)/K_φ at the centred pose,
//! which the model uses in place of (σ, 0) as the generalized-force map of
//! the wheelset's roll ([`super::model`]: reduced = T_Lᵀ(full)T). For
//! S1002/60E1 κ_y ≪ σ because the creep forces depend on the roll at fixed
//! y as strongly as the normal forces do, with the opposite sign (1360 mm:
//! ∂F_y/∂φ = 7.6e7 normal − 4.2e7 creep N/rad; κ_y = 8.3e-3 /m,
//! σ = 6.0e-2 /m). The same map is what re-solving the roll under the rates
//! does to the creep forces' own roll moment (checked in
//! sim/tests/stability_contact_terms.rs).
//!
//! The Hunt–Crossley contact damping of the simulator (a numerical device,
//! `sim::wheel_rail::CONTACT_DAMPING_ALPHA`) is set to zero here. Its
//! lateral damping is of order 1.5 α N (sin δ₀ + σ b) sin δ₀ ≈ 20 N·s/m per
//! wheel (α = 0.1 s/m, N = 69 kN, δ₀ = 0.024, σ b = 0.045), 1e-4 of the
//! creep damping 2 f22 / V ≈ 1.2e5 N·s/m at 230 m/s; in the simulator
//! itself, α = 0 instead of 0.1 changes the envelope ratio at 225 m/s
//! (crh380a at 1360 mm, 0.02 mm start) from 0.84 to 0.89, inside the
//! 0.84–1.01 spread of halving the time step.
//!
//! ## Finite-difference steps (see [`ChainSteps`])
//! The lateral step h_y = 2 µm is 1/70 of the Hertz approach at the static
//! load (0.14 mm at 1360 mm), so the Hertz nonlinearity N ∝ δ^{3/2} and the
//! motion of the patches across the profiles stay in the O(h²) truncation
//! term; it is large against the roundoff of the forces (≈ 1e-9 relative,
//! i.e. ≈ 1e-4 N on 1e5 N, giving ≈ 50 N/m on stiffnesses of 1e5…1e7). The
//! yaw and rate steps give creepages of 1e-6, deep inside the linear range
//! of every creep law (the saturation creepage is μN/f11 ≈ 4e-3). For the
//! S1002/60E1 pair at 1360 mm both wheels keep two patches up to at least
//! 0.3 mm shift and the yaw moment per shift changes by 0.3 % up to 0.2 mm,
//! so the step is far from any change of the patch count. Halving every
//! step changes the terms by < 1e-4 of their row's scale
//! (sim/tests/stability_contact_chain.rs asserts < 1e-3).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::multibody::{BodyState, FrameKinematics};
use crate::sim_error::{SimError, SimResult};
use crate::wheel_rail::{RailState, WheelRail, WheelsetContact};

const SOURCE: &str = "stability (contact chain)";

/// Finite-difference steps of the contact-chain linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSteps {
    /// Lateral shift step h_y, m.
    pub lateral_m: f64,
    /// Yaw step h_ψ, rad (lateral creepage h_ψ).
    pub yaw_rad: f64,
    /// Rate steps as creepages: ẏ = c·V (lateral creepage c), ψ̇ = c·V/b
    /// (longitudinal creepage c at the contact half span b).
    pub creepage: f64,
}

impl Default for ChainSteps {
    /// h_y = 2 µm, h_ψ = 1e-6 rad, rate creepage 1e-6 (module doc).
    fn default() -> Self {
        ChainSteps {
            lateral_m: 2e-6,
            yaw_rad: 1e-6,
            creepage: 1e-6,
        }
    }
}

impl ChainSteps {
    /// Every step finite and in (0, 1e-4] (larger steps leave the linear range).
    pub fn validate(&self) -> SimResult<()> {
        for (n, v) in [
            ("lateral_m", self.lateral_m),
            ("yaw_rad", self.yaw_rad),
            ("creepage", self.creepage),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1e-4) {
                return Err(SimError::invalid(
                    SOURCE,
                    format!("step {n}"),
                    format!("{v}: expected a finite value in (0, 1e-4]"),
                ));
            }
        }
        Ok(())
    }

    /// All steps multiplied by `f` (for convergence checks).
    pub fn scaled(&self, f: f64) -> ChainSteps {
        ChainSteps {
            lateral_m: self.lateral_m * f,
            yaw_rad: self.yaw_rad * f,
            creepage: self.creepage * f,
        }
    }
}

/// The linear wheel/rail terms of one wheelset in its reduced coordinates
/// (y, ψ), from the simulator's contact chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelRailTerms {
    /// K_wr = −∂(Q_y, Q_ψ)/∂(y, ψ): rows (Q_y, Q_ψ), columns (y, ψ);
    /// N/m, N/rad; N·m/m, N·m/rad.
    pub stiffness: [[f64; 2]; 2],
    /// C_wr·V = −V ∂(Q_y, Q_ψ)/∂(ẏ, ψ̇) (the damping is this over V).
    pub damping_times_speed: [[f64; 2]; 2],
    /// Roll-moment map (κ_y, κ_ψ): the lateral force and yaw moment, per unit
    /// roll moment applied to the wheelset, that its quasi-static elastic
    /// contact returns, m⁻¹ and 1 (module doc); the rigid constraint's
    /// virtual work would give (σ, 0).
    pub roll_moment_map: [f64; 2],
}

/// Everything the contact-chain linearisation of one wheelset gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainLinearisation {
    /// The wheel/rail terms.
    pub terms: WheelRailTerms,
    /// Roll per lateral shift σ = dφ/dy of the quasi-static equilibrium, rad/m.
    pub roll_slope: f64,
    /// V/Ω₀ of the freely rolling centred wheelset, m.
    pub free_rolling_radius: f64,
    /// Height of the wheelset centre above its nominal radius at the centred
    /// equilibrium, m (negative: the Hertz approach).
    pub centred_height: f64,
    /// Loaded patches per wheel at the centred equilibrium (left, right).
    pub patches: (usize, usize),
}

/// Pose of the quasi-static wheelset.
#[derive(Debug, Clone, Copy)]
struct Pose {
    y: f64,
    z: f64,
    roll: f64,
    yaw: f64,
    spin: f64,
    /// Rates ẏ, φ̇, ψ̇.
    rates: [f64; 3],
}

fn forces(wr: &WheelRail, p: &Pose, v: f64) -> SimResult<WheelsetContact> {
    let r_nom = wr.geometry.dimensions().nominal_radius;
    let mut s = BodyState::at_rest(Vector3::new(0.0, p.y, r_nom + p.z));
    s.rotation = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, p.yaw))
        * UnitQuaternion::from_scaled_axis(Vector3::new(p.roll, 0.0, 0.0));
    s.velocity.y = p.rates[0];
    s.angular_velocity =
        s.rotation * Vector3::y() * p.spin + Vector3::new(p.rates[1], 0.0, p.rates[2]);
    let f = FrameKinematics::axle_box(&s);
    wr.wheelset_on_rails(&s, &f, v, [RailState::default(); 2])
}

/// Newton's method on the unknowns `free` (indices into (z, roll, spin)) of
/// `p` for the residuals (F_z − W, M_x, M_y) of the same indices. Jacobian by
/// forward differences with steps 1e-9 m, 1e-8 rad and 1e-8·Ω (perturbations
/// of 1e-5 of the Hertz approach, of the wheel-height difference and of the
/// creepage scale).
fn equilibrate(
    wr: &WheelRail,
    mut p: Pose,
    w: f64,
    v: f64,
    free: &[usize],
) -> SimResult<(Pose, WheelsetContact)> {
    let get = |p: &Pose, i: usize| [p.z, p.roll, p.spin][i];
    let set = |p: &mut Pose, i: usize, x: f64| match i {
        0 => p.z = x,
        1 => p.roll = x,
        _ => p.spin = x,
    };
    let res = |c: &WheelsetContact| [c.force.z - w, c.torque.x, c.torque.y];
    let n = free.len();
    let steps = [1e-9, 1e-8, 1e-8 * p.spin.abs().max(1.0)];
    // Convergence: height to 1e-14 m, roll to 1e-13 rad, spin to 1e-12 relative.
    let tol = [1e-14, 1e-13, 1e-12 * p.spin.abs().max(1.0)];
    for _ in 0..60 {
        let c0 = forces(wr, &p, v)?;
        let r0 = res(&c0);
        let mut jac = Matrix3::identity();
        for (col, &j) in free.iter().enumerate() {
            let mut q = p;
            set(&mut q, j, get(&p, j) + steps[j]);
            let r = res(&forces(wr, &q, v)?);
            for (row, &i) in free.iter().enumerate() {
                jac[(row, col)] = (r[i] - r0[i]) / steps[j];
            }
        }
        let mut rhs = Vector3::zeros();
        for (row, &i) in free.iter().enumerate() {
            rhs[row] = r0[i];
        }
        let dx = jac.lu().solve(&rhs).ok_or_else(|| {
            SimError::Model(format!(
                "{SOURCE}: singular equilibrium Jacobian at y = {} m, yaw = {} rad (wheelset off the rails?)",
                p.y, p.yaw
            ))
        })?;
        let mut done = true;
        for (k, &j) in free.iter().enumerate().take(n) {
            let x = get(&p, j) - dx[k];
            set(&mut p, j, x);
            done &= dx[k].abs() < tol[j];
        }
        if done {
            let c = forces(wr, &p, v)?;
            return Ok((p, c));
        }
    }
    Err(SimError::Model(format!(
        "{SOURCE}: no quasi-static equilibrium of the wheelset at y = {} m, yaw = {} rad \
         for axle load {w} N after 60 Newton steps",
        p.y, p.yaw
    )))
}

/// The quasi-static wheelset at one pose: its height, roll and spin and the
/// contact forces of the simulator's chain there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiStatic {
    /// Lateral shift y, m.
    pub lateral: f64,
    /// Yaw ψ, rad.
    pub yaw: f64,
    /// Height of the centre above the nominal radius, m.
    pub height: f64,
    /// Roll, rad.
    pub roll: f64,
    /// Spin Ω, rad/s.
    pub spin: f64,
    /// The contact forces (F_z = W, M_x = 0 to the Newton tolerance).
    pub contact: WheelsetContact,
}

fn start_pose(wr: &WheelRail, v: f64) -> SimResult<Pose> {
    let rigid = wr.geometry.rigid_contact(0.0, 1e-9)?;
    // The rigid contact lowered by a typical Hertz approach (0.1 mm).
    Ok(Pose {
        y: 0.0,
        z: rigid.pose.z - 1e-4,
        roll: 0.0,
        yaw: 0.0,
        spin: v / rigid.left[0].rolling_radius,
        rates: [0.0; 3],
    })
}

fn quasi_static(p: &Pose, contact: WheelsetContact) -> QuasiStatic {
    QuasiStatic {
        lateral: p.y,
        yaw: p.yaw,
        height: p.z,
        roll: p.roll,
        spin: p.spin,
        contact,
    }
}

/// The centred, freely rolling wheelset under axle load `axle_load_n` at
/// speed `speed_mps` (height, roll and spin solved; Hunt–Crossley damping
/// of `wr` ignored, module doc).
pub fn centred_free_rolling(
    wr: &WheelRail,
    axle_load_n: f64,
    speed_mps: f64,
) -> SimResult<QuasiStatic> {
    let wr = wr.without_contact_damping();
    let (p, c) = equilibrate(
        &wr,
        start_pose(&wr, speed_mps)?,
        axle_load_n,
        speed_mps,
        &[0, 1, 2],
    )?;
    Ok(quasi_static(&p, c))
}

/// The quasi-static wheelset at lateral shift `y` (m) and yaw `yaw` (rad),
/// spinning at the spin of `centred` ([`centred_free_rolling`] with the same
/// load and speed): height and roll solved for F_z = W, M_x = 0.
pub fn quasi_static_at(
    wr: &WheelRail,
    centred: &QuasiStatic,
    axle_load_n: f64,
    speed_mps: f64,
    y: f64,
    yaw: f64,
) -> SimResult<QuasiStatic> {
    let wr = wr.without_contact_damping();
    let p = Pose {
        y,
        z: centred.height,
        roll: centred.roll,
        yaw,
        spin: centred.spin,
        rates: [0.0; 3],
    };
    let (p, c) = equilibrate(&wr, p, axle_load_n, speed_mps, &[0, 1])?;
    Ok(quasi_static(&p, c))
}

/// Roll step of the roll-moment map, rad: it moves each wheel vertically by
/// b·h ≈ 7.5e-8 m, 5e-4 of the Hertz approach, and changes F_y by ≈ 2 N,
/// large against the force roundoff (≈ 1e-4 N).
const ROLL_STEP_RAD: f64 = 1e-7;

/// Largest Hertz approach accepted at the centred equilibrium, m: a steel
/// tread contact carries ≈ 0.1 mm at a 70 kN wheel load (approach ∝ N^{2/3},
/// Johnson 1985 §4.2), so 1 mm means a load ≈ 30 × that, beyond the elastic
/// tread contact the simulator models.
const MAX_APPROACH_M: f64 = 1e-3;

/// The centred equilibrium must be a tread contact of both wheels with a
/// plausible elastic approach.
fn check_centred(p: &Pose, c: &WheelsetContact, rigid_z: f64, w: f64) -> SimResult<()> {
    let approach = rigid_z - p.z;
    // (a NaN approach is not plausible either)
    let plausible = approach.abs() <= MAX_APPROACH_M;
    if !plausible || c.wheels.iter().any(|w| w.n_contacts == 0) {
        return Err(SimError::invalid(
            SOURCE,
            "axle load",
            format!(
                "{w} N: the centred wheelset sinks {:.3} mm into the rails (patches {} / {}); \
                 expected an elastic tread contact with an approach below {} mm",
                approach * 1e3,
                c.wheels[0].n_contacts,
                c.wheels[1].n_contacts,
                MAX_APPROACH_M * 1e3
            ),
        ));
    }
    Ok(())
}

/// Generalized forces (Q_y, Q_ψ) = (F_y + σ M_x, M_z).
fn generalized(c: &WheelsetContact, sigma: f64) -> [f64; 2] {
    [c.force.y + sigma * c.torque.x, c.torque.z]
}

/// Linearises the contact chain `wr` of a wheelset with axle load
/// `axle_load_n` (N, carried by both rails) at speed `speed_mps`, with
/// finite-difference steps `steps`. The Hunt–Crossley damping of `wr` is
/// ignored (set to zero; module doc).
///
/// Errors: a non-positive or non-finite load or speed, bad steps, no
/// quasi-static equilibrium (e.g. a load the contact cannot carry).
pub fn linearise_contact_chain(
    wr: &WheelRail,
    axle_load_n: f64,
    speed_mps: f64,
    steps: &ChainSteps,
) -> SimResult<ChainLinearisation> {
    steps.validate()?;
    for (n, v) in [("axle load", axle_load_n), ("speed", speed_mps)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::invalid(
                SOURCE,
                n,
                format!("{v}: expected a finite value > 0"),
            ));
        }
    }
    let wr = wr.without_contact_damping();
    let v = speed_mps;
    let rigid = wr.geometry.rigid_contact(0.0, 1e-9)?;
    let b = 0.5 * (rigid.left[0].position.y - rigid.right[0].position.y);
    let (p0, c0) = equilibrate(&wr, start_pose(&wr, v)?, axle_load_n, v, &[0, 1, 2])?;
    check_centred(&p0, &c0, rigid.pose.z, axle_load_n)?;
    let hy = steps.lateral_m;
    let at = |y: f64, yaw: f64| equilibrate(&wr, Pose { y, yaw, ..p0 }, axle_load_n, v, &[0, 1]);
    let ((pp, cp), (pm, cm)) = (at(hy, 0.0)?, at(-hy, 0.0)?);
    let sigma = (pp.roll - pm.roll) / (2.0 * hy);
    let hpsi = steps.yaw_rad;
    let ((_, cyp), (_, cym)) = (at(0.0, hpsi)?, at(0.0, -hpsi)?);
    let diff = |a: &WheelsetContact, c: &WheelsetContact, h: f64| {
        let (qa, qc) = (generalized(a, sigma), generalized(c, sigma));
        [(qa[0] - qc[0]) / (2.0 * h), (qa[1] - qc[1]) / (2.0 * h)]
    };
    let d_y = diff(&cp, &cm, hy);
    let d_psi = diff(&cyp, &cym, hpsi);
    // Rates: central differences about the centred pose, height and roll
    // re-solved with the rates present (the roll moment of the creep forces is
    // carried by the contact, module doc).
    let rate = |rates: [f64; 3]| {
        equilibrate(&wr, Pose { rates, ..p0 }, axle_load_n, v, &[0, 1]).map(|(_, c)| c)
    };
    let ydot = steps.creepage * v;
    let d_ydot = diff(
        &rate([ydot, sigma * ydot, 0.0])?,
        &rate([-ydot, -sigma * ydot, 0.0])?,
        ydot,
    );
    let psidot = steps.creepage * v / b;
    let d_psidot = diff(
        &rate([0.0, 0.0, psidot])?,
        &rate([0.0, 0.0, -psidot])?,
        psidot,
    );
    // Roll-moment map: ∂(F_y, M_z)/∂φ over −∂M_x/∂φ at the centred pose (the
    // height change is of second order in φ by symmetry).
    let h_roll = ROLL_STEP_RAD;
    let (rp, rm) = (
        forces(
            &wr,
            &Pose {
                roll: p0.roll + h_roll,
                ..p0
            },
            v,
        )?,
        forces(
            &wr,
            &Pose {
                roll: p0.roll - h_roll,
                ..p0
            },
            v,
        )?,
    );
    let roll_stiffness = -(rp.torque.x - rm.torque.x) / (2.0 * h_roll);
    // (a NaN stiffness fails too)
    let stiff = roll_stiffness > 0.0;
    if !stiff {
        return Err(SimError::Model(format!(
            "{SOURCE}: the centred wheelset has no roll stiffness on its contact ({roll_stiffness} N m/rad)"
        )));
    }
    let kappa = [
        (rp.force.y - rm.force.y) / (2.0 * h_roll) / roll_stiffness,
        (rp.torque.z - rm.torque.z) / (2.0 * h_roll) / roll_stiffness,
    ];
    let terms = WheelRailTerms {
        stiffness: [[-d_y[0], -d_psi[0]], [-d_y[1], -d_psi[1]]],
        damping_times_speed: [
            [-v * d_ydot[0], -v * d_psidot[0]],
            [-v * d_ydot[1], -v * d_psidot[1]],
        ],
        roll_moment_map: kappa,
    };
    let all = terms
        .stiffness
        .iter()
        .chain(&terms.damping_times_speed)
        .flatten()
        .chain(&terms.roll_moment_map)
        .chain([&sigma]);
    if all.into_iter().any(|x| !x.is_finite()) {
        return Err(SimError::Model(format!(
            "{SOURCE}: a wheel/rail term is not finite ({terms:?}, roll slope {sigma})"
        )));
    }
    Ok(ChainLinearisation {
        terms,
        roll_slope: sigma,
        free_rolling_radius: v / p0.spin,
        centred_height: p0.z,
        patches: (c0.wheels[0].n_contacts, c0.wheels[1].n_contacts),
    })
}
