//! From a parsed document to a lumen scene: scene graph traversal, mesh and
//! material caches, lights, cameras and the defaults.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::Quat;
use gltf::json;
use json::validation::Checked;
use lumen_light::{Attenuation, Light, Materials, Spot};
use lumen_math::budget::Budget;
use lumen_math::{Color, Mat4, Mesh, Vec2, Vec3};
use lumen_render::shade::mip::MipImage;
use lumen_render::shade::{AlphaMode, PbrSurface, PbrVertices, Texture};
use lumen_render::{Camera, Object, PbrObject, Projection, Scene};
/// The default rig and framing camera live in the facade, shared with the
/// OBJ, PLY and STL loaders.
pub use lumen_render::{HEADLIGHT, KEY_DIRECTION, KEY_LIGHT, default_lights, framing_camera};

use crate::accessor::Reader;
use crate::error::{ErrorKind, data};
use crate::material::{PbrMaterial, alpha_mode, default_material, sampler, texture_transform};
use crate::primitive::{self, UvSpec};
use crate::{CameraCounts, Info, LightCounts, LoadOptions, Loaded, SceneSelector, Warning, source};

/// The extensions whose content lumen reads (or, for
/// `KHR_mesh_quantization`, whose data it accepts); a file requiring any
/// other is refused.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// A material as drawn: lumen materials, texture and flags.
#[derive(Clone)]
struct DrawMaterial {
    materials: Materials,
    texture: Option<Arc<Texture>>,
    double_sided: bool,
    alpha_mode: AlphaMode,
    uv: Option<UvSpec>,
    /// The material as authored.
    pbr: Arc<PbrSurface>,
    /// The texture coordinate set of its normal texture (tangents are
    /// generated for it when the file has none).
    tangent_set: Option<u32>,
}

/// A built primitive: the mesh and its metallic-roughness attributes.
type Built = Option<(Arc<Mesh>, Arc<PbrVertices>)>;

pub(crate) struct Builder<'a> {
    pub(crate) root: &'a json::Root,
    pub(crate) reader: Reader<'a>,
    pub(crate) base: Option<&'a Path>,
    opts: &'a LoadOptions,
    pub(crate) warnings: Vec<Warning>,
    prims: HashMap<(usize, usize), Built>,
    /// Built primitives by what they are made of (their attributes,
    /// indices, mode and the material's needs), with the warnings their
    /// build gave: primitives made of the same accessors share one mesh.
    shared: HashMap<String, (Built, Vec<Warning>)>,
    /// Images decoded for the metallic-roughness path, by image index.
    pub(crate) images: HashMap<usize, Arc<MipImage>>,
    materials: HashMap<Option<usize>, DrawMaterial>,
    textures: HashMap<usize, Arc<Texture>>,
    means: HashMap<(usize, bool), [f32; 3]>,
    budget: &'a Budget,
}

/// The local matrix of a node: `matrix` (column-major) or `T * R * S`
/// (the rotation quaternion normalised; a zero quaternion is the identity).
#[must_use]
pub fn local_matrix(node: &json::Node) -> Mat4 {
    if let Some(m) = node.matrix {
        return Mat4::from_cols_array(&m);
    }
    let t = Vec3::from_array(node.translation.unwrap_or([0.0; 3]));
    let q = node.rotation.map_or(Quat::IDENTITY, |r| {
        let q = Quat::from_array(r.0);
        let len = q.length();
        if len > 0.0 && len.is_finite() {
            q / len
        } else {
            Quat::IDENTITY
        }
    });
    let s = Vec3::from_array(node.scale.unwrap_or([1.0; 3]));
    Mat4::from_scale_rotation_translation(s, q, t)
}

/// The view matrix of a camera node: the inverse of its world matrix with
/// any scale removed (glTF cameras look down their local `-Z`, `+Y` up).
fn camera_view(world: &Mat4) -> Option<Mat4> {
    let (_, rot, t) = world.to_scale_rotation_translation();
    let len = rot.length();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let rot = rot / len;
    let v = Mat4::from_rotation_translation(rot, t).inverse();
    v.is_finite().then_some(v)
}

