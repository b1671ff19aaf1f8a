//! A Whitted ray tracer on lumen-light's local illumination: shadows,
//! mirrors and glass.
//!
//! The colour of a ray is, at its nearest hit `p` (Whitted 1980, with the
//! lecture's names):
//!
//! ```text
//! I = I_local(p)                                   lumen-light's shade, shadow rays per light
//!   + k_r I(r)                                     mirror ray, r = 2 (n . v) n - v
//!   + t_w ( F I(r) + (1 - F) A I(t) )              glass: Fresnel split, Snell's law
//! ```
//!
//! where `k_r` is [`Material::mirror`], `t_w` [`Material::transmission`],
//! `F` the exact dielectric Fresnel reflectance
//! ([`fresnel_dielectric`]) and `t` the refracted direction
//! ([`refract`]; under total internal reflection `F = 1`), and `A` the
//! Beer-Lambert transmittance ([`beer_lambert`]) applied to rays that
//! travel inside a transmissive material (from entering it to the back face
//! they hit). A ray that hits nothing gets the background colour. Recursion
//! stops at [`TraceOptions::max_depth`] (depth 0: the local term only, the
//! image of Phong shading) and when a path's weight (the product of the
//! `k_r`, `t_w F`, ... along it) falls below [`TraceOptions::min_weight`],
//! or when the pixel has cast [`MAX_RAYS`] secondary rays.
//! The weight alone does not bound the work: a material that is both a
//! mirror (`k_r = 1`) and glass casts three rays a hit whose weights add up
//! to 2, so a ray tree of depth 64 would have about `3^64` rays (a 32 x 32
//! scene file of two such spheres did not end in a minute: depth 12 took
//! 13 s and each further level doubles it). The ray cap bounds a
//! pixel's work to `MAX_RAYS + 1` hits; the tree is walked depth first in a
//! fixed order, so which rays are cut is the same on every run and thread
//! count. [`MAX_RAYS`] is above the `3 + 9 + ... + 3^7 = 3279`
//! rays of a full ternary tree of depth 7, so it changes no image of a
//! scene of ordinary depth.
//!
//! The local term is exactly lumen-light's: the same presets, the same two
//! sided rule ([`Materials::for_facing`]: a ray hitting a triangle's back
//! face uses the back material and the flipped normal under two-sided
//! lighting), evaluated by [`PreparedLights::shade_with_visibility`]. With
//! [`TraceOptions::shadows`], a light whose diffuse or specular term is
//! non-zero at `p` is asked one shadow ray from `p` towards it (to the
//! light's position for point and spot lights, to infinity for distant
//! ones); if anything is hit, the light adds only its ambient term (hard
//! shadows). Glass casts shadows like any other surface.
//!
//! Self-intersection: every secondary ray starts at the hit point moved off
//! the surface along the geometric normal by [`offset_ray_origin`]
//! (Ray Tracing Gems, chapter 6), to the side it leaves towards: the
//! incoming side for mirror rays and shadow rays towards lights on that
//! side, the other side for refracted rays.
//!
//! Normals: `n_g` is the unit geometric normal of the triangle
//! (counter-clockwise), `n_s` the interpolated shading normal (unit, `+Z`
//! when it vanishes, as the rasterizer's Phong shading). Mirror and
//! refraction directions use `n_s` turned to the side of the incoming ray;
//! where an interpolated `n_s` faces away from the viewer although `n_g`
//! faces it (a shading normal "behind" the surface), `n_g` is used instead,
//! so no reflected ray goes into the surface.
//!
//! Pixels and camera ([`PixelCamera`]): exactly the rasterizer's. Pixel
//! `(x, row)` (row 0 at the top) has GL window row `y = H - 1 - row` and its
//! sample at the pixel centre `(x + 0.5, y + 0.5)`, NDC
//! `u = (2x + 1) / W - 1`, `v = (2y + 1) / H - 1`. The ray is the projector
//! through it: from the near-plane point `P^-1 (u, v, -1, 1)` to the
//! far-plane point `P^-1 (u, v, 1, 1)` (in eye space, `f64`, rounded once),
//! so it starts on the line from the centre of projection and covers the
//! same depth range `[near, far]` that the rasterizer clips to.

use core::cell::Cell;

use glam::{DMat4, DVec4, Vec3};
use lumen_light::{Facing, Light, LightModel, Material, Materials, PreparedLights, Viewer};
use lumen_math::Color;

use crate::optics::{beer_lambert, fresnel_dielectric, reflect, refract};
use crate::{BuildError, BuildOptions, Bvh, Hit, Ray, offset_ray_origin};

