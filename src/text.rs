//! Numbers and counts in the words `smm check`, `smm run` and `smm summary` print.

/// `x` rounded to 4 significant digits, trailing zeros dropped: plainly from 0.001 to 9999
/// (`0.615`, `13.05`, `1000`), in scientific notation outside (`1.022e12`, `1e-12`); `NaN`,
/// `inf` and `-inf` as Rust writes them.
pub fn rounded(x: f64) -> String {
    let scientific = format!("{x:.3e}");
    let (mantissa, exponent) = match scientific.split_once('e') {
        Some((m, e)) if x.is_finite() => match e.parse::<i32>() {
            Ok(e) => (m, e),
            Err(_) => return scientific,
        },
        _ => return x.to_string(),
    };
    if x == 0.0 {
        "0".to_owned()
    } else if (-3..4).contains(&exponent) {
        // The exponent of the rounded value, so 9999.9 is `1e4`, not `10000`.
        let decimals = (3 - exponent) as usize;
        without_trailing_zeros(&format!("{x:.decimals$}")).to_owned()
    } else {
        format!("{}e{exponent}", without_trailing_zeros(mantissa))
    }
}

/// A decimal's text without the zeros ending its fraction (and without a bare `.`).
fn without_trailing_zeros(decimal: &str) -> &str {
    if decimal.contains('.') {
        decimal.trim_end_matches('0').trim_end_matches('.')
    } else {
        decimal
    }
}

/// `n` and the noun for it: `1 branch`, `2 branches`, `0 branches`.
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits_in_the_shortest_form() {
        for (x, text) in [
            (1_021_809_780_031.7, "1.022e12"),
            (1_021_809_780_000.0, "1.022e12"),
            (2.611, "2.611"),
            (13.051, "13.05"),
            (0.615, "0.615"),
            (208.0, "208"),
            (1000.0, "1000"),
            (9999.9, "1e4"),
            (0.001, "0.001"),
            (0.000_999_96, "0.001"),
            (1e-12, "1e-12"),
            (-0.5, "-0.5"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(rounded(x), text, "{x}");
        }
    }

    #[test]
    fn one_is_singular() {
        assert_eq!(count(1, "branch", "branches"), "1 branch");
        assert_eq!(count(2, "branch", "branches"), "2 branches");
        assert_eq!(count(0, "barrier", "barriers"), "0 barriers");
    }
}
