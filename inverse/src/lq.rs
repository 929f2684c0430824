//! The generic linear-quadratic (Tikhonov) problem on the scaled sampled model
//! and its dynamic-programming solution: backward Riccati-type recursion,
//! forward pass, and the forward covariance pass of the posterior.
//!
//! Stage cost with "state" z and control f (REFERENCE-inverse §1.4):
//! `ℓ_n(z, f) = zᵀQzz z + 2 zᵀQzf f + fᵀQff f − 2 qz_nᵀ z − 2 qf_nᵀ f + c_n`,
//! dynamics `z_{n+1} = C z_n + D f_n`, value function `F_n(z) = zᵀR_n z + zᵀS_n + q_n`,
//! `F_{N+1} ≡ 0`. For n = N … 1:
//!
//! ```text
//! W_n = Qff + DᵀR_{n+1}D,   Σ_n = Qzf + CᵀR_{n+1}D,   K_n = W_n⁻¹Σ_nᵀ
//! k_n = W_n⁻¹(qf_n − ½DᵀS_{n+1}),   f*_n = k_n − K_n z_n
//! R_n = Qzz + CᵀR_{n+1}C − Σ_nK_n,   S_n = −2qz_n + CᵀS_{n+1} + 2Σ_nk_n
//! q_n = c_n + q_{n+1} − k_nᵀ(qf_n − ½DᵀS_{n+1})
//! ```
//!
//! Zeroth-order regularization: z = x, Qzz = Gᵀλ1G, Qzf = Gᵀλ1J,
//! Qff = Jᵀλ1J + λ2, qz = Gᵀλ1y, qf = Jᵀλ1y. First-order regularization:
//! z = [x; f_{n−1}], C = [[Φ,0],[0,0]], D = [Γ; I] and the difference
//! (f − Ez)ᵀλd(f − Ez) is a pseudo-output (REFERENCE-inverse §1.7, "augment the
//! state with f and use Δf"). In the Bayesian reading (§1.7, MAP ≡ smoother)
//! the posterior is Markov in z: `f_n | z_n ~ N(k_n − K_n z_n, W_n⁻¹)`, whence
//! `Cov f_n = W_n⁻¹ + K_n P_n K_nᵀ` and `P_{n+1} = (C − DK_n)P_n(C − DK_n)ᵀ + DW_n⁻¹Dᵀ`.
//!
//! With frozen gains (`dp-steady`) the vector recursions take the closed-loop
//! form `S_n = e_n + (C − DK)ᵀS_{n+1}`, `e_n = −2qz_n + 2Kᵀqf_n`, and
//! `z_{n+1} = (C − DK) z_n + D k_n`, so one n x n matrix–vector product per step
//! is sequential and the rest are batched products.
//!
//! `dp-steady` proper ([`steady_exact`]) uses the steady gains K∞ for every
//! step and is still exact: the terminal value `zᵀR∞z + sᵀz` keeps the
//! Riccati recursion at its fixed point, and the vector s that makes the
//! optimum of that modified problem the optimum of the true one
//! (`2R∞z_N + s = 0`) follows from one r x r linear system with the
//! closed-loop Gramian (derivation at [`steady_exact`]). The older
//! exact-tail-then-frozen variant ([`backward`] with a [`SteadyTarget`]) is
//! kept for σ and for DAREs too inaccurate even for refinement. A DARE that
//! is only slightly off (weakly observed marginal modes) makes the sweep the
//! exact optimum of a slightly different problem; [`steady_refined`] then
//! uses it as the approximate inverse of iterative refinement with the true
//! cost gradient ([`cost_gradient`], the open-loop adjoint).
//!
//! The recursion loops work in preallocated buffers with in-place products
//! and an in-place Cholesky of W_n, and allocate nothing per step: the
//! matrix–matrix products go through faer ([`crate::matmul`]), whose packing
//! buffer is allocated once per thread (nalgebra's `gemm` hands products with
//! all dimensions > 5 to matrixmultiply, which allocates a packing buffer in
//! every call; tests/no_alloc.rs counts). The frozen-gain
//! vector recursions of `dp-steady` and the known-input response run through
//! [`affine_recursion`] (blocked in time, a fixed number of products whatever
//! the record length).

use nalgebra::{Cholesky, DMatrix, DMatrixView, DVector, Dyn};

use crate::error::{InverseError, Result};
use crate::matmul::{gemm, mat, mat_mut};
use crate::problem::{InitialState, Problem};

/// The initial-state information in z coordinates.
#[derive(Debug, Clone)]
pub(crate) enum Z1 {
    Given(DVector<f64>),
    Free {
        mean: DVector<f64>,
        info: DMatrix<f64>,
    },
}

/// Scaled LQ problem.
#[derive(Debug, Clone)]
pub(crate) struct Lq {
    pub nx: usize,
    pub nz: usize,
    pub m: usize,
    pub p: usize,
    pub n_steps: usize,
    pub c: DMatrix<f64>,
    pub ct: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub dt: DMatrix<f64>,
    pub qzz: DMatrix<f64>,
    pub qzf: DMatrix<f64>,
    pub qfz: DMatrix<f64>,
    pub qff: DMatrix<f64>,
    pub gz: DMatrix<f64>,
    pub j: DMatrix<f64>,
    pub lam1: DMatrix<f64>,
    pub lam2: DMatrix<f64>,
    pub lamd: Option<DMatrix<f64>>,
    pub z1: Z1,
    /// Scaled outputs with the known-input response removed (p x N).
    pub y: DMatrix<f64>,
    pub qz: DMatrix<f64>,
    pub qf: DMatrix<f64>,
    pub cc: Vec<f64>,
    /// Scaled state response to the known inputs (n x N) and its outputs
    /// (p x N); empty (0 columns) when `has_known_response` is false.
    pub xu: DMatrix<f64>,
    pub yu: DMatrix<f64>,
    /// False when the known inputs are absent or zero (then xu = yu = 0 and
    /// they are stored as empty matrices).
    pub has_known_response: bool,
    /// Dummy displacement measurements in scaled coordinates: (state index,
    /// weight (s_i/σ_i)²); the cost term is Σ_n w_i (z_{n,i} + xu_{n,i})².
    pub dummy: Vec<(usize, f64)>,
}

fn scale_sym(w: &DMatrix<f64>, s: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(w.nrows(), w.ncols(), |i, j| w[(i, j)] * s[i] * s[j])
}

