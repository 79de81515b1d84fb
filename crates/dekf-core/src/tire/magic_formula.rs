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

/// The magic formula `D sin(C atan(B x - E (B x - atan(B x))))` (4.E17 form, NOTES item 12).
#[inline]
fn mf_sin<S: Real>(b: S, c: S, d: S, e: S, x: S) -> S {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// `cos(C atan(B x - E (B x - atan(B x))))`, the combined-slip weighting shape (4.E54).
#[inline]
fn mf_cos<S: Real>(b: S, c: S, e: S, x: S) -> S {
    let bx = b * x;
    (c * (bx - e * (bx - bx.atan())).atan()).cos()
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

/// Clips a curvature factor to `E <= 1` (4.E14, 4.E24).
#[inline]
fn clip_e<S: Real>(e: S) -> S {
    e.min_val(S::one())
}

/// Which outputs of a pure-slip evaluation are wanted ([`MagicFormula::eval`]'s split).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Parts {
    All,
    /// `Fx` only.
    Longitudinal,
    /// `Fy` and `Mz` only.
    Lateral,
}

/// Quantities shared between the force and moment equations of one evaluation.
#[derive(Clone, Copy, Debug)]
struct Basic<S> {
    fz: S,
    fz0p: S,
    dfz: S,
    dpi: S,
    /// `gamma*` (MF 6.x: `sin(gamma)`), or `gamma` (MF 5.2).
    gs: S,
    /// `lambda*_mu y` and `lambda*_mu x`.
    lmuy: S,
    lmux: S,
    /// `cos'(alpha) = Vcx / Vc`, here `1 / sqrt(1 + alpha*^2)`.
    cos_a: S,
    /// Low-speed reduction of the shifts and the residual torque, in `[0, 1]`.
    low: S,
}

/// Intermediate results of the pure lateral force, needed by `Mz` and by combined slip.
#[derive(Clone, Copy, Debug)]
struct Lateral<S> {
    fy0: S,
    kya: S,
    shy: S,
    svy: S,
    by: S,
    cy: S,
    muy: S,
}

impl<T: Float> MagicFormula<T> {
    /// Evaluates `Fx, Fy, Mz` at one operating point.
    ///
    /// Generic over the input scalar: plain floats, or dual numbers for exact derivatives.
    /// For dual numbers the tyre is differentiated locally, in its own inputs, and the result
    /// is mapped into the caller's directions by the chain rule ([`Real::seed_local`]): the
    /// same derivatives as [`Self::eval_direct`] to rounding, at a fraction of the cost when
    /// the caller carries many directions (the vehicle model carries 15). The local
    /// directions:
    /// - `kappa`, `tan_alpha`, `Fz`, `Vcx` in combined slip, and in pure slip where the
    ///   forces depend on the speed;
    /// - in pure slip where nothing depends on the speed ([`Self::speed_free`]: above `VXLOW`
    ///   and without the slip-speed friction decay `LMUV`, so the `Vcx` derivatives are zero),
    ///   `Fx0` in `(kappa, Fz)` and, separately, `Fy0` and `Mz0` in `(tan_alpha, Fz)` (pure
    ///   slip does not couple them). This halves the tyre's derivative work in the default
    ///   configuration.
    ///
    /// A camber input that carries derivatives takes the direct path.
    #[inline]
    pub fn eval<S: Real<Prim = T>>(&self, inp: &TireInput<S>, mode: SlipMode) -> TireForces<S> {
        // Plain floats carry no derivatives; a differentiated camber takes the direct path.
        if S::DIRECTIONS == 0 || !inp.gamma.is_constant() {
            return self.eval_direct(inp, mode);
        }
        if mode == SlipMode::Combined || !self.speed_free(inp.vcx.val()) {
            let gamma = <S::Local<4> as Real>::cst(inp.gamma.val());
            let v = [inp.kappa, inp.tan_alpha, inp.fz, inp.vcx];
            let l = S::seed_local(&v);
            let local = TireInput { kappa: l[0], tan_alpha: l[1], gamma, fz: l[2], vcx: l[3] };
            let f = self.eval_direct(&local, mode);
            return TireForces {
                fx: S::chain_local(f.fx, &v),
                fy: S::chain_local(f.fy, &v),
                mz: S::chain_local(f.mz, &v),
            };
        }
        // Pure slip above VXLOW: Fx0 in (kappa, Fz), Fy0 and Mz0 in (tan_alpha, Fz).
        type L<S> = <S as Real>::Local<2>;
        let cst = |x: &S| <L<S> as Real>::cst(x.val());
        let (vcx, gamma) = (cst(&inp.vcx), cst(&inp.gamma));
        let v = [inp.kappa, inp.fz];
        let l = S::seed_local(&v);
        let local = TireInput { kappa: l[0], tan_alpha: cst(&inp.tan_alpha), gamma, fz: l[1], vcx };
        let fx = S::chain_local(self.eval_parts::<_, false>(&local, Parts::Longitudinal).fx, &v);
        let v = [inp.tan_alpha, inp.fz];
        let l = S::seed_local(&v);
        let local = TireInput { kappa: cst(&inp.kappa), tan_alpha: l[0], gamma, fz: l[1], vcx };
        let f = self.eval_parts::<_, false>(&local, Parts::Lateral);
        TireForces { fx, fy: S::chain_local(f.fy, &v), mz: S::chain_local(f.mz, &v) }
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
        match mode {
            SlipMode::Pure => self.eval_parts::<_, false>(inp, Parts::All),
            SlipMode::Combined => self.eval_parts::<_, true>(inp, Parts::All),
        }
    }

    /// [`Self::eval_direct`] in pure (`COMBINED = false`) or combined slip; in pure slip
    /// optionally only `Fx` or only `Fy, Mz` (the others zero). Combined slip always evaluates
    /// everything. The mode is a constant so that a pure-only caller (the split of
    /// [`Self::eval`]) compiles no combined-slip code.
    fn eval_parts<S: Real<Prim = T>, const COMBINED: bool>(
        &self,
        inp: &TireInput<S>,
        parts: Parts,
    ) -> TireForces<S> {
        let mode = if COMBINED { SlipMode::Combined } else { SlipMode::Pure };
        // A lifted wheel (and a NaN load) carries no force.
        if inp.fz.val().partial_cmp(&T::ZERO) != Some(core::cmp::Ordering::Greater) {
            return TireForces { fx: S::zero(), fy: S::zero(), mz: S::zero() };
        }
        let b = self.basic(inp);
        if mode == SlipMode::Pure && parts == Parts::Longitudinal {
            return TireForces { fx: self.fx0(&b, inp.kappa).0, fy: S::zero(), mz: S::zero() };
        }
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let (fx0, kxk) = if mode == SlipMode::Pure && parts == Parts::Lateral {
            (S::zero(), S::zero())
        } else {
            self.fx0(&b, inp.kappa)
        };
        let lat = self.fy0(&b, inp.tan_alpha, b.gs);
        // Pneumatic trail and residual torque shares (4.E31-4.E49).
        let mf6 = self.version == MfVersion::Mf6x;
        // The camber of the aligning torque: MF 6.x `gamma*`, MF 5.2 `gamma_z = gamma LGAZ`.
        let gz = if mf6 { b.gs } else { b.gs * k(c.lgaz) };
        let sht = k(c.qhz1) + k(c.qhz2) * b.dfz + (k(c.qhz3) + k(c.qhz4) * b.dfz) * gz;
        let at = inp.tan_alpha + sht;
        let kya_p = guard(lat.kya);
        let shf = lat.shy + lat.svy / kya_p;
        let ar = inp.tan_alpha + shf;
        let bt = (k(c.qbz1) + k(c.qbz2) * b.dfz + k(c.qbz3) * b.dfz.sq())
            * (S::one() + k(c.qbz4) * gz + k(c.qbz5) * gz.abs())
            * k(c.lky)
            / b.lmuy;
        let ct = k(c.qcz1);
        let r0 = k(c.unloaded_radius);
        let dpi_z = if mf6 { S::one() - k(c.ppz1) * b.dpi } else { S::one() };
        let dt = b.fz
            * (k(c.qdz1) + k(c.qdz2) * b.dfz)
            * dpi_z
            * (S::one() + k(c.qdz3) * gz + k(c.qdz4) * gz.sq())
            * (r0 / b.fz0p)
            * k(c.ltr);
        let br = k(c.qbz9) * k(c.lky) / b.lmuy + k(c.qbz10) * lat.by * lat.cy;
        let dr = if mf6 {
            b.fz * r0
                * (((k(c.qdz6) + k(c.qdz7) * b.dfz) * k(c.lres))
                    + ((k(c.qdz8) + k(c.qdz9) * b.dfz) * (S::one() + k(c.ppz2) * b.dpi)
                        + (k(c.qdz10) + k(c.qdz11) * b.dfz) * b.gs.abs())
                        * b.gs
                        * k(c.lkzc))
                * b.lmuy
                * inp.vcx.sgn()
        } else {
            b.fz * r0
                * ((k(c.qdz6) + k(c.qdz7) * b.dfz) * k(c.lres)
                    + (k(c.qdz8) + k(c.qdz9) * b.dfz) * gz)
                * b.lmuy
        } * b.cos_a
            * b.low;
        // Et (4.E44) is the pure-slip trail's: its arctan keeps `alpha_t` also where the
        // trail is evaluated at the combined-slip `alpha_t,eq` (4.E73).
        let et = clip_e(
            (k(c.qez1) + k(c.qez2) * b.dfz + k(c.qez3) * b.dfz.sq())
                * (S::one()
                    + (k(c.qez4) + k(c.qez5) * gz)
                        * S::lit(core::f64::consts::FRAC_2_PI)
                        * (bt * ct * at).atan()),
        );
        // Trail as a function of the (equivalent) trail slip `a` (4.E33, 4.E73).
        let trail = |a: S| {
            let bta = bt * a;
            dt * (ct * (bta - et * (bta - bta.atan())).atan()).cos() * b.cos_a
        };
        // The lateral force the trail acts on: MF 6.x evaluates it at zero camber. The shortcut
        // needs `gamma*` to be zero with zero derivative: `Fy0(gamma = 0)` does not depend on
        // `gamma`, a dual camber seeded at 0 must not bring `dFy0/dgamma` in.
        let fy_trail_pure = if mf6 && b.gs != S::zero() {
            self.fy0(&b, inp.tan_alpha, S::zero()).fy0
        } else {
            lat.fy0
        };
        match mode {
            SlipMode::Pure => {
                let t0 = trail(at);
                let mzr0 = dr * (br * ar).atan().cos(); // Cr = 1 (4.E36)
                TireForces { fx: fx0, fy: lat.fy0, mz: -t0 * fy_trail_pure + mzr0 }
            }
            SlipMode::Combined => {
                // Fx (4.E50-4.E57)
                let bxa = (k(c.rbx1) + k(c.rbx3) * b.gs.sq())
                    * (k(c.rbx2) * inp.kappa).atan().cos()
                    * k(c.lxal);
                let cxa = k(c.rcx1);
                let exa = clip_e(k(c.rex1) + k(c.rex2) * b.dfz);
                let shxa = k(c.rhx1);
                let gxa = mf_cos(bxa, cxa, exa, inp.tan_alpha + shxa) / mf_cos(bxa, cxa, exa, shxa);
                let fx = gxa * fx0;
                // Fy (4.E58-4.E67)
                let gyk_at = |gs: S| {
                    let byk = (k(c.rby1) + k(c.rby4) * gs.sq())
                        * (k(c.rby2) * (inp.tan_alpha - k(c.rby3))).atan().cos()
                        * k(c.lyka);
                    let cyk = k(c.rcy1);
                    let eyk = clip_e(k(c.rey1) + k(c.rey2) * b.dfz);
                    let shyk = k(c.rhy1) + k(c.rhy2) * b.dfz;
                    mf_cos(byk, cyk, eyk, inp.kappa + shyk) / mf_cos(byk, cyk, eyk, shyk)
                };
                let gyk = gyk_at(b.gs);
                let dvyk = lat.muy
                    * b.fz
                    * (k(c.rvy1) + k(c.rvy2) * b.dfz + k(c.rvy3) * b.gs)
                    * (k(c.rvy4) * inp.tan_alpha).atan().cos();
                let svyk =
                    dvyk * (k(c.rvy5) * (k(c.rvy6) * inp.kappa).atan()).sin() * k(c.lvyka) * b.low;
                let fy = gyk * lat.fy0 + svyk;
                // Mz (4.E71-4.E78): equivalent slips, then trail, residual torque and Fx arm.
                let ratio = kxk / kya_p;
                let rk2 = ratio.sq() * inp.kappa.sq();
                let at_eq = (at.tan().sq() + rk2).sqrt().atan() * at.sgn();
                let ar_eq = (ar.tan().sq() + rk2).sqrt().atan() * ar.sgn();
                let t = trail(at_eq);
                let mzr = dr * (br * ar_eq).atan().cos();
                let s = r0
                    * (k(c.ssz1)
                        + k(c.ssz2) * (fy / b.fz0p)
                        + (k(c.ssz3) + k(c.ssz4) * b.dfz) * gz)
                    * k(c.ls);
                let fy_trail = if mf6 {
                    let gyk0 = if b.gs != S::zero() { gyk_at(S::zero()) } else { gyk };
                    gyk0 * fy_trail_pure
                } else {
                    fy - svyk
                };
                TireForces { fx, fy, mz: -t * fy_trail + mzr + s * fx }
            }
        }
    }

    fn basic<S: Real<Prim = T>>(&self, inp: &TireInput<S>) -> Basic<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let fz0p = k(c.fnomin * c.lfzo);
        let dfz = (inp.fz - fz0p) / fz0p;
        let dpi = if mf6 && c.nompres > T::ZERO {
            S::cst((c.inflpres - c.nompres) / c.nompres)
        } else {
            S::zero()
        };
        let gs = if mf6 { inp.gamma.sin() } else { inp.gamma };
        // lambda*_mu = LMU / (1 + LMUV Vs / V0) with the slip speed Vs = |Vcx| sqrt(k^2 + a*^2).
        let (lmux, lmuy) = if c.lmuv != T::ZERO && c.longvl > T::ZERO {
            let vs = inp.vcx.abs() * (inp.kappa.sq() + inp.tan_alpha.sq()).sqrt();
            let den = S::one() + k(c.lmuv) * vs / k(c.longvl);
            (k(c.lmux) / den, k(c.lmuy) / den)
        } else {
            (k(c.lmux), k(c.lmuy))
        };
        let cos_a = S::one() / (S::one() + inp.tan_alpha.sq()).sqrt();
        let v = inp.vcx.abs().val();
        let low = if c.vxlow > T::ZERO && v < c.vxlow {
            let x = inp.vcx.abs() * S::cst(T::pi() / c.vxlow);
            (S::one() - x.cos()).scale(T::of(0.5))
        } else {
            S::one()
        };
        Basic { fz: inp.fz, fz0p, dfz, dpi, gs, lmuy, lmux, cos_a, low }
    }

    /// Pure longitudinal force `Fx0` (4.E9-4.E18) and the slip stiffness `Kxk`.
    fn fx0<S: Real<Prim = T>>(&self, b: &Basic<S>, kappa: S) -> (S, S) {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let mf6 = self.version == MfVersion::Mf6x;
        let (gx, pres_mu, pres_k) = if mf6 {
            (
                b.gs,
                S::one() + k(c.ppx3) * b.dpi + k(c.ppx4) * b.dpi.sq(),
                S::one() + k(c.ppx1) * b.dpi + k(c.ppx2) * b.dpi.sq(),
            )
        } else {
            (b.gs * k(c.lgax), S::one(), S::one())
        };
        let cx = k(c.pcx1 * c.lcx);
        let mux =
            (k(c.pdx1) + k(c.pdx2) * b.dfz) * pres_mu * (S::one() - k(c.pdx3) * gx.sq()) * b.lmux;
        let dx = mux * b.fz;
        let kxk =
            b.fz * (k(c.pkx1) + k(c.pkx2) * b.dfz) * (k(c.pkx3) * b.dfz).exp() * pres_k * k(c.lkx);
        let bx = kxk / guard(cx * dx);
        let shx = (k(c.phx1) + k(c.phx2) * b.dfz) * k(c.lhx) * b.low;
        let svx = b.fz * (k(c.pvx1) + k(c.pvx2) * b.dfz) * k(c.lvx) * b.lmux * b.low;
        let kx = kappa + shx;
        let ex = clip_e(
            (k(c.pex1) + k(c.pex2) * b.dfz + k(c.pex3) * b.dfz.sq())
                * (S::one() - k(c.pex4) * kx.sgn())
                * k(c.lex),
        );
        (mf_sin(bx, cx, dx, ex, kx) + svx, kxk)
    }

    /// Pure lateral force `Fy0` with camber `gs` (MF 6.x: 4.E19-4.E30; MF 5.2: Pacejka 2006
    /// 4.E19-4.E30 with `PKY4 = 2`, `PHY3`, and the `PVY3/4` camber shift).
    fn fy0<S: Real<Prim = T>>(&self, b: &Basic<S>, tan_alpha: S, gs: S) -> Lateral<S> {
        let c = &self.coeffs;
        let k = |x: T| S::cst(x);
        let cy = k(c.pcy1 * c.lcy);
        // `gcam`: the camber the curvature factor sees (MF 6.x `gamma*`, MF 5.2 `gamma_y`).
        let (kya, shy, svy, muy, gcam) = if self.version == MfVersion::Mf6x {
            let kya = k(c.pky1)
                * b.fz0p
                * (S::one() + k(c.ppy1) * b.dpi)
                * (S::one() - k(c.pky3) * gs.abs())
                * (k(c.pky4)
                    * ((b.fz / b.fz0p)
                        / ((k(c.pky2) + k(c.pky5) * gs.sq()) * (S::one() + k(c.ppy2) * b.dpi)))
                        .atan())
                .sin()
                * k(c.lky);
            let svyg = b.fz * (k(c.pvy3) + k(c.pvy4) * b.dfz) * gs * k(c.lkyc) * b.lmuy * b.low;
            let kyg0 =
                b.fz * (k(c.pky6) + k(c.pky7) * b.dfz) * (S::one() + k(c.ppy5) * b.dpi) * k(c.lkyc);
            let shy = (k(c.phy1) + k(c.phy2) * b.dfz) * k(c.lhy) * b.low
                + (kyg0 * gs - svyg) / guard(kya);
            let svy = b.fz * (k(c.pvy1) + k(c.pvy2) * b.dfz) * k(c.lvy) * b.lmuy * b.low + svyg;
            let muy = (k(c.pdy1) + k(c.pdy2) * b.dfz)
                * (S::one() + k(c.ppy3) * b.dpi + k(c.ppy4) * b.dpi.sq())
                * (S::one() - k(c.pdy3) * gs.sq())
                * b.lmuy;
            (kya, shy, svy, muy, gs)
        } else {
            let gy = gs * k(c.lgay);
            let kya = k(c.pky1)
                * b.fz0p
                * (S::lit(2.0) * (b.fz / (k(c.pky2) * b.fz0p)).atan()).sin()
                * (S::one() - k(c.pky3) * gy.abs())
                * k(c.lky);
            let shy = (k(c.phy1) + k(c.phy2) * b.dfz) * k(c.lhy) * b.low + k(c.phy3) * gy;
            let svy = b.fz
                * ((k(c.pvy1) + k(c.pvy2) * b.dfz) * k(c.lvy)
                    + (k(c.pvy3) + k(c.pvy4) * b.dfz) * gy)
                * b.lmuy
                * b.low;
            let muy = (k(c.pdy1) + k(c.pdy2) * b.dfz) * (S::one() - k(c.pdy3) * gy.sq()) * b.lmuy;
            (kya, shy, svy, muy, gy)
        };
        let ay = tan_alpha + shy;
        // Ey (4.E24): (PEY1 + PEY2 dfz)(1 + PEY5 g*^2 - (PEY3 + PEY4 g*) sgn(ay)) LEY
        let pey5_term =
            if self.version == MfVersion::Mf6x { k(c.pey5) * gcam.sq() } else { S::zero() };
        let ey = clip_e(
            (k(c.pey1) + k(c.pey2) * b.dfz)
                * (S::one() + pey5_term - (k(c.pey3) + k(c.pey4) * gcam) * ay.sgn())
                * k(c.ley),
        );
        let dy = muy * b.fz;
        let by = kya / guard(cy * dy);
        Lateral { fy0: mf_sin(by, cy, dy, ey, ay) + svy, kya, shy, svy, by, cy, muy }
    }
}

impl<T: Float> MagicFormula<T> {
    /// The cornering stiffness `K_ya = dFy / d(tan alpha)` at zero slip and camber and load
    /// `fz` [N per unit slip] (Pacejka 2012 4.E25; MF 5.2: 2006 4.E25 with `PKY4 = 2`), with
    /// the sign of the `.tir` fit (negative for `PKY1 < 0`). The tyre's lateral relaxation
    /// length is `|K_ya| / C_y` with `C_y` the `.tir`'s `LATERAL_STIFFNESS` (Pacejka 2012
    /// sec. 7.2). Generic over the scalar, so the vehicle model differentiates it.
    pub fn cornering_stiffness<S: Real<Prim = T>>(&self, fz: S) -> S {
        // Above VXLOW (no low-speed reduction), so the value is the tyre's own.
        let vcx = S::cst(Real::abs(self.coeffs.vxlow) + T::ONE);
        let inp = TireInput { kappa: S::zero(), tan_alpha: S::zero(), gamma: S::zero(), fz, vcx };
        let b = self.basic(&inp);
        self.fy0(&b, S::zero(), S::zero()).kya
    }
}
