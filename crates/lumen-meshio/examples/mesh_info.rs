//! Load a mesh file (OBJ with MTL, PLY or STL) and print what lumen made of
//! it: `cargo run -p lumen-meshio --example mesh_info -- model.obj`. With
//! no argument it loads a small OBJ written inline (a unit cube with one
//! MTL-less quad per face), so the example runs anywhere.

use std::path::Path;

use lumen_meshio::{Format, LoadOptions, load, load_slice};
use lumen_render::math::budget::Budget;

const CUBE: &[u8] = b"\
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

fn main() {
    let opts = LoadOptions::default();
    let loaded = match std::env::args().nth(1) {
        Some(path) => load(Path::new(&path), &opts),
        None => load_slice(
            CUBE,
            Format::Obj,
            None,
            "cube.obj",
            &opts,
            &Budget::default(),
        ),
    };
    let loaded = match loaded {
        Ok(l) => l,
        Err(e) => {
            // One line naming the file (and the line or element).
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!("{}", loaded.info);
    println!(
        "{} objects, {} triangles; default lights: {}",
        loaded.scene.objects.len(),
        loaded.scene.triangle_count(),
        loaded.used_default_lights
    );
    // No normals in the file: lumen-math computed them (area-weighted,
    // split at creases over 60 degrees, so the cube keeps its hard edges).
    for (i, o) in loaded.scene.objects.iter().enumerate() {
        println!(
            "object {i}: {} vertices, normals: {}",
            o.mesh.positions.len(),
            if o.mesh.normals.is_some() {
                "yes"
            } else {
                "no"
            }
        );
    }
    for w in &loaded.warnings {
        println!("warning: {w}");
    }
}
