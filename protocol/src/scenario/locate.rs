//! Where a key of a scenario file is: the line and column of the value (or key) a dotted
//! field name such as `arena.nests[0][1]` points at, so an error can say `file:line:col`.

use crate::error::Location;

/// One step of a dotted field name: a key, or an index into an array.
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `arena.nests[0][1]` as `arena`, `nests`, `[0]`, `[1]`; a `?` (a step serde could not
/// name) ends the name.
fn steps(field: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in field.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key == "?" {
            break;
        }
        if !key.is_empty() {
            out.push(Step::Key(key));
        }
        while let Some(inner) = rest.strip_prefix('[') {
            let Some(end) = inner.find(']') else { return out };
            let Ok(i) = inner[..end].parse() else { return out };
            out.push(Step::Index(i));
            rest = &inner[end + 1..];
        }
    }
    out
}

/// The location in `text` of `field`'s value, or of the deepest part of it the text has
/// (a field the text leaves to the defaults is located at its table, if the text has
/// that); `None` if the text has none of it or does not parse.
pub(crate) fn locate(text: &str, field: &str) -> Option<Location> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut best = None;
    for step in steps(field) {
        let (key_span, next) = match step {
            Step::Key(k) => match item.as_table_like().and_then(|t| t.get_key_value(k)) {
                Some((key, next)) => (key.span(), next),
                None => break,
            },
            Step::Index(i) => match item.get(i) {
                Some(next) => (None, next),
                None => break,
            },
        };
        // A dotted key's implicit table has no span of its own, but its key has one.
        if let Some(span) = next.span().or(key_span) {
            best = Some(span.start);
        }
        item = next;
    }
    best.map(|offset| Location::of(text, offset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_name_splits_into_keys_and_indexes() {
        assert_eq!(
            steps("arena.nests[0][1]"),
            [Step::Key("arena"), Step::Key("nests"), Step::Index(0), Step::Index(1)]
        );
        assert_eq!(steps("degradation.faults.?"), [Step::Key("degradation"), Step::Key("faults")]);
        assert_eq!(steps("trial"), [Step::Key("trial")]);
    }

    #[test]
    fn values_keys_and_tables_are_located() {
        let text = "[trial]\nrobots = 5\n\n[arena]\nnests = [[1.0, 2.0], [3.0, 4.0]]\n[detector]\nadd_rule = { s = 1.5 }\n";
        let at = |field| locate(text, field).map(|l| (l.line, l.column));
        assert_eq!(at("trial.robots"), Some((2, 10)));
        assert_eq!(at("trial.duration_s"), Some((1, 1)), "a default: its table");
        assert_eq!(at("arena.nests[1][0]"), Some((5, 23)));
        assert_eq!(at("arena.nests[7]"), Some((5, 9)));
        assert_eq!(at("detector.add_rule.s"), Some((7, 18)));
        let dotted = |field| locate("x = 0\na.b = 1\n", field).map(|l| (l.line, l.column));
        assert_eq!(dotted("a.b"), Some((2, 7)));
        assert_eq!(dotted("a"), Some((2, 1)), "an implicit table: its key");
        assert_eq!(at("robot.radius"), None);
        assert_eq!(locate("[trial", "trial"), None);
    }
}
