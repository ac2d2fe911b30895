//! Module `world` (see ARCHITECTURE.md).
