//! Track dynamics under the wheels: which model carries the rails
//! (`[track] model`), its parameter set (`[track] parameters`) and the per-wheel
//! co-moving flexible track.
//!
//! * `rigid`: the rails are where the geometry puts them
//!   ([`crate::wheel_rail::RigidTrack`]).
//! * `co-moving`: under each wheel a rail mass (vertical and lateral) on a pad to a
//!   support mass on a foundation, moving with the wheel ([`co_moving`]); per-wheel
//!   values from the beam-on-elastic-foundation data of a parameter set
//!   ([`parameters`]), the vertical ones fitted to the closed-form receptance
//!   ([`fit`], [`receptance`]).
//! * `discrete-beam` (a rail beam on discrete supports in a moving window) is not
//!   available: choosing it is an error naming `track.model`.
//!
//! * On a designed line the vehicle runs in a track-following frame and each
//!   wheelset's contact in its own track frame ([`line_following`]).
//!
//! The wheel sees the rail surface at geometry + rail displacement (and its rate:
//! V·slope + rail velocity); the reaction −(Y, Q) of its contact force acts on the
//! rail ([`crate::run::Simulation::step_record`]).

pub mod co_moving;
pub mod fit;
pub mod line_following;
pub mod parameters;
pub mod receptance;
pub mod roughness;

use serde::{Deserialize, Serialize};

/// `[track] model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrackModelKind {
    /// Rigid rails.
    #[default]
    Rigid,
    /// Co-moving rail and support masses under each wheel.
    CoMoving,
    /// Rail beam on discrete supports in a moving window (not available).
    DiscreteBeam,
}

impl TrackModelKind {
    /// The scenario spelling.
    pub fn name(self) -> &'static str {
        match self {
            TrackModelKind::Rigid => "rigid",
            TrackModelKind::CoMoving => "co-moving",
            TrackModelKind::DiscreteBeam => "discrete-beam",
        }
    }

    /// The default time step of a run on this track model, s. Rigid: 1e-4 s. The
    /// co-moving track carries the contact resonance of the wheel on the Hertz
    /// spring against the light rail mass (1.1–1.2 kHz, docs/track.md §0), excited
    /// by roughness, and couples wheel and rail explicitly (first order in dt):
    /// 1e-5 s. At 2.5e-5 s halving the step still moved the dynamic part of Q with
    /// ISO 3095 roughness by 1.2 % (`tests/sim_timestep_convergence.rs` asks < 0.5 %).
    pub fn default_time_step_s(self) -> f64 {
        match self {
            TrackModelKind::Rigid => 1e-4,
            TrackModelKind::CoMoving | TrackModelKind::DiscreteBeam => 1e-5,
        }
    }

    /// True for the rigid track.
    pub fn is_rigid(&self) -> bool {
        *self == TrackModelKind::Rigid
    }
}
