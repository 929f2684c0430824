//! Nonlinear critical speed by the ramp-down method (e.g. Polach 2006, "On
//! non-linear methods of bogie stability assessment using computer
//! simulations", Proc. IMechE F 220, 13–27; Iwnicki (ed.), Handbook of Railway
//! Vehicle Dynamics, ch. "Stability"): the vehicle runs on perfect track, is
//! disturbed laterally, and its speed is lowered slowly; the critical speed is the
//! speed at which the hunting limit cycle dies.
//!
//! # Method (railtwin choices)
//! * Perfect rigid track, every wheelset shifted laterally by
//!   [`RampSettings::initial_offset_m`] at t = 0 (the scenario's initial
//!   disturbance, see [`crate::run`]).
//! * The simulator moves its reference frame at the speed `Simulation::speed`,
//!   read afresh at every step; the ramp sets it before each step:
//!   `V(t) = V_from` for `t < settle_s`, then `V_from − a·(t − settle_s)`, down to
//!   `V_to` (a = [`RampSettings::deceleration_mps2`]). The wheelsets start spinning
//!   at `V_from / r0`; as V falls, the longitudinal creep forces slow their spin
//!   down (a spin deceleration a/r0 needs a creep force `I_y·a/r0²` per wheelset,
//!   0.33 kN for a CRH380A wheelset (I_y = 123 kg·m², r0 = 0.43 m) at 0.5 m/s²,
//!   small against the creep capacity μQ ≈ 29 kN of each of its wheels at
//!   μ = 0.4 and Q ≈ 73 kN).
//! * Hunting measure: the lateral displacement `y_k` of every wheelset k
//!   (relative to the track centre line, which is the design position on perfect
//!   track), sampled every [`RECORD_EVERY`] steps; on many vehicles the trailing
//!   bogie hunts down to a lower speed than the leading one.
//! * **Criterion for "hunting has decayed"**: the envelope of every `|y_k|`
//!   stays below [`RampSettings::threshold_m`] (default 0.1 mm) over a window of
//!   [`RampSettings::window_m`] of travelled distance (default 150 m: about eight
//!   kinematic wavelengths `2π√(r0·b/λ)` (Klingel) of a free wheelset with
//!   r0 = 0.46 m, b = 0.75 m and conicity λ = 0.04, i.e. 18 m, and about four of a
//!   rigid bogie of 2.5 m wheelbase, whose wavelength is longer by
//!   `√(1 + (a/b)²)` with a the half wheelbase (Wickens, Fundamentals of Rail
//!   Vehicle Dynamics, 2003, ch. 2)). The critical speed is the speed at the last
//!   sample at which any wheelset has `|y_k| ≥ threshold` before that quiet
//!   window (the speed at which the last wheelset stops hunting). Each
//!   wheelset's own settling speed is the speed at its last sample with
//!   `|y_k| ≥ threshold`; a bogie's ([`super::running_gear`]) is the lowest of
//!   its wheelsets' (where all of them have settled). It is a lower
//!   estimate of the speed at which the limit cycle ceases to exist: after that
//!   the oscillation still needs some time to decay below the threshold, during
//!   which the speed keeps falling; a slower ramp reduces that bias (measured for
//!   `manchester-coach` from 300 km/h: 194.4 km/h at 2 m/s², 209.5 km/h at
//!   0.5 m/s², 216.8 km/h at 0.25 m/s², 213.3 km/h at 0.1 m/s²: below
//!   0.5 m/s² the result scatters by a few km/h rather than converging).
//! * The run is refused if the disturbance decayed before the ramp started (the
//!   critical speed is then above `V_from`); it fails if hunting is still present
//!   at `V_to`, or if the simulator stops (divergence, flange climb, lift-off).

use crate::run::Simulation;
use crate::scenario::{ContactSpec, Scenario};
use crate::sim_error::{SimError, SimResult};

use super::running_gear::running_gear;

/// Time steps between two recorded samples of the hunting trace.
pub const RECORD_EVERY: usize = 10;

