//! glTF materials as authored, for lumen's metallic-roughness path
//! ([`lumen_render::shade::draw_pbr`]): every texture of the core material
//! (base colour, metallic-roughness, normal, occlusion, emissive) with its
//! sampler, texture coordinate set and `KHR_texture_transform`; images
//! decoded once each (however many textures name them), their size checked
//! before decoding, stored as RGBA8 with a mip chain; and the vertex
//! attributes the material needs (both UV sets, tangents from the file or
//! generated with MikkTSpace, as the glTF specification requires).

use std::io::Cursor;
use std::sync::Arc;

use gltf::json;
use json::validation::Checked;
use lumen_light::MetallicRoughness;
use lumen_math::{Color, Mat3, Mesh, Vec2, Vec4};
use lumen_render::shade::mip::{MipImage, MipSampler, check_size};
use lumen_render::shade::{Filter, PbrSurface, PbrVertices, TextureRef};

use crate::build::Builder;
use crate::error::{ErrorKind, data};
use crate::material::{PbrMaterial, texture_transform, wrap};
use crate::source;

/// A glTF sampler as a [`MipSampler`]: wrap modes; `magFilter` `NEAREST`
/// or else linear; `minFilter` `NEAREST`/`LINEAR` (no mipmaps),
/// `*_MIPMAP_NEAREST`, `*_MIPMAP_LINEAR`, and when unset trilinear
/// (`LINEAR_MIPMAP_LINEAR`, the usual implementation default).
pub(crate) fn mip_sampler(s: Option<&json::texture::Sampler>) -> MipSampler {
    use json::texture::{MagFilter, MinFilter};
    let Some(s) = s else {
        return MipSampler::default();
    };
    let w = |m: &Checked<json::texture::WrappingMode>| match m {
        Checked::Valid(m) => wrap(m.as_gl_enum()),
        Checked::Invalid => lumen_render::shade::Wrap::Repeat,
    };
    let (min, mip) = match s.min_filter {
        Some(Checked::Valid(MinFilter::Nearest)) => (Filter::Nearest, None),
        Some(Checked::Valid(MinFilter::Linear)) => (Filter::Linear, None),
        Some(Checked::Valid(MinFilter::NearestMipmapNearest)) => {
            (Filter::Nearest, Some(Filter::Nearest))
        }
        Some(Checked::Valid(MinFilter::LinearMipmapNearest)) => {
            (Filter::Linear, Some(Filter::Nearest))
        }
        Some(Checked::Valid(MinFilter::NearestMipmapLinear)) => {
            (Filter::Nearest, Some(Filter::Linear))
        }
        _ => (Filter::Linear, Some(Filter::Linear)),
    };
    MipSampler {
        wrap_u: w(&s.wrap_s),
        wrap_v: w(&s.wrap_t),
        mag: match s.mag_filter {
            Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
            _ => Filter::Linear,
        },
        min,
        mip,
    }
}

/// `KHR_texture_transform` from its JSON: `(texCoord override, matrix)`,
/// `None` when absent or not finite.
fn transform_json(v: &json::Value) -> Option<(Option<u32>, Mat3)> {
    let f = |k: &str, d: f32| {
        v.get(k)
            .and_then(json::Value::as_f64)
            .map_or(d, |x| x as f32)
    };
    let pair = |k: &str, d: [f32; 2]| {
        v.get(k)
            .and_then(json::Value::as_array)
            .and_then(|a| Some([a.first()?.as_f64()? as f32, a.get(1)?.as_f64()? as f32]))
            .unwrap_or(d)
    };
    let m = texture_transform(
        Vec2::from_array(pair("offset", [0.0, 0.0])),
        f("rotation", 0.0),
        Vec2::from_array(pair("scale", [1.0, 1.0])),
    );
    let set = v
        .get("texCoord")
        .and_then(json::Value::as_u64)
        .and_then(|s| u32::try_from(s).ok());
    m.is_finite().then_some((set, m))
}

