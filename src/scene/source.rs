//! Reading a scene file: TOML text → [`SceneSpec`], with every problem located by field path
//! and by line and column in the text.

use std::fmt;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use super::spec::SceneSpec;
use crate::shown;

/// One step of a path into the scene document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A key of a table.
    Key(String),
    /// An index into an array (or array of tables).
    Index(usize),
}

/// Where a field is in the scene, e.g. `walls[2].normal`.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct FieldPath(pub Vec<Segment>);

impl FieldPath {
    /// The path of a top-level key.
    pub fn key(key: &str) -> Self {
        Self(vec![Segment::Key(key.to_owned())])
    }

    /// This path with `key` appended.
    pub fn field(&self, key: &str) -> Self {
        let mut segments = self.0.clone();
        segments.push(Segment::Key(key.to_owned()));
        Self(segments)
    }

    /// This path with `index` appended.
    pub fn index(&self, index: usize) -> Self {
        let mut segments = self.0.clone();
        segments.push(Segment::Index(index));
        Self(segments)
    }

    /// This path up to its last key: the field itself, or for an element of an array (at any
    /// depth of arrays) the field holding the array.
    fn up_to_last_key(&self) -> Self {
        let keep = self
            .0
            .iter()
            .rposition(|segment| matches!(segment, Segment::Key(_)))
            .map_or(0, |last| last + 1);
        Self(self.0[..keep].to_vec())
    }

    fn from_ignored(path: &serde_ignored::Path<'_>) -> Self {
        use serde_ignored::Path;
        match path {
            Path::Root => Self::default(),
            Path::Seq { parent, index } => Self::from_ignored(parent).index(*index),
            Path::Map { parent, key } => Self::from_ignored(parent).field(key),
            Path::Some { parent }
            | Path::NewtypeStruct { parent }
            | Path::NewtypeVariant { parent } => Self::from_ignored(parent),
        }
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return write!(f, "(top level)");
        }
        for (k, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(key) if k == 0 => write!(f, "{key}")?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// One thing wrong with a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The field at fault.
    pub path: FieldPath,
    /// 1-based line and column in the scene text, when known.
    pub location: Option<(usize, usize)>,
    /// What is wrong, and what would be right.
    pub message: String,
}

impl Problem {
    /// The problem as a message says it: `origin:line:column: path: message` (without the
    /// line and column where they are not known).
    pub fn located_in(&self, origin: &str) -> String {
        match self.location {
            Some((line, column)) => {
                format!("{origin}:{line}:{column}: {}: {}", self.path, self.message)
            }
            None => format!("{origin}: {}: {}", self.path, self.message),
        }
    }
}

/// Everything wrong with a scene (never empty).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// The file name or preset the scene came from.
    pub origin: String,
    /// The problems, in the order of the file where known.
    pub problems: Vec<Problem>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let count = self.problems.len();
        writeln!(
            f,
            "{}: {} in the scene:",
            self.origin,
            crate::shown::count(count, "problem")
        )?;
        for p in &self.problems {
            writeln!(f, "  {}", p.located_in(&self.origin))?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// The error of a scene with one problem that concerns it as a whole rather than a field:
    /// a file that cannot be read, text that is not UTF-8 or not TOML. `location` is the line
    /// and column of the problem, where known.
    pub fn whole(origin: &str, location: Option<(usize, usize)>, message: String) -> Self {
        Self {
            origin: origin.to_owned(),
            problems: vec![Problem {
                path: FieldPath::default(),
                location,
                message,
            }],
        }
    }
}

/// A scene's text with its parsed document, for locating fields.
pub struct SceneSource<'a> {
    origin: String,
    text: &'a str,
    document: Spanned<DeTable<'a>>,
}

impl<'a> SceneSource<'a> {
    /// Parses the TOML syntax of `text` (from `origin`, a file name or preset).
    pub fn parse(origin: &str, text: &'a str) -> Result<Self, SceneError> {
        match DeTable::parse(text) {
            Ok(document) => Ok(Self {
                origin: origin.to_owned(),
                text,
                document,
            }),
            Err(error) => Err(SceneError::whole(
                origin,
                error.span().map(|s| line_column(text, s.start)),
                format!("not valid TOML: {}", error.message()),
            )),
        }
    }