const SOURCE: &str = "critical-speed";

/// Settings of the ramp-down run.
#[derive(Debug, Clone, PartialEq)]
pub struct RampSettings {
    /// Vehicle: built-in name or TOML file.
    pub vehicle: String,
    /// Start speed, m/s.
    pub from_mps: f64,
    /// End speed, m/s (below `from_mps`).
    pub to_mps: f64,
    /// Deceleration of the ramp, m/s².
    pub deceleration_mps2: f64,
    /// Time at `from_mps` before the ramp starts (the limit cycle builds up), s.
    pub settle_s: f64,
    /// Initial lateral offset of every wheelset, m.
    pub initial_offset_m: f64,
    /// Envelope threshold of the leading wheelset's lateral displacement, m.
    pub threshold_m: f64,
    /// Travelled distance over which the envelope must stay below the threshold, m.
    pub window_m: f64,
    /// Time step, s.
    pub time_step_s: f64,
    /// The contact the vehicle runs on (default: the default scenario's).
    pub contact: ContactSpec,
}

impl RampSettings {
    /// The defaults of `railtwin critical-speed`: 0.5 m/s², 3 s settling, 3 mm
    /// offset, 0.1 mm threshold over 150 m, dt 1e-4 s.
    pub fn new(vehicle: &str, from_mps: f64, to_mps: f64) -> RampSettings {
        RampSettings {
            vehicle: vehicle.to_string(),
            from_mps,
            to_mps,
            deceleration_mps2: 0.5,
            settle_s: 3.0,
            initial_offset_m: 3e-3,
            threshold_m: 1e-4,
            window_m: 150.0,
            time_step_s: 1e-4,
            contact: Scenario::default_scenario().contact,
        }
    }

    /// Errors naming the field for a range with `from ≤ to` or a non-positive or
    /// non-finite setting.
    pub fn validate(&self) -> SimResult<()> {
        let positive = [
            ("from", self.from_mps),
            ("to", self.to_mps),
            ("deceleration_mps2", self.deceleration_mps2),
            ("threshold_m", self.threshold_m),
            ("window_m", self.window_m),
            ("time_step_s", self.time_step_s),
        ];
        for (name, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return Err(SimError::invalid(
                    SOURCE,
                    name,
                    format!("{v} is not a finite value > 0"),
                ));
            }
        }
        if !self.settle_s.is_finite() || self.settle_s < 0.0 {
            return Err(SimError::invalid(
                SOURCE,
                "settle_s",
                format!("{} is not a finite value ≥ 0", self.settle_s),
            ));
        }
        if !self.initial_offset_m.is_finite() || self.initial_offset_m.abs() <= self.threshold_m {
            return Err(SimError::invalid(
                SOURCE,
                "initial_offset_m",
                format!(
                    "{} m: a finite offset larger than the threshold {} m expected",
                    self.initial_offset_m, self.threshold_m
                ),
            ));
        }
        if self.from_mps <= self.to_mps {
            return Err(SimError::invalid(
                SOURCE,
                "speed range",
                format!(
                    "from = {:.1} km/h must be above to = {:.1} km/h (the speed ramps down)",
                    self.from_mps * 3.6,
                    self.to_mps * 3.6
                ),
            ));
        }
        Ok(())
    }

    /// Ramp speed at time `t`, m/s.
    pub fn speed_at(&self, t: f64) -> f64 {
        let v = self.from_mps - self.deceleration_mps2 * (t - self.settle_s).max(0.0);
        v.max(self.to_mps)
    }

    /// Time at which the ramp reaches `to_mps`, s.
    pub fn ramp_end_s(&self) -> f64 {
        self.settle_s + (self.from_mps - self.to_mps) / self.deceleration_mps2
    }
}

