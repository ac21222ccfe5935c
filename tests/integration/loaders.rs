//! File-level reading: limits, formats, I/O errors, and the OBJ reader against `tobj`.

use std::io::Write;

use symflow::stages::mesh::{parse_obj, read_mesh, write_off, ReadOptions};
use symflow::stages::shapes::creature;

/// `bytes` written to a file `name` in a scratch folder of its own: `(folder, file)`.
fn tmp(name: &str, bytes: &[u8]) -> (crate::support::Scratch, std::path::PathBuf) {
    let dir = crate::support::scratch("loaders", name);
    let p = dir.join(name);
    std::fs::File::create(&p).unwrap().write_all(bytes).unwrap();
    (dir, p)
}

#[test]
fn file_errors_name_the_file() {
    let (_d, p) = tmp("big.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    let e = read_mesh(&p, &ReadOptions { max_file_bytes: 10 })
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}: the file has 36 bytes, more than max_file_bytes = 10",
            p.display()
        )
    );
    let e = read_mesh(&tmp("x.stl", b"solid").1, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("x.stl: unsupported mesh format `stl` (supported: .off, .obj, .ply)"),
        "{e}"
    );
    let e = read_mesh(
        std::path::Path::new("/nonexistent/m.off"),
        &ReadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("/nonexistent/m.off: cannot read the file: "),
        "{e}"
    );
    let e = read_mesh(&tmp("bin.off", b"OFF\n\xff\xfe").1, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("bin.off: the file is not UTF-8 text"), "{e}");
}

#[test]
fn off_round_trip_is_exact() {
    let mesh = creature(0.06).mesh;
    let mut buf = Vec::new();
    write_off(&mesh, &mut buf).unwrap();
    let back = read_mesh(&tmp("c.off", &buf).1, &ReadOptions::default()).unwrap();
    assert_eq!(back, mesh);
}

#[test]
fn obj_reader_agrees_with_tobj_and_keeps_file_vertex_order() {
    // Faces reference vertices out of order, with negative indices, slashes and polygons.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nvt 0 0\nvn 0 0 1\n\
                o a\nf 5/1/1 1/1/1 2/1/1\nf 3 4 -1\ng b\nf 1//1 2//1 3//1 4//1\n";
    let ours = parse_obj("t.obj", text).unwrap();
    assert_eq!(ours.positions[4], [0.5, 0.5, 1.0], "file order kept");
    let (models, _) = tobj::load_obj_buf(
        &mut std::io::Cursor::new(text),
        &tobj::LoadOptions {
            triangulate: true,
            ..Default::default()
        },
        |_| Ok(Default::default()),
    )
    .unwrap();
    let mut theirs = Vec::new();
    for m in &models {
        let p = &m.mesh.positions;
        for t in m.mesh.indices.chunks(3) {
            theirs.push(
                t.iter()
                    .map(|&i| {
                        [
                            p[3 * i as usize] as f64,
                            p[3 * i as usize + 1] as f64,
                            p[3 * i as usize + 2] as f64,
                        ]
                    })
                    .collect::<Vec<_>>(),
            );
        }
    }
    let ours_tris: Vec<Vec<[f64; 3]>> = ours
        .faces
        .iter()
        .map(|f| f.iter().map(|&v| ours.positions[v as usize]).collect())
        .collect();
    assert_eq!(ours_tris, theirs);
}
