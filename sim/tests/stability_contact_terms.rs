//! The wheel/rail terms of the linear model (`sim::stability`) against the
//! simulator's own contact chain (`sim::wheel_rail::WheelRail`: elastic Hertz
//! contact at the online contact points, creepages from the wheel-material
//! velocities, the scenario's linear Kalker law), term by term, on `crh380a`
//! (S1002 on 60E1 1:40, back-to-back 1353 mm).
//!
//! The simulator's wheelset is held quasi-statically: at each pose its height
//! and roll are solved (Newton) so that the rails carry the axle load W with no
//! roll moment, it spins at V/r of the centred contact and every other velocity
//! is the one perturbed. Finite differences about the centred equilibrium give
//! ∂(F_y, M_z)/∂(y, ψ, ẏ, ψ̇) (ẏ with its roll rate σẏ, as in the reduced
//! coordinates), compared with the same derivatives of the linear model,
//! −(K_c + W z'') and −C_c; the lateral stiffness is split into its creep part
//! (Σ F_y cos δ of the creep forces: the spin-creep term −2 f23 cos²δ₀ (ε − σ)/r₀)
//! and its normal-force part (Σ −N sin δ: the gravitational stiffness W z'').
//! The two parts nearly cancel for this low-conicity pair (1.86e5 vs −1.48e5
//! N/m), so each is checked on its own.

//!
//! At back-to-back 1360 mm (two patches per wheel) the contact-chain
//! linearisation of `sim::stability::contact_chain` is checked against this
//! file's own quasi-static wheelset (free-rolling spin as the simulator's free
//! wheelset settles to it, V/Ω 0.4300269 vs 0.4300267 m; every term to 1e-3
//! of its row's scale). There the lateral creep damping with the roll
//! re-solved (the contact carrying the creep forces' roll moment) is
//! −2.493e5 N·s/m; at a fixed pose it is 0.38 % smaller, and with the rigid
//! constraint's σ·M_x added 2.34 % larger; with the chain's roll-moment map
//! κ_y M_x added (κ_y = 8.34e-3 /m against σ = 5.98e-2 /m) it is the
//! re-solved value to 1e-3. Holding the spin at V/r of the
//! rigid contact (not free rolling for two patches at different radii) gives
//! a ∂M_z/∂y of −8.98e6 N; free rolling gives −8.03e6
//! N over ±0.05 mm.
use nalgebra::{UnitQuaternion, Vector3};
use sim::multibody::{BodyState, FrameKinematics};
use sim::scenario::Scenario;
use sim::stability::{GeometryLinearisation, StabilityOptions, running_model, scenario_geometry};
use sim::wheel_rail::{RailState, WheelRail, WheelsetContact};
use vehicle_models::Vehicle;

const SPEED: f64 = 110.0;

fn scenario() -> Scenario {
    let mut sc = Scenario::default_scenario();
    sc.vehicle = "crh380a".into();
    sc.contact.creep_law = sim::scenario::CreepLaw::Linear;
    sc
}

fn contact(vehicle: &Vehicle, sc: &Scenario) -> WheelRail {
    sc.wheel_rail(scenario_geometry(vehicle, sc).unwrap())
        .unwrap()
        .without_contact_damping()
}

/// Wheelset pose and velocities: lateral y, height z of the axle above r₀,
/// roll, yaw; rates [ẏ, φ̇, ψ̇]; spin V/r of the centred rigid contact.
#[derive(Debug, Clone, Copy)]
struct Pose {
    y: f64,
    z: f64,
    roll: f64,
    yaw: f64,
    rates: [f64; 3],
}

fn forces(wr: &WheelRail, p: &Pose) -> WheelsetContact {
    let rc = wr.geometry.rigid_contact(0.0, 1e-9).unwrap().left[0].rolling_radius;
    forces_at_spin(wr, p, SPEED / rc)
}

/// [`forces`] with the wheelset spinning at `spin` (rad/s).
fn forces_at_spin(wr: &WheelRail, p: &Pose, spin: f64) -> WheelsetContact {
    let r0 = wr.geometry.dimensions().nominal_radius;
    let mut s = BodyState::at_rest(Vector3::new(0.0, p.y, r0 + p.z));
    s.rotation = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, p.yaw))
        * UnitQuaternion::from_scaled_axis(Vector3::new(p.roll, 0.0, 0.0));
    s.velocity.y = p.rates[0];
    s.angular_velocity =
        s.rotation * Vector3::y() * spin + Vector3::new(p.rates[1], 0.0, p.rates[2]);
    let f = FrameKinematics::axle_box(&s);
    wr.wheelset_on_rails(&s, &f, SPEED, [RailState::default(); 2])
        .unwrap()
}

