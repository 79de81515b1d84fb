//! Forward-mode automatic differentiation: dual numbers with `N` derivative directions.
//!
//! `Dual { re, eps }` represents `re + sum_i eps[i] e_i` with `e_i e_j = 0`. Evaluating a
//! function written against [`Real`] on duals seeded with the unit vectors gives the value and
//! the exact gradient in one pass (Griewank & Walther, *Evaluating Derivatives*, 2nd ed.,
//! 2008, ch. 3). dekf uses it for every Jacobian of the vehicle model: one code path for the
//! model and its derivatives, exact to rounding, checked against central finite differences
//! in the tests.

use crate::real::{Float, Real};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A dual number: value `re` and `N` partial derivatives `eps`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<T, const N: usize> {
    /// The value.
    pub re: T,
    /// The partial derivatives with respect to the `N` seeded directions.
    pub eps: [T; N],
}

impl<T: Float, const N: usize> Dual<T, N> {
    /// A constant: value `re`, all derivatives zero.
    #[inline]
    pub fn constant(re: T) -> Self {
        Self { re, eps: [T::ZERO; N] }
    }

    /// The `i`-th independent variable: value `re`, derivative 1 in direction `i`.
    /// An `i >= N` gives a constant.
    #[inline]
    pub fn variable(re: T, i: usize) -> Self {
        let mut d = Self::constant(re);
        if let Some(e) = d.eps.get_mut(i) {
            *e = T::ONE;
        }
        d
    }

    /// Applies the chain rule: the result has value `f` and derivative `df * eps`.
    #[inline(always)]
    fn chain(self, f: T, df: T) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e *= df;
        }
        Self { re: f, eps }
    }
}

impl<T: Float, const N: usize> Add for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.re += o.re;
        for (a, b) in self.eps.iter_mut().zip(o.eps.iter()) {
            *a += *b;
        }
        self
    }
}

impl<T: Float, const N: usize> Sub for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.re -= o.re;
        for (a, b) in self.eps.iter_mut().zip(o.eps.iter()) {
            *a -= *b;
        }
        self
    }
}

impl<T: Float, const N: usize> Mul for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, o: Self) -> Self {
        for (a, b) in self.eps.iter_mut().zip(o.eps.iter()) {
            *a = *a * o.re + self.re * *b;
        }
        self.re *= o.re;
        self
    }
}

impl<T: Float, const N: usize> Div for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn div(mut self, o: Self) -> Self {
        // The value is computed exactly as the plain division, so a dual evaluation's real
        // part equals the plain evaluation bit for bit.
        let q = self.re / o.re;
        let inv = T::ONE / o.re;
        for (a, b) in self.eps.iter_mut().zip(o.eps.iter()) {
            *a = (*a - q * *b) * inv;
        }
        self.re = q;
        self
    }
}

impl<T: Float, const N: usize> Neg for Dual<T, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        for a in &mut self.eps {
            *a = -*a;
        }
        self
    }
}

