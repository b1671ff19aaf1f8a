//! Scenes: objects (meshes with transforms and materials) and lights.

use std::sync::Arc;

use lumen_light::{Light, Materials};
use lumen_math::{Color, Mat4, Mesh, Vec3};
use lumen_raster::FrontFace;
use lumen_shade::{AlphaMode, PbrSurface, PbrVertices, Texture};

/// A glTF metallic-roughness material as authored and the vertex
/// attributes it needs, drawn with
/// [`MaterialModel::Pbr`](crate::MaterialModel::Pbr).
#[derive(Clone, Debug)]
pub struct PbrObject {
    /// The material (shared by the objects that use it).
    pub surface: Arc<PbrSurface>,
    /// Texture coordinates of both sets and tangents, one per mesh vertex.
    pub vertices: Arc<PbrVertices>,
}

impl PbrObject {
    /// A material and the vertex attributes it needs.
    #[must_use]
    pub fn new(surface: Arc<PbrSurface>, vertices: Arc<PbrVertices>) -> Self {
        Self { surface, vertices }
    }
}

/// One drawable object: a mesh placed by a transform, with its materials.
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for messages (a glTF node or mesh name, a scene-file key).
    pub name: String,
    /// The triangle mesh, in object space. Shared so that a mesh instanced
    /// by several nodes is stored once.
    pub mesh: Arc<Mesh>,
    /// The model matrix, object space to world space.
    pub transform: Mat4,
    /// Front and back materials.
    pub materials: Materials,
    /// A base colour texture (multiplies the ambient and diffuse
    /// reflectances), sampled with the mesh's UVs.
    pub texture: Option<Arc<Texture>>,
    /// Whether back faces are drawn (and lit with the back material when the
    /// light model is two-sided). A single-sided object has its back faces
    /// culled unless the render options override it.
    pub double_sided: bool,
    /// Which winding faces front: counter-clockwise (the default) or
    /// clockwise (OpenGL's `glFrontFace(GL_CW)`, a mirrored model). The
    /// triangles are drawn in the order given either way.
    pub front_face: FrontFace,
    /// How the material's alpha is used.
    pub alpha_mode: AlphaMode,
    /// The glTF material as authored, when the object has one (the
    /// `materials` above are then its Phong mapping).
    pub pbr: Option<PbrObject>,
}

impl Object {
    /// An opaque, double-sided object with the identity transform.
    #[must_use]
    pub fn new(name: impl Into<String>, mesh: Mesh, materials: Materials) -> Self {
        Self::shared(name, Arc::new(mesh), materials)
    }

    /// As [`Object::new`] with a shared mesh.
    #[must_use]
    pub fn shared(name: impl Into<String>, mesh: Arc<Mesh>, materials: Materials) -> Self {
        Self {
            name: name.into(),
            mesh,
            transform: Mat4::IDENTITY,
            materials,
            texture: None,
            double_sided: true,
            front_face: FrontFace::Ccw,
            alpha_mode: AlphaMode::Opaque,
            pbr: None,
        }
    }

    /// The same object with another model matrix.
    #[must_use]
    pub fn with_transform(mut self, transform: Mat4) -> Self {
        self.transform = transform;
        self
    }

    /// The same object with a base colour texture.
    #[must_use]
    pub fn with_texture(mut self, texture: Option<Arc<Texture>>) -> Self {
        self.texture = texture;
        self
    }

    /// The same object drawn double-sided (`true`) or with its back faces
    /// culled.
    #[must_use]
    pub fn with_double_sided(mut self, double_sided: bool) -> Self {
        self.double_sided = double_sided;
        self
    }

    /// The same object with another front face ([`Object::front_face`]).
    #[must_use]
    pub fn with_front_face(mut self, front_face: FrontFace) -> Self {
        self.front_face = front_face;
        self
    }

    /// The same object with a glTF metallic-roughness material (drawn by
    /// [`MaterialModel::Pbr`](crate::MaterialModel::Pbr)).
    #[must_use]
    pub fn with_pbr(mut self, pbr: Option<PbrObject>) -> Self {
        self.pbr = pbr;
        self
    }

    /// The same object with another alpha mode.
    #[must_use]
    pub fn with_alpha_mode(mut self, alpha_mode: AlphaMode) -> Self {
        self.alpha_mode = alpha_mode;
        self
    }

    /// The world-space bounds `(min, max)` of the transformed mesh, or
    /// `None` when it has no finite vertex.
    #[must_use]
    pub fn world_bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for &p in &self.mesh.positions {
            let w = self.transform.transform_point3(p);
            if w.is_finite() {
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }
}

/// A scene: objects and lights.
///
/// `lights` are given in world space; `camera_lights` are given in eye space
/// and move with the camera (a headlight; OpenGL lights specified while the
/// modelview matrix is the identity).
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The objects, drawn in order (blended ones after the opaque ones).
    pub objects: Vec<Object>,
    /// Lights in world space.
    pub lights: Vec<Light>,
    /// Lights in eye space.
    pub camera_lights: Vec<Light>,
    /// The background colour (linear).
    pub background: Color,
}

impl Scene {
    /// An empty scene with a black background.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an object.
    pub fn add(&mut self, object: Object) -> &mut Self {
        self.objects.push(object);
        self
    }

    /// Adds a world-space light.
    pub fn add_light(&mut self, light: Light) -> &mut Self {
        self.lights.push(light);
        self
    }

    /// The world-space bounds of all objects, or `None` for an empty scene.
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.objects
            .iter()
            .filter_map(Object::world_bounds)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }

    /// The number of triangles over all objects.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.indices.len() / 3).sum()
    }
}
