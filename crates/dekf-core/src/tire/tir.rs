//! The `.tir` (Tyre Property File, ADAMS/TeimOrbit style) reader (feature `std`).
//!
//! Implements `shared/tires/TIR_FORMAT.md`:
//!
//! - the text is read line by line (LF or CRLF); blanks and tabs around every item are
//!   stripped; lines whose first non-blank character is `!` or `$` are comments; blank lines
//!   and comment lines before the first section are allowed;
//! - `[NAME]` starts a section (compared case-insensitively); sections this reader does not
//!   know (vendor sections such as `[GOODYEAR]`) are skipped whole;
//! - `KEY = VALUE $comment`: the first `=` separates key and value, then the first `$` starts
//!   the comment (a `$` inside a single-quoted string does not). Values are single-quoted
//!   strings or numbers (Rust's `f64` syntax, finite);
//! - table sections (`[SHAPE]`, `[DEFLECTION_LOAD_CURVE]`, `[BOTTOMING_CURVE]`, or any section
//!   after a `{column names}` line) have their rows skipped;
//! - a coefficient is assigned only when both its section and its key match its entry in
//!   [`MfCoefficients::KEYS`] (`MASS` is a unit in `[UNITS]` and a number in `[INERTIA]`);
//!   unknown keys are ignored and their values are not checked;
//! - `[UNITS]` (`LENGTH`, `FORCE`, `ANGLE`, `MASS`, `TIME`, `PRESSURE`) is honoured: every
//!   dimensional coefficient ([`Dim`]) is converted to SI after the whole file has been read,
//!   so the order of the sections does not matter. Without a `PRESSURE` entry pressures are
//!   taken in the derived unit `FORCE / LENGTH^2` (pascal for a file in meter and newton);
//! - `[MODEL]` selects the equations ([`MfVersion`]) and the side ([`TireSide`]);
//! - missing coefficients keep the defaults of [`MfCoefficients::default`] (scaling factors
//!   `L*` = 1).
//!
//! After reading, the values the Magic Formula cannot do without are checked (the file's
//! line is named in the error): `FNOMIN`, `UNLOADED_RADIUS`, `PCX1`, `PDX1`, `PCY1`, `PDY1`,
//! `QCZ1`, `PKX1` present and positive, `PKY1` present and negative (ISO-W sign convention);
//! `LONGVL` and the scaling factors `LFZO`, `LMUX`, `LMUY`, `LKX`, `LKY`, `LCX`, `LCY`
//! positive when given; `UNLOADED_RADIUS` from 0.1 to 2.5 m, `FNOMIN` from 100 N to 1 MN and
//! the peak friction coefficients `PDX1`, `PDY1` at most 5, in SI (a value outside is a unit
//! slip or a typo); and the longitudinal and cornering slip stiffnesses at least `0.1 Fz` per
//! unit slip and finite from half to twice `FNOMIN`.
//!
//! No input makes this reader panic: every problem is a [`TirError`].

use std::fmt;
use std::path::Path;

use super::coefficients::{Dim, MfCoefficients, TirKey};
use super::magic_formula::{MagicFormula, MfVersion, TireSide};
use crate::real::{Float, Real};

/// The coefficient table the reader assigns from (section, key, dimension).
const KEYS: &[TirKey] = MfCoefficients::<f64>::KEYS;

/// Sections whose content is a table of numbers (rows without `=` are skipped).
const TABLE_SECTIONS: &[&str] = &["SHAPE", "DEFLECTION_LOAD_CURVE", "BOTTOMING_CURVE"];

/// Sections whose lines are checked for the `KEY = VALUE` syntax. Any other section is a
/// vendor or unsupported section and is skipped without looking at its lines.
const KNOWN_SECTIONS: &[&str] = &[
    "MDI_HEADER",
    "UNITS",
    "MODEL",
    "DIMENSION",
    "OPERATING_CONDITIONS",
    "INERTIA",
    "VERTICAL",
    "STRUCTURAL",
    "CONTACT_PATCH",
    "INFLATION_PRESSURE_RANGE",
    "VERTICAL_FORCE_RANGE",
    "LONG_SLIP_RANGE",
    "SLIP_ANGLE_RANGE",
    "INCLINATION_ANGLE_RANGE",
    "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS",
    "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS",
    "ROLLING_COEFFICIENTS",
    "ALIGNING_COEFFICIENTS",
    "TURNSLIP_COEFFICIENTS",
];

