//! Reports: the figures, documents and files of the studies, rendered with
//! the `quadlab-render` crate (re-exported here as [`atomic`],
//! [`document`] and [`plot`]) from the data the studies return.

mod curate;
pub mod error;
pub mod margins;
pub mod paper;
mod paper_figures;
pub mod robustness;
pub mod robustness_margins;
pub mod sweep;
pub mod verdicts;

pub use error::{ReportError, write_listed};
pub use quadlab_render::{atomic, document, plot};