    /// Where the scene came from.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Deserialises the spec, with a problem for every unknown key (all of them, each at its
    /// key) and for every value of the wrong type, each with its own located message.
    ///
    /// The deserialiser stops at the first value of the wrong type. To find the others, the
    /// field holding it (the whole array, for an element of one) is taken out of a copy of
    /// the document and the copy read again, until it reads or [`MAX_TYPE_PASSES`] passes.
    /// An error at a field enclosing one taken out (its table missing a field, say) comes of
    /// the taking out and is not reported: that enclosing field (a wall, a generator) is taken
    /// out in turn, and the reading goes on.
    ///
    /// When only single values (no table, array or element of one) were taken out and the copy
    /// then reads, the spec read, holding their fields' defaults, is returned with the
    /// problems, so that the values of every other field are checked in the same pass (a scene
    /// with problems is refused); otherwise the problems found are the error.
    pub fn spec(&self) -> Result<(SceneSpec, Vec<Problem>), SceneError> {
        let mut document = self.document.clone();
        let mut unknown: Vec<FieldPath> = Vec::new();
        let mut taken_out: Vec<FieldPath> = Vec::new();
        let mut only_values = true;
        let mut read = None;
        let mut problems = Vec::new();
        for _ in 0..MAX_TYPE_PASSES {
            let deserializer = toml::de::Deserializer::from(document.clone());
            // Unknown keys are read by their place in the copy, which is the text's only while
            // no element of an array has been taken out.
            let in_place = !taken_out
                .iter()
                .any(|out| matches!(out.0.last(), Some(Segment::Index(_))));
            let result = serde_ignored::deserialize(deserializer, |path| {
                let path = FieldPath::from_ignored(&path);
                if in_place && !unknown.contains(&path) {
                    unknown.push(path);
                }
            });
            let error = match result {
                Ok(spec) if taken_out.is_empty() => return Ok((spec, self.unknown(unknown))),
                Ok(spec) => {
                    read = Some(spec);
                    break;
                }
                Err(error) => error,
            };
            let Some(offset) = error.span().map(|s| s.start) else {
                if taken_out.is_empty() {
                    problems.push(Problem {
                        path: FieldPath::default(),
                        location: None,
                        message: readable(error.message().trim()),
                    });
                }
                break;
            };
            let path = self.path_at(offset);
            let field = if taken_out.iter().any(|out| out.0.starts_with(&path.0)) {
                // Of the taking out (a required field missing): take out the whole of what
                // encloses it, an element of an array of tables say, and read on.
                path
            } else {
                problems.push(Problem {
                    location: Some(line_column(self.text, offset)),
                    path: path.clone(),
                    message: readable(error.message().trim()),
                });
                path.up_to_last_key()
            };
            let Some(removed) = take_out(document.get_mut(), &field.0) else {
                break;
            };
            only_values &= removed == Removed::Value;
            taken_out.push(field);
        }
        problems.extend(self.unknown(unknown));
        match read {
            Some(spec) if only_values => Ok((spec, problems)),
            _ => Err(self.error(problems)),
        }
    }

    /// A problem for each unknown key, at the key.
    fn unknown(&self, paths: Vec<FieldPath>) -> Vec<Problem> {
        paths
            .into_iter()
            .map(|path| Problem {
                location: self
                    .spans_of(&path)
                    .0
                    .map(|s| line_column(self.text, s.start)),
                path,
                message: "unknown key (misspelt, or not part of the scene format)".to_owned(),
            })
            .collect()
    }

    /// The path of the innermost field whose key or value spans byte `offset`.
    fn path_at(&self, offset: usize) -> FieldPath {
        let mut path = FieldPath::default();
        find_in_table(self.document.get_ref(), offset, &mut path);
        path
    }

