//! The fill budget: an estimate of the rasterizer's pixel work made before
//! anything is drawn, so that a small file whose triangles cover the frame
//! thousands of times over (one OBJ face of 30 000 corners fanned over the
//! same three vertices, 350 000 overlapping cubes) is a clear error instead
//! of minutes of rendering.
//!
//! [`FrameRenderer`](crate::FrameRenderer) enforces
//! [`RenderOptions::max_overdraw`](crate::RenderOptions::max_overdraw) with
//! the rasterizer's own count of the same boxes, made during each draw's
//! setup (`lumen_raster::Renderer::with_max_fill`, free of charge), not
//! with this function: walking every triangle once more per frame cost
//! most of a frame on a 1M-triangle mesh. [`fill_estimate`] is for a caller
//! who wants the figure ahead of a render without drawing.
//!
//! The estimate is the sum over every triangle of every object of the area,
//! in samples, of its screen-space bounding box clipped to the target:
//!
//! `F = sum_t |clip(bbox(p_0, p_1, p_2)) cap [0, W] x [0, H]|`
//!
//! with `p_i = viewport(P V M v_i / w_i)` the vertices' window positions
//! (`P` the projection, `V` the view, `M` the model matrix, `W x H` the
//! supersampled target). A triangle entirely outside one side of the view
//! volume counts 0; one crossing the eye plane (`w <= 0` at a vertex)
//! counts the whole target. The box is an upper bound of the triangle's
//! fragments (and of the tiles the tiled rasterizer visits), so `F` never
//! underestimates the work of filling. It is compared as a depth
//! complexity, `F / (W H)`: the number of times the triangles could cover
//! the frame, against [`RenderOptions::max_overdraw`](crate::RenderOptions::max_overdraw)
//! ([`DEFAULT_MAX_OVERDRAW`] by default, `f32::INFINITY` for no cap).
//!
//! Per object it first tries the cheap bound `n_t |clip(bbox(object))|`
//! (the object's projected bounds times its triangle count) and counts
//! that when the running total stays under the cap with it; only the other
//! objects' triangles are walked (one pass over their vertices and
//! triangles, which stops once the cap is passed). So `F` is an upper
//! bound of the boxes' sum, exact for the walked objects; the decision
//! "under the cap" is what it is for.

use lumen_math::{Mat4, Vec3, Vec4};

use crate::{Camera, Object, RenderOptions, Scene};

/// The default cap on the estimated depth complexity: 1024 times the
/// frame. Ordinary scenes stay below 20; at 1024 a render takes about a
/// second on two cores.
pub const DEFAULT_MAX_OVERDRAW: f32 = 1024.0;

/// The estimate of [`fill_estimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FillEstimate {
    /// `F`, in samples (see the module docs).
    pub samples: f64,
    /// The target's samples, `W H`.
    pub frame: f64,
}

impl FillEstimate {
    /// The depth complexity `F / (W H)`.
    #[must_use]
    pub fn overdraw(&self) -> f64 {
        self.samples / self.frame.max(1.0)
    }
}

/// Estimates the rasterizer's pixel work for `scene` seen by `camera` at
/// `options`' size and supersampling (see the module docs), stopping early
/// once the estimate passes `stop_at` samples.
#[must_use]
pub fn fill_estimate(
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    stop_at: f64,
) -> FillEstimate {
    let s = f64::from(options.ssaa.clamp(1, 4));
    let (w, h) = (
        f64::from(options.width.max(1)) * s,
        f64::from(options.height.max(1)) * s,
    );
    let (wf, hf) = (w as f32, h as f32);
    let projection = camera
        .projection
        .matrix(options.width.max(1) as f32 / options.height.max(1) as f32);
    let view_proj = projection * camera.view;
    let frame = w * h;
    let mut total = 0.0;
    // An object whose cheap bound still fits under `stop_at` is counted by
    // it; the others triangle by triangle.
    for object in &scene.objects {
        if total > stop_at {
            break;
        }
        let mvp = view_proj * object.transform;
        let tris = object.mesh.triangle_count() as f64;
        let bound = object_bound(object, &mvp, wf, hf).map_or(0.0, |a| a * tris);
        total += if total + bound <= stop_at {
            bound
        } else {
            triangles(object, &mvp, wf, hf, stop_at - total)
        };
    }
    FillEstimate {
        samples: total,
        frame,
    }
}

