//! The `.tir` reader: the bundled files, the built-in thesis tyre, unit conversion, malformed
//! input (each error names its line and key) and a no-panic property test.

// Test helpers may panic (clippy's `allow-*-in-tests` covers only `#[test]` functions).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use dekf_core::tire::coefficients::Dim;
use dekf_core::tire::{
    parse_tir, read_tir, thesis_van, MagicFormula, MfCoefficients, MfVersion, TirError,
    TirErrorKind, TireSide,
};
use proptest::prelude::*;

const THESIS: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/tires/thesis_van_205_60R15_MF62.tir");
const SEDAN: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/tires/sedan_245_40R18_PAC2002.tir");

/// A small valid MF 6.2 file in SI units. Tests derive malformed files from it.
const MINIMAL: &str = "\
[MDI_HEADER]
FILE_TYPE = 'tir'
[UNITS]
LENGTH = 'meter'
FORCE = 'newton'
ANGLE = 'radians'
MASS = 'kg'
TIME = 'second'
[MODEL]
FITTYP = 62 $Magic Formula Version number
TYRESIDE = 'Left'
LONGVL = 16.7
[DIMENSION]
UNLOADED_RADIUS = 0.35
WIDTH = 0.205
[OPERATING_CONDITIONS]
INFLPRES = 220000
NOMPRES = 220000
[INERTIA]
MASS = 9.3
IYY = 0.736
[VERTICAL]
FNOMIN = 4000
VERTICAL_STIFFNESS = 209651.5
[LONGITUDINAL_COEFFICIENTS]
PCX1 = 1.579
PDX1 = 1.0422
PKX1 = 21.687
[LATERAL_COEFFICIENTS]
PCY1 = 1.3332
PDY1 = 0.8784
PKY1 = -15.314
PKY2 = 1.7044
[ALIGNING_COEFFICIENTS]
QCZ1 = 1.2793
QDZ1 = 0.08993
";

fn parse(text: &str) -> Result<MagicFormula<f64>, TirError> {
    parse_tir::<f64>(text, "test.tir")
}

/// `MINIMAL` with the line starting with `old` replaced by `new` (panics if absent).
fn with(old: &str, new: &str) -> String {
    assert!(MINIMAL.lines().any(|l| l.starts_with(old)), "{old} not in MINIMAL");
    MINIMAL
        .lines()
        .map(|l| if l.starts_with(old) { new.to_string() } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `MINIMAL` without the line starting with `old`.
fn without(old: &str) -> String {
    assert!(MINIMAL.lines().any(|l| l.starts_with(old)), "{old} not in MINIMAL");
    MINIMAL.lines().filter(|l| !l.starts_with(old)).collect::<Vec<_>>().join("\n")
}

/// The 1-based number of the first line of `text` starting with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines().position(|l| l.starts_with(start)).expect("line present") + 1
}

/// Asserts an error's kind, line and key.
fn assert_error(text: &str, kind: TirErrorKind, line: Option<usize>, key: Option<&str>) {
    let e = parse(text).expect_err("must be rejected");
    assert_eq!(e.kind, kind, "{e}");
    assert_eq!(e.line, line, "{e}");
    assert_eq!(e.key.as_deref(), key, "{e}");
    assert_eq!(e.origin, "test.tir");
}

/// Bytes decoded as Latin-1 (as `read_tir` does).
fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// A unique path in the temporary directory.
fn temp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dekf-tir-test-{}-{name}", std::process::id()))
}

// ---------------------------------------------------------------- the bundled files

#[test]
fn thesis_file_loads() {
    let mf = read_tir::<f64>(Path::new(THESIS)).unwrap();
    assert_eq!(mf.version, MfVersion::Mf6x);
    assert_eq!(mf.side, TireSide::Left);
    let c = &mf.coeffs;
    assert_eq!(c.fnomin, 4000.0);
    assert_eq!(c.unloaded_radius, 0.35);
    assert_eq!(c.pky1, -15.314);
    assert_eq!(c.pvy1, -0.006642);
    assert_eq!(c.pky4, 1.9896);
    assert_eq!(c.inflpres, 220000.0);
    assert_eq!(c.iyy, 0.736); // [INERTIA] IYY; [UNITS] MASS = 'kg' does not clash with [INERTIA] MASS
    assert_eq!(c.qdz1, 0.08993); // comment `$Peak trail Dpt = Dpt*(Fz/Fznom*R0)` contains `=`
    assert_eq!(c.lgax, 1.0); // absent scaling factor: default
}

