//! The steady-state Magic Formula: pure and combined slip, MF 5.2 / PAC2002 and MF 6.1 / 6.2.
//!
//! Equation numbers are those of Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012),
//! appendix 4.E, as summarised in `shared/tires/MF_EQUATIONS.md` (which follows MFeval 4.0).
//! No turn slip (all `zeta_i = 1`), `lambda'_mu = lambda*_mu` (`A_mu = 1`, as MFeval).
//!
//! # Axes: ISO-W (TYDEX-W), the convention of the `.tir` data
//! `x` along the wheel heading, `y` to the left, `z` up, at the contact point.
//! - longitudinal slip `kappa = -(Vcx - Omega Re) / |Vcx|`: positive when driving, -1 locked;
//! - slip angle `alpha` with `tan(alpha) = Vcy / |Vcx|`: positive when the contact point
//!   slides to the left, so `alpha > 0` gives `Fy < 0` (`PKY1 < 0`);
//! - inclination `gamma`, positive for a rotation about `+x`;
//! - `Mz` about `+z`.
//!
//! The vehicle model (ISO 8855, also `y` left / `z` up) calls this with the velocities of each
//! wheel in its own frame; it is the one place where vehicle quantities become tyre inputs.
//!
//! # Guards (documented deviations from the bare equations)
//! - `eps = 1e-6` is added to the denominators of `Bx`, `By` and `Kya'` with the sign of the
//!   denominator, as MFeval does (Pacejka 2012 p. 177), so that zero load gives zero force
//!   instead of `0/0`, and `Kya' = Kya - eps` (`Kya < 0`) cannot pass through zero at a tiny
//!   load.
//! - A non-positive load returns zero forces (a lifted wheel).
//! - Low-speed reduction (dekf's choice, in the spirit of MF 6.1's): below `VXLOW` the
//!   horizontal shifts `SHx` and `(PHY1 + PHY2 dfz) LHY` (the non-camber part of `SHy`), the
//!   vertical shifts `SVx`, `SVy`, `SVyk` and the residual torque `Mzr` are multiplied by
//!   `0.5 (1 - cos(pi |Vcx| / VXLOW))`, so a car at rest feels no force from the fit's offsets.

use super::coefficients::MfCoefficients;
use crate::dual::Dual;
use crate::real::{Float, Real};

/// Magic Formula version of a coefficient set (`.tir` `FITTYP`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MfVersion {
    /// MF 5.2 / PAC2002 (`FITTYP` 6, 21 or 52, or `PROPERTY_FILE_FORMAT = 'PAC2002'`).
    Mf52,
    /// MF 6.1 / 6.2 (`FITTYP` 61 or 62): pressure dependence, the MF 6.x camber terms.
    Mf6x,
}

/// The side of the vehicle the coefficients were fitted for (`.tir` `TYRESIDE`).
///
/// The vehicle model mirrors a tyre mounted on the other side (`alpha`, `gamma`, `Fy`, `Mz`
/// change sign), so that a left/right pair with the same file does not pull the car.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TireSide {
    /// Fitted for a left-hand wheel (also used for `'UNKNOWN'` and when absent).
    Left,
    /// Fitted for a right-hand wheel.
    Right,
}

/// Pure or combined slip.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SlipMode {
    /// Pure slip: `Fx = Fx0(kappa)`, `Fy = Fy0(alpha)`, `Mz = Mz0` (the thesis' choice, 4.2.3).
    Pure,
    /// Combined slip with the weighting functions `Gxa`, `Gyk` (4.E50-4.E67) and combined `Mz`
    /// (4.E71-4.E78).
    #[default]
    Combined,
}

impl SlipMode {
    /// Every mode, in the order of [`SlipMode::name`]'s list.
    pub const ALL: [SlipMode; 2] = [SlipMode::Combined, SlipMode::Pure];

    /// The name used in configuration files and the Python package.
    pub fn name(self) -> &'static str {
        match self {
            SlipMode::Combined => "combined",
            SlipMode::Pure => "pure",
        }
    }

    /// The mode of a [`SlipMode::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Tyre inputs in the tyre's ISO-W axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TireInput<S> {
    /// Longitudinal slip `kappa` [-] (positive driving).
    pub kappa: S,
    /// `alpha* = tan(alpha) sgn(Vcx)` [-] (4.E3), with `tan(alpha) = Vcy / |Vcx|`.
    pub tan_alpha: S,
    /// Inclination (camber) angle `gamma` [rad].
    pub gamma: S,
    /// Vertical load `Fz` [N], positive pressing the tyre on the road.
    pub fz: S,
    /// Longitudinal speed of the wheel centre `Vcx` [m/s] (low-speed reduction, `sgn(Vcx)`).
    pub vcx: S,
}

/// Tyre forces and moment in the tyre's ISO-W axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TireForces<S> {
    /// Longitudinal force `Fx` [N].
    pub fx: S,
    /// Lateral force `Fy` [N].
    pub fy: S,
    /// Aligning moment `Mz` [N m].
    pub mz: S,
}

/// A Magic Formula tyre: coefficients, version and fitted side.
#[derive(Clone, Debug, PartialEq)]
pub struct MagicFormula<T> {
    /// The coefficients, SI units.
    pub coeffs: MfCoefficients<T>,
    /// Which set of equations the coefficients belong to.
    pub version: MfVersion,
    /// The side the coefficients were fitted for.
    pub side: TireSide,
}

crate::real::impl_cast!(MagicFormula {
    floats: [],
    arrays: [],
    copied: [version, side],
    nested: [coeffs],
    optional: [],
});

