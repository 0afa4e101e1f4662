//! # granhydro-text
//!
//! The one place for how a number appears in a message, a warning or a text table. Rust's `{}`
//! writes 1e300 as a 301-digit decimal and `{:.6}` writes 1e-300 as `0.000000`; both hide the
//! value a user has to see. The two helpers here switch to scientific notation where the plain
//! form would run to many digits or round to zero:
//!
//! * [`short_number`]: the shortest exact form (`3.42`, `1000`, `1e-300`, `2.5e20`), for a value
//!   quoted back in a message or a title;
//! * [`decimals`]: a fixed number of decimals (`0.071754`) where that shows the value, else
//!   scientific notation with as many significant digits (`1.234567e-30`), for text tables.
//!
//! Neither is a data format: CSV and JSON outputs write full-precision numbers.
//!
//! ```
//! use granhydro_text::{decimals, short_number};
//! assert_eq!(short_number(3.42), "3.42");
//! assert_eq!(short_number(1e-300), "1e-300");
//! assert_eq!(short_number(1e300), "1e300");
//! assert_eq!(decimals(0.0717543, 6), "0.071754");
//! assert_eq!(decimals(1e-300, 6), "1.000000e-300");
//! assert_eq!(decimals(2.5e20, 3), "2.500e20");
//! ```

/// Magnitudes written in plain decimals by [`short_number`]: from 1e-4 (below, a decimal
/// form starts with four zeros) up to 1e9 (above, it runs to ten digits or more).
pub const PLAIN_RANGE: (f64, f64) = (1e-4, 1e9);

/// Magnitudes written with fixed decimals by [`decimals`]: from 1e-3 (below, six decimals keep
/// three significant digits or fewer) up to 1e9.
pub const FIXED_RANGE: (f64, f64) = (1e-3, 1e9);

/// A number for a message or a title: as given (`3.42`, `1000`) where that is short, in
/// scientific notation (`1e-300`, `2.5e20`) where its plain decimal form would run to many
/// digits or round to zero (outside [`PLAIN_RANGE`]). Exact: it reads back as the same `f64`.
/// Zero, NaN and the infinities print as `0`, `NaN`, `inf`.
pub fn short_number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (PLAIN_RANGE.0..PLAIN_RANGE.1).contains(&a) || !a.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A number with `places` decimals (`{:.places}`) where its magnitude is in [`FIXED_RANGE`]
/// (or it is zero), else in scientific notation with `places` decimals of the mantissa
/// (`{:.places e}`), so that a tiny value is not shown as `0.000000` nor a huge one as a
/// 300-digit decimal.
pub fn decimals(x: f64, places: usize) -> String {
    let a = x.abs();
    if a == 0.0 || (FIXED_RANGE.0..FIXED_RANGE.1).contains(&a) || !a.is_finite() {
        format!("{x:.places$}")
    } else {
        format!("{x:.places$e}")
    }
}

/// `message` with a suggestion after each serde complaint about an unknown name ("unknown
/// field `restitutio`, expected one of `a`, `b`" or "unknown variant ..."): the valid name
/// nearest to the one given, "; did you mean `restitution`?", where one lies within a third of
/// its length in edits (Levenshtein distance, at least 2). Lines without such a complaint, or
/// without a near name, are left as they are.
pub fn did_you_mean(message: &str) -> String {
    message
        .split('\n')
        .map(|line| match suggestion(line) {
            Some(best) => format!("{line}; did you mean `{best}`?"),
            None => line.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The nearest valid name of a line's "unknown field/variant `X`, expected ..." complaint.
fn suggestion(line: &str) -> Option<&str> {
    let at = line
        .find("unknown field `")
        .or_else(|| line.find("unknown variant `"))?;
    let rest = &line[at..];
    let given = rest.split('`').nth(1)?;
    let valid = &rest[rest.find("expected")?..];
    let names = valid.split('`').skip(1).step_by(2);
    let (best, distance) = names
        .map(|name| (name, edit_distance(given, name)))
        .min_by_key(|&(_, d)| d)?;
    let allowed = (given.chars().count() / 3).max(2);
    (distance > 0 && distance <= allowed).then_some(best)
}

/// The Levenshtein distance of two strings, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_are_exact_and_short() {
        for x in [
            0.0,
            1.0,
            3.42,
            -0.5,
            1e-4,
            999_999_999.0,
            1e9,
            1e-5,
            1e300,
            1e-300,
            5e-324,
        ] {
            let s = short_number(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(short_number(1e9), "1e9");
        assert_eq!(short_number(2e-5), "2e-5");
        assert_eq!(short_number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn decimals_never_round_a_value_to_zero_nor_print_hundreds_of_digits() {
        assert_eq!(decimals(0.0, 4), "0.0000");
        assert_eq!(decimals(3.4, 2), "3.40");
        assert_eq!(decimals(-0.0012345, 4), "-0.0012");
        assert_eq!(decimals(0.00099, 4), "9.9000e-4");
        assert_eq!(decimals(-1e300, 2), "-1.00e300");
        for x in [1e-300, 1e-30, 1e-7, 1e12, 1e300, f64::MIN_POSITIVE] {
            let s = decimals(x, 6);
            assert!(s.len() <= 16, "{s}");
            assert!(s.parse::<f64>().unwrap() > 0.0, "{s}");
        }
    }

    #[test]
    fn an_unknown_name_gets_the_nearest_valid_one() {
        let m = "unknown field `restitutio`, expected `restitution` or `pair_correlation`";
        assert!(did_you_mean(m).ends_with("; did you mean `restitution`?"));
        let m = "at line 2\nunknown field `area_densty`, expected one of `name`, `area_density`";
        assert_eq!(
            did_you_mean(m),
            "at line 2\nunknown field `area_densty`, expected one of `name`, `area_density`; \
             did you mean `area_density`?"
        );
        let m = "unknown variant `garzo-duffy`, expected one of `lun`, `garzo-dufty`";
        assert!(did_you_mean(m).ends_with("did you mean `garzo-dufty`?"));
        // nothing near: left as it is
        let m = "unknown field `colour`, expected one of `name`, `closure`";
        assert_eq!(did_you_mean(m), m);
        assert_eq!(did_you_mean("no such complaint"), "no such complaint");
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
