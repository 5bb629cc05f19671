//! The YAML before it is typed: how deep it nests, numbers TOML cannot hold, and IR-SIM's rule
//! for giving each of `number` objects its own value of a key.

use serde_yaml_ng::Value;

/// How deep a world's collections may nest. IR-SIM's own worlds nest five or six levels;
/// libyaml takes time quadratic in the depth of flow collections (`[[[[...`).
pub(super) const MAX_NESTING: usize = 64;

/// `Err(line)` if the YAML nests collections deeper than `limit` (with the 1-based line where
/// it does). Flow collections count one level per bracket outside quotes and comments, block
/// collections one per indentation step and per `- ` that opens a line's entry: an upper
/// bound of the depth the parser will see, computed in one pass over the text.
pub(super) fn nesting_within(yaml: &str, limit: usize) -> Result<(), usize> {
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    let mut quote: Option<char> = None;
    for (number, line) in yaml.lines().enumerate() {
        let mut block = 0;
        if flow == 0 && quote.is_none() {
            let body = line.trim_start_matches(' ');
            if body.is_empty() || body.starts_with('#') {
                continue;
            }
            let indent = line.len() - body.len();
            while indents.last().is_some_and(|&i| i > indent) {
                indents.pop();
            }
            if indents.last() != Some(&indent) {
                indents.push(indent);
            }
            let mut rest = body;
            while let Some(after) = rest.strip_prefix('-').filter(|r| r.starts_with([' ', '\t'])) {
                block += 1;
                rest = after.trim_start();
            }
            block += indents.len();
        }
        let mut previous = ' ';
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (quote, c) {
                (Some('"'), '\\') => {
                    chars.next();
                }
                (Some(q), c) if c == q => {
                    // '' inside a single-quoted scalar is a quote, not its end.
                    if q == '\'' && chars.peek() == Some(&'\'') {
                        chars.next();
                    } else {
                        quote = None;
                    }
                }
                (Some(_), _) => {}
                (None, '#') if previous.is_whitespace() => break,
                (None, '"' | '\'') if flow > 0 || previous.is_whitespace() || previous == ':' => {
                    quote = Some(c);
                }
                // Outside flow collections, a bracket inside a plain scalar is text.
                (None, '[' | '{') if flow > 0 || previous.is_whitespace() || previous == '-' => {
                    flow += 1;
                }
                (None, ']' | '}') if flow > 0 => flow -= 1,
                _ => {}
            }
            if block + flow > limit {
                return Err(number + 1);
            }
            previous = c;
        }
    }
    Ok(())
}

/// The first number the translation could not write as a TOML number (NaN, infinite, or too
/// large to print without an exponent), with its field.
pub(super) fn unwritable_number(value: &Value, path: &mut String) -> Option<(String, f64)> {
    match value {
        Value::Number(n) => {
            let x = n.as_f64()?;
            (!x.is_finite() || x.abs() > 1e18).then(|| (path.clone(), x))
        }
        Value::Sequence(items) => items.iter().enumerate().find_map(|(i, item)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let found = unwritable_number(item, path);
            path.truncate(len);
            found
        }),
        Value::Mapping(map) => map.iter().find_map(|(key, item)| {
            let len = path.len();
            let key = key.as_str().map_or_else(|| format!("{key:?}"), str::to_owned);
            path.push_str(&if len == 0 { key } else { format!(".{key}") });
            let found = unwritable_number(item, path);
            path.truncate(len);
            found
        }),
        Value::Tagged(tagged) => unwritable_number(&tagged.value, path),
        _ => None,
    }
}

/// One of something, or a list of them (IR-SIM takes either almost everywhere).
pub(super) fn list(v: &Value) -> &[Value] {
    match v {
        Value::Sequence(items) => items,
        other => std::slice::from_ref(other),
    }
}

/// Whether a value is a list of numbers: a state, a goal, a velocity limit.
pub(super) fn is_numbers(v: &Value) -> bool {
    v.as_sequence().is_some_and(|items| !items.is_empty() && items.iter().all(Value::is_number))
}

/// The value of a key for each of `number` objects, as IR-SIM's `convert_list_length` gives
/// it: a scalar, a mapping or a list of numbers (one state, one limit) is every object's; any
/// other list holds one entry per object, padded with its last entry or cut short.
pub(super) fn per_object(v: &Value, number: usize) -> Vec<Value> {
    match v.as_sequence() {
        Some(items) if !items.is_empty() && !is_numbers(v) => {
            let last = &items[items.len() - 1];
            (0..number).map(|i| items.get(i).unwrap_or(last).clone()).collect()
        }
        _ => vec![v.clone(); number],
    }
}
