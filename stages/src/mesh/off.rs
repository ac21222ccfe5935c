//! OFF reader: `OFF`/`COFF`/`NOFF`/`CNOFF` headers, `nV nF nE` counts (on the header line or
//! the next), `#` comments, CRLF, polygons fan-triangulated, colour tails ignored.

use super::error::{MeshError, MeshErrorKind};
use super::text::{check_index, fan, At, Lines};
use super::Mesh;

/// Smallest number of bytes one vertex line (`0 0 0\n`) and one face line (`3 0 1 2\n`) take.
const MIN_VERTEX_BYTES: u64 = 6;
const MIN_FACE_BYTES: u64 = 8;

/// Parses OFF text. `name` is used in errors.
///
/// # Errors
/// Syntax, truncation, trailing data, out-of-range indices, non-finite coordinates, and header
/// counts that the file cannot possibly hold (checked before allocating).
pub fn parse_off(name: &str, text: &str) -> Result<Mesh, MeshError> {
    let size = text.len() as u64;
    let mut lines = Lines::new(text);
    let (line_no, header) = lines
        .next()
        .ok_or_else(|| MeshError::new(name, None, MeshErrorKind::Syntax("empty file".into())))?;
    let at = At {
        name,
        line: line_no,
    };
    let mut toks = header.split_whitespace();
    let magic = toks.next().unwrap_or("");
    let with_colour = match magic {
        "OFF" | "NOFF" => false,
        "COFF" | "CNOFF" | "NCOFF" => true,
        m if m.ends_with("OFF") => {
            return Err(at.syntax(format!(
                "unsupported OFF variant `{m}` (supported: OFF, COFF, NOFF, CNOFF)"
            )));
        }
        m => return Err(at.syntax(format!("expected an `OFF` header, found `{m}`"))),
    };
    let _ = with_colour; // colour tails are skipped by reading only the first three values
    if toks.clone().next() == Some("BINARY") {
        return Err(at.syntax("binary OFF is not supported"));
    }
    // Counts are on the header line or on the next content line.
    let (count_line, count_toks): (usize, Vec<&str>) = match toks.next() {
        Some(t) => (line_no, std::iter::once(t).chain(toks).collect()),
        None => {
            let (l, c) = lines
                .next()
                .ok_or_else(|| at.syntax("missing the `nV nF nE` line"))?;
            (l, c.split_whitespace().collect())
        }
    };
    let at = At {
        name,
        line: count_line,
    };
    let mut it = count_toks.iter().copied();
    let nv = at.uint(it.next(), "vertex count")?;
    let nf = at.uint(it.next(), "face count")?;
    let needed = nv
        .saturating_mul(MIN_VERTEX_BYTES)
        .saturating_add(nf.saturating_mul(MIN_FACE_BYTES));
    if needed > size {
        return Err(at.err(MeshErrorKind::CountsExceedFile {
            vertices: nv,
            faces: nf,
            needed,
            size,
        }));
    }
    if nv > u32::MAX as u64 {
        return Err(at.err(MeshErrorKind::TooMany {
            what: "vertices",
            count: nv,
            max: u32::MAX as u64,
        }));
    }

    let mut positions = Vec::with_capacity(nv as usize);
    for v in 0..nv {
        let (l, content) = lines.next().ok_or_else(|| {
            MeshError::new(
                name,
                None,
                MeshErrorKind::Truncated {
                    what: "vertices",
                    expected: nv,
                    found: v,
                },
            )
        })?;
        let at = At { name, line: l };
        let mut t = content.split_whitespace();
        positions.push([
            at.coord(t.next(), v)?,
            at.coord(t.next(), v)?,
            at.coord(t.next(), v)?,
        ]);
    }

    let mut faces = Vec::with_capacity(nf as usize);
    let mut poly = Vec::new();
    for f in 0..nf {
        let (l, content) = lines.next().ok_or_else(|| {
            MeshError::new(
                name,
                None,
                MeshErrorKind::Truncated {
                    what: "faces",
                    expected: nf,
                    found: f,
                },
            )
        })?;
        let at = At { name, line: l };
        let mut t = content.split_whitespace();
        let corners = at.uint(t.next(), "face corner count")?;
        if corners < 3 {
            return Err(at.err(MeshErrorKind::FaceTooSmall { face: f, corners }));
        }
        poly.clear();
        for _ in 0..corners {
            let tok = t.next().ok_or_else(|| {
                at.syntax(format!(
                    "face {f} declares {corners} corners but lists fewer"
                ))
            })?;
            let index: i64 = tok
                .parse()
                .map_err(|_| at.syntax(format!("face {f}: `{tok}` is not a vertex index")))?;
            poly.push(check_index(&at, index, f, nv)?);
        }
        // Anything after the corners (a face colour) is ignored.
        fan(&poly, &mut faces);
    }
    if let Some((l, _)) = lines.next() {
        return Err(MeshError::new(
            name,
            Some(l),
            MeshErrorKind::TrailingData { faces: nf },
        ));
    }
    Ok(Mesh::new(positions, faces))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_header_variants_comments_crlf_polygons_and_colours() {
        let text = "# leading comment\r\nCOFF\r\n4 2 0\r\n0 0 0 255 0 0\r\n1 0 0 0 255 0\r\n\r\n1 1 0 1 1 1\r\n0 1 0  # trailing comment\r\n4 0 1 2 3 255 255 255\r\n3 0 2 1\r\n";
        let m = parse_off("t.off", text).unwrap();
        assert_eq!(m.n_verts(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 2, 1]]);
        let inline = parse_off("t.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(inline.n_faces(), 1);
        let noff = parse_off(
            "t.off",
            "NOFF\n3 1 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
        )
        .unwrap();
        assert_eq!(noff.positions[1], [1.0, 0.0, 0.0]);
    }

    fn err(text: &str) -> String {
        parse_off("bad.off", text).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"),
            "bad.off:6: face 0 refers to vertex 9, but the file has 3 vertices"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0.0000000 0.0000000 0\n1.0000000 0 0\n"),
            "bad.off: the file ends after 2 of the 3 declared vertices"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n"),
            "bad.off:2: the header declares 3 vertices and 1 faces, which need at least 26 bytes, but the file has only 22"
        );
        assert_eq!(
            err("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
            "bad.off: the file ends after 1 of the 2 declared faces"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
            "bad.off:4: vertex 1 has a non-finite coordinate (NaN)"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"),
            "bad.off:4: vertex 1 has a non-finite coordinate (inf)"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
            "bad.off:7: unexpected data after the 1 declared faces"
        );
        assert_eq!(
            err("OFF\n4000000000 4000000000 0\n0 0 0\n"),
            "bad.off:2: the header declares 4000000000 vertices and 4000000000 faces, which need at \
             least 56000000000 bytes, but the file has only 34"
        );
        assert_eq!(
            err("PLY\n"),
            "bad.off:1: expected an `OFF` header, found `PLY`"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
            "bad.off:6: face 0 has 2 corners; a face needs at least 3"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
            "bad.off:4: vertex 1: `x` is not a number"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
            "bad.off:4: vertex 1 has fewer than 3 coordinates"
        );
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"),
            "bad.off:6: face 0 declares 4 corners but lists fewer"
        );
        assert_eq!(err(""), "bad.off: empty file");
        assert_eq!(
            err("OFF\n-3 1 0\n"),
            "bad.off:2: vertex count: `-3` is not a non-negative integer"
        );
    }
}
