//! The Dual EKF on a system that is not a vehicle: a mass-spring-damper whose spring
//! stiffness is unknown.
//!
//! `m s'' + c s' + k s = F(t)` with `m = 1 kg`, `c = 0.4 N s/m` known, `k` [N/m] unknown.
//! State `[s, v]`, input `[F]`, measurement `[s]`, parameter `[k]`. Forward Euler.
//!
//! Run: `cargo run -p dekf-core --example mass_spring`.

use dekf_core::filter::{CovarianceUpdate, ParamInnovation, ParamJacobian, StepLinearization};
use dekf_core::filter::{DualEkf, DualModel, DualSettings, Observation, Transition};
use dekf_core::Error;
use nalgebra::{SMatrix, SVector, Vector1, Vector2};

/// The mass-spring-damper with unknown stiffness.
#[derive(Clone, Debug)]
pub struct MassSpring {
    /// Mass [kg].
    pub mass: f64,
    /// Damping [N s/m].
    pub damping: f64,
}

impl DualModel<f64, 2, 1, 1, 1> for MassSpring {
    fn transition(
        &self,
        x: &Vector2<f64>,
        u: &Vector1<f64>,
        p: &Vector1<f64>,
        dt: f64,
    ) -> Result<Transition<f64, 2, 1>, Error> {
        let (s, v, k) = (x[0], x[1], p[0]);
        let acc = (u[0] - k * s - self.damping * v) / self.mass;
        let next = Vector2::new(s + dt * v, v + dt * acc);
        let f_x = SMatrix::<f64, 2, 2>::new(
            1.0,
            dt,
            -dt * k / self.mass,
            1.0 - dt * self.damping / self.mass,
        );
        let f_p = SMatrix::<f64, 2, 1>::new(0.0, -dt * s / self.mass);
        Ok(Transition::new(next, f_x, f_p))
    }

    fn observation(
        &self,
        x: &Vector2<f64>,
        _u: &Vector1<f64>,
        _p: &Vector1<f64>,
    ) -> Result<Observation<f64, 2, 1, 1>, Error> {
        Ok(Observation::new(
            Vector1::new(x[0]),
            SMatrix::<f64, 1, 2>::new(1.0, 0.0),
            SMatrix::zeros(),
        ))
    }
}

/// Noisy data of the true system (RK4 at 1 ms, sampled every 10 ms): `(dt, force, position)`.
pub fn simulate(k_true: f64, noise: f64, seed: u64) -> Vec<(f64, f64, f64)> {
    let (m, c) = (1.0, 0.4);
    let mut state = seed;
    let mut normal = move || {
        let mut uni = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 + 1e-12
        };
        let (a, b) = (uni(), uni());
        (-2.0 * a.ln()).sqrt() * (2.0 * core::f64::consts::PI * b).cos()
    };
    let deriv = |s: f64, v: f64, f: f64| (v, (f - k_true * s - c * v) / m);
    let (mut s, mut v) = (0.0, 0.0);
    let mut out = Vec::new();
    for i in 0..60_000 {
        let t = f64::from(i) * 1e-3;
        let f = (0.7 * t).sin() + 0.5 * (2.3 * t).sin();
        if i % 10 == 0 {
            out.push((0.01, f, s + noise * normal()));
        }
        let h = 1e-3;
        let (a1, b1) = deriv(s, v, f);
        let (a2, b2) = deriv(s + 0.5 * h * a1, v + 0.5 * h * b1, f);
        let (a3, b3) = deriv(s + 0.5 * h * a2, v + 0.5 * h * b2, f);
        let (a4, b4) = deriv(s + h * a3, v + h * b3, f);
        s += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
    }
    out
}

/// Settings for the example: stiffness guess uncertain by 100 %.
pub fn settings() -> DualSettings<f64, 2, 1, 1> {
    DualSettings {
        ps0: Vector2::new(1e-2, 1e-2),
        qs: Vector2::new(1e-6, 1e-4),
        r: Vector1::new(1e-4),
        pp0: Vector1::new(4.0),
        qp0: Vector1::new(1e-6),
        lambda: 0.999,
        qp_min: Vector1::zeros(),
        p_min: Vector1::new(0.01),
        p_max: Vector1::new(100.0),
        var_min: Vector1::zeros(),
        var_max: Vector1::new(100.0),
        gate: 25.0,
        gate_max_consecutive: 0,
        covariance: CovarianceUpdate::Joseph,
        param_jacobian: ParamJacobian::Recurrent,
        param_innovation: ParamInnovation::WithStateCovariance,
        param_r_scale: 1.0,
        consider_params: false,
        convergence: None,
        linearization: StepLinearization::Separate,
    }
}

/// Runs the filter over the data from a stiffness guess; returns the final estimate and std.
pub fn estimate(data: &[(f64, f64, f64)], k_guess: f64) -> Result<(f64, f64), Error> {
    let model = MassSpring { mass: 1.0, damping: 0.4 };
    let mut f = DualEkf::new(model, settings(), SVector::zeros(), Vector1::new(k_guess))?;
    for &(dt, force, pos) in data {
        f.step(dt, &Vector1::new(force), &Vector1::new(pos))?;
    }
    Ok((f.params()[0], f.param_cov()[(0, 0)].sqrt()))
}

#[allow(dead_code)]
fn main() -> Result<(), Error> {
    let k_true = 4.0;
    let data = simulate(k_true, 0.01, 42);
    let (k, sd) = estimate(&data, 2.0)?;
    println!(
        "true k = {k_true} N/m, guess 2.0, estimate {k:.4} +- {:.4} (2 sigma), error {:+.3} %",
        2.0 * sd,
        100.0 * (k - k_true) / k_true
    );
    Ok(())
}
