//! The strict reading of a trials file for `swarm merge`: line 1 is the header, and every
//! other line is a complete row of a trial of the campaign (a known key with its own
//! columns, a seed of its replicates, one entry per robot in each slot list, numbers that
//! fit and are finite); anything else is refused, naming the file, the line and the field.
//!
//! (Resuming a campaign reads leniently instead, [`super::store::read`]: there a torn last
//! line is the expected trace of a killed run, and its trial simply runs again.)

use std::collections::HashMap;
use std::path::Path;
use std::str::FromStr;

use super::error::{InputError, MergeError};
use super::store::{csv_fields, KeyColumns, TrialRow, COLUMNS, HEADER, OLD_HEADER};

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
        Some(h) if h == OLD_HEADER => {
            return Err(bad(
                1,
                "the layout written before campaigns recorded `git_commit` (one packed `key`, space-separated lists): run the campaign again with this version".into(),
            ))
        }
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

/// A JSON array of `T` (whole numbers, booleans), or what is wrong with it.
fn list<T: serde::de::DeserializeOwned>(field: &str, s: &str, what: &str) -> Result<Vec<T>, String> {
    serde_json::from_str(s).map_err(|_| format!("`{field}` is `{}`: not a JSON array of {what}", clip(s)))
}

fn finite(field: &str, s: &str) -> Result<Vec<f64>, String> {
    // serde_json refuses NaN and infinities, which JSON cannot spell
    list(field, s, "finite numbers")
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
    let f = csv_fields(line).ok_or("an unterminated quote")?;
    if f.len() != COLUMNS {
        return Err(format!("{} fields, expected {COLUMNS} (`{HEADER}`)", f.len()));
    }
    let n = *robots.get(&f[0]).ok_or_else(|| {
        format!("unknown trial key `{}`: not a scenario of this campaign's experiments", clip(&f[0]))
    })?;
    let k = KeyColumns::of(&f[0])
        .ok_or_else(|| format!("trial key `{}` has no ALG-ARENA-nN part", clip(&f[0])))?;
    let want =
        [k.experiment, k.algorithm, k.arena, k.robots.to_string(), k.variant, k.d0.unwrap_or_default()];
    for (i, w) in want.iter().enumerate() {
        if f[1 + i] != *w {
            return Err(format!(
                "`{}` is `{}`, but the key `{}` says `{w}`",
                names[1 + i],
                clip(&f[1 + i]),
                f[0]
            ));
        }
    }
    let seed: u64 = whole("seed", &f[7], u64::MAX)?;
    if !(1..=replicates).contains(&seed) {
        return Err(format!("`seed` is {seed}: outside 1..={replicates}, the campaign's replicates"));
    }
    let total: u32 = whole("total_resources", &f[8], u32::MAX.into())?;
    let resources: Vec<u32> =
        slots("resources_per_slot", list(names[9], &f[9], "whole numbers in [0, 4294967295]")?, n)?;
    if resources.iter().map(|&r| u64::from(r)).sum::<u64>() != u64::from(total) {
        return Err(format!("`total_resources` is {total}, not the sum of `resources_per_slot`"));
    }
    let afflicted: Vec<bool> = slots("afflicted", list(names[10], &f[10], "true or false")?, n)?;
    let mut counts = [0u64; 7];
    for (k, c) in counts.iter_mut().enumerate() {
        *c = whole(names[13 + k], &f[13 + k], u64::MAX)?;
    }
    Ok(TrialRow {
        key: f[0].to_string(),
        seed,
        total_resources: total,
        resources,
        afflicted,
        motor_deltas: finite(names[11], &f[11])?,
        sensor_deltas: finite(names[12], &f[12])?,
        counts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robots() -> HashMap<String, usize> {
        HashMap::from([("bases/gpf-open-n2/none".to_string(), 2)])
    }

    #[test]
    fn a_row_of_the_campaign_parses_and_every_flaw_is_named() {
        let k = "bases/gpf-open-n2/none,bases,gpf,open,2,none,";
        let row = |rest: &str| format!("{k}{rest}");
        let ok = row(r#",1,3,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#);
        assert_eq!(parse(&ok, &robots(), 2).unwrap().resources, [1, 2]);
        for (line, says) in [
            (row(r#",1,3,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0"#), "19 fields"),
            (ok.replace(",gpf,open,2,", ",lpf,open,2,"), "`algorithm` is `lpf`, but the key"),
            (row(r#",3,3,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#), "outside 1..=2"),
            (
                row(r#",1,99999999999,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#),
                "`total_resources` is `99999999999`",
            ),
            (
                row(r#",1,NaN,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#),
                "`total_resources` is `NaN`",
            ),
            (row(r#",1,3,"[3]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#), "1 slots"),
            (row(r#",1,4,"[1,2]","[false,true]","[0.5]","[]",1,0,0,0,0,0,0"#), "not the sum"),
            (row(r#",1,3,"[1,2]","[0,2]","[0.5]","[]",1,0,0,0,0,0,0"#), "`afflicted` is `[0,2]`"),
            (row(r#",1,3,"[1,2]","[false,true]","[NaN]","[]",1,0,0,0,0,0,0"#), "`motor_deltas` is `[NaN]`"),
            (
                row(r#",1,3,"[1,2]","[false,true]","[0.5]","[1e999]",1,0,0,0,0,0,0"#),
                "`sensor_deltas` is `[1e999]`",
            ),
            (row(r#",1,3,"[1,2]","[false,true]","[0.5]","[]",-1,0,0,0,0,0,0"#), "`detections` is `-1`"),
            (row(r#",1,3,"[1,2"#), "unterminated quote"),
        ] {
            let e = parse(&line, &robots(), 2).unwrap_err();
            assert!(e.contains(says), "{line}: {e}");
        }
        let x = ok.replacen("bases/gpf-open-n2/none", "x", 1);
        assert!(parse(&x, &robots(), 2).unwrap_err().contains("unknown trial key `x`"));
    }
}
