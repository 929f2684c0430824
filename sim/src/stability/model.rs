//! The lateral equations of the whole vehicle running at speed V on straight,
//! perfect track, linearised about the centred position: suspension M, C, K of
//! `vehicle-models` (every element with its attachment points, yaw dampers
//! with series stiffness as first-order states) reduced to the lateral
//! coordinates, plus the wheel/rail terms of [`super::linearisation`]. The
//! derivation of every term is in the module doc of [`super`].

use nalgebra::{Complex, DMatrix, DVector, Matrix3, Vector3};
use vehicle_models::Vehicle;
use vehicle_models::assembly::{Support, TrackSupport, assemble};
use vehicle_models::dofs::DofSet;
use vehicle_models::frames::{Coord, STANDARD_GRAVITY};
use vehicle_models::schema::{BodyKind, Element};
use vehicle_models::statics::static_equilibrium;

use super::linearisation::WheelsetLinearisation;
use crate::sim_error::{SimError, SimResult};

/// One eigenvalue of the running vehicle with its mode description.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue s = re + i·im (im ≥ 0: one of each conjugate pair), 1/s.
    pub eigenvalue: Complex<f64>,
    /// Damped frequency im/(2π), Hz.
    pub frequency_hz: f64,
    /// Damping ratio ζ = −re/|s|.
    pub damping_ratio: f64,
    /// DOFs with the largest share of the mode's kinetic energy (Σ M_ii |v_i|²),
    /// largest first, with their shares (at most three, shares ≥ 5 %).
    pub dominant: Vec<(String, f64)>,
    /// Every body's share of that kinetic energy (the sum over its DOFs),
    /// largest first; empty for a pure series-damper mode.
    pub body_shares: Vec<(String, f64)>,
}

impl Mode {
    /// Name of the most dominant DOF.
    pub fn dominant_dof(&self) -> &str {
        self.dominant.first().map_or("", |d| d.0.as_str())
    }
}

/// A series damper (yaw damper with its series stiffness) in the lateral coordinates.
#[derive(Debug, Clone)]
struct SeriesElement {
    /// Deflection per reduced coordinate, D T.
    row: DVector<f64>,
    /// Generalized force per unit element force, T_Lᵀ Dᵀ (= `row` but where
    /// the element acts on a wheelset with contact-chain terms).
    force_row: DVector<f64>,
    stiffness: f64,
    damping: f64,
}

/// The running vehicle's lateral model, with its speed-dependent parts kept
/// apart: M q̈ + (C_s + C_c/V + V·G) q̇ + (K_s + K_c) q + Σ Dᵀk_s(Dq − s) = 0,
/// ṡ = (k_s/c)(Dq − s).
#[derive(Debug, Clone)]
pub struct RunningModel {
    /// Names of the lateral DOFs (`cb_y`, `bf1_yaw`, `ws1_y`, …).
    pub dof_names: Vec<String>,
    /// Name of the body of each lateral DOF (`cb`, `bf1`, `ws1`, …).
    pub dof_bodies: Vec<String>,
    /// Mass matrix (reduced), kg and kg·m².
    pub m: DMatrix<f64>,
    /// Suspension damping (reduced).
    pub c_suspension: DMatrix<f64>,
    /// Suspension stiffness plus the gravitational stiffness of the wheelsets.
    pub k_suspension: DMatrix<f64>,
    /// Creep stiffness (independent of V).
    pub k_creep: DMatrix<f64>,
    /// Creep damping times V (the creep damping is this over V).
    pub c_creep_v: DMatrix<f64>,
    /// Gyroscopic matrix per unit V (wheelset spin Ω = V/r₀).
    pub gyro_per_v: DMatrix<f64>,
    series: Vec<SeriesElement>,
}

fn lateral_coords(kind: BodyKind) -> &'static [Coord] {
    match kind {
        BodyKind::Fixed => &[],
        BodyKind::Wheelset => &[Coord::Y, Coord::Yaw],
        _ => &[Coord::Y, Coord::Roll, Coord::Yaw],
    }
}

