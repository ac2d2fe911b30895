//! Module `language` (see ARCHITECTURE.md).
