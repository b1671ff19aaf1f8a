//! Trace rays at a sphere through a BVH and print what they hit, as text:
//! `cargo run -p lumen-trace --example ascii_hits`. Each character is one
//! ray from a pinhole camera at `z = 3`; its shade is the Lambert term
//! `n . l` of the hit point (the interpolated vertex normal of the hit
//! triangle), the rays that miss print blank and unlit hits `.`.

use lumen_math::{Vec3, uv_sphere};
use lumen_trace::{Bvh, Ray};

fn main() {
    let sphere = uv_sphere(32, 16);
    let normals = sphere.normals.as_ref().expect("uv_sphere has normals");
    let triangles: Vec<[Vec3; 3]> = (0..sphere.triangle_count())
        .map(|t| sphere.triangle(t).map(|i| sphere.positions[i as usize]))
        .collect();
    let bvh = Bvh::build(&triangles).expect("a sphere's triangles are finite");
    let l = Vec3::new(-1.0, 1.0, 1.0).normalize();
    let shades = b".,:-=+*#%@";
    let eye = Vec3::new(0.0, 0.0, 3.0);
    for row in 0..24 {
        let line: String = (0..48)
            .map(|col| {
                // Characters are about twice as tall as wide.
                let x = (col as f32 + 0.5) / 48.0 * 2.0 - 1.0;
                let y = 1.0 - (row as f32 + 0.5) / 24.0 * 2.0;
                let ray = Ray::new(eye, Vec3::new(x * 0.5, y * 0.5, -1.0));
                match bvh.closest_hit(&ray) {
                    None => ' ',
                    Some(hit) => {
                        let [a, b, c] = sphere.triangle(hit.prim as usize);
                        let (b0, b1, b2) = (1.0 - hit.b1 - hit.b2, hit.b1, hit.b2);
                        let n = (normals[a as usize] * b0
                            + normals[b as usize] * b1
                            + normals[c as usize] * b2)
                            .normalize();
                        let lambert = n.dot(l).max(0.0);
                        let k = ((lambert * 9.0).round() as usize).min(9);
                        shades[k] as char
                    }
                }
            })
            .collect();
        println!("{}", line.trim_end());
    }
}
