//! The f32 estimator of dekf behind a C ABI, to measure its code size in a `no_std` build.
//! Each exported function is one entry point a firmware would call; `run.sh` sums the sizes
//! of the symbols they pull in.
#![no_std]
#![allow(unused_imports)]

use core::mem::MaybeUninit;
use dekf_core::filter::{VehicleEstimator, VehicleSettings};
use dekf_core::tire::{thesis_van, SlipMode, TireInput};
use dekf_core::vehicle::state::{NU, NX};
use dekf_core::vehicle::{FourDof, Inertial, Integrator};
use nalgebra::SVector;

/// Bytes the caller reserves for one estimator.
#[cfg(feature = "estimator")]
#[no_mangle]
pub extern "C" fn dekf_estimator_size() -> usize {
    core::mem::size_of::<VehicleEstimator<f32>>()
}

/// Builds the thesis-van estimator (coupled parameters) in `mem`; 0 on success.
///
/// # Safety
/// `mem` points to `dekf_estimator_size()` writable bytes aligned for the estimator.
#[cfg(feature = "estimator")]
#[no_mangle]
pub unsafe extern "C" fn dekf_estimator_init(
    mem: *mut MaybeUninit<VehicleEstimator<f32>>,
    vx0: f32,
) -> i32 {
    let settings = VehicleSettings::<f32>::thesis_van();
    match VehicleEstimator::new(FourDof::thesis_van(), &settings, vx0) {
        Ok(e) => {
            // SAFETY: the caller guarantees `mem` is valid and aligned.
            unsafe { (*mem).write(e) };
            0
        }
        Err(_) => -1,
    }
}

/// One Dual-EKF step: `u = [steer, omega_fl, omega_fr, omega_rl, omega_rr]`,
/// `z = [yaw_rate, ay, roll_rate, ax]`; 0 on success.
///
/// # Safety
/// `est` was initialised by `dekf_estimator_init`; `u` and `z` point to 5 and 4 floats.
#[cfg(feature = "estimator")]
#[no_mangle]
pub unsafe extern "C" fn dekf_estimator_step(
    est: *mut VehicleEstimator<f32>,
    dt: f32,
    u: *const [f32; NU],
    z: *const [f32; 4],
) -> i32 {
    // SAFETY: the caller guarantees the pointers are valid.
    let (est, u, z) = unsafe { (&mut *est, &*u, &*z) };
    match est.step(dt, &SVector::from(*u), &SVector::from(*z)) {
        Ok(_) => 0,
        Err(_) => -1,
    }
}

/// Writes the five parameter estimates `[m, b, hs, iz, ix]` to `out`.
///
/// # Safety
/// `est` was initialised; `out` points to 5 writable floats.
#[cfg(feature = "estimator")]
#[no_mangle]
pub unsafe extern "C" fn dekf_estimator_params(
    est: *const VehicleEstimator<f32>,
    out: *mut [f32; 5],
) {
    // SAFETY: the caller guarantees the pointers are valid.
    let (est, out) = unsafe { (&*est, &mut *out) };
    let p = est.estimate().params;
    out.copy_from_slice(p.as_slice());
}

/// One Euler step of the model with its exact Jacobians (f32); returns `dvy_k/dvy`.
///
/// # Safety
/// `x` points to `NX` (7) floats, `u` to `NU` (5).
#[cfg(feature = "model")]
#[no_mangle]
pub unsafe extern "C" fn dekf_model_step_linearized(
    x: *const [f32; NX],
    u: *const [f32; NU],
    dt: f32,
) -> f32 {
    // SAFETY: the caller guarantees the pointers are valid.
    let (x, u) = unsafe { (&*x, &*u) };
    let model = FourDof::<f32>::thesis_van();
    let p = Inertial::<f32>::unladen().to_array();
    model.step_linearized(x, u, &p, dt, Integrator::Euler).f_x[(1, 1)]
}

/// The plain model `f` (f32); returns `dvy/dt`.
///
/// # Safety
/// `x` points to `NX` (7) floats, `u` to `NU` (5).
#[cfg(feature = "model")]
#[no_mangle]
pub unsafe extern "C" fn dekf_model_eval(x: *const [f32; NX], u: *const [f32; NU]) -> f32 {
    // SAFETY: the caller guarantees the pointers are valid.
    let (x, u) = unsafe { (&*x, &*u) };
    let model = FourDof::<f32>::thesis_van();
    let p = Inertial::<f32>::unladen().to_array();
    model.eval(x, u, &p).xdot[1]
}

/// Lateral force of the thesis tyre, combined slip (f32).
#[cfg(feature = "model")]
#[no_mangle]
pub extern "C" fn dekf_tire_fy(kappa: f32, tan_alpha: f32, fz: f32) -> f32 {
    let tire = thesis_van::<f32>();
    let inp = TireInput { kappa, tan_alpha, gamma: 0.0, fz, vcx: 20.0 };
    tire.eval(&inp, SlipMode::Combined).fy
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}