impl Lq {
    pub fn from_problem(pr: &Problem) -> Result<Self> {
        let s = &pr.scaling;
        let sm = pr.model.scaled(s)?;
        let (nx, m, p) = (sm.n_states(), sm.n_inputs(), sm.n_outputs());
        let n_steps = pr.n_steps();
        let lam1 = scale_sym(&pr.weights.lambda1, &s.output);
        let lam2 = scale_sym(&pr.weights.lambda2, &s.input);
        let lamd = pr
            .weights
            .lambda_diff
            .as_ref()
            .map(|d| scale_sym(d, &s.input));
        let mut ys = pr.y.clone();
        for mut col in ys.column_iter_mut() {
            for (v, so) in col.iter_mut().zip(s.output.iter()) {
                *v /= so;
            }
        }
        let has_known_response = sm.n_known() > 0 && pr.u.iter().any(|v| *v != 0.0);
        let (xu, yu) = if has_known_response {
            // response to the known inputs from rest (the same as
            // `simulate` with f = 0, blocked): x_{n+1} = Φx_n + Γk u_n, y = Gx + Jk u
            let bu = &sm.gamma_k * &pr.u;
            let xr = affine_recursion(&sm.phi, &bu, &DVector::zeros(nx));
            let xu = xr.columns(0, n_steps).into_owned();
            let mut yu = &sm.jk * &pr.u;
            yu.gemm(1.0, &sm.g, &xu, 1.0);
            (xu, yu)
        } else {
            // nothing to store (every use checks `has_known_response`)
            (DMatrix::zeros(nx, 0), DMatrix::zeros(p, 0))
        };
        let y = if has_known_response { &ys - &yu } else { ys };
        let gtl = sm.g.transpose() * &lam1; // n x p
        let jtl = sm.j.transpose() * &lam1; // m x p
        let qxx = &gtl * &sm.g;
        let qxf = &gtl * &sm.j;
        let mut qff = &jtl * &sm.j + &lam2;
        let z1x = match &pr.initial {
            InitialState::Given(x) => Z1::Given(x.component_div(&s.state)),
            InitialState::Free { mean, information } => Z1::Free {
                mean: mean.component_div(&s.state),
                info: scale_sym(information, &s.state),
            },
        };
        let (nz, c, d, gz, qzz, qzf, mz, z1) = match &lamd {
            None => (
                nx,
                sm.phi.clone(),
                sm.gamma.clone(),
                sm.g.clone(),
                qxx,
                qxf,
                gtl,
                z1x,
            ),
            Some(ld) => {
                let nz = nx + m;
                let mut c = DMatrix::zeros(nz, nz);
                c.view_mut((0, 0), (nx, nx)).copy_from(&sm.phi);
                let mut d = DMatrix::zeros(nz, m);
                d.view_mut((0, 0), (nx, m)).copy_from(&sm.gamma);
                d.view_mut((nx, 0), (m, m)).fill_with_identity();
                let mut gz = DMatrix::zeros(p, nz);
                gz.view_mut((0, 0), (p, nx)).copy_from(&sm.g);
                let mut qzz = DMatrix::zeros(nz, nz);
                qzz.view_mut((0, 0), (nx, nx)).copy_from(&qxx);
                qzz.view_mut((nx, nx), (m, m)).copy_from(ld);
                let mut qzf = DMatrix::zeros(nz, m);
                qzf.view_mut((0, 0), (nx, m)).copy_from(&qxf);
                qzf.view_mut((nx, 0), (m, m)).copy_from(&(-ld));
                qff += ld;
                let mut mz = DMatrix::zeros(nz, p);
                mz.view_mut((0, 0), (nx, p)).copy_from(&gtl);
                let z1 = match z1x {
                    Z1::Given(x) => {
                        let mut z = DVector::zeros(nz);
                        z.rows_mut(0, nx).copy_from(&x);
                        Z1::Given(z)
                    }
                    Z1::Free { mean, info } => {
                        let mut zm = DVector::zeros(nz);
                        zm.rows_mut(0, nx).copy_from(&mean);
                        let mut zi = DMatrix::zeros(nz, nz);
                        zi.view_mut((0, 0), (nx, nx)).copy_from(&info);
                        Z1::Free { mean: zm, info: zi }
                    }
                };
                (nz, c, d, gz, qzz, qzf, mz, z1)
            }
        };
        // (faer products: nalgebra's matrixmultiply path packs per call)
        let mut qz = DMatrix::<f64>::zeros(nz, n_steps);
        gemm(mat_mut(&mut qz), 1.0, mat(&mz), mat(&y), false);
        let mut qf = DMatrix::<f64>::zeros(m, n_steps);
        gemm(mat_mut(&mut qf), 1.0, mat(&jtl), mat(&y), false);
        // c_n = y_nᵀλ1y_n (diagonal λ1, the usual per-sensor weights: no product)
        let lam1_diagonal = (0..p).all(|j| (0..p).all(|i| i == j || lam1[(i, j)] == 0.0));
        let mut cc: Vec<f64> = if lam1_diagonal {
            let w = lam1.diagonal();
            y.column_iter()
                .map(|yc| yc.iter().zip(w.iter()).map(|(v, w)| w * v * v).sum())
                .collect()
        } else {
            let mut ly = DMatrix::<f64>::zeros(p, n_steps);
            gemm(mat_mut(&mut ly), 1.0, mat(&lam1), mat(&y), false);
            (0..n_steps)
                .map(|i| y.column(i).dot(&ly.column(i)))
                .collect()
        };
        // dummy displacement measurements "x_i = 0 ± σ_i" (problem.rs): on the
        // total scaled state z_i + xu_i, weight (s_i/σ_i)²
        let mut qzz = qzz;
        let dummy: Vec<(usize, f64)> = pr
            .dummy
            .as_ref()
            .map(|dd| {
                dd.states
                    .iter()
                    .zip(&dd.std)
                    .map(|(&i, &sd)| (i, (s.state[i] / sd).powi(2)))
                    .collect()
            })
            .unwrap_or_default();
        for &(i, w) in &dummy {
            qzz[(i, i)] += w;
        }
        if has_known_response && !dummy.is_empty() {
            for c in 0..n_steps {
                for &(i, w) in &dummy {
                    let xv = xu[(i, c)];
                    qz[(i, c)] -= w * xv;
                    cc[c] += w * xv * xv;
                }
            }
        }
        Ok(Self {
            nx,
            nz,
            m,
            p,
            n_steps,
            ct: c.transpose(),
            dt: d.transpose(),
            c,
            d,
            qfz: qzf.transpose(),
            qzz,
            qzf,
            qff,
            gz,
            j: sm.j.clone(),
            lam1,
            lam2,
            lamd,
            z1,
            y,
            qz,
            qf,
            cc,
            xu,
            yu,
            has_known_response,
            dummy,
        })
    }
}

/// The λ-dependent weights of an [`Lq`] as built (factor 1), so that the
/// same problem can be re-weighted in place for another factor λ
/// (`λ2 → λ·λ2`, `λd → λ·λd`, as [`crate::Problem::with_lambda_factor`]).
#[derive(Debug, Clone)]
pub(crate) struct LambdaParts {
    lam2: DMatrix<f64>,
    lamd: Option<DMatrix<f64>>,
    /// Jᵀλ1J, the λ-independent part of Qff.
    jlj: DMatrix<f64>,
}

impl Lq {
    /// The current λ-dependent weights (see [`LambdaParts`]).
    pub fn lambda_parts(&self) -> LambdaParts {
        let mut jlj = &self.qff - &self.lam2;
        if let Some(ld) = &self.lamd {
            jlj -= ld;
        }
        LambdaParts {
            lam2: self.lam2.clone(),
            lamd: self.lamd.clone(),
            jlj,
        }
    }

