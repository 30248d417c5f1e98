//! The allocators of `E ũ = b`: the pseudoinverse matches nalgebra's SVD pseudoinverse, SDA
//! with `α₀ = 0` is the pseudoinverse, and near a singular `E` SDA bounds the input along the
//! singular direction as (4.29)–(4.30) say.

use nalgebra::{DMatrix, DVector};
use smm_control::{SvdMethod, SvdSolver};

/// A deterministic stream of numbers in [−1, 1).
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

#[test]
fn pseudoinverse_matches_svd() {
    let mut next = stream(1);
    let mut alloc = SvdSolver::new(7);
    for _ in 0..200 {
        let e = DMatrix::from_fn(12, 7, |_, _| next());
        let b = DVector::from_fn(12, |_, _| next());
        let ours = alloc
            .solve(SvdMethod::Pseudoinverse, &e, &b)
            .unwrap()
            .clone();
        let theirs = e.clone().pseudo_inverse(1e-12).unwrap() * &b;
        assert!(
            (&ours - &theirs).norm() <= 1e-9 * (1.0 + theirs.norm()),
            "pinv differs by {}",
            (&ours - &theirs).norm()
        );
        let svd = e.clone().svd(false, false);
        let smallest = svd.singular_values.min();
        assert!((alloc.smallest_singular_value() - smallest).abs() <= 1e-9 * (1.0 + smallest));
        let sda = alloc
            .solve(
                SvdMethod::Sda {
                    alpha0: 0.0,
                    k_sigma: 1.0,
                },
                &e,
                &b,
            )
            .unwrap();
        assert!((sda - &ours).norm() <= 1e-12 * (1.0 + ours.norm()));
    }
}

#[test]
fn sda_bounds_the_singular_direction() {
    let mut next = stream(2);
    let mut alloc = SvdSolver::new(7);
    // Make column 6 nearly a copy of column 5: one singular value ≈ 1e-5.
    let mut e = DMatrix::from_fn(12, 7, |_, _| next());
    let copy = e.column(5) + DMatrix::from_fn(12, 1, |_, _| 1e-5 * next());
    e.set_column(6, &copy);
    let b = DVector::from_fn(12, |_, _| next());
    let pinv = alloc
        .solve(SvdMethod::Pseudoinverse, &e, &b)
        .unwrap()
        .norm();
    let sigma = alloc.smallest_singular_value();
    let (alpha0, k_sigma) = (1e-2, 100.0);
    let sda = alloc
        .solve(SvdMethod::Sda { alpha0, k_sigma }, &e, &b)
        .unwrap()
        .norm();
    println!("σ_min {sigma:.1e}: |ũ| pinv {pinv:.1e}, SDA {sda:.1e}");
    assert!(sigma < 1e-4);
    assert!(
        pinv > 1e4,
        "the pseudoinverse blows up along the singular direction"
    );
    // Along v_min SDA gives s/(s² + α) ≤ 1/(2√α) per unit of uᵀb: bounded by |b|/(2√α) + the rest.
    assert!(sda < 100.0, "SDA input {sda} is not bounded");
}
