//! The visual report of a run (`symflow report`): renders by a small rasterizer, colourings
//! in which a point and its image share a colour, HTML pages and an interactive WebGL view.

pub mod build;
pub mod colour;
pub mod html;
pub mod item;
pub mod raster;

pub use build::{write_report, ReportError, ReportOptions, ReportSummary};
