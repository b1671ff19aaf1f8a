//! The traced renderer: the facade's scene, camera and options turned into
//! a [`lumen_trace::whitted::TraceScene`] in eye space and traced through
//! the rasterizer's pixel centres.
//!
//! Geometry and lighting match the rasterizer's Phong shading: positions
//! and normals are moved to eye space by the modelview `V M` and its normal
//! matrix (both computed in `f64` and rounded once, as lumen-shade does),
//! world lights by `V`, camera lights as they are, the viewer is
//! [`Viewer::EYE`](lumen_light::Viewer::EYE); a mesh without normals gets
//! area-weighted vertex normals. Textures and vertex colours multiply the
//! reflectances as in Phong shading. Primary rays pass through the back
//! faces of objects the rasterizer culls. Not traced: alpha blending and
//! masking (every surface is opaque to rays) and the debug views (the
//! tracer always shades).

use std::sync::Arc;

use glam::{DMat3, DMat4, Vec2, Vec3};
use lumen_light::Material;
use lumen_math::{Color, Mesh, NormalWeighting};
use lumen_raster::FrontFace;
use lumen_shade::Texture;
use lumen_trace::BuildOptions;
use lumen_trace::whitted::{PixelCamera, TraceOptions, TraceScene, Tracer};

use crate::{Camera, Culling, Error, RenderOptions, Scene};

/// Builds the eye-space scene the tracer sees.
pub(crate) fn trace_scene(scene: &Scene, camera: &Camera, options: &RenderOptions) -> TraceScene {
    let mut ts = TraceScene {
        model: options.light_model,
        background: scene.background,
        ..TraceScene::default()
    };
    let view = camera.view;
    ts.lights = scene
        .lights
        .iter()
        .map(|l| l.transformed(&view))
        .chain(scene.camera_lights.iter().copied())
        .collect();
    let mut owners: Vec<(u32, [u32; 3])> = Vec::new();
    let mut hooked = false;
    for (oi, object) in scene.objects.iter().enumerate() {
        let mv = view.as_dmat4() * object.transform.as_dmat4();
        let to_eye = mv.as_mat4();
        let nm = normal_matrix(mv);
        let cull_back = match options.culling {
            Culling::PerObject => !object.double_sided,
            Culling::Back => true,
            _ => false,
        };
        let surface = ts.add_surface(object.materials, cull_back);
        let mesh = &object.mesh;
        let normals = vertex_normals(mesh);
        let eye_p: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|p| to_eye.transform_point3(*p))
            .collect();
        let eye_n: Vec<Vec3> = (0..mesh.positions.len())
            .map(|i| {
                let n = normals.get(i).copied().unwrap_or(Vec3::Z);
                (nm * n).try_normalize().unwrap_or(Vec3::Z)
            })
            .collect();
        let custom = object.texture.is_some() && mesh.uvs.is_some() || mesh.colors.is_some();
        hooked |= custom;
        let cw = object.front_face == FrontFace::Cw;
        for t in mesh.indices.chunks_exact(3) {
            // The tracer's front is counter-clockwise: a clockwise-front
            // object's triangles are given to it with two corners swapped.
            let idx = if cw {
                [t[1], t[0], t[2]]
            } else {
                [t[0], t[1], t[2]]
            };
            let Some(c) = idx
                .iter()
                .map(|&i| eye_p.get(i as usize).copied())
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let n = idx.map(|i| eye_n[i as usize]);
            ts.add_triangle([c[0], c[1], c[2]], n, surface);
            owners.push((oi as u32, idx));
        }
    }
    if hooked {
        let objects: Vec<(Arc<Mesh>, Option<Arc<Texture>>)> = scene
            .objects
            .iter()
            .map(|o| (Arc::clone(&o.mesh), o.texture.clone()))
            .collect();
        ts.hook = Some(Box::new(move |prim: u32, w: [f32; 3], m: &mut Material| {
            let Some(&(oi, idx)) = owners.get(prim as usize) else {
                return;
            };
            let (mesh, texture) = &objects[oi as usize];
            if let (Some(tex), Some(uvs)) = (texture, &mesh.uvs) {
                let uv = idx.iter().zip(w).fold(Vec2::ZERO, |a, (&i, wk)| {
                    a + wk * uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO)
                });
                let t = tex.sample(uv);
                let c = Color::new(t.x, t.y, t.z);
                m.diffuse *= c;
                m.ambient *= c;
            }
            if let Some(colors) = &mesh.colors {
                let c = idx.iter().zip(w).fold(Color::BLACK, |a, (&i, wk)| {
                    a + colors.get(i as usize).copied().unwrap_or(Color::WHITE) * wk
                });
                m.diffuse *= c;
            }
        }));
    }
    ts
}

fn normal_matrix(mv: DMat4) -> glam::Mat3 {
    let m = DMat3::from_mat4(mv);
    let det = m.determinant();
    if det != 0.0 && det.is_finite() {
        m.inverse().transpose().as_mat3()
    } else {
        lumen_math::normal_matrix(&mv.as_mat4())
    }
}

fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    match &mesh.normals {
        Some(n) if n.len() == mesh.positions.len() => n.clone(),
        _ => {
            let mut m = Mesh::new(mesh.positions.clone(), mesh.indices.clone());
            m.compute_vertex_normals(NormalWeighting::Area);
            m.normals.unwrap_or_default()
        }
    }
}

/// Traces `scene` into `pixels` (`w x h`, row 0 at the top), encoded as
/// `options.encoding` says, on `options.threads` threads; `progress(done,
/// total)` counts rows.
pub(crate) fn trace_into(
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    (w, h): (u32, u32),
    pixels: &mut [[u8; 4]],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(), Error> {
    let ts = trace_scene(scene, camera, options);
    let topts = TraceOptions {
        max_depth: options.depth,
        shadows: options.shadows,
        ..TraceOptions::default()
    };
    let tracer = Tracer::new(&ts, topts, &BuildOptions::default()).map_err(Error::Trace)?;
    let projection = camera
        .projection
        .matrix(options.width as f32 / options.height as f32);
    let cam = PixelCamera::new(projection, w, h);
    let mut colors = vec![Color::BLACK; w as usize * h as usize];
    let total = h as usize;
    let run = |colors: &mut [Color]| {
        tracer.render_bounded(
            &cam,
            w,
            colors,
            &|done| progress(done, total),
            lumen_trace::whitted::MAX_FRAME_RAYS,
        )
    };
    // lumen-trace always runs on rayon's pool; `threads` picks its size
    // when the facade's `rayon` feature is on.
    #[cfg(feature = "rayon")]
    let traced = match options.threads {
        None => run(&mut colors),
        Some(n) => match rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
        {
            Ok(pool) => pool.install(|| run(&mut colors)),
            Err(_) => run(&mut colors),
        },
    };
    #[cfg(not(feature = "rayon"))]
    let traced = run(&mut colors);
    traced.map_err(Error::TooManyRays)?;
    for (px, c) in pixels.iter_mut().zip(colors) {
        let c = c.clamp01();
        let c = c.map(|v| options.encoding.encode(v));
        let [r, g, b] = c.to_rgb8();
        *px = [r, g, b, 255];
    }
    Ok(())
}
