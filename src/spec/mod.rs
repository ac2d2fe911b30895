//! Specifications in the slugs formats: the syntax tree, the `.slugsin` reader and writer, the
//! `.structuredslugs` compiler, and generation of robot specifications from a world model.

mod ast;
// Namespaces of free functions, used as such: `robot::generate`, `slugsin::{parse, write}`,
// `structured::{parse, compile}` (the `parse`s would clash if re-exported).
pub mod robot;
pub mod slugsin;
pub mod structured;

pub use ast::{Expr, Section, Spec};
// The excerpt helpers live in `world` (its world-file errors quote too), and are spec's as
// well: every parser's errors quote through them.
pub use crate::world::{MAX_EXCERPT_CHARS, MAX_QUOTED_CHARS, excerpt, printable, shortened};

/// The two text formats of a slugs specification.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// slugs' own input format: Boolean variables, formulas in Polish notation.
    Slugsin,
    /// slugs' structured format: bounded integers and infix formulas, compiled to slugsin.
    Structured,
}

impl Format {
    /// The format a file `name` says by its extension: `.structuredslugs` (or the corpus'
    /// `.structureslugs` spelling) is structured, anything else slugsin (slugs' own rule: it
    /// reads any file name as slugsin).
    pub fn from_name(name: &str) -> Format {
        if name.ends_with(".structuredslugs") || name.ends_with(".structureslugs") {
            Format::Structured
        } else {
            Format::Slugsin
        }
    }
}

/// Why a specification could not be read, in either format (each error names line and column).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SpecError {
    /// An error in `.slugsin` text.
    #[error(transparent)]
    Slugsin(#[from] slugsin::ParseError),
    /// An error in `.structuredslugs` text.
    #[error(transparent)]
    Structured(#[from] structured::StructuredError),
}

impl SpecError {
    /// The 1-based line of the error.
    pub fn line(&self) -> usize {
        match self {
            SpecError::Slugsin(e) => e.line,
            SpecError::Structured(e) => e.line,
        }
    }

    /// The 1-based column (in characters) of the error.
    pub fn column(&self) -> usize {
        match self {
            SpecError::Slugsin(e) => e.column,
            SpecError::Structured(e) => e.column,
        }
    }
}

/// Reads specification `text` in `format`.
pub fn parse(format: Format, text: &str) -> Result<Spec, SpecError> {
    Ok(match format {
        Format::Slugsin => slugsin::parse(text)?,
        Format::Structured => structured_to_spec(text)?,
    })
}

/// Reads specification `text` in the format its file `name` says ([`Format::from_name`]).
pub fn parse_named(name: &str, text: &str) -> Result<Spec, SpecError> {
    parse(Format::from_name(name), text)
}

/// Compiles `.structuredslugs` text to a [`Spec`] (slugs' bit encoding for integers).
pub fn structured_to_spec(text: &str) -> Result<Spec, structured::StructuredError> {
    structured::compile(text).map(|c| c.spec)
}
