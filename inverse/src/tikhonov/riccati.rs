//! The exact dynamic-programming passes of the Tikhonov problem
//! ([`super`]): backward Riccati-type recursion (gains K_n, offsets k_n,
//! optional W_n⁻¹ for the covariance pass), the optimal or given initial
//! state, and the forward pass (`docs/inverse.md §1.3–1.4`; Trujillo & Busby
//! 1997, "Practical Inverse Analysis in Engineering", ch. 1).
//!
//! The optimal free initial state minimizes `F_1(z) + (z − z̄)ᵀP0⁻¹(z − z̄)`:
//! `(R_1 + P0⁻¹) z_1 = P0⁻¹z̄ − ½S_1` (minimum-norm solution when singular,
//! e.g. rigid-body displacement unobservable from accelerations,
//! `docs/inverse.md §1.3`). With a [`SteadyTarget`] (`dp-steady` with an
//! exact tail) the backward pass freezes the gains once they have converged
//! and the forward pass runs the frozen-gain steps through
//! [`super::affine::affine_recursion`].
//!
//! # Storage of the exact pass (`dp`): checkpoints
//! The forward pass and the covariance pass need K_n, W_n⁻¹ and k_n of every
//! step in forward order; stored, they are (m·nz + m² + m)·N values, 6.8 kB
//! per sample for the 58-state, 12-force `paper27` twin (49 GB for an hour at
//! 2 kHz). The exact pass stores instead the state of the recursion,
//! (R_{hi}, S_{hi}) (nz² + nz values), at the end `hi` of every block of B
//! steps; [`Gains`] recomputes a block's K_n, W_n⁻¹, k_n (n = hi − 1 … lo) from
//! its checkpoint with the same step function ([`Step::step`]), the same
//! operations in the same order, so the recomputed values are the stored
//! ones bit for bit and the solution is that of the whole-record recursion
//! exactly. With B = ⌈√(N·(nz² + nz)/(m·nz + m² + m))⌉ ([`checkpoint_block`])
//! the checkpoints and one block's gains take about 2·√(N·(nz² + nz)·(m·nz +
//! m² + m)) values: 73 MB for the hour above. The price is the matrix part of
//! the recursion once more: with σ the forward and covariance passes run in
//! one sweep over the recomputed blocks
//! ([`super::covariance::forward_and_covariance`]). `docs/inverse.md §1.8`;
//! Griewank & Walther 2000, "Algorithm 799: revolve", ACM TOMS 26(1):19–45,
//! for checkpointing of reversed recursions (one level of checkpoints here:
//! memory O(√N) for twice the backward work). The gains do not reach a
//! bit-exact fixed point on the `paper27` twin (their step-to-step change
//! stalls at a rounding floor of ~1e-14), so freezing them would not give the
//! exact recursion's result.
//!
//! Units: scaled variables ([`super`] § Units).

use nalgebra::{Cholesky, DMatrix, DMatrixView, DVector, Dyn};

use super::affine::affine_recursion;
use super::{CostTerms, Lq, Z1, psd_solve, symmetrize_into, trajectory_cost_z};
use crate::error::{InverseError, Result};
use crate::matmul::{gemm, mat, mat_mut};
use crate::progress::{self, Pass};

/// Frozen (converged) gains of `dp-steady`.
#[derive(Debug, Clone)]
pub(crate) struct SteadyGains {
    pub r: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub winv: DMatrix<f64>,
    pub chol: Cholesky<f64, Dyn>,
    /// Closed loop C − D K and its transpose.
    pub acl: DMatrix<f64>,
    pub aclt: DMatrix<f64>,
}

impl SteadyGains {
    fn new(lq: &Lq, r: DMatrix<f64>, k: DMatrix<f64>, chol: Cholesky<f64, Dyn>) -> Self {
        let acl = &lq.c - &lq.d * &k;
        let aclt = acl.transpose();
        Self {
            r,
            k,
            winv: chol.inverse(),
            chol,
            acl,
            aclt,
        }
    }
}

