//! Errors of reading a scenario file, each located at `file:line:column` (the same
//! [`Location`] as the model files' errors).

use core::fmt;
use core::ops::Range;

use thiserror::Error;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::model_file::{Location, ModelFileError};
use crate::named_settings::{Step, dotted};
use crate::toml_input;

use super::MAX_MAGNITUDE;

/// Why a scenario was refused. Every variant but [`Self::Read`] starts its message with a
/// [`Location`]: in the scenario file, or — for [`Self::Model`] — in the model file it names;
/// [`Self::Override`] names the override instead.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("{path}: cannot read the scenario file: {error}")]
    Read {
        /// The path tried.
        path: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// Not TOML, or a key, type or value the format does not have (unknown keys, wrong types,
    /// unknown names of methods, controllers, allocators, …, missing keys).
    #[error("{at}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// What, as the TOML reader says it, prefixed by the table it is in.
        message: String,
    },
    /// A rule of the format is broken (`docs/scenarios.md`): a value out of range, an unknown
    /// body or joint name, a length that does not match the model, keys that belong to another
    /// choice, ….
    #[error("{at}: {message}")]
    Invalid {
        /// Where.
        at: Location,
        /// What.
        message: String,
        /// The dotted key the error is about, where it is about one (`message` then starts
        /// with it, `` `control.tracker.base`: … ``): a key whose value the file may hold in a
        /// table it is located at rather than at the key itself.
        key: Option<String>,
    },
    /// The model file named by `model` could not be read.
    #[error("{at}: model `{model}`: cannot read {tried}: {error}")]
    ModelRead {
        /// The `model` key's value in the scenario.
        at: Location,
        /// `model` as written.
        model: String,
        /// The path tried (relative to the scenario file's directory).
        tried: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// An override (`smm run --set`, `pydq.Scenario.with_overrides`) was refused: its key
    /// leads nowhere, or the scenario it makes is refused at the value it sets (`message` is
    /// then what the same value gets in a file).
    #[error("{origin}: override `{assignment}`: {message}")]
    Override {
        /// The scenario overridden.
        origin: String,
        /// The override, `key = value`.
        assignment: String,
        /// Why.
        message: String,
    },
    /// The model file was refused; its own error, located in the model file, comes first.
    #[error("{error} (the model of {at})")]
    Model {
        /// The `model` key's value in the scenario.
        at: Location,
        /// The model file's error.
        error: Box<ModelFileError>,
    },
}

impl ScenarioError {
    /// The location of the error in the scenario file (for [`Self::Model`], of its `model`
    /// key); `None` for [`Self::Read`] and [`Self::Override`].
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Read { .. } | Self::Override { .. } => None,
            Self::Syntax { at, .. }
            | Self::Invalid { at, .. }
            | Self::ModelRead { at, .. }
            | Self::Model { at, .. } => Some(at),
        }
    }
}

/// The text being read and its name, to turn byte spans into [`ScenarioError`]s.
#[derive(Clone, Copy)]
pub(super) struct Source<'a> {
    pub text: &'a str,
    pub origin: &'a str,
}

