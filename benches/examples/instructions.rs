//! The callgrind driver: runs `N` units of one benchmark case in `run_steps`, so that
//! `valgrind --tool=callgrind --toggle-collect='*run_steps*'` counts only them (and the
//! difference of two runs with `N1` and `N2` units cancels whatever is left of the start-up).
//!
//! `instructions <f32|f64> <case> <N>`, `case` one of `dual_coupled`, `dual_coupled_shared`,
//! `dual_independent`,
//! `estimator_frozen`, `ekf`, `typed_kalman`, `typed_kalman_reuse`, `naive_nalgebra`,
//! `model_eval`, `linearize`, `step_linearized`, `tire_pure`, `tire_combined`.
//! Prints `case precision N failures` on stdout.
#![allow(clippy::print_stdout)]

use anyhow::{anyhow, bail, Result};
use dekf_benches::cases::{Case, FilterCase, FilterKind, ModelCase, ModelOp, TireCase};
use dekf_benches::Drive;
use dekf_core::tire::SlipMode;
use dekf_core::Float;

#[inline(never)]
fn run_steps(case: &mut dyn Case, n: u64) {
    for _ in 0..n {
        case.run_one();
    }
}

fn build<T: Float>(name: &str) -> Result<Box<dyn Case>> {
    let d = Drive::<T>::dlc().map_err(|e| anyhow!("{e}"))?;
    let filter = |k| -> Result<Box<dyn Case>> {
        Ok(Box::new(FilterCase::new(d.clone(), k).map_err(|e| anyhow!("{e}"))?))
    };
    Ok(match name {
        "dual_coupled" => filter(FilterKind::DualCoupled)?,
        "dual_coupled_shared" => filter(FilterKind::DualCoupledShared)?,
        "dual_independent" => filter(FilterKind::DualIndependent)?,
        "estimator_frozen" => filter(FilterKind::EstimatorFrozen)?,
        "ekf" => filter(FilterKind::Ekf)?,
        "typed_kalman" => filter(FilterKind::TypedKalman)?,
        "typed_kalman_reuse" => filter(FilterKind::TypedKalmanReuse)?,
        "naive_nalgebra" => filter(FilterKind::Naive)?,
        "model_eval" => Box::new(ModelCase::new(d, ModelOp::Eval)),
        "linearize" => Box::new(ModelCase::new(d, ModelOp::Linearize)),
        "step_linearized" => Box::new(ModelCase::new(d, ModelOp::StepLinearized)),
        "tire_pure" => Box::new(TireCase::new(&d, SlipMode::Pure)),
        "tire_combined" => Box::new(TireCase::new(&d, SlipMode::Combined)),
        _ => bail!("unknown case `{name}`"),
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [prec, name, n] = args.as_slice() else {
        bail!("usage: instructions <f32|f64> <case> <N>");
    };
    let n: u64 = n.parse()?;
    let mut case = match prec.as_str() {
        "f32" => build::<f32>(name)?,
        "f64" => build::<f64>(name)?,
        _ => bail!("precision must be f32 or f64"),
    };
    run_steps(case.as_mut(), n);
    println!("{name} {prec} {n} {}", case.failures());
    Ok(())
}
