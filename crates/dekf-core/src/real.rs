//! The scalar abstraction every model in dekf is written against.
//!
//! The tyre, the vehicle model and the integrators are written once, generic over [`Real`].
//! Two kinds of types implement it:
//!
//! - the primitive floats `f32` and `f64` (the [`Float`] trait): plain evaluation, and the
//!   scalar of the filters' matrices;
//! - [`Dual<T, N>`](crate::dual::Dual): a forward-mode automatic-differentiation number
//!   carrying `N` partial derivatives, which turns the same model code into its exact
//!   Jacobians (no finite differences in the product).
//!
//! All transcendental functions go through the `libm` crate, so `std` and `no_std` builds,
//! and every target, compute bit-identical results.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number the models can be evaluated in: a primitive float or a dual number.
///
/// Branching on a value (`if x > 0`) must use [`Real::val`]: a dual number compares by its
/// value, and its derivative follows the branch taken.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The primitive float underneath (`f32` or `f64`).
    type Prim: Float;
    /// The number of derivative directions carried (0 for a plain float).
    const DIRECTIONS: usize;

    /// A constant (zero derivative).
    fn cst(x: Self::Prim) -> Self;
    /// The value (for a dual number: its real part).
    fn val(self) -> Self::Prim;
    /// A literal, rounded to the primitive type.
    #[inline]
    fn lit(x: f64) -> Self {
        Self::cst(Self::Prim::of(x))
    }
    /// Zero.
    #[inline]
    fn zero() -> Self {
        Self::lit(0.0)
    }
    /// One.
    #[inline]
    fn one() -> Self {
        Self::lit(1.0)
    }
    /// Multiplication by a primitive constant (cheaper than by a constant `Self`).
    fn scale(self, k: Self::Prim) -> Self;

    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine together (one range reduction; bit-identical to `sin`, `cos`).
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Tangent.
    fn tan(self) -> Self;
    /// Arc tangent, in `(-pi/2, pi/2)`.
    fn atan(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Square root. For a dual number at exactly zero the derivative is taken as zero
    /// (a subgradient), so a model never returns NaN there.
    fn sqrt(self) -> Self;
    /// Absolute value (derivative: the sign).
    fn abs(self) -> Self;
    /// The sign: `-1`, `0` or `1` (as Pacejka's `sgn`, zero at zero), with zero derivative.
    #[inline]
    fn sgn(self) -> Self {
        let v = self.val();
        if v > Self::Prim::ZERO {
            Self::one()
        } else if v < Self::Prim::ZERO {
            -Self::one()
        } else {
            Self::zero()
        }
    }
    /// `self * self`.
    #[inline]
    fn sq(self) -> Self {
        self * self
    }
    /// Whether the value and, for a dual number, every derivative are finite.
    fn is_finite_all(self) -> bool;
    /// The smaller of two numbers, by value (the derivative of the chosen one).
    #[inline]
    fn min_val(self, other: Self) -> Self {
        if other.val() < self.val() {
            other
        } else {
            self
        }
    }
    /// The larger of two numbers, by value (the derivative of the chosen one).
    #[inline]
    fn max_val(self, other: Self) -> Self {
        if other.val() > self.val() {
            other
        } else {
            self
        }
    }

    /// The scalar of a *local* derivative with `K` directions: `Dual<Prim, K>` for a dual
    /// number, the primitive itself for a plain float.
    ///
    /// A costly function of few inputs inside a model differentiated in many directions (the
    /// tyre: 4 inputs, inside a model seeded with 15 directions) is cheaper evaluated on `K`
    /// local directions and mapped back by the chain rule: [`Real::seed_local`], evaluate,
    /// [`Real::chain_local`]. For a plain float both steps are the identity.
    type Local<const K: usize>: Real<Prim = Self::Prim>;
    /// The inputs `v` as `K` independent local variables (their values, seeded `0..K`).
    fn seed_local<const K: usize>(v: &[Self; K]) -> [Self::Local<K>; K];
    /// The chain rule back from local to global directions: value `out`, derivative
    /// `sum_k d out / d v_k * d v_k`, where `v` are the inputs given to [`Real::seed_local`].
    fn chain_local<const K: usize>(out: Self::Local<K>, v: &[Self; K]) -> Self;
    /// The chain rule from an explicit local gradient: value `val`, derivative
    /// `sum_k grad[k] * d v_k` (as [`Real::chain_local`] with `out` given by its value and
    /// partial derivatives, e.g. hand-derived ones). For a plain float: `val`.
    fn chain_grad<const K: usize>(val: Self::Prim, grad: &[Self::Prim; K], v: &[Self; K]) -> Self;
    /// Whether every derivative is zero (always true for a plain float).
    fn is_constant(self) -> bool;
}

/// An angle [rad] wrapped into `(-pi, pi]` (the truth simulator's headings, the IMU
/// mounting's angle differences).
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut r = a % two_pi;
    if r > core::f64::consts::PI {
        r -= two_pi;
    } else if r <= -core::f64::consts::PI {
        r += two_pi;
    }
    r
}

