//! `dq` against nalgebra's `UnitDualQuaternion` in the same run: product, point transform,
//! ScLERP, and building the 8×8 product operators (2.20). Ratios go to `docs/PERFORMANCE.md`.
//!
//! Operands go through `black_box` by reference, as both libraries' operators take them: a
//! 64-byte value through `black_box` measures a store/reload of the struct rather than the
//! arithmetic.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dq::{DualQuaternion, Matrix8, Vector8};
use nalgebra::{Isometry3, Point3, Translation3, UnitDualQuaternion, UnitQuaternion, Vector3};

fn poses() -> (UnitDualQuaternion<f64>, UnitDualQuaternion<f64>) {
    let a = Isometry3::from_parts(
        Translation3::new(0.3, -1.2, 2.0),
        UnitQuaternion::from_euler_angles(0.4, -0.7, 1.1),
    );
    let b = Isometry3::from_parts(
        Translation3::new(-0.5, 0.8, 0.1),
        UnitQuaternion::from_euler_angles(-1.3, 0.2, 2.4),
    );
    (
        UnitDualQuaternion::from_isometry(&a),
        UnitDualQuaternion::from_isometry(&b),
    )
}

fn product(c: &mut Criterion) {
    let (na, nb) = poses();
    let (a, b) = (DualQuaternion::from(na), DualQuaternion::from(nb));
    let mut g = c.benchmark_group("product");
    g.bench_function("dq", |bench| bench.iter(|| *black_box(&a) * *black_box(&b)));
    g.bench_function("nalgebra", |bench| {
        bench.iter(|| black_box(&na) * black_box(&nb))
    });
    // A forward-kinematics-like chain: the latency of 8 dependent products.
    let chain: Vec<DualQuaternion> = (0..8).map(|k| if k % 2 == 0 { a } else { b }).collect();
    let na_chain: Vec<UnitDualQuaternion<f64>> = chain.iter().map(|&q| q.into()).collect();
    g.bench_function("chain8_dq", |bench| {
        bench.iter(|| {
            black_box(&chain)
                .iter()
                .fold(DualQuaternion::IDENTITY, |acc, q| acc * *q)
        })
    });
    g.bench_function("chain8_nalgebra", |bench| {
        bench.iter(|| {
            black_box(&na_chain)
                .iter()
                .fold(UnitDualQuaternion::identity(), |acc, q| acc * q)
        })
    });
    g.finish();
}

fn point_transform(c: &mut Criterion) {
    let (na, _) = poses();
    let a = DualQuaternion::from(na);
    let p = Vector3::new(0.7, -0.2, 1.5);
    let np = Point3::from(p);
    let mut g = c.benchmark_group("point_transform");
    g.bench_function("dq", |bench| {
        bench.iter(|| black_box(&a).transform_point(black_box(&p)))
    });
    g.bench_function("nalgebra", |bench| {
        bench.iter(|| black_box(&na).transform_point(black_box(&np)))
    });
    g.finish();
}

fn sclerp(c: &mut Criterion) {
    let (na, nb) = poses();
    let (a, b) = (DualQuaternion::from(na), DualQuaternion::from(nb));
    let mut g = c.benchmark_group("sclerp");
    g.bench_function("dq", |bench| {
        bench.iter(|| black_box(&a).sclerp(black_box(&b), black_box(0.3)))
    });
    g.bench_function("nalgebra", |bench| {
        bench.iter(|| black_box(&na).sclerp(black_box(&nb), black_box(0.3)))
    });
    g.finish();
}

/// nalgebra has no product matrices; its equivalent is one product per basis vector (column).
fn nalgebra_operator(a: &UnitDualQuaternion<f64>, left: bool) -> Matrix8 {
    let a = a.into_inner();
    let mut m = Matrix8::zeros();
    for col in 0..8 {
        let e: nalgebra::DualQuaternion<f64> =
            DualQuaternion::from_vec8(&Vector8::from_fn(|k, _| f64::from(k == col))).into();
        let p: nalgebra::DualQuaternion<f64> = if left { a * e } else { e * a };
        m.set_column(col, &DualQuaternion::from(p).to_vec8());
    }
    m
}

fn operators(c: &mut Criterion) {
    let (na, _) = poses();
    let a = DualQuaternion::from(na);
    let mut g = c.benchmark_group("operators");
    g.bench_function("left_dq", |bench| {
        bench.iter(|| black_box(&a).left_matrix())
    });
    g.bench_function("left_nalgebra_columns", |bench| {
        bench.iter(|| nalgebra_operator(black_box(&na), true))
    });
    g.bench_function("right_dq", |bench| {
        bench.iter(|| black_box(&a).right_matrix())
    });
    g.bench_function("right_nalgebra_columns", |bench| {
        bench.iter(|| nalgebra_operator(black_box(&na), false))
    });
    g.finish();
}

criterion_group!(benches, product, point_transform, sclerp, operators);
criterion_main!(benches);
