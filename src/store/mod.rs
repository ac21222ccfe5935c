//! The checkpoint store.

mod atomic;
mod checkpoint;
mod codec;

pub use atomic::{sweep_stale_temps, write_atomic};
pub use checkpoint::{
    decode_checkpoint, decode_record, encode_checkpoint, filesystem_of, node_key, note_dead_writer,
    Miss, Record, Store, StoreError, NON_ATOMIC_RENAME, STALE_TEMP_AGE, STORE_FORMAT,
};