/// One sample of the hunting trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSample {
    /// Time, s.
    pub t: f64,
    /// Ramp speed, m/s.
    pub speed_mps: f64,
    /// Lateral displacement of the leading wheelset, m.
    pub lateral_m: f64,
    /// Largest `|y_k|` over all wheelsets, m.
    pub envelope_m: f64,
    /// Position (front to rear) of the wheelset with the largest `|y_k|`.
    pub widest: usize,
}

/// Where one wheelset or one bogie stopped hunting.
#[derive(Debug, Clone, PartialEq)]
pub struct Settling {
    /// Wheelset or bogie name.
    pub name: String,
    /// Names of the wheelsets (one for a wheelset).
    pub wheelsets: Vec<String>,
    /// Speed at the last sample with `|y| ≥ threshold` (for a bogie: the
    /// lowest of its wheelsets'), m/s; `None` if never above the threshold.
    pub speed_mps: Option<f64>,
    /// Largest `|y|` after the settling time, m.
    pub max_lateral_m: f64,
}

/// The result of a ramp-down run.
#[derive(Debug, Clone)]
pub struct CriticalSpeed {
    /// Nonlinear critical speed (the last wheelset stops hunting), m/s.
    pub speed_mps: f64,
    /// Time of the last sample with some `|y_k| ≥ threshold`, s.
    pub t_s: f64,
    /// The recorded trace (every [`RECORD_EVERY`] steps) up to the end of the
    /// quiet window.
    pub trace: Vec<TraceSample>,
    /// Largest `|y_k|` of any wheelset after the settling time, m.
    pub max_lateral_m: f64,
    /// Every wheelset, front to rear.
    pub wheelsets: Vec<Settling>,
    /// Every bogie (or lone wheelset), front to rear.
    pub bogies: Vec<Settling>,
}

/// Runs the ramp-down method (module docs) and returns the critical speed.
pub fn ramp_down(settings: &RampSettings) -> SimResult<CriticalSpeed> {
    ramp_down_with_progress(settings, &mut |_, _| {})
}

