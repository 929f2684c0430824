//! The contact-chain linearisation (`sim::stability::contact_chain`,
//! option `WheelRailLinearisation::ContactChain`) where it must agree with the
//! rigid-contact one, and its numerical properties:
//!
//! * `crh380a` as given (S1002/60E1 1:40, back-to-back 1353 mm: one patch per
//!   wheel) — the chain's terms equal the rigid-contact linearisation's
//!   (tangent at the centre, the module doc of `sim::stability`) to 1 %: the
//!   rigid model takes the Hertz ellipse at N₀ = Q₀/cos δ₀ at the rigid
//!   contact point while the chain takes each patch at its own load and
//!   position (the approach moves the point), which is where the
//!   stability_contact_terms.rs comparison has its 0.2–2 % differences. The
//!   lateral stiffness K_yy is the small sum of the spin-creep (−1.48e5 N/m)
//!   and gravitational (+1.86e5 N/m) parts, so it is compared to 3 % of the
//!   gravitational part (the tolerance of those parts in
//!   stability_contact_terms.rs). The yaw stiffness that the rigid model
//!   neglects (gravitational yaw stiffness, module doc) must be below 1e-3 of
//!   the yaw-to-lateral creep stiffness 2 f22 b.
//! * convergence: halving all finite-difference steps changes every term by
//!   less than 1e-3 of its row's scale (both back-to-backs);
//! * speed: the terms at 30 and 250 m/s agree to 1e-6 (creepages are
//!   velocity ratios, so the linear law gives K and C·V independent of V);
//! * 1360 mm: two patches per wheel, and the yaw moment per lateral shift,
//!   f11 and f22 all larger than the single rigid point's;
//! * bad input.

use sim::scenario::Scenario;
use sim::stability::{
    ChainSteps, GeometryLinearisation, RunningModel, StabilityOptions, WheelRailLinearisation,
    WheelRailTerms, WheelsetLinearisation, linearise_contact_chain, running_model,
    scenario_geometry,
};
use sim::wheel_rail::WheelRail;
use vehicle_models::Vehicle;

fn scenario() -> Scenario {
    let mut sc = Scenario::default_scenario();
    sc.vehicle = "crh380a".into();
    sc.contact.creep_law = sim::scenario::CreepLaw::Linear;
    sc
}

fn crh380a(back_to_back: Option<f64>) -> Vehicle {
    let mut v = vehicle_models::builtin::load("crh380a").unwrap();
    if let Some(b) = back_to_back {
        v.wheelset_geometry.back_to_back = b;
    }
    v
}

fn rigid_options() -> StabilityOptions {
    StabilityOptions {
        geometry: GeometryLinearisation::Range {
            half_width_m: 0.05e-3,
        },
        ..Default::default()
    }
}

fn chain_options() -> StabilityOptions {
    StabilityOptions {
        wheel_rail: WheelRailLinearisation::contact_chain(),
        ..rigid_options()
    }
}

fn wheel_rail(v: &Vehicle, sc: &Scenario) -> WheelRail {
    sc.wheel_rail(scenario_geometry(v, sc).unwrap())
        .unwrap()
        .without_contact_damping()
}

