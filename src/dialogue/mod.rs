//! Module `dialogue` (see ARCHITECTURE.md).
