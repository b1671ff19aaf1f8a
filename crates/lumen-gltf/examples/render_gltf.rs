//! Tutorial: load a glTF model and render it to PNG.
//!
//! `cargo run -p lumen-gltf --example render_gltf [MODEL.gltf|.glb] [OUT.png]`
//!
//! Without arguments, loads the small embedded model below (one quad with
//! a vertex colour per corner, no lights, no camera), so that the loader's
//! defaults show: the default light rig and a camera framing the bounds,
//! each reported as a typed warning. The image is sRGB-encoded, as glTF
//! viewers show it.

use lumen_gltf::render::shade::{Encoding, Shading};
use lumen_gltf::render::{RenderOptions, render};
use lumen_gltf::{LoadOptions, Warning, load, load_slice};

/// A unit quad in the z = 0 plane with red, green, blue and white corners
/// (positions then colours in one base64 buffer).
const QUAD: &str = r#"{
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "indices": 2}]}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [-1, -1, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}
  ],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
    {"buffer": 0, "byteOffset": 96, "byteLength": 12}
  ],
  "buffers": [{"byteLength": 108, "uri": "data:application/octet-stream;base64,BUFFER"}]
}"#;

fn quad_gltf() -> String {
    let mut bytes = Vec::new();
    let floats: [f32; 24] = [
        -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0, // positions
        1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, // colours
    ];
    for f in floats {
        bytes.extend_from_slice(&f.to_le_bytes());
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bytes.extend_from_slice(&i.to_le_bytes());
    }
    QUAD.replace("BUFFER", &base64(&bytes))
}

/// Standard base64 with padding (a few lines rather than a dependency for
/// this tutorial).
fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = u32::from(c[0]) << 16
            | u32::from(*c.get(1).unwrap_or(&0)) << 8
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let loaded = match args.next() {
        Some(path) => load(path.as_ref(), &LoadOptions::default())?,
        None => load_slice(
            quad_gltf().as_bytes(),
            None,
            "quad.gltf",
            &LoadOptions::default(),
        )?,
    };
    let out = args.next().unwrap_or_else(|| "render-gltf.png".into());
    print!("{}", loaded.info);
    println!();
    for w in &loaded.warnings {
        // Typed: match the cases you care about, print the rest.
        match w {
            Warning::DefaultLights => {
                println!("note: no lights in the file, using the default rig")
            }
            other => println!("warning: {other}"),
        }
    }
    let options = RenderOptions::default()
        .with_size(320, 240)
        .with_shading(Shading::Phong)
        .with_encoding(Encoding::Srgb);
    let image = render(&loaded.scene, &loaded.default_camera, &options)?;
    image.save(&out)?;
    println!("wrote {out}");
    Ok(())
}
