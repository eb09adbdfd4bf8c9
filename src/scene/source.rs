//! Reading a scene file: TOML text → [`SceneSpec`], with every problem located by field path
//! and by line and column in the text.

use std::fmt;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::spec::SceneSpec;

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
            "{}: {count} problem{} in the scene:",
            self.origin,
            if count == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            match p.location {
                Some((line, column)) => writeln!(
                    f,
                    "  {}:{line}:{column}: {}: {}",
                    self.origin, p.path, p.message
                )?,
                None => writeln!(f, "  {}: {}: {}", self.origin, p.path, p.message)?,
            }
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
    /// key). A value of the wrong type stops deserialisation with its own located message.
    pub fn spec(&self) -> Result<(SceneSpec, Vec<Problem>), SceneError> {
        let mut unknown = Vec::new();
        let deserializer = toml::de::Deserializer::from(self.document.clone());
        let result = serde_ignored::deserialize(deserializer, |path| {
            unknown.push(FieldPath::from_ignored(&path));
        });
        let mut problems: Vec<Problem> = unknown
            .into_iter()
            .map(|path| Problem {
                location: self
                    .spans_of(&path)
                    .0
                    .map(|s| line_column(self.text, s.start)),
                path,
                message: "unknown key (misspelt, or not part of the scene format)".to_owned(),
            })
            .collect();
        match result {
            Ok(spec) => Ok((spec, problems)),
            Err(error) => {
                let offset = error.span().map(|s| s.start);
                problems.push(Problem {
                    path: offset.map(|o| self.path_at(o)).unwrap_or_default(),
                    location: offset.map(|o| line_column(self.text, o)),
                    message: readable(error.message().trim()),
                });
                Err(self.error(problems))
            }
        }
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

/// A number as a problem quotes it: plain when of an everyday size, otherwise in exponent form
/// (`1e300`, not three hundred digits).
pub(super) fn shown(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-4..1e12).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// The words of a type error of the deserialiser, said in the scene format's terms: the
/// number found unquoted, as [`shown`] (serde writes `1e-300` with three hundred digits), and
/// the types by what they are in a scene file (`f64`: a number, `u64`: a whole number, a
/// sequence: an array, a map or a struct: a table).
fn readable(message: &str) -> String {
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
    WORDS
        .iter()
        .fold(text, |text, (serde, ours)| text.replace(serde, ours))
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
            Ok(number) => text.push_str(&format!("{name} {}", shown(number))),
            Err(_) => text.push_str(&rest[start..start + prefix.len() + end + 1]),
        }
        rest = &after[end + 1..];
    }
    text.push_str(rest);
    text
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