/// Coefficients that must be present and strictly positive (shape factors, peak friction and
/// the longitudinal slip stiffness: without `PKX1` a tyre has no longitudinal force).
const POSITIVE_KEYS: &[&str] = &["PCX1", "PDX1", "PCY1", "PDY1", "QCZ1", "PKX1"];

/// Entries that, when given, must be strictly positive: the reference speed, and the scaling
/// factors of the nominal load, the friction, the slip stiffnesses and the shape factors (a
/// negative one turns a force around, zero removes it).
const POSITIVE_IF_GIVEN: &[&str] = &["LONGVL", "LFZO", "LMUX", "LMUY", "LKX", "LKY", "LCX", "LCY"];

/// The smallest slip stiffness per newton of load [1/unit slip] a usable tyre has from half
/// to twice `FNOMIN` (road tyres: 10 to 40).
const MIN_SLIP_STIFFNESS: f64 = 0.1;

/// Entries whose value in SI must lie in a physically possible range, `(key, min, max,
/// range as the error says it)`: outside it, a unit slip or a typo (the check is after the
/// `[UNITS]` conversion, so a file in millimetres passes).
const RANGES: &[(&str, f64, f64, &str)] = &[
    ("UNLOADED_RADIUS", 0.1, 2.5, "0.1 to 2.5 m"),
    ("FNOMIN", 100.0, 1.0e6, "100 N to 1 MN"),
    // The peak friction coefficients at the nominal load.
    ("PDX1", 0.0, 5.0, "0 to 5 (a peak friction coefficient)"),
    ("PDY1", 0.0, 5.0, "0 to 5 (a peak friction coefficient)"),
];

/// What is wrong with a `.tir` file (the file, line and key are in [`TirError`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TirErrorKind {
    /// The file could not be read (the operating system's message).
    Io(String),
    /// A line of a section is neither a comment, a `[SECTION]` header, a table row nor a
    /// `KEY = VALUE` line.
    MissingEquals,
    /// A line starting with `[` has no closing `]`.
    BadHeader,
    /// A value that must be a number is not a finite number (the value as written).
    BadNumber(String),
    /// A string value is malformed (unterminated quote, text after the closing quote, empty)
    /// or not one of the accepted words (`TYRESIDE`: `'LEFT'`, `'RIGHT'`, `'UNKNOWN'`).
    BadString,
    /// A `[UNITS]` entry names a unit this reader does not know (the unit as written).
    UnknownUnit(String),
    /// A required entry is absent (or, for `FNOMIN` and `UNLOADED_RADIUS`, zero).
    MissingKey,
    /// A coefficient that must be strictly positive is not.
    NonPositive,
    /// `FITTYP` (or, without it, `PROPERTY_FILE_FORMAT`) names no supported Magic Formula
    /// version, or the file names none. Supported: `FITTYP` 6, 21, 52 (MF 5.2), 61, 62
    /// (MF 6.x); `PROPERTY_FILE_FORMAT` `'PAC2002'` or `'MF_05'` (MF 5.2).
    UnsupportedVersion,
    /// `PKY1` is not negative: the data is not in the ISO-W sign convention of `.tir` files.
    WrongSignConvention,
    /// The slip stiffness the coefficients `keys` give is below a tyre's (`0.1 Fz` per unit
    /// slip) or not finite at `load` times `FNOMIN`.
    NoSlipStiffness {
        /// The coefficients of that stiffness.
        keys: &'static str,
        /// The load, as a multiple of `FNOMIN`.
        load: String,
    },
    /// A value (in SI, as written in `value`) outside its physically possible `range`.
    OutOfRange {
        /// The value in SI.
        value: String,
        /// The possible range, in words.
        range: &'static str,
    },
}