    /// Set the force weights to `factor` times those of `parts`: λ2, λd,
    /// Qff = Jᵀλ1J + λ2 (+ λd) and, with first-order weights, the λd blocks
    /// of Qzz and Qzf (see [`Lq::from_problem`]).
    pub fn set_lambda_factor(&mut self, parts: &LambdaParts, factor: f64) {
        self.lam2 = &parts.lam2 * factor;
        self.qff = &parts.jlj + &self.lam2;
        if let Some(ld0) = &parts.lamd {
            let ld = ld0 * factor;
            self.qff += &ld;
            let (nx, m) = (self.nx, self.m);
            self.qzz.view_mut((nx, nx), (m, m)).copy_from(&ld);
            self.qzf.view_mut((nx, 0), (m, m)).copy_from(&(-&ld));
            self.qfz = self.qzf.transpose();
            self.lamd = Some(ld);
        }
    }
}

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
    /// K_n (m x nz, column-major) for n = N−1, N−2, …, switch (reverse order).
    pub gains: Vec<f64>,
    /// W_n⁻¹ (m x m) in the same order, when requested.
    pub winv: Option<Vec<f64>>,
    /// k_n (m x N).
    pub kvec: DMatrix<f64>,
    pub steady: Option<SteadyGains>,
    pub r1: DMatrix<f64>,
    pub s1: DVector<f64>,
    pub q1: f64,
}

impl Backward {
    pub fn gain<'a>(&'a self, lq: &Lq, n: usize) -> DMatrixView<'a, f64> {
        if n < self.switch {
            self.steady.as_ref().expect("steady gains").k.as_view()
        } else {
            let sz = lq.m * lq.nz;
            let i = lq.n_steps - 1 - n;
            DMatrixView::from_slice(&self.gains[i * sz..(i + 1) * sz], lq.m, lq.nz)
        }
    }
    pub fn winv<'a>(&'a self, lq: &Lq, n: usize) -> Option<DMatrixView<'a, f64>> {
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

fn symmetrize_into(src: &DMatrix<f64>, dst: &mut DMatrix<f64>) {
    let n = src.nrows();
    let s = src.as_slice();
    let d = dst.as_mut_slice();
    for j in 0..n {
        for i in 0..=j {
            let v = 0.5 * (s[i + j * n] + s[j + i * n]);
            d[i + j * n] = v;
            d[j + i * n] = v;
        }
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
pub(crate) fn backward(lq: &Lq, want_winv: bool, steady: Option<SteadyTarget>) -> Result<Backward> {
    let (nz, m, nn) = (lq.nz, lq.m, lq.n_steps);
    let mut r = DMatrix::<f64>::zeros(nz, nz);
    let mut rnew = DMatrix::<f64>::zeros(nz, nz);
    let mut e = DMatrix::<f64>::zeros(nz, nz + m);
    e.columns_mut(0, nz).copy_from(&lq.c);
    e.columns_mut(nz, m).copy_from(&lq.d);
    let mut re = DMatrix::<f64>::zeros(nz, nz + m);
    let mut pm = DMatrix::<f64>::zeros(nz + m, nz + m);
    let mut s = DVector::<f64>::zeros(nz);
    let mut snew = DVector::<f64>::zeros(nz);
    let mut q = 0.0;
    let mut w = DMatrix::<f64>::zeros(m, m);
    let mut sig_t = DMatrix::<f64>::zeros(m, nz);
    let mut sig = DMatrix::<f64>::zeros(nz, m);
    let mut kt = DMatrix::<f64>::zeros(m, nz);
    let mut kprev = DMatrix::<f64>::zeros(m, nz);
    let mut b = DVector::<f64>::zeros(m);
    let mut kv = DVector::<f64>::zeros(m);
    let mut wi = DMatrix::<f64>::zeros(m, m);
    let mut wsym = DMatrix::<f64>::zeros(m, m);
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
        // [C D]ᵀ R [C D] = [[CᵀRC, CᵀRD], [DᵀRC, DᵀRD]] in two products (fewer,
        // larger products than the five separate ones)
        // (faer products, src/matmul.rs: no allocation per call)
        gemm(mat_mut(&mut re), 1.0, mat(&r), mat(&e), false);
        gemm(mat_mut(&mut pm), 1.0, mat(&e).transpose(), mat(&re), false);
        w.copy_from(&pm.view((nz, nz), (m, m)));
        w += &lq.qff;
        sig_t.copy_from(&pm.view((nz, 0), (m, nz)));
        sig_t += &lq.qfz;
        b.copy_from(&lq.qf.column(n));
        b.gemv(-0.5, &lq.dt, &s, 1.0);
        let chol =
            Cholesky::new(std::mem::replace(&mut w, DMatrix::zeros(0, 0))).ok_or_else(|| {
                InverseError::NotPositiveDefinite {
                    what:
                        "W_n = Qff + DᵀR_{n+1}D (force weight λ2 too small for the chosen sensors?)"
                            .into(),
                    at: format!(" at step {n}"),
                }
            })?;
        // W⁻¹ by m Cholesky solves, then K = W⁻¹Σᵀ as one product: nalgebra's
        // triangular solve runs column by column, and solving for the nz
        // columns of Σᵀ directly took a fifth of the step (perf, paper27)
        wi.fill_with_identity();
        chol.solve_mut(&mut wi);
        symmetrize_into(&wi, &mut wsym);
        gemm(mat_mut(&mut kt), 1.0, mat(&wsym), mat(&sig_t), false);
        kv.gemv(1.0, &wsym, &b, 0.0);
        q = lq.cc[n] + q - kv.dot(&b);
        if let Some(wv) = winv.as_mut() {
            wv.extend_from_slice(wsym.as_slice());
        }
        w = chol.unpack_dirty();
        rnew.copy_from(&pm.view((0, 0), (nz, nz)));
        rnew += &lq.qzz;
        sig_t.transpose_to(&mut sig);
        gemm(
            mat_mut(&mut rnew),
            -1.0,
            mat(&sig_t).transpose(),
            mat(&kt),
            true,
        );
        symmetrize_into(&rnew, &mut r);
        snew.gemv(1.0, &lq.ct, &s, 0.0);
        snew.axpy(-2.0, &lq.qz.column(n), 1.0);
        snew.gemv(2.0, &sig, &kv, 1.0);
        std::mem::swap(&mut s, &mut snew);
        gains.extend_from_slice(kt.as_slice());
        kvec.column_mut(n).copy_from(&kv);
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
            kprev.copy_from(&kt);
            if converged && n > 0 {
                switch = n;
                let wf = &lq.qff + pm.view((nz, nz), (m, m));
                let chol = Cholesky::new(wf).ok_or_else(|| InverseError::NotPositiveDefinite {
                    what: "frozen W".into(),
                    at: format!(" at step {n}"),
                })?;
                frozen = Some(SteadyGains::new(lq, r.clone(), kt.clone(), chol));
                break;
            }
        }
    }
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
        r1: r,
        s1: s,
        q1: q,
    })
}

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
/// N = 1500 / 3000, where `dp` drifts to 8.6e-12 / 2.1e-10 (measured once,
/// session 3).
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

/// Block length (steps) of [`affine_recursion`]; a power of two (a^L by squaring).
const BLOCK_LOG2: u32 = 6;

/// The affine recursion `x_{t+1} = a x_t + b_t`, t = 0 … T−1, from `x0`:
/// returns X (n x (T+1)) with `X[:, t] = x_t`.
///
/// Same values as the step-by-step recursion up to rounding, but the work
/// is matrix–matrix products (parallel-in-time blocking): the record is cut
/// into NB blocks of L = 64 steps; pass 1 runs the recursion from zero in all
/// blocks at once (one n x n by n x NB product per step of a block), which
/// gives each block's zero-start end value p_b; the block start values follow
/// sequentially, `s_{b+1} = a^L s_b + p_b` (NB matrix–vector products); pass 2
/// reruns the recursion in all blocks at once from the true starts and stores
/// it. 2·T·n² multiply–adds in gemm instead of T·n² in sequential gemv (which
/// runs several times slower per flop at n ≈ 60).
pub(crate) fn affine_recursion(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    x0: &DVector<f64>,
) -> DMatrix<f64> {
    affine_blocked(a, Input::Columns(b), x0, b.ncols(), Store::Full).0
}