/// A primitive float: `f32` or `f64`. The scalar of the filters' matrices.
pub trait Float: Real<Prim = Self> + PartialOrd + Default + nalgebra::RealField + Copy {
    /// `0`.
    const ZERO: Self;
    /// `1`.
    const ONE: Self;
    /// Machine epsilon.
    const EPS: Self;
    /// Conversion from `f64` (rounding for `f32`).
    fn of(x: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn as_f64(self) -> f64;
    /// Whether the value is NaN.
    fn is_nan(self) -> bool;
}

macro_rules! impl_float {
    ($t:ty, $sin:path, $cos:path, $sincos:path, $tan:path, $atan:path, $atan2:path, $exp:path, $sqrt:path, $fabs:path) => {
        impl Real for $t {
            type Prim = $t;
            const DIRECTIONS: usize = 0;
            type Local<const K: usize> = $t;
            #[inline(always)]
            fn seed_local<const K: usize>(v: &[Self; K]) -> [Self; K] {
                *v
            }
            #[inline(always)]
            fn chain_local<const K: usize>(out: Self, _v: &[Self; K]) -> Self {
                out
            }
            #[inline(always)]
            fn chain_grad<const K: usize>(val: $t, _grad: &[$t; K], _v: &[Self; K]) -> Self {
                val
            }
            #[inline(always)]
            fn is_constant(self) -> bool {
                true
            }
            #[inline(always)]
            fn cst(x: $t) -> Self {
                x
            }
            #[inline(always)]
            fn val(self) -> $t {
                self
            }
            #[inline(always)]
            fn scale(self, k: $t) -> Self {
                self * k
            }
            #[inline(always)]
            fn sin(self) -> Self {
                $sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                $sincos(self)
            }
            #[inline(always)]
            fn tan(self) -> Self {
                $tan(self)
            }
            #[inline(always)]
            fn atan(self) -> Self {
                $atan(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $fabs(self)
            }
            #[inline(always)]
            fn is_finite_all(self) -> bool {
                <$t>::is_finite(self)
            }
        }

        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const EPS: Self = <$t>::EPSILON;
            #[inline(always)]
            #[allow(clippy::cast_possible_truncation, trivial_numeric_casts)]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            #[allow(trivial_numeric_casts, clippy::cast_lossless)]
            fn as_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
        }
    };
}

impl_float!(
    f64,
    libm::sin,
    libm::cos,
    libm::sincos,
    libm::tan,
    libm::atan,
    libm::atan2,
    libm::exp,
    libm::sqrt,
    libm::fabs
);
impl_float!(
    f32,
    libm::sinf,
    libm::cosf,
    libm::sincosf,
    libm::tanf,
    libm::atanf,
    libm::atan2f,
    libm::expf,
    libm::sqrtf,
    libm::fabsf
);

/// `cast::<U>()` for a struct of settings or parameters: the same data in the float type `U`
/// (`f64 -> f32` rounds to nearest, `f32 -> f64` is exact), each field by its kind: `floats`
/// (`T`), `arrays` (`[T; N]`), `copied` (no float in it), `nested` (a type with its own
/// `cast`), `optional` (an `Option` of such a type), `optional_arrays` (`Option<[T; N]>`),
/// `optional_floats` (`Option<T>`). `arrays` takes nalgebra's fixed vectors and matrices too.
/// Every field must be named: a field added to the struct and not here is a compile error in
/// the struct literal.
macro_rules! impl_cast {
    (
        $ty:ident {
            floats: [$($f:ident),* $(,)?],
            arrays: [$($a:ident),* $(,)?],
            copied: [$($c:ident),* $(,)?],
            nested: [$($n:ident),* $(,)?],
            optional: [$($o:ident),* $(,)?]
            $(, optional_arrays: [$($oa:ident),* $(,)?])?
            $(, optional_floats: [$($of:ident),* $(,)?])? $(,)?
        }
    ) => {
        impl<T: $crate::real::Float> $ty<T> {
            /// The same data in another float type (`f64 -> f32` rounds to nearest).
            pub fn cast<U: $crate::real::Float>(&self) -> $ty<U> {
                $ty {
                    $($f: U::of(self.$f.as_f64()),)*
                    $($a: self.$a.map(|v| U::of(v.as_f64())),)*
                    $($c: self.$c,)*
                    $($n: self.$n.cast(),)*
                    $($o: self.$o.as_ref().map(|v| v.cast()),)*
                    $($($oa: self.$oa.map(|a| a.map(|v| U::of(v.as_f64()))),)*)?
                    $($($of: self.$of.map(|v| U::of(v.as_f64())),)*)?
                }
            }
        }
    };
}
pub(crate) use impl_cast;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_takes_angles_into_the_half_open_circle() {
        use core::f64::consts::PI;
        assert!((wrap_angle(2.0 * PI + 0.1) - 0.1).abs() < 1e-12);
        assert!((wrap_angle(-PI - 0.1) - (PI - 0.1)).abs() < 1e-12);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.3), 0.3);
    }

    #[test]
    fn sgn_is_zero_at_zero_and_signed_elsewhere() {
        assert_eq!(Real::sgn(0.0_f64), 0.0);
        assert_eq!(Real::sgn(-0.0_f64), 0.0);
        assert_eq!(Real::sgn(2.5_f64), 1.0);
        assert_eq!(Real::sgn(-1e-300_f64), -1.0);
        assert_eq!(Real::sgn(-3.0_f32), -1.0);
    }

    #[test]
    fn libm_functions_match_std_to_rounding() {
        for &x in &[-2.0_f64, -0.3, 0.0, 0.7, 1.9] {
            assert!((Real::sin(x) - x.sin()).abs() <= 1e-15);
            // sin_cos is the same computation as sin and cos, bit for bit.
            assert_eq!(Real::sin_cos(x), (Real::sin(x), Real::cos(x)));
            assert!((Real::atan(x) - x.atan()).abs() <= 1e-15);
            assert!((Real::exp(x) - x.exp()).abs() <= 1e-14 * x.exp());
        }
        assert_eq!(<f32 as Real>::lit(0.1), 0.1_f32);
        for &x in &[-2.0_f32, -0.3, 0.0, 0.7, 1.9] {
            assert_eq!(Real::sin_cos(x), (Real::sin(x), Real::cos(x)));
        }
    }
}
