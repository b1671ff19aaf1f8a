//! Ray tracing for lumen: the recursive half of the lecture on light and
//! matter ("start at the COP and follow the projector"): shadows, mirrors
//! and glass.
//!
//! * [`Bvh`]: a bounding volume hierarchy over triangles, built by binned
//!   SAH in parallel (rayon, [`BinaryBvh`]) and collapsed, in parallel too,
//!   into 8-wide nodes whose boxes (and leaves of 4 triangles) are tested at once, with
//!   AVX2 when the CPU has it ([`Simd`], chosen at run time; a portable
//!   fallback gives the same bits), with closest-hit ([`Bvh::closest_hit`]) and
//!   any-hit ([`Bvh::any_hit`]) queries through the watertight ray-triangle
//!   test of Woop, Benthin and Wald ([`intersect_triangle`]): a ray through
//!   an edge or vertex shared by two triangles hits one of them, never
//!   neither. Coherent rays go 8 at a time ([`Bvh::closest_hit8`],
//!   [`Bvh::any_hit8`]: AVX2 packets, one ray per lane). The answers are
//!   the same at every SIMD level, for single rays and packets, on any
//!   number of threads and with or without the `rayon` feature, and equal
//!   to testing every triangle ([`closest_hit_brute_force`]).
//! * [`optics`]: the mirror direction `r = 2 (n.v) n - v`, Snell's law, the
//!   exact dielectric Fresnel equations, Beer-Lambert absorption.
//! * [`whitted`]: a Whitted integrator: one ray from the centre of
//!   projection through each pixel centre, lumen-light's local illumination
//!   at each hit with one shadow ray per light, mirror and refracted rays
//!   to a maximum depth.
//!
//! Where it sits: on lumen-math and lumen-light only (never on the
//! rasterizer); the facade, lumen-render, turns its scenes into a
//! [`whitted::TraceScene`] when asked to trace.
//!
//! Features: `rayon` (default) builds the BVH and renders on rayon's
//! threads; without it both run on the calling thread, with the same tree
//! and pixels.
//!
//! ```
//! use lumen_trace::{Bvh, Ray, Vec3};
//!
//! // Two triangles making the square [-1, 1]^2 at z = 0.
//! let (a, b, c, d) = (
//!     Vec3::new(-1.0, -1.0, 0.0),
//!     Vec3::new(1.0, -1.0, 0.0),
//!     Vec3::new(1.0, 1.0, 0.0),
//!     Vec3::new(-1.0, 1.0, 0.0),
//! );
//! let tris = [[a, b, c], [a, c, d]];
//! let bvh = Bvh::build(&tris).unwrap();
//! // A ray down the shared diagonal still hits.
//! let ray = Ray::new(Vec3::new(0.25, 0.25, 5.0), Vec3::new(0.0, 0.0, -1.0));
//! let hit = bvh.closest_hit(&ray).unwrap();
//! assert_eq!(hit.t, 5.0);
//! assert!(bvh.any_hit(&ray));
//! // Eight rays at once (a packet with AVX2), the same answers.
//! assert_eq!(bvh.closest_hit8(&[ray; 8]), [Some(hit); 8]);
//! assert_eq!(bvh.any_hit8(&[ray; 8]), 0xff);
//! // A NaN ray hits nothing.
//! assert!(bvh.closest_hit(&Ray::new(Vec3::NAN, Vec3::Z)).is_none());
//! ```

#[cfg(target_arch = "x86_64")]
mod avx2;
mod bvh;
pub mod optics;
#[cfg(target_arch = "x86_64")]
mod packet;
mod pages;
mod par;
mod ray;
mod simd;
mod traverse;
mod triangle;
pub mod whitted;
mod wide;
mod wide_traverse;

pub use bvh::{BinaryBvh, BuildError, BuildOptions, MAX_LEAF};
pub use ray::{Ray, offset_ray_origin};
pub use simd::Simd;
pub use traverse::{Hit, closest_hit_brute_force};
pub use triangle::{intersect_reference, intersect_triangle};
pub use wide::Bvh;

/// The crates below, re-exported so that a user depending only on
/// lumen-trace can name the types of its signatures.
pub use lumen_light as light;
pub use lumen_math as math;
pub use lumen_math::Vec3;