/// [`affine_recursion`] with the input `b_t = p u_t`, without forming p u.
pub(crate) fn affine_recursion_mapped(
    a: &DMatrix<f64>,
    p: &DMatrix<f64>,
    u: &DMatrix<f64>,
    x0: &DVector<f64>,
) -> DMatrix<f64> {
    affine_blocked(a, Input::Mapped(p, u), x0, u.ncols(), Store::Full).0
}

/// Only the end value x_T of the recursion with input `b_t = p u_t` (pass 1
/// and the block starts; half the products of [`affine_recursion`]).
pub(crate) fn affine_end_mapped(
    a: &DMatrix<f64>,
    p: &DMatrix<f64>,
    u: &DMatrix<f64>,
    x0: &DVector<f64>,
) -> DVector<f64> {
    affine_blocked(a, Input::Mapped(p, u), x0, u.ncols(), Store::End).1
}

/// The projections `P x_t` (q x (T+1)) of [`affine_recursion`] and the end
/// value x_T, without storing the n x (T+1) states.
pub(crate) fn affine_projected(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    x0: &DVector<f64>,
    p: &DMatrix<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    affine_blocked(a, Input::Columns(b), x0, b.ncols(), Store::Projected(p))
}

/// The projected powers `P aᵗ x0`, t = 0 … T (q x (T+1)), and `aᵀ x0`,
/// blocked like [`affine_recursion`] (no pass 1: the input is zero).
pub(crate) fn power_projected(
    a: &DMatrix<f64>,
    x0: &DVector<f64>,
    t_len: usize,
    p: &DMatrix<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    affine_blocked(a, Input::Zero, x0, t_len, Store::Projected(p))
}

/// The input of [`affine_blocked`].
#[derive(Clone, Copy)]
enum Input<'a> {
    /// b_t = 0.
    Zero,
    /// b_t = column t of the matrix.
    Columns(&'a DMatrix<f64>),
    /// b_t = p u_t.
    Mapped(&'a DMatrix<f64>, &'a DMatrix<f64>),
}

impl Input<'_> {
    /// `next = b_t` for the columns t = {t0 + b·L : b < NB}.
    fn write_strided(&self, next: &mut DMatrix<f64>, t0: usize, l: usize) {
        let nb = next.ncols();
        match *self {
            Input::Zero => next.fill(0.0),
            Input::Columns(b) => {
                let n = b.nrows();
                next.copy_from(&DMatrixView::<f64, Dyn, Dyn>::from_slice_with_strides(
                    &b.as_slice()[t0 * n..],
                    n,
                    nb,
                    1,
                    l * n,
                ))
            }
            Input::Mapped(p, u) => {
                let k = u.nrows();
                let uv = DMatrixView::<f64, Dyn, Dyn>::from_slice_with_strides(
                    &u.as_slice()[t0 * k..],
                    k,
                    nb,
                    1,
                    l * k,
                );
                gemm(mat_mut(next), 1.0, mat(p), mat(&uv), false);
            }
        }
    }
    /// `x = b_t`.
    fn write_column(&self, x: &mut DVector<f64>, t: usize) {
        match *self {
            Input::Zero => x.fill(0.0),
            Input::Columns(b) => x.copy_from(&b.column(t)),
            Input::Mapped(p, u) => x.gemv(1.0, p, &u.column(t), 0.0),
        }
    }
}

/// What [`affine_blocked`] stores.
#[derive(Clone, Copy)]
enum Store<'a> {
    /// Every state (n x (T+1)).
    Full,
    /// Nothing but the end value (returns a 0 x 0 matrix).
    End,
    /// `P x_t` for every t (q x (T+1)).
    Projected(&'a DMatrix<f64>),
}

/// The blocked recursion `x_{t+1} = a x_t + b_t`, T steps: the stored
/// sequence (see [`Store`]) and the end value x_T. The number of heap
/// allocations does not depend on T.
fn affine_blocked(
    a: &DMatrix<f64>,
    b: Input<'_>,
    x0: &DVector<f64>,
    t_len: usize,
    store: Store<'_>,
) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let l = 1usize << BLOCK_LOG2;
    let nb = t_len / l;
    let q = match store {
        Store::Full => n,
        Store::End => 0,
        Store::Projected(p) => p.nrows(),
    };
    let mut x = DMatrix::<f64>::zeros(q, if q > 0 { t_len + 1 } else { 0 });
    let mut last = x0.clone();
    let put = |x: &mut DMatrix<f64>, t: usize, v: &DVector<f64>| match store {
        Store::Full => x.column_mut(t).copy_from(v),
        Store::End => {}
        Store::Projected(p) => {
            let mut c = x.column_mut(t);
            c.gemv(1.0, p, v, 0.0);
        }
    };
    put(&mut x, 0, x0);
    let mut done = 0;
    if nb >= 2 && n > 0 {
        let mut cur = DMatrix::<f64>::zeros(n, nb);
        let mut next = DMatrix::<f64>::zeros(n, nb);
        // pass 1: zero-start particular solutions, end values p_b (the input
        // of step i of every block b is column b·L + i, a strided view)
        match b {
            Input::Zero => {}
            Input::Mapped(p, u) if p.ncols() < n => {
                // low-rank input: p_b = Σ_i a^{L−1−i} p u_{bL+i} = W U_b with
                // W = [a^{L−1}p, …, a p, p] (n x Lk) and U_b the L inputs of
                // block b stacked (contiguous in u): T·n·k multiply–adds
                // instead of T·n² (+ L·n²·k for W)
                let k = p.ncols();
                let mut w = DMatrix::<f64>::zeros(n, l * k);
                w.columns_mut((l - 1) * k, k).copy_from(p);
                for i in (0..l - 1).rev() {
                    let (left, right) = w.columns_range_pair_mut(i * k..(i + 1) * k, (i + 1) * k..);
                    let mut left = left;
                    gemm(
                        mat_mut(&mut left),
                        1.0,
                        mat(a),
                        mat(&right.columns(0, k)),
                        false,
                    );
                }
                let uv = DMatrixView::<f64, Dyn, Dyn>::from_slice_with_strides(
                    &u.as_slice()[..nb * l * k],
                    l * k,
                    nb,
                    1,
                    l * k,
                );
                gemm(mat_mut(&mut cur), 1.0, mat(&w), mat(&uv), false);
            }
            _ => {
                for i in 0..l {
                    b.write_strided(&mut next, i, l);
                    gemm(mat_mut(&mut next), 1.0, mat(a), mat(&cur), true);
                    std::mem::swap(&mut cur, &mut next);
                }
            }
        }
        let mut al = a.clone();
        for _ in 0..BLOCK_LOG2 {
            al = &al * &al;
        }
        // block starts s_b (column b), s_0 = x0
        let mut starts = DMatrix::<f64>::zeros(n, nb + 1);
        starts.column_mut(0).copy_from(x0);
        for blk in 0..nb {
            let (prev, mut rest) = starts.columns_range_pair_mut(blk, blk + 1..);
            let mut dst = rest.column_mut(0);
            dst.copy_from(&cur.column(blk));
            dst.gemv(1.0, &al, &prev, 1.0);
        }
        done = nb * l;
        last.copy_from(&starts.column(nb));
        if let (Input::Zero, Store::Projected(p)) = (b, store) {
            // projected powers: P aⁱ s_b for all blocks at once,
            // [P; P a; …; P a^{L−1}] (Lq x n) times the starts (n x NB) into
            // X viewed as (Lq x NB) (the L columns of a block are contiguous):
            // T·q·n multiply–adds instead of T·n² (+ L·n²·q)
            let mut pat = DMatrix::<f64>::zeros(n, l * q);
            pat.columns_mut(0, q).copy_from(&p.transpose());
            for i in 1..l {
                let (left, right) = pat.columns_range_pair_mut((i - 1) * q..i * q, i * q..);
                let mut right = right;
                gemm(
                    mat_mut(&mut right.columns_mut(0, q)),
                    1.0,
                    mat(a).transpose(),
                    mat(&left),
                    false,
                );
            }
            cur.copy_from(&starts.columns(0, nb));
            let xs = x.as_mut_slice();
            let mut dst = nalgebra::DMatrixViewMut::<f64, Dyn, Dyn>::from_slice_with_strides_mut(
                &mut xs[..nb * l * q],
                l * q,
                nb,
                1,
                l * q,
            );
            gemm(
                mat_mut(&mut dst),
                1.0,
                mat(&pat).transpose(),
                mat(&cur),
                false,
            );
            put(&mut x, done, &last);
        } else if q > 0 {
            // pass 2: the recursion from the true starts, stored in X
            cur.copy_from(&starts.columns(0, nb));
            let xs = x.as_mut_slice();
            for i in 0..l {
                let mut dst =
                    nalgebra::DMatrixViewMut::<f64, Dyn, Dyn>::from_slice_with_strides_mut(
                        &mut xs[i * q..],
                        q,
                        nb,
                        1,
                        l * q,
                    );
                match store {
                    Store::Projected(p) => gemm(mat_mut(&mut dst), 1.0, mat(p), mat(&cur), false),
                    _ => dst.copy_from(&cur),
                }
                if i + 1 < l {
                    match b {
                        Input::Zero => gemm(mat_mut(&mut next), 1.0, mat(a), mat(&cur), false),
                        _ => {
                            b.write_strided(&mut next, i, l);
                            gemm(mat_mut(&mut next), 1.0, mat(a), mat(&cur), true);
                        }
                    }
                    std::mem::swap(&mut cur, &mut next);
                }
            }
            put(&mut x, done, &last);
        }
    }
    let mut xn = DVector::<f64>::zeros(n);
    for t in done..t_len {
        b.write_column(&mut xn, t);
        xn.gemv(1.0, a, &last, 1.0);
        last.copy_from(&xn);
        put(&mut x, t + 1, &xn);
    }
    (x, last)
}