/// The magic formula `D sin(C atan(B x - E (B x - atan(B x))))` (4.E17 form, NOTES item 12).
#[inline]
fn mf_sin<S: Real>(b: S, c: S, d: S, e: S, x: S) -> S {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// `cos(atan(x)) = 1 / sqrt(1 + x^2)`: the weighting factors' `cos(arctan(.))` of Pacejka
/// 2012 (4.E36, 4.E54, 4.E62, 4.E67, 4.E77), by the identity (exact to rounding) with one square
/// root instead of an arctangent and a cosine.
#[inline]
fn cos_atan<S: Real>(x: S) -> S {
    S::one() / (S::one() + x.sq()).sqrt()
}

/// `cos(C atan(B x - E (B x - atan(B x))))`, the combined-slip weighting shape (4.E54, 4.E62)
/// and the pneumatic trail's (4.E33).
///
/// For dual numbers the derivatives are formed by hand and applied once
/// ([`Real::chain_grad`]): with `t = B x`, `w = t - atan(t)`, `u = t - E w`, `phi = C atan(u)`,
/// `d cos(phi) = -sin(phi) (atan(u) dC + C / (1 + u^2) du)`, `du = (1 - E t^2 / (1 + t^2))
/// (x dB + B dx) - w dE`. The value is computed by the same operations as on plain floats
/// through the dual arithmetic, bit for bit; the tyre tests check the derivatives against
/// finite differences.
#[inline(always)]
fn mf_cos<S: Real>(b: S, c: S, e: S, x: S) -> S {
    if S::DIRECTIONS == 0 {
        let bx = b * x;
        return (c * (bx - e * (bx - bx.atan())).atan()).cos();
    }
    let one = S::Prim::ONE;
    let (bv, cv, ev, xv) = (b.val(), c.val(), e.val(), x.val());
    let t = bv * xv;
    let w = t - Real::atan(t);
    let u = t - ev * w;
    let a = Real::atan(u);
    let (sn, cs) = Real::sin_cos(cv * a);
    let t2 = t * t;
    // d cos(phi) / du, and through t.
    let g = -sn * cv / (one + u * u);
    let gt = g * (one - ev * (t2 / (one + t2)));
    S::chain_grad(cs, &[gt * xv, -sn * a, -g * w, gt * bv], &[b, c, e, x])
}

/// A guarded denominator `x + eps sgn(x)` (`sgn(0) = 1`, `eps = 1e-6`): moves `x` away from
/// zero whatever its sign (4.E16, 4.E26, 4.E39).
#[inline]
fn guard<S: Real>(x: S) -> S {
    let eps = S::lit(1e-6);
    if x.val() < S::Prim::ZERO {
        x - eps
    } else {
        x + eps
    }
}

/// Whether a wheel carries load: `fz > 0` (a lifted wheel, and a NaN load, carry no force).
#[inline(always)]
fn carries_load<T: Float>(fz: T) -> bool {
    fz.partial_cmp(&T::ZERO) == Some(core::cmp::Ordering::Greater)
}

/// Clips a curvature factor to `E <= 1` (4.E14, 4.E24).
#[inline]
fn clip_e<S: Real>(e: S) -> S {
    e.min_val(S::one())
}

/// Quantities shared between the force and moment equations of one evaluation.
#[derive(Clone, Copy, Debug)]
struct Basic<S: Real> {
    fz: S,
    fz0p: S,
    dfz: S,
    dpi: S::Prim,
    /// `gamma*` (MF 6.x: `sin(gamma)`), or `gamma` (MF 5.2).
    gs: S,
    /// `lambda*_mu y` and `lambda*_mu x`.
    lmuy: S,
    lmux: S,
    /// `cos'(alpha) = Vcx / Vc`, here `1 / sqrt(1 + alpha*^2)`.
    cos_a: S,
    /// Low-speed reduction of the shifts and the residual torque, in `[0, 1]`.
    low: S,
    /// `sgn(Vcx)` (the residual torque's, 4.E47).
    sgn_vcx: S::Prim,
}

/// The coefficients of the pure longitudinal force (4.E9-4.E18), as functions of the load.
#[derive(Clone, Copy, Debug)]
struct Longitudinal<S> {
    bx: S,
    cx: S,
    dx: S,
    ex: S,
    /// `kappa_x = kappa + SHx` (4.E10).
    kx: S,
    svx: S,
    kxk: S,
}

/// The coefficients of the pure lateral force (4.E19-4.E30), needed by `Fy0`, `Mz` and
/// combined slip.
#[derive(Clone, Copy, Debug)]
struct Lateral<S> {
    kya: S,
    shy: S,
    svy: S,
    by: S,
    cy: S,
    dy: S,
    ey: S,
    /// `alpha_y = alpha* + SHy` (4.E20).
    ay: S,
    muy: S,
}

/// The coefficients of the pure aligning torque (4.E31-4.E49) that do not depend on the slip
/// angle (for a constant camber: functions of the load).
#[derive(Clone, Copy, Debug)]
struct Trail<S> {
    /// The camber of the aligning torque: MF 6.x `gamma*`, MF 5.2 `gamma_z = gamma LGAZ`.
    gz: S,
    /// `SHt` (4.E35): `alpha_t = alpha* + SHt`.
    sht: S,
    /// `Kya' = Kya + eps sgn(Kya)` (4.E39).
    kya_p: S,
    /// `SHf = SHy + SVy / Kya'` (4.E38): `alpha_r = alpha* + SHf`.
    shf: S,
    bt: S,
    ct: S,
    dt: S,
    br: S,
    /// `Dr / (cos'(alpha) low)` (4.E47).
    dr0: S,
    /// `Et = clip(et_a (1 + et_q atan(Bt Ct alpha_t)))` (4.E44): `et_a` the load polynomial,
    /// `et_q = (QEZ4 + QEZ5 gamma_z) 2 / pi`.
    et_a: S,
    et_q: S,
    r0: S,
}

/// The pure-slip quantities the combined-slip forces start from (4.E50-4.E78).
#[derive(Clone, Copy, Debug)]
struct PureForces<S> {
    /// `Fx0` (4.E9).
    fx0: S,
    /// `Kxk` (4.E15).
    kxk: S,
    /// `Fy0` (4.E19).
    fy0: S,
    /// `mu_y` (4.E23).
    muy: S,
    /// The pure lateral force the trail acts on (MF 6.x: at zero camber).
    fy_trail_pure: S,
}

/// `Et = clip(et_a (1 + et_q atan(Bt Ct alpha_t)))` (4.E44) at the trail slip `at`.
#[inline(always)]
fn trail_e<S: Real>(tr: &Trail<S>, at: S) -> S {
    clip_e(tr.et_a * (S::one() + tr.et_q * (tr.bt * tr.ct * at).atan()))
}

/// The pneumatic trail `Dt cos(Ct atan(Bt a - Et (Bt a - atan(Bt a)))) cos'(alpha)` as a
/// function of the (equivalent) trail slip `a` (4.E33, 4.E73).
#[inline(always)]
fn trail_at<S: Real>(tr: &Trail<S>, et: S, cos_a: S, a: S) -> S {
    tr.dt * mf_cos(tr.bt, tr.ct, et, a) * cos_a
}

/// A value with its partial derivatives in a slip (`kappa` or `alpha*`) and in `Fz`: the
/// hand-derived pure-slip path of [`MagicFormula::eval`].
#[derive(Clone, Copy, Debug)]
struct Grad<T> {
    v: T,
    /// `d / d slip`.
    s: T,
    /// `d / d Fz`.
    z: T,
}

/// A function of the load alone, with its derivative `d / d Fz`.
type Dz<T> = Dual<T, 1>;

/// The pure-slip start of the hand-differentiated paths ([`MagicFormula::pure_start`]).
#[derive(Clone, Copy, Debug)]
struct PureGrad<T: Float> {
    b: Basic<Dz<T>>,
    /// `Kxk` (4.E15).
    kxk: Dz<T>,
    lat: Lateral<Dz<T>>,
    /// `alpha* = tan(alpha)` as a constant of the load direction.
    alpha: Dz<T>,
    /// `Fx0` in `(kappa, Fz)`.
    fx: Grad<T>,
    /// `Fy0` in `(alpha*, Fz)`.
    fy: Grad<T>,
}

/// `phi = C atan(B x - E (B x - atan(B x)))`, the argument of the magic formula's sine or
/// cosine (in 4.E9, 4.E19 and 4.E33), with its derivatives by the chain rule, for
/// `x = slip + shift(Fz)` (so `dx / d slip = 1`), `B`, `C` functions of the load and `E` a
/// function of both (`Et`, 4.E44, depends on the slip angle):
/// - `u = B x - E w`, `w = B x - atan(B x)`, `dw / d(B x) = (B x)^2 / (1 + (B x)^2)`;
/// - `du = d(B x) (1 - E dw/d(Bx)) - w dE`, with `d(B x) / d slip = B` and
///   `d(B x) / d Fz = B' x + B x'`;
/// - `dphi = C du / (1 + u^2) + C' atan(u)`.
///
/// The value is computed by the same operations as [`mf_sin`], bit for bit.
#[inline(always)]
fn mf_phi<T: Float>(b: Dz<T>, c: Dz<T>, e: Grad<T>, x: Dz<T>) -> Grad<T> {
    let bx = b.re * x.re;
    let bx_z = b.eps[0] * x.re + b.re * x.eps[0];
    let w = bx - Real::atan(bx);
    let bx2 = bx * bx;
    let g = T::ONE - e.v * (bx2 / (T::ONE + bx2));
    let u = bx - e.v * w;
    let u_s = b.re * g - e.s * w;
    let u_z = bx_z * g - e.z * w;
    let a = Real::atan(u);
    let cr = c.re / (T::ONE + u * u);
    Grad { v: c.re * a, s: cr * u_s, z: c.eps[0] * a + cr * u_z }
}

/// `D sin(phi) + SV` (4.E9 / 4.E19) with `phi` from [`mf_phi`] (`E` a function of the load
/// only): `dF = D cos(phi) dphi + D' sin(phi) + SV'`.
#[inline(always)]
fn mf_sin_grad<T: Float>(b: Dz<T>, c: Dz<T>, d: Dz<T>, e: Dz<T>, x: Dz<T>, sv: Dz<T>) -> Grad<T> {
    let phi = mf_phi(b, c, Grad { v: e.re, s: T::ZERO, z: e.eps[0] }, x);
    let (sn, cs) = Real::sin_cos(phi.v);
    let dc = d.re * cs;
    Grad { v: d.re * sn + sv.re, s: dc * phi.s, z: d.eps[0] * sn + dc * phi.z + sv.eps[0] }
}

impl<T: Float> MagicFormula<T> {
    /// Evaluates `Fx, Fy, Mz` at one operating point.
    ///
    /// Generic over the input scalar: plain floats, or dual numbers for exact derivatives.
    /// For dual numbers the tyre is differentiated locally, in its own inputs, and the result
    /// is mapped into the caller's directions by the chain rule ([`Real::seed_local`]): the
    /// same derivatives as [`Self::eval_direct`] to rounding, at a fraction of the cost when
    /// the caller carries many directions (the vehicle model carries 15 or 17). The local
    /// directions:
    /// - `kappa`, `tan_alpha`, `Fz`, `Vcx` where the forces depend on the speed (below
    ///   `VXLOW`, or with the slip-speed friction decay `LMUV`);
    /// - `kappa`, `tan_alpha`, `Fz` in combined slip where nothing depends on the speed
    ///   ([`Self::speed_free`]), the speed a constant;
    /// - in pure slip where nothing depends on the speed ([`Self::speed_free`]: above `VXLOW`
    ///   and without the slip-speed friction decay `LMUV`, so the `Vcx` derivatives are zero),
    ///   `Fx0` in `(kappa, Fz)` and, separately, `Fy0` and `Mz0` in `(tan_alpha, Fz)` (pure
    ///   slip does not couple them), with hand-derived derivatives: the coefficients, functions
    ///   of the load alone, carry one direction `d / d Fz`, and the slip enters through the
    ///   magic formula kernels differentiated by hand (`pure_grad`). This is the default
    ///   configuration's path.
    ///
    /// A camber input that carries derivatives takes the direct path.
    #[inline]
    pub fn eval<S: Real<Prim = T>>(&self, inp: &TireInput<S>, mode: SlipMode) -> TireForces<S> {
        self.eval_with(inp, mode, true)
    }

    /// [`Self::eval`] without the aligning torque: `Fx` and `Fy` (the same values, bit for
    /// bit, and derivatives), `mz` zero. Cheaper: the trail and residual torque are not
    /// evaluated (the vehicle model's load-transfer pass needs only the forces).
    #[inline]
    pub fn eval_forces<S: Real<Prim = T>>(
        &self,
        inp: &TireInput<S>,
        mode: SlipMode,
    ) -> TireForces<S> {
        self.eval_with(inp, mode, false)
    }

    /// [`Self::eval`] (`mz`: with the aligning torque) or [`Self::eval_forces`].
    #[inline]
    fn eval_with<S: Real<Prim = T>>(
        &self,
        inp: &TireInput<S>,
        mode: SlipMode,
        mz: bool,
    ) -> TireForces<S> {
        // Plain floats carry no derivatives; a differentiated camber takes the direct path.
        if S::DIRECTIONS == 0 || !inp.gamma.is_constant() {
            return self.eval_direct_with(inp, mode, mz);
        }
        let speed_free = self.speed_free(inp.vcx.val());
        if mode == SlipMode::Combined && speed_free {
            // Nothing depends on the speed: (kappa, tan_alpha, Fz), coefficients in Fz alone.
            let values = TireInput {
                kappa: inp.kappa.val(),
                tan_alpha: inp.tan_alpha.val(),
                gamma: inp.gamma.val(),
                fz: inp.fz.val(),
                vcx: inp.vcx.val(),
            };
            let Some(f) = self.combined_grad(&values, mz) else {
                return TireForces { fx: S::zero(), fy: S::zero(), mz: S::zero() };
            };
            let v = [inp.kappa, inp.tan_alpha, inp.fz];
            return TireForces {
                fx: S::chain_grad(f.fx.re, &f.fx.eps, &v),
                fy: S::chain_grad(f.fy.re, &f.fy.eps, &v),
                mz: if mz { S::chain_grad(f.mz.re, &f.mz.eps, &v) } else { S::zero() },
            };
        }
        if mode == SlipMode::Combined || !speed_free {
            let gamma = <S::Local<4> as Real>::cst(inp.gamma.val());
            let v = [inp.kappa, inp.tan_alpha, inp.fz, inp.vcx];
            let l = S::seed_local(&v);
            let local = TireInput { kappa: l[0], tan_alpha: l[1], gamma, fz: l[2], vcx: l[3] };
            let f = self.eval_direct_with(&local, mode, mz);
            return TireForces {
                fx: S::chain_local(f.fx, &v),
                fy: S::chain_local(f.fy, &v),
                mz: S::chain_local(f.mz, &v),
            };
        }
        // Pure slip above VXLOW: Fx0 in (kappa, Fz), Fy0 and Mz0 in (tan_alpha, Fz).
        let values = TireInput {
            kappa: inp.kappa.val(),
            tan_alpha: inp.tan_alpha.val(),
            gamma: inp.gamma.val(),
            fz: inp.fz.val(),
            vcx: inp.vcx.val(),
        };
        let Some([fx, fy, mz_g]) = self.pure_grad(&values, mz) else {
            return TireForces { fx: S::zero(), fy: S::zero(), mz: S::zero() };
        };
        let (vx, vy) = ([inp.kappa, inp.fz], [inp.tan_alpha, inp.fz]);
        TireForces {
            fx: S::chain_grad(fx.v, &[fx.s, fx.z], &vx),
            fy: S::chain_grad(fy.v, &[fy.s, fy.z], &vy),
            mz: if mz { S::chain_grad(mz_g.v, &[mz_g.s, mz_g.z], &vy) } else { S::zero() },
        }
    }

    /// The start shared by [`Self::pure_grad`] and [`Self::combined_grad`]: the shared
    /// quantities and the pure-slip coefficients as functions of the load (one direction,
    /// `d / d Fz`), and `Fx0` in `(kappa, Fz)`, `Fy0` in `(alpha*, Fz)` from the
    /// hand-differentiated kernels (4.E9-4.E30). For a loaded wheel ([`carries_load`]).
    #[inline(always)]
    fn pure_start(&self, inp: &TireInput<T>) -> PureGrad<T> {
        let fz = inp.fz;
        let k = Dz::<T>::constant;
        let inp1 = TireInput {
            kappa: k(inp.kappa),
            tan_alpha: k(inp.tan_alpha),
            gamma: k(inp.gamma),
            fz: Dz::variable(fz, 0),
            vcx: k(inp.vcx),
        };
        let b = self.basic(&inp1);
        let lon = self.fx0_coeffs(&b, inp1.kappa);
        let fx = mf_sin_grad(lon.bx, lon.cx, lon.dx, lon.ex, lon.kx, lon.svx);
        let lat = self.fy0_coeffs(&b, inp1.tan_alpha, b.gs);
        let fy = mf_sin_grad(lat.by, lat.cy, lat.dy, lat.ey, lat.ay, lat.svy);
        PureGrad { b, kxk: lon.kxk, lat, alpha: inp1.tan_alpha, fx, fy }
    }

    /// The pure lateral force the trail acts on, from [`Self::pure_start`]'s: MF 6.x at zero
    /// camber (as in [`Self::eval_parts`]), else `fy` itself.
    #[inline(always)]
    fn fy_trail_grad(&self, b: &Basic<Dz<T>>, alpha: Dz<T>, fy: Grad<T>) -> Grad<T> {
        if self.version == MfVersion::Mf6x && b.gs != Dz::zero() {
            let l0 = self.fy0_coeffs(b, alpha, Dz::zero());
            mf_sin_grad(l0.by, l0.cy, l0.dy, l0.ey, l0.ay, l0.svy)
        } else {
            fy
        }
    }

    /// The pure-slip forces where nothing depends on the speed ([`Self::speed_free`]), with
    /// hand-derived derivatives: `Fx0` in `(kappa, Fz)`, `Fy0` and `Mz0` in `(alpha*, Fz)`;
    /// `None` for a lifted wheel (zero forces). The camber is taken as a constant.
    ///
    /// The coefficients (`B, C, D, E, SH, SV`, `Kya`, the trail's `Bt, Ct, Dt, Br, Dr`) are
    /// functions of the load alone: the same code as [`Self::eval_direct`] evaluates them
    /// with one derivative direction, `d / d Fz`. The slip enters through the magic formula
    /// kernels ([`mf_phi`], [`mf_sin_grad`]), `cos'(alpha)` and `Et`, differentiated by hand
    /// below. Every value is computed by the same operations as [`Self::eval_direct`], bit
    /// for bit; the derivatives agree to rounding.
    ///
    /// A function of the input values only, so one copy per precision whatever the caller's
    /// number of directions (code size).
    #[inline(never)]
    fn pure_grad(&self, inp: &TireInput<T>, with_mz: bool) -> Option<[Grad<T>; 3]> {
        if !carries_load(inp.fz) {
            return None;
        }
        let PureGrad { b, lat, alpha, fx, fy, .. } = self.pure_start(inp);
        let ta = inp.tan_alpha;
        if !with_mz {
            return Some([fx, fy, Grad { v: T::ZERO, s: T::ZERO, z: T::ZERO }]);
        }
        // Mz0 = -t0 Fy0' + Mzr0 (4.E31-4.E49).
        let tr = self.trail_coeffs(&b, &lat);
        // cos'(alpha) = (1 + alpha*^2)^(-1/2) (4.E6): d / d alpha* = -alpha* cos'^3.
        let cos_a = b.cos_a.re;
        let cos_a_s = -ta * cos_a * cos_a * cos_a;
        let at = alpha + tr.sht;
        // Et (4.E44): clip(et_a (1 + et_q atan(q))), q = Bt Ct alpha_t, dq / d alpha* = Bt Ct.
        let btct = tr.bt * tr.ct;
        let q = btct * at;
        let rq = T::ONE / (T::ONE + q.re * q.re);
        let aq = Real::atan(q.re);
        let n = T::ONE + tr.et_q.re * aq;
        let n_s = tr.et_q.re * rq * btct.re;
        let n_z = tr.et_q.eps[0] * aq + tr.et_q.re * rq * q.eps[0];
        let et_v = tr.et_a.re * n;
        let et = if T::ONE < et_v {
            Grad { v: T::ONE, s: T::ZERO, z: T::ZERO } // clip_e (4.E14): E = 1, constant
        } else {
            Grad { v: et_v, s: tr.et_a.re * n_s, z: tr.et_a.eps[0] * n + tr.et_a.re * n_z }
        };
        // Pneumatic trail t0 = Dt cos(phi_t) cos'(alpha) (4.E33).
        let pt = mf_phi(tr.bt, tr.ct, et, at);
        let (sn, cs) = Real::sin_cos(pt.v);
        let dt = tr.dt;
        let g =
            Grad { v: dt.re * cs, s: -dt.re * sn * pt.s, z: dt.eps[0] * cs - dt.re * sn * pt.z };
        let t0 = Grad { v: g.v * cos_a, s: g.s * cos_a + g.v * cos_a_s, z: g.z * cos_a };
        // Residual torque Mzr0 = Dr cos(atan(Br alpha_r)) (4.E36, Cr = 1), Dr (4.E47) with its
        // factor cos'(alpha) and the low-speed reduction (1 here, a constant).
        let low = b.low.re;
        let (dr0, dr_v) = (tr.dr0, tr.dr0.re * cos_a * low);
        let (dr_s, dr_z) = (dr0.re * cos_a_s * low, dr0.eps[0] * cos_a * low);
        let ar = alpha + tr.shf;
        let r = tr.br * ar;
        // cos(atan(r)) = (1 + r^2)^(-1/2) as `cos_atan` computes it (the same value bit for
        // bit), and its derivative -r (1 + r^2)^(-3/2).
        let cr = T::ONE / Real::sqrt(T::ONE + r.re * r.re);
        let h = -r.re * cr * cr * cr; // d cos(atan(r)) / dr
        let mzr = Grad {
            v: dr_v * cr,
            s: dr_s * cr + dr_v * h * tr.br.re,
            z: dr_z * cr + dr_v * h * r.eps[0],
        };
        let fyt = self.fy_trail_grad(&b, alpha, fy);
        let mz = Grad {
            v: -t0.v * fyt.v + mzr.v,
            s: -(t0.s * fyt.v + t0.v * fyt.s) + mzr.s,
            z: -(t0.z * fyt.v + t0.v * fyt.z) + mzr.z,
        };
        Some([fx, fy, mz])
    }

    /// Whether no force or moment depends on the speed `vcx` [m/s] near it: `|vcx| >= VXLOW`
    /// (no low-speed reduction) and no slip-speed friction decay (`LMUV = 0`). The only other
    /// use of the speed, its sign in the residual torque, has zero derivative.
    pub fn speed_free(&self, vcx: T) -> bool {
        let c = &self.coeffs;
        let low = c.vxlow > T::ZERO && !(Real::abs(vcx) >= c.vxlow);
        let decay = c.lmuv != T::ZERO && c.longvl > T::ZERO;
        !(low || decay)
    }

    /// [`Self::eval`] with every derivative carried through the whole formula (no local
    /// differentiation): the reference the tests compare [`Self::eval`] with.
    pub fn eval_direct<S: Real<Prim = T>>(
        &self,
        inp: &TireInput<S>,
        mode: SlipMode,
    ) -> TireForces<S> {
        self.eval_direct_with(inp, mode, true)
    }

    /// [`Self::eval_direct`], with the aligning torque (`mz`) or without (zero).
    fn eval_direct_with<S: Real<Prim = T>>(
        &self,
        inp: &TireInput<S>,
        mode: SlipMode,
        mz: bool,
    ) -> TireForces<S> {
        match mode {
            SlipMode::Pure => self.eval_parts::<_, false>(inp, mz),
            SlipMode::Combined => self.eval_parts::<_, true>(inp, mz),
        }
    }

    /// [`Self::eval_direct`] in pure (`COMBINED = false`) or combined slip. The mode is a
    /// constant so that a pure-only caller compiles no combined-slip code. Not inlined: one
    /// copy per scalar type and mode, whatever the callers (code size).
    #[inline(never)]
    fn eval_parts<S: Real<Prim = T>, const COMBINED: bool>(
        &self,
        inp: &TireInput<S>,
        with_mz: bool,
    ) -> TireForces<S> {
        // A lifted wheel (and a NaN load) carries no force.
        if !carries_load(inp.fz.val()) {
            return TireForces { fx: S::zero(), fy: S::zero(), mz: S::zero() };
        }
        let b = self.basic(inp);
        let (fx0, kxk) = self.fx0(&b, inp.kappa);
        let (fy0, lat) = self.fy0(&b, inp.tan_alpha, b.gs);
        // Pneumatic trail and residual torque shares (4.E31-4.E49), for the aligning torque.
        let tr = with_mz.then(|| self.trail_coeffs(&b, &lat));
        // The lateral force the trail acts on: MF 6.x evaluates it at zero camber. The shortcut
        // needs `gamma*` to be zero with zero derivative: `Fy0(gamma = 0)` does not depend on
        // `gamma`, a dual camber seeded at 0 must not bring `dFy0/dgamma` in.
        let fy_trail_pure = if with_mz && self.version == MfVersion::Mf6x && b.gs != S::zero() {
            self.fy0(&b, inp.tan_alpha, S::zero()).0
        } else {
            fy0
        };
        let pure = PureForces { fx0, kxk, fy0, muy: lat.muy, fy_trail_pure };
        match tr {
            _ if COMBINED => self.combined(inp, &b, &pure, tr.as_ref()),
            None => TireForces { fx: fx0, fy: fy0, mz: S::zero() },
            Some(tr) => {
                let at = inp.tan_alpha + tr.sht;
                let ar = inp.tan_alpha + tr.shf;
                let dr = tr.dr0 * b.cos_a * b.low;
                let et = trail_e(&tr, at);
                let t0 = trail_at(&tr, et, b.cos_a, at);
                let mzr0 = dr * cos_atan(tr.br * ar); // Cr = 1 (4.E36)
                TireForces { fx: fx0, fy: fy0, mz: -t0 * fy_trail_pure + mzr0 }
            }
        }
    }

    /// The combined-slip forces (4.E50-4.E78) from the pure-slip ones `pure` and the shared
    /// quantities `b` and trail coefficients `tr`: the same code for the direct evaluation
    /// ([`Self::eval_parts`]) and the one whose load-only coefficients carry one derivative
    /// direction ([`Self::combined_grad`]).
    #[inline(always)]
    fn combined<S: Real<Prim = T>>(
        &self,
        inp: &TireInput<S>,
        b: &Basic<S>,
        pure: &PureForces<S>,
        tr: Option<&Trail<S>>,
    ) -> TireForces<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let PureForces { fx0, kxk, fy0, muy, fy_trail_pure } = *pure;
        // Fx (4.E50-4.E57)
        let bxa = (k(c.rbx1) + k(c.rbx3) * b.gs.sq()) * cos_atan(k(c.rbx2) * inp.kappa) * k(c.lxal);
        let cxa = k(c.rcx1);
        let exa = clip_e(k(c.rex1) + k(c.rex2) * b.dfz);
        let shxa = k(c.rhx1);
        let gxa = mf_cos(bxa, cxa, exa, inp.tan_alpha + shxa) / mf_cos(bxa, cxa, exa, shxa);
        let fx = gxa * fx0;
        // Fy (4.E58-4.E67)
        let gyk_at = |gs: S| {
            let byk = (k(c.rby1) + k(c.rby4) * gs.sq())
                * cos_atan(k(c.rby2) * (inp.tan_alpha - k(c.rby3)))
                * k(c.lyka);
            let cyk = k(c.rcy1);
            let eyk = clip_e(k(c.rey1) + k(c.rey2) * b.dfz);
            let shyk = k(c.rhy1) + k(c.rhy2) * b.dfz;
            mf_cos(byk, cyk, eyk, inp.kappa + shyk) / mf_cos(byk, cyk, eyk, shyk)
        };
        let gyk = gyk_at(b.gs);
        let dvyk = muy
            * b.fz
            * (k(c.rvy1) + k(c.rvy2) * b.dfz + k(c.rvy3) * b.gs)
            * cos_atan(k(c.rvy4) * inp.tan_alpha);
        let svyk = dvyk * (k(c.rvy5) * (k(c.rvy6) * inp.kappa).atan()).sin() * k(c.lvyka) * b.low;
        let fy = gyk * fy0 + svyk;
        let Some(tr) = tr else {
            return TireForces { fx, fy, mz: S::zero() };
        };
        let Trail { gz, sht, kya_p, shf, br, dr0, r0, .. } = *tr;
        let at = inp.tan_alpha + sht;
        let ar = inp.tan_alpha + shf;
        let dr = dr0 * b.cos_a * b.low;
        // Et (4.E44) is the pure-slip trail's: its arctan keeps `alpha_t` also where the
        // trail is evaluated at the combined-slip `alpha_t,eq` (4.E73).
        let et = trail_e(tr, at);
        let trail = |a: S| trail_at(tr, et, b.cos_a, a);
        // Mz (4.E71-4.E78): equivalent slips, then trail, residual torque and Fx arm.
        let ratio = kxk / kya_p;
        let rk2 = ratio.sq() * inp.kappa.sq();
        let at_eq = (at.tan().sq() + rk2).sqrt().atan() * at.sgn();
        let ar_eq = (ar.tan().sq() + rk2).sqrt().atan() * ar.sgn();
        let t = trail(at_eq);
        let mzr = dr * cos_atan(br * ar_eq);
        let s = r0
            * (k(c.ssz1) + k(c.ssz2) * (fy / b.fz0p) + (k(c.ssz3) + k(c.ssz4) * b.dfz) * gz)
            * k(c.ls);
        let fy_trail = if mf6 {
            let gyk0 = if b.gs != S::zero() { gyk_at(S::zero()) } else { gyk };
            gyk0 * fy_trail_pure
        } else {
            fy - svyk
        };
        TireForces { fx, fy, mz: -t * fy_trail + mzr + s * fx }
    }

    /// The combined-slip forces where nothing depends on the speed ([`Self::speed_free`]) with
    /// their derivatives in `(kappa, tan_alpha, Fz)` (`eps` in that order); `None` for a
    /// lifted wheel (zero forces). The camber is taken as a constant.
    ///
    /// The coefficients that depend on the load alone carry one direction, `d / d Fz`, as in
    /// [`Self::pure_grad`]; `Fx0` and `Fy0` come from the hand-differentiated kernels
    /// ([`mf_sin_grad`]); the combined-slip weights and the aligning torque
    /// ([`Self::combined`]) then run on three directions. The values are computed by the same
    /// operations as [`Self::eval_direct`], bit for bit; the derivatives agree to rounding.
    #[inline(never)]
    fn combined_grad(&self, inp: &TireInput<T>, with_mz: bool) -> Option<TireForces<Dual<T, 3>>> {
        if !carries_load(inp.fz) {
            return None;
        }
        let PureGrad { b, kxk, lat, alpha, fx: fx0, fy: fy0 } = self.pure_start(inp);
        let fy_trail_pure = if with_mz { self.fy_trail_grad(&b, alpha, fy0) } else { fy0 };
        // Into the three directions: kappa 0, tan_alpha 1, Fz 2.
        let z = |d: Dz<T>| Dual { re: d.re, eps: [T::ZERO, T::ZERO, d.eps[0]] };
        let of_kappa = |g: Grad<T>| Dual { re: g.v, eps: [g.s, T::ZERO, g.z] };
        let of_alpha = |g: Grad<T>| Dual { re: g.v, eps: [T::ZERO, g.s, g.z] };
        let inp3 = TireInput {
            kappa: Dual::variable(inp.kappa, 0),
            tan_alpha: Dual::variable(inp.tan_alpha, 1),
            gamma: Dual::constant(inp.gamma),
            fz: Dual::variable(inp.fz, 2),
            vcx: Dual::constant(inp.vcx),
        };
        let ta = inp3.tan_alpha;
        let b3 = Basic {
            fz: inp3.fz,
            fz0p: z(b.fz0p),
            dfz: z(b.dfz),
            dpi: b.dpi,
            gs: z(b.gs),
            lmuy: z(b.lmuy),
            lmux: z(b.lmux),
            // As `basic` computes it (the same value bit for bit), with its slip derivative.
            cos_a: Dual::one() / (Dual::one() + ta.sq()).sqrt(),
            low: z(b.low),
            sgn_vcx: b.sgn_vcx,
        };
        let tr3 = with_mz.then(|| {
            let tr = self.trail_coeffs(&b, &lat);
            Trail {
                gz: z(tr.gz),
                sht: z(tr.sht),
                kya_p: z(tr.kya_p),
                shf: z(tr.shf),
                bt: z(tr.bt),
                ct: z(tr.ct),
                dt: z(tr.dt),
                br: z(tr.br),
                dr0: z(tr.dr0),
                et_a: z(tr.et_a),
                et_q: z(tr.et_q),
                r0: z(tr.r0),
            }
        });
        let pure = PureForces {
            fx0: of_kappa(fx0),
            kxk: z(kxk),
            fy0: of_alpha(fy0),
            muy: z(lat.muy),
            fy_trail_pure: of_alpha(fy_trail_pure),
        };
        Some(self.combined(&inp3, &b3, &pure, tr3.as_ref()))
    }

    /// The slip-angle-free coefficients of the pure aligning torque (4.E31-4.E49), from the
    /// shared quantities `b` and the lateral coefficients `lat`.
    ///
    /// Here and in the other coefficient functions, a product with a coefficient is written
    /// `x.scale(coefficient)` (cheaper than a product with a constant dual number) and
    /// products of coefficients are formed in the primitive type: the same floating-point
    /// operations on the same operands, so the same values bit for bit.
    #[inline(always)]
    fn trail_coeffs<S: Real<Prim = T>>(&self, b: &Basic<S>, lat: &Lateral<S>) -> Trail<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let dfz = b.dfz;
        let gz = if mf6 { b.gs } else { b.gs.scale(c.lgaz) };
        let sht = k(c.qhz1) + dfz.scale(c.qhz2) + (k(c.qhz3) + dfz.scale(c.qhz4)) * gz;
        let kya_p = guard(lat.kya);
        let shf = lat.shy + lat.svy / kya_p;
        let bt = ((k(c.qbz1) + dfz.scale(c.qbz2) + dfz.sq().scale(c.qbz3))
            * (S::one() + gz.scale(c.qbz4) + gz.abs().scale(c.qbz5)))
        .scale(c.lky)
            / b.lmuy;
        let ct = k(c.qcz1);
        let r0 = c.unloaded_radius;
        let dpi_z = if mf6 { T::ONE - c.ppz1 * b.dpi } else { T::ONE };
        let dt = ((b.fz * (k(c.qdz1) + dfz.scale(c.qdz2))).scale(dpi_z)
            * (S::one() + gz.scale(c.qdz3) + gz.sq().scale(c.qdz4)))
        .scale(r0 / b.fz0p.val())
        .scale(c.ltr);
        let br = k(c.qbz9 * c.lky) / b.lmuy + lat.by.scale(c.qbz10) * lat.cy;
        let dr0 = if mf6 {
            (b.fz.scale(r0)
                * ((k(c.qdz6) + dfz.scale(c.qdz7)).scale(c.lres)
                    + (((k(c.qdz8) + dfz.scale(c.qdz9)).scale(T::ONE + c.ppz2 * b.dpi)
                        + (k(c.qdz10) + dfz.scale(c.qdz11)) * b.gs.abs())
                        * b.gs)
                        .scale(c.lkzc))
                * b.lmuy)
                .scale(b.sgn_vcx)
        } else {
            b.fz.scale(r0)
                * ((k(c.qdz6) + dfz.scale(c.qdz7)).scale(c.lres)
                    + (k(c.qdz8) + dfz.scale(c.qdz9)) * gz)
                * b.lmuy
        };
        let et_a = k(c.qez1) + dfz.scale(c.qez2) + dfz.sq().scale(c.qez3);
        let et_q = (k(c.qez4) + gz.scale(c.qez5)).scale(T::of(core::f64::consts::FRAC_2_PI));
        Trail { gz, sht, kya_p, shf, bt, ct, dt, br, dr0, et_a, et_q, r0: k(r0) }
    }

    fn basic<S: Real<Prim = T>>(&self, inp: &TireInput<S>) -> Basic<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let fz0p = k(c.fnomin * c.lfzo);
        let dfz = (inp.fz - fz0p) / fz0p;
        let dpi =
            if mf6 && c.nompres > T::ZERO { (c.inflpres - c.nompres) / c.nompres } else { T::ZERO };
        let gs = if mf6 { inp.gamma.sin() } else { inp.gamma };
        // lambda*_mu = LMU / (1 + LMUV Vs / V0) with the slip speed Vs = |Vcx| sqrt(k^2 + a*^2).
        let (lmux, lmuy) = if c.lmuv != T::ZERO && c.longvl > T::ZERO {
            let vs = inp.vcx.abs() * (inp.kappa.sq() + inp.tan_alpha.sq()).sqrt();
            let den = S::one() + vs.scale(c.lmuv) / k(c.longvl);
            (k(c.lmux) / den, k(c.lmuy) / den)
        } else {
            (k(c.lmux), k(c.lmuy))
        };
        let cos_a = S::one() / (S::one() + inp.tan_alpha.sq()).sqrt();
        let v = inp.vcx.abs().val();
        let low = if c.vxlow > T::ZERO && v < c.vxlow {
            let x = inp.vcx.abs().scale(T::pi() / c.vxlow);
            (S::one() - x.cos()).scale(T::of(0.5))
        } else {
            S::one()
        };
        let sgn_vcx = inp.vcx.sgn().val();
        Basic { fz: inp.fz, fz0p, dfz, dpi, gs, lmuy, lmux, cos_a, low, sgn_vcx }
    }

    /// Pure longitudinal force `Fx0` (4.E9-4.E18) and the slip stiffness `Kxk`.
    fn fx0<S: Real<Prim = T>>(&self, b: &Basic<S>, kappa: S) -> (S, S) {
        let l = self.fx0_coeffs(b, kappa);
        (mf_sin(l.bx, l.cx, l.dx, l.ex, l.kx) + l.svx, l.kxk)
    }

    /// The coefficients of `Fx0` (4.E10-4.E18); only `kx` and the sign in `Ex` depend on the
    /// slip.
    fn fx0_coeffs<S: Real<Prim = T>>(&self, b: &Basic<S>, kappa: S) -> Longitudinal<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let (dfz, dpi) = (b.dfz, b.dpi);
        let (gx, pres_mu, pres_k) = if mf6 {
            (
                b.gs,
                T::ONE + c.ppx3 * dpi + c.ppx4 * (dpi * dpi),
                T::ONE + c.ppx1 * dpi + c.ppx2 * (dpi * dpi),
            )
        } else {
            (b.gs.scale(c.lgax), T::ONE, T::ONE)
        };
        let cx = c.pcx1 * c.lcx;
        let mux = (k(c.pdx1) + dfz.scale(c.pdx2)).scale(pres_mu)
            * (S::one() - gx.sq().scale(c.pdx3))
            * b.lmux;
        let dx = mux * b.fz;
        let kxk = (b.fz * (k(c.pkx1) + dfz.scale(c.pkx2)) * dfz.scale(c.pkx3).exp())
            .scale(pres_k)
            .scale(c.lkx);
        let bx = kxk / guard(dx.scale(cx));
        let shx = (k(c.phx1) + dfz.scale(c.phx2)).scale(c.lhx) * b.low;
        let svx = (b.fz * (k(c.pvx1) + dfz.scale(c.pvx2))).scale(c.lvx) * b.lmux * b.low;
        let kx = kappa + shx;
        let ex = clip_e(
            (k(c.pex1) + dfz.scale(c.pex2) + dfz.sq().scale(c.pex3))
                .scale(T::ONE - c.pex4 * kx.sgn().val())
                .scale(c.lex),
        );
        Longitudinal { bx, cx: k(cx), dx, ex, kx, svx, kxk }
    }

    /// Pure lateral force `Fy0` with camber `gs`, and its coefficients.
    fn fy0<S: Real<Prim = T>>(&self, b: &Basic<S>, tan_alpha: S, gs: S) -> (S, Lateral<S>) {
        let l = self.fy0_coeffs(b, tan_alpha, gs);
        (mf_sin(l.by, l.cy, l.dy, l.ey, l.ay) + l.svy, l)
    }

    /// The coefficients of `Fy0` with camber `gs` (MF 6.x: 4.E19-4.E30; MF 5.2: Pacejka 2006
    /// 4.E19-4.E30 with `PKY4 = 2`, `PHY3`, and the `PVY3/4` camber shift); only `ay` and the
    /// sign in `Ey` depend on the slip.
    fn fy0_coeffs<S: Real<Prim = T>>(&self, b: &Basic<S>, tan_alpha: S, gs: S) -> Lateral<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let (dfz, dpi, fz0p) = (b.dfz, b.dpi, b.fz0p.val());
        let cy = c.pcy1 * c.lcy;
        // `gcam`: the camber the curvature factor sees (MF 6.x `gamma*`, MF 5.2 `gamma_y`).
        let (kya, shy, svy, muy, gcam) = if self.version == MfVersion::Mf6x {
            let den = (k(c.pky2) + gs.sq().scale(c.pky5)).scale(T::ONE + c.ppy2 * dpi);
            let kya = ((S::one() - gs.abs().scale(c.pky3))
                .scale(c.pky1 * fz0p * (T::ONE + c.ppy1 * dpi))
                * ((b.fz / b.fz0p) / den).atan().scale(c.pky4).sin())
            .scale(c.lky);
            let svyg = (b.fz * (k(c.pvy3) + dfz.scale(c.pvy4)) * gs).scale(c.lkyc) * b.lmuy * b.low;
            let kyg0 =
                (b.fz * (k(c.pky6) + dfz.scale(c.pky7))).scale(T::ONE + c.ppy5 * dpi).scale(c.lkyc);
            let shy = (k(c.phy1) + dfz.scale(c.phy2)).scale(c.lhy) * b.low
                + (kyg0 * gs - svyg) / guard(kya);
            let svy = (b.fz * (k(c.pvy1) + dfz.scale(c.pvy2))).scale(c.lvy) * b.lmuy * b.low + svyg;
            let muy = (k(c.pdy1) + dfz.scale(c.pdy2))
                .scale(T::ONE + c.ppy3 * dpi + c.ppy4 * (dpi * dpi))
                * (S::one() - gs.sq().scale(c.pdy3))
                * b.lmuy;
            (kya, shy, svy, muy, gs)
        } else {
            let gy = gs.scale(c.lgay);
            let kya =
                ((b.fz / k(c.pky2 * fz0p)).atan().scale(T::of(2.0)).sin().scale(c.pky1 * fz0p)
                    * (S::one() - gy.abs().scale(c.pky3)))
                .scale(c.lky);
            let shy = (k(c.phy1) + dfz.scale(c.phy2)).scale(c.lhy) * b.low + gy.scale(c.phy3);
            let svy = b.fz
                * ((k(c.pvy1) + dfz.scale(c.pvy2)).scale(c.lvy)
                    + (k(c.pvy3) + dfz.scale(c.pvy4)) * gy)
                * b.lmuy
                * b.low;
            let muy = (k(c.pdy1) + dfz.scale(c.pdy2)) * (S::one() - gy.sq().scale(c.pdy3)) * b.lmuy;
            (kya, shy, svy, muy, gy)
        };
        let ay = tan_alpha + shy;
        // Ey (4.E24): (PEY1 + PEY2 dfz)(1 + PEY5 g*^2 - (PEY3 + PEY4 g*) sgn(ay)) LEY
        let pey5_term =
            if self.version == MfVersion::Mf6x { gcam.sq().scale(c.pey5) } else { S::zero() };
        let ey = clip_e(
            ((k(c.pey1) + dfz.scale(c.pey2))
                * (S::one() + pey5_term - (k(c.pey3) + gcam.scale(c.pey4)).scale(ay.sgn().val())))
            .scale(c.ley),
        );
        let dy = muy * b.fz;
        let by = kya / guard(dy.scale(cy));
        let cy = k(cy);
        Lateral { kya, shy, svy, by, cy, dy, ey, ay, muy }
    }
}

