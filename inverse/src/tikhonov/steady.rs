//! `dp-steady`: the Tikhonov problem ([`super`]) with the steady-state gains
//! K∞ of the DARE ([`super::dare`]) for every step, still exact
//! (`docs/inverse.md §1.8` for the steady-state recursion).
//!
//! With frozen gains the vector recursions take the closed-loop form
//! `S_n = e_n + (C − DK)ᵀS_{n+1}`, `e_n = −2qz_n + 2Kᵀqf_n`, and
//! `z_{n+1} = (C − DK) z_n + D k_n`, so one n x n matrix–vector product per
//! step is sequential and the rest are batched products
//! ([`super::affine`], blocked in time, a fixed number of products whatever
//! the record length).
//!
//! [`steady_exact`] keeps the Riccati recursion at its fixed point with the
//! terminal value `zᵀR∞z + sᵀz`; the vector s that makes the optimum of that
//! modified problem the optimum of the true one (`2R∞z_N + s = 0`) follows
//! from one r x r linear system with the closed-loop Gramian (derivation at
//! [`steady_exact`]). The exact-tail-then-frozen variant
//! ([`super::riccati::backward`] with a [`super::riccati::SteadyTarget`])
//! serves σ and DAREs too inaccurate even for refinement. A DARE that is only
//! slightly off (weakly observed marginal modes) makes the sweep the exact
//! optimum of a slightly different problem; [`steady_refined`] then uses it
//! as the approximate inverse of iterative refinement with the true cost
//! gradient ([`cost_gradient`], the open-loop adjoint).
//!
//! Units: scaled variables ([`super`] § Units).

use nalgebra::{DMatrix, DVector};

use super::affine::{
    affine_end_mapped, affine_projected, affine_recursion_mapped, power_projected,
};
use super::dare::Dare;
use super::{CostTerms, Lq, Z1, fit_and_cost, psd_solve, symmetrize_into};
use crate::error::{InverseError, Result};
use crate::matmul::{gemm, mat, mat_mut};

/// Result of the exact steady sweep.
#[derive(Debug, Clone)]
pub(crate) struct SteadySweep {
    /// States z_n (nz x N) and forces f_n (m x N).
    pub zs: DMatrix<f64>,
    pub fs: DMatrix<f64>,
    /// Fitted scaled outputs Gz z_n + J f_n (p x N).
    pub fit: DMatrix<f64>,
    /// Cost terms of the trajectory.
    pub cost: CostTerms,
    /// Value function F_1(z_1) of the finite-horizon problem plus the prior.
    pub value: f64,
}

/// `Γ_T = Σ_{j<T} Aʲ S Aʲᵀ` and `Aᵀ` (T ≥ 0) by binary doubling,
/// `Γ_{a+b} = Γ_b + Aᵇ Γ_a Aᵇᵀ`, in buffers allocated before the loop (so the
/// allocation count does not depend on T).
fn gramian_and_power(a: &DMatrix<f64>, s: &DMatrix<f64>, t: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let r = a.nrows();
    let mut g_acc = DMatrix::<f64>::zeros(r, r);
    let mut p_acc = DMatrix::<f64>::identity(r, r);
    let mut g_b = s.clone();
    let mut p_b = a.clone();
    let mut tmp = DMatrix::<f64>::zeros(r, r);
    let mut tmp2 = DMatrix::<f64>::zeros(r, r);
    let mut rem = t;
    while rem > 0 {
        if rem & 1 == 1 {
            // Γ_{acc+b} = Γ_b + A^b Γ_acc A^bᵀ, A^{acc+b} = A^b A^acc
            gemm(mat_mut(&mut tmp), 1.0, mat(&p_b), mat(&g_acc), false);
            tmp2.copy_from(&g_b);
            gemm(
                mat_mut(&mut tmp2),
                1.0,
                mat(&tmp),
                mat(&p_b).transpose(),
                true,
            );
            symmetrize_into(&tmp2, &mut g_acc);
            gemm(mat_mut(&mut tmp), 1.0, mat(&p_b), mat(&p_acc), false);
            p_acc.copy_from(&tmp);
        }
        rem >>= 1;
        if rem > 0 {
            // Γ_{2b} = Γ_b + A^b Γ_b A^bᵀ, A^{2b} = A^b A^b
            gemm(mat_mut(&mut tmp), 1.0, mat(&p_b), mat(&g_b), false);
            tmp2.copy_from(&g_b);
            gemm(
                mat_mut(&mut tmp2),
                1.0,
                mat(&tmp),
                mat(&p_b).transpose(),
                true,
            );
            symmetrize_into(&tmp2, &mut g_b);
            gemm(mat_mut(&mut tmp), 1.0, mat(&p_b), mat(&p_b), false);
            p_b.copy_from(&tmp);
        }
    }
    (g_acc, p_acc)
}