/// A glTF camera as a lumen projection, or `None` when its parameters are
/// unusable (the reason is returned).
fn projection(c: &json::Camera) -> Result<Projection, String> {
    let pos = |v: f32| v.is_finite() && v > 0.0;
    if let (Checked::Valid(json::camera::Type::Orthographic), Some(o)) = (&c.type_, &c.orthographic)
    {
        let (x, y) = (o.xmag.abs(), o.ymag.abs());
        if !pos(x)
            || !pos(y)
            || !o.znear.is_finite()
            || o.zfar.partial_cmp(&o.znear) != Some(std::cmp::Ordering::Greater)
            || !o.zfar.is_finite()
        {
            return Err(format!(
                "orthographic xmag {} ymag {} znear {} zfar {}",
                o.xmag, o.ymag, o.znear, o.zfar
            ));
        }
        return Ok(Projection::Orthographic {
            half_height: y,
            aspect: Some(x / y),
            near: o.znear,
            far: o.zfar,
        });
    }
    if let (Checked::Valid(json::camera::Type::Perspective), Some(p)) = (&c.type_, &c.perspective) {
        if !pos(p.yfov) || p.yfov >= std::f32::consts::PI || !pos(p.znear) {
            return Err(format!("perspective yfov {} znear {}", p.yfov, p.znear));
        }
        return Ok(Projection::Perspective {
            fovy_deg: p.yfov.to_degrees(),
            aspect: p.aspect_ratio.filter(|&a| pos(a)),
            near: p.znear,
            far: p.zfar.filter(|&f| f.is_finite() && f > p.znear),
        });
    }
    Err("no perspective or orthographic parameters of its type".into())
}

/// A `KHR_lights_punctual` light placed by its node's world matrix: at the
/// node's origin, shining down its `-Z`. Its colour is
/// `color * intensity * exposure` (see [`LoadOptions::exposure`]); point
/// and spot lights fall off with the inverse square law
/// ([`Attenuation::INVERSE_SQUARE`]) and glTF's `range` window; spot cones
/// become [`Spot::Cone`] with `0 <= inner < outer <= pi / 2`.
fn punctual(
    l: &json::extensions::scene::khr_lights_punctual::Light,
    world: &Mat4,
    exposure: f32,
) -> Result<(Light, &'static str), String> {
    use json::extensions::scene::khr_lights_punctual::Type;
    let intensity = if l.intensity.is_finite() {
        l.intensity.max(0.0)
    } else {
        return Err(format!("intensity {}", l.intensity));
    };
    let rgb = l
        .color
        .map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
    let color = Color::from_array(rgb) * (intensity * exposure);
    let pos = world.transform_point3(Vec3::ZERO);
    let Some(dir) = world.transform_vector3(Vec3::NEG_Z).try_normalize() else {
        return Err("its node's transform is singular".into());
    };
    let range = l.range.filter(|r| r.is_finite() && *r > 0.0);
    let positional = |p: Vec3| {
        Light::point(p, color)
            .with_attenuation(Attenuation::INVERSE_SQUARE)
            .with_range(range)
    };
    match l.type_ {
        Checked::Valid(Type::Directional) => Ok((Light::directional(-dir, color), "directional")),
        Checked::Valid(Type::Point) => Ok((positional(pos), "point")),
        Checked::Valid(Type::Spot) => {
            let s = l.spot.clone().unwrap_or_default();
            let half_pi = std::f32::consts::FRAC_PI_2;
            let outer = if s.outer_cone_angle.is_finite() {
                s.outer_cone_angle.clamp(1e-4, half_pi)
            } else {
                std::f32::consts::FRAC_PI_4
            };
            let inner = if s.inner_cone_angle.is_finite() {
                s.inner_cone_angle.clamp(0.0, outer * 0.9999)
            } else {
                0.0
            };
            Ok((
                positional(pos).with_spot(Spot::Cone {
                    direction: dir,
                    inner_cone_angle: inner,
                    outer_cone_angle: outer,
                }),
                "spot",
            ))
        }
        Checked::Invalid => Err("unknown type".into()),
    }
}

