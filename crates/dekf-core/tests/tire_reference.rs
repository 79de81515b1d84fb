//! The Magic Formula tyre against an independent reference implementation, hand-derived
//! values, and invariants.
//!
//! 1. Reference values (`VAN_REF`, `SEDAN_REF` at the end of this file) come from
//!    `tools/mf_reference.py`, a pure-Python (standard library) implementation written from
//!    `shared/tires/MF_EQUATIONS.md` (Pacejka 2012, appendix 4.E, as MFeval implements it) and
//!    not from the Rust code, with its own `.tir` reader. The tables are its output, unedited:
//!    `python3 tools/mf_reference.py --rust` (CPython 3.11, run from the repository root). Its
//!    docstring lists the guards and conventions it shares with `magic_formula.rs` (G1-G7).
//!    Grid, for both tyres: `Fz` in {2000, 4000, 6000} N, `kappa` in {-0.1, 0, 0.05, 0.2},
//!    `tan_alpha` in {-0.1, 0, 0.03, 0.15}, `gamma` in {0, 0.03} rad at `Vcx` = 20 m/s; plus two
//!    low-speed points (`Vcx` = 0.5 m/s, below `VXLOW` = 1), a standstill (`Vcx` = 0), `Fz` = 0,
//!    and one large-slip point (`kappa` 0.6, `tan_alpha` -0.8, `gamma` -0.05, 3 kN, 30 m/s).
//! 2. Hand-derived values: cornering and slip stiffness at the nominal load, peak friction.
//! 3. Properties: odd symmetry without shifts, signs, combined slip only reduces the forces,
//!    finite values and derivatives on a grid covering the whole input range.

use std::path::Path;

use dekf_core::dual::Dual;
use dekf_core::tire::{
    read_tir, thesis_van, MagicFormula, MfVersion, SlipMode, TireForces, TireInput,
};
use dekf_core::{Float, Real};
use proptest::prelude::*;

/// `([kappa, tan_alpha, gamma, fz, vcx], [Fx0, Fy0, Mz0, Fx, Fy, Mz])`: inputs, then pure and
/// combined slip outputs [N, N, N m].
type Row = ([f64; 5], [f64; 6]);

const MODES: [SlipMode; 2] = [SlipMode::Pure, SlipMode::Combined];

/// The thesis van's tyre (MF 6.2, built in; `thesis.rs` is a copy of the `.tir` file the
/// Python reads).
fn van() -> MagicFormula<f64> {
    thesis_van()
}

/// The sedan's tyre (PAC2002 / MF 5.2), through the crate's `.tir` reader.
fn sedan() -> MagicFormula<f64> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/tires/sedan_245_40R18_PAC2002.tir");
    match read_tir(&path) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    }
}

/// Both tyres with their reference rows.
fn tyres() -> [(&'static str, MagicFormula<f64>, &'static [Row]); 2] {
    [("van", van(), VAN_REF), ("sedan", sedan(), SEDAN_REF)]
}

/// The same tyre in another precision (`f64 -> f32` rounds every coefficient).
fn cast<T: Float>(m: &MagicFormula<f64>) -> MagicFormula<T> {
    MagicFormula { coeffs: m.coeffs.cast(), version: m.version, side: m.side }
}

fn input<S: Real>(x: [f64; 5]) -> TireInput<S> {
    TireInput {
        kappa: S::lit(x[0]),
        tan_alpha: S::lit(x[1]),
        gamma: S::lit(x[2]),
        fz: S::lit(x[3]),
        vcx: S::lit(x[4]),
    }
}

