//! The vehicle on a designed line ([`track_data::line`]): one track-following
//! frame F that moves along the line with the vehicle, and the local track
//! frame W under each wheelset, in which its contact is evaluated.
//!
//! # Frames
//! At distance s the track frame T(s) has its origin on the track centre line
//! at rail level, P(s) = (x(s), y(s), z(s)) (plan and elevation), and the
//! attitude R(s) = R_z(θ)·R_y(−γ)·R_x(−φ): heading θ(s), grade angle
//! γ = atan i(s), cant angle φ = asin(h/e) (the cant turns the track plane about
//! the centre line, ±h/2 at the rails; φ > 0 leans it to the left, towards a
//! left-hand curve's centre). Per unit s it turns at
//! ω_s = κ·R_xᵀ(−φ)R_yᵀ(−γ)e_z − γ′·R_xᵀ(−φ)e_y − φ′·e_x (its own axes), so a frame
//! moving at V has the angular velocity Ω = V·ω_s, the angular acceleration
//! Ω̇ = V²·dω_s/ds and its origin the acceleration a_O = V²·(ω_s × e_x), whose
//! lateral part is the centripetal V²κ·cos φ. Gravity in T is g_T = Rᵀ(0, 0, −g).
//!
//! # Why one moving frame for the vehicle
//! rapier integrates every body in F = T(s_F(t)), s_F = s₀ + V·t at the
//! simulation's origin (x = 0 of the bodies' design positions). In F the bodies
//! move little and slowly, as on straight track, and the suspension elements
//! (written in one Cartesian frame) need no change: a bogie on a curve simply
//! sits off the car body's axis and turned against it, as the curve makes it.
//! F is not inertial, so each body of mass m, inertia I (F axes), CG r and
//! velocity v in F gets the d'Alembert loads
//!   F′ = m·(g_T − a_O − Ω̇×r − Ω×(Ω×r) − 2Ω×v) − m·(0, 0, −g)   (rapier adds the last),
//!   M′ = −I·Ω̇ − ω×(IΩ) + I(ω×Ω) − Ω×(Iω) − Ω×(IΩ),
//! the rigid-body equations d/dt(I(ω+Ω)) + Ω×I(ω+Ω) = M written for the relative
//! angular velocity ω that rapier integrates (Goldstein, *Classical Mechanics*,
//! 3rd ed., §4.10, equations of motion in a rotating frame). For a wheelset
//! spinning at ω_y on a curve M′ holds the gyroscopic roll moment I_y·ω_y·Vκ.
//!
//! # Contact in the wheelset's own track frame
//! F is a Cartesian frame, while the rails follow the line: under a wheelset at
//! x_w in F the track centre line lies at d = R_Fᵀ(P(s_w) − P(s_F)) with the
//! attitude R_rel = R_Fᵀ·R(s_w) (about κx_w²/2 off F's axis and turned by κx_w).
//! The wheelset's state is therefore taken into W = T(s_w) (s_w from s_F + x_w
//! with one Newton step on the plan), where the rails are straight and level as
//! the contact geometry expects: position R_relᵀ(r − d), velocity
//! R_relᵀ(V e_x + Ω×r + v) − V e_x (the absolute velocity less the frame's own
//! rolling speed, so that the wheel's material velocity against the world-fixed
//! rail is exact), angular velocity R_relᵀ(ω + Ω) (absolute: the yaw rate
//! ψ̇_frame = Vκ enters the longitudinal and spin creepages, the term that makes a
//! wheelset roll outwards to y ≈ r₀b₀/(λR)), attitude R_relᵀ·q. The twist of the
//! rails along a cant ramp enters as the rails' vertical surface rate
//! ∓V·b₀·φ′ (left/right), the convention of [`crate::wheel_rail`]. The contact
//! force and moment come back to F by R_rel; the truth (Q, Y, creepages) stays in
//! W, the track plane under the wheelset; its yaw in W is the angle of attack.
//!
//! Left out: the longitudinal component of gravity on a grade (the bodies' x
//! is held by the constant-speed mechanism of [`crate::multibody`]), and the
//! sensors' frame acceleration (the accelerometer outputs are those of F).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use track_data::line::Line;

