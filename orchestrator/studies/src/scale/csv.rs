//! `scale.csv` and `trade-off.csv`: rows of serialisable structs as CSV.

fn csv_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.replace(',', ";"),
        serde_json::Value::Array(a) => a.iter().map(csv_value).collect::<Vec<_>>().join(" "),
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
}
