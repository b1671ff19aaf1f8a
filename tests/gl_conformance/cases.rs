//! The built-in cases of `tests/gl_conformance.rs`: the scene every case
//! starts from, the lights, materials, transforms and meshes they combine,
//! and the lists of lighting, geometry and glTF cases. Moved from that
//! file (over 1700 lines).

use super::*;

/// The scene every built-in case starts from: a small image, dim materials
/// (so that few pixels saturate and comparisons stay sensitive), a clear
/// colour no lit pixel is likely to have.
pub(super) const BASE: &str = "\
size 160 120
clear 0.05 0.1 0.2
perspective 35 auto 1 10
lookat 0 0 4  0 0 0  0 1 0
lightmodel_ambient 0.1 0.1 0.1
material front ambient 0.2 0.2 0.2
material front diffuse 0.6 0.5 0.4
material front specular 0.4 0.4 0.4
material front shininess 20
frames 0
";

pub(super) const SPHERE: MeshSpec = MeshSpec::Mkmesh(&["uvsphere", "32", "24"]);
pub(super) const SPHERE_FINE: MeshSpec = MeshSpec::Mkmesh(&["uvsphere", "64", "48"]);
pub(super) const ICO: MeshSpec = MeshSpec::Mkmesh(&["icosphere", "2"]);
pub(super) const PLANE: MeshSpec = MeshSpec::Mkmesh(&["plane", "12", "--size", "3"]);

/// A flat grid in the XY plane facing +Z whose vertex normals tilt every
/// which way (and are not unit length): flat shading shows which vertex is
/// the provoking one, smooth shading shows the normalisation.
pub(super) fn tilted_grid() -> Mesh {
    let n = 10;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            positions.push(Vec3::new(2.4 * u - 1.2, 1.8 * v - 0.9, 0.0));
            let a = (i * 7 + j * 13) as f32;
            let tilt = Vec3::new(0.6 * a.sin(), 0.6 * (1.3 * a).cos(), 1.0);
            normals.push(tilt * (0.5 + ((i + j) % 3) as f32));
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32 + 2);
            indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    let mut m = Mesh::new(positions, indices);
    m.normals = Some(normals);
    m
}

/// Two overlapping quads at different depths, the far one drawn last: with
/// the depth test the near one wins, without it the far one.
pub(super) fn overlapping_quads() -> Mesh {
    let quad = |z: f32, dx: f32| {
        [
            Vec3::new(-0.8 + dx, -0.6, z),
            Vec3::new(0.6 + dx, -0.6, z),
            Vec3::new(0.6 + dx, 0.7, z),
            Vec3::new(-0.8 + dx, 0.7, z),
        ]
    };
    let mut positions = quad(0.5, -0.3).to_vec();
    positions.extend(quad(-0.5, 0.4));
    let normals = vec![Vec3::new(0.1, 0.2, 1.0); 8];
    let indices = vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7];
    let mut m = Mesh::new(positions, indices);
    m.normals = Some(normals);
    m
}

pub(super) const TILTED: MeshSpec = MeshSpec::Custom("tilted_grid", tilted_grid);
pub(super) const QUADS: MeshSpec = MeshSpec::Custom("overlapping_quads", overlapping_quads);

pub(super) const DIR: &str = "light 0 position -1 1 1 0\nlight 0 ambient 0.1 0.1 0.1\nlight 0 diffuse 0.8 0.8 0.8\nlight 0 specular 0.6 0.6 0.6";
pub(super) const POINT: &str =
    "light 0 position 1.2 1 2 1\nlight 0 diffuse 0.9 0.85 0.8\nlight 0 specular 0.7 0.7 0.7";
pub(super) const ATTEN: &str = "light 0 position -1 1.5 1.5 1\nlight 0 ambient 0.2 0.1 0.1\nlight 0 diffuse 1 0.9 0.8\nlight 0 specular 0.8 0.8 0.8\nlight 0 attenuation 0.4 0.25 0.12";
pub(super) const SPOT: &str = "light 0 position 0.4 0.5 3 1\nlight 0 ambient 0.05 0.05 0.05\nlight 0 diffuse 1 1 0.9\nlight 0 specular 0.6 0.6 0.6\nlight 0 spot_direction -0.1 -0.15 -1\nlight 0 spot_cutoff 18";
pub(super) const MULTI: &str = "\
light 0 position -1 1 1 0
light 0 diffuse 0.35 0.3 0.3
light 0 specular 0.3 0.3 0.3
light 1 position 1.5 -0.5 2 1
light 1 ambient 0 0 0.1
light 1 diffuse 0.2 0.4 0.7
light 1 specular 0.4 0.4 0.6
light 1 attenuation 0.6 0.2 0.08
light 2 position 0 2.5 1.5 1
light 2 diffuse 0.8 0.3 0.2
light 2 specular 0.7 0.7 0.7
light 2 spot_direction 0 -1 -0.6
light 2 spot_exponent 6
light 2 spot_cutoff 28
light 3 position 0.3 0 1 0
light 3 diffuse 0.1 0.2 0.1
light 3 specular 0.2 0.2 0.2";