impl<T: Float> MagicFormula<T> {
    /// The cornering stiffness `K_ya = dFy / d(tan alpha)` at zero slip and camber and load
    /// `fz` [N per unit slip] (Pacejka 2012 4.E25; MF 5.2: 2006 4.E25 with `PKY4 = 2`), with
    /// the sign of the `.tir` fit (negative for `PKY1 < 0`). The tyre's lateral relaxation
    /// length is `|K_ya| / C_y` with `C_y` the `.tir`'s `LATERAL_STIFFNESS` (Pacejka 2012
    /// sec. 7.2). Generic over the scalar, so the vehicle model differentiates it: a function
    /// of the load alone, differentiated in one local direction `d / d Fz` and chained back
    /// into the caller's ([`Real::seed_local`]; the value bit for bit as a plain evaluation).
    pub fn cornering_stiffness<S: Real<Prim = T>>(&self, fz: S) -> S {
        let v = [fz];
        let l = S::seed_local(&v);
        S::chain_local(self.cornering_stiffness_direct(l[0]), &v)
    }

    /// The longitudinal slip stiffness `K_xk` at zero camber and load `fz` [N per unit slip]:
    /// the slope of the pure-slip `Fx0` at the centre of its curve (`kappa = -SHx`; Pacejka 2012
    /// 4.E15, with MF 6.x's inflation-pressure factor). The tyre's longitudinal relaxation
    /// length is `|K_xk| / C_x` with `C_x` the `.tir`'s `LONGITUDINAL_STIFFNESS` (Pacejka 2012
    /// sec. 7.2). Values only: the estimator uses it outside its Jacobians
    /// ([`crate::vehicle::FourDof::relax_longitudinal`]).
    pub fn slip_stiffness(&self, fz: T) -> T {
        // Above VXLOW (no low-speed reduction), so the value is the tyre's own.
        let vcx = Real::abs(self.coeffs.vxlow) + T::ONE;
        let inp = TireInput { kappa: T::ZERO, tan_alpha: T::ZERO, gamma: T::ZERO, fz, vcx };
        let b = self.basic(&inp);
        self.fx0_coeffs(&b, T::ZERO).kxk
    }