/// The deepest recursion [`TraceOptions::max_depth`] accepts.
pub const MAX_DEPTH: u32 = 64;

/// The most secondary (mirror, reflected and refracted) rays one pixel
/// ray may cast, depth first: 4096. Rays past it are not cast, as paths
/// below [`TraceOptions::min_weight`] (see the module doc). Shadow rays are
/// not counted: at most one per light per hit.
pub const MAX_RAYS: u32 = 4096;

/// A frame's ray budget for [`Tracer::render_bounded`]: 2^32 rays
/// (primary, mirror, reflected and refracted; shadow rays not counted):
/// at the 1.7 us a ray of a mirror-and-glass box on a loaded 2-core machine
/// about two hours, against the `16384^2 x 4097` (10^12 rays, weeks) that
/// [`MAX_RAYS`] alone allows at the largest image. Ordinary scenes are far
/// inside it: a 16384 x 16384 image has 2^28 primary rays.
pub const MAX_FRAME_RAYS: u64 = 1 << 32;

/// A traced frame would cast more rays than [`Tracer::render_bounded`]
/// allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyRays {
    /// The budget.
    pub max: u64,
}

impl core::fmt::Display for TooManyRays {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "the traced image needs more than {} rays (lower the size or the depth)",
            self.max
        )
    }
}

impl std::error::Error for TooManyRays {}

/// A surface: its front and back materials and whether the camera sees its
/// back faces (the rasterizer's culling).
#[derive(Clone, Debug)]
pub struct Surface {
    /// Front and back materials.
    pub materials: Materials,
    /// True when primary rays pass through the surface's back faces (a
    /// single-sided object whose back faces the rasterizer culls).
    pub cull_back: bool,
}

/// Changes the material at a hit (a texture or vertex colour): called with
/// the triangle index and the barycentric weights of its three corners.
pub type MaterialHook = dyn Fn(u32, [f32; 3], &mut Material) + Send + Sync;

/// What the tracer sees: triangles with shading normals and surfaces, and
/// the lights, all in one space (eye space for OpenGL's lighting), with the
/// light model and the viewer of lumen-light.
pub struct TraceScene {
    /// Triangles (counter-clockwise = front).
    pub triangles: Vec<[Vec3; 3]>,
    /// Per triangle the unit shading normals of its corners.
    pub normals: Vec<[Vec3; 3]>,
    /// Per triangle the index of its surface in `surfaces`.
    pub surface_of: Vec<u32>,
    /// The surfaces.
    pub surfaces: Vec<Surface>,
    /// An optional change of the material per hit.
    pub hook: Option<Box<MaterialHook>>,
    /// The lights.
    pub lights: Vec<Light>,
    /// The light model.
    pub model: LightModel,
    /// The viewer (`Viewer::EYE` in eye space).
    pub viewer: Viewer,
    /// The colour of rays that hit nothing.
    pub background: Color,
}

impl core::fmt::Debug for TraceScene {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("TraceScene")
            .field("triangles", &self.triangles.len())
            .field("surfaces", &self.surfaces.len())
            .field("lights", &self.lights.len())
            .finish_non_exhaustive()
    }
}

impl Default for TraceScene {
    fn default() -> Self {
        Self {
            triangles: Vec::new(),
            normals: Vec::new(),
            surface_of: Vec::new(),
            surfaces: Vec::new(),
            hook: None,
            lights: Vec::new(),
            model: LightModel::OPENGL,
            viewer: Viewer::EYE,
            background: Color::BLACK,
        }
    }
}

impl TraceScene {
    /// Adds a surface and returns its index.
    pub fn add_surface(&mut self, materials: Materials, cull_back: bool) -> u32 {
        self.surfaces.push(Surface {
            materials,
            cull_back,
        });
        (self.surfaces.len() - 1) as u32
    }

    /// Adds a triangle of surface `surface` with corner normals `normals`.
    pub fn add_triangle(&mut self, corners: [Vec3; 3], normals: [Vec3; 3], surface: u32) {
        self.triangles.push(corners);
        self.normals.push(normals);
        self.surface_of.push(surface);
    }
}

/// Options of the tracer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceOptions {
    /// The deepest recursion: 0 is the local term only; clamped to
    /// [`MAX_DEPTH`].
    pub max_depth: u32,
    /// Paths whose weight (largest channel) is below this are not followed
    /// (default 1/512).
    pub min_weight: f32,
    /// One shadow ray per light per hit (hard shadows).
    pub shadows: bool,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            max_depth: 5,
            min_weight: 1.0 / 512.0,
            shadows: true,
        }
    }
}

