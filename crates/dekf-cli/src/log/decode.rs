//! A fast path for decoding the JSON input messages (`dekf.Imu`, `dekf.WheelSpeeds`,
//! `dekf.Steering`, `dekf.WheelTorques`, `dekf.Truth`): one pass over the bytes for a flat
//! object of known number fields and the `timestamp` object, no serde dispatch.
//!
//! It gives exactly what `serde_json::from_slice` gives for the message structs, or `None`:
//! every input it is not sure of (a missing, duplicate or unknown member, a key with an escape,
//! a number serde_json would take another path for, any syntax error) returns `None`, and the
//! reader then decodes with serde_json, so every error message and every odd-but-valid input
//! behaves as before. Numbers are converted as serde_json 1 does without its `float_roundtrip`
//! feature (the workspace does not enable it): the decimal significand, as long as it fits a
//! `u64`, times or divided by the power of ten from the same table (a decimal exponent beyond
//! it, below 1e-308, goes to serde_json); the tests below compare both on many inputs.

use super::json::{ImuMsg, Stamp, SteeringMsg, TruthMsg, WheelSpeedsMsg, WheelTorquesMsg};

/// serde_json's `POW10` table: the literals `1e0 ..= 1e308`, each the f64 nearest to it.
#[rustfmt::skip]
static POW10: [f64; 309] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27, 1e28, 1e29, 1e30, 1e31, 1e32,
    1e33, 1e34, 1e35, 1e36, 1e37, 1e38, 1e39, 1e40, 1e41, 1e42, 1e43, 1e44, 1e45, 1e46, 1e47, 1e48,
    1e49, 1e50, 1e51, 1e52, 1e53, 1e54, 1e55, 1e56, 1e57, 1e58, 1e59, 1e60, 1e61, 1e62, 1e63, 1e64,
    1e65, 1e66, 1e67, 1e68, 1e69, 1e70, 1e71, 1e72, 1e73, 1e74, 1e75, 1e76, 1e77, 1e78, 1e79, 1e80,
    1e81, 1e82, 1e83, 1e84, 1e85, 1e86, 1e87, 1e88, 1e89, 1e90, 1e91, 1e92, 1e93, 1e94, 1e95, 1e96,
    1e97, 1e98, 1e99, 1e100, 1e101, 1e102, 1e103, 1e104, 1e105, 1e106, 1e107, 1e108, 1e109, 1e110,
    1e111, 1e112, 1e113, 1e114, 1e115, 1e116, 1e117, 1e118, 1e119, 1e120, 1e121, 1e122, 1e123,
    1e124, 1e125, 1e126, 1e127, 1e128, 1e129, 1e130, 1e131, 1e132, 1e133, 1e134, 1e135, 1e136,
    1e137, 1e138, 1e139, 1e140, 1e141, 1e142, 1e143, 1e144, 1e145, 1e146, 1e147, 1e148, 1e149,
    1e150, 1e151, 1e152, 1e153, 1e154, 1e155, 1e156, 1e157, 1e158, 1e159, 1e160, 1e161, 1e162,
    1e163, 1e164, 1e165, 1e166, 1e167, 1e168, 1e169, 1e170, 1e171, 1e172, 1e173, 1e174, 1e175,
    1e176, 1e177, 1e178, 1e179, 1e180, 1e181, 1e182, 1e183, 1e184, 1e185, 1e186, 1e187, 1e188,
    1e189, 1e190, 1e191, 1e192, 1e193, 1e194, 1e195, 1e196, 1e197, 1e198, 1e199, 1e200, 1e201,
    1e202, 1e203, 1e204, 1e205, 1e206, 1e207, 1e208, 1e209, 1e210, 1e211, 1e212, 1e213, 1e214,
    1e215, 1e216, 1e217, 1e218, 1e219, 1e220, 1e221, 1e222, 1e223, 1e224, 1e225, 1e226, 1e227,
    1e228, 1e229, 1e230, 1e231, 1e232, 1e233, 1e234, 1e235, 1e236, 1e237, 1e238, 1e239, 1e240,
    1e241, 1e242, 1e243, 1e244, 1e245, 1e246, 1e247, 1e248, 1e249, 1e250, 1e251, 1e252, 1e253,
    1e254, 1e255, 1e256, 1e257, 1e258, 1e259, 1e260, 1e261, 1e262, 1e263, 1e264, 1e265, 1e266,
    1e267, 1e268, 1e269, 1e270, 1e271, 1e272, 1e273, 1e274, 1e275, 1e276, 1e277, 1e278, 1e279,
    1e280, 1e281, 1e282, 1e283, 1e284, 1e285, 1e286, 1e287, 1e288, 1e289, 1e290, 1e291, 1e292,
    1e293, 1e294, 1e295, 1e296, 1e297, 1e298, 1e299, 1e300, 1e301, 1e302, 1e303, 1e304, 1e305,
    1e306, 1e307, 1e308,
];

