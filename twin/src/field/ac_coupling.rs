//! AC coupling of an accelerometer channel in the twin: the same first-order
//! high-pass the sensor applies, appended to the twin's output so that the
//! twin predicts what an AC-coupled (IEPE) sensor records.
//!
//! The IEPE chain's coupling is H_c(s) = s/(s + ω_c), ω_c = 2π f_c (Serridge &
//! Licht 1987, *Piezoelectric Accelerometer and Vibration Preamplifier
//! Handbook*, Brüel & Kjær, ch. 3–4; `sim::accelerometer` models the field
//! chain with it). For an output row y = G x + J f of the twin, one filter
//! state z per AC-coupled channel realises it exactly:
//!
//! ```text
//! z' = −ω_c z + G x + J f,        y_ac = G x + J f − ω_c z
//! ```
//!
//! (y_ac = y − ω_c·y/(s + ω_c) = s/(s + ω_c)·y). The filter states are
//! appended after the vehicle's states, named `hp_<channel>` with the unit
//! suffix `_mps` (z is an integral of an acceleration); the inputs and the
//! other outputs are unchanged. In deviation form the reading at rest of an
//! AC-coupled channel is 0 (a constant, gravity included, is removed by the
//! high-pass in steady state), so gravity drops out without being known and
//! the identification sees the band above f_c only; the twin's other outputs
//! (virtual sensing) are unaffected.

use anyhow::{Result, bail};
use vehicle_models::nalgebra::DMatrix;

use inverse::ContinuousModel;

/// The name of the filter state of AC-coupled output `output`
/// (`acc_ab1L_z_mps2` → `hp_acc_ab1L_z_mps`).
pub fn filter_state_name(output: &str) -> String {
    let stem = output.strip_suffix("_mps2").unwrap_or(output);
    format!("hp_{stem}_mps")
}

/// `model` with the outputs `rows` (index, corner f_c Hz) passed through the
/// first-order high-pass s/(s + 2π f_c) (module docs).
pub fn high_pass_outputs(
    model: &ContinuousModel,
    rows: &[(usize, f64)],
) -> Result<ContinuousModel> {
    let (n, m, k, p) = (
        model.a.nrows(),
        model.b.ncols(),
        model.bk.ncols(),
        model.g.nrows(),
    );
    let q = rows.len();
    if q == 0 {
        return Ok(model.clone());
    }
    let mut a = DMatrix::zeros(n + q, n + q);
    let mut b = DMatrix::zeros(n + q, m);
    let mut bk = DMatrix::zeros(n + q, k);
    let mut g = DMatrix::zeros(p, n + q);
    a.view_mut((0, 0), (n, n)).copy_from(&model.a);
    b.view_mut((0, 0), (n, m)).copy_from(&model.b);
    bk.view_mut((0, 0), (n, k)).copy_from(&model.bk);
    g.view_mut((0, 0), (p, n)).copy_from(&model.g);
    let mut state_names = model.state_names.clone();
    for (i, &(r, fc)) in rows.iter().enumerate() {
        if r >= p {
            bail!("high-pass of output {r}: the model has {p} outputs");
        }
        if rows[..i].iter().any(|(o, _)| *o == r) {
            bail!("output `{}` is high-passed twice", model.output_names[r]);
        }
        if !(fc.is_finite() && fc > 0.0) {
            bail!(
                "high-pass corner {fc} Hz of `{}`: expected a finite value > 0",
                model.output_names[r]
            );
        }
        let wc = 2.0 * std::f64::consts::PI * fc;
        let s = n + i;
        a[(s, s)] = -wc;
        for c in 0..n {
            a[(s, c)] = model.g[(r, c)];
        }
        for c in 0..m {
            b[(s, c)] = model.j[(r, c)];
        }
        for c in 0..k {
            bk[(s, c)] = model.jk[(r, c)];
        }
        g[(r, s)] = -wc;
        state_names.push(filter_state_name(&model.output_names[r]));
    }
    Ok(ContinuousModel::new(
        a,
        b,
        bk,
        g,
        model.j.clone(),
        model.jk.clone(),
        state_names,
        model.input_names.clone(),
        model.known_input_names.clone(),
        model.output_names.clone(),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass m on a spring k and damper c, force input, acceleration output:
    /// the high-passed output's frequency response is s/(s + ω_c) times the
    /// original one at every frequency (closed form of the series connection).
    #[test]
    fn the_appended_filter_is_the_first_order_high_pass_in_series() {
        let (mass, k, c) = (2.0, 800.0, 6.0);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / mass, -c / mass]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / mass]);
        let g = DMatrix::from_row_slice(1, 2, &[-k / mass, -c / mass]);
        let j = DMatrix::from_row_slice(1, 1, &[1.0 / mass]);
        let model = ContinuousModel::new(
            a,
            b,
            DMatrix::zeros(2, 0),
            g,
            j,
            DMatrix::zeros(1, 0),
            vec!["z_m".into(), "z_mps".into()],
            vec!["F_N".into()],
            vec![],
            vec!["acc_m_z_mps2".into()],
        )
        .unwrap();
        let fc = 0.5;
        let hp = high_pass_outputs(&model, &[(0, fc)]).unwrap();
        assert_eq!(hp.state_names[2], "hp_acc_m_z_mps");
        let wc = 2.0 * std::f64::consts::PI * fc;
        for f in [0.05, 0.5, 3.0, 20.0, 200.0] {
            let s = num_complex_s(f);
            let h0 = response(&model, s);
            let h1 = response(&hp, s);
            let want = h0 * s / (s + wc);
            assert!(
                (h1 - want).norm() < 1e-9 * want.norm(),
                "f {f}: {h1} vs {want}"
            );
        }
    }

    type C = rustfft::num_complex::Complex<f64>;

    fn num_complex_s(f: f64) -> C {
        C::new(0.0, 2.0 * std::f64::consts::PI * f)
    }

    /// G (sI − A)⁻¹ B + J of a single-input single-output model at s.
    fn response(m: &ContinuousModel, s: C) -> C {
        let n = m.a.nrows();
        let mut mat = vehicle_models::nalgebra::DMatrix::<C>::zeros(n, n);
        for r in 0..n {
            for c in 0..n {
                mat[(r, c)] = C::new(-m.a[(r, c)], 0.0);
            }
            mat[(r, r)] += s;
        }
        let rhs = vehicle_models::nalgebra::DVector::<C>::from_iterator(
            n,
            (0..n).map(|r| C::new(m.b[(r, 0)], 0.0)),
        );
        let x = mat.lu().solve(&rhs).unwrap();
        (0..n).map(|r| x[r] * m.g[(0, r)]).sum::<C>() + m.j[(0, 0)]
    }
}
