//! PLY, ASCII and binary (both byte orders), through the `ply-rs-bw` crate
//! (the maintained fork of `ply-rs`: it caps its own pre-allocation, gives
//! line numbers, and lets lumen read elements into its own small structs
//! instead of one hash map per vertex).
//!
//! The header is parsed first and its element counts checked against the
//! bytes that follow it before any element is read ([`min_element_bytes`]):
//! a header promising 2^40 vertices in a 200-byte file is refused at once.

use std::path::Path;

use lumen_light::Material;
use lumen_math::budget::Budget;
use lumen_math::{Color, Mesh, Vec2, Vec3};
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use crate::LoadOptions;
use crate::error::{Problem, Result};
use crate::scene::{Part, VERTEX_BYTES};

/// A vertex as lumen reads it.
#[derive(Clone, Copy, Debug, Default)]
struct PlyVertex {
    p: [f32; 3],
    n: [f32; 3],
    uv: [f32; 2],
    c: [f32; 4],
    /// Which of position, normal, uv, colour were given (bits 0 to 3).
    has: u8,
}

fn scalar(p: &Property) -> Option<(f64, f64)> {
    // The value and the full scale of its type (for colours).
    Some(match *p {
        Property::Char(v) => (f64::from(v), 127.0),
        Property::UChar(v) => (f64::from(v), 255.0),
        Property::Short(v) => (f64::from(v), 32767.0),
        Property::UShort(v) => (f64::from(v), 65535.0),
        Property::Int(v) => (f64::from(v), f64::from(i32::MAX)),
        Property::UInt(v) => (f64::from(v), f64::from(u32::MAX)),
        Property::Float(v) => (f64::from(v), 1.0),
        Property::Double(v) => (v, 1.0),
        _ => return None,
    })
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let Some((v, full)) = scalar(&property) else {
            return PropertyAccessResult::Ignored;
        };
        let f = v as f32;
        let (slot, bit): (&mut f32, u8) = match name {
            "x" => (&mut self.p[0], 1),
            "y" => (&mut self.p[1], 1),
            "z" => (&mut self.p[2], 1),
            "nx" => (&mut self.n[0], 2),
            "ny" => (&mut self.n[1], 2),
            "nz" => (&mut self.n[2], 2),
            "u" | "s" | "texture_u" | "texture_s" => (&mut self.uv[0], 4),
            "v" | "t" | "texture_v" | "texture_t" => (&mut self.uv[1], 4),
            "red" | "r" | "diffuse_red" => (&mut self.c[0], 8),
            "green" | "g" | "diffuse_green" => (&mut self.c[1], 8),
            "blue" | "b" | "diffuse_blue" => (&mut self.c[2], 8),
            "alpha" | "a" => (&mut self.c[3], 0),
            _ => return PropertyAccessResult::Ignored,
        };
        *slot = if bit == 8 || name == "alpha" || name == "a" {
            (v / full) as f32
        } else {
            f
        };
        self.has |= bit;
        PropertyAccessResult::Set
    }
}

