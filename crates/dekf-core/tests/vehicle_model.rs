//! The 4-DOF model: Jacobians against finite differences, signs, standstill, static and
//! steady-state reference values, f32 against f64, and the parameter coupling (Table 5-1).

#![allow(clippy::cast_possible_truncation)] // f64 -> f32 and step counts, on purpose

mod common;

use dekf_core::dual::Dual;
use dekf_core::tire::{SlipMode, TireInput};
use dekf_core::vehicle::state::{px, sx, ux, wheel, yx, NP, NU, NV, NX};
use dekf_core::vehicle::{
    coupled_inertias, estimated_inertias, FourDof, Inertial, Integrator, Load, LoadInertia,
    LoadShape, ModelForm, Road, VehicleParams,
};
use dekf_core::Real;

/// A small deterministic generator (SplitMix64) so the random points are reproducible.
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A random operating point inside the model's working envelope.
/// The same numbers in f32.
fn to32<const N: usize>(a: &[f64; N]) -> [f32; N] {
    a.map(|v| v as f32)
}

fn random_point(rng: &mut Rng) -> ([f64; NX], [f64; NU], [f64; NP]) {
    let vx = rng.range(3.0, 50.0);
    let x = [
        vx,
        rng.range(-1.0, 1.0),
        rng.range(-0.5, 0.5),
        rng.range(-0.08, 0.08),
        rng.range(-0.3, 0.3),
        // Relaxed slips (used when the model relaxes).
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
    ];
    let r = 0.35;
    let mut u = [rng.range(-0.1, 0.1), 0.0, 0.0, 0.0, 0.0];
    for w in u.iter_mut().skip(1) {
        *w = vx / r * (1.0 + rng.range(-0.08, 0.08));
    }
    let p = [
        rng.range(2000.0, 4000.0),
        rng.range(1.0, 1.7),
        rng.range(0.3, 0.8),
        rng.range(2500.0, 4500.0),
        rng.range(800.0, 1600.0),
    ];
    (x, u, p)
}

/// Fourth-order central difference of `g` in direction `j` of `v` (error O(h^4)).
fn diff4<const N: usize, const R: usize>(
    g: &dyn Fn(&[f64; N]) -> [f64; R],
    v: &[f64; N],
    j: usize,
) -> [f64; R] {
    let h = 1e-4 * v[j].abs().max(1.0);
    let at = |k: f64| {
        let mut w = *v;
        w[j] += k * h;
        g(&w)
    };
    let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
    let mut out = [0.0; R];
    for i in 0..R {
        out[i] = (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h);
    }
    out
}

/// Relative error with a floor: entries much smaller than the largest of their row are
/// compared against that row scale (a derivative of 1e-12 next to one of 1e3 is noise).
fn check_jacobian<const R: usize, const C: usize>(
    name: &str,
    exact: &nalgebra::SMatrix<f64, R, C>,
    fd_cols: &[[f64; R]; C],
    tol: f64,
) {
    check_jacobian_abs(name, exact, fd_cols, tol, 0.0);
}

/// [`check_jacobian`] with an absolute allowance `abs` for the rounding of the differenced
/// function's values.
fn check_jacobian_abs<const R: usize, const C: usize>(
    name: &str,
    exact: &nalgebra::SMatrix<f64, R, C>,
    fd_cols: &[[f64; R]; C],
    tol: f64,
    abs: f64,
) {
    for i in 0..R {
        let row_scale = (0..C).map(|j| exact[(i, j)].abs()).fold(0.0, f64::max);
        for j in 0..C {
            let (a, b) = (exact[(i, j)], fd_cols[j][i]);
            let denom = b.abs().max(1e-4 * row_scale).max(1e-12);
            let err = ((a - b).abs() - abs).max(0.0) / denom;
            assert!(
                err <= tol,
                "{name}[{i},{j}]: {R}x{C} exact {a:e}, finite difference {b:e}, rel {err:e}"
            );
        }
    }
}

fn jacobians_match_finite_differences(mode: SlipMode, relax: bool, seed: u64) {
    jacobians_match_finite_differences_driven(mode, relax, false, seed);
}

/// `driven`: with random wheel torques ([`FourDof::eval_driven`]), which change `h`.
fn jacobians_match_finite_differences_driven(mode: SlipMode, relax: bool, driven: bool, seed: u64) {
    jacobians_match_finite_differences_with(mode, relax, driven, seed, |_| {});
}

/// [`jacobians_match_finite_differences_driven`] on the thesis van changed by `setup`.
fn jacobians_match_finite_differences_with(
    mode: SlipMode,
    relax: bool,
    driven: bool,
    seed: u64,
    setup: impl Fn(&mut FourDof<f64>),
) {
    let mut model = FourDof::<f64>::thesis_van();
    setup(&mut model);
    model.vehicle.slip_mode = mode;
    model.vehicle.lateral_relaxation = relax;
    assert_eq!(model.relaxes(), relax);
    let mut rng = Rng(seed);
    for _ in 0..60 {
        let (x, u, p) = random_point(&mut rng);
        let torque: [f64; 4] = core::array::from_fn(|_| rng.range(-2500.0, 1500.0));
        let t = driven.then_some(&torque);
        let (lin, out) = model.linearize_driven(&x, &u, &p, t);
        assert_eq!(out.ax_drive.is_some(), driven);
        let f_of_x = |xx: &[f64; NX]| model.eval_driven(xx, &u, &p, t).xdot;
        let h_of_x = |xx: &[f64; NX]| model.eval_driven(xx, &u, &p, t).y;
        let f_of_p = |pp: &[f64; NP]| model.eval_driven(&x, &u, pp, t).xdot;
        let h_of_p = |pp: &[f64; NP]| model.eval_driven(&x, &u, pp, t).y;
        let cols_fx: [[f64; NX]; NX] = core::array::from_fn(|j| diff4(&f_of_x, &x, j));
        let cols_hx: [[f64; 4]; NX] = core::array::from_fn(|j| diff4(&h_of_x, &x, j));
        let cols_fp: [[f64; NX]; NP] = core::array::from_fn(|j| diff4(&f_of_p, &p, j));
        let cols_hp: [[f64; 4]; NP] = core::array::from_fn(|j| diff4(&h_of_p, &p, j));
        let f_of_u = |uu: &[f64; NU]| model.eval_driven(&x, uu, &p, t).xdot;
        let h_of_u = |uu: &[f64; NU]| model.eval_driven(&x, uu, &p, t).y;
        let cols_fu: [[f64; NX]; NU] = core::array::from_fn(|j| diff4(&f_of_u, &u, j));
        let cols_hu: [[f64; 4]; NU] = core::array::from_fn(|j| diff4(&h_of_u, &u, j));
        check_jacobian("df/dx", &lin.dfdx, &cols_fx, 1e-6);
        check_jacobian("dh/dx", &lin.dhdx, &cols_hx, 1e-6);
        check_jacobian("df/dp", &lin.dfdp, &cols_fp, 1e-6);
        check_jacobian("dh/dp", &lin.dhdp, &cols_hp, 1e-6);
        check_jacobian("df/du", &lin.dfdu, &cols_fu, 1e-6);
        check_jacobian("dh/du", &lin.dhdu, &cols_hu, 1e-6);
        // The measurement's sensitivity to each torque (the filter chains the torque gains
        // through it), against central differences in the torques; nothing else moves.
        if let (true, Some(per)) = (driven, out.ax_sensor_per_torque) {
            let per = per.map(|d| d.re);
            for w in 0..4 {
                let y_of_t = |tt: &[f64; 4]| model.eval_driven(&x, &u, &p, Some(tt)).y;
                let col = diff4(&y_of_t, &torque, w);
                let want = col[yx::AX];
                assert!(
                    (per[w] - want).abs() <= 1e-6 * want.abs() + 1e-12,
                    "{w}: {} vs {want}",
                    per[w]
                );
                for (i, c) in col.iter().enumerate() {
                    if i != yx::AX {
                        assert!(c.abs() <= 1e-12, "y[{i}] moved with torque {w}: {c}");
                    }
                }
            }
        } else {
            assert_eq!(out.ax_sensor_per_torque.is_some(), driven);
        }
        // The value part of the dual evaluation is the plain evaluation, bit for bit.
        let plain = model.eval_driven(&x, &u, &p, t);
        for i in 0..NX {
            assert_eq!(lin.f[i], plain.xdot[i]);
        }
    }
}

