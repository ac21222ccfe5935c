//! Writing `.npy` files (NumPy format 1.0) of float64 matrices, readable by `numpy.load`.

use std::io::Write;

/// Writes a `(rows, cols)` float64 matrix stored column-major in `data` as `.npy`
/// (`fortran_order: True`, so no transposition is needed).
///
/// # Errors
/// I/O errors of `out`.
pub fn write_f64_matrix(
    out: &mut impl Write,
    data: &[f64],
    rows: usize,
    cols: usize,
) -> std::io::Result<()> {
    write(out, data, rows, cols, true)
}

/// Writes a `(rows, cols)` float64 matrix stored **row-major** in `data` as `.npy`
/// (`fortran_order: False`).
///
/// # Errors
/// I/O errors of `out`.
pub fn write_f64_matrix_rows(
    out: &mut impl Write,
    data: &[f64],
    rows: usize,
    cols: usize,
) -> std::io::Result<()> {
    write(out, data, rows, cols, false)
}

fn write(
    out: &mut impl Write,
    data: &[f64],
    rows: usize,
    cols: usize,
    fortran: bool,
) -> std::io::Result<()> {
    assert_eq!(data.len(), rows * cols, "data does not match its shape");
    let order = if fortran { "True" } else { "False" };
    let dict = format!("{{'descr': '<f8', 'fortran_order': {order}, 'shape': ({rows}, {cols}), }}");
    // magic (6) + version (2) + header length (2) + dict + padding + '\n', a multiple of 64.
    let unpadded = 10 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header = format!("{dict}{}\n", " ".repeat(pad));
    out.write_all(b"\x93NUMPY\x01\x00")?;
    out.write_all(&(header.len() as u16).to_le_bytes())?;
    out.write_all(header.as_bytes())?;
    let mut buf = Vec::with_capacity(data.len() * 8);
    for v in data {
        buf.extend_from_slice(&v.to_le_bytes());
    }
    out.write_all(&buf)
}

#[cfg(test)]
mod tests {
    #[test]
    fn header_is_aligned_and_data_follows() {
        let mut out = Vec::new();
        super::write_f64_matrix(&mut out, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 3, 2).unwrap();
        let hlen = u16::from_le_bytes([out[8], out[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&out[10..10 + hlen]).unwrap();
        assert!(
            header.contains("'shape': (3, 2)")
                && header.contains("'fortran_order': True")
                && header.ends_with('\n')
        );
        let body = &out[10 + hlen..];
        assert_eq!(body.len(), 48);
        assert_eq!(f64::from_le_bytes(body[40..48].try_into().unwrap()), 6.0);
    }
}
