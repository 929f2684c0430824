//! Forward covariance pass of the Tikhonov solution ([`super`]) read as a
//! posterior (`docs/inverse.md §1.7`, MAP ≡ smoother): the posterior is
//! Markov in z, `f_n | z_n ~ N(k_n − K_n z_n, W_n⁻¹)`, whence
//! `Cov f_n = W_n⁻¹ + K_n P_n K_nᵀ` and
//! `P_{n+1} = (C − DK_n)P_n(C − DK_n)ᵀ + DW_n⁻¹Dᵀ` from the posterior
//! covariance P_1 of the initial state. Also the trace of the influence
//! matrix for GCV (`docs/inverse.md §3`).
//!
//! Units: scaled variables ([`super`] § Units); the caller maps the standard
//! deviations back with the scales.

use nalgebra::{DMatrix, DVector};

use super::CostTerms;
use super::riccati::{Backward, Gains, forward_hooked};
use super::{Lq, symmetrize_into};
use crate::error::{InverseError, Result};
use crate::matmul::{gemm, mat, mat_mut};

/// Forward covariance pass: posterior standard deviation of each scaled force
/// (m x N) and the influence-matrix trace `tr H = Σ_n tr(λ1 [Gz J] Cov[z_n; f_n] [Gz J]ᵀ)`
/// (`docs/inverse.md §3`, GCV); with `combos = (E, F)` (q x nz, q x m, scaled
/// coordinates) also the standard deviation of each combination `E z_n + F f_n`
/// (q x N): `Var = diag(E P Eᵀ − E P Kᵀ Fᵀ − F K P Eᵀ + F Cov f Fᵀ)`, since
/// `f_n | z_n ~ N(k_n − K_n z_n, W_n⁻¹)` gives `Cov(z_n, f_n) = −P_n K_nᵀ`.
/// Needs the W_n⁻¹ of the backward pass (kept, or recomputed from its
/// checkpoints, [`Gains`]).
pub(crate) fn covariance(
    lq: &Lq,
    bw: &Backward,
    p1: &DMatrix<f64>,
    combos: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
) -> Result<(DMatrix<f64>, f64, Option<DMatrix<f64>>)> {
    let mut pass = CovariancePass::new(lq, p1, combos);
    let mut gs = Gains::new(lq, bw);
    for n in 0..lq.n_steps {
        gs.load(n)?;
        pass.step(lq, n, &gs)?;
    }
    Ok(pass.finish())
}

/// The forward pass ([`super::riccati::forward`]) and the covariance pass
/// ([`covariance`]) in one sweep over the gains, so that the exact pass's
/// blocks are recomputed from their checkpoints once for both
/// (`super::riccati` module doc, "Storage"). The same values as the two
/// passes one after the other. For the time-varying gains only (no frozen
/// steady part).
#[allow(clippy::type_complexity)]
pub(crate) fn forward_and_covariance(
    lq: &Lq,
    bw: &Backward,
    z1: &DVector<f64>,
    prior: f64,
    p1: &DMatrix<f64>,
    combos: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
) -> Result<(
    (DMatrix<f64>, DMatrix<f64>, CostTerms),
    (DMatrix<f64>, f64, Option<DMatrix<f64>>),
)> {
    if bw.switch > 0 {
        return Err(InverseError::Invalid {
            field: "covariance".into(),
            reason: "the joint forward and covariance sweep needs time-varying gains on every step"
                .into(),
        });
    }
    let mut pass = CovariancePass::new(lq, p1, combos);
    let fw = forward_hooked(lq, bw, z1, prior, &mut |n, gs| pass.step(lq, n, gs))?;
    Ok((fw, pass.finish()))
}

/// The state and buffers of the covariance pass.
struct CovariancePass {
    pm: DMatrix<f64>,
    pnew: DMatrix<f64>,
    kp: DMatrix<f64>,
    covf: DMatrix<f64>,
    acl: DMatrix<f64>,
    ap: DMatrix<f64>,
    dw: DMatrix<f64>,
    gp: DMatrix<f64>,
    mo: DMatrix<f64>,
    gk: DMatrix<f64>,
    x: DMatrix<f64>,
    jc: DMatrix<f64>,
    sig: DMatrix<f64>,
    trace: f64,
    combos: Option<(DMatrix<f64>, DMatrix<f64>)>,
    csig: DMatrix<f64>,
    ep: DMatrix<f64>,
    fk: DMatrix<f64>,
    fc: DMatrix<f64>,
}