#[test]
fn jacobians_pure_slip_match_finite_differences() {
    jacobians_match_finite_differences(SlipMode::Pure, false, 1);
}

#[test]
fn jacobians_combined_slip_match_finite_differences() {
    jacobians_match_finite_differences(SlipMode::Combined, false, 2);
}

#[test]
fn jacobians_with_tyre_relaxation_match_finite_differences() {
    jacobians_match_finite_differences(SlipMode::Pure, true, 11);
    jacobians_match_finite_differences(SlipMode::Combined, true, 12);
}

#[test]
fn jacobians_with_wheel_torques_match_finite_differences() {
    jacobians_match_finite_differences_driven(SlipMode::Pure, true, true, 21);
    jacobians_match_finite_differences_driven(SlipMode::Combined, false, true, 22);
}

/// The tests above run the default model, whose wheels roll at the tyre's effective rolling
/// radius of their load and spin (module docs of `four_dof`, "Rolling radius"): the slips
/// then depend on the loads, so on every state and parameter the load transfer sees. Here
/// the same with the wheels at the fixed wheel radius, with and without torques.
#[test]
fn jacobians_at_the_fixed_wheel_radius_match_finite_differences() {
    assert!(FourDof::<f64>::thesis_van().rolls_at_tyre_radius());
    let fixed = |m: &mut FourDof<f64>| {
        m.vehicle.effective_rolling_radius = false;
        assert!(!m.rolls_at_tyre_radius());
    };
    jacobians_match_finite_differences_with(SlipMode::Combined, true, false, 12, fixed);
    jacobians_match_finite_differences_with(SlipMode::Combined, false, true, 22, fixed);
}

/// Rolling radius (module docs of `four_dof`): each wheel's slip is `(omega Re(Fz, omega) -
/// Vcx) / D` at the loads the tyres saw (`Outputs::fz`), with `Re` the tyre's
/// (`MagicFormula::effective_rolling_radius`, checked against Pacejka 2012 A3.1 and A3.6 in
/// `tire_reference.rs`), `Vcx = vx - r y_i` unsteered, `D = (Vcx^4 + v0^4)^(1/4)`: 1e-12.
/// In a left turn the right (outer) wheels carry more and roll on a smaller radius, so at
/// equal wheel speeds their slip is lower. Off (or in the thesis form): the wheel radius.
#[test]
fn each_wheel_slips_at_its_rolling_radius_of_its_load() {
    let model = FourDof::<f64>::thesis_van();
    let p = Load::<f64>::load1().apply(&Inertial::unladen()).to_array();
    let mut x = [0.0; NX];
    (x[sx::VX], x[sx::VY], x[sx::YAW_RATE], x[sx::ROLL]) = (18.0, -0.1, 0.25, 0.04);
    let w = 18.0 / 0.34;
    let u = [0.0, w, w * 1.001, w * 1.01, w * 1.012];
    let mut fixed = model.clone();
    fixed.vehicle.effective_rolling_radius = false;
    let mut thesis = model.clone();
    thesis.vehicle.form = ModelForm::Thesis;
    let v = &model.vehicle;
    for (m, rolls) in [(&model, true), (&fixed, false), (&thesis, false)] {
        assert_eq!(m.rolls_at_tyre_radius(), rolls);
        let out = m.eval(&x, &u, &p);
        let ys =
            [v.track_front / 2.0, -v.track_front / 2.0, v.track_rear / 2.0, -v.track_rear / 2.0];
        for i in 0..4 {
            let vcx = x[sx::VX] - x[sx::YAW_RATE] * ys[i];
            let d = (vcx.powi(4) + v.low_speed.powi(4)).powf(0.25);
            let omega = u[ux::OMEGA[i]];
            let radius = if rolls {
                model.tire.effective_rolling_radius(out.fz[i], omega)
            } else {
                v.wheel_radius
            };
            let want = (omega * radius - vcx) / d;
            assert!(
                (out.kappa[i] - want).abs() < 1e-12,
                "{rolls} wheel {i}: {} vs {want}",
                out.kappa[i]
            );
        }
        if rolls {
            assert!(out.fz[wheel::FR] > out.fz[wheel::FL] + 1000.0);
            let re = |i: usize| model.tire.effective_rolling_radius(out.fz[i], u[ux::OMEGA[i]]);
            assert!(re(wheel::FR) < re(wheel::FL) && re(wheel::RR) < re(wheel::RL));
            // 0.3399 m at the unladen static load: within 3 % below the unloaded radius.
            assert!((0.33..0.345).contains(&re(wheel::FL)), "{}", re(wheel::FL));
        }
    }
}

/// A road 5 % uphill, banked 6 % left side down, its bank turning at 0.03 rad/s.
fn graded_banked_road() -> Road<f64> {
    Road { grade: 0.05_f64.atan(), bank: -(0.06_f64.atan()), bank_rate: 0.03 }
}

#[test]
fn jacobians_on_a_graded_banked_road_match_finite_differences() {
    // The road's pull is a constant, but its normal gravity moves the loads, the roll moment,
    // the pitch and the accelerometer, and the torques' balance gains the wheels' spin-up.
    let road = |m: &mut FourDof<f64>| m.road = graded_banked_road();
    jacobians_match_finite_differences_with(SlipMode::Combined, true, true, 31, road);
    jacobians_match_finite_differences_with(SlipMode::Combined, false, false, 32, road);
    jacobians_match_finite_differences_with(SlipMode::Pure, false, true, 33, |m| {
        road(m);
        m.vehicle.form = ModelForm::Thesis;
    });
}

/// Reference values of `Road::gravity` (module docs of `vehicle::road`): exact for the rotation
/// grade then bank, so the vector keeps its length `g` (1e-12); the checks refuse what is not a
/// road, naming the field.
#[test]
fn road_gravity_and_its_checks() {
    let g = 9.81;
    assert_eq!(Road::<f64>::level().gravity(g), [0.0, 0.0, -g]);
    assert!(Road::<f64>::level().is_level() && !graded_banked_road().is_level());
    // 5 % uphill: gravity pulls back by g 0.05 / sqrt(1 + 0.05^2).
    let up = Road { grade: 0.05_f64.atan(), bank: 0.0, bank_rate: 0.0 };
    let [gx, gy, gz] = up.gravity(g);
    assert!((gx + g * 0.05 / 1.0025_f64.sqrt()).abs() < 1e-12 && gy == 0.0);
    assert!((gz + g / 1.0025_f64.sqrt()).abs() < 1e-12);
    // Left side down (negative bank): gravity pulls to the left (+y).
    let [gx, gy, gz] = graded_banked_road().gravity(g);
    assert!(gx < 0.0 && gy > 0.0 && gz < 0.0);
    assert!(((gx * gx + gy * gy + gz * gz).sqrt() - g).abs() < 1e-12);
    assert!(graded_banked_road().validate().is_ok());
    for (road, field) in [
        (Road { grade: f64::NAN, ..Road::level() }, "road.grade"),
        (Road { bank: 0.8, ..Road::level() }, "road.bank"),
        (Road { grade: -0.8, ..Road::level() }, "road.grade"),
        (Road { bank_rate: f64::INFINITY, ..Road::level() }, "road.bank_rate"),
    ] {
        match road.validate() {
            Err(dekf_core::Error::InvalidParameter { name, .. }) => assert_eq!(name, field),
            other => panic!("{road:?}: {other:?}"),
        }
    }
}