/// Result of the backward pass.
#[derive(Debug, Clone)]
pub(crate) struct Backward {
    /// Steps n < switch use the steady gains.
    pub switch: usize,
    /// K_n (m x nz, column-major) for n = N−1, N−2, …, switch (reverse order);
    /// empty with checkpoints.
    pub gains: Vec<f64>,
    /// W_n⁻¹ (m x m) in the same order, when requested (not with checkpoints).
    pub winv: Option<Vec<f64>>,
    /// k_n (m x N; 0 columns with checkpoints).
    pub kvec: DMatrix<f64>,
    pub steady: Option<SteadyGains>,
    /// The exact pass's checkpoints (module doc, "Storage"), when it stores
    /// no gains.
    pub checkpoints: Option<Checkpoints>,
    pub r1: DMatrix<f64>,
    pub s1: DVector<f64>,
    pub q1: f64,
}

/// (R_hi, S_hi) at the end hi = min((j + 1)·block, N) of every block j of the
/// exact pass.
#[derive(Debug, Clone)]
pub(crate) struct Checkpoints {
    /// Steps per block.
    pub block: usize,
    /// R_hi of block j at offset j·nz² (column-major).
    pub r: Vec<f64>,
    /// S_hi of block j at offset j·nz.
    pub s: Vec<f64>,
}

impl Backward {
    /// K_n from the stored gains (not with checkpoints: [`Gains`]).
    fn gain<'a>(&'a self, lq: &Lq, n: usize) -> DMatrixView<'a, f64> {
        if n < self.switch {
            self.steady.as_ref().expect("steady gains").k.as_view()
        } else {
            let sz = lq.m * lq.nz;
            let i = lq.n_steps - 1 - n;
            DMatrixView::from_slice(&self.gains[i * sz..(i + 1) * sz], lq.m, lq.nz)
        }
    }
    /// W_n⁻¹ from the stored gains (not with checkpoints: [`Gains`]).
    fn winv<'a>(&'a self, lq: &Lq, n: usize) -> Option<DMatrixView<'a, f64>> {
        if n < self.switch {
            Some(self.steady.as_ref()?.winv.as_view())
        } else {
            let sz = lq.m * lq.m;
            let i = lq.n_steps - 1 - n;
            self.winv
                .as_ref()
                .map(|w| DMatrixView::from_slice(&w[i * sz..(i + 1) * sz], lq.m, lq.m))
        }
    }
    /// Number of steps solved with the exact (time-varying) gains.
    pub fn exact_steps(&self, lq: &Lq) -> usize {
        lq.n_steps - self.switch
    }
}

/// Steps per checkpoint block for N steps (module doc, "Storage"): the B
/// that minimizes checkpoints (nz² + nz)·N/B plus one block's gains
/// (m·nz + m² + m)·B.
pub(crate) fn checkpoint_block(nn: usize, nz: usize, m: usize) -> usize {
    let per_ckpt = (nz * nz + nz) as f64;
    let per_step = (m * nz + m * m + m).max(1) as f64;
    ((nn as f64 * per_ckpt / per_step).sqrt().ceil() as usize).clamp(1, nn.max(1))
}

/// The buffers of one exact step of the recursion and its state
/// (R_{n+1}, S_{n+1}, q_{n+1} before [`Step::step`], R_n, S_n, q_n after).
struct Step {
    r: DMatrix<f64>,
    rnew: DMatrix<f64>,
    e: DMatrix<f64>,
    re: DMatrix<f64>,
    /// [C D]ᵀR_{n+1}[C D] of the last step.
    pm: DMatrix<f64>,
    s: DVector<f64>,
    snew: DVector<f64>,
    q: f64,
    w: DMatrix<f64>,
    sig_t: DMatrix<f64>,
    sig: DMatrix<f64>,
    /// K_n of the last step.
    kt: DMatrix<f64>,
    b: DVector<f64>,
    /// k_n of the last step.
    kv: DVector<f64>,
    wi: DMatrix<f64>,
    /// W_n⁻¹ of the last step (symmetrized).
    wsym: DMatrix<f64>,
}

