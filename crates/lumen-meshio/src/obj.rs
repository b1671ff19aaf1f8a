//! Wavefront OBJ with MTL materials, through the `tobj` crate.
//!
//! Before `tobj` runs, the text is scanned once ([`Counts`]) so that the
//! triangle count and every buffer `tobj` and lumen will build are known and
//! counted against the budget before they are allocated (OBJ has no header:
//! the counts are the records themselves, so the scan is linear and its
//! result bounds the work). The same counts bound every face index
//! ([`index_out_of_range`]) before `tobj` sees it: `tobj` multiplies an
//! index by 3 unchecked, which overflows (a panic in a build with overflow
//! checks) for an index near `isize::MAX`. `tobj` reports what is wrong but
//! not where; [`locate`] finds the first line that breaks OBJ's grammar for
//! the message.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

use lumen_light::Material;
use lumen_math::budget::Budget;
use lumen_math::{Color, Mesh, Vec2, Vec3};

use crate::LoadOptions;
use crate::error::{Problem, Result};
use crate::files::{TextureError, load_texture, resolve};
use crate::scene::{Part, VERTEX_BYTES};

/// Record counts of an OBJ text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Counts {
    pub positions: u64,
    pub texcoords: u64,
    pub normals: u64,
    pub faces: u64,
    pub corners: u64,
}

impl Counts {
    pub fn of(text: &str) -> Self {
        let mut c = Counts::default();
        for line in text.lines() {
            let mut t = line.split_whitespace();
            match t.next() {
                Some("v") => c.positions += 1,
                Some("vt") => c.texcoords += 1,
                Some("vn") => c.normals += 1,
                Some("f") => {
                    c.faces += 1;
                    c.corners += t.count() as u64;
                }
                _ => {}
            }
        }
        c
    }

    /// Triangles after fan triangulation.
    pub fn triangles(&self) -> u64 {
        self.corners.saturating_sub(2 * self.faces)
    }

    /// An upper bound of the bytes `tobj` and the conversion to lumen
    /// meshes allocate: the attribute arrays, one expanded vertex and a
    /// hash-map entry per corner, the indices, twice (tobj's and lumen's).
    pub fn bytes(&self) -> u64 {
        let raw = self.positions * 24 + self.texcoords * 8 + self.normals * 12;
        let per_corner = VERTEX_BYTES + 4 * 3 + 48;
        raw.saturating_add(self.corners.saturating_mul(per_corner))
            .saturating_mul(2)
    }
}