    /// Whether the tyre defines an effective rolling radius ([`Self::effective_rolling_radius`]):
    /// `Q_RE0`, `UNLOADED_RADIUS` and `VERTICAL_STIFFNESS` (at the inflation pressure) all
    /// positive.
    pub fn has_effective_rolling_radius(&self) -> bool {
        let c = &self.coeffs;
        c.q_re0 > T::ZERO && c.unloaded_radius > T::ZERO && self.vertical_stiffness() > T::ZERO
    }

    /// The vertical stiffness at the inflation pressure `Cz = VERTICAL_STIFFNESS (1 + PFZ1
    /// dpi)` [N/m] (MF 6.2, Pacejka 2012 A3.4 with the pressure term of Besselink et al. 2010;
    /// MF 5.2: `VERTICAL_STIFFNESS`).
    fn vertical_stiffness(&self) -> T {
        let c = &self.coeffs;
        let mf6 = self.version == MfVersion::Mf6x;
        let dpi =
            if mf6 && c.nompres > T::ZERO { (c.inflpres - c.nompres) / c.nompres } else { T::ZERO };
        c.vertical_stiffness * (T::ONE + c.pfz1 * dpi)
    }

    /// The effective rolling radius `Re` [m] at wheel load `fz` [N] and spin speed `omega`
    /// [rad/s]: the radius whose `Re omega` is the speed of a free-rolling wheel, the one the
    /// longitudinal slip `kappa = (Re omega - Vcx) / |Vcx|` is defined with. Pacejka 2012
    /// (A3.1) free radius `R_omega = R0 (Q_RE0 + Q_V1 (R0 omega / V0)^2)` and (A3.6)
    /// `Re = R_omega - (Fz0 / Cz) (FREFF Fz / Fz0 + DREFF atan(BREFF Fz / Fz0))`, with `Fz0 =
    /// FNOMIN`, `V0 = LONGVL` and the deflection taken as `Fz / Cz` (the linear vertical
    /// stiffness at the inflation pressure). A negative load is taken as zero (a lifted
    /// wheel rolls at its free radius). Generic over the scalar: the value and its two
    /// partial derivatives by hand ([`Real::chain_grad`]), checked against finite
    /// differences in the tests. Meaningful when [`Self::has_effective_rolling_radius`].
    ///
    /// The thesis tyre at the unladen van's static load (5396 N, at rest): 0.33991 m, 2.9 %
    /// below its `UNLOADED_RADIUS` of 0.35.
    pub fn effective_rolling_radius<S: Real<Prim = T>>(&self, fz: S, omega: S) -> S {
        let (re, grad) = self.effective_rolling_radius_grad(fz.val(), omega.val());
        S::chain_grad(re, &grad, &[fz, omega])
    }

