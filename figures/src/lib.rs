//! The thesis's figures (vision delay 6.3/6.5/6.6, motor step responses 3.5/3.6, the RRT
//! and ERRT trees of chapter 4, the formations of chapter 5) drawn as SVG from the
//! smallsize crates' own code, with the numbers they show. `smallsize figures` writes
//! them to a folder; this crate only draws.

#![warn(missing_docs)]

mod figures;
mod svg;

pub use figures::{DELAYS, FigureError, Figures, figures};
pub use svg::{Canvas, Plot, Series};
