//! The per-body stepping of [`RigidBodyWorld`] (rapier's own integration
//! routines without the pipeline around them, see
//! `sim::multibody::rapier_adapter`) against rapier's full
//! `PhysicsPipeline::step` ([`RigidBodyWorld::with_pipeline`]) on free bodies
//! under gravity and state-dependent loads:
//! * after one step the velocities are bit-for-bit those of the pipeline (same
//!   formulas in the same order), and after 2000 steps every attitude is still
//!   a unit quaternion to 2 ulp;
//! * the attitude differs only by the pipeline's first-order quaternion step,
//!   which rotates by 2·atan(½θ) instead of θ = |ω|dt: for a wheelset spinning
//!   at 163 rad/s the one-step difference must be θ − 2·atan(½θ) (closed form,
//!   ≈ θ³/12 = 3.6e-7 rad) within 1 %, for the slow bodies within 1e-15 rad;
//! * over 0.2 s with spring-damper loads fed back, slowly rotating bodies (car
//!   body with a locked longitudinal DOF, bogie frame with rapier's gyroscopic
//!   term) stay equal to round-off (≤ 1e-10 relative); the free spinning
//!   wheelset's (nutating, under gravity) axle direction differs by the
//!   lag on its precession cone that the pipeline's shortened rotation
//!   accumulates (first-order closed form sin β · n·(θ − 2·atan(½θ)), within a
//!   factor 1.5), its angular velocity by what that lag accounts for.

use nalgebra::{UnitQuaternion, Vector3};
use sim::multibody::{BodyInit, BodyState, RigidBodyWorld};

use vehicle_models::frames::STANDARD_GRAVITY as G;

/// Time step, s (the simulator's default).
const DT: f64 = 1e-4;
/// Spin of a 0.43 m wheel at 70 m/s, rad/s.
const SPIN: f64 = 70.0 / 0.43;

fn bodies() -> Vec<BodyInit> {
    let mut car = BodyState::at_rest(Vector3::new(0.0, 0.0, 1.8));
    car.velocity = Vector3::new(0.0, 0.02, -0.01);
    car.angular_velocity = Vector3::new(0.05, 0.1, -0.03);
    let mut bogie = BodyState::at_rest(Vector3::new(8.75, 0.0, 0.6));
    bogie.rotation = UnitQuaternion::from_scaled_axis(Vector3::new(0.01, -0.02, 0.005));
    bogie.angular_velocity = Vector3::new(0.3, -0.2, 0.1);
    let mut ws = BodyState::at_rest(Vector3::new(10.0, 0.001, 0.43));
    ws.rotation = UnitQuaternion::from_scaled_axis(Vector3::new(0.002, 0.0, -0.001));
    ws.angular_velocity = Vector3::new(0.5, SPIN, 0.3);
    vec![
        BodyInit {
            mass: 40_000.0,
            inertia: [1.2e5, 1.7e6, 1.7e6],
            state: car,
            lock_x: true,
        },
        BodyInit {
            mass: 3_200.0,
            inertia: [3.2e3, 1.8e3, 4.6e3],
            state: bogie,
            lock_x: false,
        },
        BodyInit {
            mass: 1_850.0,
            inertia: [967.0, 123.0, 967.0],
            state: ws,
            lock_x: false,
        },
    ]
}

/// A spring-damper to the initial pose plus a constant part: loads that depend
/// on the state, so any difference between the two steppings feeds back.
fn load(init: &BodyInit, s: &BodyState) -> (Vector3<f64>, Vector3<f64>) {
    let k = 50.0 * init.mass;
    let f = Vector3::new(10.0, -20.0, init.mass * G * 0.999)
        - k * (s.position - init.state.position)
        - 0.1 * k * s.velocity;
    let rot = (s.rotation * init.state.rotation.inverse()).scaled_axis();
    let kt = 20.0 * init.inertia[0];
    let t = Vector3::new(5.0, 0.0, -3.0) - kt * Vector3::new(rot.x, 0.0, rot.z);
    (f, t)
}

/// Loads on the car body and bogie frame; the wheelset flies free (torque-free
/// symmetric top under gravity), so that its attitude difference is the
/// pipeline's shortened rotation alone, not fed back through loads.
fn step(w: &mut RigidBodyWorld, inits: &[BodyInit]) {
    for (i, b) in inits.iter().enumerate().take(2) {
        let (f, t) = load(b, &w.state(i));
        w.set_load(i, &f, &t);
    }
    w.step().expect("finite");
}

fn rel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