impl Builder<'_> {
    /// Image `index` decoded once: its size read from the header and
    /// checked ([`check_size`]) before the pixels are decoded, then stored
    /// as RGBA8 (16-bit channels rounded to 8) with its mip chain.
    pub(crate) fn mip_image(&mut self, index: usize) -> Result<Arc<MipImage>, ErrorKind> {
        if let Some(i) = self.images.get(&index) {
            return Ok(i.clone());
        }
        let img = self
            .root
            .images
            .get(index)
            .ok_or_else(|| data(format!("image {index} does not exist")))?;
        let what = format!("image {index}");
        let bytes: Vec<u8> = match (&img.uri, img.buffer_view) {
            (Some(uri), _) => source::read_uri(uri, self.base, &what, self.reader.budget)?,
            (None, Some(v)) => self.reader.view_bytes(v.value(), &what)?.to_vec(),
            (None, None) => return Err(data(format!("{what} has neither uri nor bufferView"))),
        };
        let err = |message: String| ErrorKind::Image { index, message };
        let reader = image::ImageReader::new(Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| err(e.to_string()))?;
        let (w, h) = reader.into_dimensions().map_err(|e| err(e.to_string()))?;
        check_size(w, h).map_err(|e| err(e.to_string()))?;
        let decoded = image::load_from_memory(&bytes).map_err(|e| err(e.to_string()))?;
        let rgba = decoded.to_rgba8();
        let (w, h) = rgba.dimensions();
        let mip = Arc::new(MipImage::new(w, h, rgba.into_raw()).map_err(|e| err(e.to_string()))?);
        self.images.insert(index, mip.clone());
        Ok(mip)
    }

    /// Texture `index` as a material uses it (`tex_coord` and the
    /// extension's override; sets other than 0 and 1 fall back to 0 with a
    /// warning).
    fn texture_ref(
        &mut self,
        index: usize,
        tex_coord: u32,
        transform: Option<(Option<u32>, Mat3)>,
        what: &str,
    ) -> Result<TextureRef, ErrorKind> {
        let t = self
            .root
            .textures
            .get(index)
            .ok_or_else(|| data(format!("texture {index} does not exist")))?;
        let image = self.mip_image(t.source.value())?;
        let sampler = mip_sampler(t.sampler.and_then(|s| self.root.samplers.get(s.value())));
        let mut set = tex_coord;
        let mut matrix = None;
        if let Some((s, m)) = transform {
            if let Some(s) = s {
                set = s;
            }
            matrix = Some(m);
        }
        if set > 1 {
            self.warnings.push(crate::Warning::TexCoordSetUnsupported {
                texture: what.to_string(),
                set,
            });
            set = 0;
        }
        Ok(TextureRef {
            image,
            sampler,
            set,
            transform: matrix,
        })
    }

    fn info_ref(
        &mut self,
        info: &json::texture::Info,
        what: &str,
    ) -> Result<TextureRef, ErrorKind> {
        let tt = info
            .extensions
            .as_ref()
            .and_then(|e| e.texture_transform.as_ref())
            .and_then(|tt| {
                let m = texture_transform(
                    Vec2::from_array(tt.offset.0),
                    tt.rotation.0,
                    Vec2::from_array(tt.scale.0),
                );
                m.is_finite().then_some((tt.tex_coord, m))
            });
        self.texture_ref(info.index.value(), info.tex_coord, tt, what)
    }

    /// The material `m` (index `i`) as authored, from its factors `p`
    /// (before any Phong-mapping adjustment) and its textures.
    // `PbrSurface` is another crate's struct: built from its default, never
    // with struct-literal syntax.
    #[allow(clippy::field_reassign_with_default)]
    pub(crate) fn pbr_surface(
        &mut self,
        i: usize,
        m: &json::Material,
        p: &PbrMaterial,
    ) -> Result<PbrSurface, ErrorKind> {
        let pbr = &m.pbr_metallic_roughness;
        let what = format!("material {i}");
        let mut s = PbrSurface::default();
        s.factors = MetallicRoughness {
            base_color: Color::new(p.base_color[0], p.base_color[1], p.base_color[2]),
            metallic: p.metallic,
            roughness: p.roughness,
            ior: p.ior,
            specular_factor: p.specular_factor,
            specular_color: Color::from_array(p.specular_color),
        }
        .sanitized();
        s.alpha = if p.base_color[3].is_finite() {
            p.base_color[3].clamp(0.0, 1.0)
        } else {
            1.0
        };
        let strength = if p.emissive_strength.is_finite() {
            p.emissive_strength.max(0.0)
        } else {
            1.0
        };
        s.emissive = Color::from_array(p.emissive.map(|e| {
            if e.is_finite() {
                e.clamp(0.0, 1.0)
            } else {
                0.0
            }
        })) * strength;
        if let Some(info) = &pbr.base_color_texture {
            s.base_color_texture = Some(self.info_ref(info, &what)?);
        }
        if let Some(info) = &pbr.metallic_roughness_texture {
            s.metallic_roughness_texture = Some(self.info_ref(info, &what)?);
        }
        if let Some(info) = &m.emissive_texture {
            s.emissive_texture = Some(self.info_ref(info, &what)?);
        }
        if let Some(sp) = m.extensions.as_ref().and_then(|e| e.specular.as_ref()) {
            if let Some(info) = &sp.specular_texture {
                s.specular_texture = Some(self.info_ref(info, &what)?);
            }
            if let Some(info) = &sp.specular_color_texture {
                s.specular_color_texture = Some(self.info_ref(info, &what)?);
            }
        }
        if let Some(n) = &m.normal_texture {
            let tt = n
                .extensions
                .as_ref()
                .and_then(|e| e.others.get("KHR_texture_transform"))
                .and_then(transform_json);
            let t = self.texture_ref(n.index.value(), n.tex_coord, tt, &what)?;
            let scale = if n.scale.is_finite() { n.scale } else { 1.0 };
            s.normal_texture = Some((t, scale));
        }
        if let Some(o) = &m.occlusion_texture {
            let tt = o
                .extensions
                .as_ref()
                .and_then(|e| e.others.get("KHR_texture_transform"))
                .and_then(transform_json);
            let t = self.texture_ref(o.index.value(), o.tex_coord, tt, &what)?;
            let k = o.strength.0;
            s.occlusion_texture = Some((
                t,
                if k.is_finite() {
                    k.clamp(0.0, 1.0)
                } else {
                    1.0
                },
            ));
        }
        Ok(s)
    }
}

