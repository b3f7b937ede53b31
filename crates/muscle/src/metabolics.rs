//! Metabolic cost models (spec section 8). Being written.
