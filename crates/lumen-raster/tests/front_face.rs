//! `FrontFace::Cw`: the same triangles, processed in the order given, with
//! the faces' names exchanged. Drawing with clockwise fronts and culling
//! `Back` (or `Front`) covers exactly the pixels that counter-clockwise
//! fronts and culling `Front` (or `Back`) cover, with the same colours and
//! depths, and every fragment's `front_facing` is the other way round.

use lumen_math::Vec4;
use lumen_raster::{
    CullMode, DrawStats, Fragment, FragmentShader, FrontFace, RasterState, Target, Vertex,
    draw_indexed,
};

/// Colour from the facing and the interpolated varying (so that the
/// interpolation is compared too).
struct Facing;

impl FragmentShader<1> for Facing {
    fn shade(&self, f: &Fragment<1>) -> Option<[f32; 4]> {
        let side = if f.front_facing { 1.0 } else { 0.0 };
        Some([side, f.varyings[0], 0.5, 1.0])
    }
}

struct Lcg(u64);

impl Lcg {
    fn f(&mut self, lo: f32, hi: f32) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * ((self.0 >> 40) as f32 / (1u64 << 24) as f32)
    }
}

fn render(state: &RasterState, v: &[Vertex<1>], idx: &[u32]) -> (Target, DrawStats) {
    let mut t = Target::new(61, 47).unwrap();
    t.clear([0, 0, 0, 0], 1.0);
    let stats = draw_indexed(&mut t, state, v, idx, &Facing);
    (t, stats)
}

#[test]
fn clockwise_fronts_exchange_the_faces_names() {
    let mut rng = Lcg(0x5eed);
    let mut drawn = 0;
    for _ in 0..400 {
        // Triangles on screen, crossing its sides and the near plane, and
        // slivers; both windings.
        let v: Vec<Vertex<1>> = (0..3)
            .map(|_| {
                let w = rng.f(0.3, 3.0);
                let c = Vec4::new(
                    rng.f(-1.4, 1.4) * w,
                    rng.f(-1.4, 1.4) * w,
                    rng.f(-1.2, 0.9) * w,
                    w,
                );
                Vertex::new(c, [rng.f(0.0, 1.0)])
            })
            .collect();
        let idx = [0, 1, 2];
        for (cull, swapped) in [
            (CullMode::None, CullMode::None),
            (CullMode::Back, CullMode::Front),
            (CullMode::Front, CullMode::Back),
        ] {
            let ccw = RasterState::default().with_cull(swapped);
            let cw = RasterState::default()
                .with_cull(cull)
                .with_front_face(FrontFace::Cw);
            let (a, sa) = render(&ccw, &v, &idx);
            let (b, sb) = render(&cw, &v, &idx);
            assert_eq!(sa, sb);
            drawn += sa.drawn;
            for y in 0..a.height() {
                for x in 0..a.width() {
                    let (pa, pb) = (a.pixel(x, y).unwrap(), b.pixel(x, y).unwrap());
                    assert_eq!(pa[3], pb[3], "coverage at {x} {y}");
                    if pa[3] != 0 {
                        assert_eq!(pa[0], 255 - pb[0], "facing at {x} {y}");
                        assert_eq!(pa[1..], pb[1..], "colour at {x} {y}");
                    }
                    assert_eq!(a.depth_at(x, y), b.depth_at(x, y));
                }
            }
        }
    }
    assert!(drawn > 100, "{drawn}");
}

#[test]
fn culling_back_keeps_the_clockwise_triangle_under_clockwise_fronts() {
    // Clockwise in GL window coordinates (y up): (0,0), (0,1), (1,0).
    let v = [
        Vertex::new(Vec4::new(-0.5, -0.5, 0.0, 1.0), [0.25]),
        Vertex::new(Vec4::new(-0.5, 0.5, 0.0, 1.0), [0.25]),
        Vertex::new(Vec4::new(0.5, -0.5, 0.0, 1.0), [0.25]),
    ];
    let back = RasterState::default().with_cull(CullMode::Back);
    let (_, s) = render(&back, &v, &[0, 1, 2]);
    assert_eq!((s.culled, s.drawn), (1, 0));
    let (t, s) = render(&back.with_front_face(FrontFace::Cw), &v, &[0, 1, 2]);
    assert_eq!((s.culled, s.drawn), (0, 1));
    assert_eq!(
        t.pixel(20, 30).unwrap(),
        [255, 64, 128, 255],
        "front-facing"
    );
}
