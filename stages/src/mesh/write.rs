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
