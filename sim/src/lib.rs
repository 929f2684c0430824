//! # sim
//!
//! Wheel/rail contact mechanics and the nonlinear multibody simulation of a
//! rail vehicle on `rapier3d-f64`, producing the "true" wheel/rail forces and
//! sensor signals.
//!
//! Half a second of the embedded default scenario (the CRH380A at 70 m/s on
//! synthetic TB/T 3352-2014 track) and the largest wheel load Q on the way,
//! against the static load of the linear model:
//!
//! ```
//! use sim::run::Simulation;
//! use sim::scenario::Scenario;
//! use vehicle_models::frames::STANDARD_GRAVITY;
//!
//! let mut scenario = Scenario::default_scenario();
//! scenario.duration_s = 0.5;
//! let mut sim = Simulation::from_scenario(&scenario)?;
//! let mut peak_q = 0.0f64;
//! for _ in 0..scenario.step_count() {
//!     let step = sim.step_record().map_err(|stop| stop.to_string())?;
//!     for wheel in step.wheelsets.iter().flat_map(|w| &w.wheels) {
//!         peak_q = peak_q.max(wheel.q);
//!     }
//! }
//! let vehicle = vehicle_models::builtin::load_builtin(&scenario.vehicle)?;
//! let q0 = vehicle_models::statics::static_wheel_loads(&vehicle, STANDARD_GRAVITY)?;
//! let q0_max = q0.iter().copied().fold(0.0, f64::max);
//! println!("peak Q {:.1} kN (static {:.1} kN)", peak_q / 1e3, q0_max / 1e3);
//! assert!(peak_q >= 0.95 * q0_max && peak_q < 1.5 * q0_max);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! * [`contact`]: the contact chain as pure functions with no rapier in it:
//!   profile contact geometry (contact points, rigid-contact tables, online
//!   evaluation per time step), EN 15302 equivalent conicity, Hertz and
//!   non-Hertzian normal contact, creepages and creep-force laws (Kalker
//!   linear, Shen–Hedrick–Elkins, Polach, FASTSIM).
//! * [`multibody`]: the bodies and suspension force elements, with rapier
//!   behind one adapter module ([`multibody::rapier_adapter`]).
//! * [`wheel_rail`]: the wheel/rail forces of each wheelset from the contact
//!   chain on the (irregular, rigid) track.
//! * [`free_wheelset`]: the free wheelset of Klingel's kinematic oscillation.
//! * [`track`]: the track model under the wheels (rigid, or a co-moving
//!   flexible track with its receptance and parameter sets).
//! * [`scenario`]: the validated TOML scenario (embedded default); [`limits`]:
//!   the limits of the inputs that size memory and work.
//! * [`run`]: the one place where the state is advanced in time;
//!   [`plausibility`]: the physical envelope a run's truth must stay in.
//! * [`sensors`], [`noise`] and [`output`]: specific-force accelerometers,
//!   ground truth, seedable sensor noise, anti-alias decimation and the CSV
//!   columns; [`accelerometer`]: what a field IEPE accelerometer chain
//!   records of that specific force.
//! * [`stability`]: the linear stability of the running vehicle (root locus,
//!   linear critical speed) and the nonlinear critical speed by the ramp-down
//!   method ([`stability::ramp_down`]).
//! * [`sim_error`]: the one error type, [`SimError`].
//!
//! Units: SI throughout (m, N, Pa, rad, s). Frames are documented in
//! [`contact`].

pub mod accelerometer;
pub mod contact;
pub mod free_wheelset;
pub mod limits;
pub mod multibody;
pub mod noise;
pub mod output;
pub mod plausibility;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod sim_error;
pub mod stability;
pub mod track;
pub mod wheel_rail;

pub use sim_error::{SimError, SimResult};
