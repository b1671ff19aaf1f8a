//! A state's model as scene-file `[[object]]` entries, and the state a
//! newly opened model starts from (its lights, camera, materials).

use std::path::{Path, PathBuf};

use lumen_render::light::{Light, Spot};
use lumen_render::math::{Vec3, Vec4};
use lumen_render::scene_file::{self, SceneFile};
use lumen_render::shade::{DebugView, Encoding, FlatSource, Shading, Term};
use lumen_render::{Object, Projection};
use toml::{Table, Value};

use crate::files::{Files, is_scene_file};
use crate::state::{
    EncodingKind, LightKind, LightModelState, LightState, MaterialPair, MaterialState, Model,
    Orbit, Preset, ShadingKind, ShapeKind, Space, Specular, State,
};

/// A model's `[[object]]` entries, without materials, with model files as
/// absolute paths (so the exported scene renders from anywhere).
#[derive(Clone, Debug, PartialEq)]
pub struct Entries {
    /// One table per object entry.
    pub tables: Vec<Table>,
    /// A name for each entry (the page's object picker).
    pub names: Vec<String>,
}

/// The file a model names, canonical and allowed.
fn model_path(files: &Files, model: &Model) -> Result<Option<PathBuf>, String> {
    match model {
        Model::Shape { .. } => Ok(None),
        Model::File { path } => files.resolve(path).map(Some),
        Model::Argument => files
            .argument()
            .map(|p| Some(p.to_path_buf()))
            .ok_or_else(|| "no file was given on the command line".to_owned()),
    }
}

fn path_string(p: &Path) -> Result<String, String> {
    p.to_str()
        .map(str::to_owned)
        .ok_or_else(|| format!("{}: the path is not UTF-8", p.display()))
}

/// The object entries of `model`.
///
/// # Errors
/// The file is refused (see [`Files::resolve`]), unreadable, not TOML, or
/// refers to a model outside the allowed folders.
pub fn entries(files: &Files, model: &Model) -> Result<Entries, String> {
    let Some(path) = model_path(files, model)? else {
        let Model::Shape {
            shape,
            slices,
            stacks,
            level,
            n,
            major_segments,
            minor_segments,
        } = *model
        else {
            return Err("not a shape".into());
        };
        let mut t = Table::new();
        let int = |v: u32| Value::Integer(v.into());
        let name = match shape {
            ShapeKind::Sphere => {
                t.insert("slices".into(), int(slices));
                t.insert("stacks".into(), int(stacks));
                "sphere"
            }
            ShapeKind::Icosphere => {
                t.insert("level".into(), int(level));
                "icosphere"
            }
            ShapeKind::Plane => {
                t.insert("n".into(), int(n));
                "plane"
            }
            ShapeKind::Cube => "cube",
            ShapeKind::Cylinder => {
                t.insert("slices".into(), int(slices));
                "cylinder"
            }
            ShapeKind::Torus => {
                t.insert("major_segments".into(), int(major_segments));
                t.insert("minor_segments".into(), int(minor_segments));
                "torus"
            }
        };
        t.insert("mesh".into(), Value::String(name.into()));
        return Ok(Entries {
            tables: vec![t],
            names: vec![name.into()],
        });
    };
    if !is_scene_file(&path) {
        let mut t = Table::new();
        t.insert("file".into(), Value::String(path_string(&path)?));
        let name = path
            .file_name()
            .map_or_else(|| "model".into(), |n| n.to_string_lossy().into_owned());
        return Ok(Entries {
            tables: vec![t],
            names: vec![name],
        });
    }
    let meta = std::fs::metadata(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.len() > scene_file::MAX_FILE_BYTES as u64 {
        return Err(format!("{}: larger than 16 MiB", path.display()));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let doc: Table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("/"));
    let mut out = Entries {
        tables: Vec::new(),
        names: Vec::new(),
    };
    let objects = match doc.get("object") {
        None => &Vec::new(),
        Some(Value::Array(a)) => a,
        Some(_) => return Err(format!("{}: `object` is not an array", path.display())),
    };
    for (i, o) in objects.iter().enumerate() {
        let Value::Table(t) = o else {
            return Err(format!("{}: object[{i}] is not a table", path.display()));
        };
        let mut t = t.clone();
        t.remove("material");
        if let Some(f) = t.get("file") {
            let Value::String(f) = f else {
                return Err(format!(
                    "{}: object[{i}].file is not a string",
                    path.display()
                ));
            };
            let p = dir.join(f);
            if !files.may_read(&p) {
                return Err(format!(
                    "{}: object[{i}].file \"{f}\" is missing or outside the root",
                    path.display()
                ));
            }
            let abs = p.canonicalize().map_err(|e| format!("{f}: {e}"))?;
            t.insert("file".into(), Value::String(path_string(&abs)?));
        }
        let name = match (t.get("name"), t.get("mesh"), t.get("file")) {
            (Some(Value::String(n)), _, _) => n.clone(),
            (_, Some(Value::String(m)), _) => format!("object[{i}] ({m})"),
            _ => format!("object[{i}]"),
        };
        out.names.push(name);
        out.tables.push(t);
    }
    Ok(out)
}

/// The model loader for scene files: glTF through lumen-gltf (without its
/// default lights, as `lumen render` loads a scene file's models), only from
/// allowed folders. Records how many objects each file gave.
pub fn loader<'a>(
    files: &'a Files,
    counts: &'a mut Vec<usize>,
) -> impl FnMut(&Path) -> Result<Vec<Object>, String> + 'a {
    move |path: &Path| {
        if !files.may_read(path) {
            return Err("outside the root".into());
        }
        let opts = lumen_gltf::LoadOptions::default().with_default_lights(false);
        let objects = lumen_gltf::load(path, &opts)
            .map_err(|e| e.to_string())?
            .scene
            .objects;
        counts.push(objects.len());
        Ok(objects)
    }
}

