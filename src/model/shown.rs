//! Numbers as a person reads them: the one place that rounds a value for the terminal,
//! the report's tables and the charts' labels. Stored data (Parquet, JSON) never goes
//! through here; it keeps every bit.
//!
//! - [`sig`]: a computed value to a number of significant digits;
//! - [`to_step`]: a value located to within a step (a bisection's bracket) with the
//!   digits that step supports;
//! - [`short_of`]: a value that must not read as the limit it stays below (a passing
//!   |RI| of 0.9997 is not "1.000");
//! - [`as_written`]: an input as the user wrote it, a derived one rounded;
//! - [`count`]: "1 simulation", "2 simulations".

/// Significant digits beyond which a number is taken as computed, not written.
const WRITTEN_DIGITS: usize = 6;

/// Significant digits at which a decimal a user wrote survives any unit conversion.
const CONVERSION_DIGITS: usize = 10;

/// `x` to `digits` significant digits in fixed notation (`9.898`, `0.001235`), trailing
/// zeros kept as digits shown; the integer part of a large number is never zeroed
/// (`123457`, not `123500`); an exponent only below 1e-4.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", if x == 0.0 { 0.0 } else { x });
    }
    let e = exponent(x, digits);
    if e < -4 {
        return format!("{x:.*e}", digits.max(1) - 1);
    }
    let decimals = (digits.max(1) as i32 - 1 - e).max(0) as usize;
    format!("{x:.decimals$}")
}

/// The decimal exponent of `x` once rounded to `digits` significant digits (9.9996 to
/// 4 digits is 10.00, exponent 1).
fn exponent(x: f64, digits: usize) -> i32 {
    let s = format!("{x:.*e}", digits.max(1) - 1);
    s.rsplit('e').next().and_then(|e| e.parse().ok()).unwrap_or(0)
}

/// `x` found to within `step` (a threshold's bracket width): its last digit at the
/// order of `step`, so 58.115234375 found to 0.14 reads `58.1`; at most
/// six significant digits (`WRITTEN_DIGITS`), however fine the step. A zero step (a value
/// met exactly, at a bound) shows `x` as written.
pub fn to_step(x: f64, step: f64) -> String {
    if !x.is_finite() {
        return sig(x, 1);
    }
    if !step.is_finite() || step <= 0.0 {
        return as_written(x);
    }
    let wanted = (-step.log10() - 1e-9).ceil().max(0.0) as i32;
    let most = WRITTEN_DIGITS as i32 - 1 - exponent(x, WRITTEN_DIGITS);
    let decimals = wanted.min(most).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `x`, which stays on its side of `limit` (a pass below a limit, a fail above it), to
/// `decimals` decimals, or more while fewer would round onto the limit: 0.9997 below 1
/// reads `0.9997`, 0.673 reads `0.673`, and 1 itself `1.000`.
pub fn short_of(x: f64, limit: f64, decimals: usize) -> String {
    (decimals..=17)
        .map(|d| format!("{x:.d$}"))
        .find(|s| x == limit || s.parse::<f64>() != Ok(limit))
        .unwrap_or_else(|| format!("{x}"))
}

/// `x` as the user wrote it (`0.55`, `80`, `550` for 0.55 m in mm) where it is a short
/// decimal, else (a derived value such as an ISO run's end time) to 4 significant digits.
pub fn as_written(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return sig(x, 1);
    }
    let tidy: f64 = format!("{x:.*e}", CONVERSION_DIGITS - 1).parse().unwrap_or(x);
    let short = format!("{tidy}");
    let digits: String = short.chars().filter(char::is_ascii_digit).collect();
    match digits.trim_start_matches('0').trim_end_matches('0').len() <= WRITTEN_DIGITS {
        true => short,
        false => sig(x, 4),
    }
}

/// `n` `noun`s with the noun plural by count: `1 simulation`, `2 simulations`.
pub fn count(n: u64, noun: &str) -> String {
    match n {
        1 => format!("1 {noun}"),
        n => format!("{n} {noun}s"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_keeps_the_digits_asked_for() {
        assert_eq!(sig(9.898105263157895, 4), "9.898");
        assert_eq!(sig(0.5, 4), "0.5000");
        assert_eq!(sig(1234.5678, 4), "1235");
        assert_eq!(sig(123456.7, 4), "123457");
        assert_eq!(sig(9.9996, 4), "10.00");
        assert_eq!(sig(-0.0012345, 3), "-0.00123");
        assert_eq!(sig(1.5e-7, 2), "1.5e-7");
        assert_eq!(sig(-0.0, 3), "0");
    }

    #[test]
    fn to_step_shows_the_digits_a_bracket_supports() {
        assert_eq!(to_step(58.115234375, 0.136), "58.1");
        assert_eq!(to_step(0.90234375, 0.00586), "0.902");
        assert_eq!(to_step(61.15234375, 0.01), "61.15");
        assert_eq!(to_step(200.0, 10.0), "200");
        // a bracket far finer than any physical meaning: six significant digits
        assert_eq!(to_step(5.049840306969505, 1.6e-14), "5.04984");
        // met exactly at a bound: as written
        assert_eq!(to_step(40.0, 0.0), "40");
    }

    #[test]
    fn a_value_below_its_limit_never_reads_as_the_limit() {
        assert_eq!(short_of(0.9997, 1.0, 3), "0.9997");
        assert_eq!(short_of(0.99999996, 1.0, 3), "0.99999996");
        assert_eq!(short_of(0.673, 1.0, 3), "0.673");
        assert_eq!(short_of(1.0, 1.0, 3), "1.000");
    }

    #[test]
    fn inputs_read_as_written_and_derived_values_rounded() {
        assert_eq!(as_written(0.55), "0.55");
        assert_eq!(as_written(80.0), "80");
        assert_eq!(as_written(0.55 * 1000.0), "550");
        assert_eq!(as_written(3_f64.to_radians().to_degrees()), "3");
        assert_eq!(as_written(5.129018181818182), "5.129");
        assert_eq!(as_written(-0.0), "0");
    }

    #[test]
    fn nouns_are_plural_by_count() {
        assert_eq!(count(1, "simulation"), "1 simulation");
        assert_eq!(count(0, "chart"), "0 charts");
        assert_eq!(count(15, "simulation"), "15 simulations");
    }
}
