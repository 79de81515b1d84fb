//! Magic Formula coefficients under their `.tir` names.
//!
//! The field list below is the single source of truth: the macro generates the struct, its
//! defaults (scaling factors `L*` = 1, `LMUV` = 0, `PKY4` = 2 so that an MF 5.2 file reproduces
//! Pacejka's `sin(2 atan(..))`, every other coefficient 0), the `.tir` key table used by the
//! reader, and the conversion between scalar types. Names follow the `.tir` file in lower case
//! (`PCX1` -> `pcx1`), as Project Chrono's `ChPac02Tire` does.

use crate::real::Float;

/// The physical dimension of a coefficient, for the `.tir` reader's unit conversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// Dimensionless (all `P*`, `Q*`, `R*`, `S*`, `L*` coefficients).
    None,
    /// A length [m].
    Length,
    /// A force [N].
    Force,
    /// A pressure [Pa].
    Pressure,
    /// A speed [m/s].
    Speed,
    /// A stiffness [N/m].
    Stiffness,
    /// A moment of inertia [kg m^2].
    Inertia,
}

/// Where a coefficient lives in a `.tir` file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TirKey {
    /// Section name, upper case, without brackets.
    pub section: &'static str,
    /// Key, upper case.
    pub key: &'static str,
    /// Physical dimension.
    pub dim: Dim,
}

