//! The one place where the state is advanced in time: [`Simulation::step`].
//!
//! Each step (fixed dt, rapier's semi-implicit Euler, body by body; see
//! [`crate::multibody::rapier_adapter`]):
//! frames of all bodies → suspension loads (and the backward-Euler update of the
//! series-damper states) → wheel/rail loads at every wheelset → rapier step with
//! gravity → checks. Loads are evaluated once per step from the state at its start.
//! On a designed line (`[line]`) the bodies move in a track-following frame: each
//! gets its d'Alembert loads and each wheelset's contact is evaluated in the track
//! frame under it ([`crate::track::line_following`]); without a line none of that
//! code runs.
//! The kinematics at the end of a step are those at the start of the next, so
//! they are computed once; every per-step buffer (kinematics at both ends of
//! the step, loads, series-damper states, the step record) lives in the
//! [`Simulation`], and [`Simulation::step_record`] allocates nothing
//! (`tests/sim_no_alloc.rs`); [`Simulation::step`] returns a copy.
//!
//! # Initial state
//! Bodies at their reference (design) position, the whole vehicle lowered so that
//! each wheel starts at the Hertz approach of its static load on the centred rigid
//! contact (S1002/60E1 geometry), wheelsets spinning at V/r with r the rolling
//! radius of that contact, all other velocities zero, every wheelset shifted
//! laterally by the scenario's initial offset (on its rigid contact there: height
//! and roll from [`WheelsetGeometry::rigid_contact`](crate::contact::geometry::WheelsetGeometry::rigid_contact)).
//!
//! # Stop criteria (railtwin choices; the scenario's `[limits]`)
//! * divergence: a non-finite state (rapier quarantines such bodies, so it is checked
//!   every step), a body more than 0.5 m from its design position, or a non-spin
//!   angular velocity above 20 rad/s;
//! * flange climb: a wheelset's lateral displacement relative to the mean rail
//!   position beyond `flange_climb_lateral_m` (15 mm: the rigid-contact tables of
//!   S1002 on 60E1 1:40, gauge 1435 mm, reach flange contact (> 30°) at 9.7 mm for
//!   the CRH380A's 1353 mm back-to-back and at 6.3 mm for 1360 mm, so the wheel is
//!   then well up its flange);
//! * wheel lift-off: a wheel without any loaded contact for longer than
//!   `lift_off_duration_s` (50 ms);
//! * for a scenario's run ([`run_scenario`]): forces outside the physical
//!   envelope of [`crate::plausibility`] (negative Q, sustained Y/Q or ΔQ/Q₀
//!   beyond the derailment limits).

use nalgebra::Vector3;
use vehicle_models::Vehicle;
use vehicle_models::frames::STANDARD_GRAVITY;
use vehicle_models::schema::BodyKind;
use vehicle_models::statics::static_wheel_loads;

use crate::contact::geometry::Candidates;
use crate::contact::hertz::hertz_contact;
use crate::multibody::{BodyState, FrameKinematics, Loads, Multibody, RigidBodyWorld};
use crate::scenario::Scenario;
use crate::sensors::{SensorChannels, SensorKinematics, SensorMotion, SensorSet, SpecificForce};
use crate::sim_error::{SimError, SimResult};
use crate::track::TrackModelKind;
use crate::track::co_moving::{CoMovingTrack, RailTruth};
use crate::track::line_following::LineFollowing;
use crate::track::parameters::TrackParameters;
use crate::track::roughness::{ShortWave, ShortWaveSetup};
use crate::wheel_rail::{RigidTrack, TrackModel, WheelRail, WheelsetContact};

/// Track beyond the front wheelset's last position that a run's track covers, m.
pub const TRACK_END_MARGIN_M: f64 = 10.0;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// Non-finite or runaway state of a body.
    Divergence {
        /// Time, s.
        t: f64,
        /// Body name.
        body: String,
        /// What happened.
        what: String,
    },
    /// Flange climb of a wheelset.
    FlangeClimb {
        /// Time, s.
        t: f64,
        /// Wheel stem (`w1L`).
        wheel: String,
        /// Lateral displacement relative to the rails, m.
        lateral_m: f64,
    },
    /// The truth left the physical envelope ([`crate::plausibility`]).
    Implausible {
        /// Time, s.
        t: f64,
        /// Wheel stem.
        wheel: String,
        /// Which bound, and the values.
        what: String,
    },
    /// A wheel lost contact for too long.
    LiftOff {
        /// Time, s.
        t: f64,
        /// Wheel stem.
        wheel: String,
        /// Time without contact, s.
        duration_s: f64,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Divergence { t, body, what } => {
                write!(f, "divergence at t = {t:.4} s: body {body}: {what}")
            }
            StopReason::FlangeClimb {
                t,
                wheel,
                lateral_m,
            } => write!(
                f,
                "flange climb at t = {t:.4} s: wheel {wheel}, wheelset {:.1} mm off the rail centre line",
                lateral_m * 1e3
            ),
            StopReason::Implausible { t, wheel, what } => {
                write!(
                    f,
                    "implausible forces at t = {t:.4} s: wheel {wheel}: {what}"
                )
            }
            StopReason::LiftOff {
                t,
                wheel,
                duration_s,
            } => write!(
                f,
                "wheel lift-off at t = {t:.4} s: wheel {wheel} without contact for {:.1} ms",
                duration_s * 1e3
            ),
        }
    }
}

