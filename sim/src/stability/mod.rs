//! # Linear stability of the running vehicle
//!
//! The eigenvalues of the whole vehicle running at speed V on straight,
//! perfect track, linearised about the centred position, versus V (the root
//! locus), and the **linear critical speed**: the lowest V at which an
//! eigenvalue crosses into the right half-plane. This is the classic
//! small-amplitude check of a nonlinear simulator (Wickens, *Fundamentals of
//! Rail Vehicle Dynamics*, 2003, ch. 2–4; Iwnicki (ed.), *Handbook of Railway
//! Vehicle Dynamics*, 2006, ch. "Stability"; Garg & Dukkipati, *Dynamics of
//! Railway Vehicle Systems*, 1984, ch. 7).
//!
//! * [`linearisation`]: the contact of one wheelset linearised from the
//!   rigid-contact table and Kalker's coefficients;
//! * [`contact_chain`]: alternatively, the wheel/rail forces of one wheelset
//!   linearised by central differences of the simulator's own contact chain
//!   (every elastic patch, the scenario's creep law), option
//!   [`WheelRailLinearisation::ContactChain`];
//! * [`model`]: the lateral equations of the vehicle, A(V), eigenvalues, modes;
//! * [`locus`]: root locus, `root_locus.csv`, critical speed by bracketing and
//!   Illinois refinement.
//! * [`ramp_down`]: the nonlinear counterpart, the critical speed of the
//!   simulator by the ramp-down method (hunting dies out as the speed falls),
//!   every wheelset watched;
//! * [`running_gear`]: which wheelsets run in which bogie.
//!
//! ## Coordinates
//! Car body and bogie frames: lateral y, roll φ, yaw ψ; wheelsets: lateral y
//! and yaw ψ, with their roll and height tied to y by the rigid contact
//! (φ_w = σ y, z_w = ½ z'' y², σ and z'' from the table): the wheel/rail normal
//! forces are the constraint forces of this (ideal, workless) constraint. The
//! full 6-DOF M, C, K of `vehicle-models` (`assembly::assemble`, DOF set
//! `full`, every element at its attachment points) are projected on these
//! coordinates, M_r = TᵀMT etc., with T the map from lateral to full
//! coordinates. The longitudinal/vertical/pitch motions decouple from the
//! lateral ones for a left–right symmetric vehicle on centred straight track
//! and are left out (the coupling blocks of K and C are checked to be zero).
//! Wheelset spin perturbations are symmetric (longitudinal) and left out too:
//! Ω = V/r₀. Dampers with series stiffness (yaw dampers) keep their
//! deflection s as a state: F = k_s(Dq − s) = c ṡ. Nonlinear dampers enter
//! with their slope at zero velocity, bump stops with clearance not at all
//! (the `vehicle-models` linearisation).
//!
//! ## Wheel/rail terms (per wheel, left wheel given; right wheel mirrored)
//! Contact point p = (0, ±b, −r₀) from the wheelset centre, contact angle
//! ±δ₀, contact frame t_x = (1, 0, 0), t_y = (0, cos δ, sin δ),
//! n = (0, −sin δ, cos δ) ([`crate::contact`] conventions). The velocity of
//! the wheel material relative to the rail, v = v_c + ω × p + V e_x with
//! ω = Ω(−ψ, 1, φ) + (φ̇, 0, ψ̇), gives to first order (Kalker's definition
//! ξ = v·t_x/V, η = v·t_y/V, φ_s = ω·n/V, as in [`crate::contact::creepage`];
//! v·n = 0 on a rigid contact, so v·t_y = v_y / cos δ):
//!
//! * ξ_L = −λ y / r₀ − b ψ̇ / V (λ = dr_L/dy, rolling radii r₀ ± λy);
//! * η_L = (ẏ + r₀ φ̇ − V ψ) / (V cos δ₀);
//! * φ_L = −sin δ₀ / r₀ + cos δ₀ (ψ̇/V − (ε y − φ)/r₀), ε = dδ_L/dy; the
//!   static part −sin δ₀/r₀ is the spin of the coned tread, the perturbation
//!   is the spin creepage that the contact angle gives with lateral shift.
//!
//! Creep forces F_x = −f11 ξ, F_y = −f22 η − f23 φ_s, M_z = f23 η − f33 φ_s
//! (Kalker's linear theory) with f11 = G ab C11, f22 = G ab C22,
//! f23 = G (ab)^{3/2} C23, f33 = G (ab)² C33, the Hertz ellipse a, b at the
//! static normal load N₀ = Q₀/cos δ₀ and C_ij from Kalker 1990 Table E.3
//! ([`crate::contact::kalker`]). **C33 is not sourced**: without a user C33
//! the spin moment M_z is neglected entirely (as the simulator's linear law
//! does; its f23 η part is about f23/(f11 b²) ≈ 3e-3 of the longitudinal
//! creep yaw moment). Option [`linearisation::CreepSlope::Saturated`]
//! replaces the Kalker slopes by the tangent of a saturated law (e.g. Shen–
//! Hedrick–Elkins) at the static state (ξ = η = 0, φ = φ₀), which includes
//! the small reduction by the static spin. The forces act at p; their
//! generalized forces are Jᵀ F (point Jacobian) and Rᵀ M_z n (rotation
//! Jacobian), projected with Tᵀ.
//!
//! Geometric stiffness of the preloads: a suspension element or dead load
//! carrying the static force F₀ (constant direction, as the simulator applies
//! it) at body point r gives its body the rotational stiffness
//! (F₀·r) I − r F₀ᵀ, e.g. −W h in roll for a weight W carried h above the CG
//! (the destabilising pendulum term of the car body on its air springs).
//!
//! Gravitational stiffness: the normal forces are workless for motions that
//! keep both wheels on the rails, so the only potential term they leave is
//! the rise of the wheelset centre under the axle load W = Q_L + Q_R, giving
//! the lateral stiffness W z'' (z'' = d²z/dy² of the rigid contact); to
//! leading order this is Q₀ (1 + r₀σ) d(tan δ_L + tan δ_R)/dy, the
//! contact-angle-difference (gravitational) stiffness of the textbooks. The
//! moments of the normal forces under yaw (gravitational yaw stiffness,
//! O(W r₀ δ₀²)), the rotation of the static spin creep force f23 φ₀ with the
//! contact angle and its change with the wheel load (f23 ∝ N, under lateral
//! load transfer) are neglected. Against the simulator's elastic contact
//! chain (quasi-static, `crh380a`, sim/tests/stability_contact_terms.rs) they
//! are indeed small: the lateral load transfer is ΔN/N ≈ 1e-4 per 0.05 mm, the
//! yaw moment they leave is 1e-5 of f22's, and the spin-creep (−1.48e5 N/m)
//! and gravitational (1.86e5 N/m) stiffnesses agree to 2 % and 1.2 %. The
//! linearisation assumes one contact patch per wheel; where the simulator's
//! elastic contact loads two at the centre (S1002/60E1 at 1360 mm
//! back-to-back) the two models differ (sim/tests/stability_twin.rs), and
//! [`WheelRailLinearisation::ContactChain`] linearises the simulator's own
//! contact forces instead ([`contact_chain`]).
//!
//! **Contact-chain option** ([`WheelRailLinearisation::ContactChain`],
//! [`contact_chain`]): instead of the per-wheel rigid-contact terms above
//! (creep stiffness and damping, W z''), each wheelset's 2 × 2 blocks
//! K_wr = −∂(Q_y, Q_ψ)/∂(y, ψ) and C_wr·V = −V ∂(Q_y, Q_ψ)/∂(ẏ, ψ̇) are the
//! central differences of the simulator's own contact chain about the
//! centred, statically loaded, freely rolling wheelset with height and roll
//! held quasi-statically; σ is then the roll slope of that elastic equilibrium
//! and r₀ = V/Ω₀ of free rolling, and roll moments on the wheelset (inertia,
//! gyroscopic, suspension) reach its y and ψ equations through the elastic
//! contact's roll-moment map κ instead of the rigid constraint's σ
//! (generalized forces T_Lᵀ Q with T_L = T but κ in the wheelset roll rows). With one patch per wheel (`crh380a` as
//! given) it reproduces the rigid-contact terms to 0.5 %; at 1360 mm it sees
//! both patches (sim/tests/stability_contact_chain.rs, stability_twin.rs).
//!
//! Spinning wheelsets add the gyroscopic terms I_x φ̈ − I_y Ω ψ̇ = M_x,
//! I_z ψ̈ + I_y Ω φ̇ = M_z.
//!
//! The slopes λ, ε, σ and z' are taken from the rigid-contact table of
//! [`crate::contact::geometry::WheelsetGeometry`], either by a least-squares
//! line over a range |y| ≤ h or as the first-harmonic (describing-function)
//! slope at amplitude A ([`linearisation::GeometryLinearisation`]).
//!
//! ## Equations and critical speed
//! M q̈ + (C_s + C_c/V + V G) q̇ + (K_s + K_c) q + Σ Dᵀ k_s (D q − s) = 0,
//! ṡ = (k_s/c)(D q − s); the critical speed is where max Re s(V) = 0, bracketed
//! on the grid and refined by the Illinois method ([`locus::critical_speed`]).
//!
//! ## Closed forms used in the tests
//! **Restrained cone wheelset** (mass m, yaw inertia I, lateral and yaw
//! stiffness k_y, k_ψ to a fixed frame; δ₀ = ε = σ = 0, no spin): with
//! C_y = 2 f22, C_ψ = 2 f11 b², K_c = 4 f11 f22 b λ / r₀,
//!
//! m ÿ + (C_y/V) ẏ + k_y y − 2 f22 ψ = 0,
//! I ψ̈ + (C_ψ/V) ψ̇ + k_ψ ψ + (2 f11 b λ/r₀) y = 0,
//!
//! whose characteristic polynomial is
//! (m s² + C_y s/V + k_y)(I s² + C_ψ s/V + k_ψ) + K_c = a₄s⁴ + a₃s³ + a₂s² + a₁s + a₀,
//! a₄ = mI, a₃ = A₃/V with A₃ = m C_ψ + I C_y, a₂ = P + C_y C_ψ/V² with
//! P = m k_ψ + I k_y, a₁ = A₁/V with A₁ = C_y k_ψ + C_ψ k_y, a₀ = k_y k_ψ + K_c.
//! All aᵢ > 0, so by Routh–Hurwitz the quartic is stable iff
//! H₃ = a₁(a₂a₃ − a₁a₄) − a₀a₃² > 0. With u = 1/V,
//! H₃ = u²[A₁A₃P + u²A₁A₃C_yC_ψ − A₁²mI − a₀A₃²], which vanishes at
//!
//! V_c² = A₁ A₃ C_y C_ψ / (a₀ A₃² + A₁² m I − A₁ A₃ P)
//!
//! (stable for V < V_c; no critical speed if the denominator is ≤ 0).
//! **Large-creep (Wickens) limit**: with f11 = f22 = f → ∞ the numerator
//! grows as f⁴ and the denominator as K_c A₃² ∝ f⁴, so
//! V_c² → A₁ C_y C_ψ / (K_c A₃) = (r₀ b/λ)(k_ψ + b² k_y)/(I + m b²),
//! using C_yC_ψ/K_c = r₀b/λ and A₁/A₃ = (k_ψ + b²k_y)/(I + m b²) for f11 = f22.
//! **Kinematic oscillation**: for k_y = k_ψ = 0 and s = V p, the polynomial is
//! V⁴ mI p⁴ + V²(m C_ψ + I C_y) p³ + C_yC_ψ p² + K_c = 0, which for V → 0
//! gives p² = −K_c/(C_yC_ψ) = −λ/(r₀b): the Klingel oscillation at
//! f = V/(2π)·√(λ/(r₀ b)), with a relative correction O(m V² p / C_y).