impl fmt::Display for TirErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TirErrorKind::Io(msg) => write!(f, "cannot read the file: {msg}"),
            TirErrorKind::MissingEquals => {
                f.write_str("expected `KEY = VALUE`, a `[SECTION]` header or a comment")
            }
            TirErrorKind::BadHeader => f.write_str("section header without closing `]`"),
            TirErrorKind::BadNumber(text) => write!(f, "bad number {text:?}"),
            TirErrorKind::BadString => f.write_str("bad string value"),
            TirErrorKind::UnknownUnit(unit) => write!(f, "unknown unit {unit:?}"),
            TirErrorKind::MissingKey => f.write_str("required entry missing or zero"),
            TirErrorKind::NonPositive => f.write_str("must be > 0"),
            TirErrorKind::UnsupportedVersion => f.write_str(
                "unsupported Magic Formula version (FITTYP 6, 21, 52, 61 or 62, or \
                 PROPERTY_FILE_FORMAT 'PAC2002' or 'MF_05')",
            ),
            TirErrorKind::WrongSignConvention => {
                f.write_str("must be negative (ISO-W sign convention of .tir data)")
            }
            TirErrorKind::NoSlipStiffness { keys, load } => write!(
                f,
                "the slip stiffness of {keys} is below {MIN_SLIP_STIFFNESS} Fz per unit slip \
                 (or not finite) at {load} x FNOMIN: a tyre without force there"
            ),
            TirErrorKind::OutOfRange { value, range } => {
                write!(
                    f,
                    "{value} is outside {range} (in SI, after [UNITS]): a typo or a unit slip"
                )
            }
        }
    }
}

/// A `.tir` file that cannot be used, with where the problem is.
///
/// Displays as `origin:line: key KEY: problem`, e.g.
/// `car.tir:12: key PCX1: bad number "1.2.x"` (the line and key parts are left out when
/// unknown).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TirError {
    /// The file path (for [`read_tir`]) or the name given to [`parse_tir`].
    pub origin: String,
    /// The 1-based line number, when the problem is on one line.
    pub line: Option<usize>,
    /// The key (upper case), when the problem concerns one entry.
    pub key: Option<String>,
    /// What is wrong.
    pub kind: TirErrorKind,
}

impl fmt::Display for TirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.origin)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        f.write_str(": ")?;
        if let Some(key) = &self.key {
            write!(f, "key {key}: ")?;
        }
        write!(f, "{}", self.kind)
    }
}

impl std::error::Error for TirError {}

/// Reads a `.tir` file: the bytes are decoded as Latin-1 (a UTF-8 byte-order mark is
/// dropped), then parsed by [`parse_tir`] with the path as origin.
///
/// # Errors
/// [`TirErrorKind::Io`] (naming the path) if the file cannot be read, otherwise those of
/// [`parse_tir`].
pub fn read_tir<T: Float>(path: &Path) -> Result<MagicFormula<T>, TirError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| TirError {
        origin: origin.clone(),
        line: None,
        key: None,
        kind: TirErrorKind::Io(e.to_string()),
    })?;
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF][..]).unwrap_or(&bytes);
    let text: String = bytes.iter().map(|&b| char::from(b)).collect();
    parse_tir(&text, &origin)
}