/// The record of one time step (at the start of the step, time `t`).
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Time, s.
    pub t: f64,
    /// Contact results per wheelset, front to rear.
    pub wheelsets: Vec<WheelsetContact>,
    /// Sensor readings (specific force, 3 axes) in [`SensorSet`] order.
    pub sensors: Vec<SpecificForce>,
    /// Displacements and velocities of the sensor points at `t`, in
    /// [`SensorSet`] order; empty unless [`Simulation::set_sensor_channels`]
    /// turned an optional channel on.
    pub motions: Vec<SensorMotion>,
    /// State of the flexible track under each wheel (wheelset-major, L then R)
    /// at `t`; empty on a rigid track.
    pub track: Vec<RailTruth>,
    /// On a designed line, [`crate::output::line_columns`] order: s, κ, h, cant
    /// deficiency, unbalanced lateral acceleration, then the angle of attack of
    /// each wheelset; empty on straight track.
    pub line: Vec<f64>,
}

/// A running simulation.
pub struct Simulation {
    /// The model.
    pub model: Multibody,
    /// Contact.
    pub contact: WheelRail,
    track: Box<dyn TrackModel>,
    world: RigidBodyWorld,
    internal: Vec<f64>,
    sensors: SensorSet,
    channels: SensorChannels,
    /// Design positions of the sensor points (track frame), m.
    sensor_design: Vec<Vector3<f64>>,
    /// Forward speed V, m/s.
    pub speed: f64,
    /// Time step, s.
    pub dt: f64,
    step_index: u64,
    /// Track position of the moving frame's origin at t = 0, m.
    pub x_start: f64,
    /// Static wheel loads Q0 of `vehicle-models` (wheelset-major, L then R), N.
    pub static_loads: Vec<f64>,
    /// Linearised Hertz stiffness of the centred contact at the mean static load,
    /// k_H = 3N₀/(2δ₀) (N = C_H δ^{3/2}), N/m.
    pub static_contact_stiffness: f64,
    no_contact_time: Vec<f64>,
    /// What the run should say about its input (a measured track held at its
    /// end values beyond its last sample, allowed by `track.allow_short`).
    pub warnings: Vec<String>,
    flange_climb_m: f64,
    lift_off_s: f64,
    phase_seconds: [f64; 3],
    /// Kinematics at the start of the next step: those at the end of the last
    /// one (nothing moves the bodies between steps except
    /// [`Simulation::displace_body`], which marks them stale).
    start: Kinematics,
    /// The same at the end of the step being taken (swapped with `start`).
    end: Kinematics,
    /// `start` holds the current state.
    start_valid: bool,
    /// Work buffers of a step, allocated once.
    loads: Loads,
    new_internal: Vec<f64>,
    /// The record of the last step ([`Simulation::step_record`]).
    record: StepRecord,
    /// Contact candidates of the two wheels of a wheelset (work buffer).
    candidates: [Candidates; 2],
    /// The co-moving flexible track under the wheels (None: rigid rails).
    flex: Option<CoMovingTrack>,
    /// Roughness, welds and wheel defects (None: none).
    short_wave: Option<ShortWave>,
    /// The designed line the vehicle follows (None: straight track).
    line: Option<LineFollowing>,
}

/// Body states, their frames and the sensor kinematics at one instant.
#[derive(Debug, Clone, Default)]
struct Kinematics {
    states: Vec<BodyState>,
    frames: Vec<FrameKinematics>,
    sensors: Vec<SensorKinematics>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t", &self.time())
            .field("speed", &self.speed)
            .finish()
    }
}

/// Wheel column stem `w<k><L|R>`.
pub fn wheel_stem(ws: usize, side: usize) -> String {
    format!("w{}{}", ws + 1, if side == 0 { "L" } else { "R" })
}

