//! `scale.csv` and `trade-off.csv`: rows of serialisable structs as CSV, tidy for pandas:
//! an empty cell for none, floats to six significant digits (a measurement holds no more;
//! `0.5275000000000001` is `0.5275`), a list as a quoted JSON array (`"[0.445,0.8625]"`).

use serde_json::Value;

/// `v` to six significant digits, printed as the shortest decimal that reads back as it.
pub fn round6(v: f64) -> f64 {
    if v.is_finite() {
        format!("{v:.5e}").parse().unwrap_or(v)
    } else {
        v
    }
}

/// Whole numbers as they are, other numbers through [`round6`], inside arrays too.
fn rounded(v: &Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => n.as_f64().map_or(Value::Null, |f| Value::from(round6(f))),
        Value::Array(a) => Value::Array(a.iter().map(rounded).collect()),
        other => other.clone(),
    }
}

fn csv_value(v: &Value) -> String {
    match rounded(v) {
        Value::Null => String::new(),
        Value::String(s) if s.contains([',', '"', '\n']) => format!("\"{}\"", s.replace('"', "\"\"")),
        Value::String(s) => s,
        a @ Value::Array(_) => format!("\"{a}\""),
        other => other.to_string(),
    }
}

/// Rows of serialisable structs as CSV (header from the first row's fields).
pub fn to_csv<T: serde::Serialize>(rows: &[T]) -> String {
    let values: Vec<serde_json::Map<String, serde_json::Value>> = rows
        .iter()
        .filter_map(|r| match serde_json::to_value(r) {
            Ok(serde_json::Value::Object(m)) => Some(m),
            _ => None,
        })
        .collect();
    let Some(first) = values.first() else { return String::new() };
    // the columns that name a row first, then the rest in name order
    const FIRST: [&str; 6] = ["policy", "transport", "exchange", "range_m", "n", "seed"];
    let mut keys: Vec<&String> =
        FIRST.iter().filter_map(|k| first.get_key_value(*k).map(|(k, _)| k)).collect();
    keys.extend(first.keys().filter(|k| !FIRST.contains(&k.as_str())));
    let mut out = keys.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(",") + "\n";
    for m in &values {
        out += &keys.iter().map(|k| m.get(*k).map_or(String::new(), csv_value)).collect::<Vec<_>>().join(",");
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scale::measure::Point;
    use swarm_orchestrator::Transport;

    #[test]
    fn csv_has_a_header_and_one_line_per_row() {
        let p = Point { n: 5, transport: Transport::Ipc, ..Point::default() };
        let csv = to_csv(&[p.clone(), p]);
        assert_eq!(csv.lines().count(), 3);
        assert!(csv.starts_with("transport,exchange,range_m,n,seed,"), "{csv}");
    }

    #[test]
    fn cells_are_tidy() {
        let v = |j: &str| csv_value(&serde_json::from_str(j).unwrap());
        assert_eq!(v("0.5275000000000001"), "0.5275");
        assert_eq!(v("[0.445, 0.8625]"), "\"[0.445,0.8625]\"");
        assert_eq!(v("null"), "");
        assert_eq!(v("12"), "12");
        assert_eq!(v("1271.069674616332"), "1271.07");
        assert_eq!(v("\"a,b\""), "\"a,b\"");
    }
}