/// Exact finite-horizon solution with the steady gains over the whole record
/// (`dp-steady`; no time-varying gains, so no exact tail).
///
/// **Idea (terminal correction by superposition).** With the terminal value
/// `F'_N(z) = zᵀR∞z + sᵀz` instead of `F_N ≡ 0`, the Riccati recursion stays
/// at its fixed point R∞ for every step, so the gains are exactly K∞ and the
/// sweep is the frozen-gain vector recursion `S'_n = e_n + AclᵀS'_{n+1}`,
/// `S'_N = s`, `z_{n+1} = Acl z_n + D k_n`. The modified cost is the true
/// cost plus `g(z_N) = z_NᵀR∞z_N + sᵀz_N`; its minimizer is the true one iff
/// `∇g(z_N) = 2R∞z_N + s = 0` at the returned end state (first-order
/// condition; the true cost is strictly convex in the forces). The sweep is
/// affine in s: `S'_n = S_n(0) + (Aclᵀ)^{N−n}s`, hence
/// `z_N(s) = z_N(0) − ½Γ_N s` with the closed-loop Gramian
/// `Γ_N = Σ_{j<N} Aclʲ D W∞⁻¹ Dᵀ Aclʲᵀ`, and the condition is the linear
/// system `(I − R∞Γ_N) s = −2R∞ z_N(0)`. Its solution lies in range(R∞) =
/// span Uo, so it is solved in those coordinates:
/// `(I − Ro Γo) s_o = −2 Ro Uoᵀz_N(0)`, `Γo = Σ_{j<N} Aoʲ So Aoʲᵀ`,
/// `So = UoᵀD W∞⁻¹ DᵀUo`, `s = Uo s_o`. The same algebra gives the
/// finite-horizon `R_1 = R∞ − Uo Aoᵀᴺ Ro (I − Γo Ro)⁻¹ Aoᴺ Uoᵀ`, which is the
/// closed-form solution of the Riccati difference equation
/// `X_n = Aclᵀ X_{n+1} (I + D W∞⁻¹ Dᵀ X_{n+1})⁻¹ Acl` for `X = R − R∞` from
/// `X_N = −R∞` (the linear-fractional / Lyapunov form of the Riccati difference
/// equation). The derivation above is self-contained; the tests check the
/// result against `dp` (to 1e-9 on a slow, lightly observed mode, where the
/// exact gains converge only after the whole record) and, through `dp`,
/// against the dense batch solution.
///
/// Cost: two blocked n x n recursions over the record (S backward, storing
/// only DᵀS; z forward), two r x r ones (the end value Uoᵀz_N(0), half a
/// recursion, and the projected powers DᵀUo Aoᵀʲ s_o), batched products and
/// O(r³ log N) for Γo and Aoᴺ by doubling: O(N n²) in all, no exact step.
/// Numerically it is at least as accurate as the exact recursion: on the
/// free-free 2-DOF model of tests/dp.rs (rigid-body mode unobservable from
/// accelerations) against the dense batch solution, 2.3e-13 / 9.8e-13 for
/// N = 1500 / 3000, where `dp` drifts to 8.6e-12 / 2.1e-10.
pub(crate) fn steady_exact(lq: &Lq, dare: &Dare) -> Result<SteadySweep> {
    steady_sweep(lq, dare, true)
}