/// Minimum-norm solution of the symmetric PSD system `h z = rhs`, and h⁺.
pub(crate) fn psd_solve(h: &DMatrix<f64>, rhs: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
    if let Some(ch) = Cholesky::new(h.clone()) {
        return (ch.solve(rhs), ch.inverse());
    }
    let pinv = psd_pinv(h);
    (&pinv * rhs, pinv)
}

/// Pseudo-inverse of a symmetric PSD matrix by eigen-decomposition,
/// eigenvalues below 1e-12 of the largest dropped.
pub(crate) fn psd_pinv(h: &DMatrix<f64>) -> DMatrix<f64> {
    let eig = h.clone().symmetric_eigen();
    let tol = 1e-12 * eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let n = h.nrows();
    let mut pinv = DMatrix::zeros(n, n);
    for i in 0..n {
        let e = eig.eigenvalues[i];
        if e > tol {
            let v = eig.eigenvectors.column(i);
            pinv.ger(1.0 / e, &v, &v, 1.0);
        }
    }
    pinv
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

/// Cost terms of a trajectory.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CostTerms {
    /// Σ (y − ŷ)ᵀλ1(y − ŷ) (ρ², the squared whitened residual norm).
    pub residual: f64,
    /// Σ fᵀλ2f (η², zeroth-order penalty).
    pub penalty: f64,
    /// Σ Δfᵀλd Δf (first-order penalty).
    pub difference: f64,
    /// Initial-state prior term.
    pub prior: f64,
    /// Dummy displacement measurement term Σ_n Σ_i (x_{n,i}/σ_i)² (0 without
    /// [`crate::problem::DummyDisplacements`]).
    #[serde(default)]
    pub dummy: f64,
    /// Sum of the above: the Tikhonov cost E.
    pub total: f64,
}

/// Forward pass: states z (nz x N), forces f (m x N), and the cost terms
/// (computed after the loop with matrix products).
pub(crate) fn forward(
    lq: &Lq,
    bw: &Backward,
    z1: &DVector<f64>,
    prior: f64,
) -> (DMatrix<f64>, DMatrix<f64>, CostTerms) {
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
    for n in start..nn {
        let k = bw.gain(lq, n);
        f.copy_from(&bw.kvec.column(n));
        f.gemv(-1.0, &k, &z, 1.0);
        zs.column_mut(n).copy_from(&z);
        fs.column_mut(n).copy_from(&f);
        znew.gemv(1.0, &lq.c, &z, 0.0);
        znew.gemv(1.0, &lq.d, &f, 1.0);
        std::mem::swap(&mut z, &mut znew);
    }
    let ct = trajectory_cost_z(lq, &zs, &fs, prior);
    (zs, fs, ct)
}

/// Cost terms of a z-trajectory (z = x, or [x; f_{n−1}] with first-order weights).
pub(crate) fn trajectory_cost_z(
    lq: &Lq,
    zs: &DMatrix<f64>,
    fs: &DMatrix<f64>,
    prior: f64,
) -> CostTerms {
    fit_and_cost(lq, zs, fs, prior).1
}