/// On a road (module docs of `vehicle::road`) the model is the level-road model with gravity
/// `g_n = g cos(grade) cos(bank)` plus gravity's pull in the road plane on `vx'` and `vy'`,
/// plus the bank rate on the roll-rate gyroscope, and, with wheel torques, the wheels spun up
/// by the pull: `ax_drive` lower by `g_x I / (m + I)` with `I = sum cos(delta_i) I_w / r_i^2`.
/// Both forms, 40 random points each; 1e-12 relative (the same operations but the additions).
#[test]
fn on_a_road_the_model_is_the_level_model_at_normal_gravity_plus_the_pull() {
    let road = graded_banked_road();
    let [gx, gy, gz] = road.gravity(9.81);
    let mut rng = Rng(41);
    for form in [ModelForm::Coupled, ModelForm::Thesis] {
        let mut on_road = FourDof::<f64>::thesis_van();
        on_road.vehicle.form = form;
        on_road.vehicle.ackermann = 0.0;
        let mut level = on_road.clone();
        on_road.road = road;
        level.vehicle.gravity = -gz;
        assert_eq!(on_road.normal_gravity(), -gz);
        for _ in 0..40 {
            let (x, u, p) = random_point(&mut rng);
            let t: [f64; 4] = core::array::from_fn(|_| rng.range(-2500.0, 1500.0));
            let a = on_road.eval_driven(&x, &u, &p, Some(&t));
            let b = level.eval_driven(&x, &u, &p, Some(&t));
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (1.0 + y.abs());
            for i in 0..NX {
                let pull = match i {
                    sx::VX => gx,
                    sx::VY => gy,
                    _ => 0.0,
                };
                assert!(close(a.xdot[i], b.xdot[i] + pull), "{form:?} xdot[{i}]");
            }
            assert!(close(a.y[yx::ROLL_RATE], b.y[yx::ROLL_RATE] + road.bank_rate));
            assert_eq!((a.y[yx::YAW_RATE], a.y[yx::AY]), (b.y[yx::YAW_RATE], b.y[yx::AY]));
            assert_eq!((a.fz, a.fy_body, a.ax, a.ay), (b.fz, b.fy_body, b.ax, b.ay));
            let cd = u[ux::STEER].cos();
            let spin: f64 = (0..4)
                .map(|i| {
                    let r = if on_road.rolls_at_tyre_radius() {
                        on_road.tire.effective_rolling_radius(a.fz[i], u[ux::OMEGA[i]])
                    } else {
                        on_road.vehicle.wheel_radius
                    };
                    (if i < 2 { cd } else { 1.0 }) * on_road.vehicle.wheel_inertia / (r * r)
                })
                .sum();
            let (da, db) = (a.ax_drive.unwrap(), b.ax_drive.unwrap());
            let want = db - gx * spin / (p[px::MASS] + spin);
            assert!((da - want).abs() <= 1e-12 * (1.0 + want.abs()), "{form:?}: {da} vs {want}");
        }
    }
}

/// An IMU off the CoG (behind, to the left and below it for every sampled `b` and `hs`).
const IMU_OFF_COG: [f64; 3] = [-0.9, 0.25, 0.1];

#[test]
fn jacobians_with_the_imu_off_the_cog_match_finite_differences() {
    // The lever arm moves with b and hs (and e = m hs / ms), and reads r', p' of f. The
    // points of the tests above (seeds 12, 22, 21), now with the IMU off the CoG.
    let imu = |m: &mut FourDof<f64>| m.vehicle.imu_position = Some(IMU_OFF_COG);
    jacobians_match_finite_differences_with(SlipMode::Combined, true, false, 12, imu);
    jacobians_match_finite_differences_with(SlipMode::Combined, false, true, 22, imu);
    jacobians_match_finite_differences_with(SlipMode::Pure, false, true, 21, |m| {
        imu(m);
        m.vehicle.form = ModelForm::Thesis;
    });
}

/// An IMU placed exactly at the sprung CoG reads what the model without a position reads (to
/// rounding), in both forms: the offset is measured from where the model puts the CoG,
/// `(-b, 0, e)` with `e = m hs / ms` (coupled) or `(-b, 0, hs)` (thesis).
#[test]
fn an_imu_placed_at_the_cog_reads_as_the_default() {
    let mut rng = Rng(41);
    for form in [ModelForm::Coupled, ModelForm::Thesis] {
        let mut at_cog = FourDof::<f64>::thesis_van();
        at_cog.vehicle.form = form;
        let plain = at_cog.clone();
        for _ in 0..40 {
            let (x, u, p) = random_point(&mut rng);
            let ms = p[px::MASS] - at_cog.vehicle.unsprung_mass;
            let z = match form {
                ModelForm::Coupled => p[px::MASS] * p[px::HS] / ms,
                ModelForm::Thesis => p[px::HS],
            };
            at_cog.vehicle.imu_position = Some([-p[px::B], 0.0, z]);
            let (a, b) = (at_cog.eval(&x, &u, &p), plain.eval(&x, &u, &p));
            for i in 0..4 {
                assert!((a.y[i] - b.y[i]).abs() <= 1e-12 * (1.0 + b.y[i].abs()), "{form:?} y[{i}]");
            }
            assert_eq!(a.xdot, b.xdot);
        }
    }
}

/// Signs of the lever arm at zero roll (ISO 8855, x forward, y left, z up): an IMU ahead of
/// the CoG in a steady left turn reads the centripetal `-r^2 x` along x and, while the yaw
/// rate grows, `+r' x` to the left; one above the CoG reads `-p' z` (a positive roll
/// acceleration swings it to the right) and, rolling while yawing, `+2 r p z` along x.
#[test]
fn imu_offset_acceleration_signs() {
    use dekf_core::vehicle::four_dof::imu_offset_acceleration;
    let a = imu_offset_acceleration([1.0, 0.0, 0.0], (0.0, 1.0), 0.0, 0.0, 0.5, 2.0);
    assert_eq!(a, [-0.25, 2.0, 0.0]);
    let a = imu_offset_acceleration([0.0, 0.0, 1.0], (0.0, 1.0), 1.0, 3.0, 1.0, 0.0);
    assert_eq!(a, [2.0, -3.0, -1.0]);
}

#[test]
fn discrete_jacobians_match_finite_differences_euler_and_rk4() {
    let mut model = FourDof::<f64>::thesis_van();
    let mut rng = Rng(3);
    for (integ, relax) in [
        (Integrator::Euler, false),
        (Integrator::Rk4, false),
        (Integrator::Euler, true),
        (Integrator::Rk4, true),
    ] {
        model.vehicle.lateral_relaxation = relax;
        for _ in 0..20 {
            let (x, u, p) = random_point(&mut rng);
            let dt = 0.01;
            let s = model.step_linearized(&x, &u, &p, dt, integ);
            let plain = model.step(&x, &u, &p, dt, integ);
            for i in 0..NX {
                assert_eq!(s.x[i], plain[i]);
            }
            let g_x = |xx: &[f64; NX]| model.step(xx, &u, &p, dt, integ);
            let g_p = |pp: &[f64; NP]| model.step(&x, &u, pp, dt, integ);
            let cols_x: [[f64; NX]; NX] = core::array::from_fn(|j| diff4(&g_x, &x, j));
            let cols_p: [[f64; NX]; NP] = core::array::from_fn(|j| diff4(&g_p, &p, j));
            let g_u = |uu: &[f64; NU]| model.step(&x, uu, &p, dt, integ);
            let cols_u: [[f64; NX]; NU] = core::array::from_fn(|j| diff4(&g_u, &u, j));
            // The differenced values are states (vx up to 50 m/s): their rounding, 1.5 eps
            // |x| per value through the 4-point stencil over h >= 1e-4, is up to ~1e-10.
            let abs = 4.0 * f64::EPSILON * x[0].abs() / 1e-4;
            check_jacobian_abs("F", &s.f_x, &cols_x, 1e-6, abs);
            check_jacobian_abs("G", &s.f_p, &cols_p, 1e-6, abs);
            check_jacobian_abs("dx/du", &s.f_u, &cols_u, 1e-6, abs);
        }
    }
}

#[test]
fn euler_jacobian_is_identity_plus_dt_times_dfdx() {
    let model = FourDof::<f64>::thesis_van();
    let (x, u, p) = random_point(&mut Rng(4));
    let (lin, _) = model.linearize(&x, &u, &p);
    let s = model.step_linearized(&x, &u, &p, 0.01, Integrator::Euler);
    let expect = nalgebra::SMatrix::<f64, NX, NX>::identity() + lin.dfdx * 0.01;
    assert!((s.f_x - expect).abs().max() < 1e-15);
    assert!((s.f_p - lin.dfdp * 0.01).abs().max() < 1e-15);
    assert!((s.f_u - lin.dfdu * 0.01).abs().max() < 1e-15);
}