impl Simulation {
    /// Sets up the scenario with `vehicle` on `track`.
    pub fn new(
        scenario: &Scenario,
        vehicle: &Vehicle,
        track: Box<dyn TrackModel>,
    ) -> SimResult<Simulation> {
        let g = STANDARD_GRAVITY;
        let mut model = Multibody::new(vehicle, g)?;
        let contact = scenario.wheel_rail(scenario.wheelset_geometry(vehicle)?)?;
        let static_loads = static_wheel_loads(vehicle, g)?;
        // Centred rigid contact and the static Hertz approach.
        let rc = contact.geometry.rigid_contact(0.0, 1e-9)?;
        let c0 = rc.left[0];
        let (ca, cb) = c0.hertz_curvatures();
        let mean_q = static_loads.iter().sum::<f64>() / static_loads.len() as f64;
        let n0 = mean_q / c0.contact_angle.cos();
        let hz0 = hertz_contact(ca, cb, n0, &contact.material)?;
        let approach = hz0.approach;
        let mut dz = rc.pose.z - approach / c0.contact_angle.cos().powi(2);
        // A flexible track starts deflected under the mean static wheel load; the
        // vehicle is lowered by the same amount.
        let flex_parameters = match scenario.track.model {
            TrackModelKind::Rigid => None,
            TrackModelKind::CoMoving => {
                let name = scenario.track.parameters.as_deref().ok_or_else(|| {
                    SimError::invalid(
                        "scenario",
                        "track.parameters",
                        "a co-moving track needs one",
                    )
                })?;
                Some(TrackParameters::load(name)?.co_moving())
            }
            TrackModelKind::DiscreteBeam => {
                return Err(SimError::invalid(
                    "scenario",
                    "track.model",
                    "\"discrete-beam\" is not available yet: expected rigid or co-moving",
                ));
            }
        };
        if let Some(p) = &flex_parameters {
            dz += CoMovingTrack::static_deflection(p, mean_q).0;
        }
        let spin = scenario.speed_mps / c0.rolling_radius;
        let y0 = scenario.initial.lateral_offset_m;
        // A laterally displaced wheelset starts on its rigid contact at that shift
        // (height and roll such that both wheels touch).
        let rc_y = if y0 != 0.0 {
            contact.geometry.rigid_contact(y0, 1e-9)?
        } else {
            rc.clone()
        };
        let (dz_y, roll_y) = (rc_y.pose.z - rc.pose.z, rc_y.pose.roll);
        for b in &mut model.bodies {
            b.reference.z += dz;
        }
        let states: Vec<BodyState> = model
            .bodies
            .iter()
            .map(|b| {
                let mut s = BodyState::at_rest(b.reference);
                if b.kind == BodyKind::Wheelset {
                    s.position.y += y0;
                    s.position.z += dz_y;
                    s.rotation =
                        nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(roll_y, 0.0, 0.0));
                    s.angular_velocity = Vector3::new(0.0, spin, 0.0);
                }
                s
            })
            .collect();
        let x_rear = model
            .wheelsets
            .iter()
            .map(|&w| model.bodies[w].reference.x)
            .fold(f64::INFINITY, f64::min);
        let line = match &scenario.line {
            None => None,
            Some(l) => {
                let line = l.load("scenario")?;
                let need = l.start_m + Self::track_length(scenario, vehicle);
                if need > line.length_m() {
                    return Err(SimError::invalid(
                        "scenario",
                        "line.start_m",
                        format!(
                            "the run needs the line up to s = {need:.1} m, line {:?} ends at {:.1} m",
                            line.name,
                            line.length_m()
                        ),
                    ));
                }
                Some(LineFollowing {
                    line,
                    speed: scenario.speed_mps,
                    s_origin0: l.start_m - x_rear,
                    g,
                })
            }
        };
        let mut states = states;
        if let Some(lf) = &line {
            // Every body starts on the line, resting in F.
            let f0 = lf.frame(lf.s_origin(0.0));
            for s in &mut states {
                let (p, r) = lf.design_pose(&f0, &s.position);
                let q = nalgebra::UnitQuaternion::from_rotation_matrix(
                    &nalgebra::Rotation3::from_matrix_unchecked(r),
                );
                s.position = p;
                s.rotation = q * s.rotation;
                s.angular_velocity = q * s.angular_velocity;
            }
        }
        let world = RigidBodyWorld::new(&model.body_inits(&states), g, scenario.time_step_s);
        let sensors = SensorSet::new(vehicle)?;
        let internal = model.initial_internal();
        let references: Vec<Vector3<f64>> = model.bodies.iter().map(|b| b.reference).collect();
        let sensor_design = sensors.design_points(&references);
        let n_wheels = 2 * model.wheelsets.len();
        let (n_bodies, n_elements) = (model.bodies.len(), internal.len());
        let (n_wheelsets, n_sensors) = (model.wheelsets.len(), sensor_design.len());
        let short_wave = ShortWave::new(
            scenario.track.roughness.as_ref(),
            scenario.track.welds.as_ref(),
            &scenario.wheel_defect,
            ShortWaveSetup {
                length_m: Self::track_length(scenario, vehicle),
                fade: (Self::fade_start(vehicle), scenario.track.fade_in_m),
                r0: contact.geometry.dimensions().nominal_radius,
                patch_half_length_m: hz0.a,
                wheelsets: n_wheelsets,
            },
        )?;
        let flex = flex_parameters
            .map(|p| CoMovingTrack::new(p, &vec![mean_q; n_wheels], scenario.time_step_s));
        Ok(Simulation {
            model,
            contact,
            track,
            world,
            internal,
            sensors,
            channels: SensorChannels::default(),
            sensor_design,
            speed: scenario.speed_mps,
            dt: scenario.time_step_s,
            step_index: 0,
            x_start: -x_rear,
            static_loads,
            static_contact_stiffness: 1.5 * hz0.normal_force / hz0.approach,
            no_contact_time: vec![0.0; n_wheels],
            warnings: Vec::new(),
            flange_climb_m: scenario.limits.flange_climb_lateral_m,
            lift_off_s: scenario.limits.lift_off_duration_s,
            phase_seconds: [0.0; 3],
            start: Kinematics::default(),
            end: Kinematics::default(),
            start_valid: false,
            loads: Loads::zero(n_bodies),
            new_internal: vec![0.0; n_elements],
            record: StepRecord {
                t: 0.0,
                wheelsets: Vec::with_capacity(n_wheelsets),
                sensors: Vec::with_capacity(n_sensors),
                motions: Vec::with_capacity(n_sensors),
                track: Vec::with_capacity(n_wheels),
                line: Vec::with_capacity(5 + n_wheelsets),
            },
            candidates: [Candidates::default(); 2],
            flex,
            short_wave,
            line,
        })
    }

    /// The scenario's vehicle and track, built from the scenario alone.
    pub fn from_scenario(scenario: &Scenario) -> SimResult<Simulation> {
        let vehicle = vehicle_models::builtin::load(&scenario.vehicle)?;
        let length = Self::track_length(scenario, &vehicle);
        let irregularities = scenario.irregularities(length)?;
        let warning = match &irregularities {
            Some(t) if scenario.track.kind == "measured" => {
                scenario.check_track_coverage(t, length - TRACK_END_MARGIN_M)?
            }
            _ => None,
        };
        let track: Box<dyn TrackModel> = match irregularities {
            None => Box::new(RigidTrack::perfect()),
            Some(t) => Box::new(RigidTrack::with_irregularities(
                t.rails()?,
                Self::fade_start(&vehicle),
                scenario.track.fade_in_m,
            )),
        };
        let mut sim = Simulation::new(scenario, &vehicle, track)?;
        sim.warnings.extend(warning);
        Ok(sim)
    }

    /// Track position where the irregularities start to ramp in: 1 m ahead of the
    /// front wheelset at t = 0 (the track origin is under the rear wheelset), so
    /// every wheelset starts on perfect track.
    pub fn fade_start(vehicle: &Vehicle) -> f64 {
        let xs: Vec<f64> = vehicle
            .wheelsets()
            .iter()
            .map(|&w| vehicle.bodies[w].cg[0])
            .collect();
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().cloned().fold(f64::INFINITY, f64::min)
            + 1.0
    }

    /// Track length a run needs: from the rear wheelset at t = 0 to the front
    /// wheelset at the end, plus 10 m, m.
    pub fn track_length(scenario: &Scenario, vehicle: &Vehicle) -> f64 {
        let xs: Vec<f64> = vehicle
            .wheelsets()
            .iter()
            .map(|&w| vehicle.bodies[w].cg[0])
            .collect();
        let span = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().cloned().fold(f64::INFINITY, f64::min);
        span + scenario.speed_mps * scenario.duration_s + TRACK_END_MARGIN_M
    }

    /// Turns the optional displacement/velocity channels on or off (default
    /// off); [`StepRecord::motions`] is filled when any is on.
    pub fn set_sensor_channels(&mut self, channels: SensorChannels) {
        self.channels = channels;
    }

    /// The optional channels recorded.
    pub fn sensor_channels(&self) -> SensorChannels {
        self.channels
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.step_index as f64 * self.dt
    }

    /// Names of the sensors.
    pub fn sensor_names(&self) -> Vec<String> {
        self.sensors.names()
    }

    /// Body states indexed like the vehicle's bodies (fixed frames at rest).
    pub fn body_states(&self) -> Vec<BodyState> {
        let mut out = Vec::with_capacity(self.model.bodies.len());
        Self::body_states_into(&self.model, &self.world, &mut out);
        out
    }

    /// [`Simulation::body_states`] into `out` (cleared first).
    fn body_states_into(model: &Multibody, world: &RigidBodyWorld, out: &mut Vec<BodyState>) {
        out.clear();
        out.extend(model.bodies.iter().map(|b| match b.world_index {
            Some(i) => world.state(i),
            None => BodyState::at_rest(b.reference),
        }));
    }

    /// Fills `k` with the kinematics of the current state.
    fn kinematics_into(&self, k: &mut Kinematics) {
        Self::body_states_into(&self.model, &self.world, &mut k.states);
        self.model.frames_into(&k.states, &mut k.frames);
        self.sensors.kinematics_into(&k.frames, &mut k.sensors);
    }

    /// Moves body `name` by `translation` (m) and rotates it by the rotation vector
    /// `rotation` (rad, track frame) from its current state: an initial disturbance
    /// for free-decay runs. Errors for an unknown or fixed body.
    pub fn displace_body(
        &mut self,
        name: &str,
        translation: Vector3<f64>,
        rotation: Vector3<f64>,
    ) -> SimResult<()> {
        let b = self
            .model
            .bodies
            .iter()
            .find(|b| b.name == name)
            .ok_or_else(|| SimError::Model(format!("no body called {name:?}")))?;
        let i = b
            .world_index
            .ok_or_else(|| SimError::Model(format!("{name:?} is a fixed frame")))?;
        let mut s = self.world.state(i);
        s.position += translation;
        s.rotation = nalgebra::UnitQuaternion::from_scaled_axis(rotation) * s.rotation;
        self.world.set_state(i, &s);
        self.start_valid = false;
        Ok(())
    }

    /// Advances one time step; returns the record at the step's start, or why the
    /// run must stop. A copy of [`Simulation::step_record`]'s record.
    pub fn step(&mut self) -> Result<StepRecord, StopReason> {
        self.step_record().cloned()
    }

    /// Advances one time step like [`Simulation::step`], returning the record
    /// by reference: it lives in a buffer of the simulation that the next step
    /// overwrites, so a run allocates nothing per step.
    pub fn step_record(&mut self) -> Result<&StepRecord, StopReason> {
        let t = self.time();
        let clock = std::time::Instant::now();
        if !self.start_valid {
            let mut k = std::mem::take(&mut self.start);
            self.kinematics_into(&mut k);
            self.start = k;
        }
        // From here the buffers change; `start` is valid again only at the end.
        self.start_valid = false;
        let record = &mut self.record;
        record.t = t;
        record.wheelsets.clear();
        record.sensors.clear();
        record.motions.clear();
        record.track.clear();
        record.line.clear();
        let (states, frames) = (&self.start.states, &self.start.frames);
        let line_frame = self.line.as_ref().map(|l| l.frame(l.s_origin(t)));
        if self.channels.any() {
            self.sensors
                .motions_into(frames, &self.sensor_design, &mut record.motions);
        }
        let loads = &mut self.loads;
        loads.clear();
        self.model.suspension_loads_into(
            frames,
            &self.internal,
            self.dt,
            loads,
            &mut self.new_internal,
        );
        if let (Some(lf), Some(f)) = (&self.line, &line_frame) {
            for (b, body) in self.model.bodies.iter().enumerate() {
                if body.world_index.is_some() {
                    let (force, torque) = lf.inertial_loads(f, body.mass, body.inertia, &states[b]);
                    loads.force[b] += force;
                    loads.torque[b] += torque;
                }
            }
            let s = f.s;
            record.line.extend_from_slice(&[
                s,
                lf.line.curvature(s),
                lf.line.cant(s),
                (lf.equilibrium_cant(s) - lf.line.cant(s)) * lf.line.curvature(s).signum(),
                lf.unbalanced_lateral(s),
            ]);
        }
        let t_contact = std::time::Instant::now();
        for (k, &wi) in self.model.wheelsets.iter().enumerate() {
            let x_track = self.x_start + self.speed * t + states[wi].position.x;
            let mut rails = self.track.rails(x_track, self.speed);
            if let Some(sw) = &self.short_wave {
                for (s, rail) in rails.iter_mut().enumerate() {
                    let (z, vz) = sw.surface(2 * k + s, x_track, self.speed);
                    rail.z += z;
                    rail.vz += vz;
                }
            }
            if let Some(flex) = &self.flex {
                for (s, rail) in rails.iter_mut().enumerate() {
                    let (y, z, vy, vz) = flex.rail_motion(2 * k + s);
                    rail.y += y;
                    rail.z += z;
                    rail.vy += vy;
                    rail.vz += vz;
                }
            }
            // On a line: the wheelset in the track frame under it.
            let local = match (&self.line, &line_frame) {
                (Some(lf), Some(f)) => Some(lf.wheelset(f, &states[wi])),
                _ => None,
            };
            let (state, frame) = match &local {
                Some(w) => {
                    rails[0].vz += w.twist_vz[0];
                    rails[1].vz += w.twist_vz[1];
                    record.line.push(w.angle_of_attack);
                    (&w.state, &w.frame)
                }
                None => (&states[wi], &frames[wi]),
            };
            let c = self
                .contact
                .wheelset_on_rails_with(state, frame, self.speed, rails, &mut self.candidates)
                .map_err(|e| StopReason::Divergence {
                    t,
                    body: self.model.bodies[wi].name.clone(),
                    what: format!("contact evaluation failed: {e}"),
                })?;
            match &local {
                Some(w) => {
                    loads.force[wi] += w.r_rel * c.force;
                    loads.torque[wi] += w.r_rel * c.torque;
                }
                None => {
                    loads.force[wi] += c.force;
                    loads.torque[wi] += c.torque;
                }
            }
            // Flange climb and lift-off checks.
            let rel = state.position.y - 0.5 * (rails[0].y + rails[1].y);
            if rel.abs() > self.flange_climb_m {
                return Err(StopReason::FlangeClimb {
                    t,
                    wheel: wheel_stem(k, if rel > 0.0 { 0 } else { 1 }),
                    lateral_m: rel,
                });
            }
            for s in 0..2 {
                let j = 2 * k + s;
                if c.wheels[s].n_contacts == 0 {
                    self.no_contact_time[j] += self.dt;
                    if self.no_contact_time[j] > self.lift_off_s {
                        return Err(StopReason::LiftOff {
                            t,
                            wheel: wheel_stem(k, s),
                            duration_s: self.no_contact_time[j],
                        });
                    }
                } else {
                    self.no_contact_time[j] = 0.0;
                }
            }
            // The reaction of the contact force acts on the rail under each wheel.
            if let Some(flex) = &mut self.flex {
                for s in 0..2 {
                    let j = 2 * k + s;
                    record.track.push(flex.truth(j));
                    flex.advance(j, -c.wheels[s].y, -c.wheels[s].q);
                }
            }
            record.wheelsets.push(c);
        }
        let t_rapier = std::time::Instant::now();
        self.phase_seconds[1] += (t_rapier - t_contact).as_secs_f64();
        for (b, body) in self.model.bodies.iter().enumerate() {
            if let Some(i) = body.world_index {
                self.world.set_load(i, &loads.force[b], &loads.torque[b]);
            }
        }
        if let Err(i) = self.world.step() {
            let name = self
                .model
                .bodies
                .iter()
                .find(|b| b.world_index == Some(i))
                .map_or("?".to_string(), |b| b.name.clone());
            return Err(StopReason::Divergence {
                t,
                body: name,
                what: "state became non-finite".into(),
            });
        }
        let t_done = std::time::Instant::now();
        self.phase_seconds[2] += (t_done - t_rapier).as_secs_f64();
        std::mem::swap(&mut self.internal, &mut self.new_internal);
        self.step_index += 1;
        let mut end = std::mem::take(&mut self.end);
        self.kinematics_into(&mut end);
        SensorSet::specific_forces_into(
            &self.start.sensors,
            &end.sensors,
            self.dt,
            self.model.g,
            &mut self.record.sensors,
        );
        self.end = end;
        let end_frame = self.line.as_ref().map(|l| l.frame(l.s_origin(self.time())));
        for ((b, s), f) in self
            .model
            .bodies
            .iter()
            .zip(&self.end.states)
            .zip(&self.end.frames)
        {
            // On a line, from where the line puts the body.
            let design = match (&self.line, &end_frame) {
                (Some(lf), Some(fr)) => lf.design_pose(fr, &b.reference).0,
                _ => b.reference,
            };
            let off = (s.position - design).norm();
            // Non-spin angular velocity: a wheelset's axle-box frame, else the body's.
            let fk = if b.kind == BodyKind::Wheelset {
                f.angular_velocity
            } else {
                s.angular_velocity
            };
            if off > 0.5 || fk.norm() > 20.0 {
                return Err(StopReason::Divergence {
                    t: self.time(),
                    body: b.name.clone(),
                    what: format!(
                        "runaway motion: {:.3} m from its design position, angular speed {:.2} rad/s",
                        off,
                        fk.norm()
                    ),
                });
            }
        }
        std::mem::swap(&mut self.start, &mut self.end);
        self.start_valid = true;
        self.phase_seconds[0] += clock.elapsed().as_secs_f64();
        Ok(&self.record)
    }

    /// The designed line the vehicle follows (None on straight track).
    pub fn line_following(&self) -> Option<&LineFollowing> {
        self.line.as_ref()
    }

    /// The co-moving track under the wheels (None on a rigid track).
    pub fn flexible_track(&self) -> Option<&CoMovingTrack> {
        self.flex.as_ref()
    }

    /// Wall-clock seconds spent so far: (whole steps, contact evaluation, rapier
    /// step). For benchmarks only; it never influences the results.
    pub fn phase_seconds(&self) -> (f64, f64, f64) {
        (
            self.phase_seconds[0],
            self.phase_seconds[1],
            self.phase_seconds[2],
        )
    }
}

