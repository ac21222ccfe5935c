//! The checkpoint store.

mod checkpoint;
mod codec;

pub use checkpoint::{
    decode_checkpoint, decode_record, encode_checkpoint, node_key, Miss, Record, Store,
    STALE_TEMP_AGE, STORE_FORMAT,
};