/// [`steady_exact`]; without `with_fit` the fit and the cost terms are left
/// empty (corrections of [`steady_refined`] need only z and f).
fn steady_sweep(lq: &Lq, dare: &Dare, with_fit: bool) -> Result<SteadySweep> {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let r = dare.uo.ncols();
    // S(0) backward in reversed time t = N − 1 − n: X_{t+1} = AclᵀX_t + e_{N−1−t},
    // X_0 = S_N = 0, so X_t = S_{N−t}; e_n = −2qz_n + 2K∞ᵀqf_n
    let mut erev = DMatrix::<f64>::zeros(nz, nn);
    let mut qfrev = DMatrix::<f64>::zeros(m, nn);
    for t in 0..nn {
        let src = nn - 1 - t;
        erev.column_mut(t).axpy(-2.0, &lq.qz.column(src), 0.0);
        qfrev.column_mut(t).copy_from(&lq.qf.column(src));
    }
    gemm(
        mat_mut(&mut erev),
        2.0,
        mat(&dare.k).transpose(),
        mat(&qfrev),
        true,
    );
    // only DᵀS_{n+1}(0) = (Dᵀ X)[:, N−1−n] and S_0(0) are needed
    let (dts, s0_first) = affine_projected(&dare.aclt, &erev, &DVector::zeros(nz), &lq.dt);
    drop(erev);
    // b_n(0) = qf_n − ½DᵀS_{n+1}(0), k_n(0) = W∞⁻¹ b_n(0)
    let mut b = lq.qf.clone();
    for n in 0..nn {
        b.column_mut(n).axpy(-0.5, &dts.column(nn - 1 - n), 1.0);
    }
    let mut kv = DMatrix::<f64>::zeros(m, nn);
    gemm(mat_mut(&mut kv), 1.0, mat(&dare.winv), mat(&b), false);
    // reduced closed loop: Γo, Aoᴺ, and the end value Uoᵀz_N(0) from z_1 = 0
    let uod = dare.uo.transpose() * &lq.d; // r x m
    let so = &uod * &dare.winv * uod.transpose();
    let (gam, aon) = gramian_and_power(&dare.ao, &so, nn);
    let zo_end0 = affine_end_mapped(&dare.ao, &uod, &kv, &DVector::zeros(r));
    let lhs = DMatrix::<f64>::identity(r, r) - &dare.ro * &gam;
    let lu = lhs.lu();
    let singular = || InverseError::Invalid {
        field: "dp-steady".into(),
        reason: "I − R∞Γ_N is singular (terminal correction of the steady sweep)".into(),
    };
    // With no cost-observable direction (r = 0: the cost sees no state, e.g.
    // outputs that are pure feedthrough) R∞ = 0 and the terminal condition
    // holds with s = 0; nalgebra's LU does not take 0 x 0 systems.
    let solve_s = |zo: &DVector<f64>| -> Result<DVector<f64>> {
        if r == 0 {
            return Ok(DVector::zeros(0));
        }
        lu.solve(&(&dare.ro * zo * -2.0)).ok_or_else(singular)
    };
    // initial state
    let (z1, prior) = match &lq.z1 {
        Z1::Given(z) => (z.clone(), 0.0),
        Z1::Free { mean, info } => {
            // finite-horizon R_1 and S_1 (module doc of this function): S_1 is
            // the costate at step 1 of the solution from z_1 = 0
            let y = if r == 0 {
                DMatrix::zeros(0, 0)
            } else {
                lu.solve(&dare.ro).ok_or_else(singular)? // (I − RoΓ)⁻¹Ro
            };
            let x1o = aon.transpose() * y * &aon;
            let x1 = &dare.uo * x1o * dare.uo.transpose();
            let r1 = &dare.r - x1;
            let r1 = 0.5 * (&r1 + r1.transpose());
            let so0 = solve_s(&zo_end0)?;
            let s1 = &s0_first + &dare.uo * (aon.transpose() * so0);
            let h = &r1 + info;
            let rhs = info * mean - &s1 * 0.5;
            let (z, _) = psd_solve(&h, &rhs);
            let dz = &z - mean;
            let prior = dz.dot(&(info * &dz));
            (z, prior)
        }
    };
    // terminal correction for this z_1: Uoᵀz_N(0) = zo_end0 + Aoᴺ Uoᵀ z_1
    let zo_end = &zo_end0 + &aon * (dare.uo.transpose() * &z1);
    let s_o = solve_s(&zo_end)?;
    // v_j = Aoᵀʲ s_o; S'_{n+1} = S_{n+1}(0) + Uo v_{N−1−n}
    let (dv, v_end) = power_projected(&dare.ao.transpose(), &s_o, nn, &uod.transpose());
    for n in 0..nn {
        b.column_mut(n).axpy(-0.5, &dv.column(nn - 1 - n), 1.0);
    }
    gemm(mat_mut(&mut kv), 1.0, mat(&dare.winv), mat(&b), false);
    // modified value F'_1(z_1) = z_1ᵀR∞z_1 + z_1ᵀS'_1 + Σ_n (c_n − k_n·b_n)
    let s1p = &s0_first + &dare.uo * v_end;
    let qp = lq.cc.iter().sum::<f64>() - kv.component_mul(&b).sum();
    let fp = z1.dot(&(&dare.r * &z1)) + z1.dot(&s1p) + qp;
    drop(b);
    // forward: z_{n+1} = Acl z_n + D k_n, f_n = k_n − K∞ z_n
    let xf = affine_recursion_mapped(&dare.acl, &lq.d, &kv, &z1);
    let z_end = xf.column(nn).into_owned();
    let zs = xf.resize_horizontally(nn, 0.0);
    let mut fs = kv;
    gemm(mat_mut(&mut fs), -1.0, mat(&dare.k), mat(&zs), true);
    // true value: F_1 = F'_1 − g(z_N), g(z) = zᵀR∞z + sᵀz
    let s_full = &dare.uo * &s_o;
    let value = fp - z_end.dot(&(&dare.r * &z_end)) - s_full.dot(&z_end) + prior;
    let (fit, cost) = if with_fit {
        fit_and_cost(lq, &zs, &fs, prior)
    } else {
        (DMatrix::zeros(0, 0), CostTerms::default())
    };
    Ok(SteadySweep {
        zs,
        fs,
        fit,
        cost,
        value,
    })
}

