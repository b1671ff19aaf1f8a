//! The scene file as TOML says it: serde structs that mirror the format,
//! before validation (every number as written, every key optional).

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

/// A 4x4 matrix written as four rows.
pub(super) type Rows = [[f64; 4]; 4];

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub camera: Option<RawCamera>,
    #[serde(default)]
    pub light: Vec<RawLight>,
    pub light_model: Option<RawLightModel>,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub object: Vec<RawObject>,
    pub render: Option<RawRender>,
}

/// `[camera]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    pub eye: Option<[f64; 3]>,
    pub target: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    pub view_matrix: Option<Rows>,
    pub projection: Option<ProjectionKind>,
    pub fovy: Option<f64>,
    pub half_height: Option<f64>,
    pub aspect: Option<f64>,
    pub near: Option<f64>,
    pub far: Option<f64>,
    pub projection_matrix: Option<Rows>,
}

/// `projection = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum ProjectionKind {
    Perspective,
    Orthographic,
}

/// One `[[light]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLight {
    pub position: Option<Vec<f64>>,
    pub direction: Option<[f64; 3]>,
    pub color: Option<Triple>,
    pub ambient: Option<Triple>,
    pub diffuse: Option<Triple>,
    pub specular: Option<Triple>,
    pub intensity: Option<f64>,
    pub cutoff: Option<f64>,
    pub exponent: Option<f64>,
    pub inner_cone: Option<f64>,
    pub outer_cone: Option<f64>,
    pub attenuation: Option<[f64; 3]>,
    pub range: Option<f64>,
    pub space: Option<Space>,
}

/// `space = "..."` of a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum Space {
    World,
    Eye,
}

/// `[light_model]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLightModel {
    pub preset: Option<Preset>,
    pub ambient: Option<Triple>,
    pub local_viewer: Option<bool>,
    pub two_sided: Option<bool>,
    pub specular: Option<SpecularKind>,
    pub ambient_attenuated: Option<bool>,
    pub specular_needs_lit: Option<bool>,
    pub shininess_zero_is_one: Option<bool>,
    pub clamp: Option<bool>,
}

/// `preset = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum Preset {
    Opengl,
    Textbook,
}

/// `specular = "..."` of the light model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum SpecularKind {
    Phong,
    BlinnPhong,
}

/// `[materials.NAME]`, an inline `material = { ... }`, or a `back = { ... }`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMaterial {
    pub color: Option<Triple>,
    pub ambient: Option<Triple>,
    pub diffuse: Option<Triple>,
    pub specular: Option<Triple>,
    pub emission: Option<Triple>,
    pub shininess: Option<f64>,
    pub alpha: Option<f64>,
    // The traced renderer's keys (see docs/scene-format.md).
    pub mirror: Option<Triple>,
    pub transmission: Option<f64>,
    pub ior: Option<f64>,
    pub absorption: Option<Triple>,
    pub absorption_distance: Option<f64>,
    pub back: Option<Box<RawMaterial>>,
}

/// One `[[object]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObject {
    pub name: Option<String>,
    pub mesh: Option<MeshKind>,
    pub file: Option<String>,
    pub slices: Option<i64>,
    pub stacks: Option<i64>,
    pub level: Option<i64>,
    pub n: Option<i64>,
    pub size: Option<f64>,
    pub radius: Option<f64>,
    pub major_segments: Option<i64>,
    pub minor_segments: Option<i64>,
    pub major_radius: Option<f64>,
    pub minor_radius: Option<f64>,
    pub translate: Option<[f64; 3]>,
    pub rotate: Option<RawRotate>,
    pub euler: Option<[f64; 3]>,
    pub scale: Option<Triple>,
    pub matrix: Option<Rows>,
    pub material: Option<MaterialRef>,
    pub double_sided: Option<bool>,
    pub normals: Option<NormalsKind>,
    pub weighting: Option<WeightingKind>,
    pub crease_angle: Option<f64>,
    pub alpha_mode: Option<AlphaKind>,
    pub alpha_cutoff: Option<f64>,
}

/// `mesh = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum MeshKind {
    Sphere,
    Icosphere,
    Plane,
    Cube,
    Cylinder,
    Torus,
}

/// `rotate = { axis = [...], angle = ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRotate {
    pub axis: [f64; 3],
    pub angle: f64,
}

/// `normals = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum NormalsKind {
    Smooth,
    Flat,
    Averaged,
}

/// `weighting = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum WeightingKind {
    Uniform,
    Area,
    Angle,
}

/// `alpha_mode = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum AlphaKind {
    Opaque,
    Mask,
    Blend,
}

/// `[render]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRender {
    pub size: Option<[i64; 2]>,
    pub shading: Option<ShadingKind>,
    pub encoding: Option<EncodingKind>,
    pub ssaa: Option<i64>,
    pub background: Option<Triple>,
    pub culling: Option<CullingKind>,
    pub lighting_space: Option<Space>,
    pub renderer: Option<RendererKind>,
    pub depth: Option<i64>,
    pub shadows: Option<bool>,
    pub material_model: Option<MaterialModelKind>,
    pub exposure: Option<f64>,
    pub tonemap: Option<ToneMapKind>,
}

/// `renderer = "..."` of `[render]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum RendererKind {
    Raster,
    Trace,
}

/// `material_model = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum MaterialModelKind {
    Phong,
    Pbr,
}

/// `tonemap = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum ToneMapKind {
    None,
    PbrNeutral,
    Aces,
}

/// `shading = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum ShadingKind {
    Flat,
    FlatProvoking,
    FlatFirst,
    Gouraud,
    Phong,
    Normals,
    Depth,
    Ambient,
    Diffuse,
    Specular,
    Emission,
}

/// `encoding = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum EncodingKind {
    Linear,
    Srgb,
}

/// `culling = "..."`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(super) enum CullingKind {
    PerObject,
    None,
    Back,
    Front,
}

/// Three numbers, written either as one number (all three equal: a grey,
/// a uniform scale) or as an array of three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Triple(pub [f64; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(TripleVisitor)
    }
}

struct TripleVisitor;

impl<'de> Visitor<'de> for TripleVisitor {
    type Value = Triple;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number or an array of three numbers")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Triple, E> {
        Ok(Triple([v; 3]))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Triple, E> {
        Ok(Triple([v as f64; 3]))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Triple, E> {
        Ok(Triple([v as f64; 3]))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Triple, A::Error> {
        let mut out = [0.0; 3];
        for (i, slot) in out.iter_mut().enumerate() {
            match seq.next_element::<f64>()? {
                Some(v) => *slot = v,
                None => return Err(de::Error::invalid_length(i, &self)),
            }
        }
        let mut extra = 0usize;
        while seq.next_element::<de::IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(de::Error::invalid_length(3 + extra, &self));
        }
        Ok(Triple(out))
    }
}

/// `material = "name"` or `material = { ... }`.
#[derive(Debug)]
pub(super) enum MaterialRef {
    Named(String),
    Inline(Box<RawMaterial>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(MaterialRefVisitor)
    }
}

struct MaterialRefVisitor;

impl<'de> Visitor<'de> for MaterialRefVisitor {
    type Value = MaterialRef;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a material name or a table of material properties")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialRef, E> {
        Ok(MaterialRef::Named(v.to_owned()))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialRef, A::Error> {
        RawMaterial::deserialize(de::value::MapAccessDeserializer::new(map))
            .map(|m| MaterialRef::Inline(Box::new(m)))
    }
}
