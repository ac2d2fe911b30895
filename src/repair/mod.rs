//! Module `repair` (see ARCHITECTURE.md).