/// Parses the text of a `.tir` file into a Magic Formula tyre, in SI units.
///
/// `origin` names the text in errors (a file path or any label).
///
/// # Errors
/// A [`TirError`] naming the line and key for a syntax error ([`TirErrorKind::MissingEquals`],
/// [`TirErrorKind::BadHeader`], [`TirErrorKind::BadNumber`], [`TirErrorKind::BadString`]), an
/// unknown unit, an unsupported version, or a missing or implausible required coefficient
/// (see the module documentation).
pub fn parse_tir<T: Float>(text: &str, origin: &str) -> Result<MagicFormula<T>, TirError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = Reader::new(origin);
    // `None` before the first section header.
    let mut section: Option<String> = None;
    let mut known = true;
    let mut in_table = false;
    for (index, raw) in text.split('\n').enumerate() {
        let line_no = index + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('!') || line.starts_with('$') {
            continue;
        }
        if let Some(rest) = line.strip_prefix('[') {
            let Some((name, _)) = rest.split_once(']') else {
                return Err(reader.error(Some(line_no), None, TirErrorKind::BadHeader));
            };
            let name = name.trim().to_ascii_uppercase();
            in_table = TABLE_SECTIONS.contains(&name.as_str());
            known = in_table || KNOWN_SECTIONS.contains(&name.as_str());
            section = Some(name);
            continue;
        }
        if !known {
            continue;
        }
        if line.starts_with('{') {
            in_table = true;
            continue;
        }
        let Some((key, rest)) = line.split_once('=') else {
            if in_table {
                continue;
            }
            return Err(reader.error(Some(line_no), None, TirErrorKind::MissingEquals));
        };
        let key = key.trim().to_ascii_uppercase();
        reader.entry(section.as_deref().unwrap_or(""), &key, rest, line_no)?;
    }
    reader.finish()
}

/// A coefficient as read from the file, before the unit conversion.
#[derive(Debug)]
struct Entry {
    value: f64,
    line: usize,
    raw: String,
}

/// A value as written after `=` (comment removed).
#[derive(Debug)]
enum Value<'a> {
    /// A single-quoted string, quotes and surrounding blanks removed.
    Quoted(&'a str),
    /// Anything else, trimmed.
    Bare(&'a str),
}

impl<'a> Value<'a> {
    /// Splits the text after `=` into the value and the trailing `$` comment.
    fn of(rest: &'a str) -> Result<Self, TirErrorKind> {
        let rest = rest.trim_start();
        if let Some(quoted) = rest.strip_prefix('\'') {
            let Some((inner, after)) = quoted.split_once('\'') else {
                return Err(TirErrorKind::BadString);
            };
            let after = after.trim();
            if after.is_empty() || after.starts_with('$') {
                Ok(Value::Quoted(inner.trim()))
            } else {
                Err(TirErrorKind::BadString)
            }
        } else {
            Ok(Value::Bare(rest.split_once('$').map_or(rest, |(v, _)| v).trim()))
        }
    }

    /// The value as a finite number.
    fn number(&self) -> Result<f64, TirErrorKind> {
        match self {
            Value::Bare(text) => match text.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(TirErrorKind::BadNumber((*text).to_string())),
            },
            Value::Quoted(text) => Err(TirErrorKind::BadNumber(format!("'{text}'"))),
        }
    }

    /// The value as a non-empty string (quotes optional), upper case.
    fn word(&self) -> Result<String, TirErrorKind> {
        let (Value::Quoted(text) | Value::Bare(text)) = self;
        if text.is_empty() {
            Err(TirErrorKind::BadString)
        } else {
            Ok(text.to_ascii_uppercase())
        }
    }

    /// The value as written (for error messages).
    fn as_written(&self) -> String {
        match self {
            Value::Quoted(text) => format!("'{text}'"),
            Value::Bare(text) => (*text).to_string(),
        }
    }
}

/// The `[UNITS]` of a file, as factors to SI.
#[derive(Debug)]
struct Units {
    length: f64,
    force: f64,
    mass: f64,
    time: f64,
    /// `None`: the derived unit `force / length^2`.
    pressure: Option<f64>,
}

impl Units {
    /// The factor from the file's unit of `dim` to SI.
    fn factor(&self, dim: Dim) -> f64 {
        match dim {
            Dim::None => 1.0,
            Dim::Length => self.length,
            Dim::Force => self.force,
            Dim::Pressure => self.pressure.unwrap_or(self.force / (self.length * self.length)),
            Dim::Speed => self.length / self.time,
            Dim::Stiffness => self.force / self.length,
            Dim::Inertia => self.mass * self.length * self.length,
        }
    }
}