#[test]
fn sedan_file_loads() {
    let mf = read_tir::<f64>(Path::new(SEDAN)).unwrap();
    assert_eq!(mf.version, MfVersion::Mf52); // PROPERTY_FILE_FORMAT = 'PAC2002', no FITTYP
    assert_eq!(mf.side, TireSide::Left); // 'LEFT'
    let c = &mf.coeffs;
    assert_eq!(c.lfzo, 0.81);
    assert_eq!(c.fnomin, 4850.0);
    assert_eq!(c.phy3, 0.031415);
    assert_eq!(c.unloaded_radius, 0.344);
    assert_eq!(c.pex4, -3.7604e-5);
    assert_eq!(c.ptx1, 2.3657); // PTX* in [LONGITUDINAL_COEFFICIENTS]
    assert_eq!(c.pty2, 1.9829); // PTY* in [LATERAL_COEFFICIENTS]
    assert_eq!(c.qdz1, 0.093509); // comment with `"` and `=`
    assert_eq!(c.longvl, 16.6);
    assert_eq!(c.pky4, 2.0); // MF 5.2 file: PKY4 absent, default 2
    assert_eq!(c.lkyc, 1.0); // MF 6.x scaling absent: default 1
}

#[test]
fn builtin_thesis_tyre_equals_file() {
    let file = read_tir::<f64>(Path::new(THESIS)).unwrap();
    let builtin = thesis_van::<f64>();
    // Field by field first, for a readable failure.
    for k in MfCoefficients::<f64>::KEYS {
        assert_eq!(builtin.coeffs.get(k.key), file.coeffs.get(k.key), "{}", k.key);
    }
    assert_eq!(builtin.coeffs, file.coeffs);
    assert_eq!(builtin.version, file.version);
    assert_eq!(builtin.side, file.side);
    assert_eq!(builtin, file);
}

#[test]
fn builtin_thesis_tyre_equals_file_f32() {
    let file = read_tir::<f32>(Path::new(THESIS)).unwrap();
    assert_eq!(thesis_van::<f32>(), file);
}

// ---------------------------------------------------------------- units

/// The SI factor of the test's non-SI units: mm, kN, kPa, gram, minute.
fn test_factor(dim: Dim) -> f64 {
    match dim {
        Dim::None => 1.0,
        Dim::Length => 1e-3,
        Dim::Force => 1e3,
        Dim::Pressure => 1e3,
        Dim::Speed => 1e-3 / 60.0,
        Dim::Stiffness => 1e3 / 1e-3,
        Dim::Inertia => 1e-3 * 1e-3 * 1e-3,
    }
}

#[test]
fn units_convert_every_dimensional_entry() {
    // The thesis file rewritten in mm, kN, kPa, gram and minute.
    let text = std::fs::read_to_string(THESIS).unwrap();
    let mut section = String::new();
    let mut converted = 0;
    let mut out = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix('[') {
            section = name.trim_end_matches(']').to_string();
            out.push(line.to_string());
            if section == "UNITS" {
                out.push("PRESSURE = 'kPa'".to_string());
            }
            continue;
        }
        let new = match t.split_once('=') {
            Some((key, _)) if section == "UNITS" => match key.trim() {
                "LENGTH" => "LENGTH = 'mm'".to_string(),
                "FORCE" => "FORCE = 'kN'".to_string(),
                "MASS" => "MASS = 'gram'".to_string(),
                "TIME" => "TIME = 'min'".to_string(),
                _ => line.to_string(),
            },
            Some((key, rest)) => {
                let key = key.trim();
                let entry = MfCoefficients::<f64>::KEYS
                    .iter()
                    .find(|k| k.key == key && k.section == section && k.dim != Dim::None);
                match entry {
                    Some(k) => {
                        let value: f64 = rest.split('$').next().unwrap().trim().parse().unwrap();
                        converted += 1;
                        format!("{key} = {:e} $converted", value / test_factor(k.dim))
                    }
                    None => line.to_string(),
                }
            }
            None => line.to_string(),
        };
        out.push(new);
    }
    assert_eq!(converted, 13, "every dimensional coefficient of the thesis file rewritten");
    let si = read_tir::<f64>(Path::new(THESIS)).unwrap();
    let other = parse(&out.join("\n")).unwrap();
    for k in MfCoefficients::<f64>::KEYS {
        let (a, b) = (si.coeffs.get(k.key).unwrap(), other.coeffs.get(k.key).unwrap());
        assert_relative_eq!(a, b, max_relative = 1e-12);
    }
}

