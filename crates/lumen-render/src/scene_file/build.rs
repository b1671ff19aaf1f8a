//! From the deserialized file to lumen's types: every range check, default
//! and conflict of the format, each error pointing at its key.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use lumen_light::{Attenuation, Light, LightModel, Material, Materials, SpecularModel, Spot};
use lumen_math::{Color, Mat4, Mesh, NormalOptions, NormalWeighting, Vec3, Vec4};
use lumen_shade::{AlphaMode, DebugView, Encoding, FlatSource, LightingSpace, Shading, Term};
use toml::Spanned;
use toml::de::DeTable;

use super::locate::{KeyPath, line_col, span_of};
use super::raw::{
    AlphaKind, CullingKind, EncodingKind, MaterialRef, MeshKind, NormalsKind, Preset,
    ProjectionKind, RawCamera, RawFile, RawLight, RawLightModel, RawMaterial, RawObject, RawRender,
    RendererKind, Rows, ShadingKind, Space, SpecularKind, Triple, WeightingKind,
};
use super::{ErrorKind, MAX_TRIANGLES, ModelLoader, SceneFile, SceneFileError};
use crate::{Camera, Culling, MAX_SIZE, Object, Projection, RenderMethod, RenderOptions, Scene};

type R<T> = Result<T, SceneFileError>;

/// The text and its spanned document, to point errors at their keys.
pub(super) struct Ctx<'a, 'i> {
    pub text: &'a str,
    pub doc: &'a Spanned<DeTable<'i>>,
    /// Procedural meshes are counted here before they are built.
    pub budget: &'a lumen_math::budget::Budget,
}

fn root() -> KeyPath {
    KeyPath::root()
}

impl Ctx<'_, '_> {
    /// An error at `path` (its line is that of the key's value, or of the
    /// nearest enclosing table that exists in the text).
    fn err(&self, path: &KeyPath, kind: ErrorKind, message: impl Into<String>) -> SceneFileError {
        let at = span_of(self.doc, path).map(|s| line_col(self.text, s.start));
        SceneFileError {
            kind,
            file: None,
            key: (!path.is_root()).then(|| path.to_string()),
            line: at.map(|(l, _)| l),
            column: at.map(|(_, c)| c),
            message: message.into(),
        }
    }

    fn value_err(&self, path: &KeyPath, message: impl Into<String>) -> SceneFileError {
        self.err(path, ErrorKind::Value, message)
    }

    /// `v` as `f32` when it is finite (also after rounding to `f32`) and
    /// `ok`; otherwise an out-of-range error saying `expected`.
    fn num(&self, path: &KeyPath, v: f64, ok: bool, expected: &str) -> R<f32> {
        let f = v as f32;
        if v.is_finite() && f.is_finite() && ok {
            Ok(f)
        } else {
            Err(self.value_err(path, format!("{v} is out of range: expected {expected}")))
        }
    }

    fn finite(&self, path: &KeyPath, v: f64) -> R<f32> {
        self.num(path, v, true, "a finite number")
    }

    fn vec3(&self, path: &KeyPath, v: [f64; 3]) -> R<Vec3> {
        Ok(Vec3::new(
            self.finite(&path.index(0), v[0])?,
            self.finite(&path.index(1), v[1])?,
            self.finite(&path.index(2), v[2])?,
        ))
    }

    /// A direction or axis, normalised (in `f64`, so that neither a tiny
    /// nor a huge vector under- or overflows); the zero vector is an error.
    fn direction(&self, path: &KeyPath, v: [f64; 3]) -> R<Vec3> {
        self.vec3(path, v)?;
        let d = glam::DVec3::from_array(v);
        let len = d.length();
        if len > 0.0 && len.is_finite() {
            Ok((d / len).as_vec3())
        } else {
            Err(self.value_err(path, "a direction must not be the zero vector"))
        }
    }

    /// A colour: each channel finite and `>= 0` (a single number is a grey).
    fn color(&self, path: &KeyPath, t: &Triple) -> R<Color> {
        let mut c = [0.0f32; 3];
        for (j, (slot, &v)) in c.iter_mut().zip(&t.0).enumerate() {
            *slot = self.num(
                &path.index(j),
                v,
                v >= 0.0,
                "a colour channel >= 0 (linear RGB)",
            )?;
        }
        Ok(Color::new(c[0], c[1], c[2]))
    }