/// The result of a whole run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Decimated truth and sensor rows.
    pub recorder: crate::output::Recorder,
    /// Why the run stopped early, if it did (the rows are then partial).
    pub stop: Option<StopReason>,
    /// Time steps completed.
    pub steps: usize,
    /// Sensor names.
    pub sensor_names: Vec<String>,
    /// Number of wheelsets.
    pub wheelsets: usize,
    /// Optional channels recorded after the accelerometers in each sensor row.
    pub channels: SensorChannels,
    /// The truth rows end with the flexible track's columns
    /// ([`crate::output::track_columns`]).
    pub flexible_track: bool,
    /// [`Simulation::warnings`].
    pub warnings: Vec<String>,
    /// On a designed line the truth rows end with
    /// [`crate::output::line_columns`].
    pub line: bool,
}

impl RunOutcome {
    /// The columns of [`crate::output::Recorder::truth_rows`] for this run:
    /// [`crate::output::truth_columns`], then on a flexible track
    /// [`crate::output::track_columns`].
    pub fn truth_columns(&self) -> Vec<crate::output::Column> {
        let mut c = crate::output::truth_columns(self.wheelsets);
        if self.flexible_track {
            c.extend(crate::output::track_columns(self.wheelsets));
        }
        if self.line {
            c.extend(crate::output::line_columns(self.wheelsets));
        }
        c
    }