impl RunningModel {
    /// Builds the model of `vehicle` with the contact linearisation `contact[k]`
    /// of wheelset k (front first; one entry is used for all wheelsets).
    ///
    /// Errors: no wheelsets; a lateral coordinate without restraint (a zero
    /// stiffness of the lateral DOFs with every wheelset held by the track);
    /// an asymmetric vehicle whose lateral and vertical motions couple.
    pub fn new(vehicle: &Vehicle, contact: &[WheelsetLinearisation]) -> SimResult<RunningModel> {
        let wheelsets = vehicle.wheelsets();
        if wheelsets.is_empty() {
            return Err(SimError::Model(format!(
                "vehicle {:?} has no wheelsets: the linear stability analysis needs wheel/rail contact",
                vehicle.name
            )));
        }
        if contact.is_empty() || (contact.len() != 1 && contact.len() != wheelsets.len()) {
            return Err(SimError::Model(format!(
                "{} contact linearisations for {} wheelsets (expected 1 or {})",
                contact.len(),
                wheelsets.len(),
                wheelsets.len()
            )));
        }
        for c in contact {
            c.validate()?;
        }
        let lin = |k: usize| &contact[if contact.len() == 1 { 0 } else { k }];
        let free = assemble(vehicle, DofSet::Full, Support::Free)?;
        let dofs = &free.dofs;
        let nf = dofs.len();
        // Reduced coordinates and the map T (full = T · reduced).
        let mut names = Vec::new();
        let mut bodies = Vec::new();
        let mut cols: Vec<DVector<f64>> = Vec::new();
        // The map of generalized forces, T_L: T, except that with contact-chain
        // terms a roll moment on a wheelset reaches its y and ψ equations with
        // the elastic contact's roll-moment map (κ_y, κ_ψ) instead of the rigid
        // constraint's (σ, 0) (super::contact_chain); reduced = T_Lᵀ(full)T.
        let mut cols_l: Vec<DVector<f64>> = Vec::new();
        let mut lateral_full = vec![false; nf];
        let mut ws_index = Vec::new(); // (wheelset number, body, reduced y, reduced yaw)
        for (bi, b) in vehicle.bodies.iter().enumerate() {
            let ws_no = wheelsets.iter().position(|&w| w == bi);
            for &c in lateral_coords(b.kind) {
                let i = dofs.index_of(bi, c).ok_or_else(|| {
                    SimError::Model(format!("body {:?} lacks its {} DOF", b.name, c.name()))
                })?;
                lateral_full[i] = true;
                let mut col = DVector::zeros(nf);
                col[i] = 1.0;
                let mut col_l = col.clone();
                if let Some(k) = ws_no {
                    let ir = dofs.index_of(bi, Coord::Roll).ok_or_else(|| {
                        SimError::Model(format!("wheelset {:?} lacks its roll DOF", b.name))
                    })?;
                    let kappa = lin(k).wheel_rail.map(|w| w.roll_moment_map);
                    if c == Coord::Y {
                        // Wheelset roll follows the lateral shift on its contact.
                        lateral_full[ir] = true;
                        col[ir] = lin(k).roll_slope;
                        col_l[ir] = kappa.map_or(col[ir], |m| m[0]);
                    } else if let Some(m) = kappa {
                        col_l[ir] = m[1];
                    }
                }
                names.push(format!("{}_{}", b.name, c.name()));
                bodies.push(b.name.clone());
                cols.push(col);
                cols_l.push(col_l);
            }
            if let Some(k) = ws_no {
                let n = names.len();
                ws_index.push((k, bi, n - 2, n - 1));
            }
        }
        let t = DMatrix::from_columns(&cols);
        check_symmetry(&free.k, &free.c, &lateral_full, &free.dofs)?;
        check_restraint(vehicle, &t, &names)?;
        let t_l = DMatrix::from_columns(&cols_l);
        let project = |a: &DMatrix<f64>| t_l.transpose() * a * &t;
        let m = project(&free.m);
        let c_s = project(&free.c);
        let mut k_s = project(&(&free.k + preload_geometric_stiffness(vehicle, dofs)?));
        let nr = names.len();
        let mut k_c = DMatrix::zeros(nf, nf);
        let mut c_c = DMatrix::zeros(nf, nf);
        let mut gyro = DMatrix::zeros(nf, nf);
        for &(k, bi, iy_r, _) in &ws_index {
            let l = lin(k);
            let b = &vehicle.bodies[bi];
            let inertia = b.inertia.unwrap_or([0.0; 3]);
            let idx = |c: Coord| dofs.index_of(bi, c).expect("wheelset DOFs checked above");
            let (iy, iroll, iyaw) = (idx(Coord::Y), idx(Coord::Roll), idx(Coord::Yaw));
            let r0 = l.rolling_radius;
            // Gyroscopic coupling of the spinning wheelset (Ω = V/r0 about +y):
            // I_x φ̈ − I_y Ω ψ̇ = M_x, I_z ψ̈ + I_y Ω φ̇ = M_z.
            gyro[(iroll, iyaw)] -= inertia[1] / r0;
            gyro[(iyaw, iroll)] += inertia[1] / r0;
            if let Some(wr) = &l.wheel_rail {
                // Terms of the simulator's contact chain, already in the reduced
                // (y, ψ) coordinates (roll slaved with l.roll_slope): placed on
                // the full y and yaw entries only, so that T_Lᵀ(·)T returns
                // them unchanged (super::contact_chain).
                let ij = [iy, iyaw];
                for (r, &i) in ij.iter().enumerate() {
                    for (c, &j) in ij.iter().enumerate() {
                        k_c[(i, j)] += wr.stiffness[r][c];
                        c_c[(i, j)] += wr.damping_times_speed[r][c];
                    }
                }
                continue;
            }
            let rot = dofs.rotation_jacobian(bi);
            for side in [1.0f64, -1.0] {
                let delta = side * l.contact_angle;
                let (sd, cd) = delta.sin_cos();
                let yc = side * l.contact_half_span;
                let p = Vector3::new(0.0, yc, -r0);
                let jp = dofs.point_jacobian(bi, &p);
                let tx = Vector3::new(1.0, 0.0, 0.0);
                let ty = Vector3::new(0.0, cd, sd);
                let nn = Vector3::new(0.0, -sd, cd);
                // Generalized force per unit (F_x, F_y, M_z): n × 3.
                let mut basis = DMatrix::zeros(nf, 3);
                basis.set_column(
                    0,
                    &(jp.transpose() * DVector::from_column_slice(tx.as_slice())),
                );
                basis.set_column(
                    1,
                    &(jp.transpose() * DVector::from_column_slice(ty.as_slice())),
                );
                basis.set_column(
                    2,
                    &(rot.transpose() * DVector::from_column_slice(nn.as_slice())),
                );
                // Creepages: displacement part E (3 × n) and V × velocity part G.
                let mut e = DMatrix::zeros(3, nf);
                let mut g = DMatrix::zeros(3, nf);
                // ξ = −(dr/dy) y / r0 − y_c ψ̇ / V
                e[(0, iy)] = -side * l.conicity / r0;
                g[(0, iyaw)] = -yc;
                // η = (ẏ + r0 φ̇ − V ψ) / (V cos δ)
                e[(1, iyaw)] = -1.0 / cd;
                g[(1, iy)] = 1.0 / cd;
                g[(1, iroll)] = r0 / cd;
                // φ = cos δ (ψ̇ / V − (ε y − φ_roll) / r0)
                e[(2, iy)] = -cd * l.contact_angle_slope / r0;
                e[(2, iroll)] = cd / r0;
                g[(2, iyaw)] = cd;
                // Mirror the left-wheel creep slopes: S J S, S = diag(1, side, side).
                let s = [1.0, side, side];
                let jac = DMatrix::from_fn(3, 3, |i, j| s[i] * l.creep_jacobian[i][j] * s[j]);
                let bj = &basis * jac;
                k_c -= &bj * e;
                c_c -= &bj * g;
            }
            // Gravitational stiffness W z'' on the wheelset's lateral shift.
            k_s[(iy_r, iy_r)] += l.axle_load * l.centre_height_curvature;
        }
        let series = free
            .series_dampers
            .iter()
            .filter(|s| s.damping > 0.0)
            .map(|s| SeriesElement {
                row: t.transpose() * &s.row,
                force_row: t_l.transpose() * &s.row,
                stiffness: s.series_stiffness,
                damping: s.damping,
            })
            .collect();
        let model = RunningModel {
            dof_names: names,
            dof_bodies: bodies,
            m,
            c_suspension: c_s,
            k_suspension: k_s,
            k_creep: project(&k_c),
            c_creep_v: project(&c_c),
            gyro_per_v: project(&gyro),
            series,
        };
        debug_assert_eq!(model.m.nrows(), nr);
        Ok(model)
    }