#[test]
fn units_mm_kn_kpa_small_file() {
    let text = MINIMAL
        .replace("LENGTH = 'meter'", "LENGTH = 'mm'")
        .replace("FORCE = 'newton'", "FORCE = 'kN'")
        .replace("TIME = 'second'", "TIME = 'second'\nPRESSURE = 'kPa'")
        .replace("UNLOADED_RADIUS = 0.35", "UNLOADED_RADIUS = 350")
        .replace("WIDTH = 0.205", "WIDTH = 205")
        .replace("INFLPRES = 220000", "INFLPRES = 220")
        .replace("NOMPRES = 220000", "NOMPRES = 220")
        .replace("IYY = 0.736", "IYY = 736000")
        .replace("FNOMIN = 4000", "FNOMIN = 4")
        .replace("VERTICAL_STIFFNESS = 209651.5", "VERTICAL_STIFFNESS = 0.2096515")
        .replace("LONGVL = 16.7", "LONGVL = 16700");
    let si = parse(MINIMAL).unwrap();
    let mm = parse(&text).unwrap();
    assert_relative_eq!(mm.coeffs.unloaded_radius, 0.35, max_relative = 1e-14);
    assert_relative_eq!(mm.coeffs.fnomin, 4000.0, max_relative = 1e-14);
    assert_relative_eq!(mm.coeffs.inflpres, 220000.0, max_relative = 1e-14);
    assert_relative_eq!(mm.coeffs.vertical_stiffness, 209651.5, max_relative = 1e-14);
    for k in MfCoefficients::<f64>::KEYS {
        let (a, b) = (si.coeffs.get(k.key).unwrap(), mm.coeffs.get(k.key).unwrap());
        assert_relative_eq!(a, b, max_relative = 1e-12);
    }
    // Dimensionless coefficients are untouched.
    assert_eq!(mm.coeffs.pky1, -15.314);
}

#[test]
fn units_pressure_defaults_to_force_per_area() {
    // No PRESSURE entry: N/mm^2 (= MPa) for a file in mm and newton.
    let text = MINIMAL
        .replace("LENGTH = 'meter'", "LENGTH = 'mm'")
        .replace("UNLOADED_RADIUS = 0.35", "UNLOADED_RADIUS = 350")
        .replace("INFLPRES = 220000", "INFLPRES = 0.22");
    let mf = parse(&text).unwrap();
    assert_relative_eq!(mf.coeffs.inflpres, 220000.0, max_relative = 1e-14);
    assert_relative_eq!(mf.coeffs.unloaded_radius, 0.35, max_relative = 1e-14);
}

#[test]
fn units_section_after_the_data() {
    let units = "[UNITS]\nLENGTH = 'cm'\nFORCE = 'newton'\n";
    let text = format!(
        "{}\n{units}",
        MINIMAL
            .replace("[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\n", "")
            .replace("UNLOADED_RADIUS = 0.35", "UNLOADED_RADIUS = 35")
    );
    let mf = parse(&text).unwrap();
    assert_relative_eq!(mf.coeffs.unloaded_radius, 0.35, max_relative = 1e-14);
    assert_relative_eq!(mf.coeffs.width, 0.00205, max_relative = 1e-14);
}

#[test]
fn units_imperial_and_case_insensitive() {
    let text = MINIMAL
        .replace("LENGTH = 'meter'", "length = 'IN'")
        .replace("FORCE = 'newton'", "FORCE = 'Pound_Force'")
        .replace("ANGLE = 'radians'", "ANGLE = 'deg'")
        .replace("TIME = 'second'", "TIME = 'second'\nPRESSURE = 'psi'")
        .replace("UNLOADED_RADIUS = 0.35", "UNLOADED_RADIUS = 13.78")
        .replace("INFLPRES = 220000", "INFLPRES = 32");
    let mf = parse(&text).unwrap();
    assert_relative_eq!(mf.coeffs.unloaded_radius, 13.78 * 0.0254, max_relative = 1e-14);
    assert_relative_eq!(mf.coeffs.fnomin, 4000.0 * 4.4482216152605, max_relative = 1e-14);
    assert_relative_eq!(mf.coeffs.inflpres, 32.0 * 6894.757293168361, max_relative = 1e-12);
}

#[test]
fn unknown_unit_is_an_error() {
    let text = with("LENGTH", "LENGTH = 'furlong'");
    assert_error(
        &text,
        TirErrorKind::UnknownUnit("'furlong'".into()),
        Some(line_of(&text, "LENGTH")),
        Some("LENGTH"),
    );
    let text = with("FORCE", "FORCE   = 'stone' $weight");
    assert_error(
        &text,
        TirErrorKind::UnknownUnit("'stone'".into()),
        Some(line_of(&text, "FORCE")),
        Some("FORCE"),
    );
}

// ---------------------------------------------------------------- model

fn version_of(model: &str) -> Result<MfVersion, TirError> {
    parse(&with("FITTYP", model)).map(|mf| mf.version)
}