/// The SI factor of a `[UNITS]` entry (`quantity` and `unit` upper case), if known.
fn unit_factor(quantity: &str, unit: &str) -> Option<f64> {
    const LBF: f64 = 4.448_221_615_260_5; // N
    const LB: f64 = 0.453_592_37; // kg
    const INCH: f64 = 0.0254; // m
    let f = match (quantity, unit) {
        ("LENGTH", "METER" | "METERS" | "METRE" | "METRES" | "M") => 1.0,
        ("LENGTH", "MM" | "MILLIMETER" | "MILLIMETERS" | "MILLIMETRE") => 1e-3,
        ("LENGTH", "CM" | "CENTIMETER" | "CENTIMETERS" | "CENTIMETRE") => 1e-2,
        ("LENGTH", "KM" | "KILOMETER" | "KILOMETERS" | "KILOMETRE") => 1e3,
        ("LENGTH", "MILE" | "MILES") => 1609.344,
        ("LENGTH", "FOOT" | "FEET" | "FT") => 12.0 * INCH,
        ("LENGTH", "IN" | "INCH" | "INCHES") => INCH,
        ("FORCE", "NEWTON" | "NEWTONS" | "N") => 1.0,
        ("FORCE", "KN" | "KILONEWTON" | "KILONEWTONS") => 1e3,
        ("FORCE", "POUND_FORCE" | "LBF") => LBF,
        ("FORCE", "KPOUND_FORCE" | "KLBF") => 1e3 * LBF,
        ("FORCE", "DYNE") => 1e-5,
        ("FORCE", "OUNCE_FORCE") => LBF / 16.0,
        ("FORCE", "KG_FORCE" | "KGF") => 9.806_65,
        ("ANGLE", "RADIAN" | "RADIANS" | "RAD") => 1.0,
        ("ANGLE", "DEG" | "DEGREE" | "DEGREES") => core::f64::consts::PI / 180.0,
        ("MASS", "KG" | "KILOGRAM" | "KILOGRAMS") => 1.0,
        ("MASS", "GRAM" | "GRAMS" | "G") => 1e-3,
        ("MASS", "POUND_MASS" | "LBM") => LB,
        ("MASS", "KPOUND_MASS") => 1e3 * LB,
        ("MASS", "SLUG") => LBF / (12.0 * INCH),
        ("MASS", "OUNCE_MASS") => LB / 16.0,
        ("TIME", "SECOND" | "SECONDS" | "SEC" | "S") => 1.0,
        ("TIME", "MILLI" | "MILLISECOND" | "MILLISECONDS" | "MS") => 1e-3,
        ("TIME", "MIN" | "MINUTE" | "MINUTES") => 60.0,
        ("TIME", "HOUR" | "HOURS") => 3600.0,
        ("PRESSURE", "PASCAL" | "PA") => 1.0,
        ("PRESSURE", "KPA" | "KILOPASCAL") => 1e3,
        ("PRESSURE", "MPA" | "MEGAPASCAL") => 1e6,
        ("PRESSURE", "BAR") => 1e5,
        ("PRESSURE", "PSI") => LBF / (INCH * INCH),
        ("PRESSURE", "KSI") => 1e3 * LBF / (INCH * INCH),
        _ => return None,
    };
    Some(f)
}

/// The equations a `FITTYP` number selects.
fn fittyp_version(fittyp: f64) -> Option<MfVersion> {
    if fittyp == 6.0 || fittyp == 21.0 || fittyp == 52.0 {
        Some(MfVersion::Mf52)
    } else if fittyp == 61.0 || fittyp == 62.0 {
        Some(MfVersion::Mf6x)
    } else {
        None
    }
}

/// A [`TirError`].
fn make_error(
    origin: &str,
    line: Option<usize>,
    key: Option<&str>,
    kind: TirErrorKind,
) -> TirError {
    TirError { origin: origin.to_string(), line, key: key.map(str::to_string), kind }
}