use crate::multibody::BodyState;

/// The frame T(s) and its motion at speed V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackFrame {
    /// Distance along the line, m.
    pub s: f64,
    /// Attitude R(s): T axes → world axes.
    pub rotation: Matrix3<f64>,
    /// Origin P(s) in world axes, m.
    pub origin: Vector3<f64>,
    /// Angular velocity Ω (T axes), rad/s.
    pub omega: Vector3<f64>,
    /// Angular acceleration Ω̇ (T axes), rad/s².
    pub omega_dot: Vector3<f64>,
    /// Acceleration of the origin (T axes), m/s².
    pub accel: Vector3<f64>,
    /// Gravity (T axes), m/s².
    pub gravity: Vector3<f64>,
}

/// A line, the speed along it and the line position of the simulation's origin at t = 0.
#[derive(Debug, Clone)]
pub struct LineFollowing {
    /// The layout.
    pub line: Line,
    /// Speed V, m/s.
    pub speed: f64,
    /// s of F's origin at t = 0, m.
    pub s_origin0: f64,
    /// g, m/s².
    pub g: f64,
}

/// Step of the central difference of ω_s, m.
const DS: f64 = 0.25;

impl LineFollowing {
    /// Attitude R(s) and origin P(s) of the track frame at s.
    pub fn pose(&self, s: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let l = &self.line;
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), l.heading(s))
            * Rotation3::from_axis_angle(&Vector3::y_axis(), -l.grade(s).atan())
            * Rotation3::from_axis_angle(&Vector3::x_axis(), -l.cant_angle(s));
        let [x, y] = l.plan(s);
        (*r.matrix(), Vector3::new(x, y, l.elevation(s)))
    }

    /// ω_s(s): the turn of T per unit s, T axes, rad/m.
    pub fn turn_rate(&self, s: f64) -> Vector3<f64> {
        let l = &self.line;
        let (phi, i) = (l.cant_angle(s), l.grade(s));
        let cx = Rotation3::from_axis_angle(&Vector3::x_axis(), -phi);
        let cy = Rotation3::from_axis_angle(&Vector3::y_axis(), -i.atan());
        let gamma_rate = l.grade_rate(s) / (1.0 + i * i);
        l.curvature(s) * (cx.inverse() * (cy.inverse() * Vector3::z()))
            - gamma_rate * (cx.inverse() * Vector3::y())
            - l.cant_angle_rate(s) * Vector3::x()
    }

    /// The frame at s with its motion at the speed V.
    pub fn frame(&self, s: f64) -> TrackFrame {
        let (rotation, origin) = self.pose(s);
        let v = self.speed;
        let w = self.turn_rate(s);
        let dw = (self.turn_rate(s + DS) - self.turn_rate(s - DS)) / (2.0 * DS);
        TrackFrame {
            s,
            rotation,
            origin,
            omega: v * w,
            omega_dot: v * v * dw,
            accel: v * v * w.cross(&Vector3::x()),
            gravity: rotation.transpose() * Vector3::new(0.0, 0.0, -self.g),
        }
    }

    /// s of F's origin at time t.
    pub fn s_origin(&self, t: f64) -> f64 {
        self.s_origin0 + self.speed * t
    }

    /// The track frame W under a point at F-position x (s from s_F + x with one
    /// Newton step so that W's origin lies abeam of it) and its pose in F:
    /// (W, R_rel: W axes → F axes, d: W's origin in F).
    pub fn local(&self, f: &TrackFrame, x: f64) -> (TrackFrame, Matrix3<f64>, Vector3<f64>) {
        let rt = f.rotation.transpose();
        let (r0, p0) = self.pose(f.s + x);
        let d0 = rt * (p0 - f.origin);
        let tangent_x = (rt * r0 * Vector3::x()).x;
        let s_w = f.s + x + (x - d0.x) / tangent_x;
        let w = self.frame(s_w);
        let r_rel = rt * w.rotation;
        let d = rt * (w.origin - f.origin);
        (w, r_rel, d)
    }

    /// The d'Alembert force and moment (F axes) on a body of `mass` and principal
    /// `inertia` (body axes) in `state` (F), less rapier's own gravity (module docs).
    pub fn inertial_loads(
        &self,
        f: &TrackFrame,
        mass: f64,
        inertia: [f64; 3],
        state: &BodyState,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (r, v, w) = (state.position, state.velocity, state.angular_velocity);
        let (om, od) = (f.omega, f.omega_dot);
        let field =
            f.gravity - f.accel - od.cross(&r) - om.cross(&om.cross(&r)) - 2.0 * om.cross(&v);
        let force = mass * (field - Vector3::new(0.0, 0.0, -self.g));
        let q = state.rotation.to_rotation_matrix();
        let i =
            q.matrix() * Matrix3::from_diagonal(&Vector3::from(inertia)) * q.matrix().transpose();
        let torque = -(i * od) - w.cross(&(i * om)) + i * w.cross(&om)
            - om.cross(&(i * w))
            - om.cross(&(i * om));
        (force, torque)
    }

    /// A body state of F in W: position, absolute velocity less V·e_x, absolute
    /// angular velocity, attitude (module docs).
    pub fn state_in_local(
        &self,
        f: &TrackFrame,
        r_rel: &Matrix3<f64>,
        d: &Vector3<f64>,
        s: &BodyState,
    ) -> BodyState {
        let rt = r_rel.transpose();
        let v_abs = self.speed * Vector3::x() + f.omega.cross(&s.position) + s.velocity;
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rt));
        BodyState {
            position: rt * (s.position - d),
            rotation: q * s.rotation,
            velocity: rt * v_abs - self.speed * Vector3::x(),
            angular_velocity: rt * (s.angular_velocity + f.omega),
        }
    }

    /// Where a body with design position `reference` (F axes, on straight
    /// track) sits when it follows the line at time zero, resting in F: on the
    /// track frame under it, turned with it.
    pub fn design_pose(
        &self,
        f: &TrackFrame,
        reference: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        let (_, r_rel, d) = self.local(f, reference.x);
        (
            d + r_rel * Vector3::new(0.0, reference.y, reference.z),
            r_rel,
        )
    }

    /// Equilibrium cant E = e·sin(atan(V²κ/g)) (signed like κ), m.
    pub fn equilibrium_cant(&self, s: f64) -> f64 {
        let k = self.line.curvature(s);
        self.line.rail_centres_m * (self.speed * self.speed * k / self.g).atan().sin()
    }

    /// Unbalanced lateral acceleration in the track plane, V²κ·cos φ − g·sin φ
    /// (+ towards the left), m/s².
    pub fn unbalanced_lateral(&self, s: f64) -> f64 {
        let phi = self.line.cant_angle(s);
        self.speed * self.speed * self.line.curvature(s) * phi.cos() - self.g * phi.sin()
    }
}

