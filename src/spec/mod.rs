//! Specifications in the slugs formats: the syntax tree, the `.slugsin` reader and writer, the
//! `.structuredslugs` compiler, and generation of robot specifications from a world model.

pub mod ast;
pub mod slugsin;

pub use ast::{Expr, Section, Spec};

/// Compiles `.structuredslugs` text to a [`Spec`].
pub fn structured_to_spec(text: &str) -> Result<Spec, String> {
    let _ = text;
    Err("the structured-slugs compiler is not merged yet".to_string())
}