impl Step {
    /// The state R = 0, S = 0, q = 0 (after the last step, F_{N+1} ≡ 0).
    fn new(lq: &Lq) -> Self {
        let (nz, m) = (lq.nz, lq.m);
        let mut e = DMatrix::<f64>::zeros(nz, nz + m);
        e.columns_mut(0, nz).copy_from(&lq.c);
        e.columns_mut(nz, m).copy_from(&lq.d);
        Self {
            r: DMatrix::zeros(nz, nz),
            rnew: DMatrix::zeros(nz, nz),
            e,
            re: DMatrix::zeros(nz, nz + m),
            pm: DMatrix::zeros(nz + m, nz + m),
            s: DVector::zeros(nz),
            snew: DVector::zeros(nz),
            q: 0.0,
            w: DMatrix::zeros(m, m),
            sig_t: DMatrix::zeros(m, nz),
            sig: DMatrix::zeros(nz, m),
            kt: DMatrix::zeros(m, nz),
            b: DVector::zeros(m),
            kv: DVector::zeros(m),
            wi: DMatrix::zeros(m, m),
            wsym: DMatrix::zeros(m, m),
        }
    }

    /// One step n of the recursion ([`super`] module doc), in place.
    fn step(&mut self, lq: &Lq, n: usize) -> Result<()> {
        let (nz, m) = (lq.nz, lq.m);
        // [C D]ᵀ R [C D] = [[CᵀRC, CᵀRD], [DᵀRC, DᵀRD]] in two products (fewer,
        // larger products than the five separate ones)
        // (faer products, src/matmul.rs: no allocation per call)
        gemm(
            mat_mut(&mut self.re),
            1.0,
            mat(&self.r),
            mat(&self.e),
            false,
        );
        gemm(
            mat_mut(&mut self.pm),
            1.0,
            mat(&self.e).transpose(),
            mat(&self.re),
            false,
        );
        self.w.copy_from(&self.pm.view((nz, nz), (m, m)));
        self.w += &lq.qff;
        self.sig_t.copy_from(&self.pm.view((nz, 0), (m, nz)));
        self.sig_t += &lq.qfz;
        self.b.copy_from(&lq.qf.column(n));
        self.b.gemv(-0.5, &lq.dt, &self.s, 1.0);
        let chol = Cholesky::new(std::mem::replace(&mut self.w, DMatrix::zeros(0, 0))).ok_or_else(
            || InverseError::NotPositiveDefinite {
                what: "W_n = Qff + DᵀR_{n+1}D (force weight λ2 too small for the chosen sensors?)"
                    .into(),
                at: format!(" at step {n}"),
            },
        )?;
        // W⁻¹ by m Cholesky solves, then K = W⁻¹Σᵀ as one product: nalgebra's
        // triangular solve runs column by column, and solving for the nz
        // columns of Σᵀ directly took a fifth of the step (perf, paper27)
        self.wi.fill_with_identity();
        chol.solve_mut(&mut self.wi);
        symmetrize_into(&self.wi, &mut self.wsym);
        gemm(
            mat_mut(&mut self.kt),
            1.0,
            mat(&self.wsym),
            mat(&self.sig_t),
            false,
        );
        self.kv.gemv(1.0, &self.wsym, &self.b, 0.0);
        self.q = lq.cc[n] + self.q - self.kv.dot(&self.b);
        self.w = chol.unpack_dirty();
        self.rnew.copy_from(&self.pm.view((0, 0), (nz, nz)));
        self.rnew += &lq.qzz;
        self.sig_t.transpose_to(&mut self.sig);
        gemm(
            mat_mut(&mut self.rnew),
            -1.0,
            mat(&self.sig_t).transpose(),
            mat(&self.kt),
            true,
        );
        symmetrize_into(&self.rnew, &mut self.r);
        self.snew.gemv(1.0, &lq.ct, &self.s, 0.0);
        self.snew.axpy(-2.0, &lq.qz.column(n), 1.0);
        self.snew.gemv(2.0, &self.sig, &self.kv, 1.0);
        std::mem::swap(&mut self.s, &mut self.snew);
        Ok(())
    }
}

/// K_n, W_n⁻¹ and k_n in forward order for the forward and covariance passes:
/// the stored gains, or, with checkpoints, one block at a time recomputed
/// from its checkpoint (module doc, "Storage"). Call [`Gains::load`] for
/// step n before reading it.
pub(crate) struct Gains<'a> {
    lq: &'a Lq,
    bw: &'a Backward,
    /// Block held (usize::MAX: none).
    block: usize,
    /// K_n (m·nz each), W_n⁻¹ (m² each), k_n (m each) of the held block, at
    /// index n − lo.
    k: Vec<f64>,
    winv: Vec<f64>,
    kvec: Vec<f64>,
    step: Option<Step>,
}

