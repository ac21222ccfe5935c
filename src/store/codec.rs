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

/// Decodes, requiring every byte to be consumed. The bytes a decode may claim for its
/// containers are capped at the smallest size class ≥ 8 × the input (legitimate data never
/// needs more: integers are varints of at least one byte, floats are stored whole), so a
/// hostile length prefix is an error, not a multi-gigabyte allocation (found by fuzzing).
///
/// # Errors
/// Malformed or trailing bytes, or a length beyond the cap.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let need = bytes.len().saturating_mul(8).saturating_add(1 << 16);
    match need {
        n if n <= 1 << 20 => decode_limited::<T, { 1 << 20 }>(bytes),
        n if n <= 1 << 24 => decode_limited::<T, { 1 << 24 }>(bytes),
        n if n <= 1 << 28 => decode_limited::<T, { 1 << 28 }>(bytes),
        n if n <= 1 << 32 => decode_limited::<T, { 1 << 32 }>(bytes),
        n if n <= 1 << 36 => decode_limited::<T, { 1 << 36 }>(bytes),
        _ => decode_limited::<T, { 1 << 40 }>(bytes),
    }
}

fn decode_limited<T: DeserializeOwned, const LIMIT: usize>(bytes: &[u8]) -> Result<T, String> {
    let config = bincode::config::standard().with_limit::<LIMIT>();
    let (value, used) =
        bincode::serde::decode_from_slice(bytes, config).map_err(|e| e.to_string())?;
    if used != bytes.len() {
        return Err(format!("{} trailing bytes", bytes.len() - used));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hostile_length_prefix_is_an_error_not_an_allocation() {
        // The fuzzer's find: a string length of ~4.2 GB in a 16-byte input.
        let mut bytes = vec![252u8];
        bytes.extend(0xFCFC_FCFCu32.to_le_bytes());
        bytes.extend([b'x'; 11]);
        let r: Result<Vec<String>, String> = decode(&[&[1u8][..], &bytes].concat());
        assert!(r.is_err());
        let r: Result<String, String> = decode(&bytes);
        assert!(r.unwrap_err().to_lowercase().contains("limit"));
        // Real data still round-trips, large ones included.
        let big: Vec<f64> = (0..300_000).map(f64::from).collect();
        assert_eq!(decode::<Vec<f64>>(&encode(&big).unwrap()).unwrap(), big);
        let faces: Vec<[u32; 3]> = (0..100_000u32).map(|i| [i, i / 2, 7]).collect();
        assert_eq!(
            decode::<Vec<[u32; 3]>>(&encode(&faces).unwrap()).unwrap(),
            faces
        );
    }
}
