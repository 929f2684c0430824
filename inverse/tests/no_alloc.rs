//! The DP recursions do not allocate per step: the number of heap
//! allocations made by the solving thread during a whole `solve` does not
//! depend on the record length.
//!
//! (The same check for `akf` + RTS and `gdf` on the 24-state chain is
//! `peers_allocate_nothing_per_step`, for `fixed-lag` it is
//! `fixed_lag_allocates_nothing_per_step`.)
//!
//! Two scopes: a small model (4 states, 1 force), and a model of realistic
//! size (24 states, 6 forces, 8 sensors; 30 states with first-order weights),
//! where every matrix product of a Riccati step is large enough for a packed
//! gemm. nalgebra's `gemm` would allocate a packing buffer inside each such
//! product (matrixmultiply 0.3.11 `make_packing_buffer`, 4 per exact step);
//! the crate's products go through faer (src/matmul.rs), whose packing buffer
//! is allocated once per thread, so each test first runs one warm-up solve on
//! its thread. faer's allocation-free kernels need x86-64 with AVX2 + FMA;
//! without them (decided by build.rs for the building machine) the
//! realistic-size tests are ignored, with that reason.

use inverse::*;
use nalgebra::{DMatrix, DVector};

#[path = "../../test-support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{ACTIVE, COUNT};

fn problem(n: usize, diff: bool) -> Problem {
    // free mass–spring–mass, force on mass 1, both accelerations measured
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -800.0, 800.0, -8.0, 8.0, 400.0, -400.0, 4.0,
            -4.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 1e-3, 0.0]);
    let g = a.rows(2, 2).into_owned();
    let j = b.rows(2, 2).into_owned();
    let m = ContinuousModel::unnamed(a, b, g, j).unwrap();
    let d = discretize(&m, 1e-3, Hold::Zoh).unwrap();
    let y = DMatrix::from_fn(2, n, |r, c| ((c as f64) * 0.01 * (r + 1) as f64).sin());
    let mut w = Weights::from_noise_std(&[0.1, 0.1], &[1e-6]).unwrap();
    if diff {
        w.lambda_diff = Some(DMatrix::from_element(1, 1, 1e-5));
    }
    Problem::new(
        d,
        y,
        DMatrix::zeros(0, n),
        w,
        InitialState::Given(DVector::zeros(4)),
    )
    .unwrap()
}

fn allocations(pr: &Problem, opts: &SolveOptions) -> usize {
    COUNT.with(|c| c.set(0));
    ACTIVE.with(|a| a.set(true));
    let s = solve(pr, opts).unwrap();
    ACTIVE.with(|a| a.set(false));
    let n = COUNT.with(|c| c.get());
    assert!(s.forces.iter().all(|v| v.is_finite()));
    n
}

#[test]
fn allocation_count_is_independent_of_record_length() {
    // warm-up: faer's per-thread packing buffer (if any product needs it)
    allocations(&problem(2000, true), &SolveOptions::with_sigma(Method::Dp));
    for diff in [false, true] {
        for opts in [
            SolveOptions::new(Method::Dp),
            SolveOptions::with_sigma(Method::Dp),
            SolveOptions::new(Method::dp_steady()),
        ] {
            // (dp-steady switches to frozen gains after ~1000 steps in both records)
            let short = allocations(&problem(2000, diff), &opts);
            let long = allocations(&problem(6000, diff), &opts);
            assert!(
                short > 0,
                "the counter must see the solver's setup allocations"
            );
            assert_eq!(
                short, long,
                "{opts:?} diff={diff}: {short} allocations for N = 2000, {long} for N = 6000"
            );
        }
    }
}

/// Free-free chain of 12 masses (24 states); forces on masses 0, 2, 4, 6, 8,
/// 10, accelerometers on 8 masses.
fn chain(n: usize, diff: bool) -> Problem {
    chain_with(n, diff, &[0, 1, 3, 4, 6, 7, 9, 11])
}

/// The chain of [`chain`] with accelerometers on the given masses.
fn chain_with(n: usize, diff: bool, sensors: &[usize]) -> Problem {
    let nm = 12;
    let (mass, k, c) = (1000.0, 1e6, 2e4);
    let mut a = DMatrix::zeros(2 * nm, 2 * nm);
    a.view_mut((0, nm), (nm, nm)).fill_with_identity();
    for i in 0..nm {
        for (jj, s) in [(i.wrapping_sub(1), 1.0), (i + 1, 1.0)] {
            if jj < nm {
                a[(nm + i, i)] -= s * k / mass;
                a[(nm + i, jj)] += s * k / mass;
                a[(nm + i, nm + i)] -= s * c / mass;
                a[(nm + i, nm + jj)] += s * c / mass;
            }
        }
    }
    let forces = [0, 2, 4, 6, 8, 10];
    let mut b = DMatrix::zeros(2 * nm, forces.len());
    for (col, &i) in forces.iter().enumerate() {
        b[(nm + i, col)] = 1.0 / mass;
    }
    let g = DMatrix::from_fn(sensors.len(), 2 * nm, |r, cc| a[(nm + sensors[r], cc)]);
    let j = DMatrix::from_fn(sensors.len(), forces.len(), |r, cc| {
        b[(nm + sensors[r], cc)]
    });
    let m = ContinuousModel::unnamed(a, b, g, j).unwrap();
    let d = discretize(&m, 1e-3, Hold::Zoh).unwrap();
    let y = DMatrix::from_fn(sensors.len(), n, |r, cc| {
        ((cc as f64) * 0.013 * (r + 1) as f64).sin()
    });
    let mut w = Weights::from_noise_std(&vec![0.1; sensors.len()], &[1e-6; 6]).unwrap();
    if diff {
        w.lambda_diff = Some(DMatrix::from_diagonal_element(6, 6, 1e-5));
    }
    Problem::new(
        d,
        y,
        DMatrix::zeros(0, n),
        w,
        InitialState::Given(DVector::zeros(2 * nm)),
    )
    .unwrap()
}

