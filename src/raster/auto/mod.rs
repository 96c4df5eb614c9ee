//! The automatic mode (`Interpolation::Auto`, `Sampler::auto_budget`):
//! what it proves and how it spends the budget.
//!
//! A shortcut is taken only where it is *proven* within the budget at
//! every pixel it covers, never on average:
//!
//! - `footprint.rs` bounds the squared texture footprint ρ² (so λ) over a
//!   triangle, a row piece or a whole row, exactly in f64 from the
//!   triangle's planes (convex numerators, extremes at the ends or the
//!   vertex), and models a piece's λ as the larger of two lines
//!   ([`LodLine`]) with its largest error;
//! - `budget.rs` turns those bounds and the texture's level differences
//!   into decisions: one λ for the whole triangle, one level, one plan for
//!   a piece, the model's levels along a span, or the exact path.
//!
//! The Textured shader (`shaders.rs`) asks these once per triangle and per
//! piece; tests/suite/auto.rs checks the budget on every scene at budgets
//! 6–255 and at every instruction-set level.

mod budget;
mod footprint;

pub(super) use budget::*;
pub(super) use footprint::FootprintPlanes;
pub use footprint::LodLine;
