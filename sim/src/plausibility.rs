//! The physical envelope of a run's wheel/rail forces: a truth that leaves it
//! is not a result, and the run stops `partial` with the reason
//! ([`crate::run::StopReason::Implausible`]) instead of being called complete.
//!
//! Per wheel, from the unfiltered forces of every time step (Q vertical, Y
//! lateral, Q₀ the static wheel load):
//!
//! * **negative Q beyond contact loss**: Q < −[`NEGATIVE_Q_FRACTION`]·Q₀. The
//!   rail can only push; at contact loss Q falls to 0, and the Hunt–Crossley
//!   damping of a separating contact may pull by a rounding amount, not by 5 %
//!   of the static load.
//! * **derailment quotient**: |Y|/Q > [`MAX_DERAILMENT_QUOTIENT`] at every step
//!   over a distance of [`EVALUATION_LENGTH_M`] (or Q ≤ 0 there): 1.2 is the
//!   largest published limit (GB 5599-85 permissible derailment coefficient;
//!   EN 14363 has 0.8), 2 m the sliding window of EN 14363's Y/Q assessment
//!   (docs/rail.md §5, safety limits).
//! * **wheel unloading**: ΔQ/Q₀ = (Q₀ − Q)/Q₀ > [`MAX_UNLOADING_RATIO`] at every
//!   step over [`EVALUATION_LENGTH_M`]: 0.8 is the dynamic wheel-load
//!   reduction limit of the Chinese high-speed acceptance (TB 10761-2013,
//!   docs/rail.md §5).
//! * **repeated lift-off**: the wheel's share of time in lift-off (Q ≤ 0),
//!   averaged exponentially with a time constant of
//!   [`LIFT_OFF_AVERAGING_LENGTH_M`] of travel, above
//!   [`MAX_LIFT_OFF_SHARE`]. Each lift-off may be shorter than the scenario's
//!   continuous limit (`limits.lift_off_duration_s`), yet a wheel off the rail
//!   for more than half of its travel over several revolutions (10 m ≈ 3.7
//!   revolutions of a 0.43 m wheel) is bouncing, not guided. A wheel flat
//!   lifts the wheel once per revolution for a few milliseconds (a 40 mm flat
//!   at 70 m/s: a few per cent of the time) and stays well inside. The average
//!   obeys `ā ← ā + (1[Q ≤ 0] − ā)·dt/τ`, τ = L/V, so it needs no history.
//!
//! The checks read the step record and their counters only: no allocation
//! after [`Envelope::new`]. They apply to the runs of [`crate::run::run_scenario`]
//! and its streaming variant (a scenario's truth), not to
//! [`crate::run::Simulation::step`] itself, which the ramp-down critical speed
//! drives through hunting on purpose.

use crate::run::StopReason;
use crate::wheel_rail::WheelsetContact;

/// Negative Q beyond contact loss, fraction of Q₀.
pub const NEGATIVE_Q_FRACTION: f64 = 0.05;
/// Largest sustained |Y|/Q.
pub const MAX_DERAILMENT_QUOTIENT: f64 = 1.2;
/// Largest sustained ΔQ/Q₀.
pub const MAX_UNLOADING_RATIO: f64 = 0.8;
/// Distance over which a quotient must stay beyond its limit, m.
pub const EVALUATION_LENGTH_M: f64 = 2.0;
/// Largest share of time a wheel may spend in lift-off, averaged over
/// [`LIFT_OFF_AVERAGING_LENGTH_M`].
pub const MAX_LIFT_OFF_SHARE: f64 = 0.5;
/// Travel over which the lift-off share is averaged (time constant τ·V), m.
pub const LIFT_OFF_AVERAGING_LENGTH_M: f64 = 10.0;

/// The counters of the envelope, one per wheel (wheelset-major, L then R).
#[derive(Debug, Clone)]
pub struct Envelope {
    q0: Vec<f64>,
    beyond_yq_s: Vec<f64>,
    beyond_dq_s: Vec<f64>,
    lift_off_share: Vec<f64>,
    sustain_s: f64,
    lift_off_tau_s: f64,
}

impl Envelope {
    /// The envelope of wheels with static loads `q0` (N) at `speed_mps`.
    pub fn new(q0: &[f64], speed_mps: f64) -> Envelope {
        let n = q0.len();
        Envelope {
            q0: q0.to_vec(),
            beyond_yq_s: vec![0.0; n],
            beyond_dq_s: vec![0.0; n],
            lift_off_share: vec![0.0; n],
            sustain_s: EVALUATION_LENGTH_M / speed_mps,
            lift_off_tau_s: LIFT_OFF_AVERAGING_LENGTH_M / speed_mps,
        }
    }