macro_rules! assign_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<T: Float, const N: usize> $tr for Dual<T, N> {
            #[inline(always)]
            fn $f(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}
assign_op!(AddAssign, add_assign, +);
assign_op!(SubAssign, sub_assign, -);
assign_op!(MulAssign, mul_assign, *);
assign_op!(DivAssign, div_assign, /);

impl<T: Float, const N: usize> Real for Dual<T, N> {
    type Prim = T;
    const DIRECTIONS: usize = N;
    type Local<const K: usize> = Dual<T, K>;

    #[inline]
    fn seed_local<const K: usize>(v: &[Self; K]) -> [Dual<T, K>; K] {
        let mut out = [Dual::constant(T::ZERO); K];
        for (k, (o, x)) in out.iter_mut().zip(v.iter()).enumerate() {
            *o = Dual::variable(x.re, k);
        }
        out
    }
    #[inline]
    fn chain_local<const K: usize>(out: Dual<T, K>, v: &[Self; K]) -> Self {
        let mut eps = [T::ZERO; N];
        for (dk, x) in out.eps.iter().zip(v.iter()) {
            for (e, dx) in eps.iter_mut().zip(x.eps.iter()) {
                *e += *dk * *dx;
            }
        }
        Self { re: out.re, eps }
    }
    #[inline]
    fn chain_grad<const K: usize>(val: T, grad: &[T; K], v: &[Self; K]) -> Self {
        let mut eps = [T::ZERO; N];
        for (dk, x) in grad.iter().zip(v.iter()) {
            for (e, dx) in eps.iter_mut().zip(x.eps.iter()) {
                *e += *dk * *dx;
            }
        }
        Self { re: val, eps }
    }
    #[inline]
    fn is_constant(self) -> bool {
        self.eps.iter().all(|e| *e == T::ZERO)
    }

    #[inline(always)]
    fn cst(x: T) -> Self {
        Self::constant(x)
    }
    #[inline(always)]
    fn val(self) -> T {
        self.re
    }
    #[inline(always)]
    fn scale(self, k: T) -> Self {
        self.chain(self.re * k, k)
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = Real::sin_cos(self.re);
        self.chain(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = Real::sin_cos(self.re);
        self.chain(c, -s)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = Real::sin_cos(self.re);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline]
    fn tan(self) -> Self {
        let t = Real::tan(self.re);
        self.chain(t, T::ONE + t * t)
    }
    #[inline]
    fn atan(self) -> Self {
        self.chain(Real::atan(self.re), T::ONE / (T::ONE + self.re * self.re))
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        let r2 = self.re * self.re + x.re * x.re;
        let mut out = Self::constant(Real::atan2(self.re, x.re));
        if r2 > T::ZERO {
            let inv = T::ONE / r2;
            for ((o, dy), dx) in out.eps.iter_mut().zip(self.eps.iter()).zip(x.eps.iter()) {
                *o = (x.re * *dy - self.re * *dx) * inv;
            }
        }
        out
    }
    #[inline]
    fn exp(self) -> Self {
        let e = Real::exp(self.re);
        self.chain(e, e)
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = Real::sqrt(self.re);
        if s > T::ZERO {
            self.chain(s, T::ONE / (s + s))
        } else {
            Self::constant(s)
        }
    }
    #[inline]
    fn abs(self) -> Self {
        if self.re < T::ZERO {
            -self
        } else {
            self
        }
    }
    #[inline]
    fn is_finite_all(self) -> bool {
        self.re.is_finite_all() && self.eps.iter().all(|e| e.is_finite_all())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type D2 = Dual<f64, 2>;

    fn central_diff(f: impl Fn(f64, f64) -> f64, x: f64, y: f64) -> [f64; 2] {
        let h = 1e-6;
        [(f(x + h, y) - f(x - h, y)) / (2.0 * h), (f(x, y + h) - f(x, y - h)) / (2.0 * h)]
    }

    fn g<S: Real>(x: S, y: S) -> S {
        (x * y).sin() + (x / (y.sq() + S::one())).atan() + x.atan2(y) * (S::lit(0.5) * y).exp()
            - (x.sq() + y.sq() + S::lit(0.1)).sqrt()
            + (x - y).abs() * x.cos()
            + (S::lit(0.3) * x).tan()
    }

    #[test]
    fn gradient_matches_central_differences() {
        for &(x, y) in &[(0.3, -1.2), (-0.7, 0.4), (1.1, 2.0), (-2.0, -0.5)] {
            let d = g(D2::variable(x, 0), D2::variable(y, 1));
            assert!((d.re - g(x, y)).abs() < 1e-15);
            let fd = central_diff(g::<f64>, x, y);
            for i in 0..2 {
                let err = (d.eps[i] - fd[i]).abs() / fd[i].abs().max(1.0);
                assert!(err < 1e-8, "direction {i} at ({x},{y}): {} vs {}", d.eps[i], fd[i]);
            }
        }
    }

    /// A function of two inputs differentiated locally (2 directions) and chained back into
    /// 3 global directions gives the same gradient as the direct 3-direction evaluation.
    #[test]
    fn local_chain_rule_equals_direct_differentiation() {
        type D3 = Dual<f64, 3>;
        let (a, b, c) = (D3::variable(0.4, 0), D3::variable(-1.3, 1), D3::variable(2.1, 2));
        // Inputs that depend on all three globals.
        let v = [a * b + c, (a - c).sin() * b];
        let direct = g(v[0], v[1]);
        let local = D3::seed_local(&v);
        let chained = D3::chain_local(g(local[0], local[1]), &v);
        assert_eq!(chained.re, direct.re);
        for i in 0..3 {
            assert!(
                (chained.eps[i] - direct.eps[i]).abs() <= 1e-14 * direct.eps[i].abs().max(1.0),
                "direction {i}: {} vs {}",
                chained.eps[i],
                direct.eps[i]
            );
        }
        assert!(!chained.is_constant());
        assert!(D3::constant(1.0).is_constant());
    }

    #[test]
    fn sqrt_at_zero_has_finite_derivative() {
        let d = D2::variable(0.0, 0).sqrt();
        assert!(d.is_finite_all());
        assert_eq!(d.re, 0.0);
    }

    #[test]
    fn variable_out_of_range_is_constant() {
        let d = D2::variable(3.0, 7);
        assert_eq!(d.eps, [0.0, 0.0]);
    }
}