impl<'a> Gains<'a> {
    pub fn new(lq: &'a Lq, bw: &'a Backward) -> Self {
        let (nz, m) = (lq.nz, lq.m);
        let b = bw
            .checkpoints
            .as_ref()
            .map_or(0, |c| c.block.min(lq.n_steps));
        Self {
            lq,
            bw,
            block: usize::MAX,
            k: vec![0.0; b * m * nz],
            winv: vec![0.0; b * m * m],
            kvec: vec![0.0; b * m],
            step: bw.checkpoints.as_ref().map(|_| Step::new(lq)),
        }
    }

    /// Makes step n readable (recomputes its block when it is not held).
    pub fn load(&mut self, n: usize) -> Result<()> {
        let (Some(ck), Some(st)) = (self.bw.checkpoints.as_ref(), self.step.as_mut()) else {
            return Ok(());
        };
        let j = n / ck.block;
        if j == self.block {
            return Ok(());
        }
        let (nz, m) = (self.lq.nz, self.lq.m);
        let lo = j * ck.block;
        let hi = (lo + ck.block).min(self.lq.n_steps);
        st.r.as_mut_slice()
            .copy_from_slice(&ck.r[j * nz * nz..(j + 1) * nz * nz]);
        st.s.as_mut_slice()
            .copy_from_slice(&ck.s[j * nz..(j + 1) * nz]);
        for i in (lo..hi).rev() {
            st.step(self.lq, i)?;
            let o = i - lo;
            self.k[o * m * nz..(o + 1) * m * nz].copy_from_slice(st.kt.as_slice());
            self.winv[o * m * m..(o + 1) * m * m].copy_from_slice(st.wsym.as_slice());
            self.kvec[o * m..(o + 1) * m].copy_from_slice(st.kv.as_slice());
        }
        self.block = j;
        Ok(())
    }

    fn offset(&self, n: usize) -> usize {
        let ck = self.bw.checkpoints.as_ref().expect("checkpoints");
        n - self.block * ck.block
    }

    /// K_n (m x nz).
    pub fn gain(&self, n: usize) -> DMatrixView<'_, f64> {
        if self.bw.checkpoints.is_none() {
            return self.bw.gain(self.lq, n);
        }
        let (sz, o) = (self.lq.m * self.lq.nz, self.offset(n));
        DMatrixView::from_slice(&self.k[o * sz..(o + 1) * sz], self.lq.m, self.lq.nz)
    }

    /// W_n⁻¹ (m x m), if the backward pass kept it.
    pub fn winv(&self, n: usize) -> Option<DMatrixView<'_, f64>> {
        if self.bw.checkpoints.is_none() {
            return self.bw.winv(self.lq, n);
        }
        let (sz, o) = (self.lq.m * self.lq.m, self.offset(n));
        Some(DMatrixView::from_slice(
            &self.winv[o * sz..(o + 1) * sz],
            self.lq.m,
            self.lq.m,
        ))
    }

    /// k_n (m values).
    pub fn kvec(&self, n: usize) -> &[f64] {
        if self.bw.checkpoints.is_none() {
            let m = self.lq.m;
            return &self.bw.kvec.as_slice()[n * m..(n + 1) * m];
        }
        let (m, o) = (self.lq.m, self.offset(n));
        &self.kvec[o * m..(o + 1) * m]
    }
}

/// How the backward pass may switch to frozen gains (`dp-steady`).
#[derive(Debug, Clone)]
pub(crate) struct SteadyTarget {
    /// K∞ from the DARE, if it could be computed: switch as soon as the exact
    /// gain agrees with it to `tol`.
    pub k_inf: Option<DMatrix<f64>>,
    /// Relative gain tolerance.
    pub tol: f64,
}

/// Steps per block of the geometric convergence estimate.
const RATE_BLOCK: usize = 32;