/// Outcode bits of a clip-space point: outside `x > w`, `x < -w`, `y > w`,
/// `y < -w`, `z > w`, `z < -w`, and [`BEHIND`] (`w <= 0` or not finite).
fn outcode(p: Vec4) -> u8 {
    let mut c = 0;
    c |= u8::from(p.x > p.w);
    c |= u8::from(p.x < -p.w) << 1;
    c |= u8::from(p.y > p.w) << 2;
    c |= u8::from(p.y < -p.w) << 3;
    c |= u8::from(p.z > p.w) << 4;
    c |= u8::from(p.z < -p.w) << 5;
    if p.w <= 0.0 || !p.is_finite() {
        c |= BEHIND;
    }
    c
}

/// The outcode bit of a point at or behind the eye plane.
const BEHIND: u8 = 1 << 6;

/// A vertex in window coordinates (`x` right, `y` down, 0 to `w`, `h`)
/// with its outcode.
#[derive(Clone, Copy)]
struct Win {
    x: f32,
    y: f32,
    code: u8,
}

fn window(p: Vec4, w: f32, h: f32) -> Win {
    let code = outcode(p);
    if code & BEHIND != 0 {
        return Win {
            x: 0.0,
            y: 0.0,
            code,
        };
    }
    Win {
        x: (p.x / p.w + 1.0) * 0.5 * w,
        y: (1.0 - p.y / p.w) * 0.5 * h,
        code,
    }
}

/// The clipped area of the box of window points `pts`; the whole target
/// when a point is behind the eye; 0 when every point is outside one side
/// of the view volume.
fn clipped_box(pts: &[Win], w: f32, h: f32) -> f64 {
    let all_out = pts.iter().fold(0x3f, |c, p| c & p.code) & 0x3f;
    if all_out != 0 {
        return 0.0;
    }
    if pts.iter().any(|p| p.code & BEHIND != 0) {
        return f64::from(w) * f64::from(h);
    }
    let (mut x0, mut y0) = (f32::INFINITY, f32::INFINITY);
    let (mut x1, mut y1) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    for p in pts {
        x0 = x0.min(p.x);
        y0 = y0.min(p.y);
        x1 = x1.max(p.x);
        y1 = y1.max(p.y);
    }
    let dx = (x1.min(w) - x0.max(0.0)).max(0.0);
    let dy = (y1.min(h) - y0.max(0.0)).max(0.0);
    f64::from(dx) * f64::from(dy)
}

/// The clipped window area of `object`'s bounds (its eight corners).
fn object_bound(object: &Object, mvp: &Mat4, w: f32, h: f32) -> Option<f64> {
    let b = object.mesh.bounds()?;
    let (lo, hi) = (b.min, b.max);
    let corners: Vec<Win> = (0..8)
        .map(|i| {
            let c = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            window(*mvp * c.extend(1.0), w, h)
        })
        .collect();
    Some(clipped_box(&corners, w, h))
}

/// The sum of `object`'s triangles' clipped boxes, stopping past `stop_at`
/// (checked between chunks of [`CHUNK`] triangles). With the `rayon`
/// feature the vertices and the chunks are spread over rayon's threads;
/// the chunks' sums are added in order, so the result does not depend on
/// the thread count.
fn triangles(object: &Object, mvp: &Mat4, w: f32, h: f32, stop_at: f64) -> f64 {
    let positions = &object.mesh.positions;
    let project = |p: &Vec3| window(*mvp * p.extend(1.0), w, h);
    #[cfg(feature = "rayon")]
    let win: Vec<Win> = {
        use rayon::prelude::*;
        positions.par_iter().map(project).collect()
    };
    #[cfg(not(feature = "rayon"))]
    let win: Vec<Win> = positions.iter().map(project).collect();
    let chunk_sum = |tris: &[u32]| -> f64 {
        tris.chunks_exact(3)
            .map(|t| {
                match (
                    win.get(t[0] as usize),
                    win.get(t[1] as usize),
                    win.get(t[2] as usize),
                ) {
                    (Some(&a), Some(&b), Some(&c)) => clipped_box(&[a, b, c], w, h),
                    _ => 0.0,
                }
            })
            .sum()
    };
    let indices = &object.mesh.indices;
    let mut sum = 0.0;
    // Rounds of chunks, one chunk a thread and a few more, so that the cap
    // stops the count early.
    for round in indices.chunks(3 * CHUNK * 8) {
        #[cfg(feature = "rayon")]
        let sums: Vec<f64> = {
            use rayon::prelude::*;
            round.par_chunks(3 * CHUNK).map(chunk_sum).collect()
        };
        #[cfg(not(feature = "rayon"))]
        let sums: Vec<f64> = round.chunks(3 * CHUNK).map(chunk_sum).collect();
        sum += sums.iter().sum::<f64>();
        if sum > stop_at {
            break;
        }
    }
    sum
}

