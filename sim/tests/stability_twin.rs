//! Twin consistency: the nonlinear simulator, started from a 0.5 mm
//! lateral offset of every wheelset on perfect track with the same contact
//! assumptions as the linearisation (linear Kalker creep, spin moment
//! neglected, G = 82 GPa, ν = 0.28, S1002/60E1 1:40), decays at 0.9 × the
//! linear critical speed and grows at 1.1 × it.
//!
//! The geometry is linearised about the centred position (least squares over
//! |y| ≤ 0.05 mm, i.e. the tangent at y = 0). The S1002/60E1 rolling-radius
//! difference is strongly nonlinear near the centre for the 1360 mm
//! back-to-back of `bogie` (conicity 0.111 up to 0.2 mm, a contact jump near
//! 0.25 mm, 0.59 at 0.5 mm amplitude, 0.18 at 3 mm), so a 0.5 mm start is
//! not small: at 0.9 V_cr the motion lingers near 0.57 mm for about 2.5 s
//! before it dies, at 1.1 V_cr it grows into flange contact and wheel lift-off
//! (the simulator's stop report counts as growth).
//!
//! `crh380a` as given (S1002/60E1 at its 1353 mm back-to-back: conicity
//! ≈ 0.0145 up to 3 mm) has no linear critical speed below 1000 km/h at all;
//! without its yaw dampers it has one: 106.7 m/s (384 km/h), a car-body-yaw
//! mode at 1.78 Hz whose car body and bogies yaw in antiphase. Started from
//! +0.5 mm at *every* wheelset (a front/rear-symmetric start) the simulator
//! seems to decay at 1.1 V_cr (envelope ratio 0.565) because that start
//! hardly excites the yaw mode: the leading wheelset then shows the
//! lateral (`cb_y`) mode at 1.88 Hz, still damped there (Re s = −0.257 1/s;
//! it crosses zero at ≈ 1.21 V_cr, where the old check saw "zero growth").
//! The linear model's own free response from the same start gives the same
//! envelopes (0.272 vs the simulator's 0.262 at 0.9 V_cr, 0.588 vs 0.565 at
//! 1.1 V_cr): the two models agree, the start was the problem. So the crh380a
//! check starts with the front bogie's wheelsets at +0.5 mm and the rear
//! bogie's at −0.5 mm, which excites the yaw mode (ratios 0.397 / 1.313,
//! linear free response 0.405 / 1.335), and also asserts the agreement with
//! the linear free response to 10 %. The wheel/rail terms themselves are
//! checked against the simulator's contact chain in stability_contact_terms.rs
//! (spin-creep and gravitational lateral stiffness to 2 % and 1.2 %; the load
//! dependence of f23 φ₀ is negligible: ΔN/N ≈ 1e-4 per 0.05 mm).
//!
//! The same vehicle at back-to-back 1360 mm (conicity 0.111 at the centre, as
//! `bogie`) has a rigid-contact linear critical speed of 293.3 m/s, but the
//! simulator grows at 0.9 × that: at the centre its elastic contact loads two
//! patches per wheel (stability_contact_terms.rs), which a one-point
//! rigid-contact linearisation cannot represent. With the wheel/rail terms
//! linearised from the simulator's own contact chain
//! (`WheelRailLinearisation::ContactChain`, sim::stability::contact_chain:
//! yaw moment per shift 1.43 ×, f11 1.08 ×, f22 1.15 × the rigid point's, and
//! roll moments mapped on the lateral force by the elastic contact's
//! κ = 8.3e-3 /m instead of the rigid constraint's σ) the linear critical
//! speed is 228.4 m/s (822 km/h, bogie-lateral mode at 10.4 Hz) and the
//! issue's check holds with the thresholds and start unchanged: ratio 0.075
//! at 0.9 V_cr, flange climb at 0.77 s at 1.1 V_cr. From a 0.02 mm start
//! (inside the range where the simulator's forces are nearly linear) it holds
//! too: 0.045 and 19.45 (the linear free response: 0.037 and 19.38). The
//! simulator's own small-amplitude onset lies between 225 and 230 m/s
//! (envelope ratio 0.84–1.01 at 225 m/s for time steps 0.5, 0.25 and
//! 0.125 ms, 2.5–2.7 at 230 m/s), bracketing the linear 228.4 m/s.
//! `bogie` (1360 mm, two patches too) with the contact-chain terms: linear
//! 85.73 m/s (rigid contact 91.84 m/s); from the issue's 0.5 mm start ratio
//! 0.004 at 0.9 V_cr (linear free response 0.004), lift-off at 1.1 V_cr.
//! `crh380a` without yaw dampers (one patch) with the contact-chain terms:
//! 107.34 m/s (rigid 106.73), envelope ratios 0.409 / 1.359 against the
//! linear free response's 0.408 / 1.340.
use nalgebra::{DVector, Vector3};
use sim::multibody::BodyState;
use sim::run::Simulation;
use sim::scenario::Scenario;
use sim::stability::{
    GeometryLinearisation, RunningModel, StabilityOptions, WheelRailLinearisation, critical_speed,
    running_model,
};
use sim::wheel_rail::RigidTrack;
use vehicle_models::Vehicle;
use vehicle_models::schema::Element;