pub mod contact_chain;
pub mod linearisation;
pub mod locus;
pub mod model;
pub mod ramp_down;
pub mod running_gear;

pub use contact_chain::{
    ChainLinearisation, ChainSteps, QuasiStatic, WheelRailTerms, centred_free_rolling,
    linearise_contact_chain, quasi_static_at,
};

pub use linearisation::{
    CreepSlope, GeometryLinearisation, WheelsetLinearisation, linearise_wheelsets,
};
pub use locus::{
    LinearCriticalSpeed, LocusPoint, ROOT_LOCUS_HEADER, critical_speed, root_locus, root_locus_csv,
    root_locus_with_progress, speed_grid,
};
pub use model::{Mode, RunningModel};

use vehicle_models::Vehicle;
use vehicle_models::frames::STANDARD_GRAVITY;

use crate::contact::geometry::WheelsetGeometry;
use crate::scenario::Scenario;
use crate::sim_error::{SimError, SimResult};

/// Where the linear wheel/rail forces come from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum WheelRailLinearisation {
    /// One rigid contact point per wheel: geometry slopes from the
    /// rigid-contact table ([`StabilityOptions::geometry`]) and Kalker's
    /// coefficients at the Hertz ellipse of the static load (or the saturated
    /// slope) — the textbook linearisation of the module doc.
    #[default]
    RigidContact,
    /// Central differences of the simulator's own contact chain
    /// ([`contact_chain`]): every loaded elastic patch, the scenario's creep
    /// law, material and friction, about the centred, statically loaded,
    /// freely rolling wheelset at `reference_speed_mps` (the terms are
    /// independent of it for the laws of [`crate::contact::creep`]). The
    /// geometry option is then used only for the descriptive fields of
    /// [`WheelsetLinearisation`]; `saturated_creep` and `c33` must be left at
    /// their defaults (the chain uses the scenario's law as the simulator does).
    ContactChain {
        /// Speed at which the chain is evaluated, m/s.
        reference_speed_mps: f64,
        /// Finite-difference steps.
        steps: ChainSteps,
    },
}

