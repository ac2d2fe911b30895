//! Routes flown by both `tests/sim_routes.rs` and `benches/sim.rs`.

/// A tour of sixteen modules within the station model's seven: every hatch, each both ways,
/// three turn-backs (Kibo, Columbus, the Cupola).
pub const SIXTEEN_MODULE_TOUR: [&str; 16] = [
    "cupola",
    "tranquility",
    "unity",
    "destiny",
    "harmony",
    "kibo",
    "harmony",
    "columbus",
    "harmony",
    "destiny",
    "unity",
    "tranquility",
    "cupola",
    "tranquility",
    "unity",
    "destiny",
];