const OFFSET_M: f64 = 0.5e-3;

fn scenario(vehicle: &str, offset_m: f64) -> Scenario {
    let mut sc = Scenario::default_scenario();
    sc.vehicle = vehicle.into();
    sc.track.kind = "perfect".into();
    sc.contact.creep_law = sim::scenario::CreepLaw::Linear;
    sc.initial.lateral_offset_m = offset_m;
    sc
}

/// Names of the wheelsets behind the middle of the wheelbase (the leading
/// wheelset is in front), from the simulator's bodies.
fn rear_wheelsets(sim: &Simulation) -> Vec<String> {
    let xs: Vec<f64> = sim
        .model
        .wheelsets
        .iter()
        .map(|&w| sim.model.bodies[w].reference.x)
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    let mid = 0.5 * (lo + hi);
    sim.model
        .wheelsets
        .iter()
        .zip(&xs)
        .filter(|&(_, &x)| (x - mid) * (xs[0] - mid) < 0.0)
        .map(|(&w, _)| sim.model.bodies[w].name.clone())
        .collect()
}

/// A simulator run's envelopes of the leading wheelset's |y|: early = max over
/// [0.3 s, 0.3 s + window], late = max over the last `window` of `duration_s`.
struct SimRun {
    early: f64,
    late: f64,
    /// How the run ended.
    how: String,
    /// Wheelsets started at −offset (the others at +offset).
    negative: Vec<String>,
    /// All wheelsets, the leading (recorded) one first.
    wheelsets: Vec<String>,
}

/// Runs the simulator from the start `start` and records the envelopes.
fn envelopes(
    vehicle: &Vehicle,
    speed: f64,
    duration_s: f64,
    window: f64,
    start: Start,
    offset_m: f64,
) -> SimRun {
    let mut sc = scenario(&vehicle.name, offset_m);
    sc.speed_mps = speed;
    sc.duration_s = duration_s;
    let mut sim = Simulation::new(&sc, vehicle, Box::new(RigidTrack::perfect())).unwrap();
    let mut negative = Vec::new();
    if start == Start::Antisymmetric {
        // The rear wheelsets from +offset to −offset on their rigid contact: the
        // rigid-contact height is even in y and the roll odd, so a shift of
        // −2·offset and a roll of −2·roll(offset) put them there exactly.
        let roll = sim
            .contact
            .geometry
            .rigid_contact(offset_m, 1e-9)
            .unwrap()
            .pose
            .roll;
        negative = rear_wheelsets(&sim);
        assert_eq!(
            2 * negative.len(),
            sim.model.wheelsets.len(),
            "{negative:?}"
        );
        for name in &negative {
            sim.displace_body(
                name,
                Vector3::new(0.0, -2.0 * offset_m, 0.0),
                Vector3::new(-2.0 * roll, 0.0, 0.0),
            )
            .unwrap();
        }
    }
    let wheelsets: Vec<String> = sim
        .model
        .wheelsets
        .iter()
        .map(|&w| sim.model.bodies[w].name.clone())
        .collect();
    let lead = sim.model.wheelsets[0];
    let y_ref = sim.model.bodies[lead].reference.y;
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for _ in 0..sc.step_count() {
        if let Err(stop) = sim.step() {
            return SimRun {
                early,
                late,
                how: format!("stopped: {stop}"),
                negative,
                wheelsets,
            };
        }
        let t = sim.time();
        let s: BodyState = sim.body_states()[lead];
        let y = (s.position.y - y_ref).abs();
        if (0.3..0.3 + window).contains(&t) {
            early = early.max(y);
        }
        if t >= duration_s - window {
            late = late.max(y);
        }
    }
    SimRun {
        early,
        late,
        how: "ran to the end".into(),
        negative,
        wheelsets,
    }
}