impl WheelRailLinearisation {
    /// The contact-chain option with the default steps at 100 m/s.
    ///
    /// ```
    /// use sim::scenario::Scenario;
    /// use sim::stability::{StabilityOptions, WheelRailLinearisation, running_model};
    /// let mut vehicle = vehicle_models::builtin::load("crh380a").unwrap();
    /// vehicle.wheelset_geometry.back_to_back = 1.360; // two patches per wheel
    /// let mut sc = Scenario::default_scenario();
    /// sc.contact.creep_law = sim::scenario::CreepLaw::Linear;
    /// let opts = StabilityOptions {
    ///     wheel_rail: WheelRailLinearisation::contact_chain(),
    ///     ..Default::default()
    /// };
    /// let (model, lin) = running_model(&vehicle, &sc, &opts).unwrap();
    /// assert!(lin[0].wheel_rail.is_some());
    /// assert!(model.max_real_part(100.0).unwrap() < 0.0); // stable at 100 m/s
    /// ```
    pub fn contact_chain() -> WheelRailLinearisation {
        WheelRailLinearisation::ContactChain {
            reference_speed_mps: 100.0,
            steps: ChainSteps::default(),
        }
    }
}

/// Choices of the linearisation that are not in the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityOptions {
    /// Geometry linearisation (default: harmonic at 3 mm amplitude, the
    /// reference amplitude of the equivalent conicity in EN 14363 / UIC 518).
    pub geometry: GeometryLinearisation,
    /// Use the tangent of the scenario's creep law at the static state instead
    /// of Kalker's linear coefficients.
    pub saturated_creep: bool,
    /// User C33 (spin moment); `None`: spin moment neglected.
    pub c33: Option<f64>,
    /// Rigid-contact (default) or contact-chain wheel/rail terms.
    pub wheel_rail: WheelRailLinearisation,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        StabilityOptions {
            geometry: GeometryLinearisation::Harmonic { amplitude_m: 3e-3 },
            saturated_creep: false,
            c33: None,
            wheel_rail: WheelRailLinearisation::RigidContact,
        }
    }
}

