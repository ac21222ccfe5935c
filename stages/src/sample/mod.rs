//! Farthest-point sampling (Eldar, Lindenbaum, Porat & Zeevi 1997) under a chosen distance.

mod fps;

pub use fps::{farthest_point_sampling, SampleDistance, SampleError, SampleOptions, Samples};