/// Backward pass. With a [`SteadyTarget`] the exact recursion runs from the
/// end only until the gains have converged — ‖K_n − K∞‖_F ≤ tol·‖K_n‖_F for
/// the DARE solution K∞, or, independently of the DARE, the remaining change
/// predicted from the geometric decay of the step-to-step change
/// d_n = ‖K_n − K_{n+1}‖_F/‖K_n‖_F (rate r over a block of 32 steps,
/// remaining ≈ d_n r/(1 − r)) is below tol at two consecutive block ends — and then freezes the exact gains
/// of that step (K_n, Σ_n, W_n) for the rest: only the vector recursion remains.
/// Without one (exact `dp`) it stores checkpoints instead of gains (module
/// doc, "Storage"; block from [`checkpoint_block`]) and `want_winv` is moot
/// ([`Gains`] recomputes W_n⁻¹ with K_n).
pub(crate) fn backward(lq: &Lq, want_winv: bool, steady: Option<SteadyTarget>) -> Result<Backward> {
    match steady {
        None => backward_checkpointed(lq, checkpoint_block(lq.n_steps, lq.nz, lq.m)),
        Some(t) => backward_stored(lq, want_winv, Some(t)),
    }
}

/// The exact pass with checkpoints every `block` steps (module doc, "Storage").
pub(crate) fn backward_checkpointed(lq: &Lq, block: usize) -> Result<Backward> {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let block = block.max(1);
    let nb = nn.div_ceil(block);
    let mut ck = Checkpoints {
        block,
        r: vec![0.0; nb * nz * nz],
        s: vec![0.0; nb * nz],
    };
    let mut st = Step::new(lq);
    for n in (0..nn).rev() {
        progress::report(Pass::Backward, nn - n, nn);
        if (n + 1) % block == 0 || n + 1 == nn {
            let j = n / block;
            ck.r[j * nz * nz..(j + 1) * nz * nz].copy_from_slice(st.r.as_slice());
            ck.s[j * nz..(j + 1) * nz].copy_from_slice(st.s.as_slice());
        }
        st.step(lq, n)?;
    }
    Ok(Backward {
        switch: 0,
        gains: Vec::new(),
        winv: None,
        kvec: DMatrix::zeros(m, 0),
        steady: None,
        checkpoints: Some(ck),
        r1: st.r,
        s1: st.s,
        q1: st.q,
    })
}

