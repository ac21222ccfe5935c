//! The only module that names bincode (pinned `=2.0.1`; 3.0.0 is a deliberate compile error,
//! and RUSTSEC-2025-0141 marks the crate unmaintained: swapping the codec means changing this
//! file and bumping `STORE_FORMAT`).

use serde::de::DeserializeOwned;
use serde::Serialize;

/// Encodes with bincode's standard configuration.
///
/// # Errors
/// Encoding failures (not expected for our types).
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| e.to_string())
}

/// Decodes, requiring every byte to be consumed.
///
/// # Errors
/// Malformed or trailing bytes.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let (value, used) = bincode::serde::decode_from_slice(bytes, bincode::config::standard())
        .map_err(|e| e.to_string())?;
    if used != bytes.len() {
        return Err(format!("{} trailing bytes", bytes.len() - used));
    }
    Ok(value)
}
