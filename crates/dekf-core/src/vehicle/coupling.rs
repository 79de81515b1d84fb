//! The parameter coupling of thesis section 4.3.2: the inertias of a loaded vehicle from its
//! mass and CoG position, by the parallel-axis theorem.
//!
//! The vehicle is the empty vehicle (mass `m_e`, CoG `b_e`, `hs_e`, inertias `iz_e`, `ix_e`)
//! plus a load of mass `m_l = m - m_e` at `(b_l, hs_l)`. The combined CoG satisfies
//! `m b = m_e b_e + m_l b_l`, so with `d = b_e - b` the load sits at `b_l - b = -(m_e / m_l) d`,
//! and about the new CoG (NOTES.md item 16, the thesis' eq. 4.68-4.71 with the sign corrected):
//!
//! `iz = iz_e + m_e d^2 + m_l (b_l - b)^2 + iz_l = iz_e + (m m_e / m_l) d^2 + iz_l`,
//!
//! and likewise `ix` with `d = hs_e - hs`. (The thesis' `m_a` is the load mass, so its
//! `(m_s / m_a)(m_s - m_a)` is our `m m_e / m_l`.) The load's own centroidal inertia `iz_l`,
//! `ix_l` is unknown to an estimator; [`LoadShape`] models it as `m_l k^2` with a radius of
//! gyration `k` (the thesis assumes a point mass, `k = 0`).
//!
//! Conditioning: as `m_l -> 0` the term `m m_e d^2 / m_l` is `0/0` (an empty vehicle cannot
//! have moved its CoG). The load mass in the denominator is floored at
//! [`LoadShape::min_load_mass`], so an estimate with `m ~ m_e` and a slightly off `b` gives a
//! bounded inertia instead of a blow-up. A mass below the empty mass is treated as no load.

use super::params::Inertial;
use crate::real::{Float, Real};

/// How the estimator models the load's own inertia and the coupling's conditioning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadShape<T> {
    /// Squared yaw radius of gyration of the load about its own CoG [m^2]: `iz_l = m_l k_z^2`.
    /// Default 0.41 (the two Table 5-1 loads: 625 / 1500 = 0.417, 200 / 500 = 0.400).
    pub k_yaw_sq: T,
    /// Squared roll radius of gyration of the load about its own CoG [m^2]: `ix_l = m_l k_x^2`.
    /// Default 0.12 (Table 5-1 loads: 125 / 1500 = 0.083, 80 / 500 = 0.160).
    pub k_roll_sq: T,
    /// Floor of the load mass in the coupling's denominator [kg]. Default 100.
    pub min_load_mass: T,
    /// Standard deviation of `k_yaw_sq` [m^2]: the shape of a load is not known, and its own
    /// inertia `m_l k_z^2` is uncertain by `m_l` times this ([`LoadShape::own_inertia_var`]).
    /// Default 0.15: a uniform box of length `L` and width `W` has `k_z^2 = (L^2 + W^2) / 12`,
    /// 0.17 for a 1.2 x 0.8 m pallet, 0.69 for a 2.4 x 1.6 m block; 0.41 +- 2 x 0.15 spans
    /// 0.11-0.71.
    pub k_yaw_sq_std: T,
    /// Standard deviation of `k_roll_sq` [m^2]. Default 0.04: the Table 5-1 loads' 0.083 and
    /// 0.160 lie within 0.12 +- 0.04, and 0.12 +- 2 x 0.04 spans boxes of square cross
    /// section 0.7-1.5 m (`k_x^2 = (W^2 + H^2) / 12`).
    pub k_roll_sq_std: T,
}

crate::real::impl_cast!(LoadShape {
    floats: [k_yaw_sq, k_roll_sq, min_load_mass, k_yaw_sq_std, k_roll_sq_std],
    arrays: [],
    copied: [],
    nested: [],
    optional: [],
});

impl<T: Float> Default for LoadShape<T> {
    fn default() -> Self {
        Self {
            k_yaw_sq: T::of(0.41),
            k_roll_sq: T::of(0.12),
            min_load_mass: T::of(100.0),
            k_yaw_sq_std: T::of(0.15),
            k_roll_sq_std: T::of(0.04),
        }
    }
}