/// Triangles a chunk of [`triangles`]'s count.
const CHUNK: usize = 16 * 1024;

#[cfg(test)]
mod tests {
    use super::*;
    use lumen_light::{Material, Materials};
    use lumen_math::{Color, Mesh};

    fn scene_of(mesh: Mesh) -> Scene {
        let mut scene = Scene::new();
        scene.add(Object::new(
            "m",
            mesh,
            Materials::same(Material::matte(Color::WHITE)),
        ));
        scene
    }

    /// A camera looking down -z at the unit square `[-1, 1]^2` at `z = 0`
    /// filling the frame exactly (orthographic-like: 90 degrees at 1 unit).
    fn camera() -> Camera {
        Camera::look_at(Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO, Vec3::Y, 90.0)
    }

    /// The boxes' sum over every triangle (no cheap bounds, no early
    /// stop), in frames.
    fn exact(scene: &Scene, o: &RenderOptions) -> f64 {
        let (w, h) = (o.width as f32, o.height as f32);
        let vp = camera().projection.matrix(w / h) * camera().view;
        let sum: f64 = scene
            .objects
            .iter()
            .map(|ob| triangles(ob, &(vp * ob.transform), w, h, f64::MAX))
            .sum();
        sum / f64::from(w * h)
    }

    #[test]
    fn the_cheap_bound_is_an_upper_bound_and_the_cap_stops_early() {
        let o = RenderOptions::default().with_size(128, 128);
        let mut scene = scene_of(lumen_math::uv_sphere(64, 32));
        scene.objects[0].transform = Mat4::from_scale(Vec3::splat(0.5));
        let frame = 128.0 * 128.0;
        let loose = fill_estimate(&scene, &camera(), &o, f64::MAX).overdraw();
        let tight = exact(&scene, &o);
        assert!(loose >= tight, "{loose} {tight}");
        // Under a cap the cheap bound passes, the triangles are walked.
        let walked = fill_estimate(&scene, &camera(), &o, 8.0 * frame).overdraw();
        assert!((walked - tight).abs() < 1e-9, "{walked} {tight}");
    }

    #[test]
    fn a_fan_of_identical_triangles_counts_each_layer() {
        let p = vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let o = RenderOptions::default().with_size(100, 100);
        for layers in [1usize, 10, 1000] {
            let idx: Vec<u32> = (0..layers).flat_map(|_| [0, 1, 2]).collect();
            let scene = scene_of(Mesh::new(p.clone(), idx));
            let e = fill_estimate(&scene, &camera(), &o, f64::MAX);
            // Each box is the whole frame (up to rounding of the corners).
            assert!(
                (e.overdraw() - layers as f64).abs() < 0.01 * layers as f64,
                "{layers}: {e:?}"
            );
            assert!((exact(&scene, &o) - layers as f64).abs() < 0.01 * layers as f64);
        }
    }

    #[test]
    fn triangles_outside_count_nothing_and_behind_the_eye_everything() {
        let o = RenderOptions::default().with_size(64, 64);
        // Far to the right of the view: nothing.
        let right = Mesh::new(
            vec![
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(11.0, 0.0, 0.0),
                Vec3::new(10.0, 1.0, 0.0),
            ],
            vec![0, 1, 2],
        );
        let e = fill_estimate(&scene_of(right), &camera(), &o, f64::MAX);
        assert_eq!(e.samples, 0.0);
        // Crossing the eye plane (z = 1): the whole frame, a conservative
        // bound.
        let crossing = Mesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.1, 0.0, 2.0),
                Vec3::new(0.0, 0.1, 2.0),
            ],
            vec![0, 1, 2],
        );
        let e = fill_estimate(&scene_of(crossing), &camera(), &o, f64::MAX);
        assert_eq!(e.overdraw(), 1.0);
    }

    #[test]
    fn the_estimate_bounds_a_small_sphere_loosely() {
        let o = RenderOptions::default().with_size(128, 128);
        let mut scene = scene_of(lumen_math::uv_sphere(64, 32));
        scene.objects[0].transform = Mat4::from_scale(Vec3::splat(0.5));
        let e = exact(&scene, &o);
        // The sphere's disc is about pi / 16 of the frame; front and back
        // and the boxes' slack make a few times that, far below the cap.
        assert!(e > 0.19 && e < 4.0, "{e}");
    }
}