/// A rotation about y by 30 degrees, then the scale (1.5, 0.6, 1), row-major.
pub(super) const NONUNIFORM: &str =
    "model 1.299038 0 0.5 0.1  0 0.6 0 -0.05  -0.75 0 0.866025 0  0 0 0 1";

/// Looking at the bowl from above and the side.
pub(super) const BOWL_VIEW: &str = "lookat 0.6 2.4 2.6  0 -0.1 0  0 1 0";
pub(super) const BACK_MATERIAL: &str = "\
two_side 1
material back ambient 0.4 0.2 0.1
material back diffuse 0.9 0.6 0.2
material back specular 0.3 0.3 0.3
material back emission 0 0.03 0
material back shininess 5";

/// The inside of the bowl lit from below and behind, one-sided: back faces
/// keep their outward normals, so `n . l > 0` where `n . h <= 0`, and at
/// shininess 0 OpenGL still adds the full specular term there.
pub(super) const SHIN0_INSIDE: &str = "\
lookat 0.6 2.4 2.6  0 -0.1 0  0 1 0
light 0 position 0.2 -1 -1 0
light 0 diffuse 0.3 0.3 0.3
light 0 specular 0.5 0.45 0.4
material front specular 0.6 0.6 0.6
material front shininess 0";

/// One built-in case: a mesh and lines applied over [`BASE`].
pub(super) struct Case {
    pub(super) name: String,
    pub(super) mesh: MeshSpec,
    pub(super) lines: String,
}

pub(super) fn case(name: &str, mesh: MeshSpec, parts: &[&str]) -> Case {
    Case {
        name: name.to_owned(),
        mesh,
        lines: parts.join("\n"),
    }
}

/// `case` once per shading mode, named `NAME_MODE`.
pub(super) fn modes(
    out: &mut Vec<Case>,
    name: &str,
    mesh: MeshSpec,
    parts: &[&str],
    which: &[GlShade],
) {
    for s in which {
        let shade = format!("shade {}", s.keyword());
        let mut p = parts.to_vec();
        p.push(&shade);
        out.push(case(&format!("{name}_{}", s.keyword()), mesh, &p));
    }
}

use GlShade::{Flat, Phong, Smooth};
pub(super) const ALL: &[GlShade] = &[Flat, Smooth, Phong];

