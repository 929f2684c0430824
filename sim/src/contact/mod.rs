//! Wheel/rail contact mechanics: geometry → normal contact → creepages →
//! creep forces, as pure functions (no rapier).
//!
//! * [`hertz`]: Hertz ellipse from the relative curvatures (exact elliptic
//!   integrals), approach–load law, maximum pressure, contact damping option;
//! * [`non_hertzian`]: exact elastic half-space normal contact for
//!   non-Hertzian (wide, near-conformal) patches, load → approach;
//! * [`kalker`]: Kalker's linear creep coefficients (Table E.3) with CONTACT's
//!   interpolation rule;
//! * [`creep`]: creep-force laws (linear Kalker, Shen–Hedrick–Elkins, Polach
//!   1999/2005, FASTSIM) behind one [`creep::CreepModel`] switch;
//! * [`creepage`]: creepages from the velocities at the contact point;
//! * [`geometry`]: contact points of a wheelset on two rails, rigid-contact
//!   tables, and the online evaluation per time step;
//! * [`conicity`]: EN 15302 equivalent conicity (Annex B, non-linear Δr method);
//! * [`table_import`]: external contact-geometry tables (CSV, units in the
//!   header), validated, spline-interpolated.
//!
//! # Frames and signs
//!
//! Track frame: x forward, **y lateral positive to the left**, z up; roll
//! positive = left side up; the left wheel is at +y. Profiles live in their
//! own frames (`track_data::profile`: y towards the field side, z up).
//!
//! Contact frame at each contact point: **n** the rail's outward surface
//! normal (pointing into the wheel), **t_x** the rolling direction (track x
//! projected onto the tangent plane), **t_y = n × t_x**. The contact angle δ
//! is the rotation of n from the track z axis about the track x axis
//! (n = (0, −sin δ, cos δ) for zero yaw): positive on the left wheel's tread
//! and negative on the right one. Creepages are velocities of the wheel
//! material relative to the rail material at the contact point, over the
//! rolling speed; forces are those exerted **by the rail on the wheel**, so
//! F_x = −G c² C11 ξ in the linear range. These are the conventions of
//! CONTACT (Vollebregt), whose track frame (y right, z down) is ours turned
//! 180° about x: angles about x agree, lateral coordinates change sign.

pub mod conicity;
pub mod creep;
pub mod creepage;
pub mod elliptic;
pub mod geometry;
pub mod hertz;
pub mod kalker;
pub mod non_hertzian;
pub mod table_import;