fn parts<S: Copy>(f: &TireForces<S>) -> [(S, &'static str); 3] {
    [(f.fx, "fx"), (f.fy, "fy"), (f.mz, "mz")]
}

/// Compares every reference value in `T`; returns the failures.
fn check_table<T: Float>(rel: f64, abs: f64) -> Vec<String> {
    let mut failures = Vec::new();
    for (name, m, rows) in tyres() {
        let m = cast::<T>(&m);
        for (x, want) in rows {
            for (k, mode) in MODES.into_iter().enumerate() {
                let f = m.eval(&input::<T>(*x), mode);
                for (j, (got, label)) in parts(&f).into_iter().enumerate() {
                    let (got, want) = (got.as_f64(), want[3 * k + j]);
                    let tol = (rel * want.abs()).max(abs);
                    let err = (got - want).abs();
                    if err.is_nan() || err > tol {
                        failures.push(format!(
                            "{name} {mode:?} {label} at {x:?}: {got:.17e} vs {want:.17e} (error {err:.2e})"
                        ));
                    }
                }
            }
        }
    }
    failures
}

/// The reference table in `f64`.
///
/// Tolerance: relative `1e-9` or absolute `1e-6` N (N m), whichever is larger. Both sides
/// evaluate the same closed-form expressions in IEEE double precision, with different `libm`s
/// (CPython: the C library's; dekf: the `libm` crate) and in a different order of operations:
/// each elementary function is within about one ulp, and the condition numbers of the
/// expressions (the cancellation in `B x - E (B x - atan(B x))`, the ratio of two cosines in
/// `Gxa`, `Gyk`, `tan` of the equivalent slip) amplify that only mildly: the observed agreement
/// is 2e-14 relative and 1e-12 N absolute. `1e-9` leaves a wide margin and still catches any
/// difference in the equations (a changed coefficient or term moves the result by 1e-6
/// relative or more). The absolute floor is for values near zero (`Fy` at `alpha = 0` is the
/// shift force, `Mz` changes sign), where a relative bound means nothing.
#[test]
fn f64_matches_the_python_reference() {
    assert_eq!(VAN_REF.len(), 101);
    assert_eq!(SEDAN_REF.len(), 101);
    let failures = check_table::<f64>(1e-9, 1e-6);
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

/// The reference table in `f32`, coefficients cast with `MfCoefficients::cast`.
///
/// Tolerance: relative `2e-6` or absolute `5e-3` N (N m), whichever is larger. `f32` carries
/// 24 bits (6e-8 relative, 5e-4 N at the 4 kN force scale); coefficients and inputs are
/// rounded to that, and every operation adds its own rounding. Observed: 4.7e-7 relative on
/// values above 100 N, 1.1e-3 N absolute (about two ulps of the force scale) elsewhere; the
/// bounds leave a factor of about 5.
#[test]
fn f32_matches_the_python_reference() {
    let failures = check_table::<f32>(2e-6, 5e-3);
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

// ------------------------------------------------------------------------- hand-derived checks

/// The shifts (and the residual torque), zeroed for the hand-derived checks and properties.
const SHIFTS: &[&str] = &[
    "PHX1", "PHX2", "PVX1", "PVX2", "PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4", "RHX1",
    "RHY1", "RHY2", "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6", "QHZ1", "QHZ2", "QHZ3", "QHZ4",
    "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11",
];

/// Terms that are not shifts but still make the curves asymmetric, zeroed (with the shifts)
/// for the symmetry properties: the sign terms of the curvature factors, `Ex` (`PEX4
/// sgn(kx)`), `Ey` (`PEY3 sgn(ay)`) and `Et` (`QEZ4 atan(Bt Ct at)`, odd in `at`, so the trail
/// is not even); the `alpha` shift `RBY3` inside `Byk`; and `SSZ1`, the constant lateral arm of
/// `Fx` (`s Fx` with `s = R0 SSZ1` is even in `alpha`).
const ASYMMETRIC: &[&str] = &["PEX4", "PEY3", "QEZ4", "RBY3", "SSZ1"];

fn zeroed(mut m: MagicFormula<f64>, keys: &[&str]) -> MagicFormula<f64> {
    for key in keys {
        let Some(c) = m.coeffs.get_mut(key) else { panic!("{key} is not a coefficient") };
        *c = 0.0;
    }
    m
}

fn without_shifts(m: MagicFormula<f64>) -> MagicFormula<f64> {
    zeroed(m, SHIFTS)
}

fn symmetric(m: MagicFormula<f64>) -> MagicFormula<f64> {
    zeroed(zeroed(m, SHIFTS), ASYMMETRIC)
}

fn coeff(m: &MagicFormula<f64>, key: &str) -> f64 {
    let Some(c) = m.coeffs.get(key) else { panic!("{key} is not a coefficient") };
    c
}

/// `Fz0' = FNOMIN LFZO`, where `dfz = 0`.
fn fz0p(m: &MagicFormula<f64>) -> f64 {
    coeff(m, "FNOMIN") * coeff(m, "LFZO")
}

type D1 = Dual<f64, 1>;

/// `(dFy/dtan_alpha, dFx/dkappa)` by dual numbers at `alpha = kappa = 0`, `gamma = 0`,
/// `Fz = Fz0'`, `Vcx = 20` m/s.
fn slopes_at_zero(m: &MagicFormula<f64>, mode: SlipMode) -> (f64, f64) {
    let at = |kappa: D1, tan_alpha: D1| {
        let c = D1::constant;
        m.eval(&TireInput { kappa, tan_alpha, gamma: c(0.0), fz: c(fz0p(m)), vcx: c(20.0) }, mode)
    };
    let dfy = at(D1::constant(0.0), D1::variable(0.0, 0)).fy.eps[0];
    let dfx = at(D1::variable(0.0, 0), D1::constant(0.0)).fx.eps[0];
    (dfy, dfx)
}

/// Central difference of `f` at 0 with step `h`.
fn central(f: impl Fn(f64) -> f64, h: f64) -> f64 {
    (f(h) - f(-h)) / (2.0 * h)
}

fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// Cornering stiffness `dFy/dalpha` at `alpha = 0` equals `Kya` (4.E25).
///
/// Derivation. With the shifts zeroed, `SHy = SVy = 0` and `ay = alpha* = tan(alpha)`, so
/// `Fy0 = Dy sin(Cy atan(z))` with `z(a) = By a - Ey (By a - atan(By a))`. At `a = 0`:
/// `z = 0`, `dz/da = By - Ey (By - By) = By`, `d/dz [Dy sin(Cy atan z)] = Dy Cy`, so
/// `dFy0/da = By Cy Dy = Kya Cy Dy / (Cy Dy + eps)` (4.E26; the guard changes it by
/// `eps / (Cy Dy)` ~ 2e-10 relative). `d tan(alpha)/d alpha = 1` at 0, so the derivative with
/// respect to the input `tan_alpha` is `dFy/dalpha`. At `Fz = Fz0'` (`dfz = 0`), `gamma = 0`,
/// `dpi = 0` (the van's `INFLPRES = NOMPRES`; the sedan has no pressure terms) and `LKY = 1`:
/// - MF 6.x (4.E25): `Kya = PKY1 Fz0' sin(PKY4 atan(1 / PKY2))`;
/// - MF 5.2: `Kya = PKY1 Fz0' sin(2 atan(1 / PKY2))`.
///
/// For the van, `LFZO = 1`, so `Fz0' = FNOMIN` = 4000 N. In combined slip at `kappa = 0`,
/// `SHyk = 0` makes `Gyk = cos(Cyk atan 0) / cos(Cyk atan 0) = 1` for every `alpha`, and
/// `SVyk = 0` (`RVY*` zeroed), so the stiffness is the same.
#[test]
fn cornering_stiffness_at_nominal_load() {
    for m in [without_shifts(van()), without_shifts(sedan())] {
        // MF 5.2 hard-wires PKY4 = 2.
        let pky4 = if m.version == MfVersion::Mf6x { coeff(&m, "PKY4") } else { 2.0 };
        let kya = coeff(&m, "PKY1") * fz0p(&m) * (pky4 * (1.0 / coeff(&m, "PKY2")).atan()).sin();
        for mode in MODES {
            let (dfy, _) = slopes_at_zero(&m, mode);
            assert!(rel_err(dfy, kya) < 1e-9, "{mode:?}: {dfy} vs Kya = {kya}");
            let fd = central(
                |a| {
                    let x = [0.0, a, 0.0, fz0p(&m), 20.0];
                    m.eval(&input::<f64>(x), mode).fy
                },
                1e-6,
            );
            assert!(rel_err(fd, kya) < 1e-8, "{mode:?}: central difference {fd} vs Kya = {kya}");
        }
    }
    // The van's value by hand: -15.314 * 4000 * sin(1.9896 atan(1 / 1.7044)) = -53 306.90 N/rad.
    let (dfy, _) = slopes_at_zero(&without_shifts(van()), SlipMode::Pure);
    assert!((dfy + 53_306.90).abs() < 0.01, "{dfy}");
}

/// Longitudinal slip stiffness `dFx/dkappa` at `kappa = 0` equals `Kxk` (4.E15).
///
/// Derivation. As above with `SHx = SVx = 0`: `dFx0/dkappa = Bx Cx Dx = Kxk Cx Dx / (Cx Dx +
/// eps)`. `Ex` switches with `sgn(kx)` (`PEX4`), but it multiplies `Bx k - atan(Bx k) = O(k^3)`
/// and does not reach the first derivative. At `dfz = 0`, `dpi = 0`, `LKX = 1`:
/// `Kxk = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) (1 + PPX1 dpi + PPX2 dpi^2) LKX = Fz0' PKX1`
/// (the van: 4000 * 21.69 = 86 760 N). In combined slip at `alpha = 0`, `SHxa = RHX1 = 0`
/// gives `alpha_s = 0` and `Gxa = 1` for every `kappa`.
#[test]
fn slip_stiffness_at_nominal_load() {
    for m in [without_shifts(van()), without_shifts(sedan())] {
        let kxk = fz0p(&m) * coeff(&m, "PKX1");
        for mode in MODES {
            let (_, dfx) = slopes_at_zero(&m, mode);
            assert!(rel_err(dfx, kxk) < 1e-9, "{mode:?}: {dfx} vs Kxk = {kxk}");
            let fd = central(
                |k| {
                    let x = [k, 0.0, 0.0, fz0p(&m), 20.0];
                    m.eval(&input::<f64>(x), mode).fx
                },
                1e-6,
            );
            assert!(rel_err(fd, kxk) < 1e-8, "{mode:?}: central difference {fd} vs Kxk = {kxk}");
        }
    }
    let (_, dfx) = slopes_at_zero(&without_shifts(van()), SlipMode::Pure);
    assert!((dfx - 86_760.0).abs() < 1e-4, "{dfx}");
}

/// The largest `f(x)` over `x = lo + i (hi - lo) / n`, `i = 0..=n`.
/// `MagicFormula::slip_stiffness` (the estimator's longitudinal relaxation length uses it) is
/// `Kxk` of 4.E15 at every load: against the formula by hand from the `.tir` keys,
/// `Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX` (both tyres have no inflation-pressure terms at
/// their nominal pressure, `dpi = 0`), and, with the shifts zeroed, against the pure-slip
/// curve's slope at `kappa = 0` by dual numbers (as [`slip_stiffness_at_nominal_load`]). The
/// van at nominal load: `4000 * 21.69` = 86 760 N.
#[test]
fn slip_stiffness_follows_4e15_at_every_load() {
    for m in [van(), sedan()] {
        let fz0 = fz0p(&m);
        let bare = without_shifts(m.clone());
        for fz in [500.0, 2000.0, 4000.0, 6500.0, 9000.0] {
            let dfz = (fz - fz0) / fz0;
            let by_hand = fz
                * (coeff(&m, "PKX1") + coeff(&m, "PKX2") * dfz)
                * (coeff(&m, "PKX3") * dfz).exp()
                * coeff(&m, "LKX");
            let got = m.slip_stiffness(fz);
            assert!(rel_err(got, by_hand) < 1e-12, "Fz {fz}: {got} vs 4.E15 {by_hand}");
            let slope = m_slope(&bare, fz);
            // 1e-8: the guard `eps / (Cx Dx)` of 4.E16, largest at the smallest load.
            assert!(rel_err(slope, got) < 1e-8, "Fz {fz}: slope {slope} vs {got}");
        }
    }
    assert!((van().slip_stiffness(4000.0) - 86_760.0).abs() < 1e-6);
}

/// The effective rolling radius against Pacejka 2012 (A3.1) and (A3.6) typed out here from
/// the `.tir` coefficients, `R_omega = R0 (Q_RE0 + Q_V1 (R0 omega / LONGVL)^2)`, `Re =
/// R_omega - (FNOMIN / Cz) (FREFF x + DREFF atan(BREFF x))`, `x = Fz / FNOMIN`, `Cz` the
/// `VERTICAL_STIFFNESS` (both tyres at their nominal pressure): 1e-14 relative. Fixed
/// values for the thesis tyre from an independent evaluation of the same two equations in
/// Python (`math.atan`, the `.tir`'s numbers): 5396.4 N at rest (the unladen van's static
/// load) 0.3398786178103533 m, 2.9 % below `UNLOADED_RADIUS`; 9000 N 0.338440686034877;
/// 5396.4 N at 60 rad/s 0.34030609796381883 (the speed term: +0.12 %); no load: the free
/// radius 0.34909. The PAC2002 sedan has no `Q_RE0`/`Q_V1` (defaults 1 and 0): 4850 N
/// 0.3360191826472414. The two partial derivatives (the filter's Jacobians use them)
/// against central differences, 1e-7 relative; a lifted wheel's load derivative is zero.
#[test]
fn effective_rolling_radius_follows_a3_1_and_a3_6() {
    for m in [van(), sedan()] {
        assert!(m.has_effective_rolling_radius());
        let r0 = coeff(&m, "UNLOADED_RADIUS");
        let cz = coeff(&m, "VERTICAL_STIFFNESS");
        let fz0 = coeff(&m, "FNOMIN");
        for fz in [0.0, 500.0, 2000.0, 4000.0, 6500.0, 9000.0] {
            for omega in [0.0, 20.0, -35.0, 80.0] {
                let x = fz / fz0;
                let free = r0
                    * (coeff(&m, "Q_RE0")
                        + coeff(&m, "Q_V1") * (r0 * omega / coeff(&m, "LONGVL")).powi(2));
                let by_hand = free
                    - fz0 / cz
                        * (coeff(&m, "FREFF") * x
                            + coeff(&m, "DREFF") * (coeff(&m, "BREFF") * x).atan());
                let got: f64 = m.effective_rolling_radius(fz, omega);
                assert!(
                    rel_err(got, by_hand) < 1e-14,
                    "Fz {fz}, omega {omega}: {got} vs {by_hand}"
                );
                let dual: D2 =
                    m.effective_rolling_radius(D2::variable(fz, 0), D2::variable(omega, 1));
                assert_eq!(dual.re, got);
                let h_f = 1e-2;
                let h_w = 1e-4;
                let re = |fz: f64, omega: f64| -> f64 { m.effective_rolling_radius(fz, omega) };
                let fd_w = (re(fz, omega + h_w) - re(fz, omega - h_w)) / (2.0 * h_w);
                assert!(
                    (dual.eps[1] - fd_w).abs() <= 1e-7 * fd_w.abs().max(1e-9),
                    "d/d omega {} vs {fd_w}",
                    dual.eps[1]
                );
                if fz > 0.0 {
                    let fd_f = (re(fz + h_f, omega) - re(fz - h_f, omega)) / (2.0 * h_f);
                    assert!(rel_err(dual.eps[0], fd_f) < 1e-7, "d/d Fz {} vs {fd_f}", dual.eps[0]);
                    assert!(dual.eps[0] < 0.0, "a heavier load rolls on a smaller radius");
                }
            }
        }
        // A negative load is no load: the free radius, no load derivative.
        let lifted: D2 = m.effective_rolling_radius(D2::variable(-100.0, 0), D2::constant(0.0));
        assert_eq!(lifted.re, m.effective_rolling_radius(0.0, 0.0));
        assert_eq!(lifted.eps[0], 0.0);
    }
    let van = van();
    for (fz, omega, want) in [
        (5396.4, 0.0, 0.3398786178103533),
        (9000.0, 0.0, 0.338440686034877),
        (5396.4, 60.0, 0.34030609796381883),
        (0.0, 0.0, 0.34909),
    ] {
        let got: f64 = van.effective_rolling_radius(fz, omega);
        assert!(rel_err(got, want) < 1e-14, "van Fz {fz}, omega {omega}: {got} vs {want}");
    }
    let got: f64 = sedan().effective_rolling_radius(4850.0, 50.0);
    assert!(rel_err(got, 0.3360191826472414) < 1e-14, "sedan: {got}");
    // Without a vertical stiffness the tyre defines none.
    let mut bare = van;
    bare.coeffs.vertical_stiffness = 0.0;
    assert!(!bare.has_effective_rolling_radius());
}

type D2 = Dual<f64, 2>;

/// `dFx/dkappa` at `kappa = 0` in pure slip, `alpha = 0`, load `fz`, by dual numbers.
fn m_slope(m: &MagicFormula<f64>, fz: f64) -> f64 {
    let c = D1::constant;
    let inp = TireInput {
        kappa: D1::variable(0.0, 0),
        tan_alpha: c(0.0),
        gamma: c(0.0),
        fz: c(fz),
        vcx: c(20.0),
    };
    m.eval(&inp, SlipMode::Pure).fx.eps[0]
}

fn grid_max(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: u32) -> f64 {
    (0..=n).map(|i| f(lo + (hi - lo) * f64::from(i) / f64::from(n))).fold(f64::MIN, f64::max)
}

/// Peak friction: `max |Fy| / Fz = PDY1` and `max |Fx| / Fz = PDX1` at `Fz = Fz0'`.
///
/// Derivation. With `SVy = 0`, `Fy0 = Dy sin(Cy atan z)`, `|sin| <= 1`, with equality where
/// `Cy atan z = pi/2`, which is reached on either side because `Cy > 1` (`PCY1` = 1.3332 van,
/// 1.3507 sedan) and `z(a)` grows without bound (`Ey < 1`: `z ~ (1 - Ey) By a`). So
/// `max |Fy0| = Dy = muy Fz` on each side, with `muy = PDY1` at `dfz = 0`, `gamma = 0`, `dpi =
/// 0`, `LMUY = 1` (4.E23). The same for `Fx0` with `Cx = PCX1 > 1` (1.579, 1.6411), `mux =
/// PDX1` (4.E13). The peaks lie within `|tan alpha| < 0.3`, `|kappa| < 0.3`; a grid step of
/// 1e-4 finds them within ~1e-8 relative (`Fy0 ~ Dy (1 - (phi' d)^2 / 2)` with a phase slope
/// `phi'` of a few rad per unit slip and `d <= 5e-5`); the tolerance is 1e-4.
#[test]
fn peak_friction_at_nominal_load() {
    for m in [without_shifts(van()), without_shifts(sedan())] {
        let fz = fz0p(&m);
        let f = |kappa: f64, tan_alpha: f64| {
            m.eval(&input::<f64>([kappa, tan_alpha, 0.0, fz, 20.0]), SlipMode::Pure)
        };
        let (pdy1, pdx1) = (coeff(&m, "PDY1"), coeff(&m, "PDX1"));
        // alpha > 0 gives Fy < 0, alpha < 0 gives Fy > 0.
        let fy_right = grid_max(|a| -f(0.0, a).fy, 0.0, 0.6, 6000) / fz;
        let fy_left = grid_max(|a| f(0.0, a).fy, -0.6, 0.0, 6000) / fz;
        let fx_drive = grid_max(|k| f(k, 0.0).fx, 0.0, 1.0, 10_000) / fz;
        let fx_brake = grid_max(|k| -f(k, 0.0).fx, -1.0, 0.0, 10_000) / fz;
        for (got, want, what) in [
            (fy_right, pdy1, "-Fy/Fz, alpha > 0"),
            (fy_left, pdy1, "Fy/Fz, alpha < 0"),
            (fx_drive, pdx1, "Fx/Fz, driving"),
            (fx_brake, pdx1, "-Fx/Fz, braking"),
        ] {
            assert!(rel_err(got, want) < 1e-4, "{what}: {got} vs {want}");
        }
    }
}

/// `dMz/dgamma` at `gamma = 0` (where `|gamma*|` has a kink; a dual number takes the
/// right-hand derivative) matches a right-hand difference. MF 6.x lets the trail act on
/// `Fy0(gamma = 0)`, which does not depend on `gamma`; reusing `Fy0` at the actual camber
/// because its value happens to be 0 would add `-t dFy0/dgamma` to the derivative (57 N m/rad
/// of -295 at `tan_alpha = 0.05`, pure slip).
#[test]
fn camber_derivative_of_mz_at_zero_camber() {
    for m in [van(), sedan()] {
        for mode in MODES {
            for (kappa, tan_alpha) in [(0.0, 0.05), (0.05, -0.1), (-0.1, 0.2)] {
                let x = [kappa, tan_alpha, 0.0, 4000.0, 20.0];
                let ad = m.eval(&seeded(x), mode).mz.eps[2];
                let mz = |g: f64| m.eval(&input::<f64>([x[0], x[1], g, x[3], x[4]]), mode).mz;
                // Richardson extrapolation of two forward differences: O(h^2).
                let h = 1e-5;
                let d1 = (mz(h) - mz(0.0)) / h;
                let d2 = (mz(h / 2.0) - mz(0.0)) / (h / 2.0);
                let fd = 2.0 * d2 - d1;
                assert!(
                    (ad - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "{mode:?} at {x:?}: dual {ad} vs difference {fd}"
                );
            }
        }
    }
}

// ------------------------------------------------------------------------------ properties

fn tyre(i: usize) -> MagicFormula<f64> {
    if i == 0 {
        van()
    } else {
        sedan()
    }
}

fn point(kappa: f64, tan_alpha: f64, gamma: f64, fz: f64, vcx: f64) -> TireInput<f64> {
    TireInput { kappa, tan_alpha, gamma, fz, vcx }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Without shifts and asymmetric terms, at zero camber: `Fy` and `Mz` are odd in `alpha`,
    /// `Fx` is odd in `kappa` (pure and combined; to rounding).
    #[test]
    fn odd_without_shifts(
        i in 0usize..2,
        kappa in -1.0..1.0_f64,
        ta in -1.5..1.5_f64,
        fz_rel in 0.01..3.0_f64,
        vcx in 0.0..55.0_f64,
    ) {
        let m = symmetric(tyre(i));
        let fz = fz_rel * m.coeffs.fnomin;
        let tol = 1e-12 * fz;
        for mode in MODES {
            let f = m.eval(&point(kappa, ta, 0.0, fz, vcx), mode);
            let fa = m.eval(&point(kappa, -ta, 0.0, fz, vcx), mode);
            let fk = m.eval(&point(-kappa, ta, 0.0, fz, vcx), mode);
            prop_assert!((f.fy + fa.fy).abs() <= tol, "{:?} Fy: {} vs {}", mode, f.fy, fa.fy);
            prop_assert!((f.mz + fa.mz).abs() <= tol, "{:?} Mz: {} vs {}", mode, f.mz, fa.mz);
            prop_assert!((f.fx + fk.fx).abs() <= tol, "{:?} Fx: {} vs {}", mode, f.fx, fk.fx);
        }
    }

    /// Without shifts: `kappa > 0` drives (`Fx > 0`), braking brakes; `tan_alpha < 0` (the
    /// front tyre in a left turn) gives `Fy > 0` (to the left), `tan_alpha > 0` gives `Fy < 0`.
    /// Combined slip at `|tan_alpha| <= 1`: see `combined_slip_only_reduces`.
    #[test]
    fn forces_oppose_the_slip(
        i in 0usize..2,
        kappa in 1e-4..1.0_f64,
        ta in 1e-4..1.5_f64,
        other in -1.0..1.0_f64,
        fz_rel in 0.01..3.0_f64,
        vcx in 0.0..55.0_f64,
    ) {
        let m = without_shifts(tyre(i));
        let fz = fz_rel * m.coeffs.fnomin;
        for mode in MODES {
            let drive = m.eval(&point(kappa, other, 0.0, fz, vcx), mode).fx;
            let brake = m.eval(&point(-kappa, other, 0.0, fz, vcx), mode).fx;
            prop_assert!(drive > 0.0 && brake < 0.0, "{:?}: Fx {} / {}", mode, drive, brake);
            let left = m.eval(&point(other, -ta, 0.0, fz, vcx), mode).fy;
            let right = m.eval(&point(other, ta, 0.0, fz, vcx), mode).fy;
            prop_assert!(left > 0.0 && right < 0.0, "{:?}: Fy {} / {}", mode, left, right);
        }
    }

    /// Without shifts, combined slip only reduces: `Fx / Fx0 = Gxa` and `Fy / Fy0 = Gyk` lie in
    /// `(0, 1]` (`SVyk = 0`). Range: any `kappa`, camber, load up to `3 FNOMIN`, but
    /// `|tan_alpha| <= 1` (45 deg): beyond, the van's fit has `Gxa < 0` at high load and small
    /// `kappa` (e.g. -0.0036 at `Fz` = 10 kN, `tan_alpha` = 1.5), a property of its
    /// `RCX1 = 1.019 > 1`, not of the code.
    #[test]
    fn combined_slip_only_reduces(
        i in 0usize..2,
        kappa in -1.0..1.0_f64,
        ta in -1.0..1.0_f64,
        gamma in -0.1..0.1_f64,
        fz_rel in 0.01..3.0_f64,
        vcx in 0.0..55.0_f64,
    ) {
        let m = without_shifts(tyre(i));
        let x = point(kappa, ta, gamma, fz_rel * m.coeffs.fnomin, vcx);
        let pure = m.eval(&x, SlipMode::Pure);
        let comb = m.eval(&x, SlipMode::Combined);
        for (c, p, what) in [(comb.fx, pure.fx, "Gxa"), (comb.fy, pure.fy, "Gyk")] {
            if p != 0.0 {
                let g = c / p;
                prop_assert!(g > 0.0 && g <= 1.0 + 1e-14, "{} = {} ({} / {})", what, g, c, p);
            }
        }
    }

    /// Dual-number derivatives match central differences at interior points (away from the
    /// kinks: `|gamma*|` at 0, `sgn(alpha_t)`, the low-speed switch `|Vcx|` at 0).
    #[test]
    fn derivatives_match_central_differences(
        i in 0usize..2,
        mode_i in 0usize..2,
        kappa in -0.8..0.8_f64,
        ta_abs in 0.1..1.2_f64,
        ta_neg in proptest::bool::ANY,
        gamma_abs in 0.005..0.1_f64,
        gamma_neg in proptest::bool::ANY,
        fz_rel in 0.05..2.5_f64,
        vcx in 0.05..50.0_f64,
    ) {
        let m = tyre(i);
        let mode = MODES[mode_i];
        let ta = if ta_neg { -ta_abs } else { ta_abs };
        let gamma = if gamma_neg { -gamma_abs } else { gamma_abs };
        let x = [kappa, ta, gamma, fz_rel * m.coeffs.fnomin, vcx];
        let ad = m.eval(&seeded(x), mode);
        // Steps: 1e-6 of the variable's scale (1 for slips and camber, FNOMIN, 1 m/s).
        // Tolerance: 1e-5 relative for the truncation error (h^2 f''' / 6), plus
        // 1e-13 Fz / h for the rounding of the two evaluations (~1e-15 Fz each), which matters
        // where the derivative is near zero (the force peak).
        let steps = [1e-6, 1e-6, 1e-6, 1e-6 * m.coeffs.fnomin, 1e-6];
        for (d, h) in steps.into_iter().enumerate() {
            let at = |s: f64| {
                let mut y = x;
                y[d] += s;
                m.eval(&input::<f64>(y), mode)
            };
            let (up, down) = (at(h), at(-h));
            let fd = [(up.fx - down.fx), (up.fy - down.fy), (up.mz - down.mz)].map(|v| v / (2.0 * h));
            for (j, (a, label)) in parts(&ad).into_iter().enumerate() {
                let tol = 1e-5 * a.eps[d].abs().max(fd[j].abs()) + 1e-13 * x[3] / h;
                prop_assert!(
                    (a.eps[d] - fd[j]).abs() <= tol,
                    "{:?} d{}/dx{} at {:?}: dual {} vs difference {}", mode, label, d, x, a.eps[d], fd[j]
                );
            }
        }
    }
}

proptest! {
    /// The local differentiation of [`MagicFormula::eval`] (4 tyre directions, chained into
    /// the caller's) gives the derivatives of the direct evaluation to rounding, for inputs
    /// that each depend on several of the caller's 6 directions (as in the vehicle model),
    /// with a constant camber. Values are bit-identical.
    #[test]
    fn local_differentiation_equals_direct(
        i in 0usize..2,
        mode_i in 0usize..2,
        kappa in -1.0..1.0_f64,
        ta in -1.5..1.5_f64,
        gamma in -0.1..0.1_f64,
        fz_rel in 0.01..3.0_f64,
        vcx in -5.0..50.0_f64,
        mix in proptest::array::uniform6(-2.0..2.0_f64),
    ) {
        let m = tyre(i);
        let mode = MODES[mode_i];
        // Each input = value + a different combination of the 6 global directions.
        let var = |v: f64, salt: usize| {
            let mut d = Dual::<f64, 6>::constant(v);
            for (j, e) in d.eps.iter_mut().enumerate() {
                *e = mix[(j + salt) % 6] * (1.0 + salt as f64) * v.abs().max(1.0);
            }
            d
        };
        let x = TireInput {
            kappa: var(kappa, 0),
            tan_alpha: var(ta, 1),
            gamma: Dual::constant(gamma),
            fz: var(fz_rel * m.coeffs.fnomin, 2),
            vcx: var(vcx, 3),
        };
        let local = m.eval(&x, mode);
        let direct = m.eval_direct(&x, mode);
        // Without the aligning torque: the same forces, value and derivatives bit for bit.
        let forces = m.eval_forces(&x, mode);
        prop_assert_eq!(forces.fx, local.fx, "{:?} eval_forces fx", mode);
        prop_assert_eq!(forces.fy, local.fy, "{:?} eval_forces fy", mode);
        prop_assert_eq!(forces.mz, Dual::constant(0.0), "{:?} eval_forces mz", mode);
        let values = |d: &TireInput<Dual<f64, 6>>| TireInput {
            kappa: d.kappa.re,
            tan_alpha: d.tan_alpha.re,
            gamma: d.gamma.re,
            fz: d.fz.re,
            vcx: d.vcx.re,
        };
        let plain = m.eval_forces(&values(&x), mode);
        prop_assert_eq!((plain.fx, plain.fy, plain.mz), (local.fx.re, local.fy.re, 0.0));
        for ((a, label), (b, _)) in parts(&local).into_iter().zip(parts(&direct)) {
            prop_assert_eq!(a.re, b.re, "{:?} {} value", mode, label);
            let scale = b.eps.iter().fold(1.0_f64, |s, e| s.max(e.abs()));
            for j in 0..6 {
                prop_assert!(
                    (a.eps[j] - b.eps[j]).abs() <= 1e-12 * scale,
                    "{:?} d{}/d{}: local {} vs direct {}", mode, label, j, a.eps[j], b.eps[j]
                );
            }
        }
    }
}

/// Inputs seeded in the five directions `kappa, tan_alpha, gamma, fz, vcx`.
fn seeded(x: [f64; 5]) -> TireInput<Dual<f64, 5>> {
    let v = Dual::<f64, 5>::variable;
    TireInput {
        kappa: v(x[0], 0),
        tan_alpha: v(x[1], 1),
        gamma: v(x[2], 2),
        fz: v(x[3], 3),
        vcx: v(x[4], 4),
    }
}

const GRID_KAPPA: [f64; 9] = [-1.0, -0.5, -0.1, -1e-3, 0.0, 1e-3, 0.1, 0.5, 1.0];
const GRID_TAN_ALPHA: [f64; 9] = [-1.5, -0.5, -0.05, -1e-4, 0.0, 1e-4, 0.05, 0.5, 1.5];
/// Multiples of FNOMIN, from exactly 0 to 3.
const GRID_FZ: [f64; 8] = [0.0, 1e-9, 1e-3, 0.05, 0.5, 1.0, 2.0, 3.0];
const GRID_VCX: [f64; 5] = [0.0, 0.01, 0.5, 20.0, 55.0];
const GRID_GAMMA: [f64; 3] = [-0.1, 0.0, 0.1];

/// The grid's inputs `[kappa, tan_alpha, gamma, fz, vcx]` for a tyre of nominal load `fnomin`.
fn grid(fnomin: f64) -> Vec<[f64; 5]> {
    let mut points = Vec::new();
    for kappa in GRID_KAPPA {
        for ta in GRID_TAN_ALPHA {
            for fz in GRID_FZ {
                for vcx in GRID_VCX {
                    for gamma in GRID_GAMMA {
                        points.push([kappa, ta, gamma, fz * fnomin, vcx]);
                    }
                }
            }
        }
    }
    points
}

/// No NaN or infinity anywhere on the grid, in `f64` and `f32`, with the real coefficients.
#[test]
fn finite_on_the_whole_grid() {
    let mut bad = Vec::new();
    for (name, m, _) in tyres() {
        let m32 = cast::<f32>(&m);
        for (x, mode) in grid(m.coeffs.fnomin).into_iter().flat_map(|x| MODES.map(|md| (x, md))) {
            let f = m.eval(&input::<f64>(x), mode);
            let g = m32.eval(&input::<f32>(x), mode);
            if !parts(&f).iter().all(|(v, _)| v.is_finite())
                || !parts(&g).iter().all(|(v, _)| v.is_finite())
            {
                bad.push(format!("{name} {mode:?} at {x:?}: {f:?} / {g:?}"));
            }
        }
    }
    assert!(bad.is_empty(), "{} non-finite:\n{}", bad.len(), bad.join("\n"));
}

/// The same grid with `Dual<f64, 5>` inputs: finite values and derivatives everywhere, and the
/// values equal the `f64` evaluation.
#[test]
fn finite_derivatives_on_the_whole_grid() {
    let mut bad = Vec::new();
    for (name, m, _) in tyres() {
        for (x, mode) in grid(m.coeffs.fnomin).into_iter().flat_map(|x| MODES.map(|md| (x, md))) {
            let d = m.eval(&seeded(x), mode);
            let f = m.eval(&input::<f64>(x), mode);
            let same = d.fx.re == f.fx && d.fy.re == f.fy && d.mz.re == f.mz;
            if !parts(&d).iter().all(|(v, _)| v.is_finite_all()) || !same {
                bad.push(format!("{name} {mode:?} at {x:?}: {d:?}"));
            }
        }
    }
    assert!(bad.is_empty(), "{} bad:\n{}", bad.len(), bad.join("\n"));
}

/// Loads so small that the cornering stiffness is of the size of the `eps` guard stay finite.
///
/// For small loads `Kya ~ PKY1 PKY4 Fz / PKY2` (MF 6.x; `sin(PKY4 atan(x / PKY2)) ~ PKY4 x /
/// PKY2`), so `Kya = -eps` near `Fz = eps PKY2 / (|PKY1| PKY4)` = 5.59e-8 N for the van. The
/// guard `Kya' = Kya + eps sgn(Kya)` keeps `Kya'` away from zero there; a plain `Kya + eps`
/// is exactly zero at `Fz = 5.593931e-8` N in `f32`, where the camber term of `SHy` becomes
/// `0 / 0` and `Fy`, `Mz` NaN. Every `f32` value in [5.5e-8, 5.7e-8] N is tried.
#[test]
fn tiny_loads_stay_finite() {
    let m = van();
    let m32 = cast::<f32>(&m);
    let (mut fz, end) = (5.5e-8_f32, 5.7e-8_f32);
    let mut bad = Vec::new();
    while fz <= end {
        for (kappa, ta) in [(0.0, 0.0), (0.0, 0.1), (0.1, 0.0), (0.1, -0.1)] {
            let x = TireInput { kappa, tan_alpha: ta, gamma: 0.0, fz, vcx: 20.0 };
            let f = m32.eval(&x, SlipMode::Combined);
            if !(f.fx.is_finite() && f.fy.is_finite() && f.mz.is_finite()) {
                bad.push(format!("f32 Fz = {fz:e}, kappa = {kappa}, tan_alpha = {ta}: {f:?}"));
            }
        }
        fz = f32::from_bits(fz.to_bits() + 1);
    }
    let mut fz = 5.5e-8_f64;
    while fz <= 5.7e-8 {
        let d = m.eval(&seeded([0.1, 0.1, 0.0, fz, 20.0]), SlipMode::Combined);
        if !parts(&d).iter().all(|(v, _)| v.is_finite_all()) {
            bad.push(format!("Dual Fz = {fz:e}: {d:?}"));
        }
        fz += 1e-13;
    }
    assert!(bad.is_empty(), "{} non-finite:\n{}", bad.len(), bad.join("\n"));
}

// --------------------------------------------------------------------- the reference tables
// Generated by `python3 tools/mf_reference.py --rust`; do not edit by hand.
#[rustfmt::skip]
#[allow(clippy::excessive_precision, reason = "17 significant digits, as printed")]
const VAN_REF: &[Row] = &[
    ([-0.1, -0.1, 0.0, 2000.0, 20.0], [-2.0878479176812866e+03, 1.7363036637632733e+03, -3.8923626866844616e+00, -1.4999301259352517e+03, 1.3763496562675994e+03, -9.5517227006857812e+00]),
    ([-0.1, -0.1, 0.03, 2000.0, 20.0], [-2.0878479176812866e+03, 1.7276764761011873e+03, -7.1001388653580904e+00, -1.4999301259352517e+03, 1.3694649379724424e+03, -1.0499114884245753e+01]),
    ([-0.1, 0.0, 0.0, 2000.0, 20.0], [-2.0878479176812866e+03, 6.7996804991863556e+01, 7.6327741275542715e-01, -2.0878479176812866e+03, -4.3505531030879929e+01, -5.8948897147083423e+00]),
    ([-0.1, 0.0, 0.03, 2000.0, 20.0], [-2.0878479176812866e+03, 1.9761109297020511e+01, -2.2625708719486761e+00, -2.0878479176812866e+03, -7.8633375441352257e+01, -6.5186178343287704e+00]),
    ([-0.1, 0.03, 0.0, 2000.0, 20.0], [-2.0878479176812866e+03, -8.6915506352582690e+02, 1.3747792457571617e+01, -2.0099143738936300e+03, -6.6961796148875135e+02, -1.2692503689746140e+00]),
    ([-0.1, 0.03, 0.03, 2000.0, 20.0], [-2.0878479176812866e+03, -9.0210860736252414e+02, 1.0032542771833253e+01, -2.0099143738936300e+03, -6.9388983265416425e+02, -2.2294843358828418e+00]),
    ([-0.1, 0.15, 0.0, 2000.0, 20.0], [-2.0878479176812866e+03, -1.8704959132128520e+03, -4.1377541604175576e+00, -1.1518565602018791e+03, -1.5894871418456096e+03, -2.8878263894933167e+00]),
    ([-0.1, 0.15, 0.03, 2000.0, 20.0], [-2.0878479176812866e+03, -1.8653268510217017e+03, -5.6013854756087875e+00, -1.1518565602018791e+03, -1.5851117565096308e+03, -3.8315012955731702e+00]),
    ([0.0, -0.1, 0.0, 2000.0, 20.0], [-1.3206000910131728e+01, 1.7363036637632733e+03, -3.8923626866844616e+00, -7.7678318255278436e+00, 1.7363036637632733e+03, -3.9627915264698150e+00]),
    ([0.0, -0.1, 0.03, 2000.0, 20.0], [-1.3206000910131728e+01, 1.7276764761011873e+03, -7.1001388653580904e+00, -7.7678318255278436e+00, 1.7276764761011873e+03, -7.1703417739889206e+00]),
    ([0.0, 0.0, 0.0, 2000.0, 20.0], [-1.3206000910131728e+01, 6.7996804991863556e+01, 7.6327741275542715e-01, -1.3206000910131728e+01, 6.7996804991863556e+01, 7.1781915215089365e-01]),
    ([0.0, 0.0, 0.03, 2000.0, 20.0], [-1.3206000910131728e+01, 1.9761109297020511e+01, -2.2625708719486761e+00, -1.3206000910131728e+01, 1.9761109297020511e+01, -2.3058815645163260e+00]),
    ([0.0, 0.03, 0.0, 2000.0, 20.0], [-1.3206000910131728e+01, -8.6915506352582690e+02, 1.3747792457571617e+01, -1.2301686826260966e+01, -8.6915506352582690e+02, 1.3744314126740752e+01]),
    ([0.0, 0.03, 0.03, 2000.0, 20.0], [-1.3206000910131728e+01, -9.0210860736252414e+02, 1.0032542771833253e+01, -1.2301686826260966e+01, -9.0210860736252414e+02, 1.0030431143079069e+01]),
    ([0.0, 0.15, 0.0, 2000.0, 20.0], [-1.3206000910131728e+01, -1.8704959132128520e+03, -4.1377541604175576e+00, -5.5306535652649025e+00, -1.8704959132128520e+03, -4.1206470571751028e+00]),
    ([0.0, 0.15, 0.03, 2000.0, 20.0], [-1.3206000910131728e+01, -1.8653268510217017e+03, -5.6013854756087875e+00, -5.5306535652649025e+00, -1.8653268510217017e+03, -5.5843747542200717e+00]),
    ([0.05, -0.1, 0.0, 2000.0, 20.0], [1.5069771613144264e+03, 1.7363036637632733e+03, -3.8923626866844616e+00, 9.5096307883323459e+02, 1.5455223370736858e+03, 6.8571885762370837e+00]),
    ([0.05, -0.1, 0.03, 2000.0, 20.0], [1.5069771613144264e+03, 1.7276764761011873e+03, -7.1001388653580904e+00, 9.5096307883323459e+02, 1.5378926703972295e+03, 4.7638045936490867e+00]),
    ([0.05, 0.0, 0.0, 2000.0, 20.0], [1.5069771613144264e+03, 6.7996804991863556e+01, 7.6327741275542715e-01, 1.5069771613144264e+03, 1.5695324012185083e+02, 6.0695286682263756e+00]),
    ([0.05, 0.0, 0.03, 2000.0, 20.0], [1.5069771613144264e+03, 1.9761109297020511e+01, -2.2625708719486761e+00, 1.5069771613144264e+03, 1.1668722851892508e+02, 4.3086860830665135e+00]),
    ([0.05, 0.03, 0.0, 2000.0, 20.0], [1.5069771613144264e+03, -8.6915506352582690e+02, 1.3747792457571617e+01, 1.4215941724238357e+03, -6.9919894787107762e+02, 7.7675316376519863e+00]),
    ([0.05, 0.03, 0.03, 2000.0, 20.0], [1.5069771613144264e+03, -9.0210860736252414e+02, 1.0032542771833253e+01, 1.4215941724238357e+03, -7.2691103157818713e+02, 5.3095357900314157e+00]),
    ([0.05, 0.15, 0.0, 2000.0, 20.0], [1.5069771613144264e+03, -1.8704959132128520e+03, -4.1377541604175576e+00, 6.9253316643313133e+02, -1.7062994174131366e+03, -6.1931751364742347e+00]),
    ([0.05, 0.15, 0.03, 2000.0, 20.0], [1.5069771613144264e+03, -1.8653268510217017e+03, -5.6013854756087875e+00, 6.9253316643313133e+02, -1.7015656717359107e+03, -7.4240594284968600e+00]),
    ([0.2, -0.1, 0.0, 2000.0, 20.0], [2.1116101568386803e+03, 1.7363036637632733e+03, -3.8923626866844616e+00, 1.8058042470015309e+03, 8.6322503449977251e+02, 1.4721886891330506e+01]),
    ([0.2, -0.1, 0.03, 2000.0, 20.0], [2.1116101568386803e+03, 1.7276764761011873e+03, -7.1001388653580904e+00, 1.8058042470015309e+03, 8.5896521510437299e+02, 1.4325129381239808e+01]),
    ([0.2, 0.0, 0.0, 2000.0, 20.0], [2.1116101568386803e+03, 6.7996804991863556e+01, 7.6327741275542715e-01, 2.1116101568386803e+03, 8.7159833357372150e+01, 7.8025195253526958e+00]),
    ([0.2, 0.0, 0.03, 2000.0, 20.0], [2.1116101568386803e+03, 1.9761109297020511e+01, -2.2625708719486761e+00, 2.1116101568386803e+03, 6.7321089823513077e+01, 7.2033873329822731e+00]),
    ([0.2, 0.03, 0.0, 2000.0, 20.0], [2.1116101568386803e+03, -8.6915506352582690e+02, 1.3747792457571617e+01, 2.0782821385081929e+03, -3.4652327190406663e+02, 3.0209183821060743e+00]),
    ([0.2, 0.03, 0.03, 2000.0, 20.0], [2.1116101568386803e+03, -9.0210860736252414e+02, 1.0032542771833253e+01, 2.0782821385081929e+03, -3.6037186124248427e+02, 2.4143413973675951e+00]),
    ([0.2, 0.15, 0.0, 2000.0, 20.0], [2.1116101568386803e+03, -1.8704959132128520e+03, -4.1377541604175576e+00, 1.5435657043134452e+03, -1.0506623696661345e+03, -5.3726638787329080e+00]),
    ([0.2, 0.15, 0.03, 2000.0, 20.0], [2.1116101568386803e+03, -1.8653268510217017e+03, -5.6013854756087875e+00, 1.5435657043134452e+03, -1.0477480021162946e+03, -5.8697966651001474e+00]),
    ([-0.1, -0.1, 0.0, 4000.0, 20.0], [-4.1261137655026332e+03, 3.3398498264799696e+03, -2.4905404891149047e+01, -2.9027084148280369e+03, 2.6474607418447772e+03, -2.3836508999168167e+01]),
    ([-0.1, -0.1, 0.03, 4000.0, 20.0], [-4.1261137655026332e+03, 3.2742074350680923e+03, -3.2768963598640724e+01, -2.9027084148280369e+03, 2.5950754222283267e+03, -2.4335054273904817e+01]),
    ([-0.1, 0.0, 0.0, 4000.0, 20.0], [-4.1261137655026332e+03, 6.9600323092640068e+01, 7.5865518784024033e-02, -4.1261137655026332e+03, -1.2878919693830184e+02, -1.0850985439205644e+01]),
    ([-0.1, 0.0, 0.03, 4000.0, 20.0], [-4.1261137655026332e+03, -3.9485207526273840e+01, -5.8242269898845898e+00, -4.1261137655026332e+03, -2.0823322183625760e+02, -1.0925814549925180e+01]),
    ([-0.1, 0.03, 0.0, 4000.0, 20.0], [-4.1261137655026332e+03, -1.4696089888581482e+03, 4.2481625328037133e+01, -3.9704486409232027e+03, -1.1392714495159839e+03, -9.4800366768901068e-01]),
    ([-0.1, 0.03, 0.03, 4000.0, 20.0], [-4.1261137655026332e+03, -1.5591590874966760e+03, 3.5641880346683273e+01, -3.9704486409232027e+03, -1.2052310459436844e+03, -1.6232406308682994e+00]),
    ([-0.1, 0.15, 0.0, 4000.0, 20.0], [-4.1261137655026332e+03, -3.5353307791041730e+03, -1.0031535677971100e+01, -2.1671640831645418e+03, -3.0044972348403658e+03, -6.1187375326162279e+00]),
    ([-0.1, 0.15, 0.03, 4000.0, 20.0], [-4.1261137655026332e+03, -3.5581613374574863e+03, -1.3653599248944856e+01, -2.1671640831645418e+03, -3.0238225868664795e+03, -7.7132099468148247e+00]),
    ([0.0, -0.1, 0.0, 4000.0, 20.0], [1.8790918845212474e+01, 3.3398498264799696e+03, -2.4905404891149047e+01, 1.0596434281682800e+01, 3.3398498264799696e+03, -2.4752043903571767e+01]),
    ([0.0, -0.1, 0.03, 4000.0, 20.0], [1.8790918845212474e+01, 3.2742074350680923e+03, -3.2768963598640724e+01, 1.0596434281682800e+01, 3.2742074350680923e+03, -3.2617947656195604e+01]),
    ([0.0, 0.0, 0.0, 4000.0, 20.0], [1.8790918845212474e+01, 6.9600323092640068e+01, 7.5865518784024033e-02, 1.8790918845212474e+01, 6.9600323092640068e+01, 1.4065000738992492e-01]),
    ([0.0, 0.0, 0.03, 4000.0, 20.0], [1.8790918845212474e+01, -3.9485207526273840e+01, -5.8242269898845898e+00, 1.8790918845212474e+01, -3.9485207526273840e+01, -5.7663532042573173e+00]),
    ([0.0, 0.03, 0.0, 4000.0, 20.0], [1.8790918845212474e+01, -1.4696089888581482e+03, 4.2481625328037133e+01, 1.7480091103040206e+01, -1.4696089888581482e+03, 4.2451181948847697e+01]),
    ([0.0, 0.03, 0.03, 4000.0, 20.0], [1.8790918845212474e+01, -1.5591590874966760e+03, 3.5641880346683273e+01, 1.7480091103040206e+01, -1.5591590874966760e+03, 3.5606159606262018e+01]),
    ([0.0, 0.15, 0.0, 4000.0, 20.0], [1.8790918845212474e+01, -3.5353307791041730e+03, -1.0031535677971100e+01, 7.2783681828104267e+00, -3.5353307791041730e+03, -1.0094900611355047e+01]),
    ([0.0, 0.15, 0.03, 4000.0, 20.0], [1.8790918845212474e+01, -3.5581613374574863e+03, -1.3653599248944856e+01, 7.2783681828104267e+00, -3.5581613374574863e+03, -1.3717524401047532e+01]),
    ([0.05, -0.1, 0.0, 4000.0, 20.0], [3.3007636442646576e+03, 3.3398498264799696e+03, -2.4905404891149047e+01, 2.0121951187028524e+03, 2.9729024568299619e+03, 2.1105772036766034e+01]),
    ([0.05, -0.1, 0.03, 4000.0, 20.0], [3.3007636442646576e+03, 3.2742074350680923e+03, -3.2768963598640724e+01, 2.0121951187028524e+03, 2.9148505719614755e+03, 1.7210870105871493e+01]),
    ([0.05, 0.0, 0.0, 4000.0, 20.0], [3.3007636442646576e+03, 6.9600323092640068e+01, 7.5865518784024033e-02, 3.3007636442646576e+03, 2.5140413622792801e+02, 1.3607981311641504e+01]),
    ([0.05, 0.0, 0.03, 4000.0, 20.0], [3.3007636442646576e+03, -3.9485207526273840e+01, -5.8242269898845898e+00, 3.3007636442646576e+03, 1.6034333113341904e+02, 1.0375112748105920e+01]),
    ([0.05, 0.03, 0.0, 4000.0, 20.0], [3.3007636442646576e+03, -1.4696089888581482e+03, 4.2481625328037133e+01, 3.1107983671558973e+03, -1.1746596994750405e+03, 9.9051249772795185e+00]),
    ([0.05, 0.03, 0.03, 4000.0, 20.0], [3.3007636442646576e+03, -1.5591590874966760e+03, 3.5641880346683273e+01, 3.1107983671558973e+03, -1.2499653462090866e+03, 5.7510941956694754e+00]),
    ([0.05, 0.15, 0.0, 4000.0, 20.0], [3.3007636442646576e+03, -3.5353307791041730e+03, -1.0031535677971100e+01, 1.4162451065679693e+03, -3.2247038851993816e+03, -2.5402769981222832e+01]),
    ([0.05, 0.15, 0.03, 4000.0, 20.0], [3.3007636442646576e+03, -3.5581613374574863e+03, -1.3653599248944856e+01, 1.4162451065679693e+03, -3.2456115885957702e+03, -2.8205306684668660e+01]),
    ([0.2, -0.1, 0.0, 4000.0, 20.0], [3.9775795791378132e+03, 3.3398498264799696e+03, -2.4905404891149047e+01, 3.3814321511803837e+03, 1.6604683597713242e+03, 4.4607127227479985e+01]),
    ([0.2, -0.1, 0.03, 4000.0, 20.0], [3.9775795791378132e+03, 3.2742074350680923e+03, -3.2768963598640724e+01, 3.3814321511803837e+03, 1.6280565960478368e+03, 4.3929202063153134e+01]),
    ([0.2, 0.0, 0.0, 4000.0, 20.0], [3.9775795791378132e+03, 6.9600323092640068e+01, 7.5865518784024033e-02, 3.9775795791378132e+03, 1.4283095681447497e+02, 1.5198068409421143e+01]),
    ([0.2, 0.0, 0.03, 4000.0, 20.0], [3.9775795791378132e+03, -3.9485207526273840e+01, -5.8242269898845898e+00, 3.9775795791378132e+03, 9.7965775972543270e+01, 1.3979853471584201e+01]),
    ([0.2, 0.03, 0.0, 4000.0, 20.0], [3.9775795791378132e+03, -1.4696089888581482e+03, 4.2481625328037133e+01, 3.9145068872928923e+03, -5.8144475288117883e+02, -6.2574269848086583e-01]),
    ([0.2, 0.03, 0.03, 4000.0, 20.0], [3.9775795791378132e+03, -1.5591590874966760e+03, 3.5641880346683273e+01, 3.9145068872928923e+03, -6.1907751359565509e+02, -1.8624621293795265e+00]),
    ([0.2, 0.15, 0.0, 4000.0, 20.0], [3.9775795791378132e+03, -3.5353307791041730e+03, -1.0031535677971100e+01, 2.8521051115055407e+03, -1.9856326643368332e+03, -2.9461738830395284e+01]),
    ([0.2, 0.15, 0.03, 4000.0, 20.0], [3.9775795791378132e+03, -3.5581613374574863e+03, -1.3653599248944856e+01, 2.8521051115055407e+03, -1.9985046466252229e+03, -3.0482856713398380e+01]),
    ([-0.1, -0.1, 0.0, 6000.0, 20.0], [-5.9688145830445910e+03, 4.6199035682005915e+03, -7.0222511661319231e+01, -4.1117433903220808e+03, 3.6611101531495351e+03, -3.4828596545510777e+01]),
    ([-0.1, -0.1, 0.03, 6000.0, 20.0], [-5.9688145830445910e+03, 4.4370281553472914e+03, -7.9936358029064124e+01, -4.1117433903220808e+03, 3.5151652954238252e+03, -3.3142042199212142e+01]),
    ([-0.1, 0.0, 0.0, 6000.0, 20.0], [-5.9688145830445910e+03, 7.0807683319797036e+01, -2.0448149588971942e+00, -5.9688145830445910e+03, -2.0778823794606626e+02, -1.4424896380452811e+01]),
    ([-0.1, 0.0, 0.03, 6000.0, 20.0], [-5.9688145830445910e+03, -1.1221356088996224e+02, -1.0645166913378874e+01, -5.9688145830445910e+03, -3.4108105022263226e+02, -1.2979028784947589e+01]),
    ([-0.1, 0.03, 0.0, 6000.0, 20.0], [-5.9688145830445910e+03, -1.7094110148500047e+03, 7.0444682919407427e+01, -5.7412345580884612e+03, -1.3412157691241644e+03, -2.6485819117639018e+00]),
    ([-0.1, 0.03, 0.03, 6000.0, 20.0], [-5.9688145830445910e+03, -1.8748206708435223e+03, 6.2694198352833965e+01, -5.7412345580884612e+03, -1.4630539956884652e+03, -1.9206422853921445e+00]),
    ([-0.1, 0.15, 0.0, 6000.0, 20.0], [-5.9688145830445910e+03, -4.9408296694330184e+03, -5.2696055934421588e+00, -2.9881456613087353e+03, -4.1995877733062889e+03, -1.2350818800720781e+01]),
    ([-0.1, 0.15, 0.03, 6000.0, 20.0], [-5.9688145830445910e+03, -5.0362319148183542e+03, -1.0039731121725108e+01, -2.9881456613087353e+03, -4.2803439609693223e+03, -1.3654818340540430e+01]),
    ([0.0, -0.1, 0.0, 6000.0, 20.0], [1.1102313224012107e+02, 4.6199035682005915e+03, -7.0222511661319231e+01, 6.0065906950295535e+01, 4.6199035682005915e+03, -6.9093967729834418e+01]),
    ([0.0, -0.1, 0.03, 6000.0, 20.0], [1.1102313224012107e+02, 4.4370281553472914e+03, -7.9936358029064124e+01, 6.0065906950295535e+01, 4.4370281553472914e+03, -7.8844847227656075e+01]),
    ([0.0, 0.0, 0.0, 6000.0, 20.0], [1.1102313224012107e+02, 7.0807683319797036e+01, -2.0448149588971942e+00, 1.1102313224012107e+02, 7.0807683319797036e+01, -1.6615942757764919e+00]),
    ([0.0, 0.0, 0.03, 6000.0, 20.0], [1.1102313224012107e+02, -1.1221356088996224e+02, -1.0645166913378874e+01, 1.1102313224012107e+02, -1.1221356088996224e+02, -1.0330451194058352e+01]),
    ([0.0, 0.03, 0.0, 6000.0, 20.0], [1.1102313224012107e+02, -1.7094110148500047e+03, 7.0444682919407427e+01, 1.0313520120230513e+02, -1.7094110148500047e+03, 7.0181681394778167e+01]),
    ([0.0, 0.03, 0.03, 6000.0, 20.0], [1.1102313224012107e+02, -1.8748206708435223e+03, 6.2694198352833965e+01, 1.0313520120230513e+02, -1.8748206708435223e+03, 6.2373682660341032e+01]),
    ([0.0, 0.15, 0.0, 6000.0, 20.0], [1.1102313224012107e+02, -4.9408296694330184e+03, -5.2696055934421588e+00, 3.9927289479009694e+01, -4.9408296694330184e+03, -5.8064036299393882e+00]),
    ([0.0, 0.15, 0.03, 6000.0, 20.0], [1.1102313224012107e+02, -5.0362319148183542e+03, -1.0039731121725108e+01, 3.9927289479009694e+01, -5.0362319148183542e+03, -1.0589371241648475e+01]),
    ([0.05, -0.1, 0.0, 6000.0, 20.0], [5.0027817320280710e+03, 4.6199035682005915e+03, -7.0222511661319231e+01, 2.9472774896809042e+03, 4.1134660472080632e+03, 4.2364156282809965e+01]),
    ([0.05, -0.1, 0.03, 6000.0, 20.0], [5.0027817320280710e+03, 4.4370281553472914e+03, -7.9936358029064124e+01, 2.9472774896809042e+03, 3.9517389238811329e+03, 3.8159056188600658e+01]),
    ([0.05, 0.0, 0.0, 6000.0, 20.0], [5.0027817320280710e+03, 7.0807683319797036e+01, -2.0448149588971942e+00, 5.0027817320280710e+03, 3.3844482667797729e+02, 2.1608364809300184e+01]),
    ([0.05, 0.0, 0.03, 6000.0, 20.0], [5.0027817320280710e+03, -1.1221356088996224e+02, -1.0645166913378874e+01, 5.0027817320280710e+03, 1.8566707630745259e+02, 1.6655401943925707e+01]),
    ([0.05, 0.03, 0.0, 6000.0, 20.0], [5.0027817320280710e+03, -1.7094110148500047e+03, 7.0444682919407427e+01, 4.7103665595840503e+03, -1.3490679753960749e+03, 3.8590214225890644e+00]),
    ([0.05, 0.03, 0.03, 6000.0, 20.0], [5.0027817320280710e+03, -1.8748206708435223e+03, 6.2694198352833965e+01, 4.7103665595840503e+03, -1.4881646510471624e+03, -1.5212825962043404e+00]),
    ([0.05, 0.15, 0.0, 6000.0, 20.0], [5.0027817320280710e+03, -4.9408296694330184e+03, -5.2696055934421588e+00, 2.0098760356774176e+03, -4.5060639899141779e+03, -4.9868099817209213e+01]),
    ([0.05, 0.15, 0.03, 6000.0, 20.0], [5.0027817320280710e+03, -5.0362319148183542e+03, -1.0039731121725108e+01, 2.0098760356774176e+03, -4.5934305079578971e+03, -5.3727618696134968e+01]),
    ([0.2, -0.1, 0.0, 6000.0, 20.0], [5.7228706604352874e+03, 4.6199035682005915e+03, -7.0222511661319231e+01, 4.8360919790793396e+03, 2.2975545661634087e+03, 8.4398818236189584e+01]),
    ([0.2, -0.1, 0.03, 6000.0, 20.0], [5.7228706604352874e+03, 4.4370281553472914e+03, -7.9936358029064124e+01, 4.8360919790793396e+03, 2.2072582737539369e+03, 8.2862808149546254e+01]),
    ([0.2, 0.0, 0.0, 6000.0, 20.0], [5.7228706604352874e+03, 7.0807683319797036e+01, -2.0448149588971942e+00, 5.7228706604352874e+03, 1.9415653581095256e+02, 2.2639750032603587e+01]),
    ([0.2, 0.0, 0.03, 6000.0, 20.0], [5.7228706604352874e+03, -1.1221356088996224e+02, -1.0645166913378874e+01, 5.7228706604352874e+03, 1.1888332591946110e+02, 2.0532295379314387e+01]),
    ([0.2, 0.03, 0.0, 6000.0, 20.0], [5.7228706604352874e+03, -1.7094110148500047e+03, 7.0444682919407427e+01, 5.6316993679184279e+03, -6.6612604692271236e+02, -4.8132825484710331e+00]),
    ([0.2, 0.03, 0.03, 6000.0, 20.0], [5.7228706604352874e+03, -1.8748206708435223e+03, 6.2694198352833965e+01, 5.6316993679184279e+03, -7.3563767632982774e+02, -6.9645362360735303e+00]),
    ([0.2, 0.15, 0.0, 6000.0, 20.0], [5.7228706604352874e+03, -4.9408296694330184e+03, -5.2696055934421588e+00, 4.0250500560979053e+03, -2.7746519424691428e+03, -6.5877480956476973e+01]),
    ([0.2, 0.15, 0.03, 6000.0, 20.0], [5.7228706604352874e+03, -5.0362319148183542e+03, -1.0039731121725108e+01, 4.0250500560979053e+03, -2.8284397488363293e+03, -6.7811037568157019e+01]),
    ([0.05, 0.03, 0.03, 4000.0, 0.5], [3.2968527439254667e+03, -1.5862637792395558e+03, 3.7745050564306837e+01, 3.1071125466305762e+03, -1.3033501901414238e+03, 6.0462518802051459e+00]),
    ([-0.1, -0.1, 0.0, 4000.0, 0.5], [-4.1266184707415732e+03, 3.3461437489646569e+03, -2.5307056202550463e+01, -2.9030634734200530e+03, 2.6614217250594811e+03, -2.4153433295179070e+01]),
    ([0.05, 0.03, 0.03, 4000.0, 0.0], [3.2929289037196577e+03, -1.6128273866194311e+03, 3.9812672513254576e+01, 3.1034145309527739e+03, -1.3562800182947365e+03, 6.3419490679014485e+00]),
    ([0.05, 0.03, 0.03, 0.0, 20.0], [0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00]),
    ([0.6, -0.8, -0.05, 3000.0, 30.0], [2.4661969134667775e+03, 2.3758866091298064e+03, 1.6720740951221504e+01, 1.0789017259314212e+03, 1.6335353804686879e+03, 2.1164905291382205e+01]),
];
#[rustfmt::skip]
#[allow(clippy::excessive_precision, reason = "17 significant digits, as printed")]
const SEDAN_REF: &[Row] = &[
    ([-0.1, -0.1, 0.0, 2000.0, 20.0], [-2.3295973760505772e+03, 2.2288029382864888e+03, -1.8305378249144344e+01, -2.3295973760505772e+03, 2.2288029382864888e+03, -9.2468049451755654e+00]),
    ([-0.1, -0.1, 0.03, 2000.0, 20.0], [-2.3295973760505772e+03, 2.2135588684089730e+03, -2.1236872140731684e+01, -2.3295973760505772e+03, 2.2135588684089730e+03, -1.1357602328560276e+01]),
    ([-0.1, 0.0, 0.0, 2000.0, 20.0], [-2.3295973760505772e+03, -2.3680005052292998e+01, -6.0221277036370298e+00, -2.3295973760505772e+03, -2.3680005052292998e+01, -4.7268370906597044e+00]),
    ([-0.1, 0.0, 0.03, 2000.0, 20.0], [-2.3295973760505772e+03, -6.1730343687134805e+01, -9.4275538006754918e+00, -2.3295973760505772e+03, -6.1730343687134805e+01, -7.5905915428714019e+00]),
    ([-0.1, 0.03, 0.0, 2000.0, 20.0], [-2.3295973760505772e+03, -1.1197232083625820e+03, 1.0785051115066310e+01, -2.3295973760505772e+03, -1.1197232083625820e+03, 6.3916176619589482e-01]),
    ([-0.1, 0.03, 0.03, 2000.0, 20.0], [-2.3295973760505772e+03, -1.1537276930228809e+03, 6.9404634547033623e+00, -2.3295973760505772e+03, -1.1537276930228809e+03, -2.4131831923991713e+00]),
    ([-0.1, 0.15, 0.0, 2000.0, 20.0], [-2.3295973760505772e+03, -2.1872437483252138e+03, -2.9938659386652957e+00, -2.3295973760505772e+03, -2.1872437483252138e+03, -5.1332664465956093e+00]),
    ([-0.1, 0.15, 0.03, 2000.0, 20.0], [-2.3295973760505772e+03, -2.1946606379540626e+03, -5.5143007757511180e+00, -2.3295973760505772e+03, -2.1946606379540626e+03, -7.2792351560976609e+00]),
    ([0.0, -0.1, 0.0, 2000.0, 20.0], [4.0419653150205413e+01, 2.2288029382864888e+03, -1.8305378249144344e+01, 4.0419653150205413e+01, 2.2288029382864888e+03, -1.8305378249144344e+01]),
    ([0.0, -0.1, 0.03, 2000.0, 20.0], [4.0419653150205413e+01, 2.2135588684089730e+03, -2.1236872140731684e+01, 4.0419653150205413e+01, 2.2135588684089730e+03, -2.1236872140731684e+01]),
    ([0.0, 0.0, 0.0, 2000.0, 20.0], [4.0419653150205413e+01, -2.3680005052292998e+01, -6.0221277036370298e+00, 4.0419653150205413e+01, -2.3680005052292998e+01, -6.0221277036370298e+00]),
    ([0.0, 0.0, 0.03, 2000.0, 20.0], [4.0419653150205413e+01, -6.1730343687134805e+01, -9.4275538006754918e+00, 4.0419653150205413e+01, -6.1730343687134805e+01, -9.4275538006754918e+00]),
    ([0.0, 0.03, 0.0, 2000.0, 20.0], [4.0419653150205413e+01, -1.1197232083625820e+03, 1.0785051115066310e+01, 4.0419653150205413e+01, -1.1197232083625820e+03, 1.0785051115066310e+01]),
    ([0.0, 0.03, 0.03, 2000.0, 20.0], [4.0419653150205413e+01, -1.1537276930228809e+03, 6.9404634547033623e+00, 4.0419653150205413e+01, -1.1537276930228809e+03, 6.9404634547033623e+00]),
    ([0.0, 0.15, 0.0, 2000.0, 20.0], [4.0419653150205413e+01, -2.1872437483252138e+03, -2.9938659386652957e+00, 4.0419653150205413e+01, -2.1872437483252138e+03, -2.9938659386652957e+00]),
    ([0.0, 0.15, 0.03, 2000.0, 20.0], [4.0419653150205413e+01, -2.1946606379540626e+03, -5.5143007757511180e+00, 4.0419653150205413e+01, -2.1946606379540626e+03, -5.5143007757511180e+00]),
    ([0.05, -0.1, 0.0, 2000.0, 20.0], [1.6815895596755861e+03, 2.2288029382864888e+03, -1.8305378249144344e+01, 1.6815895596755861e+03, 2.2288029382864888e+03, -1.5229187135011667e+01]),
    ([0.05, -0.1, 0.03, 2000.0, 20.0], [1.6815895596755861e+03, 2.2135588684089730e+03, -2.1236872140731684e+01, 1.6815895596755861e+03, 2.2135588684089730e+03, -1.7854011645779039e+01]),
    ([0.05, 0.0, 0.0, 2000.0, 20.0], [1.6815895596755861e+03, -2.3680005052292998e+01, -6.0221277036370298e+00, 1.6815895596755861e+03, -2.3680005052292998e+01, -5.5873827169540595e+00]),
    ([0.05, 0.0, 0.03, 2000.0, 20.0], [1.6815895596755861e+03, -6.1730343687134805e+01, -9.4275538006754918e+00, 1.6815895596755861e+03, -6.1730343687134805e+01, -8.8190806903972074e+00]),
    ([0.05, 0.03, 0.0, 2000.0, 20.0], [1.6815895596755861e+03, -1.1197232083625820e+03, 1.0785051115066310e+01, 1.6815895596755861e+03, -1.1197232083625820e+03, 6.9631852402558483e+00]),
    ([0.05, 0.03, 0.03, 2000.0, 20.0], [1.6815895596755861e+03, -1.1537276930228809e+03, 6.9404634547033623e+00, 1.6815895596755861e+03, -1.1537276930228809e+03, 3.3202725121535117e+00]),
    ([0.05, 0.15, 0.0, 2000.0, 20.0], [1.6815895596755861e+03, -2.1872437483252138e+03, -2.9938659386652957e+00, 1.6815895596755861e+03, -2.1872437483252138e+03, -3.6548124355175475e+00]),
    ([0.05, 0.15, 0.03, 2000.0, 20.0], [1.6815895596755861e+03, -2.1946606379540626e+03, -5.5143007757511180e+00, 1.6815895596755861e+03, -2.1946606379540626e+03, -6.0613189493668198e+00]),
    ([0.2, -0.1, 0.0, 2000.0, 20.0], [2.4941743165417970e+03, 2.2288029382864888e+03, -1.8305378249144344e+01, 2.4941743165417970e+03, 2.2288029382864888e+03, -5.5361505850261716e-01]),
    ([0.2, -0.1, 0.03, 2000.0, 20.0], [2.4941743165417970e+03, 2.2135588684089730e+03, -2.1236872140731684e+01, 2.4941743165417970e+03, 2.2135588684089730e+03, -2.0275257516208298e+00]),
    ([0.2, 0.0, 0.0, 2000.0, 20.0], [2.4941743165417970e+03, -2.3680005052292998e+01, -6.0221277036370298e+00, 2.4941743165417970e+03, -2.3680005052292998e+01, -3.2571658190805435e+00]),
    ([0.2, 0.0, 0.03, 2000.0, 20.0], [2.4941743165417970e+03, -6.1730343687134805e+01, -9.4275538006754918e+00, 2.4941743165417970e+03, -6.1730343687134805e+01, -5.3380450910228934e+00]),
    ([0.2, 0.03, 0.0, 2000.0, 20.0], [2.4941743165417970e+03, -1.1197232083625820e+03, 1.0785051115066310e+01, 2.4941743165417970e+03, -1.1197232083625820e+03, -4.3572862165012438e+00]),
    ([0.2, 0.03, 0.03, 2000.0, 20.0], [2.4941743165417970e+03, -1.1537276930228809e+03, 6.9404634547033623e+00, 2.4941743165417970e+03, -1.1537276930228809e+03, -6.4582153606283823e+00]),
    ([0.2, 0.15, 0.0, 2000.0, 20.0], [2.4941743165417970e+03, -2.1872437483252138e+03, -2.9938659386652957e+00, 2.4941743165417970e+03, -2.1872437483252138e+03, -7.8460512507027840e+00]),
    ([0.2, 0.15, 0.03, 2000.0, 20.0], [2.4941743165417970e+03, -2.1946606379540626e+03, -5.5143007757511180e+00, 2.4941743165417970e+03, -2.1946606379540626e+03, -9.4650608607954254e+00]),
    ([-0.1, -0.1, 0.0, 4000.0, 20.0], [-4.5120671464011821e+03, 4.0003312268209665e+03, -6.2399409822387831e+01, -4.5120671464011821e+03, 4.0003312268209665e+03, -1.8882445218198210e+01]),
    ([-0.1, -0.1, 0.03, 4000.0, 20.0], [-4.5120671464011821e+03, 3.9013581444490110e+03, -6.7697153899371074e+01, -4.5120671464011821e+03, 3.9013581444490110e+03, -2.1543243207806135e+01]),
    ([-0.1, 0.0, 0.0, 4000.0, 20.0], [-4.5120671464011821e+03, -3.7629247409188139e+01, -7.9681749748113813e+00, -4.5120671464011821e+03, -3.7629247409188139e+01, -5.7835223413029757e+00]),
    ([-0.1, 0.0, 0.03, 4000.0, 20.0], [-4.5120671464011821e+03, -1.4430281155687825e+02, -1.1990333819257298e+01, -4.5120671464011821e+03, -1.4430281155687825e+02, -1.0028809987427147e+01]),
    ([-0.1, 0.03, 0.0, 4000.0, 20.0], [-4.5120671464011821e+03, -1.9257493533849906e+03, 4.7300488522176906e+01, -4.5120671464011821e+03, -1.9257493533849906e+03, 4.9487443834754039e+00]),
    ([-0.1, 0.03, 0.03, 4000.0, 20.0], [-4.5120671464011821e+03, -2.0336065226243977e+03, 4.1464154710530863e+01, -4.5120671464011821e+03, -2.0336065226243977e+03, 1.6465207836268370e-01]),
    ([-0.1, 0.15, 0.0, 4000.0, 20.0], [-4.5120671464011821e+03, -4.0170955445014401e+03, 3.5525196874720626e+00, -4.5120671464011821e+03, -4.0170955445014401e+03, -1.0231758058926133e+01]),
    ([-0.1, 0.15, 0.03, 4000.0, 20.0], [-4.5120671464011821e+03, -4.0804838224380833e+03, -1.7985057910268205e+00, -4.5120671464011821e+03, -4.0804838224380833e+03, -1.4147806442442041e+01]),
    ([0.0, -0.1, 0.0, 4000.0, 20.0], [1.1082168666420384e+02, 4.0003312268209665e+03, -6.2399409822387831e+01, 1.1082168666420384e+02, 4.0003312268209665e+03, -6.2399409822387831e+01]),
    ([0.0, -0.1, 0.03, 4000.0, 20.0], [1.1082168666420384e+02, 3.9013581444490110e+03, -6.7697153899371074e+01, 1.1082168666420384e+02, 3.9013581444490110e+03, -6.7697153899371074e+01]),
    ([0.0, 0.0, 0.0, 4000.0, 20.0], [1.1082168666420384e+02, -3.7629247409188139e+01, -7.9681749748113813e+00, 1.1082168666420384e+02, -3.7629247409188139e+01, -7.9681749748113813e+00]),
    ([0.0, 0.0, 0.03, 4000.0, 20.0], [1.1082168666420384e+02, -1.4430281155687825e+02, -1.1990333819257298e+01, 1.1082168666420384e+02, -1.4430281155687825e+02, -1.1990333819257298e+01]),
    ([0.0, 0.03, 0.0, 4000.0, 20.0], [1.1082168666420384e+02, -1.9257493533849906e+03, 4.7300488522176906e+01, 1.1082168666420384e+02, -1.9257493533849906e+03, 4.7300488522176906e+01]),
    ([0.0, 0.03, 0.03, 4000.0, 20.0], [1.1082168666420384e+02, -2.0336065226243977e+03, 4.1464154710530863e+01, 1.1082168666420384e+02, -2.0336065226243977e+03, 4.1464154710530863e+01]),
    ([0.0, 0.15, 0.0, 4000.0, 20.0], [1.1082168666420384e+02, -4.0170955445014401e+03, 3.5525196874720626e+00, 1.1082168666420384e+02, -4.0170955445014401e+03, 3.5525196874720626e+00]),
    ([0.0, 0.15, 0.03, 4000.0, 20.0], [1.1082168666420384e+02, -4.0804838224380833e+03, -1.7985057910268205e+00, 1.1082168666420384e+02, -4.0804838224380833e+03, -1.7985057910268205e+00]),
    ([0.05, -0.1, 0.0, 4000.0, 20.0], [3.5180134720475703e+03, 4.0003312268209665e+03, -6.2399409822387831e+01, 3.5180134720475703e+03, 4.0003312268209665e+03, -4.5468399558400442e+01]),
    ([0.05, -0.1, 0.03, 4000.0, 20.0], [3.5180134720475703e+03, 3.9013581444490110e+03, -6.7697153899371074e+01, 3.5180134720475703e+03, 3.9013581444490110e+03, -4.9459330647678392e+01]),
    ([0.05, 0.0, 0.0, 4000.0, 20.0], [3.5180134720475703e+03, -3.7629247409188139e+01, -7.9681749748113813e+00, 3.5180134720475703e+03, -3.7629247409188139e+01, -7.1510941531206758e+00]),
    ([0.05, 0.0, 0.03, 4000.0, 20.0], [3.5180134720475703e+03, -1.4430281155687825e+02, -1.1990333819257298e+01, 3.5180134720475703e+03, -1.4430281155687825e+02, -1.1379564490444398e+01]),
    ([0.05, 0.03, 0.0, 4000.0, 20.0], [3.5180134720475703e+03, -1.9257493533849906e+03, 4.7300488522176906e+01, 3.5180134720475703e+03, -1.9257493533849906e+03, 2.8697486391813094e+01]),
    ([0.05, 0.03, 0.03, 4000.0, 20.0], [3.5180134720475703e+03, -2.0336065226243977e+03, 4.1464154710530863e+01, 3.5180134720475703e+03, -2.0336065226243977e+03, 2.2983049408749359e+01]),
    ([0.05, 0.15, 0.0, 4000.0, 20.0], [3.5180134720475703e+03, -4.0170955445014401e+03, 3.5525196874720626e+00, 3.5180134720475703e+03, -4.0170955445014401e+03, -1.1297757179279198e+00]),
    ([0.05, 0.15, 0.03, 4000.0, 20.0], [3.5180134720475703e+03, -4.0804838224380833e+03, -1.7985057910268205e+00, 3.5180134720475703e+03, -4.0804838224380833e+03, -5.9665123085130105e+00]),
    ([0.2, -0.1, 0.0, 4000.0, 20.0], [4.6142080317345544e+03, 4.0003312268209665e+03, -6.2399409822387831e+01, 4.6142080317345544e+03, 4.0003312268209665e+03, 9.7349626465912937e+00]),
    ([0.2, -0.1, 0.03, 4000.0, 20.0], [4.6142080317345544e+03, 3.9013581444490110e+03, -6.7697153899371074e+01, 4.6142080317345544e+03, 3.9013581444490110e+03, 7.7295208693053068e+00]),
    ([0.2, 0.0, 0.0, 4000.0, 20.0], [4.6142080317345544e+03, -3.7629247409188139e+01, -7.9681749748113813e+00, 4.6142080317345544e+03, -3.7629247409188139e+01, -3.8415886930824836e+00]),
    ([0.2, 0.0, 0.03, 4000.0, 20.0], [4.6142080317345544e+03, -1.4430281155687825e+02, -1.1990333819257298e+01, 4.6142080317345544e+03, -1.4430281155687825e+02, -7.2417208444656094e+00]),
    ([0.2, 0.03, 0.0, 4000.0, 20.0], [4.6142080317345544e+03, -1.9257493533849906e+03, 4.7300488522176906e+01, 4.6142080317345544e+03, -1.9257493533849906e+03, -1.0669576218162804e+01]),
    ([0.2, 0.03, 0.03, 4000.0, 20.0], [4.6142080317345544e+03, -2.0336065226243977e+03, 4.1464154710530863e+01, 4.6142080317345544e+03, -2.0336065226243977e+03, -1.4165146005884925e+01]),
    ([0.2, 0.15, 0.0, 4000.0, 20.0], [4.6142080317345544e+03, -4.0170955445014401e+03, 3.5525196874720626e+00, 4.6142080317345544e+03, -4.0170955445014401e+03, -2.3518926944905637e+01]),
    ([0.2, 0.15, 0.03, 4000.0, 20.0], [4.6142080317345544e+03, -4.0804838224380833e+03, -1.7985057910268205e+00, 4.6142080317345544e+03, -4.0804838224380833e+03, -2.6228158544055159e+01]),
    ([-0.1, -0.1, 0.0, 6000.0, 20.0], [-6.4082255115816879e+03, 5.2276979140374278e+03, -1.3163183716206731e+02, -6.4082255115816879e+03, 5.2276979140374278e+03, -1.6403801030589541e+01]),
    ([-0.1, -0.1, 0.03, 6000.0, 20.0], [-6.4082255115816879e+03, 4.9823579526566355e+03, -1.3728283006876899e+02, -6.4082255115816879e+03, 4.9823579526566355e+03, -1.8441189483700470e+01]),
    ([-0.1, 0.0, 0.0, 6000.0, 20.0], [-6.4082255115816879e+03, -3.3835312708215838e+01, -6.7316148116163843e+00, -6.4082255115816879e+03, -3.3835312708215838e+01, -4.2273025759093130e+00]),
    ([-0.1, 0.0, 0.03, 6000.0, 20.0], [-6.4082255115816879e+03, -2.3750701482370872e+02, -7.6143357736630009e+00, -6.4082255115816879e+03, -2.3750701482370872e+02, -8.9019945353036203e+00]),
    ([-0.1, 0.03, 0.0, 6000.0, 20.0], [-6.4082255115816879e+03, -2.3414090966294202e+03, 9.0864140346133681e+01, -6.4082255115816879e+03, -2.3414090966294202e+03, 3.1160782789125152e+00]),
    ([-0.1, 0.03, 0.03, 6000.0, 20.0], [-6.4082255115816879e+03, -2.5540164524149495e+03, 8.6673458851420065e+01, -6.4082255115816879e+03, -2.5540164524149495e+03, -2.2294170361591368e+00]),
    ([-0.1, 0.15, 0.0, 6000.0, 20.0], [-6.4082255115816879e+03, -5.4555055497753119e+03, 3.0468406845160011e+01, -6.4082255115816879e+03, -5.4555055497753119e+03, -1.6741784915130172e+01]),
    ([-0.1, 0.15, 0.03, 6000.0, 20.0], [-6.4082255115816879e+03, -5.6357450906301456e+03, 2.1935826451754302e+01, -6.4082255115816879e+03, -5.6357450906301456e+03, -2.1863990006005476e+01]),
    ([0.0, -0.1, 0.0, 6000.0, 20.0], [2.2058787739118912e+02, 5.2276979140374278e+03, -1.3163183716206731e+02, 2.2058787739118912e+02, 5.2276979140374278e+03, -1.3163183716206731e+02]),
    ([0.0, -0.1, 0.03, 6000.0, 20.0], [2.2058787739118912e+02, 4.9823579526566355e+03, -1.3728283006876899e+02, 2.2058787739118912e+02, 4.9823579526566355e+03, -1.3728283006876899e+02]),
    ([0.0, 0.0, 0.0, 6000.0, 20.0], [2.2058787739118912e+02, -3.3835312708215838e+01, -6.7316148116163843e+00, 2.2058787739118912e+02, -3.3835312708215838e+01, -6.7316148116163843e+00]),
    ([0.0, 0.0, 0.03, 6000.0, 20.0], [2.2058787739118912e+02, -2.3750701482370872e+02, -7.6143357736630009e+00, 2.2058787739118912e+02, -2.3750701482370872e+02, -7.6143357736630009e+00]),
    ([0.0, 0.03, 0.0, 6000.0, 20.0], [2.2058787739118912e+02, -2.3414090966294202e+03, 9.0864140346133681e+01, 2.2058787739118912e+02, -2.3414090966294202e+03, 9.0864140346133681e+01]),
    ([0.0, 0.03, 0.03, 6000.0, 20.0], [2.2058787739118912e+02, -2.5540164524149495e+03, 8.6673458851420065e+01, 2.2058787739118912e+02, -2.5540164524149495e+03, 8.6673458851420065e+01]),
    ([0.0, 0.15, 0.0, 6000.0, 20.0], [2.2058787739118912e+02, -5.4555055497753119e+03, 3.0468406845160011e+01, 2.2058787739118912e+02, -5.4555055497753119e+03, 3.0468406845160011e+01]),
    ([0.0, 0.15, 0.03, 6000.0, 20.0], [2.2058787739118912e+02, -5.6357450906301456e+03, 2.1935826451754302e+01, 2.2058787739118912e+02, -5.6357450906301456e+03, 2.1935826451754302e+01]),
    ([0.05, -0.1, 0.0, 6000.0, 20.0], [5.3650464309610315e+03, 5.2276979140374278e+03, -1.3163183716206731e+02, 5.3650464309610315e+03, 5.2276979140374278e+03, -7.7924610913296192e+01]),
    ([0.05, -0.1, 0.03, 6000.0, 20.0], [5.3650464309610315e+03, 4.9823579526566355e+03, -1.3728283006876899e+02, 5.3650464309610315e+03, 4.9823579526566355e+03, -8.0772727791819790e+01]),
    ([0.05, 0.0, 0.0, 6000.0, 20.0], [5.3650464309610315e+03, -3.3835312708215838e+01, -6.7316148116163843e+00, 5.3650464309610315e+03, -3.3835312708215838e+01, -5.6105585262488420e+00]),
    ([0.05, 0.0, 0.03, 6000.0, 20.0], [5.3650464309610315e+03, -2.3750701482370872e+02, -7.6143357736630009e+00, 5.3650464309610315e+03, -2.3750701482370872e+02, -8.7658766841259919e+00]),
    ([0.05, 0.03, 0.0, 6000.0, 20.0], [5.3650464309610315e+03, -2.3414090966294202e+03, 9.0864140346133681e+01, 5.3650464309610315e+03, -2.3414090966294202e+03, 4.4597715852665182e+01]),
    ([0.05, 0.03, 0.03, 6000.0, 20.0], [5.3650464309610315e+03, -2.5540164524149495e+03, 8.6673458851420065e+01, 5.3650464309610315e+03, -2.5540164524149495e+03, 3.9223260928604290e+01]),
    ([0.05, 0.15, 0.0, 6000.0, 20.0], [5.3650464309610315e+03, -5.4555055497753119e+03, 3.0468406845160011e+01, 5.3650464309610315e+03, -5.4555055497753119e+03, 1.1676037474285192e+01]),
    ([0.05, 0.15, 0.03, 6000.0, 20.0], [5.3650464309610315e+03, -5.6357450906301456e+03, 2.1935826451754302e+01, 5.3650464309610315e+03, -5.6357450906301456e+03, 4.7220131209165963e+00]),
    ([0.2, -0.1, 0.0, 6000.0, 20.0], [6.4000224736569844e+03, 5.2276979140374278e+03, -1.3163183716206731e+02, 6.4000224736569844e+03, 5.2276979140374278e+03, 3.1649677177027641e+01]),
    ([0.2, -0.1, 0.03, 6000.0, 20.0], [6.4000224736569844e+03, 4.9823579526566355e+03, -1.3728283006876899e+02, 6.4000224736569844e+03, 4.9823579526566355e+03, 2.8778646199735668e+01]),
    ([0.2, 0.0, 0.0, 6000.0, 20.0], [6.4000224736569844e+03, -3.3835312708215838e+01, -6.7316148116163843e+00, 6.4000224736569844e+03, -3.3835312708215838e+01, -2.7519471175369286e+00]),
    ([0.2, 0.0, 0.03, 6000.0, 20.0], [6.4000224736569844e+03, -2.3750701482370872e+02, -7.6143357736630009e+00, 6.4000224736569844e+03, -2.3750701482370872e+02, -7.3065530709618791e+00]),
    ([0.2, 0.03, 0.0, 6000.0, 20.0], [6.4000224736569844e+03, -2.3414090966294202e+03, 9.0864140346133681e+01, 6.4000224736569844e+03, -2.3414090966294202e+03, -1.9243956885952588e+01]),
    ([0.2, 0.03, 0.03, 6000.0, 20.0], [6.4000224736569844e+03, -2.5540164524149495e+03, 8.6673458851420065e+01, 6.4000224736569844e+03, -2.5540164524149495e+03, -2.3995917507291910e+01]),
    ([0.2, 0.15, 0.0, 6000.0, 20.0], [6.4000224736569844e+03, -5.4555055497753119e+03, 3.0468406845160011e+01, 6.4000224736569844e+03, -5.4555055497753119e+03, -4.6748343317826219e+01]),
    ([0.2, 0.15, 0.03, 6000.0, 20.0], [6.4000224736569844e+03, -5.6357450906301456e+03, 2.1935826451754302e+01, 6.4000224736569844e+03, -5.6357450906301456e+03, -5.0605015744511469e+01]),
    ([0.05, 0.03, 0.03, 4000.0, 0.5], [3.4935984179133170e+03, -2.0158729872302631e+03, 4.8960569970753099e+01, 3.4935984179133170e+03, -2.0158729872302631e+03, 2.9658413680938363e+01]),
    ([-0.1, -0.1, 0.0, 4000.0, 0.5], [-4.5173705217717334e+03, 3.9403960465890491e+03, -5.8151016759940291e+01, -4.5173705217717334e+03, 3.9403960465890491e+03, -1.6078695675312289e+01]),
    ([0.05, 0.03, 0.03, 4000.0, 0.0], [3.4687703432590774e+03, -1.9966509671152826e+03, 5.6436457033483499e+01, 3.4687703432590774e+03, -1.9966509671152826e+03, 3.6321034263810731e+01]),
    ([0.05, 0.03, 0.03, 0.0, 20.0], [0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00, 0.0000000000000000e+00]),
    ([0.6, -0.8, -0.05, 3000.0, 30.0], [2.9266533394125995e+03, 3.1320443150223959e+03, 1.6197431723358207e+01, 2.9266533394125995e+03, 3.1320443150223959e+03, 1.6628433654097520e+01]),
];