/// Parses an OBJ file. `base` is its folder (for `mtllib` and textures);
/// `None` reads no other file.
pub(crate) fn parse(
    bytes: &[u8],
    base: Option<&Path>,
    opts: &LoadOptions,
    budget: &Budget,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Part>, usize)> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        Problem::byte(
            e.valid_up_to() as u64,
            "not UTF-8 text (an OBJ file is text)",
        )
    })?;
    let counts = Counts::of(text);
    if counts.triangles() > opts.max_triangles as u64 {
        return Err(Problem::new(format!(
            "the faces make {} triangles, more than the limit of {}",
            counts.triangles(),
            opts.max_triangles
        )));
    }
    budget.charge(
        format!(
            "the OBJ's {} vertices and {} face corners",
            counts.positions, counts.corners
        ),
        counts.bytes(),
    )?;
    if let Some((line, why)) = index_out_of_range(text, &counts) {
        return Err(Problem::line(line, why));
    }
    let mtl_problems = RefCell::new(Vec::<String>::new());
    let load_mtl = |p: &Path| -> tobj::MTLLoadResult {
        let rel = p.to_string_lossy();
        let fail = |m: String| {
            mtl_problems.borrow_mut().push(m);
            Err(tobj::LoadError::OpenFileFailed)
        };
        let Some(base) = base else {
            return fail(format!(
                "mtllib {rel}: no folder to read it from; default materials"
            ));
        };
        let path = match resolve(base, &rel) {
            Ok(p) => p,
            Err(m) => return fail(format!("mtllib {m}; default materials")),
        };
        match lumen_render::input::read_file(&path, budget, &format!("the material file {rel}")) {
            Ok(b) => tobj::load_mtl_buf(&mut Cursor::new(b)).inspect_err(|e| {
                mtl_problems
                    .borrow_mut()
                    .push(format!("mtllib {rel}: {e}; default materials"));
            }),
            Err(m) => fail(format!("mtllib {rel}: {m}; default materials")),
        }
    };
    let load_opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let result = tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &load_opts, load_mtl);
    let (models, materials) = match result {
        Ok(r) => r,
        Err(e) => {
            return Err(match locate(text) {
                Some((line, why)) => Problem::line(line, format!("{e}: {why}")),
                None => Problem::new(e.to_string()),
            });
        }
    };
    let problems = mtl_problems.into_inner();
    if problems.iter().any(|p| p.contains("memory budget")) {
        return Err(Problem::new(problems.join("; ")));
    }
    warnings.extend(problems);
    let materials = materials.unwrap_or_default();
    let mut converted = Vec::with_capacity(materials.len());
    let mut textures: HashMap<String, Option<Arc<lumen_render::shade::Texture>>> = HashMap::new();
    for m in &materials {
        let tex = match (&m.diffuse_texture, base) {
            (Some(t), Some(base)) => {
                let name = texture_name(t);
                if let Some(cached) = textures.get(name) {
                    cached.clone()
                } else {
                    let loaded = match resolve(base, name) {
                        Ok(path) => match load_texture(&path, budget) {
                            Ok(t) => Some(Arc::new(t)),
                            Err(TextureError::Budget(m)) => return Err(Problem::new(m)),
                            Err(TextureError::Other(e)) => {
                                warnings.push(format!("map_Kd {name}: {e}; not textured"));
                                None
                            }
                        },
                        Err(e) => {
                            warnings.push(format!("map_Kd {e}; not textured"));
                            None
                        }
                    };
                    textures.insert(name.to_owned(), loaded.clone());
                    loaded
                }
            }
            (Some(t), None) => {
                warnings.push(format!(
                    "map_Kd {t}: no folder to read it from; not textured"
                ));
                None
            }
            _ => None,
        };
        converted.push((material(m), tex));
    }
    let mut parts = Vec::with_capacity(models.len());
    for model in models {
        let mut part = to_part(&model, warnings);
        if let Some(id) = model.mesh.material_id {
            match converted.get(id) {
                Some((m, t)) => {
                    part.material = *m;
                    part.texture.clone_from(t);
                }
                None => warnings.push(format!("{}: unknown material, default used", part.name)),
            }
        }
        if part.texture.is_some() && part.mesh.uvs.is_none() {
            warnings.push(format!(
                "{}: a texture but no texture coordinates; not textured",
                part.name
            ));
            part.texture = None;
        }
        parts.push(part);
    }
    Ok((parts, materials.len()))
}

/// The file name of a `map_Kd` value: the last word when options such as
/// `-s 1 1 1` precede it.
fn texture_name(value: &str) -> &str {
    let v = value.trim();
    if v.starts_with('-') {
        v.split_whitespace().last().unwrap_or(v)
    } else {
        v
    }
}

/// The lecture's material from an MTL material, directly: `Ka` ambient
/// (`Kd` when absent), `Kd` diffuse (0.8 when absent, OpenGL's default),
/// `Ks` specular (0 when absent), `Ns` shininess (clamped to `[0, 1000]`,
/// MTL's range), `Ke` emission, `d` (or `1 - Tr`) alpha. Non-finite or
/// negative values take the default.
#[must_use]
pub fn material(m: &tobj::Material) -> Material {
    let col = |c: Option<[f32; 3]>| {
        c.filter(|c| c.iter().all(|v| v.is_finite() && *v >= 0.0))
            .map(|[r, g, b]| Color::new(r, g, b))
    };
    let diffuse = col(m.diffuse).unwrap_or(Color::splat(0.8));
    let mut out = Material::matte(diffuse);
    out.ambient = col(m.ambient).unwrap_or(diffuse);
    out.specular = col(m.specular).unwrap_or(Color::BLACK);
    out.emission = col(m.emissive).unwrap_or(Color::BLACK);
    out.shininess = m
        .shininess
        .filter(|s| s.is_finite())
        .map_or(0.0, |s| s.clamp(0.0, 1000.0));
    let tr = m
        .unknown_param
        .get("Tr")
        .and_then(|t| t.trim().parse::<f32>().ok())
        .map(|t| 1.0 - t);
    out.alpha = m
        .dissolve
        .or(tr)
        .filter(|a| a.is_finite())
        .map_or(1.0, |a| a.clamp(0.0, 1.0));
    out
}