/// Straight rolling at `vx` with road-wheel angle `steer`: the wheel speeds of free rolling
/// under the unladen van's static loads at the default model's rolling radii (module docs of
/// `four_dof`, "Rolling radius"; a thesis-form model, which rolls at the 0.35 m wheel radius,
/// sees them as driving by 3 %).
fn rolling(vx: f64, steer: f64) -> ([f64; NX], [f64; NU]) {
    rolling_at(&FourDof::<f64>::thesis_van(), &Inertial::unladen(), vx, steer)
}

/// [`rolling`] for `model` under the static loads of `p`.
fn rolling_at(
    model: &FourDof<f64>,
    p: &Inertial<f64>,
    vx: f64,
    steer: f64,
) -> ([f64; NX], [f64; NU]) {
    let w = common::free_rolling_spins(model, p, vx);
    let mut x = [0.0; NX];
    x[sx::VX] = vx;
    (x, [steer, w[0], w[1], w[2], w[3]])
}

#[test]
fn standstill_is_an_exact_equilibrium() {
    let model = FourDof::<f64>::thesis_van();
    let p = Inertial::<f64>::unladen().to_array();
    for mode in [SlipMode::Pure, SlipMode::Combined] {
        let mut m = model.clone();
        m.vehicle.slip_mode = mode;
        let out = m.eval(&[0.0; NX], &[0.0; NU], &p);
        assert_eq!(out.xdot, [0.0; NX], "{mode:?}");
        assert_eq!(out.y, [0.0; 4]);
        assert_eq!(out.beta, 0.0);
        // Static loads: sum m g, split c/l : b/l (thesis 4.19-4.22 at rest).
        let total: f64 = out.fz.iter().sum();
        assert!((total - 2200.0 * 9.81).abs() < 1e-9);
        let front = out.fz[wheel::FL] + out.fz[wheel::FR];
        assert!((front - 2200.0 * 9.81 * (2.7 - 1.3) / 2.7).abs() < 1e-9);
    }
}

#[test]
fn finite_from_zero_to_200_kph_with_steer_and_slip() {
    for relax in [false, true] {
        let mut model = FourDof::<f64>::thesis_van();
        model.vehicle.lateral_relaxation = relax;
        let p = Inertial::<f64>::unladen().to_array();
        let mut v = 0.0;
        while v <= 200.0 / 3.6 {
            for &steer in &[-0.3, 0.0, 0.05, 0.3] {
                for &slip in &[-1.0, -0.1, 0.0, 0.2, 1.0] {
                    for &vy in &[-2.0, 0.0, 0.5] {
                        let w = v / 0.35 * (1.0 + slip) + 0.3 * slip;
                        let x = [v, vy, 0.2 * steer, 0.01, -0.05, -0.3 * steer, 0.02];
                        let u = [steer, w, w, w, w];
                        let (lin, out) = model.linearize(&x, &u, &p);
                        assert!(out.xdot.iter().all(|d| d.is_finite_all()), "v = {v}");
                        assert!(lin.dhdx.iter().all(|e| e.is_finite()));
                        assert!(out.ltr.is_finite_all() && out.beta.is_finite_all());
                    }
                }
            }
            v += 0.25;
        }
    }
}

#[test]
fn straight_free_rolling_has_no_lateral_or_yaw_acceleration() {
    // The tyre's asymmetric shifts (PHY1, PVY1, QDZ6, ...) are mirrored on the right side, so
    // a free-rolling car does not pull.
    let model = FourDof::<f64>::thesis_van();
    let p = Inertial::<f64>::unladen().to_array();
    let (x, u) = rolling(20.0, 0.0);
    let out = model.eval(&x, &u, &p);
    assert!(out.xdot[sx::VY].abs() < 1e-12);
    assert!(out.xdot[sx::YAW_RATE].abs() < 1e-12);
    assert!(out.xdot[sx::ROLL_RATE].abs() < 1e-12);
}

#[test]
fn signs_left_turn_driving_braking() {
    let relaxed = FourDof::<f64>::thesis_van();
    assert!(relaxed.relaxes());
    // The instantaneous signs through the tyres: without relaxation (with it, the tyres see
    // the steer only as the relaxed slips follow, whose sign is checked after).
    let mut model = relaxed.clone();
    model.vehicle.lateral_relaxation = false;
    let p = Inertial::<f64>::unladen().to_array();
    // Steer left from straight running: front tyres push left, yaw accelerates left.
    let (x, u) = rolling(20.0, 0.03);
    let slip_rate = relaxed.eval(&x, &u, &p).xdot;
    assert!(slip_rate[sx::SLIP_FRONT] < 0.0 && slip_rate[sx::SLIP_REAR].abs() < 1e-12);
    let out = model.eval(&x, &u, &p);
    assert!(out.alpha[wheel::FL] < 0.0 && out.alpha[wheel::FR] < 0.0);
    assert!(out.fy_body[wheel::FL] > 0.0 && out.fy_body[wheel::FR] > 0.0);
    assert!(out.xdot[sx::YAW_RATE] > 0.0);
    assert!(out.ay > 0.0);
    // Driving wheels (omega r > v): forward force; locked wheels: backward.
    let (x, mut u) = rolling(20.0, 0.0);
    u[ux::OMEGA_RL] *= 1.05;
    u[ux::OMEGA_RR] *= 1.05;
    let out = model.eval(&x, &u, &p);
    assert!(out.kappa[wheel::RL] > 0.0 && out.fx_body[wheel::RL] > 0.0);
    assert!(out.xdot[sx::VX] > 0.0 && out.y[yx::AX] > 0.0);
    let (x, mut u) = rolling(20.0, 0.0);
    u[1..].iter_mut().for_each(|w| *w = 0.0);
    let out = model.eval(&x, &u, &p);
    assert!(out.xdot[sx::VX] < -5.0, "a locked car decelerates: {}", out.xdot[sx::VX]);
    // Braking moves load to the front axle.
    assert!(out.fz[wheel::FL] > out.fz[wheel::RL]);
}

