//! The symbolic GR(1) solver (see ARCHITECTURE.md).