    /// A 4x4 matrix from rows, each element finite.
    fn rows(&self, path: &KeyPath, rows: &Rows) -> R<Mat4> {
        for (r, row) in rows.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                self.finite(&path.index(r).index(c), v)?;
            }
        }
        Ok(crate::mat4_from_rows_f64(*rows))
    }

    /// An integer parameter in `lo..=hi`, or `default` when absent.
    fn int(&self, path: &KeyPath, v: Option<i64>, default: u32, lo: u32, hi: u32) -> R<u32> {
        match v {
            None => Ok(default),
            Some(v) if (i64::from(lo)..=i64::from(hi)).contains(&v) => Ok(v as u32),
            Some(v) => Err(self.value_err(
                path,
                format!("{v} is out of range: expected an integer from {lo} to {hi}"),
            )),
        }
    }

    fn too_many_triangles(&self, path: &KeyPath) -> SceneFileError {
        self.value_err(
            path,
            format!(
                "the scene has more than {MAX_TRIANGLES} triangles with this object (lower its \
                 tessellation)"
            ),
        )
    }

    fn conflict(&self, path: &KeyPath, message: &str) -> SceneFileError {
        self.value_err(path, message)
    }

    pub(super) fn build(
        &self,
        raw: &RawFile,
        base_dir: &Path,
        load_model: ModelLoader<'_>,
    ) -> R<SceneFile> {
        let camera = self.camera(raw.camera.as_ref())?;
        let light_model = self.light_model(raw.light_model.as_ref())?;
        let (mut options, background) = self.render(raw.render.as_ref())?;
        options.light_model = light_model;
        let mut scene = Scene::new();
        scene.background = background;
        for (i, l) in raw.light.iter().enumerate() {
            let (light, space) = self.light(&root().key("light").index(i), l)?;
            match space {
                Space::World => scene.lights.push(light),
                Space::Eye => scene.camera_lights.push(light),
            }
        }
        let mut materials = BTreeMap::new();
        for (name, m) in &raw.materials {
            let ms = self.materials(&root().key("materials").key(name), m)?;
            materials.insert(name.clone(), ms);
        }
        let mut triangles = 0usize;
        for (i, o) in raw.object.iter().enumerate() {
            let path = root().key("object").index(i);
            let objects = self.object(&path, i, o, &materials, base_dir, load_model, triangles)?;
            for obj in objects {
                triangles = triangles.saturating_add(obj.mesh.triangle_count());
                if triangles > MAX_TRIANGLES {
                    return Err(self.too_many_triangles(&path));
                }
                scene.objects.push(obj);
            }
        }
        Ok(SceneFile {
            scene,
            camera,
            options,
        })
    }

    fn camera(&self, c: Option<&RawCamera>) -> R<Camera> {
        let p = root().key("camera");
        let default = RawCamera::default();
        let c = c.unwrap_or(&default);
        let view = if let Some(m) = &c.view_matrix {
            for (k, has) in [
                ("eye", c.eye.is_some()),
                ("target", c.target.is_some()),
                ("up", c.up.is_some()),
            ] {
                if has {
                    return Err(self.conflict(
                        &p.key(k),
                        "`view_matrix` gives the whole view: it cannot be combined with \
                         eye/target/up",
                    ));
                }
            }
            self.rows(&p.key("view_matrix"), m)?
        } else {
            let eye = self.vec3(&p.key("eye"), c.eye.unwrap_or([0.0, 0.0, 5.0]))?;
            let target = self.vec3(&p.key("target"), c.target.unwrap_or([0.0; 3]))?;
            let up = self.direction(&p.key("up"), c.up.unwrap_or([0.0, 1.0, 0.0]))?;
            let fw = (target.as_dvec3() - eye.as_dvec3()).normalize_or_zero();
            if fw == glam::DVec3::ZERO {
                return Err(self.value_err(&p.key("target"), "the target is at the eye"));
            }
            let up_d = up.as_dvec3().normalize_or_zero();
            if fw.cross(up_d).length() < 1e-6 {
                return Err(self.value_err(
                    &p.key("up"),
                    "`up` is parallel to the view direction (target - eye)",
                ));
            }
            crate::look_at(eye, target, up)
        };
        Ok(Camera {
            view,
            projection: self.projection(&p, c)?,
        })
    }

    fn projection(&self, p: &KeyPath, c: &RawCamera) -> R<Projection> {
        if let Some(m) = &c.projection_matrix {
            for (k, has) in [
                ("projection", c.projection.is_some()),
                ("fovy", c.fovy.is_some()),
                ("half_height", c.half_height.is_some()),
                ("aspect", c.aspect.is_some()),
                ("near", c.near.is_some()),
                ("far", c.far.is_some()),
            ] {
                if has {
                    return Err(self.conflict(
                        &p.key(k),
                        &format!(
                            "`projection_matrix` gives the whole projection: it cannot be \
                             combined with `{k}`"
                        ),
                    ));
                }
            }
            return Ok(Projection::Matrix(
                self.rows(&p.key("projection_matrix"), m)?,
            ));
        }
        let kind = c.projection.unwrap_or(if c.half_height.is_some() {
            ProjectionKind::Orthographic
        } else {
            ProjectionKind::Perspective
        });
        let aspect = c
            .aspect
            .map(|a| self.num(&p.key("aspect"), a, a > 0.0, "an aspect ratio > 0"))
            .transpose()?;
        match kind {
            ProjectionKind::Perspective => {
                if c.half_height.is_some() {
                    return Err(self.conflict(
                        &p.key("half_height"),
                        "`half_height` is for an orthographic projection, not a perspective one",
                    ));
                }
                let fovy = c.fovy.unwrap_or(45.0);
                let fovy_deg = self.num(
                    &p.key("fovy"),
                    fovy,
                    fovy > 0.0 && fovy < 180.0,
                    "a field of view between 0 and 180 degrees (exclusive)",
                )?;
                let near = c.near.unwrap_or(0.1);
                let near = self.num(&p.key("near"), near, near > 0.0, "a near plane > 0")?;
                let far = match c.far {
                    Some(f) if f == f64::INFINITY => None,
                    Some(f) => Some(self.num(
                        &p.key("far"),
                        f,
                        f > f64::from(near),
                        "a far plane > near (or inf)",
                    )?),
                    None if f64::from(near) < 100.0 => Some(100.0),
                    None => {
                        return Err(self.value_err(
                            &p.key("near"),
                            "the default far plane is 100: give `far` with a near plane this far",
                        ));
                    }
                };
                Ok(Projection::Perspective {
                    fovy_deg,
                    aspect,
                    near,
                    far,
                })
            }
            ProjectionKind::Orthographic => {
                if c.fovy.is_some() {
                    return Err(self.conflict(
                        &p.key("fovy"),
                        "`fovy` is for a perspective projection, not an orthographic one",
                    ));
                }
                let h = c.half_height.unwrap_or(1.0);
                let half_height =
                    self.num(&p.key("half_height"), h, h > 0.0, "a half height > 0")?;
                let near = self.finite(&p.key("near"), c.near.unwrap_or(0.1))?;
                let f = c.far.unwrap_or(100.0);
                let far = self.num(
                    &p.key("far"),
                    f,
                    f > f64::from(near),
                    "a finite far plane > near",
                )?;
                Ok(Projection::Orthographic {
                    half_height,
                    aspect,
                    near,
                    far,
                })
            }
        }
    }

    fn light(&self, p: &KeyPath, l: &RawLight) -> R<(Light, Space)> {
        let ambient = match &l.ambient {
            Some(t) => self.color(&p.key("ambient"), t)?,
            None => Color::BLACK,
        };
        let either = |own: &Option<Triple>, key: &str| -> R<Color> {
            match (own, &l.color) {
                (Some(t), _) => self.color(&p.key(key), t),
                (None, Some(t)) => self.color(&p.key("color"), t),
                (None, None) => Ok(Color::WHITE),
            }
        };
        let diffuse = either(&l.diffuse, "diffuse")?;
        let specular = either(&l.specular, "specular")?;
        let position = match (&l.position, l.direction) {
            (Some(v), _) => {
                let pp = p.key("position");
                let mut xyzw = [0.0f32, 0.0, 0.0, 1.0];
                if v.len() != 3 && v.len() != 4 {
                    return Err(self.value_err(
                        &pp,
                        format!(
                            "expected [x, y, z] or a homogeneous [x, y, z, w], found {} numbers",
                            v.len()
                        ),
                    ));
                }
                for (j, &x) in v.iter().enumerate() {
                    xyzw[j] = self.finite(&pp.index(j), x)?;
                }
                Vec4::from_array(xyzw)
            }
            (None, Some(d)) => (-self.direction(&p.key("direction"), d)?).extend(0.0),
            (None, None) => {
                return Err(self.value_err(
                    p,
                    "a light needs a `position` ([x, y, z] or [x, y, z, w]) or a `direction` \
                     (a directional light)",
                ));
            }
        };
        let cutoff_key = [
            ("cutoff", l.cutoff.is_some()),
            ("exponent", l.exponent.is_some()),
        ]
        .into_iter()
        .find(|k| k.1)
        .map(|k| k.0);
        let cone_key = [
            ("inner_cone", l.inner_cone.is_some()),
            ("outer_cone", l.outer_cone.is_some()),
        ]
        .into_iter()
        .find(|k| k.1)
        .map(|k| k.0);
        if let (Some(_), Some(k)) = (cutoff_key, cone_key) {
            return Err(self.conflict(
                &p.key(k),
                "a spot is given by cutoff/exponent (OpenGL) or by inner_cone/outer_cone \
                 (glTF), not both",
            ));
        }
        let mut light = Light::from_homogeneous(position, Color::BLACK)
            .with_ambient(ambient)
            .with_diffuse(diffuse)
            .with_specular(specular);
        if light.is_directional() {
            for (k, has) in [
                (cutoff_key.unwrap_or("cutoff"), cutoff_key.is_some()),
                (cone_key.unwrap_or("inner_cone"), cone_key.is_some()),
                ("attenuation", l.attenuation.is_some()),
                ("range", l.range.is_some()),
            ] {
                if has {
                    return Err(self.conflict(
                        &p.key(k),
                        &format!(
                            "`{k}` needs a positional light (a `position` with w != 0); this \
                             light is directional"
                        ),
                    ));
                }
            }
            if l.position.is_some() && l.direction.is_some() {
                return Err(self.conflict(
                    &p.key("direction"),
                    "a directional light is given by `direction` or by a `position` with \
                     w = 0, not both",
                ));
            }
        } else {
            light.spot = self.spot(p, l, cutoff_key.is_some(), cone_key.is_some())?;
            if let Some(a) = l.attenuation {
                let pa = p.key("attenuation");
                let mut k = [0.0f32; 3];
                for (j, (slot, v)) in k.iter_mut().zip(a).enumerate() {
                    *slot = self.num(&pa.index(j), v, v >= 0.0, "a coefficient >= 0")?;
                }
                if k.iter().all(|&x| x == 0.0) {
                    return Err(self.value_err(
                        &pa,
                        "all attenuation coefficients are 0 (the light would be absent)",
                    ));
                }
                light.attenuation = Attenuation::new(k[0], k[1], k[2]);
            }
            if let Some(r) = l.range {
                light.range = Some(self.num(&p.key("range"), r, r > 0.0, "a range > 0")?);
            }
        }
        if let Some(s) = l.intensity {
            let s = self.num(&p.key("intensity"), s, s >= 0.0, "an intensity >= 0")?;
            light = light.scaled(s);
        }
        Ok((light, l.space.unwrap_or(Space::World)))
    }

    fn spot(&self, p: &KeyPath, l: &RawLight, cutoff: bool, cone: bool) -> R<Spot> {
        if !cutoff && !cone {
            if l.direction.is_some() {
                return Err(self.value_err(
                    &p.key("direction"),
                    "the `direction` of a positional light is its spot axis: give `cutoff` \
                     (and `exponent`) or `inner_cone`/`outer_cone` too",
                ));
            }
            return Ok(Spot::None);
        }
        let direction =
            self.direction(&p.key("direction"), l.direction.unwrap_or([0.0, 0.0, -1.0]))?;
        if cutoff {
            let Some(c) = l.cutoff else {
                return Err(self.value_err(
                    &p.key("exponent"),
                    "`exponent` needs a `cutoff` (the spot cone's half-angle in degrees)",
                ));
            };
            let cutoff_deg = self.num(
                &p.key("cutoff"),
                c,
                (0.0..=90.0).contains(&c) || c == 180.0,
                "a cutoff from 0 to 90 degrees, or 180",
            )?;
            let e = l.exponent.unwrap_or(0.0);
            let exponent = self.num(
                &p.key("exponent"),
                e,
                (0.0..=128.0).contains(&e),
                "a spot exponent from 0 to 128",
            )?;
            Ok(Spot::Cutoff {
                direction,
                cutoff_deg,
                exponent,
            })
        } else {
            let o = l.outer_cone.unwrap_or(45.0);
            let outer = self.num(
                &p.key("outer_cone"),
                o,
                o > 0.0 && o <= 90.0,
                "an outer cone angle > 0 and <= 90 degrees",
            )?;
            let i = l.inner_cone.unwrap_or(0.0);
            let inner = self.num(
                &p.key("inner_cone"),
                i,
                i >= 0.0 && i < o,
                "an inner cone angle >= 0 and < outer_cone (degrees)",
            )?;
            Ok(Spot::Cone {
                direction,
                inner_cone_angle: inner.to_radians(),
                outer_cone_angle: outer.to_radians(),
            })
        }
    }

    fn light_model(&self, m: Option<&RawLightModel>) -> R<LightModel> {
        let Some(m) = m else {
            return Ok(LightModel::OPENGL);
        };
        let mut model = match m.preset {
            None | Some(Preset::Opengl) => LightModel::OPENGL,
            Some(Preset::Textbook) => LightModel::TEXTBOOK,
        };
        if let Some(a) = &m.ambient {
            model.ambient = self.color(&root().key("light_model").key("ambient"), a)?;
        }
        if let Some(s) = m.specular {
            model.specular = match s {
                SpecularKind::Phong => SpecularModel::Phong,
                SpecularKind::BlinnPhong => SpecularModel::BlinnPhong,
            };
        }
        for (field, v) in [
            (&mut model.local_viewer, m.local_viewer),
            (&mut model.two_sided, m.two_sided),
            (&mut model.ambient_attenuated, m.ambient_attenuated),
            (&mut model.specular_needs_lit, m.specular_needs_lit),
            (&mut model.shininess_zero_is_one, m.shininess_zero_is_one),
            (&mut model.clamp, m.clamp),
        ] {
            if let Some(v) = v {
                *field = v;
            }
        }
        Ok(model)
    }

    /// One side's material: `base` with the given properties replaced.
    fn material(&self, p: &KeyPath, m: &RawMaterial, base: Material) -> R<Material> {
        let mut out = base;
        if let Some(c) = &m.color {
            let c = self.color(&p.key("color"), c)?;
            out.ambient = c;
            out.diffuse = c;
        }
        for (key, field, v) in [
            ("ambient", &mut out.ambient, &m.ambient),
            ("diffuse", &mut out.diffuse, &m.diffuse),
            ("specular", &mut out.specular, &m.specular),
            ("emission", &mut out.emission, &m.emission),
        ] {
            if let Some(t) = v {
                *field = self.color(&p.key(key), t)?;
            }
        }
        if let Some(s) = m.shininess {
            out.shininess = self.num(
                &p.key("shininess"),
                s,
                (0.0..=128.0).contains(&s),
                "a shininess from 0 to 128",
            )?;
        }
        if let Some(a) = m.alpha {
            out.alpha = self.num(
                &p.key("alpha"),
                a,
                (0.0..=1.0).contains(&a),
                "an alpha from 0 to 1",
            )?;
        }
        if let Some(t) = &m.mirror {
            out.mirror = self.color(&p.key("mirror"), t)?;
        }
        if let Some(t) = m.transmission {
            let ok = (0.0..=1.0).contains(&t);
            out.transmission = self.num(&p.key("transmission"), t, ok, "a weight from 0 to 1")?;
        }
        if let Some(n) = m.ior {
            let ok = (1.0..=10.0).contains(&n);
            out.ior = self.num(&p.key("ior"), n, ok, "an index of refraction from 1 to 10")?;
        }
        if let Some(t) = &m.absorption {
            out.absorption = self.color(&p.key("absorption"), t)?.clamp01();
        }
        if let Some(d) = m.absorption_distance {
            let ok = d > 0.0;
            out.absorption_distance =
                self.num(&p.key("absorption_distance"), d, ok, "a distance > 0")?;
        }
        Ok(out)
    }

    /// Front and back: the back starts as a copy of the front.
    fn materials(&self, p: &KeyPath, m: &RawMaterial) -> R<Materials> {
        let front = self.material(p, m, Material::GL_DEFAULT)?;
        let back = match &m.back {
            None => front,
            Some(b) => {
                let pb = p.key("back");
                if b.back.is_some() {
                    return Err(
                        self.value_err(&pb.key("back"), "a back material has no back of its own")
                    );
                }
                self.material(&pb, b, front)?
            }
        };
        Ok(Materials { front, back })
    }

    #[allow(clippy::too_many_arguments)]
    fn object(
        &self,
        p: &KeyPath,
        index: usize,
        o: &RawObject,
        materials: &BTreeMap<String, Materials>,
        base_dir: &Path,
        load_model: ModelLoader<'_>,
        triangles_so_far: usize,
    ) -> R<Vec<Object>> {
        let transform = self.transform(p, o)?;
        let material = match &o.material {
            None => None,
            Some(MaterialRef::Named(n)) => match materials.get(n) {
                Some(m) => Some(*m),
                None => {
                    let known: Vec<&str> = materials.keys().map(String::as_str).collect();
                    let hint = if known.is_empty() {
                        "no [materials.NAME] tables are defined".to_owned()
                    } else {
                        format!("defined: {}", known.join(", "))
                    };
                    return Err(self.value_err(
                        &p.key("material"),
                        format!("no material named \"{n}\" ({hint})"),
                    ));
                }
            },
            Some(MaterialRef::Inline(m)) => Some(self.materials(&p.key("material"), m)?),
        };
        let normals = self.normals(p, o)?;
        let alpha_mode = self.alpha_mode(p, o)?;
        let params = [
            ("slices", o.slices.is_some()),
            ("stacks", o.stacks.is_some()),
            ("level", o.level.is_some()),
            ("n", o.n.is_some()),
            ("size", o.size.is_some()),
            ("radius", o.radius.is_some()),
            ("major_segments", o.major_segments.is_some()),
            ("minor_segments", o.minor_segments.is_some()),
            ("major_radius", o.major_radius.is_some()),
            ("minor_radius", o.minor_radius.is_some()),
        ];
        match (o.mesh, &o.file) {
            (Some(_), Some(_)) => Err(self.conflict(
                &p.key("file"),
                "an object is a procedural `mesh` or a model `file`, not both",
            )),
            (None, None) => Err(self.value_err(
                p,
                "an object needs `mesh = \"sphere\"` (or icosphere, plane, cube, cylinder, \
                 torus) or `file = \"model.glb\"`",
            )),
            (Some(kind), None) => {
                let allowed: &[&str] = match kind {
                    MeshKind::Sphere => &["slices", "stacks", "radius"],
                    MeshKind::Icosphere => &["level", "radius"],
                    MeshKind::Plane => &["n", "size"],
                    MeshKind::Cube => &[],
                    MeshKind::Cylinder => &["slices"],
                    MeshKind::Torus => &[
                        "major_segments",
                        "minor_segments",
                        "major_radius",
                        "minor_radius",
                    ],
                };
                let name = mesh_name(kind);
                for (k, has) in params {
                    if has && !allowed.contains(&k) {
                        let takes = if allowed.is_empty() {
                            "it takes no parameters".to_owned()
                        } else {
                            format!("its parameters: {}", allowed.join(", "))
                        };
                        return Err(self.value_err(
                            &p.key(k),
                            format!("`{k}` does not apply to mesh = \"{name}\" ({takes})"),
                        ));
                    }
                }
                let mut mesh = self.mesh(p, kind, o, triangles_so_far)?;
                normals.apply(&mut mesh);
                let mut obj = Object::new(
                    o.name
                        .clone()
                        .unwrap_or_else(|| format!("object[{index}] ({name})")),
                    mesh,
                    material.unwrap_or_default(),
                );
                obj.transform = transform;
                obj.double_sided = o.double_sided.unwrap_or(true);
                obj.alpha_mode = alpha_mode.unwrap_or(AlphaMode::Opaque);
                Ok(vec![obj])
            }
            (None, Some(file)) => {
                for (k, has) in params {
                    if has {
                        return Err(self.value_err(
                            &p.key(k),
                            format!("`{k}` is a procedural mesh parameter; it does not apply to a model file"),
                        ));
                    }
                }
                let pf = p.key("file");
                if file.is_empty() {
                    return Err(self.value_err(&pf, "the file name is empty"));
                }
                let path = base_dir.join(file);
                let loaded = load_model(&path).map_err(|e| {
                    self.err(
                        &pf,
                        ErrorKind::Model,
                        format!("cannot load \"{}\": {e}", path.display()),
                    )
                })?;
                Ok(loaded
                    .into_iter()
                    .map(|mut obj| {
                        obj.transform = transform * obj.transform;
                        if let Some(m) = material {
                            obj.materials = m;
                        }
                        if let Some(d) = o.double_sided {
                            obj.double_sided = d;
                        }
                        if let Some(a) = alpha_mode {
                            obj.alpha_mode = a;
                        }
                        if normals.kind != NormalsKind::Smooth || obj.mesh.normals.is_none() {
                            normals.apply(Arc::make_mut(&mut obj.mesh));
                        }
                        if let Some(n) = &o.name {
                            obj.name = format!("{n}/{}", obj.name);
                        }
                        obj
                    })
                    .collect())
            }
        }
    }

    /// The procedural mesh, refused before it is built when it would take
    /// the scene past [`MAX_TRIANGLES`] (the triangle counts of the format's
    /// documentation, as lumen-math builds them).
    fn mesh(&self, p: &KeyPath, kind: MeshKind, o: &RawObject, so_far: usize) -> R<Mesh> {
        let radius = |this: &Self, key: &str, v: Option<f64>, default: f64| -> R<f32> {
            let v = v.unwrap_or(default);
            this.num(&p.key(key), v, v > 0.0, &format!("a {key} > 0"))
        };
        let budget = |count: u64| -> R<()> {
            if (so_far as u64).saturating_add(count) > MAX_TRIANGLES as u64 {
                return Err(self.too_many_triangles(p));
            }
            self.budget
                .charge_items(
                    format!("a procedural mesh of {count} triangles"),
                    count,
                    super::MESH_BYTES_PER_TRIANGLE,
                )
                .map_err(|e| self.value_err(p, e.to_string()))
        };
        Ok(match kind {
            MeshKind::Sphere => {
                let slices = self.int(&p.key("slices"), o.slices, 32, 3, 1024)?;
                let stacks = self.int(&p.key("stacks"), o.stacks, 16, 2, 1024)?;
                let r = radius(self, "radius", o.radius, 1.0)?;
                budget(u64::from(slices) * (2 * u64::from(stacks) - 2))?;
                lumen_math::uv_sphere_with_radius(slices, stacks, r)
            }
            MeshKind::Icosphere => {
                let level = self.int(&p.key("level"), o.level, 3, 0, 7)?;
                let r = radius(self, "radius", o.radius, 1.0)?;
                budget(20 * 4u64.pow(level))?;
                lumen_math::icosphere_with_radius(level, r)
            }
            MeshKind::Plane => {
                let n = self.int(&p.key("n"), o.n, 1, 1, 1024)?;
                let size = radius(self, "size", o.size, 2.0)?;
                budget(2 * u64::from(n) * u64::from(n))?;
                lumen_math::plane_grid(n, size)
            }
            MeshKind::Cube => {
                budget(12)?;
                lumen_math::cube()
            }
            MeshKind::Cylinder => {
                let slices = self.int(&p.key("slices"), o.slices, 32, 3, 65536)?;
                budget(4 * u64::from(slices))?;
                lumen_math::cylinder(slices)
            }
            MeshKind::Torus => {
                let big = self.int(&p.key("major_segments"), o.major_segments, 48, 3, 1024)?;
                let small = self.int(&p.key("minor_segments"), o.minor_segments, 24, 3, 1024)?;
                let rr = radius(self, "major_radius", o.major_radius, 1.0)?;
                let r = radius(self, "minor_radius", o.minor_radius, 0.25)?;
                budget(2 * u64::from(big) * u64::from(small))?;
                lumen_math::torus(big, small, rr, r)
            }
        })
    }

    /// `translate`, `rotate` or `euler`, `scale` (as `T R S`), or `matrix`.
    fn transform(&self, p: &KeyPath, o: &RawObject) -> R<Mat4> {
        if let Some(m) = &o.matrix {
            for (k, has) in [
                ("translate", o.translate.is_some()),
                ("rotate", o.rotate.is_some()),
                ("euler", o.euler.is_some()),
                ("scale", o.scale.is_some()),
            ] {
                if has {
                    return Err(self.conflict(
                        &p.key(k),
                        &format!(
                            "`matrix` gives the whole transform: it cannot be combined with `{k}`"
                        ),
                    ));
                }
            }
            return self.rows(&p.key("matrix"), m);
        }
        if o.rotate.is_some() && o.euler.is_some() {
            return Err(self.conflict(
                &p.key("euler"),
                "give `rotate` (an axis and an angle) or `euler`, not both",
            ));
        }
        let t = match o.translate {
            Some(v) => Mat4::from_translation(self.vec3(&p.key("translate"), v)?),
            None => Mat4::IDENTITY,
        };
        let r = if let Some(rot) = &o.rotate {
            let pr = p.key("rotate");
            let axis = self.direction(&pr.key("axis"), rot.axis)?;
            let angle = self.finite(&pr.key("angle"), rot.angle)?;
            Mat4::from_axis_angle(axis, angle.to_radians())
        } else if let Some(e) = o.euler {
            let a = self.vec3(&p.key("euler"), e)?;
            Mat4::from_rotation_z(a.z.to_radians())
                * Mat4::from_rotation_y(a.y.to_radians())
                * Mat4::from_rotation_x(a.x.to_radians())
        } else {
            Mat4::IDENTITY
        };
        let s = match &o.scale {
            Some(t) => {
                let ps = p.key("scale");
                let mut k = [1.0f32; 3];
                for (j, (slot, &v)) in k.iter_mut().zip(&t.0).enumerate() {
                    *slot = self.num(&ps.index(j), v, v != 0.0, "a non-zero scale factor")?;
                }
                Mat4::from_scale(Vec3::from_array(k))
            }
            None => Mat4::IDENTITY,
        };
        Ok(t * r * s)
    }

    fn normals(&self, p: &KeyPath, o: &RawObject) -> R<Normals> {
        let kind = o.normals.unwrap_or(NormalsKind::Smooth);
        if kind != NormalsKind::Averaged {
            for (k, has) in [
                ("weighting", o.weighting.is_some()),
                ("crease_angle", o.crease_angle.is_some()),
            ] {
                if has {
                    return Err(self.value_err(
                        &p.key(k),
                        format!("`{k}` applies only to normals = \"averaged\""),
                    ));
                }
            }
        }
        let crease = o
            .crease_angle
            .map(|a| {
                self.num(
                    &p.key("crease_angle"),
                    a,
                    (0.0..=180.0).contains(&a),
                    "a crease angle from 0 to 180 degrees",
                )
            })
            .transpose()?;
        Ok(Normals {
            kind,
            weighting: match o.weighting.unwrap_or(WeightingKind::Uniform) {
                WeightingKind::Uniform => NormalWeighting::Uniform,
                WeightingKind::Area => NormalWeighting::Area,
                WeightingKind::Angle => NormalWeighting::Angle,
            },
            crease_angle: crease.map(f32::to_radians),
        })
    }

    fn alpha_mode(&self, p: &KeyPath, o: &RawObject) -> R<Option<AlphaMode>> {
        if o.alpha_cutoff.is_some() && o.alpha_mode != Some(AlphaKind::Mask) {
            return Err(self.value_err(
                &p.key("alpha_cutoff"),
                "`alpha_cutoff` applies only to alpha_mode = \"mask\"",
            ));
        }
        Ok(match o.alpha_mode {
            None => None,
            Some(AlphaKind::Opaque) => Some(AlphaMode::Opaque),
            Some(AlphaKind::Blend) => Some(AlphaMode::Blend),
            Some(AlphaKind::Mask) => {
                let c = o.alpha_cutoff.unwrap_or(0.5);
                Some(AlphaMode::Mask(self.num(
                    &p.key("alpha_cutoff"),
                    c,
                    (0.0..=1.0).contains(&c),
                    "an alpha cutoff from 0 to 1",
                )?))
            }
        })
    }

    fn render(&self, r: Option<&RawRender>) -> R<(RenderOptions, Color)> {
        let p = root().key("render");
        let mut options = RenderOptions::default();
        let Some(r) = r else {
            return Ok((options, Color::BLACK));
        };
        if let Some([w, h]) = r.size {
            let ps = p.key("size");
            let hi = MAX_SIZE;
            options.width = self.int(&ps.index(0), Some(w), 1, 1, hi)?;
            options.height = self.int(&ps.index(1), Some(h), 1, 1, hi)?;
        }
        if let Some(s) = r.shading {
            options.shading = shading(s);
        }
        if let Some(e) = r.encoding {
            options.encoding = match e {
                EncodingKind::Linear => Encoding::Linear,
                EncodingKind::Srgb => Encoding::Srgb,
            };
        }
        options.ssaa = self.int(&p.key("ssaa"), r.ssaa, 1, 1, 4)?;
        if let Some(c) = r.culling {
            options.culling = match c {
                CullingKind::PerObject => Culling::PerObject,
                CullingKind::None => Culling::None,
                CullingKind::Back => Culling::Back,
                CullingKind::Front => Culling::Front,
            };
        }
        if let Some(s) = r.lighting_space {
            options.lighting_space = match s {
                Space::Eye => LightingSpace::Eye,
                Space::World => LightingSpace::World,
            };
        }
        if let Some(k) = r.renderer {
            options.renderer = match k {
                RendererKind::Raster => RenderMethod::Raster,
                RendererKind::Trace => RenderMethod::Trace,
            };
        }
        options.depth = self.int(&p.key("depth"), r.depth, options.depth, 0, crate::MAX_DEPTH)?;
        if let Some(s) = r.shadows {
            options.shadows = s;
        }
        self.pbr_render_keys(r, &p, &mut options)?;
        let background = match &r.background {
            Some(t) => self.color(&p.key("background"), t)?,
            None => Color::BLACK,
        };
        Ok((options, background))
    }
}