macro_rules! mf_coefficients {
    ($( $(#[$doc:meta])* $field:ident : $section:literal $key:literal $default:literal $dim:ident; )*) => {
        /// The steady-state Magic Formula coefficients of one tyre, in SI units.
        ///
        /// Dimensionless coefficients keep their `.tir` names; the few dimensional entries are
        /// in SI (N, m, Pa, m/s). Coefficients not used by the equations of this crate
        /// (overturning, rolling resistance, turn slip) are not stored.
        #[derive(Clone, Debug, PartialEq)]
        pub struct MfCoefficients<T> {
            $( $(#[$doc])* pub $field: T, )*
        }

        impl<T: Float> Default for MfCoefficients<T> {
            fn default() -> Self {
                Self { $( $field: T::of($default), )* }
            }
        }

        impl<T: Float> MfCoefficients<T> {
            /// Every stored coefficient with its `.tir` location, in declaration order.
            pub const KEYS: &'static [TirKey] = &[
                $( TirKey { section: $section, key: $key, dim: Dim::$dim }, )*
            ];

            /// The same coefficients in another scalar type (`f64 -> f32` rounds).
            pub fn cast<U: Float>(&self) -> MfCoefficients<U> {
                MfCoefficients { $( $field: U::of(self.$field.as_f64()), )* }
            }

            /// The coefficient stored under a `.tir` key (upper case), if any.
            pub fn get(&self, key: &str) -> Option<T> {
                match key {
                    $( $key => Some(self.$field), )*
                    _ => None,
                }
            }

            /// A mutable reference to the coefficient stored under a `.tir` key (upper case).
            pub fn get_mut(&mut self, key: &str) -> Option<&mut T> {
                match key {
                    $( $key => Some(&mut self.$field), )*
                    _ => None,
                }
            }
        }
    };
}

mf_coefficients! {
    // Dimensional entries (converted to SI by the `.tir` reader's [UNITS]).
    /// Nominal (rated) wheel load `Fz0` [N] (`.tir` `FNOMIN`, required).
    fnomin: "VERTICAL" "FNOMIN" 0.0 Force;
    /// Free (unloaded) tyre radius `R0` [m] (`.tir` `UNLOADED_RADIUS`, required).
    unloaded_radius: "DIMENSION" "UNLOADED_RADIUS" 0.0 Length;
    /// Nominal section width [m] (`.tir` `WIDTH`).
    width: "DIMENSION" "WIDTH" 0.0 Length;
    /// Inflation pressure [Pa] (`.tir` `INFLPRES`; MF 6.x pressure terms, 0 = none).
    inflpres: "OPERATING_CONDITIONS" "INFLPRES" 0.0 Pressure;
    /// Nominal inflation pressure [Pa] (`.tir` `NOMPRES`; 0 = no pressure dependence).
    nompres: "OPERATING_CONDITIONS" "NOMPRES" 0.0 Pressure;
    /// Reference speed `V0` [m/s] (`.tir` `LONGVL`).
    longvl: "MODEL" "LONGVL" 16.7 Speed;
    /// Speed below which the low-speed reduction acts [m/s] (`.tir` `VXLOW`).
    vxlow: "MODEL" "VXLOW" 1.0 Speed;
    /// Tyre vertical stiffness [N/m] (`.tir` `VERTICAL_STIFFNESS`).
    vertical_stiffness: "VERTICAL" "VERTICAL_STIFFNESS" 0.0 Stiffness;
    // The effective rolling radius (Pacejka 2012 A3.1, A3.6; MF 5.2 files have no `Q_RE0`
    // and `Q_V1`: a free radius equal to `UNLOADED_RADIUS` at every speed).
    /// Ratio of the free tyre radius to `UNLOADED_RADIUS` at zero speed (`.tir` `Q_RE0`).
    q_re0: "VERTICAL" "Q_RE0" 1.0 None;
    /// Free tyre radius' growth with the square of speed (`.tir` `Q_V1`).
    q_v1: "VERTICAL" "Q_V1" 0.0 None;
    /// Low-load stiffness of the effective rolling radius (`.tir` `BREFF`).
    breff: "VERTICAL" "BREFF" 0.0 None;
    /// Peak value of the effective rolling radius (`.tir` `DREFF`).
    dreff: "VERTICAL" "DREFF" 0.0 None;
    /// High-load stiffness of the effective rolling radius (`.tir` `FREFF`).
    freff: "VERTICAL" "FREFF" 0.0 None;
    /// Inflation pressure's effect on the vertical stiffness (`.tir` `PFZ1`, MF 6.x).
    pfz1: "VERTICAL" "PFZ1" 0.0 None;
    /// Overall longitudinal carcass stiffness [N/m] (`.tir` `LONGITUDINAL_STIFFNESS`, MF 6.x).
    longitudinal_stiffness: "STRUCTURAL" "LONGITUDINAL_STIFFNESS" 0.0 Stiffness;
    /// Overall lateral carcass stiffness [N/m] (`.tir` `LATERAL_STIFFNESS`, MF 6.x).
    lateral_stiffness: "STRUCTURAL" "LATERAL_STIFFNESS" 0.0 Stiffness;
    /// Minimum valid wheel load [N] (`.tir` `FZMIN`).
    fzmin: "VERTICAL_FORCE_RANGE" "FZMIN" 0.0 Force;
    /// Maximum valid wheel load [N] (`.tir` `FZMAX`).
    fzmax: "VERTICAL_FORCE_RANGE" "FZMAX" 0.0 Force;
    /// Tyre polar (spin) moment of inertia [kg m^2] (`.tir` `[INERTIA] IYY`).
    iyy: "INERTIA" "IYY" 0.0 Inertia;
    // [SCALING_COEFFICIENTS]
    /// Scale factor of nominal (rated) load (`.tir` `LFZO`, dimensionless).
    lfzo: "SCALING_COEFFICIENTS" "LFZO" 1.0 None;
    /// Scale factor of Fx shape factor (`.tir` `LCX`, dimensionless).
    lcx: "SCALING_COEFFICIENTS" "LCX" 1.0 None;
    /// Scale factor of Fx peak friction coefficient (`.tir` `LMUX`, dimensionless).
    lmux: "SCALING_COEFFICIENTS" "LMUX" 1.0 None;
    /// Scale factor of Fx curvature factor (`.tir` `LEX`, dimensionless).
    lex: "SCALING_COEFFICIENTS" "LEX" 1.0 None;
    /// Scale factor of Fx slip stiffness (`.tir` `LKX`, dimensionless).
    lkx: "SCALING_COEFFICIENTS" "LKX" 1.0 None;
    /// Scale factor of Fx horizontal shift (`.tir` `LHX`, dimensionless).
    lhx: "SCALING_COEFFICIENTS" "LHX" 1.0 None;
    /// Scale factor of Fx vertical shift (`.tir` `LVX`, dimensionless).
    lvx: "SCALING_COEFFICIENTS" "LVX" 1.0 None;
    /// Scale factor of camber for Fx (`.tir` `LGAX`, dimensionless).
    lgax: "SCALING_COEFFICIENTS" "LGAX" 1.0 None;
    /// Scale factor of Fy shape factor (`.tir` `LCY`, dimensionless).
    lcy: "SCALING_COEFFICIENTS" "LCY" 1.0 None;
    /// Scale factor of Fy peak friction coefficient (`.tir` `LMUY`, dimensionless).
    lmuy: "SCALING_COEFFICIENTS" "LMUY" 1.0 None;
    /// Scale factor of Fy curvature factor (`.tir` `LEY`, dimensionless).
    ley: "SCALING_COEFFICIENTS" "LEY" 1.0 None;
    /// Scale factor of Fy cornering stiffness (`.tir` `LKY`, dimensionless).
    lky: "SCALING_COEFFICIENTS" "LKY" 1.0 None;
    /// Scale factor of Fy camber stiffness (`.tir` `LKYC`, dimensionless).
    lkyc: "SCALING_COEFFICIENTS" "LKYC" 1.0 None;
    /// Scale factor of Mz camber stiffness (`.tir` `LKZC`, dimensionless).
    lkzc: "SCALING_COEFFICIENTS" "LKZC" 1.0 None;
    /// Scale factor of Fy horizontal shift (`.tir` `LHY`, dimensionless).
    lhy: "SCALING_COEFFICIENTS" "LHY" 1.0 None;
    /// Scale factor of Fy vertical shift (`.tir` `LVY`, dimensionless).
    lvy: "SCALING_COEFFICIENTS" "LVY" 1.0 None;
    /// Scale factor of camber for Fy (`.tir` `LGAY`, dimensionless).
    lgay: "SCALING_COEFFICIENTS" "LGAY" 1.0 None;
    /// Scale factor of Peak of pneumatic trail (`.tir` `LTR`, dimensionless).
    ltr: "SCALING_COEFFICIENTS" "LTR" 1.0 None;
    /// Scale factor for offset of Mz residual torque (`.tir` `LRES`, dimensionless).
    lres: "SCALING_COEFFICIENTS" "LRES" 1.0 None;
    /// Scale factor of camber for Mz (`.tir` `LGAZ`, dimensionless).
    lgaz: "SCALING_COEFFICIENTS" "LGAZ" 1.0 None;
    /// Scale factor of alpha influence on Fx (`.tir` `LXAL`, dimensionless).
    lxal: "SCALING_COEFFICIENTS" "LXAL" 1.0 None;
    /// Scale factor of kappa influence on Fy (`.tir` `LYKA`, dimensionless).
    lyka: "SCALING_COEFFICIENTS" "LYKA" 1.0 None;
    /// Scale factor of kappa induced Fy (`.tir` `LVYKA`, dimensionless).
    lvyka: "SCALING_COEFFICIENTS" "LVYKA" 1.0 None;
    /// Scale factor of Moment arm of Fx (`.tir` `LS`, dimensionless).
    ls: "SCALING_COEFFICIENTS" "LS" 1.0 None;
    /// Scale factor of friction decay with slip speed (MF 6.x; 0 = no decay) (`.tir` `LMUV`, dimensionless).
    lmuv: "SCALING_COEFFICIENTS" "LMUV" 0.0 None;
    // [LONGITUDINAL_COEFFICIENTS]
    /// Shape factor Cfx for longitudinal force (`.tir` `PCX1`, dimensionless).
    pcx1: "LONGITUDINAL_COEFFICIENTS" "PCX1" 0.0 None;
    /// Longitudinal friction Mux at Fznom (`.tir` `PDX1`, dimensionless).
    pdx1: "LONGITUDINAL_COEFFICIENTS" "PDX1" 0.0 None;
    /// Variation of friction Mux with load (`.tir` `PDX2`, dimensionless).
    pdx2: "LONGITUDINAL_COEFFICIENTS" "PDX2" 0.0 None;
    /// Variation of friction Mux with camber (`.tir` `PDX3`, dimensionless).
    pdx3: "LONGITUDINAL_COEFFICIENTS" "PDX3" 0.0 None;
    /// Longitudinal curvature Efx at Fznom (`.tir` `PEX1`, dimensionless).
    pex1: "LONGITUDINAL_COEFFICIENTS" "PEX1" 0.0 None;
    /// Variation of curvature Efx with load (`.tir` `PEX2`, dimensionless).
    pex2: "LONGITUDINAL_COEFFICIENTS" "PEX2" 0.0 None;
    /// Variation of curvature Efx with load squared (`.tir` `PEX3`, dimensionless).
    pex3: "LONGITUDINAL_COEFFICIENTS" "PEX3" 0.0 None;
    /// Factor in curvature Efx while driving (`.tir` `PEX4`, dimensionless).
    pex4: "LONGITUDINAL_COEFFICIENTS" "PEX4" 0.0 None;
    /// Longitudinal slip stiffness Kfx/Fz at Fznom (`.tir` `PKX1`, dimensionless).
    pkx1: "LONGITUDINAL_COEFFICIENTS" "PKX1" 0.0 None;
    /// Variation of slip stiffness Kfx/Fz with load (`.tir` `PKX2`, dimensionless).
    pkx2: "LONGITUDINAL_COEFFICIENTS" "PKX2" 0.0 None;
    /// Exponent in slip stiffness Kfx/Fz with load (`.tir` `PKX3`, dimensionless).
    pkx3: "LONGITUDINAL_COEFFICIENTS" "PKX3" 0.0 None;
    /// Horizontal shift Shx at Fznom (`.tir` `PHX1`, dimensionless).
    phx1: "LONGITUDINAL_COEFFICIENTS" "PHX1" 0.0 None;
    /// Variation of shift Shx with load (`.tir` `PHX2`, dimensionless).
    phx2: "LONGITUDINAL_COEFFICIENTS" "PHX2" 0.0 None;
    /// Vertical shift Svx/Fz at Fznom (`.tir` `PVX1`, dimensionless).
    pvx1: "LONGITUDINAL_COEFFICIENTS" "PVX1" 0.0 None;
    /// Variation of shift Svx/Fz with load (`.tir` `PVX2`, dimensionless).
    pvx2: "LONGITUDINAL_COEFFICIENTS" "PVX2" 0.0 None;
    /// linear influence of inflation pressure on longitudinal slip stiffness (`.tir` `PPX1`, dimensionless).
    ppx1: "LONGITUDINAL_COEFFICIENTS" "PPX1" 0.0 None;
    /// quadratic influence of inflation pressure on longitudinal slip stiffness (`.tir` `PPX2`, dimensionless).
    ppx2: "LONGITUDINAL_COEFFICIENTS" "PPX2" 0.0 None;
    /// linear influence of inflation pressure on peak longitudinal friction (`.tir` `PPX3`, dimensionless).
    ppx3: "LONGITUDINAL_COEFFICIENTS" "PPX3" 0.0 None;
    /// quadratic influence of inflation pressure on peak longitudinal friction (`.tir` `PPX4`, dimensionless).
    ppx4: "LONGITUDINAL_COEFFICIENTS" "PPX4" 0.0 None;
    /// Slope factor for combined slip Fx reduction (`.tir` `RBX1`, dimensionless).
    rbx1: "LONGITUDINAL_COEFFICIENTS" "RBX1" 0.0 None;
    /// Variation of slope Fx reduction with kappa (`.tir` `RBX2`, dimensionless).
    rbx2: "LONGITUDINAL_COEFFICIENTS" "RBX2" 0.0 None;
    /// Influence of camber on stiffness for Fx combined (`.tir` `RBX3`, dimensionless).
    rbx3: "LONGITUDINAL_COEFFICIENTS" "RBX3" 0.0 None;
    /// Shape factor for combined slip Fx reduction (`.tir` `RCX1`, dimensionless).
    rcx1: "LONGITUDINAL_COEFFICIENTS" "RCX1" 0.0 None;
    /// Curvature factor of combined Fx (`.tir` `REX1`, dimensionless).
    rex1: "LONGITUDINAL_COEFFICIENTS" "REX1" 0.0 None;
    /// Curvature factor of combined Fx with load (`.tir` `REX2`, dimensionless).
    rex2: "LONGITUDINAL_COEFFICIENTS" "REX2" 0.0 None;
    /// Shift factor for combined slip Fx reduction (`.tir` `RHX1`, dimensionless).
    rhx1: "LONGITUDINAL_COEFFICIENTS" "RHX1" 0.0 None;
    /// Relaxation length SigKap0/Fz at Fznom (`.tir` `PTX1`, dimensionless).
    ptx1: "LONGITUDINAL_COEFFICIENTS" "PTX1" 0.0 None;
    /// Variation of SigKap0/Fz with load (`.tir` `PTX2`, dimensionless).
    ptx2: "LONGITUDINAL_COEFFICIENTS" "PTX2" 0.0 None;
    /// Variation of SigKap0/Fz with exponent of load (`.tir` `PTX3`, dimensionless).
    ptx3: "LONGITUDINAL_COEFFICIENTS" "PTX3" 0.0 None;
    // [LATERAL_COEFFICIENTS]
    /// Shape factor Cfy for lateral forces (`.tir` `PCY1`, dimensionless).
    pcy1: "LATERAL_COEFFICIENTS" "PCY1" 0.0 None;
    /// Lateral friction Muy (`.tir` `PDY1`, dimensionless).
    pdy1: "LATERAL_COEFFICIENTS" "PDY1" 0.0 None;
    /// Variation of friction Muy with load (`.tir` `PDY2`, dimensionless).
    pdy2: "LATERAL_COEFFICIENTS" "PDY2" 0.0 None;
    /// Variation of friction Muy with squared camber (`.tir` `PDY3`, dimensionless).
    pdy3: "LATERAL_COEFFICIENTS" "PDY3" 0.0 None;
    /// Lateral curvature Efy at Fznom (`.tir` `PEY1`, dimensionless).
    pey1: "LATERAL_COEFFICIENTS" "PEY1" 0.0 None;
    /// Variation of curvature Efy with load (`.tir` `PEY2`, dimensionless).
    pey2: "LATERAL_COEFFICIENTS" "PEY2" 0.0 None;
    /// Zero order camber dependency of curvature Efy (`.tir` `PEY3`, dimensionless).
    pey3: "LATERAL_COEFFICIENTS" "PEY3" 0.0 None;
    /// Variation of curvature Efy with camber (`.tir` `PEY4`, dimensionless).
    pey4: "LATERAL_COEFFICIENTS" "PEY4" 0.0 None;
    /// Variation of curvature Efy with camber squared (`.tir` `PEY5`, dimensionless).
    pey5: "LATERAL_COEFFICIENTS" "PEY5" 0.0 None;
    /// Maximum value of stiffness Kfy/Fznom (`.tir` `PKY1`, dimensionless).
    pky1: "LATERAL_COEFFICIENTS" "PKY1" 0.0 None;
    /// Load at which Kfy reaches maximum value (`.tir` `PKY2`, dimensionless).
    pky2: "LATERAL_COEFFICIENTS" "PKY2" 0.0 None;
    /// Variation of Kfy/Fznom with camber (`.tir` `PKY3`, dimensionless).
    pky3: "LATERAL_COEFFICIENTS" "PKY3" 0.0 None;
    /// Curvature of stiffness Kfy (`.tir` `PKY4`, dimensionless).
    pky4: "LATERAL_COEFFICIENTS" "PKY4" 2.0 None;
    /// Peak stiffness variation with camber squared (`.tir` `PKY5`, dimensionless).
    pky5: "LATERAL_COEFFICIENTS" "PKY5" 0.0 None;
    /// Fy camber stiffness factor (`.tir` `PKY6`, dimensionless).
    pky6: "LATERAL_COEFFICIENTS" "PKY6" 0.0 None;
    /// Vertical load dependency of camber stiffness (`.tir` `PKY7`, dimensionless).
    pky7: "LATERAL_COEFFICIENTS" "PKY7" 0.0 None;
    /// Horizontal shift Shy at Fznom (`.tir` `PHY1`, dimensionless).
    phy1: "LATERAL_COEFFICIENTS" "PHY1" 0.0 None;
    /// Variation of shift Shy with load (`.tir` `PHY2`, dimensionless).
    phy2: "LATERAL_COEFFICIENTS" "PHY2" 0.0 None;
    /// Variation of shift Shy with camber (`.tir` `PHY3`, dimensionless).
    phy3: "LATERAL_COEFFICIENTS" "PHY3" 0.0 None;
    /// Vertical shift in Svy/Fz at Fznom (`.tir` `PVY1`, dimensionless).
    pvy1: "LATERAL_COEFFICIENTS" "PVY1" 0.0 None;
    /// Variation of shift Svy/Fz with load (`.tir` `PVY2`, dimensionless).
    pvy2: "LATERAL_COEFFICIENTS" "PVY2" 0.0 None;
    /// Variation of shift Svy/Fz with camber (`.tir` `PVY3`, dimensionless).
    pvy3: "LATERAL_COEFFICIENTS" "PVY3" 0.0 None;
    /// Variation of shift Svy/Fz with camber and load (`.tir` `PVY4`, dimensionless).
    pvy4: "LATERAL_COEFFICIENTS" "PVY4" 0.0 None;
    /// influence of inflation pressure on cornering stiffness (`.tir` `PPY1`, dimensionless).
    ppy1: "LATERAL_COEFFICIENTS" "PPY1" 0.0 None;
    /// influence of inflation pressure on dependency of nominal tyre load on cornering stiffness (`.tir` `PPY2`, dimensionless).
    ppy2: "LATERAL_COEFFICIENTS" "PPY2" 0.0 None;
    /// linear influence of inflation pressure on lateral peak friction (`.tir` `PPY3`, dimensionless).
    ppy3: "LATERAL_COEFFICIENTS" "PPY3" 0.0 None;
    /// quadratic influence of inflation pressure on lateral peak friction (`.tir` `PPY4`, dimensionless).
    ppy4: "LATERAL_COEFFICIENTS" "PPY4" 0.0 None;
    /// Influence of inflation pressure on camber stiffness (`.tir` `PPY5`, dimensionless).
    ppy5: "LATERAL_COEFFICIENTS" "PPY5" 0.0 None;
    /// Slope factor for combined Fy reduction (`.tir` `RBY1`, dimensionless).
    rby1: "LATERAL_COEFFICIENTS" "RBY1" 0.0 None;
    /// Variation of slope Fy reduction with alpha (`.tir` `RBY2`, dimensionless).
    rby2: "LATERAL_COEFFICIENTS" "RBY2" 0.0 None;
    /// Shift term for alpha in slope Fy reduction (`.tir` `RBY3`, dimensionless).
    rby3: "LATERAL_COEFFICIENTS" "RBY3" 0.0 None;
    /// Influence of camber on stiffness of Fy combined (`.tir` `RBY4`, dimensionless).
    rby4: "LATERAL_COEFFICIENTS" "RBY4" 0.0 None;
    /// Shape factor for combined Fy reduction (`.tir` `RCY1`, dimensionless).
    rcy1: "LATERAL_COEFFICIENTS" "RCY1" 0.0 None;
    /// Curvature factor of combined Fy (`.tir` `REY1`, dimensionless).
    rey1: "LATERAL_COEFFICIENTS" "REY1" 0.0 None;
    /// Curvature factor of combined Fy with load (`.tir` `REY2`, dimensionless).
    rey2: "LATERAL_COEFFICIENTS" "REY2" 0.0 None;
    /// Shift factor for combined Fy reduction (`.tir` `RHY1`, dimensionless).
    rhy1: "LATERAL_COEFFICIENTS" "RHY1" 0.0 None;
    /// Shift factor for combined Fy reduction with load (`.tir` `RHY2`, dimensionless).
    rhy2: "LATERAL_COEFFICIENTS" "RHY2" 0.0 None;
    /// Kappa induced side force Svyk/Muy*Fz at Fznom (`.tir` `RVY1`, dimensionless).
    rvy1: "LATERAL_COEFFICIENTS" "RVY1" 0.0 None;
    /// Variation of Svyk/Muy*Fz with load (`.tir` `RVY2`, dimensionless).
    rvy2: "LATERAL_COEFFICIENTS" "RVY2" 0.0 None;
    /// Variation of Svyk/Muy*Fz with camber (`.tir` `RVY3`, dimensionless).
    rvy3: "LATERAL_COEFFICIENTS" "RVY3" 0.0 None;
    /// Variation of Svyk/Muy*Fz with alpha (`.tir` `RVY4`, dimensionless).
    rvy4: "LATERAL_COEFFICIENTS" "RVY4" 0.0 None;
    /// Variation of Svyk/Muy*Fz with kappa (`.tir` `RVY5`, dimensionless).
    rvy5: "LATERAL_COEFFICIENTS" "RVY5" 0.0 None;
    /// Variation of Svyk/Muy*Fz with atan(kappa) (`.tir` `RVY6`, dimensionless).
    rvy6: "LATERAL_COEFFICIENTS" "RVY6" 0.0 None;
    /// Peak value of relaxation length SigAlp0/R0 (`.tir` `PTY1`, dimensionless).
    pty1: "LATERAL_COEFFICIENTS" "PTY1" 0.0 None;
    /// Value of Fz/Fznom where SigAlp0 is extreme (`.tir` `PTY2`, dimensionless).
    pty2: "LATERAL_COEFFICIENTS" "PTY2" 0.0 None;
    // [ALIGNING_COEFFICIENTS]
    /// Trail slope factor for trail Bpt at Fznom (`.tir` `QBZ1`, dimensionless).
    qbz1: "ALIGNING_COEFFICIENTS" "QBZ1" 0.0 None;
    /// Variation of slope Bpt with load (`.tir` `QBZ2`, dimensionless).
    qbz2: "ALIGNING_COEFFICIENTS" "QBZ2" 0.0 None;
    /// Variation of slope Bpt with load squared (`.tir` `QBZ3`, dimensionless).
    qbz3: "ALIGNING_COEFFICIENTS" "QBZ3" 0.0 None;
    /// Variation of slope Bpt with camber (`.tir` `QBZ4`, dimensionless).
    qbz4: "ALIGNING_COEFFICIENTS" "QBZ4" 0.0 None;
    /// Variation of slope Bpt with absolute camber (`.tir` `QBZ5`, dimensionless).
    qbz5: "ALIGNING_COEFFICIENTS" "QBZ5" 0.0 None;
    /// Factor for scaling factors of slope factor Br of Mzr (`.tir` `QBZ9`, dimensionless).
    qbz9: "ALIGNING_COEFFICIENTS" "QBZ9" 0.0 None;
    /// Factor for dimensionless cornering stiffness of Br of Mzr (`.tir` `QBZ10`, dimensionless).
    qbz10: "ALIGNING_COEFFICIENTS" "QBZ10" 0.0 None;
    /// Shape factor Cpt for pneumatic trail (`.tir` `QCZ1`, dimensionless).
    qcz1: "ALIGNING_COEFFICIENTS" "QCZ1" 0.0 None;
    /// Peak trail Dpt = Dpt*(Fz/Fznom*R0) (`.tir` `QDZ1`, dimensionless).
    qdz1: "ALIGNING_COEFFICIENTS" "QDZ1" 0.0 None;
    /// Variation of peak Dpt with load (`.tir` `QDZ2`, dimensionless).
    qdz2: "ALIGNING_COEFFICIENTS" "QDZ2" 0.0 None;
    /// Variation of peak Dpt with camber (`.tir` `QDZ3`, dimensionless).
    qdz3: "ALIGNING_COEFFICIENTS" "QDZ3" 0.0 None;
    /// Variation of peak Dpt with camber squared (`.tir` `QDZ4`, dimensionless).
    qdz4: "ALIGNING_COEFFICIENTS" "QDZ4" 0.0 None;
    /// Peak residual torque Dmr = Dmr/(Fz*R0) (`.tir` `QDZ6`, dimensionless).
    qdz6: "ALIGNING_COEFFICIENTS" "QDZ6" 0.0 None;
    /// Variation of peak factor Dmr with load (`.tir` `QDZ7`, dimensionless).
    qdz7: "ALIGNING_COEFFICIENTS" "QDZ7" 0.0 None;
    /// Variation of peak factor Dmr with camber (`.tir` `QDZ8`, dimensionless).
    qdz8: "ALIGNING_COEFFICIENTS" "QDZ8" 0.0 None;
    /// Variation of peak factor Dmr with camber and load (`.tir` `QDZ9`, dimensionless).
    qdz9: "ALIGNING_COEFFICIENTS" "QDZ9" 0.0 None;
    /// Variation of peak factor Dmr with camber squared (`.tir` `QDZ10`, dimensionless).
    qdz10: "ALIGNING_COEFFICIENTS" "QDZ10" 0.0 None;
    /// Variation of Dmr with camber squared and load (`.tir` `QDZ11`, dimensionless).
    qdz11: "ALIGNING_COEFFICIENTS" "QDZ11" 0.0 None;
    /// Trail curvature Ept at Fznom (`.tir` `QEZ1`, dimensionless).
    qez1: "ALIGNING_COEFFICIENTS" "QEZ1" 0.0 None;
    /// Variation of curvature Ept with load (`.tir` `QEZ2`, dimensionless).
    qez2: "ALIGNING_COEFFICIENTS" "QEZ2" 0.0 None;
    /// Variation of curvature Ept with load squared (`.tir` `QEZ3`, dimensionless).
    qez3: "ALIGNING_COEFFICIENTS" "QEZ3" 0.0 None;
    /// Variation of curvature Ept with sign of Alpha-t (`.tir` `QEZ4`, dimensionless).
    qez4: "ALIGNING_COEFFICIENTS" "QEZ4" 0.0 None;
    /// Variation of Ept with camber and sign Alpha-t (`.tir` `QEZ5`, dimensionless).
    qez5: "ALIGNING_COEFFICIENTS" "QEZ5" 0.0 None;
    /// Trail horizontal shift Sht at Fznom (`.tir` `QHZ1`, dimensionless).
    qhz1: "ALIGNING_COEFFICIENTS" "QHZ1" 0.0 None;
    /// Variation of shift Sht with load (`.tir` `QHZ2`, dimensionless).
    qhz2: "ALIGNING_COEFFICIENTS" "QHZ2" 0.0 None;
    /// Variation of shift Sht with camber (`.tir` `QHZ3`, dimensionless).
    qhz3: "ALIGNING_COEFFICIENTS" "QHZ3" 0.0 None;
    /// Variation of shift Sht with camber and load (`.tir` `QHZ4`, dimensionless).
    qhz4: "ALIGNING_COEFFICIENTS" "QHZ4" 0.0 None;
    /// effect of inflation pressure on length of pneumatic trail (`.tir` `PPZ1`, dimensionless).
    ppz1: "ALIGNING_COEFFICIENTS" "PPZ1" 0.0 None;
    /// Influence of inflation pressure on residual aligning torque (`.tir` `PPZ2`, dimensionless).
    ppz2: "ALIGNING_COEFFICIENTS" "PPZ2" 0.0 None;
    /// Nominal value of s/R0: effect of Fx on Mz (`.tir` `SSZ1`, dimensionless).
    ssz1: "ALIGNING_COEFFICIENTS" "SSZ1" 0.0 None;
    /// Variation of distance s/R0 with Fy/Fznom (`.tir` `SSZ2`, dimensionless).
    ssz2: "ALIGNING_COEFFICIENTS" "SSZ2" 0.0 None;
    /// Variation of distance s/R0 with camber (`.tir` `SSZ3`, dimensionless).
    ssz3: "ALIGNING_COEFFICIENTS" "SSZ3" 0.0 None;
    /// Variation of distance s/R0 with load and camber (`.tir` `SSZ4`, dimensionless).
    ssz4: "ALIGNING_COEFFICIENTS" "SSZ4" 0.0 None;
}
