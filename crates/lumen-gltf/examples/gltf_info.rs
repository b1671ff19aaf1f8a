//! Prints a glTF file's summary and its objects:
//! `cargo run -p lumen-gltf --example gltf_info -- model.glb`.

use std::path::Path;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: gltf_info <model.gltf|model.glb>");
        std::process::exit(2);
    };
    match lumen_gltf::load(Path::new(&path), &lumen_gltf::LoadOptions::default()) {
        Ok(loaded) => {
            println!("{}", loaded.info);
            for o in &loaded.scene.objects {
                let b = o.world_bounds();
                println!(
                    "  {} : {} triangles, det {:.3}, bounds {:?}, double-sided {}, {:?}",
                    o.name,
                    o.mesh.triangle_count(),
                    o.transform.determinant(),
                    b,
                    o.double_sided,
                    o.materials.front
                );
            }
            for l in &loaded.scene.lights {
                println!("  light {l:?}");
            }
            for (n, c) in &loaded.cameras {
                println!("  camera {n}: at {}, {:?}", c.position(), c.projection);
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