fn to_part(model: &tobj::Model, warnings: &mut Vec<String>) -> Part {
    let m = &model.mesh;
    let n = m.positions.len() / 3;
    let positions: Vec<Vec3> = m
        .positions
        .chunks_exact(3)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let name = if model.name.is_empty() {
        "object".to_owned()
    } else {
        model.name.clone()
    };
    let mut mesh = Mesh::new(positions, m.indices.clone());
    let mut attr = |what: &str, len: usize, per: usize| {
        if len == 0 {
            false
        } else if len == n * per {
            true
        } else {
            warnings.push(format!(
                "{name}: {what} are given for some vertices only; ignored"
            ));
            false
        }
    };
    if attr("normals", m.normals.len(), 3) {
        mesh.normals = Some(
            m.normals
                .chunks_exact(3)
                .map(|v| Vec3::new(v[0], v[1], v[2]))
                .collect(),
        );
    }
    if attr("texture coordinates", m.texcoords.len(), 2) {
        // OBJ's v runs up from the image's bottom row; lumen's from its top.
        mesh.uvs = Some(
            m.texcoords
                .chunks_exact(2)
                .map(|t| Vec2::new(t[0], 1.0 - t[1]))
                .collect(),
        );
    }
    if attr("vertex colours", m.vertex_color.len(), 3) {
        mesh.colors = Some(
            m.vertex_color
                .chunks_exact(3)
                .map(|c| Color::new(c[0], c[1], c[2]))
                .collect(),
        );
    }
    Part::new(name, mesh, Material::matte(Color::splat(0.8)))
}

/// The first line that breaks OBJ's grammar as lumen reads it, with why:
/// `v` needs 3 numbers (or 6-7 with a colour), `vt` 1 to 3, `vn` 3, and `f`
/// at least 3 corners `v`, `v/t`, `v//n` or `v/t/n` whose indices (1-based,
/// or negative counting back) name records defined so far.
pub(crate) fn locate(text: &str) -> Option<(usize, String)> {
    let (mut nv, mut nt, mut nn) = (0i64, 0i64, 0i64);
    for (i, line) in text.lines().enumerate() {
        let mut t = line.split_whitespace();
        let key = t.next();
        let rest: Vec<&str> = t.collect();
        let floats = || rest.iter().all(|s| s.parse::<f32>().is_ok());
        let bad = match key {
            Some("v") => {
                nv += 1;
                (!floats() || !matches!(rest.len(), 3 | 4 | 6 | 7))
                    .then(|| "a vertex is v x y z [w] or v x y z r g b".to_owned())
            }
            Some("vt") => {
                nt += 1;
                (!floats() || !(1..=3).contains(&rest.len()))
                    .then(|| "a texture coordinate is vt u [v [w]]".to_owned())
            }
            Some("vn") => {
                nn += 1;
                (!floats() || rest.len() != 3).then(|| "a normal is vn x y z".to_owned())
            }
            Some("f") => {
                if rest.len() < 3 {
                    Some("a face needs at least 3 corners".to_owned())
                } else {
                    rest.iter().find_map(|c| corner_problem(c, nv, nt, nn))
                }
            }
            _ => None,
        };
        if let Some(why) = bad {
            return Some((i + 1, why));
        }
    }
    None
}