impl Ctx<'_, '_> {
    /// `[render]`'s `material_model`, `exposure` (stops, -64 to 64) and
    /// `tonemap` keys (defaults: phong, 0, none).
    fn pbr_render_keys(&self, r: &RawRender, p: &KeyPath, o: &mut RenderOptions) -> R<()> {
        use super::raw::{MaterialModelKind, ToneMapKind};
        use lumen_shade::ToneMap;
        if let Some(m) = r.material_model {
            o.material_model = match m {
                MaterialModelKind::Phong => crate::MaterialModel::Phong,
                MaterialModelKind::Pbr => crate::MaterialModel::Pbr,
            };
        }
        if let Some(ev) = r.exposure {
            let ok = (-64.0..=64.0).contains(&ev);
            o.exposure.ev = self.num(&p.key("exposure"), ev, ok, "stops from -64 to 64")?;
        }
        if let Some(t) = r.tonemap {
            o.exposure.tonemap = match t {
                ToneMapKind::None => ToneMap::None,
                ToneMapKind::PbrNeutral => ToneMap::PbrNeutral,
                ToneMapKind::Aces => ToneMap::Aces,
            };
        }
        Ok(())
    }
}

/// How an object's normals are made (`normals = ...`).
#[derive(Clone, Copy, Debug)]
struct Normals {
    kind: NormalsKind,
    weighting: NormalWeighting,
    crease_angle: Option<f32>,
}