/// The backward pass storing every step's gains (the steady target's tail;
/// without a target the whole record, the reference of the tests).
pub(crate) fn backward_stored(
    lq: &Lq,
    want_winv: bool,
    steady: Option<SteadyTarget>,
) -> Result<Backward> {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let mut st = Step::new(lq);
    let mut kprev = DMatrix::<f64>::zeros(m, nz);
    let mut gains: Vec<f64> = Vec::with_capacity(nn * m * nz);
    let mut winv: Option<Vec<f64>> = want_winv.then(|| Vec::with_capacity(nn * m * m));
    let mut kvec = DMatrix::<f64>::zeros(m, nn);
    let mut frozen: Option<SteadyGains> = None;
    let mut d_block_start = f64::NAN;
    let mut consecutive = 0usize;
    let mut switch = 0usize;
    let mut n = nn;
    while n > 0 {
        n -= 1;
        progress::report(Pass::Backward, nn - n, nn);
        st.step(lq, n)?;
        if let Some(wv) = winv.as_mut() {
            wv.extend_from_slice(st.wsym.as_slice());
        }
        let kt = &st.kt;
        gains.extend_from_slice(kt.as_slice());
        kvec.column_mut(n).copy_from(&st.kv);
        if let Some(target) = steady.as_ref() {
            let kn = kt.norm().max(f64::MIN_POSITIVE);
            let mut converged = false;
            if let Some(kinf) = &target.k_inf {
                let mut diff2 = 0.0;
                for (a, bb) in kt.iter().zip(kinf.iter()) {
                    diff2 += (a - bb) * (a - bb);
                }
                converged = diff2.sqrt() <= target.tol * kn;
            }
            let steps_done = nn - n;
            if steps_done >= 2 {
                let mut diff2 = 0.0;
                for (a, bb) in kt.iter().zip(kprev.iter()) {
                    diff2 += (a - bb) * (a - bb);
                }
                let d = diff2.sqrt() / kn;
                if steps_done % RATE_BLOCK == 0 {
                    // converged when the predicted remaining change is below tol at
                    // two consecutive block boundaries (guards against a trough of an
                    // oscillating decay)
                    let mut ok = false;
                    if d_block_start.is_finite() {
                        if d == 0.0 && d_block_start == 0.0 {
                            ok = true;
                        } else if d_block_start > 0.0 {
                            let rate = (d / d_block_start).powf(1.0 / RATE_BLOCK as f64);
                            ok = rate < 1.0 && d * rate / (1.0 - rate) <= target.tol;
                        }
                    }
                    consecutive = if ok { consecutive + 1 } else { 0 };
                    if consecutive >= 2 {
                        converged = true;
                    }
                    d_block_start = d;
                }
            }
            kprev.copy_from(kt);
            if converged && n > 0 {
                switch = n;
                let wf = &lq.qff + st.pm.view((nz, nz), (m, m));
                let chol = Cholesky::new(wf).ok_or_else(|| InverseError::NotPositiveDefinite {
                    what: "frozen W".into(),
                    at: format!(" at step {n}"),
                })?;
                frozen = Some(SteadyGains::new(lq, st.r.clone(), kt.clone(), chol));
                break;
            }
        }
    }
    let Step {
        mut r,
        mut s,
        mut q,
        ..
    } = st;
    if let (Some(sg), true) = (frozen.as_ref(), switch > 0) {
        // Steady part in closed-loop form (module doc): with K fixed,
        // S_n = e_n + AclᵀS_{n+1}, e_n = −2qz_n + 2Kᵀqf_n, so only one n x n
        // matrix–vector product per step is sequential; e_n, k_n and q are
        // batched matrix products.
        let ns = switch;
        let mut e = lq.qz.columns(0, ns) * -2.0;
        e.gemm(2.0, &sg.k.transpose(), &lq.qf.columns(0, ns), 1.0);
        // in reversed time t = ns − 1 − n: X_{t+1} = Aclᵀ X_t + e_{ns−1−t}, X_0 = S_switch,
        // so X_t = S_{ns−t}
        let mut erev = DMatrix::<f64>::zeros(nz, ns);
        for t in 0..ns {
            erev.column_mut(t).copy_from(&e.column(ns - 1 - t));
        }
        let xr = affine_recursion(&sg.aclt, &erev, &s);
        let mut snext = DMatrix::<f64>::zeros(nz, ns); // S_{n+1} for n < switch
        for n in 0..ns {
            snext.column_mut(n).copy_from(&xr.column(ns - 1 - n));
        }
        s.copy_from(&xr.column(ns));
        // b_n = qf_n − ½DᵀS_{n+1}, k_n = W⁻¹b_n, q_0 = q_switch + Σ(c_n − k_n·b_n)
        let mut bm = lq.qf.columns(0, ns).into_owned();
        bm.gemm(-0.5, &lq.dt, &snext, 1.0);
        let mut km = bm.clone();
        sg.chol.solve_mut(&mut km);
        q += lq.cc[..ns].iter().sum::<f64>() - km.component_mul(&bm).sum();
        kvec.columns_mut(0, ns).copy_from(&km);
        r.copy_from(&sg.r);
        n = 0;
    }
    let _ = n;
    Ok(Backward {
        switch,
        gains,
        winv,
        kvec,
        steady: frozen,
        checkpoints: None,
        r1: r,
        s1: s,
        q1: q,
    })
}

/// The initial state z_1, its posterior covariance and the prior cost.
pub(crate) fn initial_state(lq: &Lq, bw: &Backward) -> (DVector<f64>, DMatrix<f64>, f64) {
    match &lq.z1 {
        Z1::Given(z) => (z.clone(), DMatrix::zeros(lq.nz, lq.nz), 0.0),
        Z1::Free { mean, info } => {
            let h = &bw.r1 + info;
            let rhs = info * mean - &bw.s1 * 0.5;
            let (z, pinv) = psd_solve(&h, &rhs);
            let dz = &z - mean;
            let prior = dz.dot(&(info * &dz));
            (z, pinv, prior)
        }
    }
}

/// Forward pass: states z (nz x N), forces f (m x N), and the cost terms
/// (computed after the loop with matrix products).
pub(crate) fn forward(
    lq: &Lq,
    bw: &Backward,
    z1: &DVector<f64>,
    prior: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>, CostTerms)> {
    forward_hooked(lq, bw, z1, prior, &mut |_, _| Ok(()))
}