    /// The spin [rad/s] at which a wheel under load `fz` [N] rolls freely at ground speed `v`
    /// [m/s]: `omega Re(fz, omega) = v` ([`Self::effective_rolling_radius`]), by fixed-point
    /// iteration from `omega = v / Re(fz, 0)` (the speed term of `Re` is small: four passes
    /// reach 1e-12 relative).
    pub fn free_rolling_spin(&self, fz: T, v: T) -> T {
        let mut omega = v / self.effective_rolling_radius(fz, T::ZERO);
        for _ in 0..4 {
            omega = v / self.effective_rolling_radius(fz, omega);
        }
        omega
    }

    /// [`Self::effective_rolling_radius`]'s value and its derivatives `[d/d fz, d/d omega]`.
    fn effective_rolling_radius_grad(&self, fz: T, omega: T) -> (T, [T; 2]) {
        let c = &self.coeffs;
        let r0 = c.unloaded_radius;
        // (A3.1): the free radius grows with the square of the circumferential speed.
        let (speed_term, d_omega) = if c.longvl > T::ZERO {
            let w = r0 / c.longvl;
            (c.q_v1 * (w * omega) * (w * omega), T::of(2.0) * c.q_v1 * w * w * omega * r0)
        } else {
            (T::ZERO, T::ZERO)
        };
        let r_omega = r0 * (c.q_re0 + speed_term);
        let cz = self.vertical_stiffness();
        let fz0 = c.fnomin;
        if !(cz > T::ZERO) || !(fz0 > T::ZERO) {
            return (r_omega, [T::ZERO, d_omega]);
        }
        let loaded = fz > T::ZERO;
        let x = if loaded { fz / fz0 } else { T::ZERO };
        let bx = c.breff * x;
        // (A3.6) with the normalised deflection `rho / rho_Fz0 = Fz / Fz0`.
        let re = r_omega - (fz0 / cz) * (c.freff * x + c.dreff * Real::atan(bx));
        let d_fz =
            if loaded { -(c.freff + c.dreff * c.breff / (T::ONE + bx * bx)) / cz } else { T::ZERO };
        (re, [d_fz, d_omega])
    }

    /// [`Self::cornering_stiffness`] in the scalar's own directions.
    fn cornering_stiffness_direct<S: Real<Prim = T>>(&self, fz: S) -> S {
        // Above VXLOW (no low-speed reduction), so the value is the tyre's own.
        let vcx = S::cst(Real::abs(self.coeffs.vxlow) + T::ONE);
        let inp = TireInput { kappa: S::zero(), tan_alpha: S::zero(), gamma: S::zero(), fz, vcx };
        let b = self.basic(&inp);
        self.fy0_coeffs(&b, S::zero(), S::zero()).kya
    }
}
