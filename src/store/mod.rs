//! The checkpoint store.

mod checkpoint;
mod codec;

pub use checkpoint::{node_key, Miss, Record, Store, STORE_FORMAT};
