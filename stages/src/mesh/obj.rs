//! OBJ reader: `v` and `f` records; polygons fan-triangulated; texture and normal indices
//! (`a/b/c`, `a//c`) ignored; negative (relative) indices; other records skipped.
//!
//! Written here rather than through `tobj`: `tobj` renumbers vertices in order of first use by
//! a face (and per object), so vertex-indexed ground truth (e.g. a per-vertex mirror map) would
//! no longer line up with the file. The tests cross-check this reader against `tobj` on the
//! triangles it produces.

use super::error::{MeshError, MeshErrorKind};
use super::text::{fan, At, Lines};
use super::Mesh;

/// Parses OBJ text. `name` is used in errors.
///
/// # Errors
/// Malformed records, indices out of range (reported with the face's line), non-finite
/// coordinates, faces with fewer than three corners, and files without faces.
pub fn parse_obj(name: &str, text: &str) -> Result<Mesh, MeshError> {
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    // Resolved 0-based indices may point at vertices defined later in the file; check at the end.
    let mut pending: Vec<(usize, u64, i64)> = Vec::new(); // (line, face, index as written)
    let mut poly: Vec<u32> = Vec::new();
    let mut n_faces: u64 = 0;
    for (line, content) in Lines::new(text) {
        let at = At { name, line };
        let mut toks = content.split_whitespace();
        match toks.next() {
            Some("v") => {
                let v = positions.len() as u64;
                positions.push([
                    at.coord(toks.next(), v)?,
                    at.coord(toks.next(), v)?,
                    at.coord(toks.next(), v)?,
                ]);
            }
            Some("f") => {
                poly.clear();
                for tok in toks {
                    let first = tok.split('/').next().unwrap_or("");
                    let written: i64 = first.parse().map_err(|_| {
                        at.syntax(format!("face {n_faces}: `{tok}` is not a vertex reference"))
                    })?;
                    let resolved = match written {
                        0 => {
                            return Err(at.err(MeshErrorKind::IndexOutOfRange {
                                face: n_faces,
                                index: 0,
                                n_verts: positions.len() as u64,
                            }))
                        }
                        w if w < 0 => positions.len() as i64 + w,
                        w => w - 1,
                    };
                    if resolved < 0 {
                        return Err(at.err(MeshErrorKind::IndexOutOfRange {
                            face: n_faces,
                            index: written,
                            n_verts: positions.len() as u64,
                        }));
                    }
                    if resolved as u64 >= positions.len() as u64 {
                        pending.push((line, n_faces, written));
                    }
                    poly.push(u32::try_from(resolved).map_err(|_| {
                        at.err(MeshErrorKind::TooMany {
                            what: "vertices",
                            count: resolved as u64,
                            max: u32::MAX as u64,
                        })
                    })?);
                }
                if poly.len() < 3 {
                    return Err(at.err(MeshErrorKind::FaceTooSmall {
                        face: n_faces,
                        corners: poly.len() as u64,
                    }));
                }
                fan(&poly, &mut faces);
                n_faces += 1;
            }
            // vt, vn, vp, o, g, s, usemtl, mtllib, l, p, … carry nothing we use.
            _ => {}
        }
    }
    let n_verts = positions.len() as u64;
    if let Some(&(line, face, index)) = pending.iter().find(|&&(_, _, w)| (w - 1) as u64 >= n_verts)
    {
        return Err(MeshError::new(
            name,
            Some(line),
            MeshErrorKind::IndexOutOfRange {
                face,
                index,
                n_verts,
            },
        ));
    }
    if faces.is_empty() {
        return Err(MeshError::new(
            name,
            None,
            MeshErrorKind::NoFaces(" (no `f` records)".into()),
        ));
    }
    Ok(Mesh::new(positions, faces))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_slashes_negative_indices_polygons_and_skips_other_records() {
        let text = "mtllib x.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
                    usemtl m\ns off\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 -1//1\n";
        let m = parse_obj("t.obj", text).unwrap();
        assert_eq!(m.n_verts(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        let e = |t: &str| parse_obj("bad.obj", t).unwrap_err().to_string();
        assert_eq!(
            e("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
            "bad.obj:4: face 0 refers to vertex 4, but the file has 3 vertices"
        );
        assert_eq!(
            e("v 0 0 0\nv 1 0 0\nf -3 1 2\n"),
            "bad.obj:3: face 0 refers to vertex -3, but the file has 2 vertices"
        );
        assert_eq!(
            e("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
            "bad.obj:4: face 0 refers to vertex 0, but the file has 3 vertices"
        );
        assert_eq!(
            e("v 0 0 0\nv 1 NaN 0\n"),
            "bad.obj:2: vertex 1 has a non-finite coordinate (NaN)"
        );
        assert_eq!(
            e("v 0 0 0\nv 1 0 0\nf 1 2\n"),
            "bad.obj:3: face 0 has 2 corners; a face needs at least 3"
        );
        assert_eq!(
            e("v 0 0 0\n"),
            "bad.obj: the mesh has no usable faces (no `f` records)"
        );
        assert_eq!(
            e("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"),
            "bad.obj:4: face 0: `x` is not a vertex reference"
        );
    }
}