/// [`ramp_down`], calling `progress(step, total_steps)` every
/// [`RECORD_EVERY`] steps (for a progress bar; the run may end before the
/// last step once hunting has decayed).
pub fn ramp_down_with_progress(
    settings: &RampSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> SimResult<CriticalSpeed> {
    settings.validate()?;
    let mut sc = Scenario::default_scenario();
    sc.vehicle = settings.vehicle.clone();
    sc.speed_mps = settings.from_mps;
    sc.duration_s = settings.ramp_end_s();
    sc.time_step_s = settings.time_step_s;
    sc.track.kind = "perfect".into();
    sc.initial.lateral_offset_m = settings.initial_offset_m;
    sc.contact = settings.contact.clone();
    sc.validate(SOURCE)?;
    let mut sim = Simulation::from_scenario(&sc)?;
    let vehicle = vehicle_models::builtin::load(&sc.vehicle)?;
    let ws: Vec<usize> = sim.model.wheelsets.clone();
    if ws.is_empty() {
        return Err(SimError::Model(format!(
            "vehicle {:?} has no wheelset",
            sc.vehicle
        )));
    }
    let y_ref: Vec<f64> = ws
        .iter()
        .map(|&w| sim.model.bodies[w].reference.y)
        .collect();
    let dt = settings.time_step_s;
    let total = (settings.ramp_end_s() / dt).ceil() as usize + 1;
    let mut trace = Vec::with_capacity(total / RECORD_EVERY + 1);
    let mut last_above: Option<TraceSample> = None;
    let mut last_above_k: Vec<Option<f64>> = vec![None; ws.len()];
    let mut max_k: Vec<f64> = vec![0.0; ws.len()];
    for i in 0..total {
        let t = i as f64 * dt;
        sim.speed = settings.speed_at(t);
        sim.step().map_err(|stop| {
            SimError::Model(format!(
                "the ramp-down run stopped at {:.1} km/h: {stop} (try a lower --from-kmh)",
                settings.speed_at(t) * 3.6
            ))
        })?;
        if (i + 1) % RECORD_EVERY != 0 {
            continue;
        }
        progress(i + 1, total);
        let ts = sim.time();
        let speed = settings.speed_at(ts);
        let states = sim.body_states();
        let (mut envelope, mut widest) = (0.0f64, 0usize);
        for (k, (&w, &y0)) in ws.iter().zip(&y_ref).enumerate() {
            let y = (states[w].position.y - y0).abs();
            if y > envelope {
                (envelope, widest) = (y, k);
            }
            if y >= settings.threshold_m {
                last_above_k[k] = Some(speed);
            }
            if ts >= settings.settle_s {
                max_k[k] = max_k[k].max(y);
            }
        }
        let s = TraceSample {
            t: ts,
            speed_mps: speed,
            lateral_m: states[ws[0]].position.y - y_ref[0],
            envelope_m: envelope,
            widest,
        };
        trace.push(s);
        if envelope >= settings.threshold_m {
            last_above = Some(s);
            continue;
        }
        let Some(la) = last_above else {
            continue;
        };
        // Distance travelled since the last sample above the threshold.
        let v_mean = 0.5 * (la.speed_mps + s.speed_mps);
        if v_mean * (s.t - la.t) >= settings.window_m {
            if la.t < settings.settle_s {
                return Err(SimError::invalid(
                    SOURCE,
                    "from",
                    format!(
                        "the disturbance decayed at {:.1} km/h before the ramp started: the critical speed is above it (raise --from-kmh)",
                        settings.from_mps * 3.6
                    ),
                ));
            }
            let names: Vec<String> = ws
                .iter()
                .map(|&w| sim.model.bodies[w].name.clone())
                .collect();
            let wheelsets: Vec<Settling> = (0..ws.len())
                .map(|k| Settling {
                    name: names[k].clone(),
                    wheelsets: vec![names[k].clone()],
                    speed_mps: last_above_k[k],
                    max_lateral_m: max_k[k],
                })
                .collect();
            let bogies = running_gear(&vehicle)
                .into_iter()
                .map(|g| Settling {
                    name: g.name,
                    wheelsets: g.wheelsets.iter().map(|&k| names[k].clone()).collect(),
                    speed_mps: g
                        .wheelsets
                        .iter()
                        .filter_map(|&k| last_above_k[k])
                        .reduce(f64::min),
                    max_lateral_m: g.wheelsets.iter().map(|&k| max_k[k]).fold(0.0, f64::max),
                })
                .collect();
            return Ok(CriticalSpeed {
                speed_mps: la.speed_mps,
                t_s: la.t,
                trace,
                max_lateral_m: max_k.iter().copied().fold(0.0, f64::max),
                wheelsets,
                bogies,
            });
        }
    }
    Err(SimError::invalid(
        SOURCE,
        "to",
        format!(
            "hunting (|y| ≥ {:.2} mm) persists down to {:.1} km/h: the critical speed is below it (lower --to-kmh)",
            settings.threshold_m * 1e3,
            settings.to_mps * 3.6
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_range_is_a_clear_error() {
        let s = RampSettings::new("wheelset", 30.0, 40.0);
        let msg = ramp_down(&s).unwrap_err().to_string();
        assert!(
            msg.contains("speed range") && msg.contains("must be above"),
            "{msg}"
        );
        let s = RampSettings::new("wheelset", 40.0, 40.0);
        assert!(ramp_down(&s).is_err());
    }

    /// The cheap case: the `bogie` model, ramp 100 → 20 m/s at 10 m/s², 1 s
    /// settling, 60 m window.
    fn bogie(threshold_m: f64) -> RampSettings {
        let mut s = RampSettings::new("bogie", 100.0, 20.0);
        s.deceleration_mps2 = 10.0;
        s.settle_s = 1.0;
        s.window_m = 60.0;
        s.threshold_m = threshold_m;
        s
    }

    #[test]
    fn reported_speed_is_where_the_envelope_crosses_the_threshold() {
        let s = bogie(1e-4);
        let c = ramp_down(&s).unwrap();
        eprintln!("bogie: V_cr = {:.3} m/s at t = {:.3} s", c.speed_mps, c.t_s);
        // The reported sample is above the threshold, at the ramp speed of its time.
        let k = c.trace.iter().position(|x| x.t == c.t_s).unwrap();
        assert!(c.trace[k].envelope_m >= s.threshold_m);
        assert!(c.trace[k].envelope_m >= c.trace[k].lateral_m.abs());
        assert_eq!(c.speed_mps, s.speed_at(c.t_s));
        // Every later sample of every wheelset is below it, over at least the
        // window's distance.
        let after = &c.trace[k + 1..];
        assert!(after.iter().all(|x| x.envelope_m < s.threshold_m));
        assert!(after.iter().all(|x| x.lateral_m.abs() < s.threshold_m));
        // Both wheelsets of the one bogie are watched; the critical speed is
        // where the last of them settles, and that is the bogie's speed.
        assert_eq!(c.wheelsets.len(), 2, "{:?}", c.wheelsets);
        assert_eq!(c.bogies.len(), 1, "{:?}", c.bogies);
        assert_eq!(c.bogies[0].wheelsets.len(), 2);
        let per_ws: Vec<f64> = c.wheelsets.iter().map(|w| w.speed_mps.unwrap()).collect();
        eprintln!("bogie wheelsets settle at {per_ws:?} m/s");
        assert!(per_ws.iter().all(|&v| v >= c.speed_mps));
        assert_eq!(
            per_ws.iter().copied().fold(f64::INFINITY, f64::min),
            c.speed_mps
        );
        assert_eq!(c.bogies[0].speed_mps, Some(c.speed_mps));
        assert_eq!(
            c.max_lateral_m,
            c.wheelsets
                .iter()
                .map(|w| w.max_lateral_m)
                .fold(0.0, f64::max)
        );
        let dist: f64 = after
            .windows(2)
            .map(|w| 0.5 * (w[0].speed_mps + w[1].speed_mps) * (w[1].t - w[0].t))
            .sum::<f64>()
            + 0.5 * (c.trace[k].speed_mps + after[0].speed_mps) * (after[0].t - c.t_s);
        assert!(dist >= s.window_m, "quiet distance {dist} m");
        // A limit cycle (not a decaying transient) was present on the ramp: the
        // envelope 5 m/s above the critical speed is still above 1 mm.
        let env_above = c
            .trace
            .iter()
            .filter(|x| x.t > s.settle_s && x.speed_mps > c.speed_mps + 5.0)
            .filter(|x| x.speed_mps < c.speed_mps + 10.0)
            .map(|x| x.lateral_m.abs())
            .fold(0.0, f64::max);
        eprintln!("envelope 5-10 m/s above V_cr: {env_above:.3e} m");
        assert!(env_above > 1e-3, "{env_above}");
        // The same run with a higher threshold stops earlier, at a speed no lower.
        let c_hi = ramp_down(&bogie(1e-3)).unwrap();
        eprintln!("bogie, 1 mm threshold: V_cr = {:.3} m/s", c_hi.speed_mps);
        assert!(c_hi.speed_mps >= c.speed_mps);
    }

    #[test]
    fn stable_start_is_a_clear_error() {
        // 40 m/s is below the bogie's critical speed: the disturbance decays at once.
        let mut s = bogie(1e-4);
        s.from_mps = 40.0;
        let msg = ramp_down(&s).unwrap_err().to_string();
        assert!(msg.contains("before the ramp started"), "{msg}");
    }

    #[test]
    fn speed_ramp_is_linear_between_the_limits() {
        let s = RampSettings::new("wheelset", 100.0, 50.0);
        assert_eq!(s.speed_at(0.0), 100.0);
        assert_eq!(s.speed_at(s.settle_s), 100.0);
        assert!((s.speed_at(s.settle_s + 10.0) - 95.0).abs() < 1e-12);
        assert_eq!(s.speed_at(s.ramp_end_s() + 5.0), 50.0);
    }
}
