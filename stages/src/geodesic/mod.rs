//! Geodesic distances on the mesh: Dijkstra on the edge graph (an upper bound, fast) and the
//! heat method (Crane, Weischedel & Wardetzky 2013), used by sampling and by scoring.

mod dijkstra;
mod heat;

pub use dijkstra::{dijkstra, EdgeGraph};
pub use heat::{HeatGeodesics, HeatOptions};