/// A wheelset taken into its own track frame W ([`LineFollowing::wheelset`]).
#[derive(Debug, Clone, Copy)]
pub struct LocalWheelset {
    /// Its state in W.
    pub state: BodyState,
    /// Its axle-box frame in W.
    pub frame: crate::multibody::FrameKinematics,
    /// W axes → F axes.
    pub r_rel: Matrix3<f64>,
    /// Vertical surface rate of the left and right rail from the cant twist, m/s.
    pub twist_vz: [f64; 2],
    /// Yaw of the wheelset against the track tangent under it, rad.
    pub angle_of_attack: f64,
}

impl LineFollowing {
    /// The wheelset in `state` (F) in the track frame under it.
    pub fn wheelset(&self, f: &TrackFrame, state: &BodyState) -> LocalWheelset {
        let (w, r_rel, d) = self.local(f, state.position.x);
        let local = self.state_in_local(f, &r_rel, &d, state);
        let frame = crate::multibody::FrameKinematics::axle_box(&local);
        let b0 = 0.5 * self.line.rail_centres_m;
        let rate = self.speed * b0 * self.line.cant_angle_rate(w.s);
        LocalWheelset {
            state: local,
            frame,
            r_rel,
            twist_vz: [-rate, rate],
            angle_of_attack: frame.roll_yaw().1,
        }
    }
}
