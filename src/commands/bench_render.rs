//! `symflow bench render MESH...`: seconds per view of the report's rasterizer (one core:
//! the rasterizer is single-threaded), at a given image size, best of `--repeat` runs.

use std::path::PathBuf;
use std::time::Instant;

use symflow_stages::mesh::{CleanOptions, ReadOptions};

use crate::input::load_mesh;
use crate::report::colour::symmetry_colours;
use crate::report::raster::{render, RenderOptions, View};

/// Arguments of `symflow bench render`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchRenderArgs {
    /// Meshes (files or `builtin:…`).
    #[arg(required = true)]
    pub meshes: Vec<String>,
    /// Image side in pixels.
    #[arg(long, default_value_t = 800)]
    pub size: usize,
    /// Runs per view; the fastest is reported.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
}

/// Runs `symflow bench render`: a line per mesh and view on stdout.
///
/// # Errors
/// An unreadable mesh.
pub fn run(args: &BenchRenderArgs) -> anyhow::Result<()> {
    let provenance = crate::provenance::Provenance::here();
    println!("# {}", provenance.line());
    println!("mesh\tvertices\tfaces\tview\tsize\tseconds");
    for m in &args.meshes {
        let l = load_mesh(m, &ReadOptions::default(), &CleanOptions::default())?;
        // The identity map: every vertex its own image, coloured as the report colours.
        let ident: Vec<Option<u32>> = (0..l.mesh.n_verts() as u32).map(Some).collect();
        let colours = symmetry_colours(&l.mesh.positions, &ident, 0.0);
        let opts = RenderOptions {
            size: (args.size, args.size),
            ..RenderOptions::default()
        };
        let name = PathBuf::from(m)
            .file_name()
            .map_or(m.clone(), |f| f.to_string_lossy().into());
        for (tag, view) in ["side", "three-quarter"]
            .into_iter()
            .zip(View::principal(&l.mesh.positions))
        {
            let best = (0..args.repeat.max(1))
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(render(
                        &l.mesh.positions,
                        &l.mesh.faces,
                        &colours,
                        view,
                        &opts,
                    ));
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min);
            println!(
                "{name}\t{}\t{}\t{tag}\t{}\t{best:.4}",
                l.mesh.n_verts(),
                l.mesh.n_faces(),
                args.size
            );
        }
    }
    Ok(())
}