#[test]
fn direct_step_matches_the_pipeline() {
    let inits = bodies();
    let mut direct = RigidBodyWorld::new(&inits, G, DT);
    let mut pipeline = RigidBodyWorld::with_pipeline(&inits, G, DT);
    step(&mut direct, &inits);
    step(&mut pipeline, &inits);
    for i in 0..inits.len() {
        let (a, b) = (direct.state(i), pipeline.state(i));
        assert_eq!(a.velocity, b.velocity, "body {i} velocity after one step");
        assert_eq!(
            a.angular_velocity, b.angular_velocity,
            "body {i} angular velocity after one step"
        );
        assert_eq!(a.position, b.position, "body {i} position after one step");
        let angle = (a.rotation * b.rotation.inverse()).angle();
        let theta = a.angular_velocity.norm() * DT;
        let expected = theta - 2.0 * (0.5 * theta).atan();
        println!(
            "body {i}: one-step attitude difference {angle:.4e} rad, closed form {expected:.4e}"
        );
        assert!(
            (angle - expected).abs() <= 0.01 * expected + 1e-15,
            "body {i}: attitude difference {angle:e} vs {expected:e}"
        );
    }
    let n = 2000;
    for _ in 1..n {
        step(&mut direct, &inits);
        step(&mut pipeline, &inits);
    }
    // Attitudes stay unit quaternions (renormalised each step, as in the
    // pipeline): a product of unit quaternions drifts by round-off, and a
    // rotation matrix of |q| > 1 makes an angle's acos NaN.
    for i in 0..inits.len() {
        let norm = direct.state(i).rotation.quaternion().norm();
        assert!(
            (norm - 1.0).abs() <= 2.0 * f64::EPSILON,
            "body {i}: |q| = 1 + {:e}",
            norm - 1.0
        );
    }
    for i in 0..2 {
        let (a, b) = (direct.state(i), pipeline.state(i));
        let d = [
            rel(&a.position, &b.position),
            rel(&a.velocity, &b.velocity),
            rel(&a.angular_velocity, &b.angular_velocity),
            (a.rotation * b.rotation.inverse()).angle(),
        ];
        println!("body {i} after 0.2 s: relative differences {d:?}");
        assert!(d.iter().all(|v| *v <= 1e-10), "body {i}: {d:?}");
    }
    // The free wheelset: its axle runs on a cone about the fixed angular
    // momentum L (half-angle β, sin β = |L⊥|/|L|) with the phase of the body's
    // rotation about its axle. The pipeline turns every step by
    // δ = θ − 2·atan(½θ) less about ω (≈ about the axle), so after n steps its
    // axle lags on that cone by the phase n·δ: |Δa| ≈ sin β · n·δ, and
    // ω = ω_a·a + ω⊥ differs by ≈ ω_a·|Δa| + |ω⊥|·n·δ.
    let s0 = inits[2].state;
    let (i1, iy) = (inits[2].inertia[0], inits[2].inertia[1]);
    let a0 = s0.rotation * Vector3::y();
    let w_a = s0.angular_velocity.dot(&a0);
    let w_perp = (s0.angular_velocity - a0 * w_a).norm();
    let sin_beta = i1 * w_perp / (i1 * w_perp).hypot(iy * w_a);
    let theta = s0.angular_velocity.norm() * DT;
    let lag = n as f64 * (theta - 2.0 * (0.5 * theta).atan());
    let (a, b) = (direct.state(2), pipeline.state(2));
    let axle = |s: &BodyState| s.rotation * Vector3::y();
    let d_axle = (axle(&a) - axle(&b)).norm();
    let axle_expected = sin_beta * lag;
    let d_w = (a.angular_velocity - b.angular_velocity).norm();
    let w_expected = w_a * axle_expected + w_perp * lag;
    println!(
        "wheelset after 0.2 s: axle direction {d_axle:.3e} (closed form {axle_expected:.3e}), angular velocity {d_w:.3e} rad/s (closed form {w_expected:.3e}), position {:.2e} m",
        (a.position - b.position).norm()
    );
    // First-order estimates (the lag also tilts the cone slightly): within a
    // factor 1.5 either way; a wrong force, inertia or gyroscopic term would
    // show up as differences orders of magnitude larger.
    let ratio = [d_axle / axle_expected, d_w / w_expected];
    assert!(
        ratio.iter().all(|r| (1.0 / 1.5..=1.5).contains(r)),
        "ratios to the closed-form lag {ratio:?}"
    );
    assert!((a.position - b.position).norm() < 1e-9);
}