impl<T: Float> LoadShape<T> {
    /// Variances of the load's own inertias `(iz_l, ix_l)` [(kg m^2)^2] for the load mass
    /// `m - m_e` of a vehicle of mass `m` (`m_e`: the empty vehicle's): `(m_l s_z)^2`,
    /// `(m_l s_x)^2` with the radii's standard deviations above. Independent of the errors
    /// of `(m, b, hs)`, so they add to the coupling's propagated covariance.
    pub fn own_inertia_var(&self, m: T, m_e: T) -> (T, T) {
        let ml = (m - m_e).max(T::ZERO);
        let (sz, sx) = (ml * self.k_yaw_sq_std, ml * self.k_roll_sq_std);
        (sz * sz, sx * sx)
    }
}

/// The load's own (centroidal) inertias `(iz_l, ix_l)` [kg m^2], given explicitly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadInertia<S> {
    /// Yaw inertia of the load about its own CoG [kg m^2].
    pub iz: S,
    /// Roll inertia of the load about its own CoG [kg m^2].
    pub ix: S,
}

/// `(iz, ix)` of the loaded vehicle of mass `m` and CoG `(b, hs)`, with the load's own
/// inertias given. `m <= m_e` returns the empty vehicle's inertias plus the load's own.
pub fn coupled_inertias<S: Real>(
    empty: &Inertial<S::Prim>,
    m: S,
    b: S,
    hs: S,
    load: LoadInertia<S>,
    min_load_mass: S::Prim,
) -> (S, S) {
    let me = S::cst(empty.mass);
    let ml = (m - me).max_val(S::cst(min_load_mass));
    let w = m * me / ml;
    let db = S::cst(empty.b) - b;
    let dh = S::cst(empty.hs) - hs;
    let iz = S::cst(empty.iz) + w * db.sq() + load.iz;
    let ix = S::cst(empty.ix) + w * dh.sq() + load.ix;
    (iz, ix)
}

/// `(iz, ix)` with the load's own inertia from [`LoadShape`]: what the estimator derives from
/// `(m, b, hs)` when it does not estimate the inertias independently.
pub fn estimated_inertias<S: Real>(
    empty: &Inertial<S::Prim>,
    shape: &LoadShape<S::Prim>,
    m: S,
    b: S,
    hs: S,
) -> (S, S) {
    let ml = (m - S::cst(empty.mass)).max_val(S::zero());
    let load = LoadInertia { iz: ml.scale(shape.k_yaw_sq), ix: ml.scale(shape.k_roll_sq) };
    coupled_inertias(empty, m, b, hs, load, shape.min_load_mass)
}

/// A point-ish load added to an empty vehicle: the truth-side composition (thesis Appendix B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Load<T> {
    /// Load mass [kg].
    pub mass: T,
    /// Longitudinal position of the load's CoG behind the front axle [m].
    pub x_from_front_axle: T,
    /// Height of the load's CoG above the axle plane [m].
    pub height: T,
    /// Own yaw inertia [kg m^2].
    pub iz: T,
    /// Own roll inertia [kg m^2].
    pub ix: T,
}

impl<T: Float> Load<T> {
    /// Table 5-1 "load 1": 1500 kg, 1.5 m behind the front axle, 1.0 m above the axle plane,
    /// own inertias `Ixx = 125`, `Izz = 625` kg m^2.
    pub fn load1() -> Self {
        Self {
            mass: T::of(1500.0),
            x_from_front_axle: T::of(1.5),
            height: T::of(1.0),
            iz: T::of(625.0),
            ix: T::of(125.0),
        }
    }
    /// Table 5-1 "load 2": 500 kg, same place, `Ixx = 80`, `Izz = 200` kg m^2.
    pub fn load2() -> Self {
        Self {
            mass: T::of(500.0),
            x_from_front_axle: T::of(1.5),
            height: T::of(1.0),
            iz: T::of(200.0),
            ix: T::of(80.0),
        }
    }

    /// The loaded vehicle, by direct composition of the two bodies (parallel-axis theorem).
    pub fn apply(&self, empty: &Inertial<T>) -> Inertial<T> {
        let m = empty.mass + self.mass;
        let b = (empty.mass * empty.b + self.mass * self.x_from_front_axle) / m;
        let hs = (empty.mass * empty.hs + self.mass * self.height) / m;
        let sq = |v: T| v * v;
        let iz = empty.iz
            + empty.mass * sq(empty.b - b)
            + self.iz
            + self.mass * sq(self.x_from_front_axle - b);
        let ix =
            empty.ix + empty.mass * sq(empty.hs - hs) + self.ix + self.mass * sq(self.height - hs);
        Inertial { mass: m, b, hs, iz, ix }
    }
}