/// The pose at lateral shift y with F_z = w and M_x = 0 (Newton on height and roll).
fn equilibrium(wr: &WheelRail, y: f64, w: f64) -> Pose {
    let rc = wr.geometry.rigid_contact(0.0, 1e-9).unwrap().left[0].rolling_radius;
    equilibrium_at_spin(wr, y, 0.0, w, SPEED / rc, [0.0; 3])
}

/// [`equilibrium`] at yaw `yaw` with the wheelset spinning at `spin` and
/// moving at `rates` (ẏ, φ̇, ψ̇).
fn equilibrium_at_spin(
    wr: &WheelRail,
    y: f64,
    yaw: f64,
    w: f64,
    spin: f64,
    rates: [f64; 3],
) -> Pose {
    let forces = |wr: &WheelRail, p: &Pose| forces_at_spin(wr, p, spin);
    let rc = wr.geometry.rigid_contact(y, 1e-9).unwrap();
    let mut p = Pose {
        y,
        z: rc.pose.z - 1e-4,
        roll: rc.pose.roll,
        yaw,
        rates,
    };
    let res = |p: &Pose| {
        let c = forces(wr, p);
        [c.force.z - w, c.torque.x]
    };
    for _ in 0..50 {
        let f0 = res(&p);
        let (hz, hr) = (1e-8, 1e-7);
        let fz = res(&Pose { z: p.z + hz, ..p });
        let fr = res(&Pose {
            roll: p.roll + hr,
            ..p
        });
        let j = [
            [(fz[0] - f0[0]) / hz, (fr[0] - f0[0]) / hr],
            [(fz[1] - f0[1]) / hz, (fr[1] - f0[1]) / hr],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dz = (j[1][1] * f0[0] - j[0][1] * f0[1]) / det;
        let dr = (-j[1][0] * f0[0] + j[0][0] * f0[1]) / det;
        p.z -= dz;
        p.roll -= dr;
        if dz.abs() < 1e-13 && dr.abs() < 1e-12 {
            let f = res(&p);
            assert!(f[0].abs() < 1e-3 * w && f[1].abs() < 1.0, "{f:?}");
            return p;
        }
    }
    panic!("no quasi-static equilibrium at y = {y}");
}

/// (creep part, normal-force part) of the lateral force: Σ F_y cos δ, Σ −N sin δ.
fn lateral_parts(c: &WheelsetContact) -> (f64, f64) {
    c.wheels.iter().fold((0.0, 0.0), |(cr, nf), w| {
        (
            cr + w.creep_fy * w.contact_angle.cos(),
            nf - w.normal_force * w.contact_angle.sin(),
        )
    })
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn linear_wheel_rail_terms_match_the_simulators_contact_chain() {
    let veh = vehicle_models::builtin::load("crh380a").unwrap();
    let sc = scenario();
    let wr = contact(&veh, &sc);
    let q = vehicle_models::statics::static_wheel_loads(&veh, 9.81).unwrap()[0];
    let w = 2.0 * q;
    let h = 0.05e-3;
    let opts = StabilityOptions {
        geometry: GeometryLinearisation::Range { half_width_m: h },
        ..Default::default()
    };
    let (model, lin) = running_model(&veh, &sc, &opts).unwrap();
    let l = lin[0];
    let iy = model.dof_names.iter().position(|n| n == "ws1_y").unwrap();
    let iyaw = model.dof_names.iter().position(|n| n == "ws1_yaw").unwrap();

    // Centred state: one contact per wheel; spin creepage and f23 as linearised.
    let p0 = equilibrium(&wr, 0.0, w);
    let c0 = forces(&wr, &p0);
    let left = c0.wheels[0];
    assert!(c0.wheels.iter().all(|w| w.n_contacts == 1));
    let phi0 = -l.contact_angle.sin() / l.rolling_radius;
    let f23_sim = -left.creep_fy / left.phi;
    let f23_lin = -l.creep_jacobian[1][2];
    eprintln!(
        "centred: spin {:.6} 1/m (linear {phi0:.6}); f23 {f23_sim:.1} N m (linear {f23_lin:.1}); N {:.1} N (linear {:.1})",
        left.phi,
        left.normal_force,
        q / l.contact_angle.cos()
    );
    assert!(rel(left.phi, phi0) < 5e-3, "spin {} vs {phi0}", left.phi);
    assert!(rel(f23_sim, f23_lin) < 5e-3, "f23 {f23_sim} vs {f23_lin}");

    // ∂/∂y: central difference over ±h, each side at its own equilibrium.
    let (pp, pm) = (equilibrium(&wr, h, w), equilibrium(&wr, -h, w));
    let (cp, cm) = (forces(&wr, &pp), forces(&wr, &pm));
    let (crp, nfp) = lateral_parts(&cp);
    let (crm, nfm) = lateral_parts(&cm);
    let k_spin_sim = -(crp - crm) / (2.0 * h);
    let k_grav_sim = -(nfp - nfm) / (2.0 * h);
    let k_sim = -(cp.force.y - cm.force.y) / (2.0 * h);
    let k_spin_lin = model.k_creep[(iy, iy)];
    let k_grav_lin = l.axle_load * l.centre_height_curvature;
    eprintln!(
        "lateral stiffness, N/m: spin creep {k_spin_sim:.4e} (linear {k_spin_lin:.4e}, {:.1e}); \
         normal forces {k_grav_sim:.4e} (linear W z'' {k_grav_lin:.4e}, {:.1e}); total {k_sim:.4e} (linear {:.4e})",
        rel(k_spin_sim, k_spin_lin),
        rel(k_grav_sim, k_grav_lin),
        k_spin_lin + k_grav_lin
    );
    assert!(rel(k_spin_sim + k_grav_sim, k_sim) < 1e-6);
    assert!(rel(k_spin_sim, k_spin_lin) < 0.03);
    assert!(rel(k_grav_sim, k_grav_lin) < 0.03);
    let dmz_dy = -(cp.torque.z - cm.torque.z) / (2.0 * h);
    let dmz_dy_lin = model.k_creep[(iyaw, iy)];
    eprintln!(
        "yaw moment per y (longitudinal creep, conicity): {dmz_dy:.5e} N (linear {dmz_dy_lin:.5e})"
    );
    assert!(rel(dmz_dy, dmz_dy_lin) < 0.01);

    // Yaw, lateral velocity (with roll rate σẏ) and yaw rate about the centred state.
    let sig = l.roll_slope;
    let d = 1e-5;
    let cases = [
        (
            "psi",
            Pose { yaw: d, ..p0 },
            -model.k_creep.column(iyaw),
            1.0,
        ),
        (
            "y_dot",
            Pose {
                rates: [d, sig * d, 0.0],
                ..p0
            },
            -model.c_creep_v.column(iy),
            1.0 / SPEED,
        ),
        (
            "psi_dot",
            Pose {
                rates: [0.0, 0.0, d],
                ..p0
            },
            -model.c_creep_v.column(iyaw),
            1.0 / SPEED,
        ),
    ];
    for (name, p, col, scale) in cases {
        let c = forces(&wr, &p);
        let (dfy, dmz) = ((c.force.y - c0.force.y) / d, (c.torque.z - c0.torque.z) / d);
        let (lfy, lmz) = (col[iy] * scale, col[iyaw] * scale);
        eprintln!(
            "d/d{name}: F_y {dfy:+.5e} (linear {lfy:+.5e}), M_z {dmz:+.5e} (linear {lmz:+.5e})"
        );
        // The leading term of each column (f22 for ψ and ẏ, f11 b² for ψ̇) to 1 %;
        // the cross terms (f23 η, neglected spin moment) are 1e-3 of it.
        let (lead_sim, lead_lin) = if lfy.abs() > lmz.abs() {
            (dfy, lfy)
        } else {
            (dmz, lmz)
        };
        assert!(
            rel(lead_sim, lead_lin) < 0.01,
            "{name}: {lead_sim} vs {lead_lin}"
        );
    }
}

/// At back-to-back 1360 mm the S1002/60E1 pair is close to two-point contact at
/// the centre (the rigid-contact table jumps near 0.25 mm): the simulator's
/// elastic contact, whose approach (≈ 0.1 mm) exceeds the gap at the second
/// point, loads two patches per wheel, which a single-point rigid-contact
/// linearisation cannot represent (stability_twin.rs).
#[test]
fn at_back_to_back_1360_the_simulator_carries_two_patches_per_wheel_at_the_centre() {
    let mut veh = vehicle_models::builtin::load("crh380a").unwrap();
    veh.wheelset_geometry.back_to_back = 1.360;
    let sc = scenario();
    let wr = contact(&veh, &sc);
    let q = vehicle_models::statics::static_wheel_loads(&veh, 9.81).unwrap()[0];
    let p0 = equilibrium(&wr, 0.0, 2.0 * q);
    let c0 = forces(&wr, &p0);
    let rc = wr.geometry.rigid_contact(0.0, 1e-9).unwrap();
    eprintln!(
        "1360 mm: contacts per wheel {} / {}; rigid contact points {} / {}",
        c0.wheels[0].n_contacts,
        c0.wheels[1].n_contacts,
        rc.left.len(),
        rc.right.len()
    );
    assert!(c0.wheels.iter().all(|w| w.n_contacts == 2));
    // and 1353 mm (crh380a as given) has one.
    let veh = vehicle_models::builtin::load("crh380a").unwrap();
    let wr = contact(&veh, &sc);
    let c = forces(&wr, &equilibrium(&wr, 0.0, 2.0 * q));
    assert!(c.wheels.iter().all(|w| w.n_contacts == 1));
}

/// The contact-chain linearisation (`sim::stability::contact_chain`) at
/// back-to-back 1360 mm against this file's own quasi-static wheelset: the
/// free-rolling spin the simulator itself settles to, and the derivatives of
/// F_y and M_z by this file's Newton equilibria. Both are finite differences
/// of the same contact chain, so this checks the linearisation's equilibria,
/// spin, signs and the generalized force Q_y = F_y + σ M_x (M_x = 0 here) —
/// to 1e-3 of each row's scale (the steps differ: 2 µm / 1e-6 here and there).
#[test]
fn at_back_to_back_1360_the_contact_chain_terms_are_the_derivatives_of_the_simulators_chain() {
    use sim::run::Simulation;
    use sim::stability::{ChainSteps, linearise_contact_chain};
    use sim::wheel_rail::RigidTrack;
    let mut veh = vehicle_models::builtin::load("crh380a").unwrap();
    veh.wheelset_geometry.back_to_back = 1.360;
    let mut sc = scenario();
    sc.track.kind = "perfect".into();
    sc.speed_mps = SPEED;
    sc.duration_s = 1.0;
    let wr = contact(&veh, &sc);
    let w = 2.0 * vehicle_models::statics::static_wheel_loads(&veh, 9.81).unwrap()[0];
    // The spin the simulator's free wheelset settles to (mean over 0.5…1 s).
    let mut sim = Simulation::new(&sc, &veh, Box::new(RigidTrack::perfect())).unwrap();
    let lead = sim.model.wheelsets[0];
    let (mut sum, mut n) = (0.0, 0usize);
    for _ in 0..sc.step_count() {
        sim.step().unwrap();
        if sim.time() >= 0.5 {
            sum += sim.body_states()[lead].angular_velocity.y;
            n += 1;
        }
    }
    let spin = sum / n as f64;
    let chain = linearise_contact_chain(&wr, w, SPEED, &ChainSteps::default()).unwrap();
    let rc = wr.geometry.rigid_contact(0.0, 1e-9).unwrap().left[0].rolling_radius;
    eprintln!(
        "free rolling: simulator V/Ω {:.7} m, contact chain {:.7} m (rigid contact {rc:.7} m)",
        SPEED / spin,
        chain.free_rolling_radius
    );
    assert!(rel(SPEED / spin, chain.free_rolling_radius) < 1e-5);

    let h = 2e-6;
    let eq = |y: f64, yaw: f64| equilibrium_at_spin(&wr, y, yaw, w, spin, [0.0; 3]);
    let (pp, pm) = (eq(h, 0.0), eq(-h, 0.0));
    let sigma = (pp.roll - pm.roll) / (2.0 * h);
    let f = |p: &Pose| forces_at_spin(&wr, p, spin);
    let d = |a: &WheelsetContact, b: &WheelsetContact, step: f64| {
        [
            (a.force.y - b.force.y) / (2.0 * step),
            (a.torque.z - b.torque.z) / (2.0 * step),
        ]
    };
    let dy = d(&f(&pp), &f(&pm), h);
    let dpsi = d(&f(&eq(0.0, 1e-6)), &f(&eq(0.0, -1e-6)), 1e-6);
    // Rates about the centred pose, height and roll re-solved with the rates
    // (the contact carries the creep forces' roll moment, as in the simulator).
    let ydot = 1e-6 * SPEED;
    let rate = |r: [f64; 3]| f(&equilibrium_at_spin(&wr, 0.0, 0.0, w, spin, r));
    let dydot = d(
        &rate([ydot, sigma * ydot, 0.0]),
        &rate([-ydot, -sigma * ydot, 0.0]),
        ydot,
    );
    let psidot = 1e-6 * SPEED / 0.75;
    let dpsidot = d(
        &rate([0.0, 0.0, psidot]),
        &rate([0.0, 0.0, -psidot]),
        psidot,
    );
    // The same at the fixed centred pose, with and without σ·M_x (module doc
    // of sim::stability::contact_chain).
    let p0 = eq(0.0, 0.0);
    let fixed_rate = |r: [f64; 3]| f(&Pose { rates: r, ..p0 });
    let (a, b) = (
        fixed_rate([ydot, sigma * ydot, 0.0]),
        fixed_rate([-ydot, -sigma * ydot, 0.0]),
    );
    let fy_fixed = (a.force.y - b.force.y) / (2.0 * ydot);
    let mx_fixed = (a.torque.x - b.torque.x) / (2.0 * ydot);
    // The roll-moment map κ_y of the chain: the re-solved roll returns the
    // creep forces' roll moment as κ_y M_x of lateral force.
    let kappa = chain.terms.roll_moment_map[0];
    let mapped = fy_fixed + kappa * mx_fixed;
    eprintln!(
        "roll-moment map κ_y {kappa:.4e} /m (σ {sigma:.4e}): fixed pose + κ_y dM_x/dẏ {mapped:.5e} vs re-solved {:.5e} N·s/m",
        dydot[0]
    );
    assert!(rel(mapped, dydot[0]) < 1e-3);
    eprintln!(
        "lateral creep damping dF_y/dẏ: re-solved roll {:.5e}, fixed pose {fy_fixed:.5e} ({:+.2}%), \
         fixed pose + σ dM_x/dẏ {:.5e} ({:+.2}%) N·s/m",
        dydot[0],
        100.0 * (fy_fixed / dydot[0] - 1.0),
        fy_fixed + sigma * mx_fixed,
        100.0 * ((fy_fixed + sigma * mx_fixed) / dydot[0] - 1.0)
    );
    let k = [[-dy[0], -dpsi[0]], [-dy[1], -dpsi[1]]];
    let cv = [
        [-SPEED * dydot[0], -SPEED * dpsidot[0]],
        [-SPEED * dydot[1], -SPEED * dpsidot[1]],
    ];
    eprintln!(
        "1360 mm, this file: K {k:?}, C·V {cv:?}, roll slope {sigma:.5e}\n          chain: K {:?}, C·V {:?}, roll slope {:.5e}",
        chain.terms.stiffness, chain.terms.damping_times_speed, chain.roll_slope
    );
    assert!(rel(chain.roll_slope, sigma) < 1e-3);
    for (a, b) in [
        (chain.terms.stiffness, k),
        (chain.terms.damping_times_speed, cv),
    ] {
        for r in 0..2 {
            let scale = b[r][0].abs().max(b[r][1].abs());
            for c in 0..2 {
                let e = (a[r][c] - b[r][c]).abs() / scale;
                assert!(
                    e < 1e-3,
                    "[{r}][{c}]: chain {} vs {} ({e:.2e})",
                    a[r][c],
                    b[r][c]
                );
            }
        }
    }
    // Why the rigid-contact spin gives ≈ 1.6 ×: at the spin V/r of the rigid contact (not free
    // rolling for two patches at different radii) every patch carries a static
    // longitudinal creepage, and the yaw moment per shift is larger.
    let (ap, am) = (
        equilibrium_at_spin(&wr, 0.05e-3, 0.0, w, SPEED / rc, [0.0; 3]),
        equilibrium_at_spin(&wr, -0.05e-3, 0.0, w, SPEED / rc, [0.0; 3]),
    );
    let fixed = |p: &Pose| forces_at_spin(&wr, p, SPEED / rc);
    eprintln!(
        "dM_z/dy over ±0.05 mm: spin V/r_rigid {:.4e} N, free rolling {:.4e} N",
        (fixed(&ap).torque.z - fixed(&am).torque.z) / 1e-4,
        {
            let (bp, bm) = (eq(0.05e-3, 0.0), eq(-0.05e-3, 0.0));
            (f(&bp).torque.z - f(&bm).torque.z) / 1e-4
        }
    );
}