/// The contact geometry the simulator builds for `vehicle` in `scenario`
/// (same profiles, rail inclination, gauge, back-to-back, flange back, r₀).
pub fn scenario_geometry(vehicle: &Vehicle, scenario: &Scenario) -> SimResult<WheelsetGeometry> {
    scenario.wheelset_geometry(vehicle)
}

/// Linearises every wheelset of `vehicle` with the contact settings of
/// `scenario` (profiles, G, ν, μ, creep law) and the static wheel loads of
/// `vehicle-models`, and builds the running model.
pub fn running_model(
    vehicle: &Vehicle,
    scenario: &Scenario,
    options: &StabilityOptions,
) -> SimResult<(RunningModel, Vec<WheelsetLinearisation>)> {
    if vehicle.wheelsets().is_empty() {
        // RunningModel::new gives the clear error before any geometry work.
        RunningModel::new(vehicle, &[])?;
    }
    let geometry = scenario_geometry(vehicle, scenario)?;
    let loads = vehicle_models::statics::static_wheel_loads(vehicle, STANDARD_GRAVITY)?;
    let per_ws: Vec<f64> = loads.chunks(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let creep = if options.saturated_creep {
        CreepSlope::Saturated(scenario.creep_model())
    } else {
        CreepSlope::Kalker { c33: options.c33 }
    };
    let lin = linearise_wheelsets(
        &geometry,
        &per_ws,
        options.geometry,
        creep,
        &scenario.material(),
        scenario.contact.friction,
    )?;
    let lin = match options.wheel_rail {
        WheelRailLinearisation::RigidContact => lin,
        WheelRailLinearisation::ContactChain {
            reference_speed_mps,
            steps,
        } => {
            if options.saturated_creep || options.c33.is_some() {
                return Err(SimError::invalid(
                    "stability",
                    if options.saturated_creep {
                        "saturated_creep"
                    } else {
                        "c33"
                    },
                    "not used with the contact-chain linearisation (it takes the scenario's \
                     creep law as the simulator does): leave it at its default"
                        .to_string(),
                ));
            }
            let wr = scenario.wheel_rail(geometry)?.without_contact_damping();
            lin.iter()
                .zip(&per_ws)
                .map(|(l, &q0)| {
                    let c = linearise_contact_chain(&wr, 2.0 * q0, reference_speed_mps, &steps)?;
                    Ok(with_chain_terms(l, &c))
                })
                .collect::<SimResult<Vec<_>>>()?
        }
    };
    let model = RunningModel::new(vehicle, &lin)?;
    Ok((model, lin))
}

/// `rigid` with the contact-chain terms `c`: the model's roll slope and
/// spin radius from the chain, and as descriptive equivalents (the rigid
/// model's relations, module doc, with the rigid half span b):
/// f22_eq = −K_yψ/2, f11_eq = (C·V)_ψψ/(2b²), λ_eq = K_ψy r/(2 f11_eq b).
pub fn with_chain_terms(
    rigid: &WheelsetLinearisation,
    c: &ChainLinearisation,
) -> WheelsetLinearisation {
    let t = &c.terms;
    let b = rigid.contact_half_span;
    let r = c.free_rolling_radius;
    let f22 = -0.5 * t.stiffness[0][1];
    let f11 = t.damping_times_speed[1][1] / (2.0 * b * b);
    let mut jac = rigid.creep_jacobian;
    jac[0][0] = -f11;
    jac[1][1] = -f22;
    WheelsetLinearisation {
        rolling_radius: r,
        roll_slope: c.roll_slope,
        conicity: t.stiffness[1][0] * r / (2.0 * f11 * b),
        creep_jacobian: jac,
        wheel_rail: Some(c.terms),
        ..*rigid
    }
}
