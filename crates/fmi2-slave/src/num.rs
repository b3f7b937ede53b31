//! Numbers in messages: readable at every magnitude.

/// `x` for a message: plain decimal (shortest round-trip form) for `0` and magnitudes in
/// `[1e-3, 1e6)`, exponent notation otherwise, so `1e300` never prints as 301 digits and
/// `4e-312` never as 312 zeros.
pub fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-3..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Why a value is not a usable number (NaN, infinite or subnormal), or `None` when it is
/// finite and normal or zero.
pub fn unusable(x: f64) -> Option<&'static str> {
    if x.is_nan() {
        Some("NaN")
    } else if x.is_infinite() {
        Some("infinite")
    } else if x != 0.0 && !x.is_normal() {
        Some("subnormal (magnitude below 2.2e-308)")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_magnitude() {
        assert_eq!(fmt_num(0.0403), "0.0403");
        assert_eq!(fmt_num(3600.0), "3600");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(1e300), "1e300");
        assert_eq!(fmt_num(-4e-312), "-4e-312");
        assert_eq!(fmt_num(1e-9), "1e-9");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(
            unusable(5e-324),
            Some("subnormal (magnitude below 2.2e-308)")
        );
        assert_eq!(unusable(0.0), None);
        assert_eq!(unusable(-1e-300), None);
        assert_eq!(unusable(f64::INFINITY), Some("infinite"));
    }
}