impl Source<'_> {
    /// The [`Location`] where `span` starts.
    pub fn at(&self, span: &Range<usize>) -> Location {
        Location::of(self.origin, self.text, span.start)
    }

    /// A [`ScenarioError::Invalid`] at `span`.
    pub fn invalid(&self, span: &Range<usize>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            at: self.at(span),
            message: message.into(),
            key: None,
        }
    }

    /// A [`ScenarioError::Invalid`] about the key at `path` (dotted in the message), located
    /// at it or, if the file does not have it (a key a default filled in), at the nearest
    /// table on the path that the file has.
    pub fn invalid_at(&self, path: &[Step], message: impl fmt::Display) -> ScenarioError {
        let span = DeTable::parse(self.text).ok().and_then(|root| {
            (1..=path.len())
                .rev()
                .find_map(|n| span_of(root.get_ref(), &path[..n]))
        });
        self.invalid_about(&span.unwrap_or(0..0), &dotted(path), message)
    }

    /// A [`ScenarioError::Invalid`] at `span` about the dotted `key`, which leads the message:
    /// `` `key`: message ``.
    pub fn invalid_about(
        &self,
        span: &Range<usize>,
        key: &str,
        message: impl fmt::Display,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            at: self.at(span),
            message: format!("`{key}`: {message}"),
            key: Some(key.to_owned()),
        }
    }

    /// A [`ScenarioError::Syntax`] from the TOML reader's error, prefixed by the table it is
    /// in.
    pub fn syntax(&self, error: &toml::de::Error) -> ScenarioError {
        let span = error.span().unwrap_or(0..0);
        let context = match table_path(self.text, span.start) {
            Some(path) => format!("[{path}]: "),
            None => String::new(),
        };
        ScenarioError::Syntax {
            at: self.at(&span),
            message: format!("{context}{}", toml_input::message(self.text, error)),
        }
    }

    /// Refuses the first NaN or infinite number anywhere in the file, or the first beyond
    /// [`MAX_MAGNITUDE`] in magnitude (but the counts of `[limits]`), at its own position.
    pub fn numbers_in_range(&self) -> Result<(), ScenarioError> {
        let Ok(root) = DeTable::parse(self.text) else {
            return Ok(()); // the serde read has already reported syntax errors
        };
        let mut found = None;
        walk_table(root.get_ref(), "", &mut |path, value| {
            let (literal, number) = match value.get_ref() {
                DeValue::Float(f) => (f.as_str(), f.as_str().replace('_', "").parse().ok()),
                DeValue::Integer(i) => {
                    let digits = i.as_str().replace('_', "");
                    let number = i128::from_str_radix(&digits, i.radix()).ok();
                    (i.as_str(), number.map(|n| n as f64))
                }
                _ => return,
            };
            // An integer or float the reader cannot convert is its own (located) error.
            let Some(number) = number else { return };
            let why = if !number.is_finite() {
                "every number in a scenario must be finite".to_owned()
            } else if number.abs() > MAX_MAGNITUDE && !path.starts_with("limits.") {
                format!("every number in a scenario must be at most {MAX_MAGNITUDE:e} in magnitude")
            } else {
                return;
            };
            if found.is_none() {
                found = Some((value.span(), format!("`{path}` = {literal}: {why}")));
            }
        });
        match found {
            Some((span, message)) => Err(self.invalid(&span, message)),
            None => Ok(()),
        }
    }
}

/// Calls `f` with the dotted path and the value of every leaf of `table`.
fn walk_table(table: &DeTable<'_>, prefix: &str, f: &mut dyn FnMut(&str, &Spanned<DeValue<'_>>)) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        walk_value(value, &path, f);
    }
}

fn walk_value(
    value: &Spanned<DeValue<'_>>,
    path: &str,
    f: &mut dyn FnMut(&str, &Spanned<DeValue<'_>>),
) {
    match value.get_ref() {
        DeValue::Table(t) => walk_table(t, path, f),
        DeValue::Array(items) => {
            for (k, item) in items.iter().enumerate() {
                walk_value(item, &format!("{path}[{k}]"), f);
            }
        }
        _ => f(path, value),
    }
}

/// The dotted path of the innermost table that holds byte `offset` (`control`,
/// `control.tracker.allocation.barriers[1]`, …), if it is not the top level.
fn table_path(text: &str, offset: usize) -> Option<String> {
    let root = DeTable::parse(text).ok()?;
    let mut best: Option<(usize, String)> = None;
    let mut consider = |path: &str, start: usize| {
        if start <= offset && best.as_ref().is_none_or(|(s, _)| start >= *s) {
            best = Some((start, path.to_owned()));
        }
    };
    tables(root.get_ref(), "", &mut consider);
    best.map(|(_, path)| path)
}

/// Calls `f` with the path and the start of every table (and table in an array) under
/// `table`.
fn tables(table: &DeTable<'_>, prefix: &str, f: &mut dyn FnMut(&str, usize)) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        match value.get_ref() {
            DeValue::Table(t) => {
                f(&path, key.span().start.min(value.span().start));
                tables(t, &path, f);
            }
            DeValue::Array(items) => {
                for (k, item) in items.iter().enumerate() {
                    if let DeValue::Table(t) = item.get_ref() {
                        let path = format!("{path}[{k}]");
                        f(&path, item.span().start);
                        tables(t, &path, f);
                    }
                }
            }
            _ => {}
        }
    }
}

/// The span of the value at `path` in `table`, from its key on.
pub(super) fn span_of(table: &DeTable<'_>, path: &[Step]) -> Option<Range<usize>> {
    let (Step::Key(first), rest) = path.split_first()? else {
        return None;
    };
    let (key, value) = table.get_key_value(first.as_str())?;
    let start = key.span().start;
    let mut value: &Spanned<DeValue<'_>> = value;
    let mut rest = rest;
    let mut start = start;
    while let Some((step, tail)) = rest.split_first() {
        value = match (step, value.get_ref()) {
            (Step::Key(k), DeValue::Table(t)) => {
                let (key, v) = t.get_key_value(k.as_str())?;
                start = key.span().start;
                v
            }
            (Step::Index(i), DeValue::Array(items)) => {
                let v = items.get(*i)?;
                start = v.span().start;
                v
            }
            _ => return None,
        };
        rest = tail;
    }
    Some(start.min(value.span().start)..value.span().end.max(start))
}