    /// Number of lateral DOFs.
    pub fn n_dofs(&self) -> usize {
        self.dof_names.len()
    }

    /// Number of states: 2 × DOFs + one per series damper.
    pub fn n_states(&self) -> usize {
        2 * self.n_dofs() + self.series.len()
    }

    /// The state matrix A(V) of ẋ = A x, x = (q, q̇, s), for speed V > 0 (m/s).
    pub fn state_matrix(&self, speed_mps: f64) -> SimResult<DMatrix<f64>> {
        if !(speed_mps.is_finite() && speed_mps > 0.0) {
            return Err(SimError::invalid(
                "stability",
                "speed",
                format!("{speed_mps} m/s: expected a finite speed > 0"),
            ));
        }
        let n = self.n_dofs();
        let ns = self.series.len();
        let mut k = &self.k_suspension + &self.k_creep;
        let c = &self.c_suspension + &self.c_creep_v / speed_mps + &self.gyro_per_v * speed_mps;
        for s in &self.series {
            k += s.stiffness * &s.force_row * s.row.transpose();
        }
        let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || self.m[(i, j)] == 0.0));
        let minv = if diagonal {
            DMatrix::from_diagonal(&self.m.diagonal().map(|v| 1.0 / v))
        } else {
            // Contact-chain roll-moment maps couple the wheelset's y and ψ
            // inertia slightly (κ_ψ σ I_x).
            self.m
                .clone()
                .try_inverse()
                .ok_or_else(|| SimError::Model("the reduced mass matrix is singular".to_string()))?
        };
        let mut a = DMatrix::zeros(2 * n + ns, 2 * n + ns);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * k));
        a.view_mut((n, n), (n, n)).copy_from(&(-&minv * c));
        for (j, s) in self.series.iter().enumerate() {
            let col = &minv * &s.force_row * s.stiffness;
            a.view_mut((n, 2 * n + j), (n, 1)).copy_from(&col);
            let rate = s.stiffness / s.damping;
            let r = s.row.transpose() * rate;
            a.view_mut((2 * n + j, 0), (1, n)).copy_from(&r);
            a[(2 * n + j, 2 * n + j)] = -rate;
        }
        Ok(a)
    }

    /// Eigenvalues of A(V) (all of them, conjugates included).
    pub fn eigenvalues(&self, speed_mps: f64) -> SimResult<Vec<Complex<f64>>> {
        let a = self.state_matrix(speed_mps)?;
        let finite =
            |ev: &DVector<Complex<f64>>| ev.iter().all(|z| z.re.is_finite() && z.im.is_finite());
        let mut ev = a.complex_eigenvalues();
        if !finite(&ev) {
            // nalgebra's Schur iteration has no balancing and can fail on the
            // widely scaled A(V) (wheelset creep terms ≈ 1e7 beside car-body
            // terms ≈ 1); retry on the balanced matrix (same eigenvalues).
            ev = balanced(a).complex_eigenvalues();
        }
        if !finite(&ev) {
            return Err(SimError::Model(format!(
                "the eigenvalue solver failed at {speed_mps} m/s (non-finite eigenvalue)"
            )));
        }
        Ok(ev.iter().copied().collect())
    }

    /// Largest real part of the eigenvalues at V, 1/s (negative: stable).
    pub fn max_real_part(&self, speed_mps: f64) -> SimResult<f64> {
        Ok(self
            .eigenvalues(speed_mps)?
            .iter()
            .fold(f64::NEG_INFINITY, |m, z| m.max(z.re)))
    }

    /// The modes at V (one per conjugate pair and every real eigenvalue), sorted
    /// by frequency then real part; each with its damping and dominant DOFs.
    pub fn modes(&self, speed_mps: f64) -> SimResult<Vec<Mode>> {
        let a = self.state_matrix(speed_mps)?;
        let ev = self.eigenvalues(speed_mps)?;
        let mut out = Vec::new();
        for z in ev {
            if z.im < 0.0 {
                continue;
            }
            out.push(self.describe(&a, z)?);
        }
        out.sort_by(|x, y| {
            (x.frequency_hz, x.eigenvalue.re)
                .partial_cmp(&(y.frequency_hz, y.eigenvalue.re))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Ok(out)
    }

    /// The least-damped mode (largest real part) at V.
    pub fn least_damped(&self, speed_mps: f64) -> SimResult<Mode> {
        let modes = self.modes(speed_mps)?;
        modes
            .into_iter()
            .max_by(|x, y| {
                x.eigenvalue
                    .re
                    .partial_cmp(&y.eigenvalue.re)
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .ok_or_else(|| SimError::Model("the model has no modes".into()))
    }

    /// Mode description of eigenvalue `z` of `a`: eigenvector by two steps of
    /// inverse iteration with a shift 1e-9·|z| off the eigenvalue.
    fn describe(&self, a: &DMatrix<f64>, z: Complex<f64>) -> SimResult<Mode> {
        let n = a.nrows();
        let shift = z + Complex::new(1e-9 * (1.0 + z.norm()), 1e-9 * (1.0 + z.norm()));
        let ac = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(a[(i, j)], 0.0)
                - if i == j {
                    shift
                } else {
                    Complex::new(0.0, 0.0)
                }
        });
        let lu = ac.lu();
        let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
        for _ in 0..3 {
            let w = lu.solve(&v).ok_or_else(|| {
                SimError::Model(format!("singular shifted matrix for eigenvalue {z}"))
            })?;
            let norm = w.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(SimError::Model(format!(
                    "no eigenvector found for eigenvalue {z}"
                )));
            }
            v = w / Complex::new(norm, 0.0);
        }
        let nd = self.n_dofs();
        let energy: Vec<f64> = (0..nd).map(|i| self.m[(i, i)] * v[i].norm_sqr()).collect();
        let total: f64 = energy.iter().sum();
        let mut order: Vec<usize> = (0..nd).collect();
        order.sort_by(|&i, &j| {
            energy[j]
                .partial_cmp(&energy[i])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut body_shares: Vec<(String, f64)> = Vec::new();
        if total > 0.0 {
            for (i, body) in self.dof_bodies.iter().enumerate() {
                match body_shares.iter_mut().find(|(n, _)| n == body) {
                    Some(b) => b.1 += energy[i] / total,
                    None => body_shares.push((body.clone(), energy[i] / total)),
                }
            }
            body_shares.sort_by(|a, b| b.1.partial_cmp(&a.1).unwrap_or(std::cmp::Ordering::Equal));
        }
        let dominant = if total > 0.0 {
            order
                .iter()
                .take(3)
                .map(|&i| (self.dof_names[i].clone(), energy[i] / total))
                .filter(|(_, s)| *s >= 0.05)
                .collect()
        } else {
            // A pure series-damper (internal) mode: no DOF moves.
            vec![("series_damper".to_string(), 1.0)]
        };
        let mag = z.norm();
        Ok(Mode {
            eigenvalue: z,
            frequency_hz: z.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -z.re / mag } else { 0.0 },
            dominant,
            body_shares,
        })
    }
}

/// `a` balanced by a diagonal similarity D⁻¹ a D with powers of two (exact
/// in floating point), so that each row and column have comparable norms
/// (Osborne 1960; Parlett & Reinsch, "Balancing a matrix for calculation of
/// eigenvalues and eigenvectors", Numer. Math. 13, 1969): the eigenvalues are
/// those of `a`, the Schur iteration better conditioned.
fn balanced(mut a: DMatrix<f64>) -> DMatrix<f64> {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / RADIX {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            while c > r * RADIX {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            // Scale only when it reduces the row+column norm noticeably.
            if (c + r) / f < 0.95 * s {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    a
}

/// Geometric stiffness of the static forces that the suspension elements and
/// dead loads carry in the loaded reference state (module doc of [`super`]):
/// a constant (track-frame) force F₀ at body point r gives the body the
/// rotational stiffness (F₀·r) I − r F₀ᵀ (from τ = (R r) × F₀ ≈ (r + θ × r) × F₀),
/// e.g. −F·h in roll for a weight F carried at a height h above the body's CG.
/// The simulator applies these preloads the same way (along track axes at the
/// rotated attachment points, `sim::multibody::force_elements`).
fn preload_geometric_stiffness(
    vehicle: &Vehicle,
    dofs: &vehicle_models::dofs::DofMap,
) -> SimResult<DMatrix<f64>> {
    let held = assemble(
        vehicle,
        DofSet::Full,
        Support::Track(TrackSupport::default()),
    )?;
    let st = static_equilibrium(&held, STANDARD_GRAVITY)?;
    let n = dofs.len();
    let mut k = DMatrix::zeros(n, n);
    let mut add = |body: usize, r: Vector3<f64>, f: Vector3<f64>| {
        let block = Matrix3::identity() * f.dot(&r) - r * f.transpose();
        let rot = [Coord::Roll, Coord::Pitch, Coord::Yaw].map(|c| dofs.index_of(body, c));
        for (i, ri) in rot.iter().enumerate() {
            for (j, rj) in rot.iter().enumerate() {
                if let (Some(a), Some(b)) = (ri, rj) {
                    k[(*a, *b)] += block[(i, j)];
                }
            }
        }
    };
    for e in &vehicle.elements {
        let (Element::SpringDamper { stiffness, .. }, Some((pa, pb))) = (e, e.points()) else {
            continue;
        };
        let (na, nb) = e.bodies();
        let (ia, ib) = (
            vehicle
                .body_index(na)
                .expect("element bodies are checked on load"),
            vehicle
                .body_index(nb)
                .expect("element bodies are checked on load"),
        );
        let (ra, rb) = (Vector3::from(pa), Vector3::from(pb));
        let d = dofs.point_jacobian(ib, &rb) - dofs.point_jacobian(ia, &ra);
        let u = &d * &st.q;
        // Force on body b (on a: the opposite).
        let fb = -Vector3::new(
            stiffness[0] * u[0],
            stiffness[1] * u[1],
            stiffness[2] * u[2],
        );
        add(ib, rb, fb);
        add(ia, ra, -fb);
    }
    for dl in &vehicle.dead_loads {
        let bi = vehicle
            .body_index(&dl.body)
            .expect("dead-load bodies are checked on load");
        add(
            bi,
            Vector3::from(dl.at),
            Vector3::new(0.0, 0.0, -dl.mass * STANDARD_GRAVITY),
        );
    }
    Ok(k)
}

/// Lateral and vertical–longitudinal motions must decouple (left–right symmetry).
fn check_symmetry(
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
    lateral: &[bool],
    dofs: &vehicle_models::dofs::DofMap,
) -> SimResult<()> {
    for (name, a) in [("stiffness", k), ("damping", c)] {
        let scale = a.amax().max(f64::MIN_POSITIVE);
        for i in 0..lateral.len() {
            for j in 0..lateral.len() {
                if lateral[i] && !lateral[j] && a[(i, j)].abs() > 1e-9 * scale {
                    return Err(SimError::Model(format!(
                        "the suspension {name} couples the lateral DOF {} with {} ({:.3e}): \
                         the lateral stability model needs a left-right symmetric vehicle",
                        dofs.dofs[i].name,
                        dofs.dofs[j].name,
                        a[(i, j)]
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Every lateral coordinate must be restrained once the wheelsets are held
/// laterally and longitudinally by the track (as the creep forces hold them).
fn check_restraint(vehicle: &Vehicle, t: &DMatrix<f64>, names: &[String]) -> SimResult<()> {
    let held = assemble(
        vehicle,
        DofSet::Full,
        Support::Track(TrackSupport::default()),
    )?;
    // A yaw damper with series stiffness restrains nothing statically: K only.
    let mut k = t.transpose() * &held.k * t;
    let m = t.transpose() * &held.m * t;
    let n = k.nrows();
    let sc = m.diagonal().map(|v| 1.0 / v.sqrt());
    for i in 0..n {
        for j in 0..n {
            k[(i, j)] *= sc[i] * sc[j];
        }
    }
    let eig = k.clone().symmetric_eigen();
    let max = eig.eigenvalues.amax();
    for (i, &l) in eig.eigenvalues.iter().enumerate() {
        if l.abs() <= 1e-9 * max {
            let v = eig.eigenvectors.column(i);
            let worst = v.iamax();
            return Err(SimError::Model(format!(
                "vehicle {:?} has no lateral restraint of {}: its suspension gives it no lateral, roll or yaw stiffness \
                 (a free lateral motion), so there is no running equilibrium to analyse",
                vehicle.name, names[worst]
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Balancing is a similarity: the eigenvalues of a badly scaled matrix with
    /// known eigenvalues (S⁻¹ U S, U upper triangular with diagonal 1…4,
    /// S = diag(1, 1e4, 1e-4, 1e8)) are kept, and the row/column norms evened.
    #[test]
    fn balancing_keeps_the_eigenvalues_and_evens_the_norms() {
        let u = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 2.0, 3.0, 4.0, 0.0, 2.0, 5.0, 6.0, 0.0, 0.0, 3.0, 7.0, 0.0, 0.0, 0.0, 4.0,
            ],
        );
        let sc = [1.0, 1e4, 1e-4, 1e8];
        let a = DMatrix::from_fn(4, 4, |i, j| u[(i, j)] * sc[j] / sc[i]);
        let b = balanced(a.clone());
        let mut ev: Vec<f64> = b.complex_eigenvalues().iter().map(|z| z.re).collect();
        ev.sort_by(|x, y| x.partial_cmp(y).unwrap());
        for (k, e) in ev.iter().enumerate() {
            assert!((e - (k + 1) as f64).abs() < 1e-9, "{ev:?}");
        }
        let spread = |m: &DMatrix<f64>| {
            let norms: Vec<f64> = (0..4)
                .map(|i| m.row(i).abs().sum() + m.column(i).abs().sum())
                .collect();
            norms.iter().cloned().fold(0.0, f64::max)
                / norms.iter().cloned().fold(f64::INFINITY, f64::min)
        };
        assert!(
            spread(&b) < 1e-3 * spread(&a),
            "{} vs {}",
            spread(&b),
            spread(&a)
        );
    }
}