#[test]
fn model_version_selection() {
    for (fittyp, version) in [
        ("6", MfVersion::Mf52),
        ("21", MfVersion::Mf52),
        ("52", MfVersion::Mf52),
        ("61", MfVersion::Mf6x),
        ("62", MfVersion::Mf6x),
        ("62.0", MfVersion::Mf6x),
    ] {
        assert_eq!(version_of(&format!("FITTYP = {fittyp}")).unwrap(), version, "{fittyp}");
    }
    assert_eq!(version_of("PROPERTY_FILE_FORMAT = 'PAC2002'").unwrap(), MfVersion::Mf52);
    assert_eq!(version_of("PROPERTY_FILE_FORMAT = 'mf_05'").unwrap(), MfVersion::Mf52);
    // FITTYP wins over PROPERTY_FILE_FORMAT.
    assert_eq!(version_of("PROPERTY_FILE_FORMAT = 'USER'\nFITTYP = 61").unwrap(), MfVersion::Mf6x);
}

#[test]
fn unknown_fittyp_is_an_error() {
    let text = with("FITTYP", "FITTYP = 7 $Magic Formula Version number");
    assert_error(
        &text,
        TirErrorKind::UnsupportedVersion,
        Some(line_of(&text, "FITTYP")),
        Some("FITTYP"),
    );
}

#[test]
fn unknown_property_file_format_or_no_version_is_an_error() {
    let text = with("FITTYP", "PROPERTY_FILE_FORMAT = 'USER'");
    assert_error(
        &text,
        TirErrorKind::UnsupportedVersion,
        Some(line_of(&text, "PROPERTY_FILE_FORMAT")),
        Some("PROPERTY_FILE_FORMAT"),
    );
    assert_error(&without("FITTYP"), TirErrorKind::UnsupportedVersion, None, Some("FITTYP"));
}

#[test]
fn tyre_side() {
    let side = |line: &str| parse(&with("TYRESIDE", line)).map(|mf| mf.side);
    assert_eq!(side("TYRESIDE = 'Left'").unwrap(), TireSide::Left);
    assert_eq!(side("TYRESIDE = 'RIGHT' $mounted side").unwrap(), TireSide::Right);
    assert_eq!(side("TYRESIDE = 'UNKNOWN'").unwrap(), TireSide::Left);
    assert_eq!(parse(&without("TYRESIDE")).unwrap().side, TireSide::Left);
    let text = with("TYRESIDE", "TYRESIDE = 'MIDDLE'");
    assert_error(
        &text,
        TirErrorKind::BadString,
        Some(line_of(&text, "TYRESIDE")),
        Some("TYRESIDE"),
    );
}

// ---------------------------------------------------------------- syntax

#[test]
fn minimal_file_loads_with_defaults() {
    let mf = parse(MINIMAL).unwrap();
    let d = MfCoefficients::<f64>::default();
    assert_eq!(mf.version, MfVersion::Mf6x);
    assert_eq!(mf.coeffs.pcx1, 1.579);
    // Missing scaling factors and other coefficients keep the defaults.
    assert_eq!(mf.coeffs.lfzo, 1.0);
    assert_eq!(mf.coeffs.lmuy, 1.0);
    assert_eq!(mf.coeffs.lmuv, d.lmuv);
    assert_eq!(mf.coeffs.pky4, 2.0);
    assert_eq!(mf.coeffs.vxlow, d.vxlow);
    assert_eq!(mf.coeffs.rby1, 0.0);
}

#[test]
fn missing_equals_is_an_error() {
    let text = with("PDX1", "PDX1 1.0422");
    assert_error(&text, TirErrorKind::MissingEquals, Some(line_of(&text, "PDX1")), None);
}

#[test]
fn bad_numbers_are_errors() {
    for bad in ["1.2.3", "abc", "1.2.x", "'1.5'", "", "1,5", "inf", "NaN", "1.0 2.0"] {
        let text = with("PCX1", &format!("PCX1 = {bad} $shape"));
        let e = parse(&text).expect_err(bad);
        assert_eq!(e.kind, TirErrorKind::BadNumber(bad.to_string()), "{bad}");
        assert_eq!(e.line, Some(line_of(&text, "PCX1")));
        assert_eq!(e.key.as_deref(), Some("PCX1"));
    }
    let text = with("PCX1", "PCX1 = 1.2.x");
    let line = line_of(&text, "PCX1");
    assert_eq!(
        parse(&text).unwrap_err().to_string(),
        format!("test.tir:{line}: key PCX1: bad number \"1.2.x\"")
    );
    // Numbers in the accepted forms.
    for (good, value) in
        [("2.1585E-4", 2.1585e-4), ("-3.7604e-005", -3.7604e-5), ("+2", 2.0), ("815", 815.0)]
    {
        let mf = parse(&with("PDX1", &format!("PDX1 = 1.0422\nPDX2 = {good}"))).unwrap();
        assert_eq!(mf.coeffs.pdx2, value, "{good}");
    }
}