/// Drive torque (module docs of `four_dof`, "Drive torque"): the measurement's `ax` from the
/// wheel torques' longitudinal balance. Reference: the hand formula `ax = (sum_i [cos(d_i)
/// (T_i / r - f_r Fz_i) - sin(d_i) Fy_i] - drag) / (m + sum_i cos(d_i) I_w / r^2)` with
/// `f_r = f_r0 (1 + |vx| / v_r)`, evaluated from the model's own loads and tyre forces (the
/// wheel-frame `Fy` recovered from the body-frame forces), in the thesis form (parallel steer,
/// no drag, no pitch: `y[AX] = ax`). Straight ahead it reduces to a number worked by hand:
/// rear torques 800 N m each, 20 m/s, 2200 kg: `(1600 / 0.35 - 0.010 (1 + 20 / 44.7) 2200
/// 9.81) / (2200 + 4 1.136 / 0.35^2) = 1.90383 m/s^2`. Tolerance 1e-12 relative (the same
/// arithmetic in another order), 1e-5 m/s^2 for the hand number (its rounding).
#[test]
fn wheel_torques_give_ax_from_the_longitudinal_balance() {
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.form = ModelForm::Thesis;
    let p = Inertial::<f64>::unladen().to_array();
    let m = p[px::MASS];
    let (x, u) = rolling(20.0, 0.0);
    let t = [0.0, 0.0, 800.0, 800.0];
    let out = model.eval_driven(&x, &u, &p, Some(&t));
    let a = out.ax_drive.expect("torques given");
    assert!((a - 1.90383).abs() < 1e-5, "straight: {a}");
    assert_eq!(out.y[yx::AX], a);
    // Without torques the measurement is the slip forces' `ax`.
    let plain = model.eval(&x, &u, &p);
    assert!(plain.ax_drive.is_none());
    assert_eq!(plain.y[yx::AX], plain.ax);
    // Steered, braking at the front, driving at the rear, every wheel different; in the thesis
    // form (the wheel radius) and in the coupled form (each wheel's lever arm its rolling
    // radius at its load and spin, module docs "Rolling radius"; drag).
    let mut coupled = FourDof::<f64>::thesis_van();
    coupled.vehicle.ackermann = 0.0;
    assert!(!model.rolls_at_tyre_radius() && coupled.rolls_at_tyre_radius());
    for model in [model, coupled] {
        let v = model.vehicle.clone();
        let (mut x, mut u) = rolling(15.0, 0.06);
        x[sx::VY] = 0.2;
        x[sx::YAW_RATE] = 0.15;
        u[ux::OMEGA_RL] *= 1.02;
        let t = [-600.0, -450.0, 900.0, 700.0];
        let out = model.eval_driven(&x, &u, &p, Some(&t));
        let iw = v.wheel_inertia;
        let rw = |i: usize| {
            if model.rolls_at_tyre_radius() {
                model.tire.effective_rolling_radius(out.fz[i], u[ux::OMEGA[i]])
            } else {
                v.wheel_radius
            }
        };
        if model.rolls_at_tyre_radius() {
            assert!((rw(0) - rw(3)).abs() > 1e-4, "the loads differ, so do the radii");
        }
        let drag = match v.form {
            ModelForm::Thesis => 0.0,
            ModelForm::Coupled => 0.5 * v.air_density * v.drag_area * x[sx::VX] * x[sx::VX],
        };
        let f_r = v.rolling_resistance * (1.0 + x[sx::VX].abs() / v.rolling_resistance_speed);
        let (sd, cd) = u[ux::STEER].sin_cos();
        let (mut force, mut spin) = (-drag, 0.0);
        for i in 0..4 {
            let (s, c) = if i < 2 { (sd, cd) } else { (0.0, 1.0) };
            let fy = -out.fx_body[i] * s + out.fy_body[i] * c;
            force += c * (t[i] / rw(i) - f_r * out.fz[i]) - s * fy;
            spin += c * iw / (rw(i) * rw(i));
        }
        let want = force / (m + spin);
        let got = out.ax_drive.expect("torques given");
        assert!(((got - want) / want).abs() < 1e-12, "{:?} steered: {got} against {want}", v.form);
        if v.form == ModelForm::Thesis {
            assert_eq!(out.y[yx::AX], got);
        }
        // The torques change only the measurement's `ax`: the state derivative is the same.
        assert_eq!(out.xdot, model.eval(&x, &u, &p).xdot);
    }
}

/// Quasi-static pitch (coupled form): the accelerometer's `ax` carries the gravity component of
/// the pitch that the longitudinal forces cause. Reference: the hand formula of the module
/// docs, `theta = -hs sum Fx / (k_theta - m g hs)`, `ax_sensor = ax cos(theta) - g
/// sin(theta)` (no roll, so `a_z = 0`), evaluated here from the model's own tyre forces;
/// the unladen van's pitch gradient must be 0.15 deg per m/s^2 (the simulator's documented
/// figure for 350 kN m/rad).
#[test]
fn pitch_puts_gravity_into_the_longitudinal_specific_force() {
    let model = FourDof::<f64>::thesis_van();
    let p = Inertial::<f64>::unladen().to_array();
    let (m, hs, g) = (p[px::MASS], p[px::HS], 9.81);
    for factor in [1.04, 0.97] {
        let (x, mut u) = rolling(20.0, 0.0);
        u[ux::OMEGA_RL] *= factor;
        u[ux::OMEGA_RR] *= factor;
        let out = model.eval(&x, &u, &p);
        let fx: f64 = out.fx_body.iter().sum();
        let theta = -hs * fx / (350_000.0 - m * g * hs);
        assert!((out.pitch - theta).abs() <= 1e-15, "{} vs {theta}", out.pitch);
        let expect = out.ax * theta.cos() - g * theta.sin();
        assert!((out.ax_sensor - expect).abs() <= 1e-12);
        assert_eq!(out.y[yx::AX], out.ax_sensor);
        // Accelerating pitches the nose up and the sensor reads more than ax; braking too.
        assert!(out.ax_sensor.abs() > out.ax.abs());
        let gradient_deg = (-theta / (fx / m)).to_degrees();
        assert!((gradient_deg - 0.150).abs() < 0.005, "pitch gradient {gradient_deg} deg/(m/s^2)");
    }
    // An infinitely stiff suspension does not pitch; the thesis form has no pitch.
    let (x, mut u) = rolling(20.0, 0.0);
    u[ux::OMEGA_RL] *= 1.04;
    let mut stiff = model.clone();
    stiff.vehicle.pitch_stiffness = f64::INFINITY;
    let out = stiff.eval(&x, &u, &p);
    assert_eq!((out.pitch, out.ax_sensor), (0.0, out.ax));
    let mut thesis = model.clone();
    thesis.vehicle.form = ModelForm::Thesis;
    let out = thesis.eval(&x, &u, &p);
    assert_eq!((out.pitch, out.ax_sensor), (0.0, out.ax));
}

/// Runs the model at constant inputs until it settles (RK4, 1 ms).
fn settle(model: &FourDof<f64>, x0: [f64; NX], u: [f64; NU], p: &[f64; NP], t: f64) -> [f64; NX] {
    let mut x = x0;
    let n = (t / 1e-3) as usize;
    for _ in 0..n {
        x = model.step(&x, &u, p, 1e-3, Integrator::Rk4);
        // Hold the speed: the wheels roll at the current vx (free rolling).
        x[sx::VX] = x0[sx::VX];
    }
    x
}

#[test]
fn steady_state_left_turn_roll_gradient_and_load_transfer_thesis_form() {
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.form = ModelForm::Thesis;
    let inertial = Inertial::<f64>::unladen();
    let p = inertial.to_array();
    let (x0, u) = rolling_at(&model, &inertial, 20.0, 0.02);
    let x = settle(&model, x0, u, &p, 15.0);
    let out = model.eval(&x, &u, &p);
    // Steady state (vx held after each RK4 step, so the fixed point is off by O(dt vx')):
    // the other derivatives vanish, ay = vx r, turning left.
    assert!(out.xdot[1..].iter().all(|d| d.abs() < 1e-5), "{:?}", out.xdot);
    assert!(x[sx::YAW_RATE] > 0.0);
    let ay_kin = x[sx::VX] * x[sx::YAW_RATE];
    assert!((out.ay - ay_kin).abs() < 1e-6 * ay_kin.abs().max(1.0));
    // Roll gradient from eq. 4.8 at rest: phi / ay = ms hs / (k_phi - ms g hs).
    let ms = inertial.mass - 150.0;
    let grad = ms * inertial.hs / (58_000.0 - ms * 9.81 * inertial.hs);
    assert!(x[sx::ROLL] > 0.0, "the body rolls to the right in a left turn");
    assert!((x[sx::ROLL] / out.ay - grad).abs() < 1e-6 * grad);
    // Load moves to the right (outer) wheels: LTR < 0, and |LTR| = 2 ay h / (g t).
    let h = inertial.hs + 0.35;
    let ltr = -2.0 * out.ay * h / (9.81 * 1.54);
    assert!(out.ltr < 0.0);
    // Two fixed-point iterations of the load-transfer loop (the default) leave the loads a
    // step behind the final accelerations: within 0.1 %. More iterations converge.
    assert!((out.ltr - ltr).abs() < 1e-3 * ltr.abs(), "LTR {} vs {}", out.ltr, ltr);
    let mut model4 = model.clone();
    model4.vehicle.load_transfer_iterations = 4;
    let out4 = model4.eval(&x, &u, &p);
    let ltr4 = -2.0 * out4.ay * h / (9.81 * 1.54);
    assert!((out4.ltr - ltr4).abs() < 1e-9, "LTR {} vs {}", out4.ltr, ltr4);
    // The accelerometer reads the specific force in the rolled body frame.
    let expect = out.ay * x[sx::ROLL].cos() + 9.81 * x[sx::ROLL].sin();
    assert!((out.ay_sensor - expect).abs() < 1e-12);
    assert!(out.ay_sensor > out.ay);
}