impl<'a> Builder<'a> {
    pub(crate) fn new(
        root: &'a json::Root,
        buffers: &'a [Vec<u8>],
        base: Option<&'a Path>,
        opts: &'a LoadOptions,
        warnings: Vec<Warning>,
        budget: &'a Budget,
    ) -> Self {
        Self {
            root,
            budget,
            reader: Reader::new(root, buffers, budget),
            base,
            opts,
            warnings,
            prims: HashMap::new(),
            shared: HashMap::new(),
            materials: HashMap::new(),
            textures: HashMap::new(),
            images: HashMap::new(),
            means: HashMap::new(),
        }
    }

    /// Decodes the image of texture `index` to RGBA8; returns it with the
    /// image's index.
    fn decode(&self, index: usize) -> Result<(image::RgbaImage, usize), ErrorKind> {
        let t = self
            .root
            .textures
            .get(index)
            .ok_or_else(|| data(format!("texture {index} does not exist")))?;
        let img_index = t.source.value();
        let img =
            self.root.images.get(img_index).ok_or_else(|| {
                data(format!("texture {index}: image {img_index} does not exist"))
            })?;
        let what = format!("image {img_index}");
        let bytes: Vec<u8> = match (&img.uri, img.buffer_view) {
            (Some(uri), _) => source::read_uri(uri, self.base, &what, self.reader.budget)?,
            (None, Some(v)) => self.reader.view_bytes(v.value(), &what)?.to_vec(),
            (None, None) => return Err(data(format!("{what} has neither uri nor bufferView"))),
        };
        let image_error = |e: image::ImageError| ErrorKind::Image {
            index: img_index,
            message: e.to_string(),
        };
        // The header's size is counted before any pixel is decoded: the
        // decoded image, its RGBA8 copy and the float texture made of it.
        let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| image_error(e.into()))?;
        let (w, h) = reader.into_dimensions().map_err(image_error)?;
        let texels = u64::from(w) * u64::from(h);
        self.budget
            .charge_items(format!("{what} ({w} x {h} texels)"), texels, 4 + 4 + 16)
            .map_err(|e| data(e.to_string()))?;
        let decoded = image::load_from_memory(&bytes).map_err(image_error)?;
        Ok((decoded.to_rgba8(), img_index))
    }

    /// The mean texel of texture `index`, RGB, decoded from sRGB to linear
    /// when `srgb`: the constant that stands in for a texture lumen cannot
    /// apply per pixel.
    fn texture_mean(&mut self, index: usize, srgb: bool) -> Result<[f32; 3], ErrorKind> {
        if let Some(m) = self.means.get(&(index, srgb)) {
            return Ok(*m);
        }
        let (rgba, _) = self.decode(index)?;
        let mut lut = [0f64; 256];
        for (i, v) in lut.iter_mut().enumerate() {
            let x = i as f32 / 255.0;
            *v = f64::from(if srgb {
                lumen_math::srgb_to_linear(x)
            } else {
                x
            });
        }
        let mut sum = [0f64; 3];
        for p in rgba.pixels() {
            for (k, s) in sum.iter_mut().enumerate() {
                *s += lut[p.0[k] as usize];
            }
        }
        let n = (f64::from(rgba.width()) * f64::from(rgba.height())).max(1.0);
        let mean = sum.map(|s| (s / n) as f32);
        self.means.insert((index, srgb), mean);
        Ok(mean)
    }

    /// Decodes the image of texture `index` into a lumen texture (sRGB
    /// decoded to linear) with its sampler.
    fn texture(&mut self, index: usize) -> Result<Arc<Texture>, ErrorKind> {
        if let Some(t) = self.textures.get(&index) {
            return Ok(t.clone());
        }
        let (rgba, img_index) = self.decode(index)?;
        let t = &self.root.textures[index];
        let smp = sampler(t.sampler.and_then(|s| self.root.samplers.get(s.value())));
        let tex = Texture::from_rgba8(rgba.width(), rgba.height(), rgba.as_raw(), true, smp)
            .ok_or_else(|| ErrorKind::Image {
                index: img_index,
                message: "empty image".into(),
            })?;
        let tex = Arc::new(tex);
        self.textures.insert(index, tex.clone());
        Ok(tex)
    }

    fn material(&mut self, index: Option<usize>) -> Result<DrawMaterial, ErrorKind> {
        if let Some(m) = self.materials.get(&index) {
            return Ok(m.clone());
        }
        let Some(i) = index else {
            let m = DrawMaterial {
                materials: default_material(),
                texture: None,
                double_sided: false,
                alpha_mode: AlphaMode::Opaque,
                uv: None,
                pbr: Arc::new(PbrSurface::default()),
                tangent_set: None,
            };
            self.materials.insert(None, m.clone());
            return Ok(m);
        };
        let m = self
            .root
            .materials
            .get(i)
            .ok_or_else(|| data(format!("material {i} does not exist")))?;
        let pbr = &m.pbr_metallic_roughness;
        let mut p = PbrMaterial {
            base_color: pbr.base_color_factor.0,
            metallic: pbr.metallic_factor.0,
            roughness: pbr.roughness_factor.0,
            emissive: m.emissive_factor.0,
            ..PbrMaterial::default()
        };
        if let Some(ext) = &m.extensions {
            if let Some(s) = &ext.emissive_strength {
                p.emissive_strength = s.emissive_strength.0;
            }
            if let Some(s) = &ext.specular {
                p.specular_factor = s.specular_factor.0;
                p.specular_color = s.specular_color_factor.0;
            }
            if let Some(ior) = ext
                .others
                .get("KHR_materials_ior")
                .and_then(|v| v.get("ior"))
                .and_then(serde_json_f64)
            {
                p.ior = ior as f32;
            }
        }
        let surface = Arc::new(self.pbr_surface(i, m, &p)?);
        let tangent_set = surface.normal_texture.as_ref().map(|(t, _)| t.set);
        // Textures the Phong mapping cannot apply per pixel scale their factors by
        // their mean texel: metallic is blue, roughness green (linear);
        // emission is sRGB.
        if let Some(info) = &pbr.metallic_roughness_texture {
            let [_, g, b] = self.texture_mean(info.index.value(), false)?;
            p.roughness *= g;
            p.metallic *= b;
        }
        if let Some(info) = &m.emissive_texture {
            let mean = self.texture_mean(info.index.value(), true)?;
            for (e, t) in p.emissive.iter_mut().zip(mean) {
                *e *= t;
            }
        }
        let (texture, uv) = match &pbr.base_color_texture {
            Some(info) => {
                let tex = self.texture(info.index.value())?;
                let mut set = info.tex_coord;
                let mut transform = None;
                if let Some(tt) = info
                    .extensions
                    .as_ref()
                    .and_then(|e| e.texture_transform.as_ref())
                {
                    if let Some(s) = tt.tex_coord {
                        set = s;
                    }
                    let t = texture_transform(
                        Vec2::from_array(tt.offset.0),
                        tt.rotation.0,
                        Vec2::from_array(tt.scale.0),
                    );
                    if t.is_finite() {
                        transform = Some(t);
                    } else {
                        self.warnings
                            .push(Warning::TextureTransformNotFinite { material: i });
                    }
                }
                (Some(tex), Some(UvSpec { set, transform }))
            }
            None => (None, None),
        };
        let mut material = p.to_material(self.opts.normalize_specular);
        crate::traced::apply(m, &p, &mut material);
        let dm = DrawMaterial {
            materials: Materials::same(material),
            texture,
            double_sided: m.double_sided,
            alpha_mode: alpha_mode(m),
            uv,
            pbr: surface,
            tangent_set,
        };
        self.materials.insert(index, dm.clone());
        Ok(dm)
    }

    fn primitive(
        &mut self,
        mesh: usize,
        prim: usize,
        uv: Option<UvSpec>,
        tangent_set: Option<u32>,
    ) -> Result<Built, ErrorKind> {
        if let Some(m) = self.prims.get(&(mesh, prim)) {
            return Ok(m.clone());
        }
        let p = &self.root.meshes[mesh].primitives[prim];
        if p.targets.as_ref().is_some_and(|t| !t.is_empty()) {
            self.warnings.push(Warning::MorphTargetsIgnored {
                mesh,
                primitive: prim,
            });
        }
        // Primitives of the same accessors, mode and material needs build
        // the same mesh: build it once (with its warnings given again for
        // each primitive), so that many primitives naming one huge accessor
        // cost it once.
        let key = format!(
            "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            p.attributes,
            p.indices.map(|i| i.value()),
            p.mode,
            uv.map(|u| (
                u.set,
                u.transform.map(|m| m.to_cols_array().map(f32::to_bits))
            )),
            tangent_set,
            self.opts.smooth_normals_when_missing,
        );
        if let Some((built, warnings)) = self.shared.get(&key) {
            let built = built.clone();
            self.warnings
                .extend(warnings.iter().map(|w| primitive::relocated(w, mesh, prim)));
            self.prims.insert((mesh, prim), built.clone());
            return Ok(built);
        }
        let before = self.warnings.len();
        let built = primitive::build(
            &self.reader,
            mesh,
            prim,
            p,
            uv,
            self.opts.smooth_normals_when_missing,
            &mut self.warnings,
        )?
        .map(|(m, mut v)| {
            if let (Some(set), None) = (tangent_set, &v.tangents)
                && let Some(uv) = &v.uv[set as usize]
            {
                v.tangents = crate::pbr::mikktspace(&m, uv);
            }
            (Arc::new(m), Arc::new(v))
        });
        self.prims.insert((mesh, prim), built.clone());
        let warnings = self.warnings[before..].to_vec();
        self.shared.insert(key, (built.clone(), warnings));
        Ok(built)
    }

    /// Builds the scene chosen by the options.
    pub(crate) fn build(mut self, file: &str) -> Result<Loaded, ErrorKind> {
        let root = self.root;
        let (roots, scene_label): (Vec<usize>, String) = match &self.opts.scene {
            Some(SceneSelector::Index(i)) => {
                let s = root.scenes.get(*i).ok_or_else(|| {
                    ErrorKind::Scene(format!(
                        "scene {i} does not exist (the file has {})",
                        root.scenes.len()
                    ))
                })?;
                (
                    s.nodes.iter().map(|n| n.value()).collect(),
                    scene_name(*i, s),
                )
            }
            Some(SceneSelector::Name(name)) => {
                let (i, s) = root
                    .scenes
                    .iter()
                    .enumerate()
                    .find(|(_, s)| s.name.as_deref() == Some(name.as_str()))
                    .ok_or_else(|| ErrorKind::Scene(format!("no scene is named {name:?}")))?;
                (
                    s.nodes.iter().map(|n| n.value()).collect(),
                    scene_name(i, s),
                )
            }
            None => {
                let i = root.scene.map_or(0, |s| s.value());
                match root.scenes.get(i) {
                    Some(s) => (
                        s.nodes.iter().map(|n| n.value()).collect(),
                        scene_name(i, s),
                    ),
                    None if root.scene.is_some() => {
                        return Err(ErrorKind::Scene(format!(
                            "the default scene {i} does not exist (the file has {})",
                            root.scenes.len()
                        )));
                    }
                    None => {
                        // No scenes: draw every node that is nobody's child.
                        let mut child = vec![false; root.nodes.len()];
                        for n in &root.nodes {
                            for c in n.children.iter().flatten() {
                                if let Some(f) = child.get_mut(c.value()) {
                                    *f = true;
                                }
                            }
                        }
                        if !root.nodes.is_empty() {
                            self.warnings.push(Warning::NoScenes);
                        }
                        (
                            (0..root.nodes.len()).filter(|&i| !child[i]).collect(),
                            "(root nodes)".into(),
                        )
                    }
                }
            }
        };

        let mut scene = Scene::new();
        let mut cameras = Vec::new();
        let mut light_counts = LightCounts::default();
        let mut camera_counts = CameraCounts::default();
        let mut visited = vec![false; root.nodes.len()];
        let mut stack: Vec<(usize, Mat4)> =
            roots.iter().rev().map(|&n| (n, Mat4::IDENTITY)).collect();
        let mut skinned = false;
        let mut triangles = 0usize;
        if root.nodes.len() > self.opts.max_nodes {
            return Err(ErrorKind::Scene(format!(
                "{} nodes, more than the limit of {}",
                root.nodes.len(),
                self.opts.max_nodes
            )));
        }
        // Depth-first, in document order of the children.
        while let Some((ni, parent)) = stack.pop() {
            let node = root.nodes.get(ni).ok_or_else(|| {
                ErrorKind::Scene(format!(
                    "node {ni} does not exist (the file has {})",
                    root.nodes.len()
                ))
            })?;
            if std::mem::replace(&mut visited[ni], true) {
                return Err(ErrorKind::Scene(format!(
                    "node {ni} is reached twice (a cycle, or a node with two parents): the node hierarchy must be a tree"
                )));
            }
            let world = parent * local_matrix(node);
            if !world.is_finite() {
                return Err(ErrorKind::Scene(format!(
                    "node {ni} has a non-finite transform"
                )));
            }
            let name = node.name.clone().unwrap_or_else(|| format!("node {ni}"));
            if let Some(mi) = node.mesh.map(|m| m.value()) {
                let mesh = root.meshes.get(mi).ok_or_else(|| {
                    ErrorKind::Scene(format!("node {ni}: mesh {mi} does not exist"))
                })?;
                skinned |= node.skin.is_some();
                for pi in 0..mesh.primitives.len() {
                    let mat = self.material(mesh.primitives[pi].material.map(|m| m.value()))?;
                    let Some((m, verts)) = self.primitive(mi, pi, mat.uv, mat.tangent_set)? else {
                        continue;
                    };
                    // A mirroring transform: bake it into a copy of the mesh
                    // (Mesh::transform flips the winding), so the renderer
                    // sees counter-clockwise fronts and a proper rotation.
                    if scene.objects.len() >= self.opts.max_objects {
                        return Err(ErrorKind::Scene(format!(
                            "node {ni}: more than {} objects (instances of primitives)",
                            self.opts.max_objects
                        )));
                    }
                    triangles = triangles.saturating_add(m.triangle_count());
                    if triangles > self.opts.max_triangles {
                        return Err(ErrorKind::Scene(format!(
                            "node {ni}: the scene has more than {} triangles with its instances",
                            self.opts.max_triangles
                        )));
                    }
                    // Tangents turn with the mesh; a mirror flips the
                    // bitangent's handedness `w`.
                    let (m, verts, transform) = if world.determinant() < 0.0 {
                        self.budget
                            .charge_items(
                                format!("node {ni}: a mirrored copy of mesh {mi}"),
                                m.vertex_count() as u64 + m.indices.len() as u64,
                                48,
                            )
                            .map_err(|e| data(e.to_string()))?;
                        let mut v = (*verts).clone();
                        if let Some(t) = &mut v.tangents {
                            for t in t.iter_mut() {
                                let d = world.transform_vector3(t.truncate());
                                *t = d.extend(-t.w);
                            }
                        }
                        (Arc::new(m.transformed(&world)), Arc::new(v), Mat4::IDENTITY)
                    } else {
                        (m, verts, world)
                    };
                    let label = match (&mesh.name, mesh.primitives.len()) {
                        (Some(n), 1) => format!("{name}/{n}"),
                        (Some(n), _) => format!("{name}/{n}/{pi}"),
                        (None, _) => format!("{name}/mesh {mi}/{pi}"),
                    };
                    let mut object = Object::shared(label, m, mat.materials);
                    object.transform = transform;
                    object.texture = mat.texture.clone();
                    object.double_sided = mat.double_sided;
                    object.alpha_mode = mat.alpha_mode;
                    object.pbr = Some(PbrObject {
                        surface: mat.pbr.clone(),
                        vertices: verts,
                    });
                    scene.add(object);
                }
            }
            if let Some(ci) = node.camera.map(|c| c.value()) {
                match root.cameras.get(ci) {
                    None => self.warnings.push(Warning::MissingCamera {
                        node: ni,
                        camera: ci,
                    }),
                    Some(c) => match (projection(c), camera_view(&world)) {
                        (Ok(p), Some(view)) => {
                            match p {
                                Projection::Orthographic { .. } => camera_counts.orthographic += 1,
                                _ => camera_counts.perspective += 1,
                            }
                            let label = node
                                .name
                                .clone()
                                .or_else(|| c.name.clone())
                                .unwrap_or_else(|| format!("camera {ci}"));
                            cameras.push((
                                label,
                                Camera {
                                    view,
                                    projection: p,
                                },
                            ));
                        }
                        (Err(why), _) => self.warnings.push(Warning::CameraIgnored {
                            camera: ci,
                            node: ni,
                            reason: why.to_string(),
                        }),
                        (_, None) => self.warnings.push(Warning::CameraIgnored {
                            camera: ci,
                            node: ni,
                            reason: "singular transform".into(),
                        }),
                    },
                }
            }
            if let Some(li) = node
                .extensions
                .as_ref()
                .and_then(|e| e.khr_lights_punctual.as_ref())
                .map(|l| l.light.value())
            {
                let light = root
                    .extensions
                    .as_ref()
                    .and_then(|e| e.khr_lights_punctual.as_ref())
                    .and_then(|l| l.lights.get(li));
                match light {
                    None => self.warnings.push(Warning::MissingLight {
                        node: ni,
                        light: li,
                    }),
                    Some(l) => match punctual(l, &world, self.opts.exposure) {
                        Ok((light, kind)) => {
                            match kind {
                                "directional" => light_counts.directional += 1,
                                "point" => light_counts.point += 1,
                                _ => light_counts.spot += 1,
                            }
                            if scene.lights.len() >= self.opts.max_lights {
                                return Err(ErrorKind::Scene(format!(
                                    "node {ni}: more than {} lights",
                                    self.opts.max_lights
                                )));
                            }
                            scene.add_light(light);
                        }
                        Err(why) => self.warnings.push(Warning::LightIgnored {
                            light: li,
                            node: ni,
                            reason: why.to_string(),
                        }),
                    },
                }
            }
            for c in node.children.iter().flatten().rev() {
                stack.push((c.value(), world));
            }
        }
        if skinned {
            self.warnings.push(Warning::SkinsIgnored);
        }
        let textures_ignored = root
            .materials
            .iter()
            .filter(|m| m.normal_texture.is_some() || m.occlusion_texture.is_some())
            .count();
        if textures_ignored > 0 {
            self.warnings.push(Warning::TexturesIgnored {
                materials: textures_ignored,
            });
        }
        let textures_averaged = root
            .materials
            .iter()
            .filter(|m| {
                m.emissive_texture.is_some()
                    || m.pbr_metallic_roughness
                        .metallic_roughness_texture
                        .is_some()
            })
            .count();
        if textures_averaged > 0 {
            self.warnings.push(Warning::TexturesAveraged {
                materials: textures_averaged,
            });
        }
        let transmissive = root
            .materials
            .iter()
            .filter(|m| crate::traced::transmission(m) > 0.0)
            .count();
        if transmissive > 0 {
            self.warnings.push(Warning::TransmissionNotRasterized {
                materials: transmissive,
            });
        }
        let mut used_default_lights = false;
        if scene.lights.is_empty() && self.opts.default_lights {
            let (world, eye) = default_lights();
            scene.lights = world;
            scene.camera_lights = eye;
            used_default_lights = true;
            self.warnings.push(Warning::DefaultLights);
        }
        let default_camera = cameras
            .first()
            .map_or_else(|| framing_camera(scene.bounds()), |(_, c)| *c);
        let used_default_camera = cameras.is_empty();
        let unique_triangles = self
            .prims
            .values()
            .flatten()
            .map(|m| m.0.triangle_count())
            .sum();
        let info = Info {
            file: file.to_owned(),
            generator: root.asset.generator.clone(),
            scene: scene_label,
            scenes: root.scenes.len(),
            meshes: root.meshes.len(),
            primitives: root.meshes.iter().map(|m| m.primitives.len()).sum(),
            objects: scene.objects.len(),
            triangles: scene.triangle_count(),
            unique_triangles,
            nodes: root.nodes.len(),
            materials: root.materials.len(),
            textures: root.textures.len(),
            images: root.images.len(),
            lights: light_counts,
            cameras: camera_counts,
            extensions_used: root.extensions_used.clone(),
            extensions_required: root.extensions_required.clone(),
            default_lights: used_default_lights,
            default_camera: used_default_camera,
            warnings: self.warnings.clone(),
        };
        Ok(Loaded {
            scene,
            cameras,
            default_camera,
            used_default_lights,
            warnings: self.warnings,
            info,
        })
    }
}

fn serde_json_f64(v: &json::Value) -> Option<f64> {
    v.as_f64()
}

fn scene_name(i: usize, s: &json::Scene) -> String {
    match &s.name {
        Some(n) => format!("{i} ({n:?})"),
        None => i.to_string(),
    }
}
