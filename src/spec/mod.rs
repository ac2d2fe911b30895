//! Specifications in the slugs formats: the syntax tree, the `.slugsin` reader and writer, the
//! `.structuredslugs` compiler, and generation of robot specifications from a world model.

pub mod ast;
pub mod robot;
pub mod slugsin;
pub mod structured;

pub use ast::{Expr, Section, Spec};

/// Compiles `.structuredslugs` text to a [`Spec`] (slugs' bit encoding for integers).
pub fn structured_to_spec(text: &str) -> Result<Spec, structured::StructuredError> {
    structured::compile(text).map(|c| c.spec)
}