/// The value of eight ASCII digits read as a little-endian word (the first digit in the low
/// byte): pairs, then quads, then the eight, by multiply and shift.
fn eight(x: u64) -> u64 {
    // simdjson's parse_eight_digits_unrolled: 2561 = 10 * 2^8 + 1, 6553601 = 100 * 2^16 + 1,
    // 42949672960001 = 10000 * 2^32 + 1.
    let x = ((x & 0x0f0f_0f0f_0f0f_0f0f).wrapping_mul(2561)) >> 8;
    let x = ((x & 0x00ff_00ff_00ff_00ff).wrapping_mul(6_553_601)) >> 16;
    ((x & 0x0000_ffff_0000_ffff).wrapping_mul(42_949_672_960_001)) >> 32
}

/// A cursor over the message bytes.
struct Scan<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Scan<'a> {
    fn ws(&mut self) {
        while let Some(b' ' | b'\n' | b'\r' | b'\t') = self.b.get(self.i) {
            self.i += 1;
        }
    }

    /// Whitespace, then `c`.
    fn eat(&mut self, c: u8) -> Option<()> {
        self.ws();
        (self.b.get(self.i) == Some(&c)).then(|| self.i += 1)
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    /// After an object member: whitespace, then `,` (another member follows: `true`) or `}`
    /// (the object ends: `false`); anything else is not this fast path's.
    fn more(&mut self) -> Option<bool> {
        self.ws();
        let more = match self.peek()? {
            b',' => true,
            b'}' => false,
            _ => return None,
        };
        self.i += 1;
        Some(more)
    }

    /// A member name without escapes and its colon.
    fn key(&mut self) -> Option<&'a [u8]> {
        self.eat(b'"')?;
        let start = self.i;
        loop {
            match *self.b.get(self.i)? {
                b'"' => break,
                b'\\' => return None,
                c if c < 0x20 => return None,
                _ => self.i += 1,
            }
        }
        let k = &self.b[start..self.i];
        self.i += 1;
        self.eat(b':')?;
        Some(k)
    }

    /// Digits into a `u64`, `None` on overflow (serde_json switches to another path there).
    /// Eight at a time while they last (a log's floats have up to 17), then one by one.
    fn digits(&mut self, mut v: u64, count: &mut i32) -> Option<u64> {
        while let Some(chunk) = self.b.get(self.i..self.i + 8) {
            let mut w = [0u8; 8];
            w.copy_from_slice(chunk);
            let x = u64::from_le_bytes(w);
            // All eight ASCII digits: high nibbles 3, and no low nibble above 9.
            let digits8 = (x & 0xf0f0_f0f0_f0f0_f0f0) == 0x3030_3030_3030_3030
                && (x.wrapping_add(0x0606_0606_0606_0606) & 0xf0f0_f0f0_f0f0_f0f0)
                    == 0x3030_3030_3030_3030;
            if !digits8 {
                break;
            }
            // Overflowing here: the digit loop below finds it and returns None.
            let Some(next) = v.checked_mul(100_000_000).and_then(|v| v.checked_add(eight(x)))
            else {
                break;
            };
            v = next;
            self.i += 8;
            *count += 8;
        }
        while let Some(c @ b'0'..=b'9') = self.peek() {
            let d = u64::from(c - b'0');
            v = v.checked_mul(10)?.checked_add(d)?;
            self.i += 1;
            *count += 1;
        }
        Some(v)
    }

    /// A JSON number as serde_json's `f64` deserialisation gives it.
    fn number(&mut self) -> Option<f64> {
        self.ws();
        let positive = if self.peek() == Some(b'-') {
            self.i += 1;
            false
        } else {
            true
        };
        let mut n = 0;
        let significand = match self.peek()? {
            b'0' => {
                self.i += 1;
                if matches!(self.peek(), Some(b'0'..=b'9')) {
                    return None;
                }
                0
            }
            b'1'..=b'9' => self.digits(0, &mut n)?,
            _ => return None,
        };
        if self.peek() == Some(b'.') {
            self.i += 1;
            let mut frac = 0;
            let s = self.digits(significand, &mut frac)?;
            if frac == 0 {
                return None;
            }
            return self.exponent_then_parts(positive, s, -frac);
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            return self.exponent_then_parts(positive, significand, 0);
        }
        // An integer: serde_json's u64 / i64 / f64 choice, then `as f64`.
        Some(if positive {
            significand as f64
        } else {
            let neg = (significand as i64).wrapping_neg();
            if neg >= 0 {
                -(significand as f64)
            } else {
                neg as f64
            }
        })
    }

    /// An optional exponent, then serde_json's `f64_from_parts`.
    fn exponent_then_parts(&mut self, positive: bool, significand: u64, exp: i32) -> Option<f64> {
        let mut exponent = exp;
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.i += 1;
            let positive_exp = match self.peek() {
                Some(b'+') => {
                    self.i += 1;
                    true
                }
                Some(b'-') => {
                    self.i += 1;
                    false
                }
                _ => true,
            };
            let mut count = 0;
            let e = self.digits(0, &mut count)?;
            // No digit, or an exponent far beyond the table: not here.
            if count == 0 || e > 1000 {
                return None;
            }
            let e = i32::try_from(e).ok()?;
            exponent = if positive_exp { exponent + e } else { exponent - e };
        }
        let pow = *POW10.get(exponent.unsigned_abs() as usize)?;
        let mut f = significand as f64;
        if exponent >= 0 {
            f *= pow;
            if f.is_infinite() {
                return None;
            }
        } else {
            f /= pow;
        }
        Some(if positive { f } else { -f })
    }

    /// `null` (`None`) or a number.
    fn opt_number(&mut self) -> Option<Option<f64>> {
        self.ws();
        if self.peek() == Some(b'n') {
            if self.b.get(self.i..self.i + 4)? == b"null" {
                self.i += 4;
                return Some(None);
            }
            return None;
        }
        self.number().map(Some)
    }

    /// A non-negative integer of at most 19 digits, no sign, fraction or exponent.
    fn uint(&mut self) -> Option<u64> {
        self.ws();
        let mut n = 0;
        let v = match self.peek()? {
            b'0' => {
                self.i += 1;
                0
            }
            b'1'..=b'9' => self.digits(0, &mut n)?,
            _ => return None,
        };
        if matches!(self.peek(), Some(b'0'..=b'9' | b'.' | b'e' | b'E')) {
            return None;
        }
        Some(v)
    }

    /// `{"sec":u,"nsec":u}` (either order).
    fn stamp(&mut self) -> Option<Stamp> {
        self.eat(b'{')?;
        let (mut sec, mut nsec) = (None, None);
        loop {
            let k = self.key()?;
            let v = self.uint()?;
            match k {
                b"sec" if sec.is_none() => sec = Some(i64::try_from(v).ok()?),
                b"nsec" if nsec.is_none() => nsec = Some(u32::try_from(v).ok()?),
                _ => return None,
            }
            if !self.more()? {
                break;
            }
        }
        Some(Stamp { sec: sec?, nsec: nsec? })
    }

    /// Whitespace, then the end.
    fn end(&mut self) -> Option<()> {
        self.ws();
        (self.i == self.b.len()).then_some(())
    }
}