#[test]
fn bad_numbers_in_unknown_keys_are_ignored() {
    let text = with("PDX1", "PDX1 = 1.0422\nPDX99 = not a number\nRIM_RADIUS = 'x'");
    assert!(parse(&text).is_ok());
}

#[test]
fn overflow_after_unit_conversion_is_an_error() {
    let text = with("LENGTH", "LENGTH = 'km'").replace("WIDTH = 0.205", "WIDTH = 1e307");
    assert_error(
        &text,
        TirErrorKind::BadNumber("1e307".into()),
        Some(line_of(&text, "WIDTH")),
        Some("WIDTH"),
    );
    // Overflows f32 only.
    let text = with("WIDTH", "WIDTH = 1e300");
    assert!(parse(&text).is_ok());
    let e = parse_tir::<f32>(&text, "test.tir").unwrap_err();
    assert_eq!(e.kind, TirErrorKind::BadNumber("1e300".into()));
    assert_eq!(e.key.as_deref(), Some("WIDTH"));
}

#[test]
fn unterminated_string_is_an_error() {
    let text = with("TYRESIDE", "TYRESIDE = 'Left");
    assert_error(
        &text,
        TirErrorKind::BadString,
        Some(line_of(&text, "TYRESIDE")),
        Some("TYRESIDE"),
    );
    let text = with("LENGTH", "LENGTH = 'meter' 'mm'");
    assert_error(&text, TirErrorKind::BadString, Some(line_of(&text, "LENGTH")), Some("LENGTH"));
}

#[test]
fn bad_header_is_an_error() {
    let text = with("[VERTICAL]", "[VERTICAL");
    assert_error(&text, TirErrorKind::BadHeader, Some(line_of(&text, "[VERTICAL")), None);
}

#[test]
fn missing_fnomin_is_an_error() {
    assert_error(&without("FNOMIN"), TirErrorKind::MissingKey, None, Some("FNOMIN"));
    let text = with("FNOMIN", "FNOMIN = 0");
    assert_error(&text, TirErrorKind::MissingKey, Some(line_of(&text, "FNOMIN")), Some("FNOMIN"));
    let text = with("FNOMIN", "FNOMIN = -4000");
    assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, "FNOMIN")), Some("FNOMIN"));
}

#[test]
fn missing_unloaded_radius_is_an_error() {
    assert_error(
        &without("UNLOADED_RADIUS"),
        TirErrorKind::MissingKey,
        None,
        Some("UNLOADED_RADIUS"),
    );
    let text = with("UNLOADED_RADIUS", "UNLOADED_RADIUS = 0.0");
    assert_error(
        &text,
        TirErrorKind::MissingKey,
        Some(line_of(&text, "UNLOADED_RADIUS")),
        Some("UNLOADED_RADIUS"),
    );
}

#[test]
fn non_positive_shape_factors_are_errors() {
    let text = with("PCY1", "PCY1 = 0");
    assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, "PCY1")), Some("PCY1"));
    let text = with("PCX1", "PCX1 = -1");
    assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, "PCX1")), Some("PCX1"));
    let line = line_of(&text, "PCX1");
    assert_eq!(
        parse(&text).unwrap_err().to_string(),
        format!("test.tir:{line}: key PCX1: must be > 0")
    );
    for key in ["PDX1", "PDY1", "QCZ1"] {
        let text = with(key, &format!("{key} = -0.5"));
        assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, key)), Some(key));
        assert_error(&without(key), TirErrorKind::MissingKey, None, Some(key));
    }
}

#[test]
fn a_tyre_without_longitudinal_slip_stiffness_is_an_error() {
    assert_error(&without("PKX1"), TirErrorKind::MissingKey, None, Some("PKX1"));
    let text = with("PKX1", "PKX1 = 0");
    assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, "PKX1")), Some("PKX1"));
}

