//! From parsed parts to a lumen scene: checked meshes, normals where the
//! file has none, objects, the default rig and a framing camera (the same
//! ones as for glTF: [`lumen_render::default_lights`],
//! [`lumen_render::framing_camera`]).

use std::fmt;
use std::sync::Arc;

use lumen_light::{Material, Materials};
use lumen_math::budget::Budget;
use lumen_math::{Mesh, NormalOptions, NormalWeighting};
use lumen_render::shade::{AlphaMode, Texture};
use lumen_render::{Object, Scene};

use crate::error::{Problem, Result};
use crate::{Format, LoadOptions, Loaded};

/// One mesh of the file with its material.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    pub name: String,
    pub mesh: Mesh,
    pub material: Material,
    pub texture: Option<Arc<Texture>>,
}

impl Part {
    pub fn new(name: impl Into<String>, mesh: Mesh, material: Material) -> Self {
        Self {
            name: name.into(),
            mesh,
            material,
            texture: None,
        }
    }
}

/// What a file holds, for `lumen info`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Info {
    /// The file's name.
    pub file: String,
    /// The format and its variant (`"OBJ"`, `"PLY binary_little_endian"`,
    /// `"STL ASCII"`...).
    pub format: String,
    /// Objects (OBJ groups and objects; one for PLY and STL).
    pub objects: usize,
    /// Vertices over all objects, after loading (split where attributes
    /// differ, and at creases when normals were computed).
    pub vertices: usize,
    /// Triangles over all objects (polygons are split into fans).
    pub triangles: usize,
    /// Objects whose normals came from the file (the others were computed).
    pub with_normals: usize,
    /// Objects with texture coordinates.
    pub with_uvs: usize,
    /// Objects with vertex colours.
    pub with_colors: usize,
    /// Materials defined (MTL).
    pub materials: usize,
    /// Objects with a diffuse texture (`map_Kd`).
    pub textured: usize,
}

impl fmt::Display for Info {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}: {}", self.file, self.format)?;
        writeln!(
            f,
            "  objects: {}, vertices: {}, triangles: {}",
            self.objects, self.vertices, self.triangles
        )?;
        writeln!(
            f,
            "  normals from the file: {} of {} objects; texture coordinates: {}; vertex colours: {}",
            self.with_normals, self.objects, self.with_uvs, self.with_colors
        )?;
        write!(
            f,
            "  materials: {}, textured objects: {}",
            self.materials, self.textured
        )
    }
}

/// Bytes of one vertex of a [`Mesh`] with every attribute (position,
/// normal, colour, uv) plus its share of the index list, for budgeting.
pub(crate) const VERTEX_BYTES: u64 = 12 + 12 + 16 + 8;

/// Builds the scene from `parts`.
pub(crate) fn assemble(
    parts: Vec<Part>,
    info_in: (Format, String, usize),
    name: &str,
    opts: &LoadOptions,
    budget: &Budget,
    mut warnings: Vec<String>,
) -> Result<Loaded> {
    let (_, variant, materials) = info_in;
    let triangles: usize = parts.iter().map(|p| p.mesh.triangle_count()).sum();
    if triangles > opts.max_triangles {
        return Err(Problem::new(format!(
            "{triangles} triangles is more than the limit of {}",
            opts.max_triangles
        )));
    }
    let mut info = Info {
        file: name.to_owned(),
        format: variant,
        materials,
        ..Info::default()
    };
    let mut scene = Scene::new();
    let normal_options = match opts.crease_angle_deg {
        Some(a) => NormalOptions::new(NormalWeighting::Area)
            .welded(0.0)
            .with_crease_angle(a.to_radians()),
        None => NormalOptions::new(NormalWeighting::Area).welded(0.0),
    };
    for mut part in parts {
        if part.mesh.triangle_count() == 0 {
            warnings.push(format!("{}: no triangles, skipped", part.name));
            continue;
        }
        part.mesh
            .validate()
            .map_err(|e| Problem::new(format!("{}: {e}", part.name)))?;
        if part.mesh.normals.is_some() {
            info.with_normals += 1;
        } else {
            // Creases may split every corner into its own vertex, and the
            // grouping keeps a few words per corner.
            let corners = part.mesh.indices.len() as u64;
            budget.charge_items(
                format!("the normals of {} ({corners} corners)", part.name),
                corners,
                VERTEX_BYTES + 16,
            )?;
            part.mesh.compute_normals(&normal_options);
        }
        info.with_uvs += usize::from(part.mesh.uvs.is_some());
        info.with_colors += usize::from(part.mesh.colors.is_some());
        info.textured += usize::from(part.texture.is_some());
        info.vertices += part.mesh.vertex_count();
        info.triangles += part.mesh.triangle_count();
        let blend = part.material.alpha < 1.0;
        let mut obj = Object::new(part.name, part.mesh, Materials::same(part.material));
        obj.texture = part.texture;
        if blend {
            obj.alpha_mode = AlphaMode::Blend;
        }
        scene.add(obj);
    }
    info.objects = scene.objects.len();
    let mut used_default_lights = false;
    if opts.default_lights {
        let (world, eye) = lumen_render::default_lights();
        scene.lights = world;
        scene.camera_lights = eye;
        used_default_lights = true;
        warnings.push("the file has no lights; using the default light rig".into());
    }
    let default_camera = lumen_render::framing_camera(scene.bounds());
    Ok(Loaded {
        scene,
        default_camera,
        used_default_lights,
        warnings,
        info,
    })
}
