//! The road under the vehicle: grade and bank (crossfall, superelevation) along the path.
//!
//! The estimator's model assumes a level road. Real roads are not: a drainage crossfall of
//! 2-2.5 % on straights, superelevation of up to 6-8 % in curves, and grades of several
//! percent (design guides: AASHTO, *A Policy on Geometric Design of Highways and Streets*,
//! 7th ed., 2018, ch. 3: `e_max` 4-8 %, normal crossfall 1.5-2 %; grades to 5-7 % on rural
//! roads). This module gives the truth simulator such a road, so that the estimator can be
//! graded on it.
//!
//! # Conventions
//! ISO 8855 like the plant: the road surface is the yaw frame's x-y plane, rotated from the
//! level by the `grade` `theta_r` about the path's lateral axis (positive uphill, nose up) and
//! the `bank` `beta` about its longitudinal axis (positive right side down, like the body's
//! roll). Gravity in the road (yaw) frame, exact for the rotation grade then bank (no
//! small-angle approximation; Kiencke & Nielsen 2005 sec. 7.1, the same rotation as the
//! body's pitch and roll):
//! `g_road = (-g sin(theta_r), -g sin(beta) cos(theta_r), -g cos(beta) cos(theta_r))`.
//! The plant ([`super::plant::Plant::eval`]) adds the first two components to its equations of
//! motion and takes its loads from the third; the IMU reads the specific force against the
//! whole vector and the road's own rotation rates `beta'`, `theta_r'` (the surface turns under
//! the vehicle as it drives through a superelevation run-off or over a crest).
//!
//! The angles are quasi-static: they change along the path, and the road's rotation rates
//! enter only the gyroscopes (their effect on the equations of motion, e.g. the centripetal
//! term of a crest, is of second order and neglected). The path is taken in the plan: a grade
//! of 5 % makes the driven distance 0.12 % longer than the plan's, which is neglected too.

use super::path::Path;
use super::SimError;

/// The road surface at one place: grade and bank [rad] (module docs for the signs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surface {
    /// Grade `theta_r` [rad], positive uphill.
    pub grade: f64,
    /// Bank (crossfall, superelevation) `beta` [rad], positive right side down.
    pub bank: f64,
}

impl Surface {
    /// The level road.
    pub const LEVEL: Self = Self { grade: 0.0, bank: 0.0 };

    /// Whether this is exactly the level road (the plant then skips the road terms, so a
    /// level road gives the level-road equations bit for bit).
    pub fn is_level(&self) -> bool {
        self.grade == 0.0 && self.bank == 0.0
    }

    /// Gravity in the road (yaw) frame `(g_x, g_y, g_z)` [m/s^2] for the gravity `g` (module
    /// docs); `g_z` is negative (down).
    pub fn gravity(&self, g: f64) -> [f64; 3] {
        let (st, ct) = self.grade.sin_cos();
        let (sb, cb) = self.bank.sin_cos();
        [-g * st, -g * sb * ct, -g * cb * ct]
    }
}

/// How the road's grade and bank vary along a manoeuvre's path.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum RoadSpec {
    /// Level everywhere (the default; the thesis' and the estimator's assumption).
    #[default]
    Level,
    /// The same grade and bank everywhere (e.g. a constant crossfall, a long climb).
    Uniform(Surface),
    /// A designed road: crossfall on the straights, superelevation in the curves, rolling
    /// grades ([`DesignedRoad`]).
    Designed(DesignedRoad),
}

impl RoadSpec {
    /// The names [`RoadSpec::from_name`] accepts.
    pub const NAMES: [&'static str; 2] = ["level", "designed"];

    /// The road of a name with its default settings.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "level" => Some(Self::Level),
            "designed" => Some(Self::Designed(DesignedRoad::default())),
            _ => None,
        }
    }

    /// The profile along the road's centre line `road` (its arc length the path's).
    pub fn profile(&self, road: &Path) -> Result<RoadProfile, SimError> {
        match self {
            Self::Level => Ok(RoadProfile::level()),
            Self::Uniform(surface) => RoadProfile::new(vec![(0.0, *surface)]),
            Self::Designed(d) => d.profile(road),
        }
    }
}

/// A road designed like a rural two-lane road (module docs, AASHTO 2018 ch. 3): the
/// cross-section rotates from the normal crossfall on straights to the superelevation of a
/// curve in proportion to the road's curvature (the clothoid transitions are the
/// superelevation run-off), and the grade rolls sinusoidally along the road. The road is the
/// manoeuvre's centre line, not the vehicle's path: a lane change does not bank the road, and
/// the double lane change's track is straight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignedRoad {
    /// Normal crossfall of the straights [-] (tangent of the bank, positive right side down:
    /// drainage to the right-hand road edge). Default 0.02.
    pub crossfall: f64,
    /// Maximum superelevation [-] (tangent). Default 0.06.
    pub max_superelevation: f64,
    /// Curvature at and above which a curve has the full superelevation [1/m]. Default 0.01
    /// (radius 100 m and tighter).
    pub full_superelevation_curvature: f64,
    /// Amplitude of the rolling grade [-] (tangent). Default 0.05.
    pub grade_amplitude: f64,
    /// Wavelength of the rolling grade along the path [m]. Default 800.
    pub grade_wavelength: f64,
}