#[test]
fn scaling_factors_and_reference_speed_must_be_positive_when_given() {
    for key in ["LONGVL", "LFZO", "LMUX", "LMUY", "LKX", "LKY", "LCX", "LCY"] {
        for bad in ["0", "-1"] {
            // After the PKY1 line, in its section or not: keys are matched by section, so
            // the scaling factors go into theirs.
            let text = if key == "LONGVL" {
                with("LONGVL", &format!("LONGVL = {bad}"))
            } else {
                format!("{MINIMAL}[SCALING_COEFFICIENTS]\n{key} = {bad}\n")
            };
            assert_error(&text, TirErrorKind::NonPositive, Some(line_of(&text, key)), Some(key));
        }
    }
    // Given and positive, or not given (the default 1): fine.
    parse(&format!("{MINIMAL}[SCALING_COEFFICIENTS]\nLMUY = 0.3\n")).unwrap();
}

#[test]
fn implausible_radius_load_and_friction_are_errors_in_si() {
    let out = |value: &str, range: &'static str| TirErrorKind::OutOfRange {
        value: value.to_owned(),
        range,
    };
    // A radius of 30 m: a file in centimetres that says metres.
    let text = with("UNLOADED_RADIUS", "UNLOADED_RADIUS = 30");
    let line = line_of(&text, "UNLOADED_RADIUS");
    assert_error(&text, out("30", "0.1 to 2.5 m"), Some(line), Some("UNLOADED_RADIUS"));
    assert_eq!(
        parse(&text).unwrap_err().to_string(),
        format!(
            "test.tir:{line}: key UNLOADED_RADIUS: 30 is outside 0.1 to 2.5 m (in SI, after \
             [UNITS]): a typo or a unit slip"
        )
    );
    // The same number in millimetres is a radius too small, and 350 mm is fine.
    let mm = |r: &str| {
        with("LENGTH = 'meter'", "LENGTH = 'mm'")
            .replace("UNLOADED_RADIUS = 0.35", &format!("UNLOADED_RADIUS = {r}"))
            .replace("WIDTH = 0.205", "WIDTH = 205")
    };
    let text = mm("30");
    assert_error(
        &text,
        out("0.03", "0.1 to 2.5 m"),
        Some(line_of(&text, "UNLOADED_RADIUS")),
        Some("UNLOADED_RADIUS"),
    );
    assert!(parse(&mm("350")).is_ok(), "{:?}", parse(&mm("350")).err());
    let text = with("FNOMIN", "FNOMIN = 4");
    assert_error(&text, out("4", "100 N to 1 MN"), Some(line_of(&text, "FNOMIN")), Some("FNOMIN"));
    for key in ["PDX1", "PDY1"] {
        let text = with(key, &format!("{key} = 50"));
        let range = "0 to 5 (a peak friction coefficient)";
        assert_error(&text, out("50", range), Some(line_of(&text, key)), Some(key));
    }
}

#[test]
fn a_tyre_without_slip_stiffness_at_its_loads_is_an_error() {
    let none = |keys: &'static str, load: &str| TirErrorKind::NoSlipStiffness {
        keys,
        load: load.to_owned(),
    };
    // PKY4 = 0: Ky = PKY1 Fz0 sin(0) (4.E25); PKY2 = 0: Fz / (PKY2 Fz0) is infinite and Ky
    // PKY1 Fz0 sin(PKY4 pi / 2), zero to rounding for PKY4 = 2.
    let text = format!("{MINIMAL}[LATERAL_COEFFICIENTS]\nPKY4 = 0\n");
    assert_error(&text, none("PKY1, PKY2, PKY4", "0.5"), None, None);
    let text = with("PKY2", "PKY2 = 0");
    assert_error(&text, none("PKY1, PKY2, PKY4", "0.5"), None, None);
    // Kx = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) (4.E15): zero at twice FNOMIN for PKX2 = -PKX1.
    let text = format!("{MINIMAL}[LONGITUDINAL_COEFFICIENTS]\nPKX2 = -21.687\n");
    assert_error(&text, none("PKX1, PKX2, PKX3", "2"), None, None);
    assert!(parse(&text).unwrap_err().to_string().contains("(or not finite) at 2 x FNOMIN"));
}

#[test]
fn positive_pky1_is_a_sign_convention_error() {
    let text = with("PKY1", "PKY1 = 15.314");
    assert_error(
        &text,
        TirErrorKind::WrongSignConvention,
        Some(line_of(&text, "PKY1")),
        Some("PKY1"),
    );
    assert_error(&without("PKY1"), TirErrorKind::MissingKey, None, Some("PKY1"));
}

#[test]
fn unknown_sections_and_keys_are_tolerated() {
    let text = format!(
        "$ a comment\nFILE_NOTE = 'before any section'\n{}\n[GOODYEAR]\nthis line has no equals sign\n\
         PCX1 = -99\n{{a b}}\n1 2\n[LATERAL_COEFFICIENTS]\nFOO_BAR = 3\nPKY99 = 'x'\n\
         [OVERTURNING_COEFFICIENTS]\nQSX1 = -0.007773\n",
        MINIMAL
    );
    let mf = parse(&text).unwrap();
    assert_eq!(mf.coeffs.pcx1, 1.579);
    assert_eq!(mf, parse(MINIMAL).unwrap());
}