    /// A problem at `path`, located in the text (at the nearest enclosing field that exists).
    pub fn problem(&self, path: FieldPath, message: String) -> Problem {
        Problem {
            location: self
                .spans_of(&path)
                .1
                .map(|s| line_column(self.text, s.start)),
            path,
            message,
        }
    }

    /// The error for a list of problems, sorted by their place in the file.
    pub fn error(&self, mut problems: Vec<Problem>) -> SceneError {
        problems.sort_by_key(|p| p.location.unwrap_or((usize::MAX, 0)));
        SceneError {
            origin: self.origin.clone(),
            problems,
        }
    }

    /// The spans of the key and of the value at `path`; for a path that does not exist in the
    /// text, those of its deepest part that does. A value that is a table is located at its key
    /// (its header line).
    fn spans_of(&self, path: &FieldPath) -> (Option<Range<usize>>, Option<Range<usize>>) {
        let mut best = (None, None);
        let mut table: Option<&DeTable<'_>> = Some(self.document.get_ref());
        let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
        for segment in &path.0 {
            let found = match segment {
                Segment::Key(key) => table
                    .and_then(|t| t.iter().find(|(k, _)| k.get_ref() == key))
                    .map(|(k, v)| (Some(k.span()), v)),
                Segment::Index(index) => array.and_then(|a| a.get(*index)).map(|v| (None, v)),
            };
            let Some((key_span, value)) = found else {
                break;
            };
            let value_span = match (value.get_ref(), &key_span) {
                (DeValue::Table(_), Some(key_span)) => key_span.clone(),
                _ => value.span(),
            };
            best = (
                Some(key_span.unwrap_or_else(|| value_span.clone())),
                Some(value_span),
            );
            table = match value.get_ref() {
                DeValue::Table(t) => Some(t),
                _ => None,
            };
            array = match value.get_ref() {
                DeValue::Array(a) => Some(a.as_ref()),
                _ => None,
            };
        }
        best
    }
}

/// The words of a type error of the deserialiser, said in the scene format's terms: the
/// number found unquoted, as [`crate::shown::number`] (serde writes `1e-300` with three hundred digits), and
/// the types by what they are in a scene file (`f64`: a number, `u64`: a whole number, a
/// sequence: an array, a map or a struct: a table). Also for the sweep file, which is TOML.
pub fn readable(message: &str) -> String {
    const WORDS: [(&str, &str); 10] = [
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected u64", "expected a whole number, 0 or more"),
        ("expected u32", "expected a whole number, 0 or more"),
        ("expected usize", "expected a whole number, 0 or more"),
        ("expected i64", "expected a whole number"),
        ("expected a sequence", "expected an array"),
        ("invalid type: sequence", "invalid type: an array"),
        ("invalid type: map", "invalid type: a table"),
        ("invalid type: string ", "invalid type: the text "),
    ];
    let text = number_named(message, "floating point `", "the number");
    let text = number_named(&text, "integer `", "the whole number");
    let text = match text.split_once("expected struct ") {
        // The name of the spec's Rust type, e.g. `ContactSpec`, means nothing in a scene.
        Some((before, after)) => {
            let name = after
                .find(|c: char| !c.is_alphanumeric())
                .unwrap_or(after.len());
            format!("{before}expected a table{}", &after[name..])
        }
        None => text,
    };
    let text = WORDS
        .iter()
        .fold(text, |text, (serde, ours)| text.replace(serde, ours));
    whole_number_hint(&text)
}

/// `message` (in [`readable`]'s words) with a hint where a whole number was wanted and one
/// that would do was written as a decimal (`1e2`, `100.0`): TOML reads that as a
/// floating-point number, and "the number 100, expected a whole number" alone puzzles.
fn whole_number_hint(message: &str) -> String {
    const FOUND: &str = "invalid type: the number ";
    const WANTED: &str = ", expected a whole number";
    let Some((before, rest)) = message.split_once(FOUND) else {
        return message.to_owned();
    };
    let Some((number, after)) = rest.split_once(WANTED) else {
        return message.to_owned();
    };
    let whole = number.parse::<f64>().ok().filter(|value| {
        let allowed = *value >= 0.0 || !after.starts_with(", 0 or more");
        allowed && value.fract() == 0.0 && value.abs() < 2f64.powi(63)
    });
    match whole {
        Some(value) => format!(
            "{before}{FOUND}{number} written as a decimal{WANTED}{after}: write it without a \
             decimal point or an exponent, as {}",
            value as i64
        ),
        None => message.to_owned(),
    }
}

