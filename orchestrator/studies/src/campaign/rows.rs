//! The strict reading of a trials file for `swarm merge`: line 1 is the header, and every
//! other line is a complete row of a trial of the campaign (a known key, a seed of its
//! replicates, one entry per robot in each slot list, numbers that fit and are finite);
//! anything else is refused, naming the file, the line and the field.
//!
//! (Resuming a campaign reads leniently instead, [`super::store::read`]: there a torn last
//! line is the expected trace of a killed run, and its trial simply runs again.)

use std::collections::HashMap;
use std::path::Path;
use std::str::FromStr;

use super::error::{InputError, MergeError};
use super::store::{TrialRow, HEADER};

/// The rows of the trials file `file` with their line numbers (none if the file is absent:
/// a shard that finished no trial). `robots` gives each scenario key of the campaign its
/// swarm size; seeds run `1..=replicates`.
pub fn read_strict(
    file: &Path,
    robots: &HashMap<String, usize>,
    replicates: u64,
) -> Result<Vec<(usize, TrialRow)>, InputError> {
    let text = match std::fs::read_to_string(file) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => return Err(MergeError::Read { file: file.into(), source }.into()),
    };
    let bad = |line: usize, what: String| InputError::from(MergeError::Row { file: file.into(), line, what });
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h == HEADER => {}
        Some(h) => return Err(bad(1, format!("expected the header `{HEADER}`, got `{}`", clip(h)))),
        None => return Err(bad(1, format!("empty file: expected the header `{HEADER}`"))),
    }
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let row = parse(line, robots, replicates).map_err(|what| bad(i + 2, what))?;
        out.push((i + 2, row));
    }
    Ok(out)
}

/// A long line cut for a message.
fn clip(s: &str) -> String {
    match s.char_indices().nth(80) {
        Some((i, _)) => format!("{}...", &s[..i]),
        None => s.to_string(),
    }
}

fn whole<T: FromStr>(field: &str, s: &str, max: u64) -> Result<T, String> {
    s.parse().map_err(|_| format!("`{field}` is `{}`: not a whole number in [0, {max}]", clip(s)))
}

fn wholes<T: FromStr>(field: &str, s: &str, max: u64) -> Result<Vec<T>, String> {
    s.split_whitespace().map(|t| whole(field, t, max)).collect()
}

fn finite(field: &str, s: &str) -> Result<Vec<f64>, String> {
    s.split_whitespace()
        .map(|t| match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{field}` holds `{}` where a finite number is required", clip(t))),
        })
        .collect()
}

fn slots<T>(field: &str, v: Vec<T>, robots: usize) -> Result<Vec<T>, String> {
    if v.len() == robots {
        Ok(v)
    } else {
        Err(format!("`{field}` has {} slots, but the trial's swarm has {robots} robots", v.len()))
    }
}

/// One line as a row of the campaign, or what is wrong with it.
fn parse(line: &str, robots: &HashMap<String, usize>, replicates: u64) -> Result<TrialRow, String> {
    let names: Vec<&str> = HEADER.split(',').collect();
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != names.len() {
        return Err(format!("{} fields, expected {} (`{HEADER}`)", f.len(), names.len()));
    }
    let n = *robots.get(f[0]).ok_or_else(|| {
        format!("unknown trial key `{}`: not a scenario of this campaign's experiments", clip(f[0]))
    })?;
    let seed: u64 = whole("seed", f[1], u64::MAX)?;
    if !(1..=replicates).contains(&seed) {
        return Err(format!("`seed` is {seed}: outside 1..={replicates}, the campaign's replicates"));
    }
    let total: u32 = whole("total_resources", f[2], u32::MAX.into())?;
    let resources: Vec<u32> = slots("resources_per_slot", wholes(names[3], f[3], u32::MAX.into())?, n)?;
    if resources.iter().map(|&r| u64::from(r)).sum::<u64>() != u64::from(total) {
        return Err(format!("`total_resources` is {total}, not the sum of `resources_per_slot`"));
    }
    let afflicted: Vec<u8> = slots("afflicted", wholes(names[4], f[4], 1)?, n)?;
    if afflicted.iter().any(|&a| a > 1) {
        return Err("`afflicted` holds a value other than 0 or 1".into());
    }
    let mut counts = [0u64; 7];
    for (k, c) in counts.iter_mut().enumerate() {
        *c = whole(names[7 + k], f[7 + k], u64::MAX)?;
    }
    Ok(TrialRow {
        key: f[0].to_string(),
        seed,
        total_resources: total,
        resources,
        afflicted: afflicted.into_iter().map(|a| a == 1).collect(),
        motor_deltas: finite(names[5], f[5])?,
        sensor_deltas: finite(names[6], f[6])?,
        counts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robots() -> HashMap<String, usize> {
        HashMap::from([("k".to_string(), 2)])
    }

    #[test]
    fn a_row_of_the_campaign_parses_and_every_flaw_is_named() {
        let ok = "k,1,3,1 2,0 1,0.5,,1,0,0,0,0,0,0";
        assert_eq!(parse(ok, &robots(), 2).unwrap().resources, [1, 2]);
        for (line, says) in [
            ("k,1,3,1 2,0 1,0.5,,1,0,0,0,0,0", "13 fields"),
            ("x,1,3,1 2,0 1,0.5,,1,0,0,0,0,0,0", "unknown trial key `x`"),
            ("k,3,3,1 2,0 1,0.5,,1,0,0,0,0,0,0", "outside 1..=2"),
            ("k,1,99999999999,1 2,0 1,0.5,,1,0,0,0,0,0,0", "`total_resources` is `99999999999`"),
            ("k,1,NaN,1 2,0 1,0.5,,1,0,0,0,0,0,0", "`total_resources` is `NaN`"),
            ("k,1,3,3,0 1,0.5,,1,0,0,0,0,0,0", "1 slots"),
            ("k,1,4,1 2,0 1,0.5,,1,0,0,0,0,0,0", "not the sum"),
            ("k,1,3,1 2,0 2,0.5,,1,0,0,0,0,0,0", "other than 0 or 1"),
            ("k,1,3,1 2,0 1,NaN,,1,0,0,0,0,0,0", "`motor_deltas` holds `NaN`"),
            ("k,1,3,1 2,0 1,0.5,inf,1,0,0,0,0,0,0", "`sensor_deltas` holds `inf`"),
            ("k,1,3,1 2,0 1,0.5,,-1,0,0,0,0,0,0", "`detections` is `-1`"),
        ] {
            let e = parse(line, &robots(), 2).unwrap_err();
            assert!(e.contains(says), "{line}: {e}");
        }
    }
}
