//! Parsers of numeric flags. Every numeric flag also takes values that start with `-`
//! (`allow_hyphen_values`), so that `--robots -1` reaches its parser and is refused with
//! the flag's range instead of being read as another flag.

use std::fmt::Display;

/// A parser of integers in `[lo, hi]`; `note` (may be empty) follows the range in the
/// message: the scenario key the flag sets, or why the range is what it is.
pub fn int_in<T>(lo: T, hi: T, note: &'static str) -> impl Fn(&str) -> Result<T, String> + Clone
where
    T: Copy + Display + TryFrom<i128> + TryInto<i128> + Send + Sync + 'static,
{
    move |s: &str| {
        let accepted = match note {
            "" => format!("an integer in [{lo}, {hi}]"),
            n => format!("an integer in [{lo}, {hi}] ({n})"),
        };
        let v: i128 = s.parse().map_err(|_| format!("got `{s}`; accepted: {accepted}"))?;
        let in_range = lo.try_into().is_ok_and(|l: i128| l <= v) && hi.try_into().is_ok_and(|h: i128| v <= h);
        match T::try_from(v) {
            Ok(t) if in_range => Ok(t),
            _ => Err(format!("got {v}; accepted: {accepted}")),
        }
    }
}

/// A parser of the seeds of a study whose seeds run from 1, `--seeds 1..=S`, as the last
/// seed `S` in `[1, max]`; a bare `S` (the older spelling) means the same.
pub fn seeds_from_one(max: u64) -> impl Fn(&str) -> Result<u64, String> + Clone {
    move |s: &str| {
        let accepted = format!("1..=S with S in [1, {max}] (the study's seeds run from 1)");
        let last = match s.split_once("..=") {
            Some((a, b)) if a.trim() == "1" => b.trim(),
            Some(_) => return Err(format!("got `{s}`; accepted: {accepted}")),
            None => s.trim(),
        };
        match last.parse::<u64>() {
            Ok(v) if (1..=max).contains(&v) => Ok(v),
            _ => Err(format!("got `{s}`; accepted: {accepted}")),
        }
    }
}

/// A number of seconds in `(0, 86400]` (a trial of at most a day, as `trial.duration_s`).
pub fn seconds(s: &str) -> Result<f64, String> {
    let accepted = "seconds in (0, 86400]";
    let v: f64 = s.parse().map_err(|_| format!("got `{s}`; accepted: {accepted}"))?;
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(v)
    } else {
        Err(format!("got {s}; accepted: {accepted}"))
    }
}

/// The slowest `--max-speed` other than 0: a tick (1/6 s) then lasts 16.7 s of wall time,
/// slow enough to follow any single robot.
pub const MIN_SPEED: f64 = 0.01;
/// The fastest `--max-speed`: a tick then lasts 0.17 µs, less than the messages of one
/// tick take, so a higher bound would pace nothing (0 already means as fast as possible).
pub const MAX_SPEED: f64 = 1e6;

/// `--max-speed X`: 0 (as fast as possible) or `X` in [[`MIN_SPEED`], [`MAX_SPEED`]].
pub fn max_speed(s: &str) -> Result<f64, String> {
    let accepted =
        format!("0 (as fast as possible) or a number in [{MIN_SPEED}, {MAX_SPEED}] (times real time)");
    let v: f64 = s.parse().map_err(|_| format!("got `{s}`; accepted: {accepted}"))?;
    if v == 0.0 || (MIN_SPEED..=MAX_SPEED).contains(&v) {
        // -0 is 0
        Ok(v.abs())
    } else {
        // as written: 1e-300 printed as a float is 300 digits long
        Err(format!("got {s}; accepted: {accepted}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_out_of_range_negative_or_malformed_are_refused_with_the_range() {
        let robots = int_in(1u32, 1000, "trial.robots");
        assert_eq!(robots("20"), Ok(20));
        assert_eq!(robots("-1").unwrap_err(), "got -1; accepted: an integer in [1, 1000] (trial.robots)");
        assert!(robots("99999999999").unwrap_err().starts_with("got 99999999999;"));
        assert!(robots("1.5").unwrap_err().starts_with("got `1.5`;"));
        let seed = int_in(0u64, u64::MAX, "");
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert_eq!(seed("-1").unwrap_err(), "got -1; accepted: an integer in [0, 18446744073709551615]");
        let jobs = int_in(1usize, 1024, "");
        assert!(jobs("0").is_err() && jobs("1024").is_ok());
    }

    #[test]
    fn seeds_run_from_one() {
        let seeds = seeds_from_one(1000);
        assert_eq!(seeds("1..=10"), Ok(10));
        assert_eq!(seeds("10"), Ok(10));
        for bad in ["0", "2..=5", "1..=0", "1..=1001", "x", "-1"] {
            assert!(seeds(bad).unwrap_err().contains("1..=S with S in [1, 1000]"), "{bad}");
        }
    }

    #[test]
    fn max_speed_is_zero_or_in_range_and_seconds_are_positive_and_finite() {
        assert_eq!(max_speed("0"), Ok(0.0));
        assert_eq!(max_speed("-0"), Ok(0.0));
        assert_eq!(max_speed("50"), Ok(50.0));
        for bad in ["1e-300", "1e-20", "0.001", "1e7", "nan", "inf", "-1", "x"] {
            assert!(max_speed(bad).unwrap_err().contains("[0.01, 1000000]"), "{bad}");
        }
        assert_eq!(seconds("60"), Ok(60.0));
        for bad in ["0", "-1", "nan", "inf", "86401", "x"] {
            assert!(seconds(bad).is_err(), "{bad}");
        }
    }
}
