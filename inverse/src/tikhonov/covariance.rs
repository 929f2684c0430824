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

use nalgebra::DMatrix;

use super::riccati::{Backward, Gains};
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
    let mut gs = Gains::new(lq, bw);
    for n in 0..nn {
        crate::progress::report(crate::progress::Pass::Covariance, n + 1, nn);
        gs.load(n)?;
        let k = gs.gain(n);
        let wi = gs.winv(n).ok_or_else(|| InverseError::Invalid {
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