/// The same envelopes from the linear model's own free response ẋ = A(V) x
/// (classical RK4, step 1e-4 s; the fastest eigenvalues of these models are
/// below 1e3 1/s, well inside RK4's stability limit |s|·dt < 2.78), started
/// from the same wheelset offsets (roll on the rigid contact, through the
/// reduced coordinates; everything else at rest).
fn linear_envelopes(
    model: &RunningModel,
    speed: f64,
    duration_s: f64,
    window: f64,
    offset_m: f64,
    run: &SimRun,
) -> (f64, f64) {
    let a = model.state_matrix(speed).unwrap();
    let mut x: DVector<f64> = DVector::zeros(a.nrows());
    let dof = |body: &str| {
        let name = format!("{body}_y");
        model.dof_names.iter().position(|n| *n == name).unwrap()
    };
    for w in &run.wheelsets {
        x[dof(w)] = if run.negative.contains(w) {
            -offset_m
        } else {
            offset_m
        };
    }
    let lead = dof(&run.wheelsets[0]);
    let dt = 1e-4;
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..(duration_s / dt).round() as usize {
        let t = k as f64 * dt;
        let y = x[lead].abs();
        if (0.3..0.3 + window).contains(&t) {
            early = early.max(y);
        }
        if t >= duration_s - window {
            late = late.max(y);
        }
        let k1 = &a * &x;
        let k2 = &a * (&x + &k1 * (0.5 * dt));
        let k3 = &a * (&x + &k2 * (0.5 * dt));
        let k4 = &a * (&x + &k3 * dt);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    (early, late)
}

/// How the wheelsets are offset at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Start {
    /// Every wheelset +0.5 mm.
    Symmetric,
    /// Wheelsets of the front half +0.5 mm, of the rear half −0.5 mm.
    Antisymmetric,
}

/// Flange contact, lift-off and flange climb end a growing motion.
fn stopped_by_growth(how: &str) -> bool {
    how.contains("lift-off") || how.contains("flange climb")
}

/// One twin-consistency case.
struct Case {
    /// Simulated time, s.
    duration_s: f64,
    /// Envelope window, s.
    window: f64,
    start: Start,
    geometry: GeometryLinearisation,
    /// Rigid-contact or contact-chain wheel/rail terms.
    wheel_rail: WheelRailLinearisation,
    /// Start offset of the wheelsets, m.
    offset_m: f64,
    /// Relative tolerance on simulator envelope ratio / linear free-response
    /// ratio, or `None` not to compare them.
    compare_linear: Option<f64>,
    /// Assert the issue's decay at 0.9 V_cr and growth at 1.1 V_cr.
    check_thresholds: bool,
}

impl Case {
    /// The issue's check: 0.5 mm start, geometry linearised at the centre.
    fn issue(duration_s: f64, start: Start) -> Case {
        Case {
            duration_s,
            window: 0.5,
            start,
            geometry: GeometryLinearisation::Range {
                half_width_m: 0.05e-3,
            },
            wheel_rail: WheelRailLinearisation::RigidContact,
            offset_m: OFFSET_M,
            compare_linear: None,
            check_thresholds: true,
        }
    }
}

fn check(vehicle: &Vehicle, case: Case) {
    let Case {
        duration_s,
        window,
        start,
        geometry,
        wheel_rail,
        offset_m,
        compare_linear,
        check_thresholds,
    } = case;
    let sc = scenario(&vehicle.name, offset_m);
    let opts = StabilityOptions {
        geometry,
        wheel_rail,
        ..Default::default()
    };
    let (model, lin) = running_model(vehicle, &sc, &opts).unwrap();
    let c = critical_speed(&model, 10.0, 300.0, 5.0).unwrap();
    eprintln!(
        "{}: conicity {:.4} at the centre (start offset {} mm); linear V_cr = {:.2} m/s ({:.1} km/h), {:.3} Hz, dominant {:?}",
        vehicle.name,
        lin[0].conicity,
        offset_m * 1e3,
        c.speed_mps,
        c.speed_mps * 3.6,
        c.mode.frequency_hz,
        c.mode.dominant
    );
    for (factor, grows) in [(0.9, false), (1.1, true)] {
        let v = factor * c.speed_mps;
        let re = model.max_real_part(v).unwrap();
        let run = envelopes(vehicle, v, duration_s, window, start, offset_m);
        let ratio = run.late / run.early;
        let (le, ll) = linear_envelopes(&model, v, duration_s, window, offset_m, &run);
        let lin_ratio = ll / le;
        eprintln!(
            "  {factor} V_cr = {v:.2} m/s ({start:?} start): linear max Re s = {re:+.3} 1/s; simulator envelope {:.4} mm over [0.3, {:.1}] s -> {:.4} mm over the last {window} s of {duration_s} s (ratio {ratio:.3}; {}); linear free response {:.4} -> {:.4} mm (ratio {lin_ratio:.3})",
            run.early * 1e3,
            0.3 + window,
            run.late * 1e3,
            run.how,
            le * 1e3,
            ll * 1e3
        );
        if let Some(tol) = compare_linear {
            assert!(run.how == "ran to the end", "{}", run.how);
            let rel = (ratio / lin_ratio - 1.0).abs();
            assert!(
                rel < tol,
                "simulator ratio {ratio:.4} vs linear free response {lin_ratio:.4} ({rel:.3} >= {tol})"
            );
        }
        if !check_thresholds {
            continue;
        }
        if grows {
            assert!(
                stopped_by_growth(&run.how) || (run.how == "ran to the end" && ratio > 1.2),
                "growth expected at 1.1 V_cr, ratio {ratio} ({})",
                run.how
            );
        } else {
            assert!(run.how == "ran to the end", "{}", run.how);
            assert!(ratio < 0.8, "decay expected at 0.9 V_cr, ratio {ratio}");
        }
    }
}