#[test]
fn steady_state_left_turn_roll_balance_and_load_transfer_coupled_form() {
    let model = FourDof::<f64>::thesis_van();
    assert_eq!(model.vehicle.form, ModelForm::Coupled);
    let inertial = Load::<f64>::load2().apply(&Inertial::unladen());
    let (m, hs) = (inertial.mass, inertial.hs);
    let p = inertial.to_array();
    let (x0, u) = rolling_at(&model, &inertial, 20.0, 0.02);
    let x = settle(&model, x0, u, &p, 15.0);
    let out = model.eval(&x, &u, &p);
    // Combined-slip drag makes vx' larger here, so the held-speed fixed point is looser.
    assert!(out.xdot[1..].iter().all(|d| d.abs() < 2e-4), "{:?}", out.xdot);
    let (phi, r) = (x[sx::ROLL], x[sx::YAW_RATE]);
    let a_y = x[sx::VX] * r;
    assert!(phi > 0.0 && r > 0.0);
    // Newton with the sprung CoG offset e sin(phi) rotating with the yaw rate:
    // sum Fy = m vx r + m hs sin(phi) r^2 (ms e = m hs).
    let fy = m * out.ay;
    assert!((fy - (m * a_y + m * hs * phi.sin() * r * r)).abs() < 1e-5 * fy.abs(), "{fy}");
    // Roll balance about the axle plane: k_phi phi - m g hs sin(phi) = m hs cos(phi) vx r.
    let lhs = 58_000.0 * phi - m * 9.81 * hs * phi.sin();
    let rhs = m * hs * phi.cos() * a_y;
    assert!((lhs - rhs).abs() < 1e-4 * rhs.abs(), "{lhs} vs {rhs}");
    // Lateral transfer: springs and dampers carry k_phi phi, the roll centre in the axle
    // plane carries r_w sum Fy: LTR = -2 (k_phi phi + r_w sum Fy) / (t m g).
    let mut model4 = model.clone();
    model4.vehicle.load_transfer_iterations = 10;
    let out4 = model4.eval(&x, &u, &p);
    let elastic = 58_000.0 * phi + 8_000.0 * x[sx::ROLL_RATE];
    let ltr = -2.0 * (elastic + 0.35 * m * out4.ay) / (1.54 * m * 9.81);
    assert!((out4.ltr - ltr).abs() < 1e-9, "LTR {} vs {}", out4.ltr, ltr);
    assert!((out.ltr - ltr).abs() < 1e-3 * ltr.abs(), "two iterations: {} vs {}", out.ltr, ltr);
    // The accelerometer at the sprung CoG reads more than the CoG's ay (gravity component).
    assert!(out.ay_sensor > out.ay);
}