/// `message` with each number quoted after `prefix` (up to the closing backtick) written as
/// `name` and the number as [`shown`].
fn number_named(message: &str, prefix: &str, name: &str) -> String {
    let mut text = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(start) = rest.find(prefix) {
        let after = &rest[start + prefix.len()..];
        let Some(end) = after.find('`') else {
            break;
        };
        text.push_str(&rest[..start]);
        match after[..end].parse::<f64>() {
            Ok(number) => text.push_str(&format!("{name} {}", shown::number(number))),
            Err(_) => text.push_str(&rest[start..start + prefix.len() + end + 1]),
        }
        rest = &after[end + 1..];
    }
    text.push_str(rest);
    text
}

/// The most passes of [`SceneSource::spec`] over one scene: as many values of the wrong type
/// as it reports at once.
const MAX_TYPE_PASSES: usize = 32;

/// Takes the field at `path` (keys, and indices into arrays) out of `table`: what it was, or
/// `None` if it was not there. An element taken out of an array leaves the others in their
/// places in the text, which is where a problem's path is read from.
fn take_out(table: &mut DeTable<'_>, path: &[Segment]) -> Option<Removed> {
    match path {
        [Segment::Key(last)] => {
            let key = table.keys().find(|k| k.get_ref() == last).cloned()?;
            table.remove(&key).map(|value| match value.get_ref() {
                DeValue::Table(_) | DeValue::Array(_) => Removed::Structure,
                _ => Removed::Value,
            })
        }
        [Segment::Key(key), rest @ ..] => table
            .iter_mut()
            .find(|(k, _)| k.get_ref() == key)
            .and_then(|(_, value)| take_out_of_value(value, rest)),
        _ => None,
    }
}

/// [`take_out`] for the rest of a path inside `value` (a table, or an array of them).
fn take_out_of_value(value: &mut Spanned<DeValue<'_>>, path: &[Segment]) -> Option<Removed> {
    match (value.get_mut(), path) {
        (DeValue::Table(table), _) => take_out(table, path),
        (DeValue::Array(items), [Segment::Index(index)]) if *index < items.len() => {
            let mut kept = DeArray::new();
            for (k, item) in items.iter().enumerate() {
                if k != *index {
                    kept.push(item.clone());
                }
            }
            *items = kept;
            Some(Removed::Structure)
        }
        (DeValue::Array(items), [Segment::Index(index), rest @ ..]) => items
            .get_mut(*index)
            .and_then(|item| take_out_of_value(item, rest)),
        _ => None,
    }
}

/// What [`take_out`] took out of a document.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Removed {
    /// A single value: the spec read without it holds that field's default.
    Value,
    /// A table, an array or an element of one: the spec read without it lacks a part.
    Structure,
}

fn spans(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

/// Searches `table` depth-first for the field at `offset`, extending `path` to it. (A table
/// written as a `[header]` does not span its own keys, so every branch is searched.)
fn find_in_table(table: &DeTable<'_>, offset: usize, path: &mut FieldPath) -> bool {
    for (key, value) in table.iter() {
        path.0.push(Segment::Key(key.get_ref().to_string()));
        if find_in_value(value, offset, path) || spans(&key.span(), offset) {
            return true;
        }
        path.0.pop();
    }
    false
}

fn find_in_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &mut FieldPath) -> bool {
    let inner = match value.get_ref() {
        DeValue::Table(table) => find_in_table(table, offset, path),
        DeValue::Array(array) => array.iter().enumerate().any(|(index, item)| {
            path.0.push(Segment::Index(index));
            let found = find_in_value(item, offset, path);
            if !found {
                path.0.pop();
            }
            found
        }),
        _ => false,
    };
    inner || spans(&value.span(), offset)
}

/// 1-based line and column of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
