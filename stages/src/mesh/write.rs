//! Writing a mesh as OFF (for peers and for users exporting built-in shapes).

use std::io::Write;

use super::Mesh;

/// Writes `mesh` as ASCII OFF with full `f64` round-trip precision.
///
/// # Errors
/// I/O errors of `out`.
pub fn write_off(mesh: &Mesh, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "OFF\n{} {} 0", mesh.n_verts(), mesh.n_faces())?;
    for p in &mesh.positions {
        writeln!(out, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for f in &mesh.faces {
        writeln!(out, "3 {} {} {}", f[0], f[1], f[2])?;
    }
    Ok(())
}

/// Writes `mesh` as a binary little-endian PLY with per-vertex colours `colours` (one per
/// vertex): `float x y z`, `uchar red green blue`, faces as `uchar` counts of `int` indices,
/// which MeshLab and Blender read.
///
/// # Errors
/// I/O errors of `out`; `InvalidInput` when `colours` is not one per vertex.
pub fn write_ply_coloured(
    mesh: &Mesh,
    colours: &[[u8; 3]],
    out: &mut impl Write,
) -> std::io::Result<()> {
    if colours.len() != mesh.n_verts() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} colours for {} vertices", colours.len(), mesh.n_verts()),
        ));
    }
    write!(
        out,
        "ply\nformat binary_little_endian 1.0\ncomment written by symflow\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.n_verts(),
        mesh.faces.len()
    )?;
    let mut body = Vec::with_capacity(mesh.n_verts() * 15 + mesh.faces.len() * 13);
    for (p, c) in mesh.positions.iter().zip(colours) {
        for x in p {
            body.extend_from_slice(&(*x as f32).to_le_bytes());
        }
        body.extend_from_slice(c);
    }
    for f in &mesh.faces {
        body.push(3);
        for v in f {
            body.extend_from_slice(&(*v as i32).to_le_bytes());
        }
    }
    out.write_all(&body)
}