/// Gradient of the cost at the trajectory (zs, fs) (`zs` consistent with
/// `fs` through the dynamics): `∂E/∂f_n = 2(Qff f_n + Qfz z_n − qf_n) +
/// Dᵀp_{n+1}` with the open-loop adjoint `p_n = 2(Qzz z_n + Qzf f_n − qz_n) +
/// Cᵀp_{n+1}`, `p_N = 0` (the transpose of the forward map), and `∂E/∂z_1 =
/// p_1` plus the prior's `2 P0⁻¹(z_1 − mean)` for a free initial state.
/// Blocked like [`affine_recursion`]. Returns (m x N, nz).
pub(crate) fn cost_gradient(
    lq: &Lq,
    zs: &DMatrix<f64>,
    fs: &DMatrix<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let mut e = lq.qz.clone();
    e.scale_mut(2.0);
    gemm(mat_mut(&mut e), -2.0, mat(&lq.qzz), mat(zs), true);
    gemm(mat_mut(&mut e), -2.0, mat(&lq.qzf), mat(fs), true);
    let mut erev = DMatrix::<f64>::zeros(nz, nn);
    for t in 0..nn {
        erev.column_mut(t).axpy(-1.0, &e.column(nn - 1 - t), 0.0);
    }
    drop(e);
    let (dtp, p1) = affine_projected(&lq.ct, &erev, &DVector::zeros(nz), &lq.dt);
    drop(erev);
    let mut g = lq.qf.clone();
    g.scale_mut(2.0);
    gemm(mat_mut(&mut g), -2.0, mat(&lq.qff), mat(fs), true);
    gemm(mat_mut(&mut g), -2.0, mat(&lq.qfz), mat(zs), true);
    g.neg_mut();
    for n in 0..nn {
        g.column_mut(n).axpy(1.0, &dtp.column(nn - 1 - n), 1.0);
    }
    let _ = m;
    let mut gz = p1;
    if let Z1::Free { mean, info } = &lq.z1 {
        gz += info * (zs.column(0) - mean) * 2.0;
    }
    (g, gz)
}

/// Largest DARE residual / invariance defect ([`Dare`]) for which
/// [`steady_refined`] tries iterative refinement (above it the steady gains
/// are too far from a fixed point for the refinement to contract: on the
/// paper27 L-curve grid without dummies every λ with a residual ≥ 2.5e-7
/// failed to contract, every one ≤ 4e-8 converged).
pub(crate) const REFINE_TOL: f64 = 1e-7;
/// Relative force correction below which a correction that no longer
/// shrinks (by at least half per step) is taken as rounding noise and
/// [`steady_refined`] accepts the result.
pub(crate) const REFINE_FLOOR: f64 = 1e-7;
/// Iterative-refinement steps of [`steady_refined`] always taken (the
/// contraction is ≈ 1e-4 per step on `paper27` without dummies, so two steps
/// reach the rounding floor from the plain sweep's ≈ 1e-5; a fixed count also
/// keeps the work independent of the record length).
const REFINE_MIN_STEPS: usize = 2;
/// Iterative-refinement steps of [`steady_refined`] at most.
const REFINE_STEPS: usize = 8;
/// Relative force change max|Δf|/max|f| of the last refinement step below
/// which [`steady_refined`] accepts the result.
pub(crate) const REFINE_ACCEPT: f64 = 1e-8;