/// The state to start from when `model` is opened, keeping `current`'s
/// frame size, format and shading where the model does not say otherwise.
///
/// A scene file gives its lights (spot cones of glTF's kind become OpenGL
/// cutoffs at the outer angle; glTF `range` is dropped), light model,
/// camera (as an orbit about a point on its view axis), materials, shading,
/// supersampling and background. A glTF model keeps its materials and gets
/// one light; built-in shapes keep the current lights and materials.
///
/// # Errors
/// The model cannot be read (see [`entries`], [`scene_file::parse`]).
pub fn initial_state(files: &Files, model: &Model, current: &State) -> Result<State, String> {
    let entries = entries(files, model)?;
    let mut state = current.clone();
    state.model = model.clone();
    if let Model::Shape { .. } = model {
        let m = current
            .materials
            .iter()
            .flatten()
            .next()
            .copied()
            .unwrap_or(MaterialPair {
                front: MaterialState::default(),
                back: MaterialState::default(),
            });
        state.materials = vec![Some(m)];
        return Ok(state);
    }
    let path = model_path(files, model)?.unwrap_or_default();
    let mut counts = Vec::new();
    let mut doc = Table::new();
    doc.insert(
        "object".into(),
        Value::Array(entries.tables.iter().cloned().map(Value::Table).collect()),
    );
    let scene_file = {
        let mut load = loader(files, &mut counts);
        if is_scene_file(&path) {
            scene_file::load(&path, &mut load).map_err(|e| e.to_string())?
        } else {
            let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
            scene_file::parse(&text, Path::new("/"), &mut load).map_err(|e| e.to_string())?
        }
    };
    let SceneFile {
        scene,
        camera,
        options,
    } = scene_file;
    // Materials: each procedural entry's, or a model file's override.
    let mut materials = Vec::new();
    let mut next = 0usize;
    let mut file_counts = counts.iter();
    for t in &entries.tables {
        let n = if t.contains_key("file") {
            *file_counts.next().unwrap_or(&0)
        } else {
            1
        };
        let from_file = t.contains_key("file") && !has_material(&path, materials.len());
        let m = scene.objects.get(next).map(pair);
        materials.push(if from_file { None } else { m });
        next += n;
    }
    state.materials = materials;
    let lights: Vec<LightState> = scene
        .lights
        .iter()
        .map(|l| light_state(l, Space::World))
        .chain(
            scene
                .camera_lights
                .iter()
                .map(|l| light_state(l, Space::Eye)),
        )
        .take(crate::state::MAX_LIGHTS)
        .collect();
    let (lo, hi) = scene
        .bounds()
        .unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    state.lights = if lights.is_empty() && !is_scene_file(&path) {
        let c = centre.as_dvec3();
        let r = f64::from(radius) * 3.0;
        vec![LightState::point([c.x - r, c.y + r, c.z + r])]
    } else {
        lights
    };
    let lm = options.light_model;
    state.light_model = LightModelState {
        preset: if lm.specular_needs_lit {
            Preset::Opengl
        } else {
            Preset::Textbook
        },
        ambient: [lm.ambient.r, lm.ambient.g, lm.ambient.b].map(f64::from),
        local_viewer: lm.local_viewer,
        two_sided: lm.two_sided,
        specular: match lm.specular {
            lumen_render::light::SpecularModel::Phong => Specular::Phong,
            _ => Specular::BlinnPhong,
        },
    };
    // The camera: an orbit about the point of the view axis nearest the
    // scene's centre.
    let eye = camera.position();
    let forward = -Vec3::new(
        camera.view.x_axis.z,
        camera.view.y_axis.z,
        camera.view.z_axis.z,
    );
    let (fovy, near, far) = match camera.projection {
        Projection::Perspective {
            fovy_deg,
            near,
            far,
            ..
        } => (fovy_deg, near, far.unwrap_or(1000.0)),
        _ => (45.0, 0.1, 100.0),
    };
    let (target, eye) = if is_scene_file(&path) {
        let d = (centre - eye).dot(forward).max(0.1);
        (eye + forward * d, eye)
    } else {
        let d = radius / (fovy.to_radians() * 0.5).tan().max(0.05) * 1.3;
        (centre, centre + Vec3::new(0.0, 0.3, 1.0).normalize() * d)
    };
    let dir = (eye - target).as_dvec3();
    let distance = dir.length().max(1e-3);
    let (fovy, near, far) = if is_scene_file(&path) {
        (fovy, near, far)
    } else {
        (
            45.0,
            distance as f32 * 0.01,
            distance as f32 * 20.0 + radius * 4.0,
        )
    };
    let t = target.as_dvec3();
    state.camera = Orbit {
        target: [t.x, t.y, t.z],
        yaw: dir.x.atan2(dir.z).to_degrees(),
        pitch: (dir.y / distance).clamp(-0.999, 0.999).asin().to_degrees(),
        distance,
        fovy: f64::from(fovy),
        near: f64::from(near),
        far: f64::from(far),
    };
    if is_scene_file(&path) {
        state.render.shading = shading_kind(options.shading);
        state.render.ssaa = options.ssaa;
        state.render.background =
            [scene.background.r, scene.background.g, scene.background.b].map(f64::from);
        state.render.encoding = match options.encoding {
            Encoding::Srgb => EncodingKind::Srgb,
            _ => EncodingKind::Linear,
        };
    } else {
        state.render.encoding = EncodingKind::Srgb;
    }
    Ok(state)
}