#[test]
fn keys_are_matched_by_section() {
    // FNOMIN belongs to [VERTICAL]; in [DIMENSION] it is an unknown key.
    let text = with("WIDTH", "WIDTH = 0.205\nFNOMIN = 1\nPCX1 = 5");
    let mf = parse(&text).unwrap();
    assert_eq!(mf.coeffs.fnomin, 4000.0);
    assert_eq!(mf.coeffs.pcx1, 1.579);
    // [UNITS] MASS is a unit, [INERTIA] MASS a number: both accepted.
    assert!(MINIMAL.contains("MASS = 'kg'") && MINIMAL.contains("MASS = 9.3"));
}

#[test]
fn section_headers_are_case_insensitive() {
    let text = MINIMAL
        .replace("[LATERAL_COEFFICIENTS]", "[lateral_coefficients]")
        .replace("[UNITS]", "[Units]")
        .replace("PCY1 =", "pcy1 =");
    let mf = parse(&text).unwrap();
    assert_eq!(mf.coeffs.pcy1, 1.3332);
    assert_eq!(mf, parse(MINIMAL).unwrap());
}

#[test]
fn tables_are_skipped() {
    let text = format!(
        "{MINIMAL}[SHAPE]\n{{radial width}}\n 1.0    0.0\n 1.0    0.4\n[DEFLECTION_LOAD_CURVE]\n\
         {{pen       fz}}\n0.000     0.0\n0.001   212.0\n[BOTTOMING_CURVE]\n0 0\n"
    );
    assert_eq!(parse(&text).unwrap(), parse(MINIMAL).unwrap());
}

#[test]
fn crlf_and_tabs() {
    let text = MINIMAL.replace(" = ", " \t=\t ").replace('\n', "\r\n");
    assert!(text.contains("PCX1 \t=\t 1.579\r\n"));
    assert_eq!(parse(&text).unwrap(), parse(MINIMAL).unwrap());
    // Leading tabs and trailing blanks, a UTF-8 byte-order mark.
    let text = format!("\u{feff}{}", MINIMAL.replace('\n', " \t\n\t"));
    assert_eq!(parse(&text).unwrap(), parse(MINIMAL).unwrap());
}

#[test]
fn dollar_comment_with_equals_and_quote() {
    let text = with("QDZ1", "QDZ1 = 0.093509   $Peak trail Dpt\" = Dpt*(Fz/Fznom*R0) 'x' $ y");
    assert_eq!(parse(&text).unwrap().coeffs.qdz1, 0.093509);
    let text = with("TYRESIDE", "TYRESIDE = 'Right' $it's = \"the\" side");
    assert_eq!(parse(&text).unwrap().side, TireSide::Right);
    // A `$` inside a quoted string is not a comment.
    let text = with("FILE_TYPE", "FILE_TYPE = 'ti$r' $ comment");
    assert!(parse(&text).is_ok());
}

#[test]
fn empty_file_is_an_error() {
    for text in ["", "\n\n", "$ only a comment\n! and another\n", "[UNITS]\n"] {
        let e = parse(text).unwrap_err();
        assert_eq!(e.kind, TirErrorKind::MissingKey, "{text:?}");
        assert_eq!(e.key.as_deref(), Some("FNOMIN"));
        assert_eq!(e.line, None);
    }
}

#[test]
fn random_bytes_are_an_error_not_a_panic() {
    let bytes: Vec<u8> =
        (0u32..4096).map(|i| (i.wrapping_mul(2_654_435_761) >> 13).to_le_bytes()[0]).collect();
    assert!(std::str::from_utf8(&bytes).is_err(), "the sample must be invalid UTF-8");
    let path = temp_path("random.tir");
    std::fs::write(&path, &bytes).unwrap();
    let result = read_tir::<f64>(&path);
    std::fs::remove_file(&path).unwrap();
    let e = result.unwrap_err();
    assert_eq!(e.origin, path.display().to_string());
    assert!(parse(&latin1(&bytes)).is_err());
    assert!(parse(&String::from_utf8_lossy(&bytes)).is_err());
}

#[test]
fn latin1_file_reads() {
    // A comment in Latin-1 (0xE9 = e acute) is not valid UTF-8 but must be read.
    let mut bytes = b"! fitted by Ren\xE9\n".to_vec();
    bytes.extend_from_slice(MINIMAL.as_bytes());
    let path = temp_path("latin1.tir");
    std::fs::write(&path, &bytes).unwrap();
    let result = read_tir::<f64>(&path);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(result.unwrap(), parse(MINIMAL).unwrap());
}