/// The rays of the rasterizer's pixels (see the module doc): eye-space rays
/// for a projection matrix and an image size.
#[derive(Clone, Copy, Debug)]
pub struct PixelCamera {
    inv: DMat4,
    width: u32,
    height: u32,
}

impl PixelCamera {
    /// The camera of `projection` (eye to clip, OpenGL) for a `width` x
    /// `height` image. A singular projection gives rays that hit nothing.
    #[must_use]
    pub fn new(projection: glam::Mat4, width: u32, height: u32) -> Self {
        Self {
            inv: projection.as_dmat4().inverse(),
            width: width.max(1),
            height: height.max(1),
        }
    }

    /// The ray through the centre of pixel `(x, row)`, row 0 at the top.
    #[must_use]
    pub fn ray(&self, x: u32, row: u32) -> Ray {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let y = f64::from(self.height - 1 - row.min(self.height - 1));
        let u = (2.0 * f64::from(x) + 1.0) / w - 1.0;
        let v = (2.0 * y + 1.0) / h - 1.0;
        let near = self.inv * DVec4::new(u, v, -1.0, 1.0);
        let far = self.inv * DVec4::new(u, v, 1.0, 1.0);
        let o = near.truncate() / near.w;
        if far.w.abs() <= 1e-12 * far.truncate().length() {
            // An infinite far plane: the far point is a direction.
            let d = far.truncate() * far.w.signum().max(1.0);
            return Ray::new(o.as_vec3(), d.normalize_or_zero().as_vec3());
        }
        let f = far.truncate() / far.w;
        Ray::new(o.as_vec3(), (f - o).as_vec3()).with_range(0.0, 1.0)
    }
}

/// A scene ready to trace: its BVH and its lights prepared per surface.
pub struct Tracer<'a> {
    scene: &'a TraceScene,
    bvh: Bvh,
    prepared: Vec<[PreparedLights; 2]>,
    options: TraceOptions,
}

impl core::fmt::Debug for Tracer<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Tracer")
            .field("scene", self.scene)
            .field("nodes", &self.bvh.node_count())
            .finish_non_exhaustive()
    }
}

impl<'a> Tracer<'a> {
    /// Builds the BVH of `scene` and prepares its lights.
    ///
    /// # Errors
    /// The BVH's [`BuildError`] (a scene too large), before allocating it.
    pub fn new(
        scene: &'a TraceScene,
        options: TraceOptions,
        build: &BuildOptions,
    ) -> Result<Self, BuildError> {
        let bvh = Bvh::build_with(&scene.triangles, build)?;
        let prepared = scene
            .surfaces
            .iter()
            .map(|s| {
                [
                    PreparedLights::new(&scene.model, &scene.lights, &s.materials.front),
                    PreparedLights::new(&scene.model, &scene.lights, &s.materials.back),
                ]
            })
            .collect();
        let mut options = options;
        options.max_depth = options.max_depth.min(MAX_DEPTH);
        Ok(Self {
            scene,
            bvh,
            prepared,
            options,
        })
    }

