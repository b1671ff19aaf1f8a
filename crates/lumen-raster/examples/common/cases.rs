//! The rasterizer timing cases shared by `examples/raster_speed.rs` and the
//! workspace bench `benches/raster.rs` (included by path from both).

use lumen_math::{Mat4, Vec3, Vec4, uv_sphere};
use lumen_raster::{CullMode, Fragment, RasterState, Vertex};

pub const W: u32 = 1920;
pub const H: u32 = 1080;

pub struct Case {
    pub name: &'static str,
    pub vertices: Vec<Vertex<3>>,
    pub indices: Vec<u32>,
    pub state: RasterState,
}

/// A grid of `nx x ny` quads over the pixel rectangle `(x0, y0)..(x0 + sx,
/// y0 + sy)`, depth tilted, colours varying.
fn grid(nx: u32, ny: u32, x0: f32, y0: f32, sx: f32, sy: f32) -> (Vec<Vertex<3>>, Vec<u32>) {
    let mut v = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (u, t) = (i as f32 / nx as f32, j as f32 / ny as f32);
            let x = (x0 + u * sx) / W as f32 * 2.0 - 1.0;
            let y = 1.0 - (y0 + t * sy) / H as f32 * 2.0;
            v.push(Vertex::new(Vec4::new(x, y, u - 0.5, 1.0), [u, t, 0.5]));
        }
    }
    let mut idx = Vec::new();
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            // Counter-clockwise in GL window coordinates.
            idx.extend([id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
            idx.extend([id(i, j + 1), id(i + 1, j), id(i, j)]);
        }
    }
    (v, idx)
}

fn sphere() -> (Vec<Vertex<3>>, Vec<u32>) {
    let mesh = uv_sphere(1000, 501);
    let f = 1.0 / (45f32.to_radians() / 2.0).tan();
    let (n, fa) = (1.0f32, 10.0f32);
    let aspect = W as f32 / H as f32;
    let proj = Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
    );
    let m = proj * Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0));
    let v = mesh
        .positions
        .iter()
        .map(|&p| {
            let c = 0.5 + 0.5 * p;
            Vertex::new(m * p.extend(1.0), [c.x, c.y, c.z])
        })
        .collect();
    (v, mesh.indices)
}

pub fn cases() -> Vec<Case> {
    let state = RasterState::default();
    let (v1, i1) = grid(1000, 500, 460.0, 40.0, 1000.0, 1000.0);
    let (v2, i2) = grid(96, 52, 0.0, 20.0, 1920.0, 1040.0);
    let (v3, i3) = grid(1, 1, 0.0, 0.0, W as f32, H as f32);
    let (v4, i4) = sphere();
    vec![
        Case {
            name: "tiny_1M",
            vertices: v1,
            indices: i1,
            state,
        },
        Case {
            name: "medium_10k",
            vertices: v2,
            indices: i2,
            state,
        },
        Case {
            name: "fill",
            vertices: v3,
            indices: i3,
            state,
        },
        Case {
            name: "sphere_1M",
            vertices: v4,
            indices: i4,
            state: state.with_cull(CullMode::Back),
        },
    ]
}

pub fn shader(f: &Fragment<3>) -> Option<[f32; 4]> {
    Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
}