pub(super) fn lighting_cases() -> Vec<Case> {
    let mut c = Vec::new();
    modes(&mut c, "directional", SPHERE, &[DIR], ALL);
    modes(&mut c, "point", SPHERE, &[POINT], &[Smooth, Phong]);
    modes(&mut c, "attenuation", SPHERE, &[ATTEN], ALL);
    modes(
        &mut c,
        "spot_cutoff",
        SPHERE_FINE,
        &[SPOT],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "spot_exponent",
        SPHERE_FINE,
        &[SPOT, "light 0 spot_exponent 20", "light 0 spot_cutoff 40"],
        ALL,
    );
    modes(
        &mut c,
        "spot_cutoff_90",
        SPHERE,
        &[SPOT, "light 0 spot_cutoff 90", "light 0 spot_exponent 3"],
        &[Smooth],
    );
    // cutoff 180 is not a spot: the exponent and direction are ignored.
    modes(
        &mut c,
        "spot_cutoff_180",
        SPHERE,
        &[SPOT, "light 0 spot_cutoff 180", "light 0 spot_exponent 50"],
        &[Smooth],
    );
    // A spot cutoff on a directional light: the factor is the same for
    // every point (inside the cone here, with an exponent), or 0.
    let dir_spot = "light 0 position -0.5 0.4 1 0\nlight 0 ambient 0.15 0.1 0.1\nlight 0 diffuse 0.9 0.9 0.9\nlight 0 specular 0.5 0.5 0.5\nlight 0 spot_direction 0.3 -0.2 -1\nlight 0 spot_cutoff 60\nlight 0 spot_exponent 5";
    modes(
        &mut c,
        "spot_on_directional",
        SPHERE,
        &[dir_spot],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "spot_on_directional_outside",
        SPHERE,
        &[dir_spot, "light 0 spot_cutoff 10"],
        &[Smooth],
    );
    modes(&mut c, "multi_light", SPHERE_FINE, &[MULTI], ALL);
    let eight: String = (0..MAX_LIGHTS)
        .map(|i| {
            let a = i as f32 * 0.785;
            let w = if i % 2 == 0 { 0 } else { 1 };
            let mut s = format!(
                "light {i} position {} {} 1.5 {w}\nlight {i} diffuse {} 0.12 {}\nlight {i} specular 0.15 0.15 0.15\n",
                1.8 * a.cos(),
                1.8 * a.sin(),
                0.05 + 0.02 * i as f32,
                0.2 - 0.02 * i as f32
            );
            if w == 1 {
                s.push_str(&format!("light {i} attenuation 0.5 0.2 0.1\n"));
            }
            if i == 3 {
                s.push_str("light 3 spot_direction -0.5 -0.5 -1\nlight 3 spot_cutoff 35\nlight 3 spot_exponent 4\n");
            }
            s
        })
        .collect();
    modes(&mut c, "eight_lights", SPHERE, &[&eight], &[Smooth, Phong]);
    let local = "local_viewer 1\nmaterial front shininess 12\nlookat 0 0 2.6  0 0 0  0 1 0\nperspective 60 auto 0.5 10";
    modes(
        &mut c,
        "local_viewer",
        SPHERE_FINE,
        &[POINT, local],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "infinite_viewer",
        SPHERE_FINE,
        &[
            POINT,
            "material front shininess 12\nlookat 0 0 2.6  0 0 0  0 1 0\nperspective 60 auto 0.5 10",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "emission",
        SPHERE,
        &[DIR, "material front emission 0.25 0.05 0.15"],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "global_ambient_only",
        SPHERE,
        &[
            "light 0 enable 0",
            "lightmodel_ambient 0.6 0.4 0.3",
            "material front emission 0.05 0.1 0",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "shininess_0",
        SPHERE,
        &[
            DIR,
            "material front specular 0.2 0.25 0.3",
            "material front shininess 0",
        ],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "shininess_0_n_dot_h_negative",
        MeshSpec::Bowl,
        &[SHIN0_INSIDE],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "shininess_128",
        SPHERE_FINE,
        &[
            DIR,
            "material front specular 0.9 0.9 0.9",
            "material front shininess 128",
        ],
        &[Smooth, Phong],
    );
    // Light positions given in eye space, with the camera off-axis.
    let eye = "lightspace eye\nlookat 2 1.5 3  0 0 0  0 1 0";
    modes(
        &mut c,
        "eye_space_lights",
        SPHERE_FINE,
        &[MULTI, eye],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "world_space_lights",
        SPHERE_FINE,
        &[MULTI, "lookat 2 1.5 3  0 0 0  0 1 0"],
        &[Smooth],
    );
    c
}

pub(super) fn geometry_cases() -> Vec<Case> {
    let mut c = Vec::new();
    modes(
        &mut c,
        "nonuniform_scale",
        SPHERE_FINE,
        &[MULTI, NONUNIFORM],
        ALL,
    );
    modes(
        &mut c,
        "nonunit_normals",
        TILTED,
        &[ATTEN, "material front shininess 8"],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "normalize_0_unit",
        SPHERE,
        &[DIR, "normalize 0", "lookat 1 0.5 3.5  0 0 0  0 1 0"],
        &[Smooth],
    );
    modes(
        &mut c,
        "ortho",
        SPHERE,
        &[POINT, "ortho -1.6 1.6 -1.2 1.2 1 10"],
        &[Flat, Smooth, Phong],
    );
    // An off-centre frustum as a raw matrix, and a raw view matrix (a
    // rotation about x by 20 degrees, then 4 back).
    modes(
        &mut c,
        "raw_matrices",
        SPHERE,
        &[
            MULTI,
            "projection 2.8 0 0.3 0  0 3.5 -0.2 0  0 0 -1.2222 -2.2222  0 0 -1 0",
            "view 1 0 0 0  0 0.939693 -0.342020 0  0 0.342020 0.939693 -4  0 0 0 1",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_two_sided",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL],
        ALL,
    );
    modes(
        &mut c,
        "bowl_one_sided",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, "material back diffuse 1 0 0"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_back",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "cull back"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_front",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "cull front"],
        &[Flat, Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_front_and_back",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, "cull front_and_back"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_front_face_cw",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "front_face cw"],
        &[Flat, Smooth],
    );
    modes(&mut c, "depth_test_on", QUADS, &[DIR], &[Smooth]);
    modes(
        &mut c,
        "depth_test_off",
        QUADS,
        &[DIR, "depth_test 0"],
        &[Smooth],
    );
    modes(&mut c, "icosphere", ICO, &[MULTI], &[Flat, Smooth]);
    let plane = "lookat 0 2.5 3  0 0 0  0 1 0\nlight 0 position 0 1.2 0.3 1\nlight 0 diffuse 1 1 1\nlight 0 spot_direction 0.2 -1 0.1\nlight 0 spot_cutoff 35\nlight 0 spot_exponent 2\nlight 0 attenuation 1 0.3 0";
    modes(&mut c, "plane_spot", PLANE, &[plane], &[Smooth, Phong]);
    c
}

pub(super) fn gltf_cases() -> Vec<Case> {
    let mut c = Vec::new();
    // Duck: about 1.6 units tall, its base at y = 0.1.
    let duck = "lookat 1.5 1.6 2.6  0.1 0.85 0  0 1 0\nsize 200 160";
    modes(
        &mut c,
        "gltf_duck",
        MeshSpec::Gltf("Duck/Duck.glb"),
        &[MULTI, duck],
        &[Flat, Smooth, Phong],
    );
    let suzanne = "lookat 0.5 0.4 3.4  0 0 0  0 1 0\nsize 200 160";
    modes(
        &mut c,
        "gltf_suzanne",
        MeshSpec::Gltf("Suzanne/Suzanne.gltf"),
        &[
            MULTI,
            suzanne,
            "two_side 1",
            "material back diffuse 0.8 0.2 0.2",
        ],
        &[Flat, Smooth],
    );
    let boxv = "lookat 1.2 1 1.6  0 0 0  0 1 0\ncull back";
    modes(
        &mut c,
        "gltf_box",
        MeshSpec::Gltf("Box/Box.glb"),
        &[MULTI, boxv],
        &[Flat, Smooth],
    );
    // 2CylinderEngine, normalised by the model matrix as in real_engine.scene.
    let engine = "size 320 200\nperspective 40 auto 0.1 20\nlookat 1.2 0.9 2.4  0 0 0  0 1 0\nmodel 0.002690 0 0 0  0 0.002690 0 0.118  0 0 0.002690 0.016  0 0 0 1\nmaterial front shininess 40";
    modes(
        &mut c,
        "gltf_engine",
        MeshSpec::Gltf("2CylinderEngine/2CylinderEngine.glb"),
        &[
            DIR,
            "light 1 position 1 0.5 0.2 0\nlight 1 diffuse 0.4 0.4 0.45\nlight 1 specular 0.3 0.3 0.3",
            engine,
        ],
        &[Smooth],
    );
    c
}

/// The conversion of a case's GL state to lumen's, on the case pieces above.
#[test]
fn conversion_maps_gl_state_to_lumen() {
    use lumen_render::shade::{FlatSource, Shading};
    let text = format!(
        "{BASE}{MULTI}\nshade flat\nlightspace eye\ntwo_side 1\nlocal_viewer 1\ncull front\nfront_face cw\n{BACK_MATERIAL}\n"
    );
    let s = GlScene::parse(&text, "t").expect("parses");
    let quad = overlapping_quads();
    let l = s.to_lumen(&quad);
    assert_eq!(l.options.shading, Shading::Flat(FlatSource::LastVertex));
    assert_eq!(l.options.light_model.ambient.r, 0.1);
    assert!(l.options.light_model.two_sided && l.options.light_model.local_viewer);
    assert_eq!(l.options.culling, lumen_render::Culling::Front);
    assert_eq!((l.options.width, l.options.height), (160, 120));
    assert!(l.scene.lights.is_empty());
    assert_eq!(l.scene.camera_lights.len(), 4);
    assert_eq!(l.scene.camera_lights[1].attenuation.linear, 0.2);
    let o = &l.scene.objects[0];
    assert_eq!(o.materials.back.diffuse.g, 0.6);
    assert_eq!(o.materials.back.shininess, 5.0);
    // front_face cw: the triangles as given, clockwise fronts.
    assert_eq!(&o.mesh.indices[..3], &[0, 1, 2]);
    assert_eq!(o.front_face, lumen_render::raster::FrontFace::Cw);
    assert!(l.notes.is_empty());
    // The rendered image has the scene's size, and the clear colour in a
    // corner.
    let img = l.render().expect("renders");
    assert_eq!(img.dimensions(), (160, 120));
    let c = img.get_pixel(0, 0).0;
    assert_eq!([c[0], c[1], c[2]], [13, 26, 51]);
    // normalize 0 is GL_NORMALIZE off, which lumen reproduces (no note).
    assert!(l.options.normalize);
    let s = GlScene::parse("normalize 0\n", "t").expect("parses");
    let l = s.to_lumen(&tilted_grid());
    assert!(!l.options.normalize && l.notes.is_empty());
}
