//! [`Warning`]: what the loader ignored or replaced, as a typed list (each
//! prints as one line).

use std::fmt;

use lumen_render::MaterialModel;

/// Something the loader ignored or replaced. The file still loads; the
/// `lumen` command prints each warning as one line (its `Display`).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Warning {
    /// An extension the file uses (but does not require) that lumen does
    /// not implement.
    UnsupportedExtension(String),
    /// A material's `KHR_texture_transform` is not finite; the texture is
    /// used untransformed.
    TextureTransformNotFinite {
        /// The material's index.
        material: usize,
    },
    /// A primitive's morph targets are ignored (the base shape is drawn).
    MorphTargetsIgnored {
        /// The mesh's index.
        mesh: usize,
        /// The primitive's index in the mesh.
        primitive: usize,
    },
    /// A primitive of points or lines is skipped (lumen draws triangles).
    NotTriangles {
        /// The mesh's index.
        mesh: usize,
        /// The primitive's index in the mesh.
        primitive: usize,
        /// The primitive's mode, as the `gltf` crate names it (`Points`,
        /// `Lines`, `LineLoop`, `LineStrip`).
        mode: String,
    },
    /// A primitive without a `POSITION` attribute is skipped.
    NoPositions {
        /// The mesh's index.
        mesh: usize,
        /// The primitive's index in the mesh.
        primitive: usize,
    },
    /// A triangle list's index count is not a multiple of 3; the last
    /// `count % 3` indices are ignored.
    IndicesNotMultipleOfThree {
        /// The mesh's index.
        mesh: usize,
        /// The primitive's index in the mesh.
        primitive: usize,
        /// The number of indices.
        count: usize,
    },
    /// The file has no scenes: every root node is drawn.
    NoScenes,
    /// A node refers to a camera that does not exist.
    MissingCamera {
        /// The node's index.
        node: usize,
        /// The camera index it names.
        camera: usize,
    },
    /// A camera is ignored (an invalid projection, a singular transform).
    CameraIgnored {
        /// The camera's index.
        camera: usize,
        /// The node's index.
        node: usize,
        /// Why.
        reason: String,
    },
    /// A node refers to a `KHR_lights_punctual` light that does not exist.
    MissingLight {
        /// The node's index.
        node: usize,
        /// The light index it names.
        light: usize,
    },
    /// A light is ignored (an unknown type, non-finite values).
    LightIgnored {
        /// The light's index.
        light: usize,
        /// The node's index.
        node: usize,
        /// Why.
        reason: String,
    },
    /// Skins are ignored: skinned meshes are drawn in their bind pose.
    SkinsIgnored,
    /// Normal and occlusion textures are ignored by the Phong mapping
    /// (`MaterialModel::Phong`; the metallic-roughness model applies them:
    /// see [`Warning::material_model`]).
    TexturesIgnored {
        /// How many materials have them.
        materials: usize,
    },
    /// Emissive and metallic-roughness textures are replaced by their mean
    /// texel in the Phong mapping (`MaterialModel::Phong`; the
    /// metallic-roughness model samples them per pixel).
    TexturesAveraged {
        /// How many materials have them.
        materials: usize,
    },
    /// Materials with `KHR_materials_transmission` (a factor above 0): the
    /// rasterizer draws them opaque (the traced renderer refracts through
    /// them, see the crate docs).
    TransmissionNotRasterized {
        /// How many materials have it.
        materials: usize,
    },
    /// The scene has no lights: the default rig ([`crate::default_lights`])
    /// is used.
    DefaultLights,
    /// A texture names a `TEXCOORD_n` set other than 0 and 1; set 0 is used.
    TexCoordSetUnsupported {
        /// What uses the texture (material and slot).
        texture: String,
        /// The set it names.
        set: u32,
    },
}

impl Warning {
    /// The material model this warning is about: `Some(model)` when it
    /// holds only for images drawn with `model` (what the Phong mapping
    /// does with textures it cannot apply per pixel), `None` when it holds
    /// whatever the model. A caller that knows the model shows only the
    /// warnings that apply.
    ///
    /// ```
    /// use lumen_gltf::Warning;
    /// use lumen_render::MaterialModel;
    ///
    /// let w = Warning::TexturesIgnored { materials: 2 };
    /// assert_eq!(w.material_model(), Some(MaterialModel::Phong));
    /// assert!(w.to_string().contains("Phong material model"));
    /// assert_eq!(Warning::SkinsIgnored.material_model(), None);
    /// ```
    #[must_use]
    pub fn material_model(&self) -> Option<MaterialModel> {
        match self {
            Warning::TexturesIgnored { .. } | Warning::TexturesAveraged { .. } => {
                Some(MaterialModel::Phong)
            }
            _ => None,
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::TexCoordSetUnsupported { texture, set } => write!(
                f,
                "{texture}: TEXCOORD_{set} is not supported (sets 0 and 1 are); set 0 used"
            ),
            Warning::UnsupportedExtension(ext) => {
                write!(
                    f,
                    "extension {ext} is not implemented by lumen and is ignored"
                )
            }
            Warning::TextureTransformNotFinite { material } => {
                write!(
                    f,
                    "material {material}: non-finite KHR_texture_transform ignored"
                )
            }
            Warning::MorphTargetsIgnored { mesh, primitive } => write!(
                f,
                "mesh {mesh} primitive {primitive}: morph targets ignored (the base shape is drawn)"
            ),
            Warning::NotTriangles {
                mesh,
                primitive,
                mode,
            } => write!(
                f,
                "mesh {mesh} primitive {primitive}: {mode} skipped (lumen draws triangles only)"
            ),
            Warning::NoPositions { mesh, primitive } => write!(
                f,
                "mesh {mesh} primitive {primitive}: no POSITION attribute, skipped"
            ),
            Warning::IndicesNotMultipleOfThree {
                mesh,
                primitive,
                count,
            } => write!(
                f,
                "mesh {mesh} primitive {primitive}: {count} indices, not a multiple of 3; the last {} ignored",
                count % 3
            ),
            Warning::NoScenes => write!(f, "the file has no scenes; drawing every root node"),
            Warning::MissingCamera { node, camera } => {
                write!(f, "node {node}: camera {camera} does not exist, ignored")
            }
            Warning::CameraIgnored {
                camera,
                node,
                reason,
            } => write!(f, "camera {camera} (node {node}) ignored: {reason}"),
            Warning::MissingLight { node, light } => {
                write!(f, "node {node}: light {light} does not exist, ignored")
            }
            Warning::LightIgnored {
                light,
                node,
                reason,
            } => write!(f, "light {light} (node {node}) ignored: {reason}"),
            Warning::SkinsIgnored => write!(
                f,
                "skins are ignored: skinned meshes are drawn in their bind pose"
            ),
            Warning::TexturesIgnored { materials } => write!(
                f,
                "{materials} material(s) have normal or occlusion textures, which the Phong material model ignores (the default metallic-roughness model applies them)"
            ),
            Warning::TexturesAveraged { materials } => write!(
                f,
                "{materials} material(s) have emissive or metallic-roughness textures: the Phong material model uses each texture's mean texel as a constant factor (the default metallic-roughness model samples them per pixel)"
            ),
            Warning::TransmissionNotRasterized { materials } => write!(
                f,
                "{materials} material(s) use KHR_materials_transmission: the rasterizer draws them opaque, without what shows through them (`--renderer trace` refracts through them)"
            ),
            Warning::DefaultLights => write!(
                f,
                "no lights in the scene: using lumen's default rig (a headlight and a key light)"
            ),
        }
    }
}