/// A flat object: `timestamp` and the `N` named number members, each exactly once, in any
/// order; `nullable`: a member may be `null` (`None`).
fn flat<const N: usize>(
    data: &[u8],
    names: [&[u8]; N],
    nullable: bool,
) -> Option<(Stamp, [Option<f64>; N])> {
    flat_with_optional(data, names, nullable, N)
}

/// [`flat`] whose members after the first `required` may be absent (`None`).
fn flat_with_optional<const N: usize>(
    data: &[u8],
    names: [&[u8]; N],
    nullable: bool,
    required: usize,
) -> Option<(Stamp, [Option<f64>; N])> {
    let mut s = Scan { b: data, i: 0 };
    s.eat(b'{')?;
    let mut stamp = None;
    let mut values = [None; N];
    let mut seen = [false; N];
    let mut next = 0;
    loop {
        let k = s.key()?;
        if k == b"timestamp" {
            if stamp.is_some() {
                return None;
            }
            stamp = Some(s.stamp()?);
        } else {
            // Members usually come in the declaration order: try the next one first.
            let j = if names.get(next) == Some(&k) {
                next
            } else {
                names.iter().position(|n| *n == k)?
            };
            if seen[j] {
                return None;
            }
            seen[j] = true;
            next = j + 1;
            values[j] = if nullable { s.opt_number()? } else { Some(s.number()?) };
        }
        if !s.more()? {
            break;
        }
    }
    s.end()?;
    if !seen.iter().take(required).all(|x| *x) {
        return None;
    }
    Some((stamp?, values))
}

