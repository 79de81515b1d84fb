//! Filter steps, f32 and f64, on a simulated double lane change (one predict-correct step per
//! iteration, cycling through the drive):
//!
//! - `dual_step/{coupled,independent}`: dekf's full Dual EKF step, parameter filter on;
//! - `dual_step/coupled_shared`: the coupled step with one model linearisation per step;
//! - `dual_step/coupled_pure`: the coupled step on the filterpy peer's model (pure slip, no
//!   steering lag), for the filterpy ratio;
//! - `state_step/estimator_frozen`: the same estimator with `freeze(true)` (parameter filter
//!   off);
//! - `state_step/ekf`: dekf's plain `filter::Ekf` over `filter::FixedParams`;
//! - `state_step/typed_kalman{,_reuse}`: the same state EKF with typed-kalman;
//! - `state_step/naive_nalgebra`: the textbook nalgebra EKF.
//!
//! Every peer uses dekf's model and Jacobians and the same `P0`, `Q`, `R`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use dekf_benches::cases::{Case, FilterCase, FilterKind};
use dekf_benches::Drive;
use dekf_core::Float;
use std::time::Duration;

fn case<T: Float>(kind: FilterKind) -> FilterCase<T> {
    let d = match Drive::<T>::dlc() {
        Ok(d) => d,
        Err(e) => panic!("simulating the double lane change failed: {e}"),
    };
    match FilterCase::new(d, kind) {
        Ok(c) => c,
        Err(e) => panic!("building the {kind:?} filter failed: {e}"),
    }
}

fn bench_precision<T: Float>(c: &mut Criterion, name: &str) {
    let mut g = c.benchmark_group("dual_step");
    for (kind, label) in [
        (FilterKind::DualCoupled, "coupled"),
        (FilterKind::DualCoupledShared, "coupled_shared"),
        (FilterKind::DualIndependent, "independent"),
        (FilterKind::DualCoupledPure, "coupled_pure"),
    ] {
        let mut f = case::<T>(kind);
        g.bench_function(BenchmarkId::new(label, name), |b| b.iter(|| f.run_one()));
    }
    g.finish();
    let mut g = c.benchmark_group("state_step");
    for (kind, label) in [
        (FilterKind::EstimatorFrozen, "estimator_frozen"),
        (FilterKind::Ekf, "ekf"),
        (FilterKind::TypedKalman, "typed_kalman"),
        (FilterKind::TypedKalmanReuse, "typed_kalman_reuse"),
        (FilterKind::Naive, "naive_nalgebra"),
    ] {
        let mut f = case::<T>(kind);
        g.bench_function(BenchmarkId::new(label, name), |b| b.iter(|| f.run_one()));
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_precision::<f32>(c, "f32");
    bench_precision::<f64>(c, "f64");
}

criterion_group! {
    name = filters;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50);
    targets = benches
}
criterion_main!(filters);
