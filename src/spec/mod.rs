//! Specifications in the slugs formats: the syntax tree, the `.slugsin` reader and writer, the
//! `.structuredslugs` compiler, and generation of robot specifications from a world model.

pub mod ast;
pub mod robot;
pub mod slugsin;
pub mod structured;

pub use ast::{Expr, Section, Spec};

/// Reads specification `text` in the format its file `name` says: `.structuredslugs` (or the
/// corpus' `.structureslugs` spelling) is compiled, anything else is read as slugsin (slugs'
/// own rule: it reads any file name as slugsin).
pub fn parse_named(name: &str, text: &str) -> Result<Spec, String> {
    if name.ends_with(".structuredslugs") || name.ends_with(".structureslugs") {
        structured_to_spec(text).map_err(|e| e.to_string())
    } else {
        slugsin::parse(text).map_err(|e| e.to_string())
    }
}

/// Compiles `.structuredslugs` text to a [`Spec`] (slugs' bit encoding for integers).
pub fn structured_to_spec(text: &str) -> Result<Spec, structured::StructuredError> {
    structured::compile(text).map(|c| c.spec)
}