/// `dekf.Imu`.
pub fn imu(data: &[u8]) -> Option<ImuMsg> {
    let names = [b"ax" as &[u8], b"ay", b"roll_rate", b"yaw_rate", b"az", b"pitch_rate"];
    let (timestamp, [ax, ay, roll_rate, yaw_rate, az, pitch_rate]) =
        flat_with_optional(data, names, true, 4)?;
    Some(ImuMsg { timestamp, ax, ay, roll_rate, yaw_rate, az, pitch_rate })
}

/// `dekf.WheelSpeeds`.
pub fn wheels(data: &[u8]) -> Option<WheelSpeedsMsg> {
    let (timestamp, [fl, fr, rl, rr]) = flat(data, [b"fl", b"fr", b"rl", b"rr"], false)?;
    Some(WheelSpeedsMsg { timestamp, fl: fl?, fr: fr?, rl: rl?, rr: rr? })
}

/// `dekf.WheelTorques`.
pub fn torques(data: &[u8]) -> Option<WheelTorquesMsg> {
    let (timestamp, [fl, fr, rl, rr]) = flat(data, [b"fl", b"fr", b"rl", b"rr"], true)?;
    Some(WheelTorquesMsg { timestamp, fl, fr, rl, rr })
}

/// `dekf.Steering`.
pub fn steering(data: &[u8]) -> Option<SteeringMsg> {
    let (timestamp, [a]) = flat(data, [b"steering_wheel_angle"], false)?;
    Some(SteeringMsg { timestamp, steering_wheel_angle: a? })
}

/// `dekf.Truth`.
pub fn truth(data: &[u8]) -> Option<TruthMsg> {
    let names: [&[u8]; 11] = [
        b"vx",
        b"vy",
        b"yaw_rate",
        b"roll",
        b"roll_rate",
        b"sideslip",
        b"mass",
        b"b",
        b"hs",
        b"iz",
        b"ix",
    ];
    let (timestamp, v) = flat(data, names, false)?;
    Some(TruthMsg {
        timestamp,
        vx: v[0]?,
        vy: v[1]?,
        yaw_rate: v[2]?,
        roll: v[3]?,
        roll_rate: v[4]?,
        sideslip: v[5]?,
        mass: v[6]?,
        b: v[7]?,
        hs: v[8]?,
        iz: v[9]?,
        ix: v[10]?,
    })
}

