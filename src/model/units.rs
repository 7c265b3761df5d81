//! Decimal-exact reporting of quantities the model holds in other units: a value the
//! user wrote comes back as written, and a derived one as the decimal it names.
//!
//! The model holds angles in radians. `3_f64.to_radians().to_degrees()` is
//! `3.0000000000000004`, so a column that converted back would not compare equal to the
//! `3` a user filters on. Stored values are therefore the user's own where they map to
//! the model's value exactly, and otherwise rounded to 12 significant digits, far above
//! any conversion's error (1e-16 relative) and far below any physical resolution.

/// `x` rounded to 12 significant digits, so that 0.55 + 1·0.02 is stored as 0.57 (the
/// double nearest to it) and compares equal to the literal in a query.
pub fn tidy(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// `count` evenly spaced values from `start` to `stop`, both included: a sweep axis given
/// by `start`/`stop`/`count`. Each value from its index by [`linspace_at`].
pub fn linspace(start: f64, stop: f64, count: usize) -> Vec<f64> {
    (0..count).map(|i| linspace_at(start, stop, count, i)).collect()
}

/// Value `i` of [`linspace`]`(start, stop, count)`, computed alone with the same bits, so
/// that a point of an adaptive lattice equals the same point of a dense grid.
pub fn linspace_at(start: f64, stop: f64, count: usize, i: usize) -> f64 {
    if count == 1 {
        return start;
    }
    if i == count - 1 {
        return stop;
    }
    tidy(start + (stop - start) * (i as f64 / (count - 1) as f64))
}

/// The degrees to report for an angle the model holds as `rad`: the first of `written`
/// whose conversion `to_rad` gives exactly `rad` (what the user wrote), else `rad` in
/// degrees rounded by [`tidy`].
pub fn degrees_as_written(
    rad: f64,
    written: impl IntoIterator<Item = f64>,
    to_rad: impl Fn(f64) -> f64,
) -> f64 {
    written.into_iter().find(|&d| to_rad(d) == rad).unwrap_or_else(|| tidy(rad.to_degrees()))
}

/// The road-wheel and handwheel degrees of a road-wheel angle `rad` steered through
/// `ratio`, each the user's own value where one of `road_written` / `handwheel_written`
/// gives `rad` exactly, else rounded by [`tidy`] (the handwheel from the reported
/// road-wheel value).
pub fn steer_degrees(
    rad: f64,
    ratio: f64,
    road_written: impl IntoIterator<Item = f64>,
    handwheel_written: impl IntoIterator<Item = f64>,
) -> (f64, f64) {
    let road = degrees_as_written(rad, road_written, f64::to_radians);
    let handwheel = handwheel_written
        .into_iter()
        .find(|&h| (h / ratio).to_radians() == rad)
        .unwrap_or_else(|| tidy(road * ratio));
    (road, handwheel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_degrees_come_back_whole() {
        for d in 0..=90 {
            let d = d as f64;
            assert_eq!(degrees_as_written(d.to_radians(), [], f64::to_radians), d);
        }
        assert_ne!(3_f64.to_radians().to_degrees(), 3.0, "the defect this module exists for");
    }

    #[test]
    fn a_written_value_wins_even_past_twelve_digits() {
        let d: f64 = 8.263338123456789;
        assert_eq!(degrees_as_written(d.to_radians(), [d], f64::to_radians), d);
        assert_eq!(degrees_as_written(d.to_radians(), [], f64::to_radians), 8.26333812346);
    }

    #[test]
    fn handwheel_follows_the_rounded_road_wheel_angle() {
        let (road, hw) = steer_degrees(3_f64.to_radians(), 16.0, [3.0], []);
        assert_eq!((road, hw), (3.0, 48.0));
        let (road, hw) = steer_degrees((100.0_f64 / 17.0).to_radians(), 17.0, [], [100.0]);
        assert_eq!((road, hw), (5.88235294118, 100.0));
        let (_, hw) = steer_degrees((100.0_f64 / 17.0).to_radians(), 17.0, [], []);
        assert_eq!(hw, 100.0);
    }

    #[test]
    fn tidy_names_the_decimal() {
        assert_eq!(tidy(0.55 + 0.02), 0.57);
        assert_eq!(tidy(0.1 + 0.2), 0.3);
        assert_eq!(tidy(-0.0), -0.0);
        assert!(tidy(f64::NAN).is_nan());
    }
}