impl CovariancePass {
    fn new(lq: &Lq, p1: &DMatrix<f64>, combos: Option<(&DMatrix<f64>, &DMatrix<f64>)>) -> Self {
        let (nz, m, p, nn) = (lq.nz, lq.m, lq.p, lq.n_steps);
        let q = combos.map_or(0, |(e, _)| e.nrows());
        Self {
            pm: p1.clone(),
            pnew: DMatrix::zeros(nz, nz),
            kp: DMatrix::zeros(m, nz),
            covf: DMatrix::zeros(m, m),
            acl: DMatrix::zeros(nz, nz),
            ap: DMatrix::zeros(nz, nz),
            dw: DMatrix::zeros(nz, m),
            gp: DMatrix::zeros(p, nz),
            mo: DMatrix::zeros(p, p),
            gk: DMatrix::zeros(p, m),
            x: DMatrix::zeros(p, p),
            jc: DMatrix::zeros(p, m),
            sig: DMatrix::zeros(m, nn),
            trace: 0.0,
            combos: combos.map(|(e, f)| (e.clone(), f.clone())),
            csig: DMatrix::zeros(q, nn),
            ep: DMatrix::zeros(q, nz), // E P
            fk: DMatrix::zeros(q, nz), // F K P
            fc: DMatrix::zeros(q, m),  // F Cov f
        }
    }

    fn finish(self) -> (DMatrix<f64>, f64, Option<DMatrix<f64>>) {
        let csig = self.combos.as_ref().map(|_| self.csig);
        (self.sig, self.trace, csig)
    }

    /// Step n with the gains of step n loaded in `gs`.
    fn step(&mut self, lq: &Lq, n: usize, gs: &Gains) -> Result<()> {
        let (m, p, nn) = (lq.m, lq.p, lq.n_steps);
        crate::progress::report(crate::progress::Pass::Covariance, n + 1, nn);
        let k = gs.gain(n);
        let wi = gs.winv(n).ok_or_else(|| InverseError::Invalid {
            field: "covariance".into(),
            reason: "backward pass was run without W⁻¹ storage".into(),
        })?;
        let Self {
            pm,
            pnew,
            kp,
            covf,
            acl,
            ap,
            dw,
            gp,
            mo,
            gk,
            x,
            jc,
            sig,
            trace,
            combos,
            csig,
            ep,
            fk,
            fc,
        } = self;
        gemm(mat_mut(kp), 1.0, mat(&k), mat(pm), false);
        covf.copy_from(&wi);
        gemm(mat_mut(covf), 1.0, mat(kp), mat(&k).transpose(), true);
        for i in 0..m {
            sig[(i, n)] = covf[(i, i)].max(0.0).sqrt();
        }
        if let Some((e, f)) = combos.as_ref() {
            gemm(mat_mut(ep), 1.0, mat(e), mat(pm), false);
            gemm(mat_mut(fk), 1.0, mat(f), mat(kp), false);
            gemm(mat_mut(fc), 1.0, mat(f), mat(covf), false);
            for r in 0..e.nrows() {
                let v = ep.row(r).dot(&e.row(r)) - 2.0 * fk.row(r).dot(&e.row(r))
                    + fc.row(r).dot(&f.row(r));
                csig[(r, n)] = v.max(0.0).sqrt();
            }
        }
        // output covariance: Gz P Gzᵀ − Gz (KP)ᵀ Jᵀ − J (KP) Gzᵀ + J Covf Jᵀ
        gemm(mat_mut(gp), 1.0, mat(&lq.gz), mat(pm), false);
        gemm(mat_mut(mo), 1.0, mat(gp), mat(&lq.gz).transpose(), false);
        gemm(mat_mut(gk), 1.0, mat(&lq.gz), mat(kp).transpose(), false);
        gemm(mat_mut(x), 1.0, mat(gk), mat(&lq.j).transpose(), false);
        gemm(mat_mut(jc), 1.0, mat(&lq.j), mat(covf), false);
        gemm(mat_mut(mo), 1.0, mat(jc), mat(&lq.j).transpose(), true);
        // tr(λ1 (mo − x − xᵀ)), λ1 symmetric
        for c in 0..p {
            for r in 0..p {
                *trace += lq.lam1[(r, c)] * (mo[(c, r)] - x[(c, r)] - x[(r, c)]);
            }
        }
        acl.copy_from(&lq.c);
        gemm(mat_mut(acl), -1.0, mat(&lq.d), mat(&k), true);
        gemm(mat_mut(ap), 1.0, mat(acl), mat(pm), false);
        gemm(mat_mut(pnew), 1.0, mat(ap), mat(acl).transpose(), false);
        gemm(mat_mut(dw), 1.0, mat(&lq.d), mat(&wi), false);
        gemm(mat_mut(pnew), 1.0, mat(dw), mat(&lq.d).transpose(), true);
        symmetrize_into(pnew, pm);
        Ok(())
    }
}
