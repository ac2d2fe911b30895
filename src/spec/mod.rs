//! Specifications in the slugs formats: the syntax tree, the `.slugsin` reader and writer, the
//! `.structuredslugs` compiler, and generation of robot specifications from a world model.

pub mod ast;

pub use ast::{Expr, Section, Spec};
pub mod structured;