#[test]
fn f32_model_agrees_with_f64() {
    let m64 = FourDof::<f64>::thesis_van();
    let m32 = FourDof::<f32>::new(
        VehicleParams::<f64>::default().cast(),
        dekf_core::tire::MagicFormula {
            coeffs: m64.tire.coeffs.cast(),
            version: m64.tire.version,
            side: m64.tire.side,
        },
    );
    let mut rng = Rng(5);
    for _ in 0..50 {
        let (x, u, p) = random_point(&mut rng);
        let out64 = m64.eval(&x, &u, &p);
        let out32 = m32.eval(&to32(&x), &to32(&u), &to32(&p));
        let (lin32, _) = m32.linearize(&to32(&x), &to32(&u), &to32(&p));
        for i in 0..NX {
            let scale = out64.xdot.iter().map(|v| v.abs()).fold(1.0, f64::max);
            assert!(
                (f64::from(out32.xdot[i]) - out64.xdot[i]).abs() < 2e-4 * scale,
                "xdot[{i}]: f32 {} f64 {}",
                out32.xdot[i],
                out64.xdot[i]
            );
        }
        assert!(lin32.dfdx.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn dual_outputs_carry_derived_quantity_gradients() {
    // Thesis form: d(ay_sensor)/d(roll) = -ay sin(phi) + g cos(phi) + cos(phi) d(ay)/d(roll).
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.form = ModelForm::Thesis;
    let (x, u, p) = random_point(&mut Rng(6));
    let (_, out) = model.linearize(&x, &u, &p);
    let phi = x[sx::ROLL];
    let d_ay = out.ay.eps[sx::ROLL];
    let expect = -out.ay.re * phi.sin() + 9.81 * phi.cos() + phi.cos() * d_ay;
    assert!((out.ay_sensor.eps[sx::ROLL] - expect).abs() < 1e-9);
    let _: Dual<f64, { NX + NP + NU }> = out.beta;
}

#[test]
fn coupling_reproduces_table_5_1() {
    let empty = Inertial::<f64>::unladen();
    for (load, table) in [
        // Table 5-1: (m, iz, b, ix, hs). Load 1's iz is 3700 in the table but computes to
        // 3660.7 (NOTES.md); checked against the composition, not the table, for that entry.
        (Load::<f64>::load2(), (2700.0, 3216.3, 1.34, 1171.0, 0.52)),
        (Load::<f64>::load1(), (3700.0, 3660.7, 1.38, 1385.0, 0.649)),
    ] {
        let truth = load.apply(&empty);
        assert!((truth.mass - table.0).abs() < 1e-9);
        assert!((truth.iz - table.1).abs() / table.1 < 0.005, "iz {}", truth.iz);
        assert!((truth.b - table.2).abs() < 0.005, "b {}", truth.b);
        assert!((truth.ix - table.3).abs() / table.3 < 0.005, "ix {}", truth.ix);
        assert!((truth.hs - table.4).abs() < 0.005, "hs {}", truth.hs);
        // The coupling formula from (m, b, hs) gives the same inertias as the composition.
        let (iz, ix) = coupled_inertias(
            &empty,
            truth.mass,
            truth.b,
            truth.hs,
            LoadInertia { iz: load.iz, ix: load.ix },
            1.0,
        );
        assert!((iz - truth.iz).abs() < 1e-9 && (ix - truth.ix).abs() < 1e-9);
    }
}

#[test]
fn coupling_with_default_load_shape_is_close_and_well_conditioned() {
    let empty = Inertial::<f64>::unladen();
    let shape = LoadShape::default();
    for load in [Load::<f64>::load1(), Load::<f64>::load2()] {
        let truth = load.apply(&empty);
        let (iz, ix) = estimated_inertias(&empty, &shape, truth.mass, truth.b, truth.hs);
        assert!((iz - truth.iz).abs() / truth.iz < 0.01, "iz {iz} vs {}", truth.iz);
        assert!((ix - truth.ix).abs() / truth.ix < 0.05, "ix {ix} vs {}", truth.ix);
    }
    // Unladen with a slightly wrong CoG: bounded, no blow-up at m = m_e.
    let (iz, ix) = estimated_inertias(&empty, &shape, 2200.0, 1.32, 0.42);
    assert!(iz > 3000.0 && iz < 3020.0, "{iz}");
    assert!(ix > 950.0 && ix < 955.0, "{ix}");
    // Lighter than empty: the empty vehicle's inertias (plus the tiny CoG term).
    let (iz, _) = estimated_inertias(&empty, &shape, 2100.0, 1.3, 0.41);
    assert!((iz - 3000.0).abs() < 1e-9);
}

#[test]
fn validation_rejects_impossible_parameters() {
    let v = VehicleParams::<f64>::default();
    assert!(v.validate().is_ok());
    assert!(Inertial::<f64>::unladen().validate(&v).is_ok());
    let mut bad = Inertial::<f64>::unladen();
    bad.mass = -1.0;
    assert!(matches!(
        bad.validate(&v),
        Err(dekf_core::Error::InvalidParameter { name: "mass", .. })
    ));
    let mut bad = Inertial::<f64>::unladen();
    bad.b = 2.8;
    assert!(matches!(bad.validate(&v), Err(dekf_core::Error::InvalidParameter { name: "b", .. })));
    let mut bad = Inertial::<f64>::unladen();
    bad.ix = f64::NAN;
    assert!(bad.validate(&v).is_err());
    let mut vb = v.clone();
    vb.wheelbase = 0.0;
    assert!(vb.validate().is_err());
    let _ = px::NAMES;
}

/// Lateral tyre relaxation (module docs of `four_dof`): the relaxed slip of an axle moves
/// towards the kinematic slip at the rate `D / sigma`, with the relaxation length
/// `sigma = |K_ya(Fz)| / C_y` (Pacejka 2012 sec. 7.2) at the axle's static load. Here the
/// cornering stiffness is taken independently, by a central difference of the tyre's `Fy`
/// at zero slip, and `C_y` from the thesis `.tir` (LATERAL_STIFFNESS = 157632.5 N/m).
#[test]
fn relaxed_slip_moves_at_the_rate_of_the_relaxation_length() {
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.lateral_relaxation = true;
    let p = Inertial::<f64>::unladen().to_array();
    let (vx, vy) = (20.0, 0.3);
    let (mut x, u) = rolling(vx, 0.0);
    x[sx::VY] = vy;
    let out = model.eval(&x, &u, &p);
    let l = model.vehicle.wheelbase;
    let w = p[px::MASS] * model.vehicle.gravity;
    let c_y = 157_632.5;
    assert_eq!(model.tire.coeffs.lateral_stiffness, c_y);
    let ky = |fz: f64| {
        let at = |ta: f64| {
            let inp = TireInput { kappa: 0.0, tan_alpha: ta, gamma: 0.0, fz, vcx: vx };
            model.tire.eval(&inp, SlipMode::Pure).fy
        };
        (at(1e-5) - at(-1e-5)) / 2e-5
    };
    let d = (vx.powi(4) + 1.0).powf(0.25);
    let tau = model.vehicle.carcass_damping_time;
    assert_eq!(tau, 0.003);
    for (state, fz, wheels) in [
        (sx::SLIP_FRONT, w * (l - p[px::B]) / l / 2.0, [wheel::FL, wheel::FR]),
        (sx::SLIP_REAR, w * p[px::B] / l / 2.0, [wheel::RL, wheel::RR]),
    ] {
        let sigma = ky(fz).abs() / c_y;
        // With the relaxed slip at zero a tyre sees the carcass damper's share
        // `tau_c D / sigma` of its kinematic slip (Kelvin-Voigt: `s + tau_c s'`).
        for i in wheels {
            let seen = out.alpha[i].tan();
            let want = vy / d * (tau * d / sigma);
            assert!((seen - want).abs() < 1e-4 * want, "wheel {i}: {seen} vs {want}");
        }
        assert!((0.3..0.45).contains(&sigma), "sigma {sigma}");
        // Straight, no yaw: each wheel's kinematic slip is vy / D.
        let expect = d * (vy / d) / sigma;
        // 1e-4: the difference quotient at zero slip sees the curve's slope beside its
        // horizontal shift SHy (4.E27), where K_ya is defined.
        let got = out.xdot[state];
        assert!((got - expect).abs() < 1e-4 * expect, "{state}: {got} vs {expect}");
    }
    // Without the damper, with the relaxed slips at zero the tyres carry no side force yet.
    let mut undamped = model.clone();
    undamped.vehicle.carcass_damping_time = 0.0;
    let ay = undamped.eval(&x, &u, &p).ay;
    assert!(ay.abs() < 0.05, "ay {ay}");
    // At the kinematic slips the model is the one without relaxation.
    x[sx::SLIP_FRONT] = vy / d;
    x[sx::SLIP_REAR] = vy / d;
    let relaxed = model.eval(&x, &u, &p);
    model.vehicle.lateral_relaxation = false;
    let plain = model.eval(&x, &u, &p);
    for i in 0..NV {
        let scale = plain.xdot[i].abs().max(1e-3);
        assert!((relaxed.xdot[i] - plain.xdot[i]).abs() < 1e-9 * scale, "xdot[{i}]");
    }
    assert!(relaxed.xdot[sx::SLIP_FRONT].abs() < 1e-9);
    // Off, the relaxed slips are constant and change nothing.
    assert_eq!(plain.xdot[sx::SLIP_FRONT], 0.0);
    assert_eq!(plain.xdot[sx::SLIP_REAR], 0.0);
    x[sx::SLIP_FRONT] = 0.07;
    assert_eq!(model.eval(&x, &u, &p).xdot, plain.xdot);
}

/// A steer step with relaxation: the yaw response builds up over the relaxation time instead
/// of jumping (without the carcass damper, which passes a share of the step at once: the
/// relaxed-slip test above), and settles at the same steady state as without relaxation.
#[test]
fn relaxation_delays_the_steer_response_and_keeps_the_steady_state() {
    let p = Inertial::<f64>::unladen().to_array();
    let (x0, mut u) = rolling(20.0, 0.0);
    u[ux::STEER] = 0.01;
    let run = |relax: bool| {
        let mut model = FourDof::<f64>::thesis_van();
        model.vehicle.lateral_relaxation = relax;
        model.vehicle.carcass_damping_time = 0.0;
        let first = model.eval(&x0, &u, &p).xdot[sx::YAW_RATE];
        let mut x = x0;
        // 30 ms: about one and a half relaxation time constants (sigma / vx, 19 ms).
        for _ in 0..30 {
            x = model.step(&x, &u, &p, 0.001, Integrator::Rk4);
        }
        let early = x;
        for _ in 0..4970 {
            x = model.step(&x, &u, &p, 0.001, Integrator::Rk4);
        }
        (first, early, x)
    };
    let (first_plain, early_plain, end_plain) = run(false);
    let (first_relax, early_relax, end_relax) = run(true);
    assert!(first_plain > 0.05, "the kinematic model responds at once: {first_plain}");
    // What is left is the tyres' zero-slip shifts (PVY1, QDZ6, ...), not the steer.
    assert!(first_relax.abs() < 0.05 * first_plain, "relaxed: {first_relax} {first_plain}");
    assert!(early_relax[sx::YAW_RATE] < early_plain[sx::YAW_RATE]);
    let r = end_plain[sx::YAW_RATE];
    assert!((end_relax[sx::YAW_RATE] - r).abs() < 1e-3 * r.abs(), "{end_relax:?} {end_plain:?}");
}

/// The coupled form's yaw and longitudinal equations with the rolled body (module docs,
/// "roll-yaw coupling"; the truth simulator's x-yaw block to first order in the unsprung mass
/// fraction): `iz r' = sum (x_i Fy_i - y_i Fx_i + Mz_i) - m hs sin(phi) ax` and
/// `vx' = ax + vy r - hs (sin(phi) r' + 2 cos(phi) r p)`, from the model's own forces, at
/// random rolled and braking or driving points; the thesis form keeps eq. 4.3 and 4.5
/// (`vx' = ax + vy r`, `iz r' = sum M`). Tolerance: rounding (1e-12 relative).
#[test]
fn coupled_form_yaw_and_longitudinal_equations_carry_the_rolled_body() {
    let mut rng = Rng(11);
    for form in [ModelForm::Coupled, ModelForm::Thesis] {
        let mut model = FourDof::<f64>::thesis_van();
        model.vehicle.form = form;
        let v = &model.vehicle;
        for _ in 0..20 {
            let (mut x, mut u, p) = random_point(&mut rng);
            x[sx::ROLL] = rng.range(-0.3, 0.3);
            x[sx::ROLL_RATE] = rng.range(-1.0, 1.0);
            // Wheel slip of up to 10 % driving or braking: a longitudinal force.
            let slip = rng.range(-0.1, 0.1);
            for w in u.iter_mut().skip(1) {
                *w *= 1.0 + slip;
            }
            let out = model.eval(&x, &u, &p);
            let (b, hs, iz, m) = (p[px::B], p[px::HS], p[px::IZ], p[px::MASS]);
            let xs = [b, b, b - v.wheelbase, b - v.wheelbase];
            let ys = [
                v.track_front / 2.0,
                -v.track_front / 2.0,
                v.track_rear / 2.0,
                -v.track_rear / 2.0,
            ];
            let moment: f64 =
                (0..4).map(|i| xs[i] * out.fy_body[i] - ys[i] * out.fx_body[i] + out.mz[i]).sum();
            let (phi, pr, r, vy) = (x[sx::ROLL], x[sx::ROLL_RATE], x[sx::YAW_RATE], x[sx::VY]);
            let (r_dot, vx_dot) = match form {
                ModelForm::Coupled => {
                    let r_dot = (moment - m * hs * phi.sin() * out.ax) / iz;
                    (r_dot, out.ax + vy * r - hs * (phi.sin() * r_dot + 2.0 * phi.cos() * r * pr))
                }
                ModelForm::Thesis => (moment / iz, out.ax + vy * r),
            };
            let tol = |a: f64| 1e-12 * a.abs().max(1.0);
            assert!(out.ax.abs() > 0.1, "a longitudinal force: ax {}", out.ax);
            assert!((out.xdot[sx::YAW_RATE] - r_dot).abs() < tol(r_dot), "{form:?} r'");
            assert!((out.xdot[sx::VX] - vx_dot).abs() < tol(vx_dot), "{form:?} vx'");
        }
    }
}

/// Longitudinal tyre relaxation (`FourDof::relax_longitudinal`, module docs of `four_dof`):
/// each wheel's relaxed slip moves towards its kinematic slip as `exp(-dt D / sigma_k)`, with
/// `sigma_k = |K_xk(Fz)| / C_x` (Pacejka 2012 sec. 7.2) at the axle's static load. Here `K_xk`
/// is taken independently, by a central difference of the tyre's pure-slip `Fx` beside its
/// shift (`kappa = -SHx`, where 4.E15 defines it: `SHx = (PHX1 + PHX2 dfz) LHX`, 4.E17),
/// `C_x` from the thesis `.tir` (LONGITUDINAL_STIFFNESS = 381913.4 N/m), `D` by hand.
/// `input_with_slips` gives the wheel speeds whose kinematic slips are the relaxed ones. Below
/// the fade-in speed, off, or without a previous step the slips are kinematic. The
/// relaxation acts on the slips at the nominal rolling radius, to which the tyre's rolling
/// radius of each load adds its share afterwards (module docs, "Rolling radius"; tested in
/// `each_wheel_slips_at_its_rolling_radius_of_its_load`): here the wheels roll at the wheel
/// radius, so the model's output slips are the relaxed ones.
#[test]
fn longitudinal_relaxation_moves_each_slip_at_the_rate_of_its_relaxation_length() {
    use dekf_core::vehicle::four_dof::LONGITUDINAL_RELAXATION_FADE;
    let mut model = FourDof::<f64>::thesis_van();
    model.vehicle.effective_rolling_radius = false;
    assert!(model.relaxes_longitudinally());
    let c_x = 381_913.4;
    assert_eq!(model.tire.coeffs.longitudinal_stiffness, c_x);
    let p = Inertial::<f64>::unladen().to_array();
    let rw = model.nominal_rolling_radius();
    let (vx, dt) = (15.0, 0.01);
    let (x, mut u) = rolling(vx, 0.0);
    // Braked front wheels, driven rear wheels (straight, so `Vcx = vx` on every wheel).
    let slips = [-0.01, -0.012, 0.02, 0.025];
    for (i, slip) in slips.into_iter().enumerate() {
        u[ux::OMEGA[i]] = vx * (1.0 + slip) / rw;
    }
    let d = (vx.powi(4) + 1.0).powf(0.25);
    let kx = |fz: f64| {
        let c = &model.tire.coeffs;
        let fz0 = c.fnomin * c.lfzo;
        let shx = (c.phx1 + c.phx2 * (fz - fz0) / fz0) * c.lhx;
        let at = |k: f64| {
            let inp = TireInput { kappa: k - shx, tan_alpha: 0.0, gamma: 0.0, fz, vcx: vx };
            model.tire.eval(&inp, SlipMode::Pure).fx
        };
        (at(1e-6) - at(-1e-6)) / 2e-6
    };
    let l = model.vehicle.wheelbase;
    let w = p[px::MASS] * model.vehicle.gravity;
    let prev = [0.0, 0.001, -0.004, 0.03];
    let relaxed = model.relax_longitudinal(&x, &u, &p, Some(&prev), dt);
    for i in 0..4 {
        let fz = if i < 2 { w * (l - p[px::B]) / l / 2.0 } else { w * p[px::B] / l / 2.0 };
        let sigma = kx(fz).abs() / c_x;
        // About 0.31 m (rear) and 0.34 m (front) for the unladen van.
        assert!((0.25..0.4).contains(&sigma), "sigma {sigma}");
        // `D kappa = omega r - vx`: the kinematic slip is `slip vx / D`.
        let kin = slips[i] * vx / d;
        let want = kin + (prev[i] - kin) * (-dt * d / sigma).exp();
        // 1e-9: the difference quotient's truncation and rounding.
        let err = (relaxed[i] - want).abs();
        assert!(err < 1e-9 * kin.abs(), "wheel {i}: {} vs {want}", relaxed[i]);
    }
    let seen = model.input_with_slips(&x, &u, &p, &relaxed);
    assert_eq!(seen[ux::STEER], u[ux::STEER]);
    assert_eq!(model.relaxed_input(&x, &u, &p, Some(&prev), dt), seen, "the fused form");
    let at_seen = model.eval(&x, &seen, &p).kappa;
    for i in 0..4 {
        assert!((at_seen[i] - relaxed[i]).abs() < 1e-14, "wheel {i}: model slip {}", at_seen[i]);
    }
    // Settled at the kinematic slips it stays there.
    let kin = model.eval(&x, &u, &p).kappa;
    let again = model.relax_longitudinal(&x, &u, &p, Some(&kin), dt);
    for i in 0..4 {
        assert!((again[i] - kin[i]).abs() < 1e-15);
    }
    assert_eq!(model.input_with_slips(&x, &u, &p, &kin), u);
    // No previous step, off, no C_x, the thesis form, or slow: the kinematic slips.
    assert_eq!(model.relax_longitudinal(&x, &u, &p, None, dt), kin);
    let mut off = model.clone();
    off.vehicle.longitudinal_relaxation = false;
    assert_eq!(off.relax_longitudinal(&x, &u, &p, Some(&prev), dt), kin);
    let mut no_cx = model.clone();
    no_cx.tire.coeffs.longitudinal_stiffness = 0.0;
    assert!(!no_cx.relaxes_longitudinally());
    assert_eq!(no_cx.relax_longitudinal(&x, &u, &p, Some(&prev), dt), kin);
    let mut thesis = model.clone();
    thesis.vehicle.form = ModelForm::Thesis;
    assert!(!thesis.relaxes_longitudinally());
    let slow = LONGITUDINAL_RELAXATION_FADE[0] - 0.1;
    let (xs, mut us) = rolling(slow, 0.0);
    for i in 0..4 {
        us[ux::OMEGA[i]] = slow * (1.0 + slips[i]) / rw;
    }
    let kin_slow = model.eval(&xs, &us, &p).kappa;
    assert_eq!(model.relax_longitudinal(&xs, &us, &p, Some(&prev), dt), kin_slow);
    // Halfway through the fade-in the lag is (3 - 2 / 2) / 4 = 1 / 2 of the full one.
    let mid = 0.5 * (LONGITUDINAL_RELAXATION_FADE[0] + LONGITUDINAL_RELAXATION_FADE[1]);
    let (xm, mut um) = rolling(mid, 0.0);
    for i in 0..4 {
        um[ux::OMEGA[i]] = mid * (1.0 + slips[i]) / rw;
    }
    let kin_mid = model.eval(&xm, &um, &p).kappa;
    let full = {
        let dm = (mid.powi(4) + 1.0).powf(0.25);
        let fz = w * p[px::B] / l / 2.0;
        (-dt * dm / (kx(fz).abs() / c_x)).exp()
    };
    let half = model.relax_longitudinal(&xm, &um, &p, Some(&prev), dt);
    let got = (half[3] - kin_mid[3]) / (prev[3] - kin_mid[3]);
    assert!((got - 0.5 * full).abs() < 1e-6, "fade at {mid} m/s: {got} vs {}", 0.5 * full);
}
