//! Tutorial: vertex normals by averaging face normals, against the exact
//! normals of the sphere `f(p) = p.p - 1` (its normalised gradient).
//!
//! `cargo run -p lumen-math --example vertex_normals`
//!
//! For several tessellations, the lecture's uniform average
//! `N_v = sum N_i / |sum N_i|`, the area-weighted and the angle-weighted
//! averages are compared with the exact normal `n = p`: the worst angle
//! between them shrinks as the sphere gets finer.

use lumen_math::{NormalOptions, NormalWeighting, sphere_normal, uv_sphere};

fn main() {
    println!("slices x stacks   worst error (degrees): uniform   area   angle");
    for (slices, stacks) in [(8, 4), (16, 8), (32, 16), (64, 32)] {
        let mut errors = Vec::new();
        for weighting in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            let mut sphere = uv_sphere(slices, stacks);
            // The seam and poles are split vertices: weld them so that the
            // normals average across them.
            sphere.compute_normals(&NormalOptions::new(weighting).welded(1e-6));
            let worst = sphere
                .positions
                .iter()
                .zip(sphere.normals.as_ref().unwrap())
                .map(|(p, n)| {
                    n.dot(sphere_normal(*p))
                        .clamp(-1.0, 1.0)
                        .acos()
                        .to_degrees()
                })
                .fold(0.0f32, f32::max);
            errors.push(worst);
        }
        println!(
            "{slices:>6} x {stacks:<6}                     {:7.3} {:7.3} {:7.3}",
            errors[0], errors[1], errors[2]
        );
    }
}
