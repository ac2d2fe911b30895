//! Module `protocol` (see ARCHITECTURE.md).