#[test]
#[cfg_attr(
    not(alloc_free_kernels),
    ignore = "faer's allocation-free product kernels need x86-64 with AVX2 + FMA (build.rs)"
)]
fn realistic_size_allocates_nothing_per_step() {
    let (n1, n2) = (5000, 10000);
    // warm-up: faer allocates its packing buffer at the first large product
    // on a thread (and never again on that thread)
    allocations(&chain(1000, true), &SolveOptions::with_sigma(Method::Dp));
    for diff in [false, true] {
        for opts in [
            SolveOptions::new(Method::Dp),
            SolveOptions::with_sigma(Method::Dp),
        ] {
            let a1 = allocations(&chain(n1, diff), &opts);
            let a2 = allocations(&chain(n2, diff), &opts);
            assert_eq!(
                a1, a2,
                "{opts:?} diff={diff}: {a1} allocations for N = {n1}, {a2} for N = {n2} \
                 (every exact Riccati step runs 4 products of ≥ 24 x 24 x 24)"
            );
        }
        // dp-steady: without σ the terminal-corrected steady sweep (no exact
        // steps; blocked recursions and O(n³ log N) doubling in preallocated
        // buffers); with σ the exact tail, the same in both records
        // (converged gains), then frozen gains. Neither allocates per step.
        let p1 = chain(n1, diff);
        let p2 = chain(n2, diff);
        for (o, sweep) in [
            (SolveOptions::new(Method::dp_steady()), true),
            (SolveOptions::with_sigma(Method::dp_steady()), false),
        ] {
            let t1 = solve(&p1, &o).unwrap().exact_tail_steps.unwrap();
            let t2 = solve(&p2, &o).unwrap().exact_tail_steps.unwrap();
            assert_eq!(t1, t2, "diff={diff}: exact tails {t1} / {t2}");
            if sweep {
                assert_eq!(t1, 0, "diff={diff}: the steady sweep has no exact tail");
            } else {
                assert!(t1 < n1 && t1 > 100, "diff={diff}: tail {t1}");
            }
            let s1 = allocations(&p1, &o);
            let s2 = allocations(&p2, &o);
            assert_eq!(
                s1, s2,
                "dp-steady {o:?} diff={diff}: {s1} allocations for N = {n1}, {s2} for N = {n2}"
            );
        }
    }
}

/// The peer estimators on the 24-state chain: `akf` + RTS (first-order
/// weights, 30 augmented states) and `gdf` (sensors on every loaded mass, so
/// rank J = m) make the same number of allocations for N = 5 000 and
/// N = 10 000.
#[test]
#[cfg_attr(
    not(alloc_free_kernels),
    ignore = "faer's allocation-free product kernels need x86-64 with AVX2 + FMA (build.rs)"
)]
fn peers_allocate_nothing_per_step() {
    let (n1, n2) = (5000, 10000);
    // warm-up: faer's per-thread packing buffer
    allocations(&chain(1000, true), &SolveOptions::with_sigma(Method::Dp));
    let gdf_sensors = [0, 2, 4, 6, 8, 10, 1, 11];
    let akf_sensors = [0, 1, 3, 4, 6, 7, 9, 11];
    let cases: [(&str, bool, &[usize], SolveOptions); 4] = [
        ("akf", true, &akf_sensors, SolveOptions::new(Method::Akf)),
        (
            "akf + sigma",
            true,
            &akf_sensors,
            SolveOptions::with_sigma(Method::Akf),
        ),
        ("gdf", false, &gdf_sensors, SolveOptions::new(Method::Gdf)),
        (
            "gdf + sigma",
            false,
            &gdf_sensors,
            SolveOptions::with_sigma(Method::Gdf),
        ),
    ];
    for (name, diff, sensors, opts) in cases {
        let a1 = allocations(&chain_with(n1, diff, sensors), &opts);
        let a2 = allocations(&chain_with(n2, diff, sensors), &opts);
        eprintln!("{name}: {a1} allocations for N = {n1}, {a2} for N = {n2}");
        assert!(a1 > 0, "{name}: the counter must see the setup allocations");
        assert_eq!(
            a1, a2,
            "{name}: {a1} allocations for N = {n1}, {a2} for N = {n2}"
        );
    }
}

/// `fixed-lag` (lag 20, with σ, which it always computes) on the 24-state
/// chain makes the same number of allocations for N = 5 000 and N = 10 000
/// (ring buffer of preallocated window matrices, in-place LU of I + P R).
#[test]
#[cfg_attr(
    not(alloc_free_kernels),
    ignore = "faer's allocation-free product kernels need x86-64 with AVX2 + FMA (build.rs)"
)]
fn fixed_lag_allocates_nothing_per_step() {
    let (n1, n2) = (5000, 10000);
    // warm-up: faer's per-thread packing buffer
    allocations(&chain(1000, true), &SolveOptions::with_sigma(Method::Dp));
    let sensors = [0, 1, 3, 4, 6, 7, 9, 11];
    let opts = SolveOptions::new(Method::FixedLag { lag: 20 });
    let a1 = allocations(&chain_with(n1, false, &sensors), &opts);
    let a2 = allocations(&chain_with(n2, false, &sensors), &opts);
    eprintln!("fixed-lag: {a1} allocations for N = {n1}, {a2} for N = {n2}");
    assert!(
        a1 > 0,
        "fixed-lag: the counter must see the setup allocations"
    );
    assert_eq!(
        a1, a2,
        "fixed-lag: {a1} allocations for N = {n1}, {a2} for N = {n2}"
    );
}