/// What has been read so far.
#[derive(Debug)]
struct Reader<'o> {
    origin: &'o str,
    /// One slot per entry of [`KEYS`].
    values: Vec<Option<Entry>>,
    units: Units,
    /// The version `FITTYP` selects, and its line.
    fittyp: Option<(MfVersion, usize)>,
    /// The version `PROPERTY_FILE_FORMAT` selects (`None`: not a known format), and its line.
    format: Option<(Option<MfVersion>, usize)>,
    side: TireSide,
}

impl<'o> Reader<'o> {
    fn new(origin: &'o str) -> Self {
        Reader {
            origin,
            values: KEYS.iter().map(|_| None).collect(),
            units: Units { length: 1.0, force: 1.0, mass: 1.0, time: 1.0, pressure: None },
            fittyp: None,
            format: None,
            side: TireSide::Left,
        }
    }

    fn error(&self, line: Option<usize>, key: Option<&str>, kind: TirErrorKind) -> TirError {
        make_error(self.origin, line, key, kind)
    }

    /// Takes one `KEY = VALUE` line (`rest`: the text after `=`).
    fn entry(&mut self, section: &str, key: &str, rest: &str, line: usize) -> Result<(), TirError> {
        let origin = self.origin;
        let err = |kind| make_error(origin, Some(line), Some(key), kind);
        match (section, key) {
            ("UNITS", "LENGTH" | "FORCE" | "ANGLE" | "MASS" | "TIME" | "PRESSURE") => {
                let value = Value::of(rest).map_err(err)?;
                let unit = value.word().map_err(err)?;
                let Some(f) = unit_factor(key, &unit) else {
                    return Err(err(TirErrorKind::UnknownUnit(value.as_written())));
                };
                match key {
                    "LENGTH" => self.units.length = f,
                    "FORCE" => self.units.force = f,
                    "MASS" => self.units.mass = f,
                    "TIME" => self.units.time = f,
                    "PRESSURE" => self.units.pressure = Some(f),
                    // No stored coefficient is an angle: the unit is only checked.
                    _ => {}
                }
            }
            ("MODEL", "FITTYP") => {
                let fittyp = Value::of(rest).and_then(|v| v.number()).map_err(err)?;
                let Some(version) = fittyp_version(fittyp) else {
                    return Err(err(TirErrorKind::UnsupportedVersion));
                };
                self.fittyp = Some((version, line));
            }
            ("MODEL", "PROPERTY_FILE_FORMAT") => {
                let format = Value::of(rest).and_then(|v| v.word()).map_err(err)?;
                let version = match format.as_str() {
                    "PAC2002" | "MF_05" => Some(MfVersion::Mf52),
                    _ => None,
                };
                self.format = Some((version, line));
            }
            ("MODEL", "TYRESIDE") => {
                let side = Value::of(rest).and_then(|v| v.word()).map_err(err)?;
                self.side = match side.as_str() {
                    "LEFT" | "UNKNOWN" => TireSide::Left,
                    "RIGHT" => TireSide::Right,
                    _ => return Err(err(TirErrorKind::BadString)),
                };
            }
            _ => {
                let Some(index) = KEYS.iter().position(|k| k.section == section && k.key == key)
                else {
                    return Ok(());
                };
                let value = Value::of(rest).map_err(err)?;
                let number = value.number().map_err(err)?;
                if let Some(slot) = self.values.get_mut(index) {
                    *slot = Some(Entry { value: number, line, raw: value.as_written() });
                }
            }
        }
        Ok(())
    }

