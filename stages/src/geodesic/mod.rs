//! Geodesic distances on the mesh: Dijkstra on the edge graph (an upper bound, fast), on a
//! Steiner graph (an upper bound that converges to the exact geodesic) and the
//! heat method (Crane, Weischedel & Wardetzky 2013), used by sampling and by scoring.

mod dijkstra;
mod heat;
mod steiner;

pub use dijkstra::{dijkstra, EdgeGraph, Scratch};
pub use heat::{Finish, HeatGeodesics, HeatOptions};
pub use steiner::SteinerGraph;