    /// Checks one step of duration `dt` at time `t` of wheelset `k`.
    pub fn check(
        &mut self,
        t: f64,
        dt: f64,
        k: usize,
        c: &WheelsetContact,
    ) -> Result<(), StopReason> {
        for (s, w) in c.wheels.iter().enumerate() {
            let j = 2 * k + s;
            let Some(&q0) = self.q0.get(j) else {
                continue;
            };
            // The wheel's name is made only for the error (no allocation per step).
            let implausible = |what: String| StopReason::Implausible {
                t,
                wheel: crate::run::wheel_stem(k, s),
                what,
            };
            if w.q < -NEGATIVE_Q_FRACTION * q0 {
                return Err(implausible(format!(
                    "Q = {:.1} kN, a pull of the rail on the wheel beyond contact loss (static load {:.1} kN)",
                    w.q / 1e3,
                    q0 / 1e3
                )));
            }
            let lifted = if w.q <= 0.0 { 1.0 } else { 0.0 };
            let share = &mut self.lift_off_share[j];
            *share += (lifted - *share) * (dt / self.lift_off_tau_s).min(1.0);
            if *share > MAX_LIFT_OFF_SHARE {
                return Err(implausible(format!(
                    "repeated lift-off: the wheel was off the rail for {:.0} % of the last ~{LIFT_OFF_AVERAGING_LENGTH_M} m (limit {:.0} %)",
                    100.0 * *share,
                    100.0 * MAX_LIFT_OFF_SHARE
                )));
            }
            if w.q <= 0.0 || w.y.abs() > MAX_DERAILMENT_QUOTIENT * w.q {
                self.beyond_yq_s[j] += dt;
                if self.beyond_yq_s[j] > self.sustain_s {
                    return Err(implausible(format!(
                        "Y/Q above {MAX_DERAILMENT_QUOTIENT} over {EVALUATION_LENGTH_M} m ({:.1} ms), now Y {:.1} kN, Q {:.1} kN",
                        self.beyond_yq_s[j] * 1e3,
                        w.y / 1e3,
                        w.q / 1e3
                    )));
                }
            } else {
                self.beyond_yq_s[j] = 0.0;
            }
            if (q0 - w.q) > MAX_UNLOADING_RATIO * q0 {
                self.beyond_dq_s[j] += dt;
                if self.beyond_dq_s[j] > self.sustain_s {
                    return Err(implausible(format!(
                        "ΔQ/Q0 above {MAX_UNLOADING_RATIO} over {EVALUATION_LENGTH_M} m ({:.1} ms), now Q {:.1} kN of {:.1} kN static",
                        self.beyond_dq_s[j] * 1e3,
                        w.q / 1e3,
                        q0 / 1e3
                    )));
                }
            } else {
                self.beyond_dq_s[j] = 0.0;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel_rail::WheelTruth;
    use nalgebra::Vector3;

    /// Runs `steps` steps of dt at 70 m/s with the left wheel of wheelset 0
    /// lifted for `off` out of every `period` steps; Q₀ 70 kN.
    fn run(off: usize, period: usize, steps: usize) -> Result<(), StopReason> {
        let dt = 1e-4;
        let mut e = Envelope::new(&[70e3, 70e3], 70.0);
        for i in 0..steps {
            let q = if i % period < off { 0.0 } else { 70e3 };
            let c = WheelsetContact {
                force: Vector3::zeros(),
                torque: Vector3::zeros(),
                wheels: [
                    WheelTruth {
                        q,
                        ..Default::default()
                    },
                    WheelTruth {
                        q: 70e3,
                        ..Default::default()
                    },
                ],
            };
            e.check(i as f64 * dt, dt, 0, &c)?;
        }
        Ok(())
    }

    #[test]
    fn repeated_short_lift_offs_end_the_run_and_a_flat_does_not() {
        // 20 ms off, 10 ms on (each lift-off shorter than the 50 ms continuous
        // limit): 67 % of the time off the rail.
        let e = run(200, 300, 20_000).unwrap_err();
        assert!(
            matches!(&e, StopReason::Implausible { what, .. } if what.contains("repeated lift-off")),
            "{e:?}"
        );
        // A wheel flat: 3 ms off per 38.6 ms revolution (8 %), for 2 s.
        run(30, 386, 20_000).unwrap();
        // 45 % off for 2 s: bouncing, but under the documented share.
        run(174, 386, 20_000).unwrap();
    }
}