/// The first face corner whose position, texture-coordinate or normal
/// index is 0 or larger in magnitude than the file's count of that record
/// (`tobj` resolves indices after the whole file is read, so the bound is
/// the total, not the count so far; such a corner is an error either way).
/// Indices that are not integers are left to `tobj`'s own error.
pub(crate) fn index_out_of_range(text: &str, counts: &Counts) -> Option<(usize, String)> {
    let kinds = [
        ("vertex", counts.positions),
        ("texture coordinate", counts.texcoords),
        ("normal", counts.normals),
    ];
    for (i, line) in text.lines().enumerate() {
        let mut t = line.split_whitespace();
        if t.next() != Some("f") {
            continue;
        }
        for c in t {
            for (s, (what, count)) in c.split('/').zip(kinds) {
                let Ok(k) = s.parse::<i64>() else { continue };
                if k == 0 || k.unsigned_abs() > count {
                    return Some((
                        i + 1,
                        format!(
                            "corner {c:?}: {what} index {k} is out of range ({count} in the file)"
                        ),
                    ));
                }
            }
        }
    }
    None
}

fn corner_problem(c: &str, nv: i64, nt: i64, nn: i64) -> Option<String> {
    let mut parts = c.split('/');
    let check = |s: Option<&str>, count: i64, what: &str, required: bool| -> Option<String> {
        match s {
            None | Some("") if !required => None,
            None | Some("") => Some(format!("corner {c:?} has no {what} index")),
            Some(s) => match s.parse::<i64>() {
                Ok(i) if i > 0 && i <= count => None,
                Ok(i) if i < 0 && -i <= count => None,
                Ok(i) => Some(format!(
                    "corner {c:?}: {what} index {i} is out of range ({count} defined so far)"
                )),
                Err(_) => Some(format!("corner {c:?}: {s:?} is not an index")),
            },
        }
    };
    check(parts.next(), nv, "vertex", true)
        .or_else(|| check(parts.next(), nt, "texture coordinate", false))
        .or_else(|| check(parts.next(), nn, "normal", false))
        .or_else(|| {
            parts
                .next()
                .map(|_| format!("corner {c:?} has more than 3 indices"))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_locations() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1 2 3\nf 1/1 2 3 4\n";
        let c = Counts::of(text);
        assert_eq!((c.positions, c.texcoords, c.faces, c.corners), (3, 1, 2, 7));
        assert_eq!(c.triangles(), 3);
        assert_eq!(locate(text).unwrap().0, 6);
        assert_eq!(locate("v 1 2\n").unwrap().0, 1);
        assert_eq!(locate("v 0 0 0\nf 1 -1 x\n").unwrap().0, 2);
        assert!(locate("v 0 0 0\nv 0 0 0\nv 1 1 1\nf 1 2 -1\n").is_none());
    }

    #[test]
    fn huge_indices_are_refused_before_tobj_multiplies_them() {
        let ok = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/-1 -1\n";
        assert_eq!(index_out_of_range(ok, &Counts::of(ok)), None);
        for (face, line) in [
            ("f 1 2 8888888888888888888", 6),
            ("f 1/8888888888888888888 2 3", 6),
            ("f 1//-8888888888888888888 2 3", 6),
            ("f 1 2 0", 6),
            ("f 1/2 2 3", 6),
        ] {
            let text = format!("{ok}{face}\n");
            let found = index_out_of_range(&text, &Counts::of(&text));
            assert_eq!(found.map(|f| f.0), Some(line), "{face}");
        }
    }

    #[test]
    fn mtl_maps_directly() {
        let m = tobj::Material {
            ambient: Some([0.1, 0.2, 0.3]),
            diffuse: Some([0.5, 0.5, f32::NAN]),
            specular: Some([1.0, 1.0, 1.0]),
            shininess: Some(5000.0),
            dissolve: Some(0.5),
            emissive: Some([0.0, 0.1, 0.0]),
            ..Default::default()
        };
        let out = material(&m);
        assert_eq!(out.ambient, Color::new(0.1, 0.2, 0.3));
        assert_eq!(out.diffuse, Color::splat(0.8));
        assert_eq!(out.specular, Color::WHITE);
        assert_eq!(out.shininess, 1000.0);
        assert_eq!(out.alpha, 0.5);
        assert_eq!(out.emission, Color::new(0.0, 0.1, 0.0));
    }
}