/// [`forward`], calling `hook(n, gains)` at every step n solved with the
/// time-varying gains (n ≥ switch) after its gains are loaded: the covariance
/// pass runs there on the same recomputed block ([`super::covariance`]).
pub(crate) fn forward_hooked(
    lq: &Lq,
    bw: &Backward,
    z1: &DVector<f64>,
    prior: f64,
    hook: &mut dyn FnMut(usize, &Gains) -> Result<()>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, CostTerms)> {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let mut zs = DMatrix::zeros(nz, nn);
    let mut fs = DMatrix::zeros(m, nn);
    let mut z = z1.clone();
    let mut znew = DVector::zeros(nz);
    let mut f = DVector::zeros(m);
    let mut start = 0;
    if let (Some(sg), true) = (bw.steady.as_ref(), bw.switch > 0) {
        // z_{n+1} = Acl z_n + D k_n, then f = k − K z in one product
        let ns = bw.switch;
        let dk = &lq.d * bw.kvec.columns(0, ns);
        let xf = affine_recursion(&sg.acl, &dk, &z);
        zs.columns_mut(0, ns).copy_from(&xf.columns(0, ns));
        z.copy_from(&xf.column(ns));
        let mut fb = bw.kvec.columns(0, ns).into_owned();
        fb.gemm(-1.0, &sg.k, &zs.columns(0, ns), 1.0);
        fs.columns_mut(0, ns).copy_from(&fb);
        start = ns;
    }
    let mut gs = Gains::new(lq, bw);
    for n in start..nn {
        progress::report(Pass::Forward, n + 1, nn);
        gs.load(n)?;
        hook(n, &gs)?;
        let k = gs.gain(n);
        f.as_mut_slice().copy_from_slice(gs.kvec(n));
        f.gemv(-1.0, &k, &z, 1.0);
        zs.column_mut(n).copy_from(&z);
        fs.column_mut(n).copy_from(&f);
        znew.gemv(1.0, &lq.c, &z, 0.0);
        znew.gemv(1.0, &lq.d, &f, 1.0);
        std::mem::swap(&mut z, &mut znew);
    }
    let ct = trajectory_cost_z(lq, &zs, &fs, prior);
    Ok((zs, fs, ct))
}

#[cfg(test)]
mod tests {
    use super::super::covariance::{covariance, forward_and_covariance};
    use super::*;
    use crate::problem::Problem;