#[cfg(test)]
#[allow(clippy::cast_possible_truncation)]
mod tests {
    use super::*;
    use serde::de::DeserializeOwned;
    use std::fmt::Debug;

    /// The fast path gives serde_json's value (bit for bit, `-0.0` included) or leaves the input
    /// to it; returns whether it took it.
    fn agrees<T: DeserializeOwned + Debug>(text: &str, fast: fn(&[u8]) -> Option<T>) -> bool {
        let theirs = serde_json::from_str::<T>(text);
        match fast(text.as_bytes()) {
            Some(ours) => {
                let theirs = theirs.unwrap_or_else(|e| panic!("fast path took {text}: {e}"));
                assert_eq!(format!("{ours:?}"), format!("{theirs:?}"), "{text}");
                true
            }
            None => false,
        }
    }

    /// A deterministic generator.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            self.0 ^ (self.0 >> 29)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
        /// A float as a log writer prints it: shortest form, every magnitude now and then.
        fn float(&mut self) -> f64 {
            match self.below(60) {
                0 => f64::from_bits(self.next()),
                1..=5 => 0.0,
                6..=10 => -(self.below(1000) as f64),
                _ => {
                    let m = (self.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    m * 10f64.powi(self.below(16) as i32 - 8)
                }
            }
        }
        /// Number text in JSON's grammar and out of it.
        fn number_text(&mut self) -> String {
            let digits = |r: &mut Rng, n: u64| -> String {
                (0..n).map(|_| char::from(b'0' + r.below(10) as u8)).collect()
            };
            let mut t = String::new();
            if self.below(3) == 0 {
                t.push('-');
            }
            let int_len = self.below(22);
            t += &digits(self, int_len.max(1));
            if self.below(2) == 0 {
                t.push('.');
                let n = self.below(22);
                t += &digits(self, n);
            }
            if self.below(3) == 0 {
                t.push(if self.below(2) == 0 { 'e' } else { 'E' });
                match self.below(3) {
                    0 => t.push('-'),
                    1 => t.push('+'),
                    _ => {}
                }
                let n = self.below(4);
                t += &digits(self, n);
            }
            t
        }
    }

    fn finite_or_null(v: f64) -> String {
        if v.is_finite() {
            serde_json::to_string(&v).unwrap()
        } else {
            "null".into()
        }
    }

