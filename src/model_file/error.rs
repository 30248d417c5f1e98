//! Errors of reading a model file, each located at `file:line:column`.

use core::fmt;
use core::ops::Range;

use smm_dynamics::ModelError;
use thiserror::Error;

/// A position in a model file: `origin:line:column`, 1-based, the column counted in characters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file's name, as given to [`super::parse_model`] or [`super::load_model`].
    pub origin: String,
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `text` (clamped to the text).
    pub(crate) fn of(origin: &str, text: &str, offset: usize) -> Self {
        let before = text
            .char_indices()
            .take_while(|&(i, _)| i < offset)
            .map(|(_, c)| c);
        let (mut line, mut column) = (1, 1);
        for c in before {
            if c == '\n' {
                line += 1;
                column = 1;
            } else {
                column += 1;
            }
        }
        Self {
            origin: origin.to_owned(),
            line,
            column,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.origin, self.line, self.column)
    }
}

/// Why a model file was refused. Every variant but [`Self::Read`] carries the [`Location`] of
/// the offending key or table, and its message names the body or joint when there is one.
#[derive(Debug, Error)]
pub enum ModelFileError {
    /// The file could not be read.
    #[error("{path}: {error}")]
    Read {
        /// The path.
        path: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// Not TOML, or a key, type or value the format does not have (unknown keys, wrong types,
    /// unknown joint types, missing keys).
    #[error("{at}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// What, as the TOML reader says it, prefixed by the body or joint it is in.
        message: String,
    },
    /// A rule of the file format is broken: the inertia forms, the offset forms or the
    /// reference configuration (`docs/models.md`).
    #[error("{at}: {message}")]
    Format {
        /// Where.
        at: Location,
        /// What.
        message: String,
    },
    /// [`smm_dynamics::ModelBuilder::build`] refused the model.
    #[error("{at}: {error}")]
    Model {
        /// The key or table of the body or joint the error names.
        at: Location,
        /// The validation error.
        error: ModelError,
    },
}

/// The text being read and its name, to turn byte spans into [`ModelFileError`]s.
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

    /// A [`ModelFileError::Format`] at `span`.
    pub fn format(&self, span: &Range<usize>, message: String) -> ModelFileError {
        ModelFileError::Format {
            at: self.at(span),
            message,
        }
    }
}
