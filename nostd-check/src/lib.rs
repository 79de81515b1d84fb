//! Calls the tyre and vehicle models of dekf-core from a `no_std` crate.
#![no_std]

use dekf_core::tire::{thesis_van, SlipMode, TireInput};
use dekf_core::vehicle::state::{sx, NX};
use dekf_core::vehicle::{FourDof, Inertial, Integrator};

/// Lateral force of the thesis tyre at `tan(alpha)` and `Fz` (f32).
#[no_mangle]
pub extern "C" fn dekf_tire_fy(tan_alpha: f32, fz: f32) -> f32 {
    let tire = thesis_van::<f32>();
    let inp = TireInput { kappa: 0.0, tan_alpha, gamma: 0.0, fz, vcx: 20.0 };
    tire.eval(&inp, SlipMode::Combined).fy
}

/// One Euler step of the 4-DOF model with its Jacobians (f64); returns `dvy/dvy`.
#[no_mangle]
pub extern "C" fn dekf_model_step(vx: f64, steer: f64, dt: f64) -> f64 {
    let model = FourDof::<f64>::thesis_van();
    let mut x = [0.0; NX];
    x[sx::VX] = vx;
    let w = vx / model.vehicle.wheel_radius;
    let u = [steer, w, w, w, w];
    let p = Inertial::<f64>::unladen().to_array();
    let s = model.step_linearized(&x, &u, &p, dt, Integrator::Euler);
    s.f_x[(1, 1)]
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}