/// Whether `[[object]]` number `i` of the scene file at `path` names a
/// material (re-reads the raw TOML; `false` when it cannot).
fn has_material(path: &Path, i: usize) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    let Ok(doc) = toml::from_str::<Table>(&text) else {
        return false;
    };
    doc.get("object")
        .and_then(Value::as_array)
        .and_then(|a| a.get(i))
        .and_then(Value::as_table)
        .is_some_and(|t| t.contains_key("material"))
}

fn pair(o: &Object) -> MaterialPair {
    let side = |m: &lumen_render::light::Material| MaterialState {
        ambient: [m.ambient.r, m.ambient.g, m.ambient.b].map(f64::from),
        diffuse: [m.diffuse.r, m.diffuse.g, m.diffuse.b].map(f64::from),
        specular: [m.specular.r, m.specular.g, m.specular.b].map(f64::from),
        emission: [m.emission.r, m.emission.g, m.emission.b].map(f64::from),
        shininess: f64::from(m.shininess),
    };
    MaterialPair {
        front: side(&o.materials.front),
        back: side(&o.materials.back),
    }
}

fn light_state(l: &Light, space: Space) -> LightState {
    let c = |c: lumen_render::math::Color| [c.r, c.g, c.b].map(f64::from);
    let p: Vec4 = l.position;
    let mut s = LightState::point([p.x, p.y, p.z].map(f64::from));
    s.space = space;
    s.ambient = c(l.ambient);
    s.diffuse = c(l.diffuse);
    s.specular = c(l.specular);
    s.attenuation = [
        l.attenuation.constant,
        l.attenuation.linear,
        l.attenuation.quadratic,
    ]
    .map(f64::from);
    if p.w == 0.0 {
        s.kind = LightKind::Distant;
        return s;
    }
    match l.spot {
        Spot::Cutoff {
            direction,
            cutoff_deg,
            exponent,
        } if cutoff_deg != 180.0 => {
            s.kind = LightKind::Spot;
            s.direction = [direction.x, direction.y, direction.z].map(f64::from);
            s.cutoff = f64::from(cutoff_deg);
            s.exponent = f64::from(exponent);
        }
        Spot::Cone {
            direction,
            outer_cone_angle,
            ..
        } => {
            s.kind = LightKind::Spot;
            s.direction = [direction.x, direction.y, direction.z].map(f64::from);
            s.cutoff = f64::from(outer_cone_angle.to_degrees()).min(90.0);
        }
        _ => {}
    }
    s
}

fn shading_kind(s: Shading) -> ShadingKind {
    match s {
        Shading::Flat(FlatSource::Centroid) => ShadingKind::Flat,
        Shading::Flat(_) => ShadingKind::FlatProvoking,
        Shading::Gouraud => ShadingKind::Gouraud,
        Shading::Debug(DebugView::Normals) => ShadingKind::Normals,
        Shading::Debug(DebugView::Depth) => ShadingKind::Depth,
        Shading::Debug(DebugView::Term(Term::Ambient)) => ShadingKind::Ambient,
        Shading::Debug(DebugView::Term(Term::Diffuse)) => ShadingKind::Diffuse,
        Shading::Debug(DebugView::Term(Term::Specular)) => ShadingKind::Specular,
        Shading::Debug(DebugView::Term(Term::Emission)) => ShadingKind::Emission,
        _ => ShadingKind::Phong,
    }
}
