//! Scenario errors that point at the file, line, column and field, and say what is wrong.

use std::borrow::Cow;
use std::fmt;

use toml::de::{DeTable, DeValue};

/// `text` with its control characters (terminal escapes, newlines, DEL) escaped as `\u{1b}`,
/// `\n`: user text (a file name, a scenario's name) safe to print in a message.
pub fn printable(text: &str) -> Cow<'_, str> {
    if text.chars().any(char::is_control) {
        let mut out = String::with_capacity(text.len() + 8);
        for c in text.chars() {
            if c.is_control() {
                out.extend(c.escape_debug());
            } else {
                out.push(c);
            }
        }
        Cow::Owned(out)
    } else {
        Cow::Borrowed(text)
    }
}

/// One thing wrong with a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The field, as a path into the file: `obstacles[2].radius`, `config.alpha`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
    /// 1-based line and column of the field in the file, when it is there.
    pub location: Option<(usize, usize)>,
    /// The `key=value` override that set the field, when one did.
    pub set_by: Option<String>,
}

impl Problem {
    /// A problem with a field, not yet located in the file.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into(), location: None, set_by: None }
    }
}

/// Everything wrong with one scenario source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioError {
    /// Where the scenario came from: a file path, `builtin:<name>` or `<string>`.
    pub origin: String,
    /// The problems, in file order where known.
    pub problems: Vec<Problem>,
}

impl ScenarioError {
    /// An error with a single problem.
    pub fn single(origin: impl Into<String>, problem: Problem) -> Self {
        Self { origin: origin.into(), problems: vec![problem] }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.problems.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}", printable(&self.origin))?;
            if let Some((line, column)) = p.location {
                write!(f, ":{line}:{column}")?;
            }
            if p.field.is_empty() {
                write!(f, ": {}", p.message)?;
            } else {
                write!(f, ": {}", p.field)?;
                if let Some(set_by) = &p.set_by {
                    write!(f, " (set by `{set_by}`)")?;
                }
                write!(f, ": {}", p.message)?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioError {}

/// One step of a field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Segment {
    Key(String),
    Index(usize),
}

/// Splits `a.b[2].c` into segments.
pub(crate) fn segments(path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            out.push(Segment::Key(key.to_owned()));
        }
        while let Some(end) = rest.find(']') {
            if let Ok(i) = rest[1..end].parse() {
                out.push(Segment::Index(i));
            }
            rest = &rest[end + 1..];
        }
    }
    out
}

/// The 1-based line and column of a field in TOML source: the key if the field is there,
/// else the nearest enclosing table that is.
pub(crate) fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let mut best = None;
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for segment in segments(path) {
        match segment {
            Segment::Key(key) => {
                let current = table.or_else(|| value.and_then(|v| v.as_table()))?;
                let (k, v) = current.iter().find(|(k, _)| k.get_ref().as_ref() == key)?;
                best = Some(k.span().start);
                value = Some(v.get_ref());
                table = None;
            }
            Segment::Index(i) => {
                let array = value?.as_array()?;
                let item = array.get(i)?;
                best = Some(item.span().start);
                value = Some(item.get_ref());
                table = None;
            }
        }
    }
    best.map(|offset| line_column(text, offset))
}

/// The 1-based line and column of a field (`obstacles[2].radius`) in TOML source: the key if
/// it is there, else the deepest part of its path that is (`None` if no part is).
pub fn locate_nearest(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut path = path.to_owned();
    loop {
        if let Some(found) = locate(text, &path) {
            return Some(found);
        }
        let cut = path.rfind(['.', '['])?;
        path.truncate(cut);
    }
}

/// 1-based line and column of a byte offset in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(before.len(), |nl| before.len() - nl - 1) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\n\n[route]\ngoal = [1.0, 2.0]\n\n[[obstacles]]\nkind = \"circle\"\ncentre = [0, 0]\nradius = 1\n\n[[obstacles]]\nkind = \"circle\"\nradius = -2\n";

    #[test]
    fn paths_split() {
        assert_eq!(
            segments("obstacles[2].radius"),
            vec![
                Segment::Key("obstacles".into()),
                Segment::Index(2),
                Segment::Key("radius".into())
            ]
        );
    }

    #[test]
    fn locates_keys_in_arrays_of_tables() {
        assert_eq!(locate(TEXT, "obstacles[1].radius"), Some((13, 1)));
        assert_eq!(locate(TEXT, "route.goal"), Some((4, 1)));
        assert_eq!(locate(TEXT, "obstacles[1].centre"), None);
        assert_eq!(
            locate_nearest(TEXT, "obstacles[1].centre").map(|l| l.0),
            Some(11),
            "the [[obstacles]] header"
        );
    }

    #[test]
    fn control_characters_in_names_are_escaped() {
        assert_eq!(printable("plain ö.toml"), "plain ö.toml");
        assert_eq!(
            printable("esc\u{1b}[31mred\nx\u{7f}.toml"),
            "esc\\u{1b}[31mred\\nx\\u{7f}.toml"
        );
        let e = ScenarioError::single("a\u{1b}[2J.toml", Problem::new("", "bad"));
        assert_eq!(e.to_string(), "a\\u{1b}[2J.toml: bad");
    }

    #[test]
    fn display_names_file_line_and_field() {
        let mut p = Problem::new("obstacles[1].radius", "must be positive");
        p.location = Some((13, 1));
        let e = ScenarioError::single("a.toml", p);
        assert_eq!(e.to_string(), "a.toml:13:1: obstacles[1].radius: must be positive");
    }
}