/// The wheel/rail part of wheelset `k`'s reduced (y, ψ) block: stiffness
/// (creep + the gravitational W z'' of the rigid model) and damping × V.
fn block(model: &RunningModel, lin: &WheelsetLinearisation, k: usize) -> WheelRailTerms {
    let iy = model
        .dof_names
        .iter()
        .position(|n| *n == format!("ws{k}_y"))
        .unwrap();
    let ip = iy + 1;
    assert_eq!(model.dof_names[ip], format!("ws{k}_yaw"));
    let grav = if lin.wheel_rail.is_none() {
        lin.axle_load * lin.centre_height_curvature
    } else {
        0.0
    };
    let idx = [iy, ip];
    let mut t = WheelRailTerms {
        stiffness: [[0.0; 2]; 2],
        damping_times_speed: [[0.0; 2]; 2],
        roll_moment_map: lin
            .wheel_rail
            .map_or([lin.roll_slope, 0.0], |w| w.roll_moment_map),
    };
    for r in 0..2 {
        for c in 0..2 {
            t.stiffness[r][c] = model.k_creep[(idx[r], idx[c])];
            t.damping_times_speed[r][c] = model.c_creep_v[(idx[r], idx[c])];
        }
    }
    t.stiffness[0][0] += grav;
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn with_one_patch_per_wheel_the_contact_chain_reproduces_the_rigid_contact_terms() {
    let v = crh380a(None);
    let sc = scenario();
    let (mr, lr) = running_model(&v, &sc, &rigid_options()).unwrap();
    let (mc, lc) = running_model(&v, &sc, &chain_options()).unwrap();
    let mut worst = 0.0f64;
    for k in 0..v.wheelsets().len() {
        let (r, c) = (block(&mr, &lr[k], k + 1), block(&mc, &lc[k], k + 1));
        let kgrav = lr[k].axle_load * lr[k].centre_height_curvature;
        eprintln!(
            "ws{}: rigid {r:?}\n     chain {c:?}\n     W z'' {kgrav:.4e} N/m; equivalents: conicity {:.5} / {:.5}, f11 {:.4e} / {:.4e}, f22 {:.4e} / {:.4e}, radius {:.6} / {:.6} m, roll slope {:.4e} / {:.4e} rad/m",
            k + 1,
            lr[k].conicity,
            lc[k].conicity,
            lr[k].f11(),
            lc[k].f11(),
            lr[k].f22(),
            lc[k].f22(),
            lr[k].rolling_radius,
            lc[k].rolling_radius,
            lr[k].roll_slope,
            lc[k].roll_slope,
        );
        for (a, b) in [
            (c.stiffness[0][1], r.stiffness[0][1]),
            (c.stiffness[1][0], r.stiffness[1][0]),
            (c.damping_times_speed[0][0], r.damping_times_speed[0][0]),
            (c.damping_times_speed[0][1], r.damping_times_speed[0][1]),
            (c.damping_times_speed[1][1], r.damping_times_speed[1][1]),
            (lc[k].conicity, lr[k].conicity),
            (lc[k].f11(), lr[k].f11()),
            (lc[k].f22(), lr[k].f22()),
        ] {
            worst = worst.max(rel(a, b));
            assert!(
                rel(a, b) < 0.01,
                "ws{}: chain {a:.5e} vs rigid {b:.5e}",
                k + 1
            );
        }
        let dk = (c.stiffness[0][0] - r.stiffness[0][0]).abs() / kgrav.abs();
        assert!(dk < 0.03, "K_yy: {dk:.4} of W z''");
        let b = lr[k].contact_half_span;
        let kpsi = c.stiffness[1][1].abs() / (2.0 * lr[k].f22() * b);
        assert!(kpsi < 1e-3, "yaw stiffness {kpsi:.2e} of 2 f22 b");
        // V/Ω₀ of a single patch is the rigid rolling radius up to the approach.
        assert!(rel(lc[k].rolling_radius, lr[k].rolling_radius) < 1e-5);
    }
    eprintln!("largest relative difference of the leading terms: {worst:.2e}");
}

/// Largest change of any term, relative to its row's largest stiffness or
/// damping entry, between steps `s` and `s/2`.
fn step_change(wr: &WheelRail, w: f64) -> f64 {
    let s = ChainSteps::default();
    let a = linearise_contact_chain(wr, w, 100.0, &s).unwrap().terms;
    let b = linearise_contact_chain(wr, w, 100.0, &s.scaled(0.5))
        .unwrap()
        .terms;
    let mut worst = 0.0f64;
    for (ma, mb) in [
        (a.stiffness, b.stiffness),
        (a.damping_times_speed, b.damping_times_speed),
    ] {
        for r in 0..2 {
            let scale = ma[r][0].abs().max(ma[r][1].abs());
            for c in 0..2 {
                worst = worst.max((ma[r][c] - mb[r][c]).abs() / scale);
            }
        }
    }
    worst
}

#[test]
fn halving_the_finite_difference_steps_changes_the_terms_by_less_than_1e_3() {
    let sc = scenario();
    for btb in [None, Some(1.360)] {
        let v = crh380a(btb);
        let wr = wheel_rail(&v, &sc);
        let w = 2.0 * vehicle_models::statics::static_wheel_loads(&v, 9.81).unwrap()[0];
        let d = step_change(&wr, w);
        eprintln!("back-to-back {btb:?}: largest change on halving the steps {d:.2e}");
        assert!(d < 1e-3, "{d}");
    }
}

#[test]
fn the_terms_do_not_depend_on_the_reference_speed() {
    let sc = scenario();
    let v = crh380a(Some(1.360));
    let wr = wheel_rail(&v, &sc);
    let w = 2.0 * vehicle_models::statics::static_wheel_loads(&v, 9.81).unwrap()[0];
    let s = ChainSteps::default();
    let a = linearise_contact_chain(&wr, w, 30.0, &s).unwrap();
    let b = linearise_contact_chain(&wr, w, 250.0, &s).unwrap();
    let mut worst = 0.0f64;
    for (ma, mb) in [
        (a.terms.stiffness, b.terms.stiffness),
        (a.terms.damping_times_speed, b.terms.damping_times_speed),
    ] {
        for r in 0..2 {
            let scale = ma[r][0].abs().max(ma[r][1].abs());
            for c in 0..2 {
                worst = worst.max((ma[r][c] - mb[r][c]).abs() / scale);
            }
        }
    }
    eprintln!("30 vs 250 m/s: largest relative change {worst:.2e}");
    assert!(worst < 1e-6);
    assert!(rel(a.free_rolling_radius, b.free_rolling_radius) < 1e-9);
}

#[test]
fn at_back_to_back_1360_the_two_patches_stiffen_the_yaw_moment_and_the_creep_coefficients() {
    let v = crh380a(Some(1.360));
    let sc = scenario();
    let wr = wheel_rail(&v, &sc);
    let w = 2.0 * vehicle_models::statics::static_wheel_loads(&v, 9.81).unwrap()[0];
    let c = linearise_contact_chain(&wr, w, 100.0, &ChainSteps::default()).unwrap();
    assert_eq!(c.patches, (2, 2));
    let (mr, lr) = running_model(&v, &sc, &rigid_options()).unwrap();
    let (mc, lc) = running_model(&v, &sc, &chain_options()).unwrap();
    let (r, ch) = (block(&mr, &lr[0], 1), block(&mc, &lc[0], 1));
    let ratio_mz = ch.stiffness[1][0] / r.stiffness[1][0];
    let (rf11, rf22) = (lc[0].f11() / lr[0].f11(), lc[0].f22() / lr[0].f22());
    eprintln!(
        "1360 mm: dM_z/dy chain {:.4e} vs rigid {:.4e} N (x{ratio_mz:.3}); f11 x{rf11:.3}, f22 x{rf22:.3}; \
         equivalent conicity {:.4} vs {:.4} (x{:.3}); free-rolling radius {:.6} vs rigid {:.6} m; \
         roll slope {:.4e} vs {:.4e} rad/m",
        -ch.stiffness[1][0],
        -r.stiffness[1][0],
        lc[0].conicity,
        lr[0].conicity,
        lc[0].conicity / lr[0].conicity,
        lc[0].rolling_radius,
        lr[0].rolling_radius,
        lc[0].roll_slope,
        lr[0].roll_slope
    );
    // Two loaded patches per wheel: more contact area (creep coefficients ∝ ab)
    // and a larger radius difference per shift than the one rigid point.
    assert!(ratio_mz > 1.2, "{ratio_mz}");
    assert!(rf11 > 1.02 && rf22 > 1.02, "{rf11} {rf22}");
}

#[test]
fn bad_input_to_the_contact_chain_gives_clear_errors() {
    let v = crh380a(None);
    let sc = scenario();
    let wr = wheel_rail(&v, &sc);
    let e = linearise_contact_chain(&wr, -1.0, 100.0, &ChainSteps::default()).unwrap_err();
    assert!(e.to_string().contains("axle load"), "{e}");
    let e = linearise_contact_chain(&wr, 1.3e5, f64::NAN, &ChainSteps::default()).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    let e =
        linearise_contact_chain(&wr, 1.3e5, 100.0, &ChainSteps::default().scaled(1e3)).unwrap_err();
    assert!(e.to_string().contains("step lateral_m"), "{e}");
    let opts = StabilityOptions {
        saturated_creep: true,
        ..chain_options()
    };
    let e = running_model(&v, &sc, &opts).unwrap_err();
    assert!(e.to_string().contains("saturated_creep"), "{e}");
    // An axle load the rails cannot carry in tread contact is no equilibrium.
    let e = linearise_contact_chain(&wr, 1e9, 100.0, &ChainSteps::default()).unwrap_err();
    assert!(e.to_string().contains("sinks"), "{e}");
}