    /// A 2-DOF chain on a ground suspension (1200 kg and 2500 kg; 1 MN/m and
    /// 30 kN s/m between them, 0.2 MN/m and 30 kN s/m from mass 1 to ground),
    /// unknown force on mass 1, both accelerations measured (feedthrough), at
    /// 1 kHz, seeded pseudo-random force and 5 % noise, dummy displacement
    /// measurements of 1 mm on both displacements (as the identification's).
    fn grounded_lq(n: usize, free: bool) -> Lq {
        use crate::discretize::{Hold, discretize};
        use crate::model::ContinuousModel;
        use crate::problem::{InitialState, Weights};
        let (m1, m2, k0, c0, k1, c1) = (1200.0, 2500.0, 2e5, 3e4, 1e6, 3e4);
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -(k0 + k1) / m1, k1 / m1, -(c0 + c1) / m1, c1 / m1,
            k1 / m2, -k1 / m2, c1 / m2, -c1 / m2,
        ]);
        let b = DMatrix::from_column_slice(4, 1, &[0.0, 0.0, 1.0 / m1, 0.0]);
        let g = a.rows(2, 2).into_owned();
        let j = b.rows(2, 2).into_owned();
        let d = discretize(
            &ContinuousModel::unnamed(a, b, g, j).unwrap(),
            1e-3,
            Hold::Zoh,
        )
        .unwrap();
        let mut state = 7u64;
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
        let w = Weights::from_noise_std(&[0.05, 0.05], &[1e-6]).unwrap();
        let init = if free {
            InitialState::Free {
                mean: DVector::zeros(4),
                information: DMatrix::from_diagonal(&DVector::from_vec(vec![1e6, 1e6, 1e2, 1e2])),
            }
        } else {
            InitialState::Given(DVector::zeros(4))
        };
        let pr = Problem::new(d, y, DMatrix::zeros(0, n), w, init)
            .unwrap()
            .with_dummy_displacements(crate::DummyDisplacements {
                states: vec![0, 1],
                std: vec![1e-3, 1e-3],
            })
            .unwrap();
        Lq::from_problem(&pr).unwrap()
    }

    fn bits_equal(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// The checkpointed exact pass (module doc, "Storage") gives the
    /// whole-record solve that stores every step's gains bit for bit —
    /// forces, states, cost, σ, influence trace, R_1, S_1, q_1 — for blocks
    /// of 1, 7 (3000 = 428·7 + 4: a short last block), 64, the default and
    /// longer than the record, with a given and a free initial state; also
    /// with the forward and covariance passes in one sweep.
    #[test]
    fn checkpointed_exact_pass_equals_the_whole_record_solve() {
        let nn = 3000;
        for free in [false, true] {
            let lq = grounded_lq(nn, free);
            let full = backward_stored(&lq, true, None).unwrap();
            assert!(full.checkpoints.is_none() && full.gains.len() == nn * lq.m * lq.nz);
            let (z1, p1, prior) = initial_state(&lq, &full);
            let (zs, fs, cost) = forward(&lq, &full, &z1, prior).unwrap();
            let (sig, trace, _) = covariance(&lq, &full, &p1, None).unwrap();
            let default = checkpoint_block(nn, lq.nz, lq.m);
            assert!(default > 1 && default < nn, "default block {default}");
            for block in [1usize, 7, 64, default, 10_000] {
                let bw = backward_checkpointed(&lq, block).unwrap();
                let ck = bw.checkpoints.as_ref().unwrap();
                assert!(bw.gains.is_empty() && bw.kvec.ncols() == 0);
                assert_eq!(ck.s.len(), nn.div_ceil(block) * lq.nz);
                assert!(bits_equal(bw.r1.as_slice(), full.r1.as_slice()));
                assert!(bits_equal(bw.s1.as_slice(), full.s1.as_slice()));
                assert_eq!(bw.q1.to_bits(), full.q1.to_bits());
                let (z1c, p1c, priorc) = initial_state(&lq, &bw);
                let (zsc, fsc, costc) = forward(&lq, &bw, &z1c, priorc).unwrap();
                assert!(
                    bits_equal(fsc.as_slice(), fs.as_slice()),
                    "forces, block {block}"
                );
                assert!(
                    bits_equal(zsc.as_slice(), zs.as_slice()),
                    "states, block {block}"
                );
                assert_eq!(costc, cost);
                let (sigc, tracec, _) = covariance(&lq, &bw, &p1c, None).unwrap();
                assert!(
                    bits_equal(sigc.as_slice(), sig.as_slice()),
                    "σ, block {block}"
                );
                assert_eq!(tracec.to_bits(), trace.to_bits());
                // and in one sweep over the blocks
                let ((zsj, fsj, _), (sigj, tracej, _)) =
                    forward_and_covariance(&lq, &bw, &z1c, priorc, &p1c, None).unwrap();
                assert!(
                    bits_equal(fsj.as_slice(), fs.as_slice()),
                    "joint sweep forces"
                );
                assert!(
                    bits_equal(zsj.as_slice(), zs.as_slice()),
                    "joint sweep states"
                );
                assert!(bits_equal(sigj.as_slice(), sig.as_slice()), "joint sweep σ");
                assert_eq!(tracej.to_bits(), trace.to_bits());
            }
            // the default exact pass is the checkpointed one
            let bw = backward(&lq, true, None).unwrap();
            assert_eq!(bw.checkpoints.as_ref().map(|c| c.block), Some(default));
        }
    }

    /// The block minimizes checkpoints plus one block's gains: about √N.
    #[test]
    fn checkpoint_block_balances_the_two_stores() {
        let (nz, m) = (58, 12);
        for nn in [10_000usize, 7_200_000] {
            let b = checkpoint_block(nn, nz, m);
            let total = |b: usize| {
                (nz * nz + nz) as f64 * nn.div_ceil(b) as f64
                    + (m * nz + m * m + m) as f64 * b as f64
            };
            assert!(
                total(b) <= total(b / 2) && total(b) <= total(2 * b),
                "N {nn}: B {b}"
            );
        }
        // an hour at 2 kHz: under 10 M values (80 MB) for the gains' storage
        let b = checkpoint_block(7_200_000, nz, m);
        let values = (nz * nz + nz) as f64 * 7_200_000usize.div_ceil(b) as f64
            + (m * nz + m * m + m) as f64 * b as f64;
        assert!(values < 1e7, "{values:e}");
    }
}