/// The fitted scaled outputs `Gz z_n + J f_n` (p x N, without the
/// known-input response) and the cost terms of the trajectory.
pub(crate) fn fit_and_cost(
    lq: &Lq,
    zs: &DMatrix<f64>,
    fs: &DMatrix<f64>,
    prior: f64,
) -> (DMatrix<f64>, CostTerms) {
    let (p, m, nn) = (lq.p, lq.m, lq.n_steps);
    let mut fit = DMatrix::<f64>::zeros(p, nn);
    gemm(mat_mut(&mut fit), 1.0, mat(&lq.gz), mat(zs), false);
    gemm(mat_mut(&mut fit), 1.0, mat(&lq.j), mat(fs), true);
    let lam1_diagonal = (0..p).all(|j| (0..p).all(|i| i == j || lq.lam1[(i, j)] == 0.0));
    let residual = if lam1_diagonal {
        // Σ_n Σ_i λ1_ii (y − ŷ)²_{n,i} (the usual per-sensor noise weights)
        let d = lq.lam1.diagonal();
        lq.y.as_slice()
            .chunks_exact(p.max(1))
            .zip(fit.as_slice().chunks_exact(p.max(1)))
            .map(|(yc, fc)| {
                yc.iter()
                    .zip(fc)
                    .zip(d.iter())
                    .map(|((y, f), w)| w * (y - f) * (y - f))
                    .sum::<f64>()
            })
            .sum()
    } else {
        let r = &lq.y - &fit;
        let mut lr = DMatrix::<f64>::zeros(p, nn);
        gemm(mat_mut(&mut lr), 1.0, mat(&lq.lam1), mat(&r), false);
        lr.dot(&r)
    };
    let mut lf = DMatrix::<f64>::zeros(m, nn);
    gemm(mat_mut(&mut lf), 1.0, mat(&lq.lam2), mat(fs), false);
    let penalty = lf.dot(fs);
    let difference = match &lq.lamd {
        Some(ld) => {
            let df = fs - zs.rows(lq.nx, lq.m);
            (ld * &df).component_mul(&df).sum()
        }
        None => 0.0,
    };
    // Σ_n Σ_i w_i (z_{n,i} + xu_{n,i})², column by column (column-major)
    let mut dummy = 0.0;
    if !lq.dummy.is_empty() {
        let nz = zs.nrows();
        let zsl = zs.as_slice();
        let xul = lq.xu.as_slice();
        let nxu = lq.xu.nrows();
        for c in 0..nn {
            let zc = &zsl[c * nz..(c + 1) * nz];
            for &(i, w) in &lq.dummy {
                let v = if lq.has_known_response {
                    zc[i] + xul[c * nxu + i]
                } else {
                    zc[i]
                };
                dummy += w * v * v;
            }
        }
    }
    (
        fit,
        CostTerms {
            residual,
            penalty,
            difference,
            prior,
            dummy,
            total: residual + penalty + difference + prior + dummy,
        },
    )
}

/// Forward covariance pass: posterior standard deviation of each scaled force
/// (m x N) and the influence-matrix trace `tr H = Σ_n tr(λ1 [Gz J] Cov[z_n; f_n] [Gz J]ᵀ)`
/// (REFERENCE-inverse §3, GCV); with `combos = (E, F)` (q x nz, q x m, scaled
/// coordinates) also the standard deviation of each combination `E z_n + F f_n`
/// (q x N): `Var = diag(E P Eᵀ − E P Kᵀ Fᵀ − F K P Eᵀ + F Cov f Fᵀ)`, since
/// `f_n | z_n ~ N(k_n − K_n z_n, W_n⁻¹)` gives `Cov(z_n, f_n) = −P_n K_nᵀ`.
/// Needs the W_n⁻¹ of the backward pass.
pub(crate) fn covariance(
    lq: &Lq,
    bw: &Backward,
    p1: &DMatrix<f64>,
    combos: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
) -> Result<(DMatrix<f64>, f64, Option<DMatrix<f64>>)> {
    let (nz, m, p, nn) = (lq.nz, lq.m, lq.p, lq.n_steps);
    let mut pm = p1.clone();
    let mut pnew = DMatrix::zeros(nz, nz);
    let mut kp = DMatrix::zeros(m, nz);
    let mut covf = DMatrix::zeros(m, m);
    let mut acl = DMatrix::zeros(nz, nz);
    let mut ap = DMatrix::zeros(nz, nz);
    let mut dw = DMatrix::zeros(nz, m);
    let mut gp = DMatrix::zeros(p, nz);
    let mut mo = DMatrix::zeros(p, p);
    let mut gk = DMatrix::zeros(p, m);
    let mut x = DMatrix::zeros(p, p);
    let mut jc = DMatrix::zeros(p, m);
    let mut sig = DMatrix::zeros(m, nn);
    let mut trace = 0.0;
    let q = combos.map_or(0, |(e, _)| e.nrows());
    let mut csig = DMatrix::zeros(q, nn);
    let mut ep = DMatrix::zeros(q, nz); // E P
    let mut fk = DMatrix::zeros(q, nz); // F K P
    let mut fc = DMatrix::zeros(q, m); // F Cov f
    for n in 0..nn {
        let k = bw.gain(lq, n);
        let wi = bw.winv(lq, n).ok_or_else(|| InverseError::Invalid {
            field: "covariance".into(),
            reason: "backward pass was run without W⁻¹ storage".into(),
        })?;
        gemm(mat_mut(&mut kp), 1.0, mat(&k), mat(&pm), false);
        covf.copy_from(&wi);
        gemm(mat_mut(&mut covf), 1.0, mat(&kp), mat(&k).transpose(), true);
        for i in 0..m {
            sig[(i, n)] = covf[(i, i)].max(0.0).sqrt();
        }
        if let Some((e, f)) = combos {
            gemm(mat_mut(&mut ep), 1.0, mat(e), mat(&pm), false);
            gemm(mat_mut(&mut fk), 1.0, mat(f), mat(&kp), false);
            gemm(mat_mut(&mut fc), 1.0, mat(f), mat(&covf), false);
            for r in 0..q {
                let v = ep.row(r).dot(&e.row(r)) - 2.0 * fk.row(r).dot(&e.row(r))
                    + fc.row(r).dot(&f.row(r));
                csig[(r, n)] = v.max(0.0).sqrt();
            }
        }
        // output covariance: Gz P Gzᵀ − Gz (KP)ᵀ Jᵀ − J (KP) Gzᵀ + J Covf Jᵀ
        gemm(mat_mut(&mut gp), 1.0, mat(&lq.gz), mat(&pm), false);
        gemm(
            mat_mut(&mut mo),
            1.0,
            mat(&gp),
            mat(&lq.gz).transpose(),
            false,
        );
        gemm(
            mat_mut(&mut gk),
            1.0,
            mat(&lq.gz),
            mat(&kp).transpose(),
            false,
        );
        gemm(
            mat_mut(&mut x),
            1.0,
            mat(&gk),
            mat(&lq.j).transpose(),
            false,
        );
        gemm(mat_mut(&mut jc), 1.0, mat(&lq.j), mat(&covf), false);
        gemm(
            mat_mut(&mut mo),
            1.0,
            mat(&jc),
            mat(&lq.j).transpose(),
            true,
        );
        // tr(λ1 (mo − x − xᵀ)), λ1 symmetric
        for c in 0..p {
            for r in 0..p {
                trace += lq.lam1[(r, c)] * (mo[(c, r)] - x[(c, r)] - x[(r, c)]);
            }
        }
        acl.copy_from(&lq.c);
        gemm(mat_mut(&mut acl), -1.0, mat(&lq.d), mat(&k), true);
        gemm(mat_mut(&mut ap), 1.0, mat(&acl), mat(&pm), false);
        gemm(
            mat_mut(&mut pnew),
            1.0,
            mat(&ap),
            mat(&acl).transpose(),
            false,
        );
        gemm(mat_mut(&mut dw), 1.0, mat(&lq.d), mat(&wi), false);
        gemm(
            mat_mut(&mut pnew),
            1.0,
            mat(&dw),
            mat(&lq.d).transpose(),
            true,
        );
        symmetrize_into(&pnew, &mut pm);
    }
    Ok((sig, trace, combos.map(|_| csig)))
}