    /// The BVH.
    #[must_use]
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The colour of the pixel ray `ray` (primary: back faces of culled
    /// surfaces are passed through), or `None` when it hits nothing.
    #[must_use]
    pub fn primary(&self, ray: &Ray) -> Option<Color> {
        self.primary_within(ray, &Cell::new(MAX_RAYS))
    }

    /// [`Tracer::primary`] with `rays` secondary rays left to cast.
    fn primary_within(&self, ray: &Ray, rays: &Cell<u32>) -> Option<Color> {
        let hit = self.primary_hit(ray)?;
        Some(self.shade_hit(ray, &hit, 0, Color::WHITE, rays))
    }

    /// The colour of any ray: the background when it hits nothing. Its own
    /// secondary rays have a fresh [`MAX_RAYS`].
    #[must_use]
    pub fn radiance(&self, ray: &Ray, depth: u32, weight: Color) -> Color {
        self.radiance_within(ray, depth, weight, &Cell::new(MAX_RAYS))
    }

    /// [`Tracer::radiance`] with `rays` secondary rays left to cast.
    fn radiance_within(&self, ray: &Ray, depth: u32, weight: Color, rays: &Cell<u32>) -> Color {
        match self.bvh.closest_hit(ray) {
            Some(hit) => self.shade_hit(ray, &hit, depth, weight, rays),
            None => self.scene.background,
        }
    }

    /// The nearest hit that the rasterizer would draw: back faces of
    /// surfaces with `cull_back` are skipped (the ray goes on behind them).
    #[must_use]
    pub fn primary_hit(&self, ray: &Ray) -> Option<Hit> {
        let mut r = *ray;
        for _ in 0..64 {
            let hit = self.bvh.closest_hit(&r)?;
            let s = self.scene.surface_of[hit.prim as usize] as usize;
            let culled = self.scene.surfaces.get(s).is_some_and(|s| s.cull_back);
            if !culled || self.front_facing(ray, hit.prim) {
                return Some(hit);
            }
            r.t_min = next_up(hit.t);
        }
        None
    }

    fn front_facing(&self, ray: &Ray, prim: u32) -> bool {
        let [a, b, c] = self.scene.triangles[prim as usize];
        (b - a).cross(c - a).dot(ray.direction) < 0.0
    }

    /// Traces every pixel of a `width` x `height` image into `out` (row 0
    /// at the top, length `width * height`), rows in parallel on the
    /// current rayon pool (with the `rayon` feature; else on the calling
    /// thread); the result depends neither on the thread count nor on the
    /// feature.
    /// Misses get the background. `progress` is called with the number of
    /// rows finished so far (from any thread).
    pub fn render(
        &self,
        camera: &PixelCamera,
        width: u32,
        out: &mut [Color],
        progress: &(dyn Fn(usize) + Sync),
    ) {
        let _ = self.render_bounded(camera, width, out, progress, u64::MAX);
    }

    /// [`Tracer::render`] that gives up once the frame has cast `max_rays`
    /// rays (each pixel's primary ray and its secondary rays; shadow rays
    /// are not counted): the pixels not yet traced are left as they are and
    /// the result is [`TooManyRays`], so a frame is either the image that
    /// [`Tracer::render`] makes or an error, never a cut image.
    ///
    /// # Errors
    /// [`TooManyRays`] when the frame needs more than `max_rays` rays.
    pub fn render_bounded(
        &self,
        camera: &PixelCamera,
        width: u32,
        out: &mut [Color],
        progress: &(dyn Fn(usize) + Sync),
        max_rays: u64,
    ) -> Result<(), TooManyRays> {
        use core::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
        let done = AtomicUsize::new(0);
        let cast = AtomicU64::new(0);
        let over = AtomicBool::new(false);
        let mut rows: Vec<&mut [Color]> = out.chunks_mut(width.max(1) as usize).collect();
        crate::par::for_each_mut(&mut rows, |row, line| {
            for (x, px) in line.iter_mut().enumerate() {
                if over.load(Ordering::Relaxed) {
                    return;
                }
                let ray = camera.ray(x as u32, row as u32);
                let rays = Cell::new(MAX_RAYS);
                *px = self
                    .primary_within(&ray, &rays)
                    .unwrap_or(self.scene.background);
                let n = u64::from(MAX_RAYS - rays.get()) + 1;
                if cast.fetch_add(n, Ordering::Relaxed).saturating_add(n) > max_rays {
                    over.store(true, Ordering::Relaxed);
                }
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n);
        });
        if over.load(Ordering::Relaxed) {
            Err(TooManyRays { max: max_rays })
        } else {
            Ok(())
        }
    }

    fn shade_hit(
        &self,
        ray: &Ray,
        hit: &Hit,
        depth: u32,
        weight: Color,
        rays: &Cell<u32>,
    ) -> Color {
        let scene = self.scene;
        let k = hit.prim as usize;
        let [v0, v1, v2] = scene.triangles[k];
        let w = [1.0 - hit.b1 - hit.b2, hit.b1, hit.b2];
        let p = w[0] * v0 + w[1] * v1 + w[2] * v2;
        let ng_raw = (v1 - v0).cross(v2 - v0);
        let front = ng_raw.dot(ray.direction) < 0.0;
        let ng = ng_raw.normalize_or_zero();
        // The geometric normal on the incoming side.
        let ngf = if front { ng } else { -ng };
        let [n0, n1, n2] = scene.normals[k];
        let ns = (w[0] * n0 + w[1] * n1 + w[2] * n2)
            .try_normalize()
            .unwrap_or(Vec3::Z);
        let s = scene.surface_of[k] as usize;
        let facing = Facing::from_front(front);
        let Some(surface) = scene.surfaces.get(s) else {
            return scene.background;
        };
        let (material, n) = surface.materials.for_facing(&scene.model, facing, ns);
        let side = usize::from(scene.model.two_sided && !front);
        let visible = |_: usize, pl: &lumen_light::PreparedLight| self.light_visible(p, ng, pl);
        let (mut c, material) = match &scene.hook {
            Some(hook) => {
                let mut m = *material;
                hook(hit.prim, w, &mut m);
                let pl = PreparedLights::new(&scene.model, &scene.lights, &m);
                (
                    shade(&pl, p, n, &scene.viewer, self.options.shadows, visible),
                    m,
                )
            }
            None => (
                shade(
                    &self.prepared[s][side],
                    p,
                    n,
                    &scene.viewer,
                    self.options.shadows,
                    visible,
                ),
                *material,
            ),
        };
        if depth < self.options.max_depth && (material.is_mirror() || material.is_transmissive()) {
            let v = -ray.direction.normalize_or_zero();
            // The shading normal on the incoming side; n_g where it faces
            // away from the viewer.
            let mut nf = if ns.dot(ngf) >= 0.0 { ns } else { -ns };
            if nf.dot(v) <= 0.0 {
                nf = ngf;
            }
            let out_origin = offset_ray_origin(p, ngf);
            let min_w = self.options.min_weight;
            // A ray is cast when its path weighs enough and the pixel has
            // rays left (counted here, so a ray not cast costs none).
            let follow = |kw: Color| {
                let cast = max3(weight * kw) >= min_w && max3(kw) > 0.0 && rays.get() > 0;
                if cast {
                    rays.set(rays.get() - 1);
                }
                cast
            };
            if material.is_mirror() && follow(material.mirror) {
                let r = reflect(v, nf);
                let ray = Ray::new(out_origin, r);
                c += material.mirror
                    * self.radiance_within(&ray, depth + 1, weight * material.mirror, rays);
            }
            if material.is_transmissive() {
                let tw = material.transmission.min(1.0);
                let ior = if material.ior > 0.0 && material.ior.is_finite() {
                    material.ior
                } else {
                    1.0
                };
                let (n1, n2) = if front { (1.0, ior) } else { (ior, 1.0) };
                let cos_i = nf.dot(v);
                let t = refract(v, nf, n1 / n2);
                let f = if t.is_some() {
                    fresnel_dielectric(cos_i, n1, n2)
                } else {
                    1.0
                };
                let kr = Color::splat(tw * f);
                if follow(kr) {
                    let ray = Ray::new(out_origin, reflect(v, nf));
                    c += kr * self.radiance_within(&ray, depth + 1, weight * kr, rays);
                }
                let kt = Color::splat(tw * (1.0 - f));
                if let Some(t) = t
                    && follow(kt)
                {
                    let ray = Ray::new(offset_ray_origin(p, -ngf), t);
                    c += kt * self.radiance_within(&ray, depth + 1, weight * kt, rays);
                }
            }
        }
        if !front && material.is_transmissive() {
            // The ray travelled inside this material to its back face.
            let d = hit.t * ray.direction.length();
            c *= beer_lambert(material.absorption, material.absorption_distance, d);
        }
        c
    }

    /// True when nothing lies between `p` and the light.
    fn light_visible(&self, p: Vec3, ng: Vec3, pl: &lumen_light::PreparedLight) -> bool {
        let (l, t_max) = if pl.directional {
            (pl.to_light, f32::INFINITY)
        } else {
            let d = pl.position - p;
            let dist = d.length();
            if dist.is_nan() || dist <= 0.0 {
                return true;
            }
            (d / dist, dist)
        };
        if l == Vec3::ZERO {
            return true;
        }
        let side = if ng.dot(l) >= 0.0 { ng } else { -ng };
        let ray = Ray::new(offset_ray_origin(p, side), l).with_range(0.0, t_max);
        !self.bvh.any_hit(&ray)
    }
}

fn shade(
    pl: &PreparedLights,
    p: Vec3,
    n: Vec3,
    viewer: &Viewer,
    shadows: bool,
    visible: impl FnMut(usize, &lumen_light::PreparedLight) -> bool,
) -> Color {
    if shadows {
        pl.shade_with_visibility(p, n, viewer, visible)
    } else {
        pl.shade(p, n, viewer)
    }
}

fn max3(c: Color) -> f32 {
    c.r.max(c.g).max(c.b)
}

fn next_up(t: f32) -> f32 {
    if t.is_nan() || t == f32::INFINITY {
        return t;
    }
    if t == 0.0 {
        return f32::from_bits(1);
    }
    let b = t.to_bits();
    f32::from_bits(if t > 0.0 { b + 1 } else { b - 1 })
}