impl Normals {
    /// `smooth`: the mesh's own normals (area-weighted vertex normals when it
    /// has none); `flat`: every triangle its face normal; `averaged`: vertex
    /// normals averaged from the faces around each position (welded within
    /// `1e-5` of the mesh's size), with the chosen weighting and crease
    /// angle.
    fn apply(&self, mesh: &mut Mesh) {
        match self.kind {
            NormalsKind::Smooth => {
                if mesh.normals.is_none() {
                    mesh.compute_vertex_normals(NormalWeighting::Area);
                }
            }
            NormalsKind::Flat => *mesh = mesh.flat_shaded(),
            NormalsKind::Averaged => {
                let extent = mesh.bounds().map_or(1.0, |b| b.size().length());
                let eps = 1e-5
                    * if extent > 0.0 && extent.is_finite() {
                        extent
                    } else {
                        1.0
                    };
                let mut normals = NormalOptions::new(self.weighting);
                normals.weld_epsilon = Some(eps);
                normals.crease_angle = self.crease_angle;
                mesh.compute_normals(&normals);
            }
        }
    }
}

fn mesh_name(kind: MeshKind) -> &'static str {
    match kind {
        MeshKind::Sphere => "sphere",
        MeshKind::Icosphere => "icosphere",
        MeshKind::Plane => "plane",
        MeshKind::Cube => "cube",
        MeshKind::Cylinder => "cylinder",
        MeshKind::Torus => "torus",
    }
}

fn shading(s: ShadingKind) -> Shading {
    match s {
        ShadingKind::Flat => Shading::Flat(FlatSource::Centroid),
        ShadingKind::FlatProvoking => Shading::Flat(FlatSource::LastVertex),
        ShadingKind::FlatFirst => Shading::Flat(FlatSource::FirstVertex),
        ShadingKind::Gouraud => Shading::Gouraud,
        ShadingKind::Phong => Shading::Phong,
        ShadingKind::Normals => Shading::Debug(DebugView::Normals),
        ShadingKind::Depth => Shading::Debug(DebugView::Depth),
        ShadingKind::Ambient => Shading::Debug(DebugView::Term(Term::Ambient)),
        ShadingKind::Diffuse => Shading::Debug(DebugView::Term(Term::Diffuse)),
        ShadingKind::Specular => Shading::Debug(DebugView::Term(Term::Specular)),
        ShadingKind::Emission => Shading::Debug(DebugView::Term(Term::Emission)),
    }
}