/// A face: its vertex indices (`u32::MAX` for a negative one).
#[derive(Clone, Debug, Default)]
struct PlyFace {
    indices: Vec<u32>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        fn conv<T: Copy>(v: Vec<T>, f: impl Fn(T) -> i64) -> Vec<u32> {
            v.into_iter()
                .map(|x| u32::try_from(f(x)).unwrap_or(u32::MAX))
                .collect()
        }
        self.indices = match property {
            Property::ListChar(v) => conv(v, i64::from),
            Property::ListUChar(v) => conv(v, i64::from),
            Property::ListShort(v) => conv(v, i64::from),
            Property::ListUShort(v) => conv(v, i64::from),
            Property::ListInt(v) => conv(v, i64::from),
            Property::ListUInt(v) => conv(v, i64::from),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}

/// An element lumen does not use: read and dropped (a zero-sized value).
#[derive(Clone, Copy, Debug, Default)]
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

fn scalar_size(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// The fewest bytes one element of `def` can take: binary, the sum of its
/// scalar sizes and list-count sizes (every list empty); ASCII, one
/// character and one separator (or the line end) per property.
#[must_use]
fn min_element_bytes(def: &ElementDef, encoding: Encoding) -> u64 {
    let props = def.properties.values();
    match encoding {
        Encoding::Ascii => (2 * def.properties.len() as u64).max(1),
        _ => props
            .map(|p| match &p.data_type {
                PropertyType::Scalar(s) => scalar_size(s),
                PropertyType::List(c, _) => scalar_size(c),
            })
            .sum(),
    }
}

/// Parses a PLY file (one object).
pub(crate) fn parse(
    bytes: &[u8],
    _base: Option<&Path>,
    opts: &LoadOptions,
    budget: &Budget,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Part>, String)> {
    if !bytes.starts_with(b"ply") {
        return Err(Problem::line(
            1,
            "not a PLY file (it must start with \"ply\")",
        ));
    }
    let mut rest: &[u8] = bytes;
    let mut reader = Reader::new(&mut rest);
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| Problem::line(e.line().unwrap_or(0).max(1), strip(&e)))?;
    let header_len = (bytes.len() - reader.get_ref().len()) as u64;
    let body = bytes.len() as u64 - header_len;
    let mut need: u64 = 0;
    for def in header.elements.values() {
        let min = min_element_bytes(def, header.encoding);
        if min == 0 && def.count > 0 {
            return Err(Problem::byte(
                header_len,
                format!(
                    "element {:?} has no data but a count of {}",
                    def.name, def.count
                ),
            ));
        }
        need = need.saturating_add((def.count as u64).saturating_mul(min));
        if need > body {
            return Err(Problem::byte(
                header_len,
                format!(
                    "the header promises {} {:?} elements (at least {} bytes with those before), \
                     but only {body} bytes follow it",
                    def.count, def.name, need
                ),
            ));
        }
    }
    let count = |n: &str| header.elements.get(n).map_or(0, |d| d.count);
    let (nv, nf) = (count("vertex"), count("face"));
    budget.charge(
        format!("the PLY's {nv} vertices and {nf} faces"),
        (nv as u64)
            .saturating_mul(std::mem::size_of::<PlyVertex>() as u64 + VERTEX_BYTES)
            .saturating_add((nf as u64).saturating_mul(std::mem::size_of::<PlyFace>() as u64))
            // Face lists: at most one index per byte of the body, as u32,
            // then three per triangle.
            .saturating_add(body.saturating_mul(4 + 12)),
    )?;
    let mut vertices: Vec<PlyVertex> = Vec::new();
    let mut faces: Vec<PlyFace> = Vec::new();
    let ascii = matches!(header.encoding, Encoding::Ascii);
    for def in header.elements.values() {
        let at = bytes.len() as u64 - reader.get_ref().len() as u64;
        let err = |e: ply_rs_bw::parser::ParseError| match (ascii, e.line()) {
            (true, Some(l)) => Problem::line(l, strip(&e)),
            _ => Problem::byte(at, format!("in element {:?}: {}", def.name, strip(&e))),
        };
        match def.name.as_str() {
            "vertex" => {
                vertices = Parser::<PlyVertex>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(err)?;
            }
            "face" => {
                faces = Parser::<PlyFace>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(err)?;
            }
            other => {
                if def.count > 0 {
                    warnings.push(format!("element {other:?} is not used"));
                }
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(err)?;
            }
        }
    }
    let triangles: u64 = faces
        .iter()
        .map(|f| f.indices.len().saturating_sub(2) as u64)
        .sum();
    if triangles > opts.max_triangles as u64 {
        return Err(Problem::new(format!(
            "the faces make {triangles} triangles, more than the limit of {}",
            opts.max_triangles
        )));
    }
    let mesh = to_mesh(&vertices, &faces, triangles as usize)?;
    if faces.is_empty() {
        warnings.push("the file has no faces (a point cloud is not drawn)".into());
    }
    let part = Part::new("ply", mesh, Material::matte(Color::splat(0.8)));
    Ok((vec![part], format!("PLY {}", header.encoding)))
}

/// ply-rs's message without its own "Line N: " prefix (lumen adds its own).
fn strip(e: &ply_rs_bw::parser::ParseError) -> String {
    let s = e.to_string();
    match s.split_once(": ") {
        Some((pre, rest)) if pre.starts_with("Line ") => rest.to_owned(),
        _ => s,
    }
}

fn to_mesh(vertices: &[PlyVertex], faces: &[PlyFace], triangles: usize) -> Result<Mesh> {
    let all = |bit: u8| !vertices.is_empty() && vertices.iter().all(|v| v.has & bit != 0);
    if !vertices.is_empty() && !all(1) {
        return Err(Problem::new("the vertices have no x, y, z properties"));
    }
    let n = vertices.len() as u32;
    let mut indices = Vec::new();
    indices
        .try_reserve_exact(triangles * 3)
        .map_err(|_| Problem::new("cannot allocate the index list"))?;
    for (fi, f) in faces.iter().enumerate() {
        if let Some(&bad) = f.indices.iter().find(|&&i| i >= n) {
            let shown = if bad == u32::MAX {
                "negative".to_owned()
            } else {
                bad.to_string()
            };
            return Err(Problem::new(format!(
                "face {fi}: vertex index {shown} is out of range ({n} vertices)"
            )));
        }
        // A convex polygon as a fan, keeping its winding.
        for k in 1..f.indices.len().saturating_sub(1) {
            indices.extend_from_slice(&[f.indices[0], f.indices[k], f.indices[k + 1]]);
        }
    }
    let mut mesh = Mesh::new(
        vertices.iter().map(|v| Vec3::from_array(v.p)).collect(),
        indices,
    );
    if all(2) {
        mesh.normals = Some(vertices.iter().map(|v| Vec3::from_array(v.n)).collect());
    }
    if all(4) {
        // PLY texture coordinates run up from the image's bottom row, as
        // OBJ's; lumen's run down from its top.
        mesh.uvs = Some(
            vertices
                .iter()
                .map(|v| Vec2::new(v.uv[0], 1.0 - v.uv[1]))
                .collect(),
        );
    }
    if all(8) {
        mesh.colors = Some(
            vertices
                .iter()
                .map(|v| Color::new(v.c[0], v.c[1], v.c[2]))
                .collect(),
        );
    }
    Ok(mesh)
}