/// `dp-steady` with a DARE solution that fails [`DARE_TOL`] (weakly observed
/// marginal modes, see [`DARE_TOL`]): the terminal-corrected steady sweep
/// ([`steady_exact`]) is then the exact optimum of a slightly different
/// problem (stage weight Qzz − (ℛ(R) − R), and the small leak of the split
/// subspace), so it is used as the approximate inverse of classical iterative
/// refinement (Wilkinson; Higham, "Accuracy and Stability of Numerical
/// Algorithms", 2nd ed., ch. 12): with the gradient g of the TRUE cost at the
/// current solution ([`cost_gradient`]), one more sweep on the problem with
/// data terms qf = −g/2 (all other data zero, z_1 = 0) gives the Newton
/// correction for the approximate Hessian; the fixed point is the stationary
/// point of the true cost. Given initial state only. Returns `None` for a
/// free initial state, when the DARE is too inaccurate ([`REFINE_TOL`]) or
/// when the corrections do not
/// fall below [`REFINE_ACCEPT`] within [`REFINE_STEPS`] steps (then the caller
/// falls back to exact gains). The value function is returned as the optimal
/// cost (they are equal at the optimum).
pub(crate) fn steady_refined(lq: &Lq, dare: &Dare) -> Result<Option<SteadySweep>> {
    if dare.usable() {
        return steady_exact(lq, dare).map(Some);
    }
    // free initial state: the correction of z_1 goes through the sweep's
    // closed-form R_1, which is not accurate enough in the flat directions of
    // the cost (on the 2-DOF chain of the tests the refinement stalled with a
    // z_1 gradient of 1e-4 and forces 7e-4 from dp); exact gains instead
    if matches!(lq.z1, Z1::Free { .. })
        || !(dare.residual <= REFINE_TOL && dare.invariance <= REFINE_TOL)
    {
        return Ok(None);
    }
    let mut sw = steady_sweep(lq, dare, false)?;
    let mut corr = lq.clone();
    corr.qz.fill(0.0);
    corr.cc.iter_mut().for_each(|c| *c = 0.0);
    corr.z1 = Z1::Given(DVector::zeros(lq.nz));
    let mut last_change = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..REFINE_STEPS {
        let (g, _) = cost_gradient(lq, &sw.zs, &sw.fs);
        corr.qf.copy_from(&g);
        corr.qf.scale_mut(-0.5);
        let dsw = steady_sweep(&corr, dare, false)?;
        let change = dsw.fs.amax() / sw.fs.amax().max(f64::MIN_POSITIVE);
        sw.fs += &dsw.fs;
        sw.zs += &dsw.zs;
        // corrections that no longer shrink are rounding noise of the
        // gradient (at most REFINE_FLOOR relative): the solution is at the
        // accuracy floor of the cost's first-order condition
        let stagnant = change >= 0.5 * last_change && change <= REFINE_FLOOR;
        let prev_change = last_change;
        last_change = change;
        steps += 1;
        if change >= 0.5 * prev_change && change > REFINE_FLOOR {
            // not contracting: exact gains instead
            return Ok(None);
        }
        if steps >= REFINE_MIN_STEPS && (change <= REFINE_ACCEPT || stagnant) {
            let (fit, cost) = fit_and_cost(lq, &sw.zs, &sw.fs, 0.0);
            return Ok(Some(SteadySweep {
                value: cost.total,
                zs: sw.zs,
                fs: sw.fs,
                fit,
                cost,
            }));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::super::dare::{DARE_TOL, dare_from_ro, steady_dare};
    use super::super::riccati::{backward, forward, initial_state};
    use super::*;
    use crate::problem::Problem;

    /// Γ_T and Aᵀ by doubling equal the direct sums for T = 0, 1, 5, 64, 1000.
    #[test]
    fn gramian_doubling_equals_the_direct_sum() {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.2, 0.0, -0.1, 0.95, 0.05, 0.0, 0.0, 0.99]);
        let s = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.1, 0.5, 1.0, 0.0, 0.1, 0.0, 0.3]);
        for t in [0usize, 1, 5, 64, 1000] {
            let (g, p) = gramian_and_power(&a, &s, t);
            let mut gd = DMatrix::<f64>::zeros(3, 3);
            let mut pk = DMatrix::<f64>::identity(3, 3);
            for _ in 0..t {
                gd += &pk * &s * pk.transpose();
                pk = &a * &pk;
            }
            assert!(
                (&g - &gd).amax() <= 1e-12 * gd.amax().max(1.0),
                "T = {t}: Γ"
            );
            assert!((&p - &pk).amax() <= 1e-12, "T = {t}: Aᵀ");
        }
    }

    /// A 2-DOF chain (1200 kg and 2500 kg, 1 MN/m and 10 kN s/m between them,
    /// ground spring 2 kN/m under mass 1), unknown force on mass 1, both
    /// accelerations measured (feedthrough), sampled at 1 kHz, with a seeded
    /// pseudo-random force and 5 % noise; λ2 small.
    fn chain_lq(n: usize, free: bool) -> Lq {
        use crate::discretize::{Hold, discretize};
        use crate::model::ContinuousModel;
        use crate::problem::{InitialState, Weights};
        let (m1, m2, k0, k1, c1) = (1200.0, 2500.0, 2e3, 1e6, 1e4);
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0,
                0.0,
                1.0,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                -(k0 + k1) / m1,
                k1 / m1,
                -c1 / m1,
                c1 / m1, //
                k1 / m2,
                -k1 / m2,
                c1 / m2,
                -c1 / m2,
            ],
        );
        let b = DMatrix::from_column_slice(4, 1, &[0.0, 0.0, 1.0 / m1, 0.0]);
        let g = a.rows(2, 2).into_owned();
        let j = b.rows(2, 2).into_owned();
        let d = discretize(
            &ContinuousModel::unnamed(a, b, g, j).unwrap(),
            1e-3,
            Hold::Zoh,
        )
        .unwrap();
        let mut state = 99u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let f = DMatrix::from_fn(1, n, |_, c| 1e4 * (0.013 * c as f64).sin() + 2e3 * next());
        let (_, y0) = d
            .simulate(&DVector::zeros(4), &f, &DMatrix::zeros(0, n))
            .unwrap();
        let y = y0.map(|v| v + 0.05 * next());
        let w = Weights::from_noise_std(&[0.05, 0.05], &[1e-10]).unwrap();
        let init = if free {
            InitialState::Free {
                mean: DVector::zeros(4),
                information: DMatrix::from_diagonal(&DVector::from_vec(vec![1e6, 1e6, 1e2, 1e2])),
            }
        } else {
            InitialState::Given(DVector::zeros(4))
        };
        let pr = Problem::new(d, y, DMatrix::zeros(0, n), w, init).unwrap();
        Lq::from_problem(&pr).unwrap()
    }

    fn dp_solution(lq: &Lq) -> (DMatrix<f64>, DMatrix<f64>, f64) {
        let bw = backward(lq, false, None).unwrap();
        let (z1, _, prior) = initial_state(lq, &bw);
        let (zs, fs, _) = forward(lq, &bw, &z1, prior).unwrap();
        (zs, fs, prior)
    }

    fn prior_of(lq: &Lq, z1: &DVector<f64>) -> f64 {
        match &lq.z1 {
            Z1::Given(_) => 0.0,
            Z1::Free { mean, info } => (z1 - mean).dot(&(info * (z1 - mean))),
        }
    }

    /// The adjoint gradient equals central differences of the total cost
    /// (exact for a quadratic up to rounding), for the forces and, with a free
    /// initial state, for z_1; and it vanishes at the `dp` optimum.
    #[test]
    fn cost_gradient_equals_central_differences() {
        for free in [false, true] {
            let lq = chain_lq(60, free);
            let (zs_opt, fs_opt, _) = dp_solution(&lq);
            // a non-optimal trajectory: the optimum plus a smooth perturbation
            let fs = fs_opt.map(|v| 1.3 * v + 50.0);
            let z1 = zs_opt.column(0) + DVector::from_vec(vec![1e-4, -2e-4, 3e-3, 1e-3]);
            let simulate = |z1: &DVector<f64>, fs: &DMatrix<f64>| {
                let mut zs = DMatrix::zeros(lq.nz, lq.n_steps);
                let mut z = z1.clone();
                for n in 0..lq.n_steps {
                    zs.set_column(n, &z);
                    z = &lq.c * &z + &lq.d * fs.column(n);
                }
                zs
            };
            let cost = |z1: &DVector<f64>, fs: &DMatrix<f64>| {
                let zs = simulate(z1, fs);
                fit_and_cost(&lq, &zs, fs, prior_of(&lq, z1)).1.total
            };
            let z1 = if free {
                z1
            } else {
                zs_opt.column(0).into_owned()
            };
            let (g, gz) = cost_gradient(&lq, &simulate(&z1, &fs), &fs);
            let scale = g.amax();
            let mut err: f64 = 0.0;
            for n in [0, 7, 30, 59] {
                let h = 1e-3 * fs.amax();
                let (mut fp, mut fm) = (fs.clone(), fs.clone());
                fp[(0, n)] += h;
                fm[(0, n)] -= h;
                let fd = (cost(&z1, &fp) - cost(&z1, &fm)) / (2.0 * h);
                err = err.max((fd - g[(0, n)]).abs() / scale);
            }
            assert!(err < 1e-6, "force gradient vs central differences: {err:e}");
            if free {
                for i in 0..4 {
                    let h = 1e-6 * (1.0 + z1[i].abs());
                    let (mut zp, mut zm) = (z1.clone(), z1.clone());
                    zp[i] += h;
                    zm[i] -= h;
                    let fd = (cost(&zp, &fs) - cost(&zm, &fs)) / (2.0 * h);
                    let e = (fd - gz[i]).abs() / gz.amax();
                    assert!(e < 1e-5, "z1 gradient {i}: {fd} vs {} ({e:e})", gz[i]);
                }
            }
            // stationarity of the dp optimum
            let (g0, gz0) = cost_gradient(&lq, &zs_opt, &fs_opt);
            let rel = g0.amax() / scale;
            assert!(rel < 1e-8, "gradient at the dp optimum {rel:e}");
            if free {
                assert!(gz0.amax() / gz.amax() < 1e-8, "z1 gradient at the optimum");
            }
        }
    }

    /// With a DARE solution perturbed by 3e-8 relative (residual far above
    /// DARE_TOL), the plain steady sweep misses `dp` by ~4e-4, and the
    /// iteratively refined one ([`steady_refined`]) recovers it to 1e-9 (given
    /// x0; with a free x0 the refinement declines and the caller uses exact
    /// gains).
    #[test]
    fn refined_steady_sweep_recovers_dp_from_an_inaccurate_dare() {
        for free in [false, true] {
            let lq = chain_lq(3000, free);
            let (_, fdp, _) = dp_solution(&lq);
            let dare = steady_dare(&lq).unwrap();
            let nr = dare.ro.nrows();
            let pert = DMatrix::from_fn(nr, nr, |i, j| {
                ((i + 2 * j) as f64 * 0.7).sin() + ((j + 2 * i) as f64 * 0.7).sin()
            });
            let ro = &dare.ro + pert * (3e-8 * dare.ro.norm());
            let bad = dare_from_ro(&lq, dare.uo.clone(), ro).unwrap();
            assert!(
                bad.residual > 1e3 * DARE_TOL && bad.residual <= REFINE_TOL,
                "residual {:e}",
                bad.residual
            );
            let refined = steady_refined(&lq, &bad).unwrap();
            if free {
                assert!(refined.is_none(), "free x0: exact gains");
                continue;
            }
            let refined = refined.expect("refinement converges");
            let plain = steady_exact(&lq, &bad).unwrap();
            let e_plain = (&plain.fs - &fdp).amax() / fdp.amax();
            let e_ref = (&refined.fs - &fdp).amax() / fdp.amax();
            eprintln!(
                "residual {:e}: plain sweep vs dp {e_plain:e}, refined {e_ref:e}",
                bad.residual
            );
            assert!(e_plain > 1e-5, "the perturbation must matter: {e_plain:e}");
            assert!(e_ref < 1e-9, "refined {e_ref:e}");
            // the cost terms are those of the refined trajectory
            let (_, c) = fit_and_cost(&lq, &refined.zs, &refined.fs, 0.0);
            assert!((c.total - refined.cost.total).abs() <= 1e-12 * c.total);
        }
    }
}