/// Steady-state gain K∞ from the Riccati fixed point, by the structure-preserving
/// doubling algorithm (Chu, Fan, Lin & Wang 2004, "Structure-preserving
/// algorithms for periodic discrete-time algebraic Riccati equations",
/// Int. J. Control 77(8):767–788; here the non-periodic case):
/// with the cross term removed, `Ā = C − D Qff⁻¹ Qfz`, `G = D Qff⁻¹ Dᵀ`,
/// `H = Qzz − Qzf Qff⁻¹ Qfz`, iterate
/// `A' = A (I+GH)⁻¹ A`, `G' = G + A (I+GH)⁻¹ G Aᵀ`, `H' = H + Aᵀ H (I+GH)⁻¹ A`;
/// `H_k` is the finite-horizon `R` after 2^k steps, so it converges to R∞.
///
/// [`Dare`] holds R∞, K∞ and the quantities the exact steady sweep
/// ([`steady_exact`]) needs.
#[derive(Debug, Clone)]
pub(crate) struct Dare {
    /// Orthonormal basis Uo (nz x r) of the cost-observable subspace.
    pub uo: DMatrix<f64>,
    /// R∞ in that basis (r x r): R∞ = Uo Ro Uoᵀ.
    pub ro: DMatrix<f64>,
    /// R∞ (nz x nz).
    pub r: DMatrix<f64>,
    /// K∞ = W∞⁻¹Σ∞ᵀ (m x nz).
    pub k: DMatrix<f64>,
    /// W∞⁻¹ (m x m).
    pub winv: DMatrix<f64>,
    /// Closed loop Acl = C − D K∞ and its transpose.
    pub acl: DMatrix<f64>,
    pub aclt: DMatrix<f64>,
    /// Closed loop on the cost-observable subspace, Ao = Uoᵀ Acl Uo (r x r);
    /// Uoᵀ Acl = Ao Uoᵀ because the complement of Uo is Acl-invariant.
    pub ao: DMatrix<f64>,
    /// Relative residual of the Riccati map at R∞, ‖ℛ(R∞) − R∞‖_F / ‖R∞‖_F.
    pub residual: f64,
    /// Relative invariance defect ‖Uoᵀ Acl − Ao Uoᵀ‖_F / ‖Acl‖_F.
    pub invariance: f64,
}

/// Largest relative fixed-point residual ‖ℛ(R∞) − R∞‖/‖R∞‖ of the DARE
/// solution and invariance defect of its cost-observable subspace for which
/// `dp-steady` uses the terminal-corrected steady sweep ([`steady_exact`])
/// as it is; above it, [`steady_refined`] refines the sweep's result with the
/// true cost gradient. Both are ~1e-15 on well-posed problems (paper27 with
/// dummy displacements: 2e-15). Models with nearly unobservable marginal
/// modes (paper27's free-floating rigid-body displacements, seen by the
/// axle-box accelerometers at 1e-7 … 1e-4 of ‖Q‖, and the yaw-damper series
/// states) amplify the residual into the forces: without dummies a residual
/// of 3.4e-12 (axle boxes, doubling stagnates) gave 9.4e-6 and an invariance
/// defect of 1.8e-10 (all sensors) 4e-6, i.e. an amplification of ~3e6; with
/// 1e-13 that is ≤ 3e-7, below the 1e-6 of the `dp-steady` contract.
pub(crate) const DARE_TOL: f64 = 1e-13;

impl Dare {
    /// Accurate enough for [`steady_exact`] (see [`DARE_TOL`]).
    pub fn usable(&self) -> bool {
        self.residual <= DARE_TOL && self.invariance <= DARE_TOL
    }
}

/// Steady-state Riccati solution by doubling on the cost-observable subspace
/// (the doubling above), with K∞, W∞⁻¹, the closed loop and two checks of
/// the result (fixed-point residual and invariance of the subspace).
pub(crate) fn steady_dare(lq: &Lq) -> Result<Dare> {
    steady_dare_in(lq, cost_observable_basis(lq))
}

/// [`steady_dare`] with the cost-observable basis given (it depends on C and
/// the row space of the stage weights only, not on the factor λ).
pub(crate) fn steady_dare_in(lq: &Lq, uo: DMatrix<f64>) -> Result<Dare> {
    // The subspace the stage cost never sees (rigid-body displacement/velocity
    // seen only through accelerations) stays exactly outside R_n; solving the
    // DARE on the observable part only keeps doubling from amplifying rounding
    // through the Jordan growth of the rigid-body block.
    let red = |mm: &DMatrix<f64>| uo.transpose() * mm * &uo;
    let c_o = red(&lq.c);
    let d_o = uo.transpose() * &lq.d;
    let qzz_o = red(&lq.qzz);
    let qzf_o = uo.transpose() * &lq.qzf;
    let r_o = sda(&c_o, &d_o, &qzz_o, &qzf_o, &lq.qff)?;
    dare_from_ro(lq, uo, r_o)
}

/// [`Dare`] from R∞ given in the basis Uo (gains, closed loop, checks).
pub(crate) fn dare_from_ro(lq: &Lq, uo: DMatrix<f64>, r_o: DMatrix<f64>) -> Result<Dare> {
    let ro = 0.5 * (&r_o + r_o.transpose());
    let r = &uo * &ro * uo.transpose();
    let r = 0.5 * (&r + r.transpose());
    let rd = &r * &lq.d;
    let w = &lq.qff + &lq.dt * &rd;
    let sigma = &lq.qzf + &lq.ct * &rd;
    let chol = Cholesky::new(w).ok_or_else(|| InverseError::NotPositiveDefinite {
        what: "steady W∞".into(),
        at: String::new(),
    })?;
    let k = chol.solve(&sigma.transpose());
    let winv = chol.inverse();
    let winv = 0.5 * (&winv + winv.transpose());
    // one step of the Riccati map from R∞: Qzz + CᵀR∞C − Σ∞K∞
    let rmap = &lq.qzz + &lq.ct * &r * &lq.c - &sigma * &k;
    let residual = (&rmap - &r).norm() / r.norm().max(f64::MIN_POSITIVE);
    let acl = &lq.c - &lq.d * &k;
    let ao = uo.transpose() * &acl * &uo;
    let invariance =
        (uo.transpose() * &acl - &ao * uo.transpose()).norm() / acl.norm().max(f64::MIN_POSITIVE);
    Ok(Dare {
        aclt: acl.transpose(),
        acl,
        uo,
        ro,
        r,
        k,
        winv,
        ao,
        residual,
        invariance,
    })
}