/// Reads `TEXCOORD_0`, `TEXCOORD_1` and `TANGENT` of a primitive (each
/// checked to have one entry per position), gathered through `corners`
/// when the mesh was unshared for flat normals.
pub(crate) fn read_vertices(
    r: &crate::accessor::Reader<'_>,
    p: &json::mesh::Primitive,
    here: &str,
    n: usize,
) -> Result<PbrVertices, ErrorKind> {
    use json::accessor::Type;
    use json::mesh::Semantic;
    let attr = |s: Semantic| p.attributes.get(&Checked::Valid(s)).map(|i| i.value());
    let len = |what: &str, l: usize| {
        if l == n {
            Ok(())
        } else {
            Err(data(format!(
                "{here}: {what} has {l} elements but POSITION has {n}"
            )))
        }
    };
    let mut out = PbrVertices::default();
    for set in 0..2u32 {
        if let Some(i) = attr(Semantic::TexCoords(set)) {
            let (_, t) = r.elements_as(
                i,
                &format!("{here} TEXCOORD_{set}"),
                &[Type::Vec2],
                Vec2::from_slice,
            )?;
            len("TEXCOORD", t.len())?;
            out.uv[set as usize] = Some(t);
        }
    }
    if let Some(i) = attr(Semantic::Tangents) {
        let (_, t) = r.elements_as(i, &format!("{here} TANGENT"), &[Type::Vec4], |c| {
            let t = Vec4::from_slice(c);
            if t.is_finite() { t } else { Vec4::ZERO }
        })?;
        len("TANGENT", t.len())?;
        out.tangents = Some(t);
    }
    Ok(out)
}

/// The attributes of `v` for the corners `indices` (a mesh unshared by
/// `Mesh::flat_shaded`).
pub(crate) fn gather(v: &PbrVertices, indices: &[u32]) -> PbrVertices {
    let g = |a: &Option<Vec<Vec2>>| {
        a.as_ref()
            .map(|a| indices.iter().map(|&i| a[i as usize]).collect())
    };
    PbrVertices {
        uv: [g(&v.uv[0]), g(&v.uv[1])],
        tangents: v
            .tangents
            .as_ref()
            .map(|t| indices.iter().map(|&i| t[i as usize]).collect()),
    }
}

/// MikkTSpace tangents of `mesh` (its normals) for texture coordinates
/// `uv`, through the `bevy_mikktspace` crate (a safe port of Mikkelsen's
/// reference implementation, byte-identical to it on x86), with the
/// bitangent sign `w` negated because glTF's texture `v` axis points down
/// the image. `None` when the mesh has no normals or the lengths disagree.
pub(crate) fn mikktspace(mesh: &Mesh, uv: &[Vec2]) -> Option<Vec<Vec4>> {
    struct Geo<'a> {
        mesh: &'a Mesh,
        normals: &'a [lumen_math::Vec3],
        uv: &'a [Vec2],
        out: Vec<Vec4>,
    }
    impl Geo<'_> {
        fn at(&self, face: usize, vert: usize) -> usize {
            self.mesh.indices[face * 3 + vert] as usize
        }
    }
    impl bevy_mikktspace::Geometry for Geo<'_> {
        fn num_faces(&self) -> usize {
            self.mesh.indices.len() / 3
        }
        fn num_vertices_of_face(&self, _face: usize) -> usize {
            3
        }
        fn position(&self, face: usize, vert: usize) -> [f32; 3] {
            self.mesh.positions[self.at(face, vert)].to_array()
        }
        fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
            self.normals[self.at(face, vert)].to_array()
        }
        fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
            self.uv[self.at(face, vert)].to_array()
        }
        fn set_tangent(
            &mut self,
            ts: Option<bevy_mikktspace::TangentSpace>,
            face: usize,
            vert: usize,
        ) {
            if let Some(ts) = ts {
                let i = self.at(face, vert);
                // glTF's v runs down the image, MikkTSpace's bitangent
                // along +v: the sign is negated (as three.js's
                // computeMikkTSpaceTangents does for glTF).
                let [x, y, z, w] = ts.tangent_encoded();
                self.out[i] = Vec4::new(x, y, z, -w);
            }
        }
    }
    let normals = mesh.normals.as_deref()?;
    let n = mesh.positions.len();
    if normals.len() != n || uv.len() != n || mesh.indices.iter().any(|&i| i as usize >= n) {
        return None;
    }
    let mut g = Geo {
        mesh,
        normals,
        uv,
        out: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); n],
    };
    bevy_mikktspace::generate_tangents(&mut g).ok()?;
    Some(g.out)
}
