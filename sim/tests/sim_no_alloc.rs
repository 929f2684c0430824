//! A time step of the default scenario allocates nothing: the heap
//! allocations made by the stepping thread over 200 steps of
//! [`Simulation::step_record`] (after 20 warm-up steps, which size the work
//! buffers) are zero, with the optional displacement/velocity channels off and
//! on. The buffers live in the `Simulation` (kinematics at the start and end
//! of the step, loads, series-damper states, the step record) and rapier is
//! stepped body by body without its pipeline's work vectors.

use sim::run::Simulation;
use sim::scenario::Scenario;
use sim::sensors::SensorChannels;

#[path = "../../test-support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{ACTIVE, COUNT};

fn allocations_over_steps(channels: SensorChannels, steps: usize) -> usize {
    let mut sc = Scenario::default_scenario();
    sc.duration_s = 0.1;
    let mut sim = Simulation::from_scenario(&sc).expect("default scenario");
    sim.set_sensor_channels(channels);
    for _ in 0..20 {
        sim.step_record().expect("runs");
    }
    COUNT.with(|c| c.set(0));
    ACTIVE.with(|a| a.set(true));
    let mut q = 0.0;
    for _ in 0..steps {
        let r = sim.step_record().expect("runs");
        q += r.wheelsets[0].wheels[0].q;
    }
    ACTIVE.with(|a| a.set(false));
    assert!(q > 0.0);
    COUNT.with(|c| c.get())
}

#[test]
fn a_time_step_allocates_nothing() {
    let off = allocations_over_steps(SensorChannels::default(), 200);
    let on = allocations_over_steps(
        SensorChannels {
            displacement: true,
            velocity: true,
        },
        200,
    );
    println!("allocations over 200 steps: {off} (channels off), {on} (on)");
    assert_eq!(off, 0, "channels off");
    assert_eq!(on, 0, "channels on");
}

/// The same on the co-moving track with roughness, a weld and a wheel polygon.
#[test]
fn a_time_step_on_the_co_moving_track_with_short_waves_allocates_nothing() {
    use sim::track::TrackModelKind;
    use sim::track::roughness::{RoughnessSpec, WeldsSpec, WheelDefectKind, WheelDefectSpec};
    let mut sc = Scenario::default_scenario();
    sc.duration_s = 0.05;
    sc.time_step_s = TrackModelKind::CoMoving.default_time_step_s();
    sc.track.model = TrackModelKind::CoMoving;
    sc.track.parameters = Some("slab-crts2".into());
    sc.track.fade_in_m = 0.0;
    sc.track.roughness = Some(RoughnessSpec {
        class: "iso3095".into(),
        lambda_min_m: 0.01,
        lambda_max_m: 2.0,
        seed: 3,
    });
    sc.track.welds = Some(WeldsSpec {
        spacing_m: Some(1.0),
        first_m: None,
        positions_m: None,
        depth_m: Some(0.1e-3),
        length_m: Some(0.2),
        shape: None,
    });
    sc.wheel_defect = vec![WheelDefectSpec {
        wheel: "w1L".into(),
        kind: WheelDefectKind::Polygon,
        order: Some(20),
        amplitude_m: Some(10e-6),
        phase_rad: None,
        length_m: None,
        depth_m: None,
    }];
    let mut sim = Simulation::from_scenario(&sc).expect("co-moving scenario");
    for _ in 0..20 {
        sim.step_record().expect("runs");
    }
    COUNT.with(|c| c.set(0));
    ACTIVE.with(|a| a.set(true));
    let mut z = 0.0;
    for _ in 0..200 {
        let r = sim.step_record().expect("runs");
        z += r.track[0].rail_z;
    }
    ACTIVE.with(|a| a.set(false));
    assert!(z < 0.0);
    let n = COUNT.with(|c| c.get());
    println!("allocations over 200 co-moving steps: {n}");
    assert_eq!(n, 0);
}