    /// The columns of [`crate::output::Recorder::sensor_rows`] for this run.
    pub fn sensor_columns(&self) -> Vec<crate::output::Column> {
        crate::output::sensor_columns_with(&self.sensor_names, self.channels)
    }
}

/// Runs `scenario` to its end or to a stop; `progress(done, total)` is called
/// every 1000 steps. The optional displacement/velocity channels are those
/// switched on in the scenario's `[output]` table.
pub fn run_scenario(
    scenario: &Scenario,
    progress: &mut dyn FnMut(usize, usize),
) -> SimResult<RunOutcome> {
    let channels = SensorChannels {
        displacement: scenario.output.displacement,
        velocity: scenario.output.velocity,
    };
    run_scenario_with(scenario, channels, progress)
}

/// [`run_scenario`] with the optional displacement/velocity `channels`, written
/// after the accelerometer columns of each sensor row
/// ([`RunOutcome::sensor_columns`]).
pub fn run_scenario_with(
    scenario: &Scenario,
    channels: SensorChannels,
    progress: &mut dyn FnMut(usize, usize),
) -> SimResult<RunOutcome> {
    let (sim, mut rec) = start_run(scenario, channels)?;
    let names = sim.sensor_names();
    let n_ws = sim.model.wheelsets.len();
    let flexible_track = sim.flexible_track().is_some();
    let warnings = sim.warnings.clone();
    let line = sim.line_following().is_some();
    let (stop, steps) = drive(scenario, sim, progress, &mut |r| {
        rec.push(r);
        Ok(())
    })?;
    Ok(RunOutcome {
        recorder: rec,
        stop,
        steps,
        sensor_names: names,
        wheelsets: n_ws,
        channels,
        flexible_track,
        warnings,
        line,
    })
}