impl Default for DesignedRoad {
    fn default() -> Self {
        Self {
            crossfall: 0.02,
            max_superelevation: 0.06,
            full_superelevation_curvature: 0.01,
            grade_amplitude: 0.05,
            grade_wavelength: 800.0,
        }
    }
}

impl DesignedRoad {
    /// The bank and grade [rad] at a point of curvature `kappa` [1/m] and arc length `s` [m].
    pub fn surface(&self, s: f64, kappa: f64) -> Surface {
        let w = (kappa.abs() / self.full_superelevation_curvature).min(1.0);
        // A curve to the left (kappa > 0) banks its inside, the left side, down.
        let e = -kappa.signum() * self.max_superelevation;
        let bank = (self.crossfall * (1.0 - w) + e * w).atan();
        let phase = 2.0 * core::f64::consts::PI * s / self.grade_wavelength;
        let grade = (self.grade_amplitude * phase.sin()).atan();
        Surface { grade, bank }
    }

    /// The profile along the road's centre line `road`, at its own points.
    pub fn profile(&self, road: &Path) -> Result<RoadProfile, SimError> {
        self.validate()?;
        let knots = road.points.iter().map(|p| (p.s, self.surface(p.s, p.kappa))).collect();
        RoadProfile::new(knots)
    }

    /// Checks the settings (finite; crossfall and superelevation within 0.15, the grade within
    /// 0.3; positive curvature and wavelength).
    pub fn validate(&self) -> Result<(), SimError> {
        let check = |name: &'static str, value: f64, ok: bool, rule: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SimError::InvalidConfig { name, value, rule })
            }
        };
        check("road.crossfall", self.crossfall, self.crossfall.abs() <= 0.15, "|.| <= 0.15")?;
        let e = self.max_superelevation;
        check("road.max_superelevation", e, (0.0..=0.15).contains(&e), "in [0, 0.15]")?;
        let k = self.full_superelevation_curvature;
        check("road.full_superelevation_curvature", k, k > 0.0, "> 0")?;
        let a = self.grade_amplitude;
        check("road.grade_amplitude", a, a.abs() <= 0.3, "|.| <= 0.3")?;
        let l = self.grade_wavelength;
        check("road.grade_wavelength", l, l > 0.0, "> 0")
    }
}

/// The road's grade and bank as knots along the path's arc length, linear between them and
/// held beyond the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadProfile {
    /// `(s, surface)`, `s` strictly increasing [m]; empty: level.
    knots: Vec<(f64, Surface)>,
}

impl RoadProfile {
    /// The level road.
    pub fn level() -> Self {
        Self { knots: Vec::new() }
    }

    /// A profile of knots `(s, surface)`; `s` must be finite and strictly increasing and the
    /// angles finite and within 0.3 rad.
    pub fn new(knots: Vec<(f64, Surface)>) -> Result<Self, SimError> {
        for (k, (s, surf)) in knots.iter().enumerate() {
            let increasing = k == 0 || *s > knots[k - 1].0;
            if !(s.is_finite() && increasing) {
                return Err(SimError::InvalidConfig {
                    name: "road profile s",
                    value: *s,
                    rule: "finite and strictly increasing",
                });
            }
            for (name, v) in [("road profile grade", surf.grade), ("road profile bank", surf.bank)]
            {
                if !(v.is_finite() && v.abs() <= 0.3) {
                    return Err(SimError::InvalidConfig { name, value: v, rule: "|.| <= 0.3 rad" });
                }
            }
        }
        Ok(Self { knots })
    }

    /// The surface at arc length `s` and its derivative along the path `(d grade / ds, d bank
    /// / ds)` [rad/m].
    pub fn at(&self, s: f64) -> (Surface, [f64; 2]) {
        let k = &self.knots;
        match k.len() {
            0 => (Surface::LEVEL, [0.0; 2]),
            _ if s <= k[0].0 => (k[0].1, [0.0; 2]),
            n if s >= k[n - 1].0 => (k[n - 1].1, [0.0; 2]),
            _ => {
                let j = k.partition_point(|(sk, _)| *sk <= s);
                let ((s0, a), (s1, b)) = (k[j - 1], k[j]);
                let w = (s - s0) / (s1 - s0);
                let surf = Surface {
                    grade: a.grade + w * (b.grade - a.grade),
                    bank: a.bank + w * (b.bank - a.bank),
                };
                let d = [(b.grade - a.grade) / (s1 - s0), (b.bank - a.bank) / (s1 - s0)];
                (surf, d)
            }
        }
    }
}