#[test]
fn nonexistent_path_is_an_io_error_naming_the_path() {
    let path = temp_path("does/not/exist.tir");
    let e = read_tir::<f64>(&path).unwrap_err();
    assert!(matches!(e.kind, TirErrorKind::Io(_)), "{e:?}");
    assert_eq!(e.origin, path.display().to_string());
    assert_eq!(e.line, None);
    assert_eq!(e.key, None);
    assert!(e.to_string().starts_with(&path.display().to_string()), "{e}");
    // A std::error::Error.
    let boxed: Box<dyn std::error::Error> = Box::new(e);
    assert!(boxed.to_string().contains("exist.tir"));
}

#[test]
fn error_display_without_line_or_key() {
    let e = parse(&without("FNOMIN")).unwrap_err();
    assert_eq!(e.to_string(), "test.tir: key FNOMIN: required entry missing or zero");
    let text = with("PDX1", "PDX1 1.0422");
    let line = line_of(&text, "PDX1");
    assert!(parse(&text)
        .unwrap_err()
        .to_string()
        .starts_with(&format!("test.tir:{line}: expected")));
}

// ---------------------------------------------------------------- no panics

/// Lines that look like `.tir` content, to reach past the first syntax error.
fn tir_like_line() -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec![
        "FNOMIN",
        "UNLOADED_RADIUS",
        "PCX1",
        "PCY1",
        "PKY1",
        "QCZ1",
        "PDX1",
        "PDY1",
        "LENGTH",
        "FORCE",
        "PRESSURE",
        "TIME",
        "MASS",
        "FITTYP",
        "TYRESIDE",
        "PROPERTY_FILE_FORMAT",
        "WIDTH",
        "LONGVL",
        "IYY",
        "X",
    ]);
    let section = prop::sample::select(vec![
        "[UNITS]",
        "[MODEL]",
        "[VERTICAL]",
        "[DIMENSION]",
        "[LATERAL_COEFFICIENTS]",
        "[LONGITUDINAL_COEFFICIENTS]",
        "[ALIGNING_COEFFICIENTS]",
        "[SHAPE]",
        "[INERTIA]",
        "[GOODYEAR]",
        "[",
        "{a b}",
    ]);
    let value = prop_oneof![
        any::<f64>().prop_map(|x| x.to_string()),
        (-1e3f64..1e3).prop_map(|x| format!("{x:e}")),
        prop::sample::select(vec![
            "'meter'",
            "'mm'",
            "'kN'",
            "'kPa'",
            "'min'",
            "'LEFT'",
            "'RIGHT'",
            "62",
            "52",
            "'PAC2002'",
            "'",
            "''",
            "1e308",
            "-0",
            "$",
            "= =",
        ])
        .prop_map(str::to_string),
        ".{0,12}",
    ];
    prop_oneof![
        section.prop_map(str::to_string),
        (key, value, ".{0,6}").prop_map(|(k, v, c)| format!("{k} = {v} ${c}")),
        ".{0,20}",
    ]
}

proptest! {
    #[test]
    fn never_panics_on_strings(text in ".{0,400}") {
        let _ = parse_tir::<f64>(&text, "p");
        let _ = parse_tir::<f32>(&text, "p");
    }

    #[test]
    fn never_panics_on_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let _ = parse_tir::<f64>(&latin1(&bytes), "p");
        let _ = parse_tir::<f64>(&String::from_utf8_lossy(&bytes), "p");
    }

    #[test]
    fn never_panics_on_tir_like_text(
        lines in prop::collection::vec(tir_like_line(), 0..60),
        crlf in any::<bool>(),
    ) {
        let text = lines.join(if crlf { "\r\n" } else { "\n" });
        let _ = parse_tir::<f64>(&text, "p");
        let _ = parse_tir::<f32>(&text, "p");
    }

    #[test]
    fn never_panics_on_mutated_minimal_file(
        cut in 0usize..2000,
        insert in ".{0,8}",
    ) {
        // Splice arbitrary text into a valid file (at a char boundary).
        let at = MINIMAL.char_indices().map(|(i, _)| i).nth(cut % MINIMAL.len()).unwrap_or(0);
        let text = format!("{}{insert}{}", &MINIMAL[..at], &MINIMAL[at..]);
        if let Ok(mf) = parse_tir::<f64>(&text, "p") {
            prop_assert!(mf.coeffs.fnomin > 0.0 && mf.coeffs.unloaded_radius > 0.0);
            prop_assert!(mf.coeffs.pky1 < 0.0);
        }
    }
}