    #[test]
    fn fast_path_takes_what_writers_write_and_agrees_with_serde_json() {
        let mut r = Rng(1);
        let (mut taken, mut total) = (0, 0);
        for _ in 0..20_000 {
            let ts = format!(r#"{{"sec":{},"nsec":{}}}"#, r.below(1 << 40), r.below(1_000_000_000));
            let mut f = || finite_or_null(r.float());
            let imu = format!(
                r#"{{"timestamp":{ts},"ax":{},"ay":{},"roll_rate":{},"yaw_rate":{}}}"#,
                f(),
                f(),
                f(),
                f()
            );
            let torques = format!(
                r#"{{"timestamp":{ts},"fl":{},"fr":{},"rl":{},"rr":{}}}"#,
                f(),
                f(),
                f(),
                f()
            );
            let num = |r: &mut Rng| loop {
                let v = r.float();
                if v.is_finite() {
                    break serde_json::to_string(&v).unwrap();
                }
            };
            let wheels = format!(
                r#"{{"timestamp":{ts},"fl":{},"fr":{},"rl":{},"rr":{}}}"#,
                num(&mut r),
                num(&mut r),
                num(&mut r),
                num(&mut r)
            );
            let steering =
                format!(r#"{{"timestamp":{ts},"steering_wheel_angle":{}}}"#, num(&mut r));
            let names = ["vx", "vy", "yaw_rate", "roll", "roll_rate", "sideslip"];
            let mut truth = format!(r#"{{"timestamp":{ts}"#);
            for k in names.iter().chain(&["mass", "b", "hs", "iz", "ix"]) {
                truth += &format!(r#","{k}":{}"#, num(&mut r));
            }
            truth.push('}');
            for ok in [
                agrees(&imu, super::imu),
                agrees(&torques, super::torques),
                agrees(&wheels, super::wheels),
                agrees(&steering, super::steering),
                agrees(&truth, super::truth),
            ] {
                taken += usize::from(ok);
                total += 1;
            }
        }
        // Only messages with a number beyond the table (some of the random-bits floats, one in
        // 60) go to serde_json.
        assert!(taken * 100 > total * 90, "{taken} of {total}");
    }

    #[test]
    fn eight_digits_at_once() {
        for v in [0u64, 1, 9, 10, 12345678, 99999999, 10000000, 90909090, 7] {
            let text = format!("{v:08}");
            let mut w = [0u8; 8];
            w.copy_from_slice(text.as_bytes());
            assert_eq!(eight(u64::from_le_bytes(w)), v, "{text}");
        }
    }

    #[test]
    fn fast_path_numbers_agree_with_serde_json() {
        let mut r = Rng(2);
        let mut taken = 0;
        for _ in 0..200_000 {
            let n = r.number_text();
            let text =
                format!(r#"{{"timestamp":{{"sec":1,"nsec":2}},"steering_wheel_angle":{n}}}"#);
            taken += usize::from(agrees(&text, steering));
        }
        assert!(taken > 50_000, "{taken}");
        #[rustfmt::skip]
        let cases = [
            "0", "-0", "-0.0", "0.0", "1", "-1", "1e5", "1E5", "1e+5", "1e-5", "-1.5e-7",
            "0.5e-3", "18446744073709551615", "18446744073709551616", "-9223372036854775808",
            "-9223372036854775809", "123456789012345678901234", "1e22", "1e23", "1.7976931348623157e308",
            "1e400", "4.9e-324", "01", "1.", ".5", "+1", "1e", "1e+", "--1", "1.5.5", "0x10", "NaN",
            "Infinity", "null", "true", "\"1\"", "1 2",
        ];
        for n in cases {
            let text =
                format!(r#"{{"timestamp":{{"sec":1,"nsec":2}},"steering_wheel_angle":{n}}}"#);
            agrees(&text, steering);
            let text = format!(
                r#"{{"timestamp":{{"sec":1,"nsec":2}},"ax":{n},"ay":null,"roll_rate":0,"yaw_rate":1}}"#
            );
            agrees(&text, imu);
        }
    }

    #[test]
    fn fast_path_leaves_odd_and_bad_objects_to_serde_json() {
        let ok =
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#;
        assert!(agrees(ok, imu));
        // Whitespace and another member order are taken.
        assert!(agrees(
            " {\n \"yaw_rate\" : 0.2 ,\"ax\":0.1,\t\"timestamp\":{ \"nsec\":2,\"sec\":1},\"ay\":null,\"roll_rate\":0.0}\r\n",
            imu
        ));
        for bad in [
            // Missing member (serde_json: None for an Option), unknown member (ignored by
            // serde_json), duplicates, escapes, trailing text, syntax errors, types.
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2,"x":[1,{"a":2}]}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"\u0061x":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}x"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2,}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":0.1,"ay":nul,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":2},"ax":"0.1","ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":-1,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1.0,"nsec":2},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":4294967296},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1,"nsec":2,"x":3},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"timestamp":{"sec":1},"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{"ax":0.1,"ay":null,"roll_rate":0.0,"yaw_rate":0.2}"#,
            r#"{}"#,
            r#"[]"#,
            "",
            "{",
        ] {
            assert!(!agrees(bad, imu), "fast path took {bad}");
        }
        // A null where a number is required: serde_json's error.
        let t = r#"{"timestamp":{"sec":1,"nsec":2},"fl":null,"fr":1,"rl":1,"rr":1}"#;
        assert!(!agrees(t, wheels) && agrees(t, torques));
    }
}
