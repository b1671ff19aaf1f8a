//! Running the glref reference renderer (OpenGL on Mesa llvmpipe) from tests:
//! locating the binary, writing its mesh and scene files, reading its PNG.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The glref binary: `$LUMEN_GLREF`, else `target/glref/glref` under the
/// workspace root. `None` (with the reason) when it is missing; tests then
/// skip with a message.
pub fn binary() -> Result<PathBuf, String> {
    if let Ok(p) = std::env::var("LUMEN_GLREF") {
        let p = PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("LUMEN_GLREF={} is not a file", p.display()))
        };
    }
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/glref/glref");
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!(
            "{} not found (build it with `sh ../shared/glref/build.sh target/glref`)",
            p.display()
        ))
    }
}

/// Writes a glref mesh file: `V T`, then `px py pz nx ny nz` per vertex
/// (normals +z), then `i j k` per triangle. Values are printed with Rust's
/// shortest round-trip formatting, so glref's `strtof` reads them exactly.
pub fn write_mesh(
    path: &Path,
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> std::io::Result<()> {
    let mut s = String::new();
    s.push_str(&format!("{} {}\n", positions.len(), triangles.len()));
    for p in positions {
        s.push_str(&format!("{:?} {:?} {:?} 0 0 1\n", p[0], p[1], p[2]));
    }
    for t in triangles {
        s.push_str(&format!("{} {} {}\n", t[0], t[1], t[2]));
    }
    std::fs::File::create(path)?.write_all(s.as_bytes())
}

/// A scene where the mesh's positions are clip coordinates (identity
/// projection, view and model) and every triangle is flat white: lights off
/// (none is mentioned), global ambient 0, material emission 1 and all other
/// material colours 0, so colour = emission; clear black, no culling, no
/// depth test.
pub fn flat_white_scene(width: u32, height: u32) -> String {
    let id = "1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1";
    format!(
        "size {width} {height}\nclear 0 0 0 1\nprojection {id}\nview {id}\nmodel {id}\n\
         shade flat\nlightmodel_ambient 0 0 0 1\n\
         material both ambient 0 0 0 1\nmaterial both diffuse 0 0 0 1\n\
         material both specular 0 0 0 1\nmaterial both emission 1 1 1 1\n\
         material both shininess 0\ncull none\ndepth_test 0\nframes 0\n"
    )
}

/// Runs glref on `scene` and `mesh`, writing and reading `out` (an RGB PNG,
/// top row first).
pub fn render(
    glref: &Path,
    scene: &Path,
    mesh: &Path,
    out: &Path,
) -> Result<image::RgbImage, String> {
    let o = Command::new(glref)
        .arg("-q")
        .arg(scene)
        .arg(mesh)
        .arg(out)
        .output()
        .map_err(|e| format!("running {}: {e}", glref.display()))?;
    if !o.status.success() {
        return Err(format!(
            "glref failed ({}): {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    image::open(out)
        .map(|i| i.to_rgb8())
        .map_err(|e| format!("reading {}: {e}", out.display()))
}