    /// Converts to SI, builds the tyre and checks it.
    fn finish<T: Float>(self) -> Result<MagicFormula<T>, TirError> {
        let mut coeffs = MfCoefficients::<T>::default();
        // The assigned values in SI (as stored in `T`), with their lines.
        let mut si: Vec<(&'static str, f64, usize)> = Vec::new();
        for (k, entry) in KEYS.iter().zip(&self.values) {
            let Some(entry) = entry else { continue };
            let value = T::of(entry.value * self.units.factor(k.dim));
            if !value.as_f64().is_finite() {
                return Err(self.error(
                    Some(entry.line),
                    Some(k.key),
                    TirErrorKind::BadNumber(entry.raw.clone()),
                ));
            }
            if let Some(slot) = coeffs.get_mut(k.key) {
                *slot = value;
            }
            si.push((k.key, value.as_f64(), entry.line));
        }
        let find = |key: &str| si.iter().find(|(k, _, _)| *k == key).map(|&(_, v, l)| (v, l));

        for key in ["FNOMIN", "UNLOADED_RADIUS"] {
            match find(key) {
                None => return Err(self.error(None, Some(key), TirErrorKind::MissingKey)),
                // Zero counts as missing (an unset default), a negative value as wrong.
                Some((v, line)) if v <= 0.0 => {
                    let kind =
                        if v < 0.0 { TirErrorKind::NonPositive } else { TirErrorKind::MissingKey };
                    return Err(self.error(Some(line), Some(key), kind));
                }
                Some(_) => {}
            }
        }

        let version = match (self.fittyp, self.format) {
            (Some((version, _)), _) => version,
            (None, Some((Some(version), _))) => version,
            (None, Some((None, line))) => {
                return Err(self.error(
                    Some(line),
                    Some("PROPERTY_FILE_FORMAT"),
                    TirErrorKind::UnsupportedVersion,
                ))
            }
            (None, None) => {
                return Err(self.error(None, Some("FITTYP"), TirErrorKind::UnsupportedVersion))
            }
        };

        // Positive: the required keys (absent is an error), then the optional ones.
        let must = POSITIVE_KEYS.iter().map(|k| (*k, true));
        let may = POSITIVE_IF_GIVEN.iter().map(|k| (*k, false));
        for (key, required) in must.chain(may) {
            match find(key) {
                None if required => {
                    return Err(self.error(None, Some(key), TirErrorKind::MissingKey))
                }
                Some((v, line)) if v <= 0.0 => {
                    return Err(self.error(Some(line), Some(key), TirErrorKind::NonPositive))
                }
                _ => {}
            }
        }
        for &(key, min, max, range) in RANGES {
            if let Some((v, line)) = find(key) {
                if !(min..=max).contains(&v) {
                    let kind = TirErrorKind::OutOfRange { value: format!("{v}"), range };
                    return Err(self.error(Some(line), Some(key), kind));
                }
            }
        }

        match find("PKY1") {
            None => return Err(self.error(None, Some("PKY1"), TirErrorKind::MissingKey)),
            Some((v, line)) if v >= 0.0 => {
                return Err(self.error(Some(line), Some("PKY1"), TirErrorKind::WrongSignConvention))
            }
            Some(_) => {}
        }

        let mf = MagicFormula { coeffs, version, side: self.side };
        // The slip stiffnesses over the loads a tyre carries (half to twice FNOMIN, Pacejka
        // 2012 4.E15 and 4.E25), per newton of load: road tyres have 10 to 40 per unit slip,
        // below `MIN_SLIP_STIFFNESS` (or not finite) is a tyre without longitudinal or lateral
        // force there (`PKY4 = 0`: no cornering stiffness; `PKY2 = 0`: `sin(PKY4 pi / 2)`,
        // none for the usual `PKY4` of 2).
        let fz0 = mf.coeffs.fnomin;
        for scale in [0.5, 1.0, 2.0] {
            let fz = fz0 * T::of(scale);
            let ky = Real::abs(mf.cornering_stiffness(fz));
            let kx = Real::abs(mf.slip_stiffness(fz));
            for (keys, k) in [("PKY1, PKY2, PKY4", ky), ("PKX1, PKX2, PKX3", kx)] {
                if !(k.as_f64().is_finite() && k.as_f64() >= MIN_SLIP_STIFFNESS * fz.as_f64()) {
                    let kind = TirErrorKind::NoSlipStiffness { keys, load: format!("{scale}") };
                    return Err(self.error(None, None, kind));
                }
            }
        }
        Ok(mf)
    }
}