/// What a run streamed to its sinks ([`run_scenario_streaming`]).
#[derive(Debug, Clone)]
pub struct StreamedRun {
    /// Why the run stopped early, if it did (the tables are then partial).
    pub stop: Option<StopReason>,
    /// Time steps completed.
    pub steps: usize,
    /// Truth and sensor rows written.
    pub rows: (usize, usize),
    /// [`Simulation::warnings`].
    pub warnings: Vec<String>,
}

/// The layout of a scenario's tables without running it: the truth columns
/// ([`crate::output::truth_columns`], then on a flexible track
/// [`crate::output::track_columns`]) and the sensor names for
/// [`crate::output::sensor_columns_with`].
pub fn table_layout(scenario: &Scenario) -> SimResult<(Vec<crate::output::Column>, Vec<String>)> {
    let vehicle = vehicle_models::builtin::load(&scenario.vehicle)?;
    let n_ws = vehicle.wheelsets().len();
    let mut truth = crate::output::truth_columns(n_ws);
    if !scenario.track.model.is_rigid() {
        truth.extend(crate::output::track_columns(n_ws));
    }
    if scenario.line.is_some() {
        truth.extend(crate::output::line_columns(n_ws));
    }
    Ok((truth, SensorSet::new(&vehicle)?.names()))
}