/// Orthonormal basis (nz x r) of the cost-observable subspace: the smallest
/// Cᵀ-invariant subspace containing the row space of `[Qzz; Qfz]`; its
/// complement is the largest C-invariant subspace on which the stage cost
/// vanishes. Built by the orthogonal staircase (Van Dooren 1981, "The
/// generalized eigenstructure problem in linear system theory", IEEE TAC
/// 26(1):111–129): new directions `(Cᵀ − I)U_new`, projected on the complement
/// of the basis found so far, rank-decided by SVD (relative tolerance 1e-9).
/// Using `Cᵀ − I` (same Krylov space as `Cᵀ`) keeps the new components
/// O(h‖A‖) instead of burying them under `Cᵀ ≈ I`.
pub(crate) fn cost_observable_basis(lq: &Lq) -> DMatrix<f64> {
    let nz = lq.nz;
    let mut q = DMatrix::zeros(nz + lq.m, nz);
    q.view_mut((0, 0), (nz, nz)).copy_from(&lq.qzz);
    q.view_mut((nz, 0), (lq.m, nz)).copy_from(&lq.qfz);
    let orth = |m: DMatrix<f64>, tol: f64| -> DMatrix<f64> {
        if m.ncols() == 0 {
            return DMatrix::zeros(nz, 0);
        }
        let svd = m.svd(true, false);
        let u = svd.u.expect("u");
        let keep: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&i| svd.singular_values[i] > tol)
            .collect();
        DMatrix::from_fn(nz, keep.len(), |r, c| u[(r, keep[c])])
    };
    let qt = q.transpose();
    let qn = qt.norm().max(f64::MIN_POSITIVE);
    let mut basis = orth(qt, 1e-9 * qn);
    let mut new = basis.clone();
    let cmi = &lq.ct - DMatrix::<f64>::identity(nz, nz);
    let cn = cmi.norm().max(f64::MIN_POSITIVE);
    while new.ncols() > 0 && basis.ncols() < nz {
        let mut cand = &cmi * &new;
        for _ in 0..2 {
            let proj = &basis * (basis.transpose() * &cand);
            cand -= proj;
        }
        new = orth(cand, 1e-9 * cn);
        if new.ncols() == 0 {
            break;
        }
        let mut b2 = DMatrix::zeros(nz, basis.ncols() + new.ncols());
        b2.columns_mut(0, basis.ncols()).copy_from(&basis);
        b2.columns_mut(basis.ncols(), new.ncols()).copy_from(&new);
        basis = b2;
    }
    if basis.ncols() == nz {
        // everything is cost-observable: the exact identity basis (no
        // orthogonalization rounding in the invariance check)
        return DMatrix::identity(nz, nz);
    }
    basis
}

/// The doubling iteration (see [`Dare`]) on the reduced matrices: H_k after
/// convergence (relative change < 1e-15); when the change stagnates by
/// rounding (paper27 without dummies: ‖A_k‖ grows to 1e5 through the nearly
/// defective marginal modes), the iterate of smallest change, if that change
/// is below 1e-2 (the caller's residual checks decide), else an error.
fn sda(
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    qzz: &DMatrix<f64>,
    qzf: &DMatrix<f64>,
    qff: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let nz = c.nrows();
    let qff_ch = Cholesky::new(qff.clone()).ok_or_else(|| InverseError::NotPositiveDefinite {
        what: "Qff = Jᵀλ1J + λ2 (+ λd): dp-steady needs a force weight or full-rank feedthrough"
            .into(),
        at: String::new(),
    })?;
    let qi_qfz = qff_ch.solve(&qzf.transpose());
    let mut a = c - d * &qi_qfz;
    let mut g = d * qff_ch.solve(&d.transpose());
    let mut h = qzz - qzf * &qi_qfz;
    let id = DMatrix::<f64>::identity(nz, nz);
    let mut change = f64::INFINITY;
    let mut converged = false;
    let mut best = (f64::INFINITY, h.clone());
    for _ in 0..64 {
        let wm = &id + &g * &h;
        let lu = wm.lu();
        let wa = lu.solve(&a).ok_or_else(|| InverseError::Invalid {
            field: "DARE".into(),
            reason: "I + GH singular in the doubling iteration".into(),
        })?;
        let wg = lu.solve(&g).ok_or_else(|| InverseError::Invalid {
            field: "DARE".into(),
            reason: "I + GH singular in the doubling iteration".into(),
        })?;
        let h_new = &h + a.transpose() * &h * &wa;
        let g_new = &g + &a * &wg * a.transpose();
        let a_new = &a * &wa;
        change = (&h_new - &h).norm() / h_new.norm().max(f64::MIN_POSITIVE);
        h = 0.5 * (&h_new + h_new.transpose());
        if change < best.0 {
            best = (change, h.clone());
        }
        g = 0.5 * (&g_new + g_new.transpose());
        a = a_new;
        if change < 1e-15 {
            converged = true;
            break;
        }
    }
    if !converged && change > 1e-12 {
        if best.0 <= 1e-2 {
            // stagnation by rounding (weakly observed marginal modes): the
            // iterate of smallest change; its residual is checked by the caller
            // (steady_refined accepts residuals up to REFINE_TOL)
            return Ok(best.1);
        }
        return Err(InverseError::NoConvergence {
            what: "steady-state Riccati (doubling)".into(),
            iterations: 64,
            change,
        });
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked recursion equals the step-by-step one (up to rounding),
    /// for record lengths with and without a partial last block.
    #[test]
    fn affine_recursion_equals_the_sequential_recursion() {
        let n = 7;
        // a rotation-like, slightly damped matrix (|eigenvalues| = 0.999) with a
        // non-normal coupling, and a pseudo-random input (no rand dependency
        // in the library: a fixed linear congruential sequence)
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut a = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            let th = 0.01 * (i + 1) as f64;
            a[(i, i)] = 0.999 * th.cos();
            if i + 1 < n {
                a[(i, i + 1)] = 0.3;
            }
        }
        a[(n - 1, 0)] = -0.999 * 0.01f64.sin();
        for t_len in [1usize, 127, 128, 1000, 1089] {
            let b = DMatrix::from_fn(n, t_len, |_, _| next());
            let x0 = DVector::from_fn(n, |_, _| next());
            let xb = affine_recursion(&a, &b, &x0);
            let mut x = x0.clone();
            let mut err: f64 = (xb.column(0) - &x).amax();
            for t in 0..t_len {
                x = &a * &x + b.column(t);
                err = err.max((xb.column(t + 1) - &x).amax());
            }
            let scale = xb.amax();
            assert!(err <= 1e-12 * scale, "T = {t_len}: {err:e} (scale {scale})");
            // the variants: input p u_t (all states / end value only),
            // projections P x_t, and projected powers P aᵗ x0
            let p = DMatrix::from_fn(n, 3, |_, _| next());
            let u = DMatrix::from_fn(3, t_len, |_, _| next());
            let pu = &p * &u;
            let full = affine_recursion(&a, &pu, &x0);
            let mapped = affine_recursion_mapped(&a, &p, &u, &x0);
            let end = affine_end_mapped(&a, &p, &u, &x0);
            let pr = DMatrix::from_fn(2, n, |_, _| next());
            let (proj, last) = affine_projected(&a, &pu, &x0, &pr);
            let fs = full.amax();
            assert!(
                (&mapped - &full).amax() <= 1e-12 * fs,
                "T = {t_len}: mapped"
            );
            assert!(
                (&end - full.column(t_len)).amax() <= 1e-12 * fs,
                "T = {t_len}: end"
            );
            assert!((&last - full.column(t_len)).amax() <= 1e-12 * fs);
            assert!((&proj - &pr * &full).amax() <= 1e-12 * fs * pr.amax() * n as f64);
            let (pw, pw_last) = power_projected(&a, &x0, t_len, &pr);
            let mut xp = x0.clone();
            let mut perr: f64 = (pw.column(0) - &pr * &xp).amax();
            let mut xmax = xp.amax();
            for t in 0..t_len {
                xp = &a * &xp;
                xmax = xmax.max(xp.amax());
                perr = perr.max((pw.column(t + 1) - &pr * &xp).amax());
            }
            // (this non-normal a amplifies x0 by ~1e6 before decaying)
            let tol = 1e-12 * xmax * pr.amax() * n as f64;
            assert!(perr <= tol, "T = {t_len}: powers {perr:e} (tol {tol:e})");
            assert!((&pw_last - &xp).amax() <= 1e-12 * xmax);
        }
    }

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
        let (zs, fs, _) = forward(lq, &bw, &z1, prior);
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