#[test]
fn bogie_decays_below_and_grows_above_the_linear_critical_speed() {
    let v = vehicle_models::builtin::load("bogie").unwrap();
    check(&v, Case::issue(4.0, Start::Symmetric));
}

fn crh380a_without_yaw_dampers() -> Vehicle {
    let mut v = vehicle_models::builtin::load("crh380a").unwrap();
    v.elements.retain(|e| match e {
        Element::Damper { name, .. } => !name.starts_with("yaw_damper"),
        _ => true,
    });
    v
}

#[test]
fn crh380a_without_yaw_dampers_decays_below_and_grows_above_the_linear_critical_speed() {
    check(
        &crh380a_without_yaw_dampers(),
        Case {
            compare_linear: Some(0.1),
            ..Case::issue(3.0, Start::Antisymmetric)
        },
    );
}

#[test]
fn crh380a_without_yaw_dampers_symmetric_start_follows_the_linear_free_response() {
    check(
        &crh380a_without_yaw_dampers(),
        Case {
            compare_linear: Some(0.1),
            check_thresholds: false,
            ..Case::issue(3.0, Start::Symmetric)
        },
    );
}

/// The issue's check at back-to-back 1360 mm with the wheel/rail terms
/// linearised from the simulator's own contact chain (two patches per wheel).
#[test]
fn crh380a_at_back_to_back_1360_decays_below_and_grows_above_the_linear_critical_speed() {
    check(
        &crh380a_1360(),
        Case {
            wheel_rail: WheelRailLinearisation::contact_chain(),
            ..Case::issue(3.0, Start::Antisymmetric)
        },
    );
}

/// The same from a 0.02 mm start, inside the range where the simulator's
/// contact forces are nearly linear (two patches per wheel up to 0.3 mm at
/// least; the yaw moment per shift changes by 0.3 % up to 0.2 mm).
#[test]
fn crh380a_at_back_to_back_1360_from_a_small_start_decays_below_and_grows_above() {
    check(
        &crh380a_1360(),
        Case {
            wheel_rail: WheelRailLinearisation::contact_chain(),
            offset_m: 0.02e-3,
            ..Case::issue(3.0, Start::Antisymmetric)
        },
    );
}

/// `bogie` (also 1360 mm, two patches per wheel at the centre) with the
/// contact-chain terms.
#[test]
fn bogie_with_contact_chain_terms_decays_below_and_grows_above() {
    let v = vehicle_models::builtin::load("bogie").unwrap();
    check(
        &v,
        Case {
            wheel_rail: WheelRailLinearisation::contact_chain(),
            ..Case::issue(4.0, Start::Symmetric)
        },
    );
}

fn crh380a_1360() -> Vehicle {
    let mut v = vehicle_models::builtin::load("crh380a").unwrap();
    v.wheelset_geometry.back_to_back = 1.360;
    v
}
/// crh380a as given but without yaw dampers (one patch per wheel) with the
/// contact-chain terms: the same check, and the simulator's envelope ratios
/// against the linear free response to 5 %.
#[test]
fn crh380a_without_yaw_dampers_with_contact_chain_terms_decays_below_and_grows_above() {
    check(
        &crh380a_without_yaw_dampers(),
        Case {
            wheel_rail: WheelRailLinearisation::contact_chain(),
            compare_linear: Some(0.05),
            ..Case::issue(3.0, Start::Antisymmetric)
        },
    );
}