/// [`run_scenario_with`] handing every truth and sensor row to `truth` and
/// `sensors` as it is produced (the same rows, bit for bit), so memory does
/// not grow with the duration. The sinks are finished at the end, also after
/// an early stop; a sink's write error ends the run with that error.
pub fn run_scenario_streaming(
    scenario: &Scenario,
    channels: SensorChannels,
    truth: &mut dyn crate::output::RowSink,
    sensors: &mut dyn crate::output::RowSink,
    progress: &mut dyn FnMut(usize, usize),
) -> SimResult<StreamedRun> {
    let (sim, mut rec) = start_run(scenario, channels)?;
    let warnings = sim.warnings.clone();
    let (stop, steps) = drive(scenario, sim, progress, &mut |r| {
        rec.push_to(r, truth, sensors)
    })?;
    let io = |e: std::io::Error| SimError::Io {
        path: "output tables".into(),
        message: e.to_string(),
    };
    truth.finish().map_err(io)?;
    sensors.finish().map_err(io)?;
    Ok(StreamedRun {
        stop,
        steps,
        rows: rec.rows(),
        warnings,
    })
}

/// The simulation of `scenario` with its recorder.
fn start_run(
    scenario: &Scenario,
    channels: SensorChannels,
) -> SimResult<(Simulation, crate::output::Recorder)> {
    let mut sim = Simulation::from_scenario(scenario)?;
    sim.set_sensor_channels(channels);
    let rec = crate::output::Recorder::new(
        scenario.decimation(),
        scenario.time_step_s,
        sim.model.wheelsets.len(),
        sim.sensor_names().len(),
        sim.static_loads.clone(),
    )
    .with_channels(channels)
    .with_track(sim.flexible_track().is_some())
    .with_line(sim.line_following().is_some());
    Ok((sim, rec))
}

/// Steps `sim` to the scenario's end or a stop, handing each step's record to
/// `record` and checking it against the physical envelope
/// ([`crate::plausibility`]); returns the stop and the steps completed.
fn drive(
    scenario: &Scenario,
    mut sim: Simulation,
    progress: &mut dyn FnMut(usize, usize),
    record: &mut dyn FnMut(&StepRecord) -> std::io::Result<()>,
) -> SimResult<(Option<StopReason>, usize)> {
    let total = scenario.step_count();
    let mut stop = None;
    let mut steps = 0;
    let mut envelope = crate::plausibility::Envelope::new(&sim.static_loads, scenario.speed_mps);
    let dt = scenario.time_step_s;
    for i in 0..total {
        match sim.step_record() {
            Ok(r) => {
                record(r).map_err(|e| SimError::Io {
                    path: "output tables".into(),
                    message: e.to_string(),
                })?;
                let checked = r
                    .wheelsets
                    .iter()
                    .enumerate()
                    .try_for_each(|(k, c)| envelope.check(r.t, dt, k, c));
                if let Err(e) = checked {
                    stop = Some(e);
                    steps += 1;
                    break;
                }
            }
            Err(e) => {
                stop = Some(e);
                break;
            }
        }
        steps += 1;
        if i % 1000 == 0 {
            progress(i, total);
        }
    }
    progress(steps, total);
    Ok((stop, steps))
}
