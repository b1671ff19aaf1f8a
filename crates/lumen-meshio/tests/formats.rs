//! Small files of each format, written here: what is read, and how it maps
//! onto lumen's scene.

use std::path::Path;

use lumen_meshio::{At, Format, LoadOptions, load, load_slice};
use lumen_render::math::budget::Budget;
use lumen_render::math::{Color, Vec3};
use lumen_render::shade::AlphaMode;
use lumen_render::{RenderOptions, render};

fn slice(bytes: &[u8], format: Format) -> Result<lumen_meshio::Loaded, lumen_meshio::MeshIoError> {
    load_slice(
        bytes,
        format,
        None,
        "test",
        &LoadOptions::default(),
        &Budget::default(),
    )
}

const CUBE_OBJ: &str = "\
mtllib cube.mtl
o cube
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl red
f 5/1 6/2 7/3 8/4
f 2/1 1/2 4/3 3/4
f 6/1 2/2 3/3 7/4
f 1/1 5/2 8/3 4/4
f 8/1 7/2 3/3 4/4
f 1/1 2/2 6/3 5/4
";

const CUBE_MTL: &str = "\
newmtl red
Ka 0.1 0.0 0.0
Kd 0.8 0.1 0.1
Ks 0.5 0.5 0.5
Ns 32
Ke 0.0 0.0 0.05
d 1
map_Kd checker.png
";

fn write_checker(path: &Path) {
    let img = image::RgbaImage::from_fn(4, 4, |x, y| {
        if (x + y) % 2 == 0 {
            image::Rgba([255, 255, 255, 255])
        } else {
            image::Rgba([0, 0, 0, 255])
        }
    });
    img.save(path).unwrap();
}

#[test]
fn obj_with_mtl_and_texture_renders_with_its_phong_material() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(dir.path().join("cube.mtl"), CUBE_MTL).unwrap();
    write_checker(&dir.path().join("checker.png"));
    let loaded = load(&dir.path().join("cube.obj"), &LoadOptions::default()).unwrap();
    assert!(
        loaded.warnings.iter().all(|w| !w.contains("map_Kd")),
        "{:?}",
        loaded.warnings
    );
    assert_eq!(loaded.scene.objects.len(), 1);
    let obj = &loaded.scene.objects[0];
    assert_eq!(obj.mesh.triangle_count(), 12);
    let m = obj.materials.front;
    assert_eq!(m.ambient, Color::new(0.1, 0.0, 0.0));
    assert_eq!(m.diffuse, Color::new(0.8, 0.1, 0.1));
    assert_eq!(m.specular, Color::splat(0.5));
    assert_eq!(m.shininess, 32.0);
    assert_eq!(m.emission, Color::new(0.0, 0.0, 0.05));
    assert!(obj.texture.is_some());
    assert_eq!(obj.alpha_mode, AlphaMode::Opaque);
    // Computed normals with 60 degree creases: a cube keeps flat faces,
    // every normal is one of the six axes.
    let normals = obj.mesh.normals.as_ref().unwrap();
    for n in normals {
        assert!(n.abs().max_element() > 0.999, "{n}");
    }
    assert_eq!(loaded.info.materials, 1);
    assert_eq!(loaded.info.textured, 1);
    // Renders: the cube covers the centre, the corner is background.
    let opts = RenderOptions::default().with_size(64, 64);
    let img = render(&loaded.scene, &loaded.default_camera, &opts).unwrap();
    let c = img.get_pixel(32, 32).0;
    assert!(c[0] > 0 || c[1] > 0 || c[2] > 0, "{c:?}");
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0, 255]);
}

#[test]
fn mtl_and_textures_outside_the_folder_are_refused_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("model");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(dir.path().join("secret.mtl"), CUBE_MTL).unwrap();
    let text = CUBE_OBJ.replace("mtllib cube.mtl", "mtllib ../secret.mtl");
    std::fs::write(sub.join("cube.obj"), text).unwrap();
    let loaded = load(&sub.join("cube.obj"), &LoadOptions::default()).unwrap();
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("leaves the model's folder")),
        "{:?}",
        loaded.warnings
    );
    assert_eq!(
        loaded.scene.objects[0].materials.front.diffuse,
        Color::splat(0.8)
    );
    // An absolute path, and a device, are never read.
    let text = CUBE_OBJ.replace("mtllib cube.mtl", "mtllib /dev/zero");
    std::fs::write(sub.join("cube.obj"), text).unwrap();
    let loaded = load(&sub.join("cube.obj"), &LoadOptions::default()).unwrap();
    assert!(loaded.warnings.iter().any(|w| w.contains("/dev/zero")));
}

#[test]
fn obj_attributes_and_polygons() {
    let text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\n\
                vn 0 0 1\nvt 0 0\nvt 1 1\nf 1/1/1 2/1/1 3/2/1 4/2/1\n";
    let l = slice(text.as_bytes(), Format::Obj).unwrap();
    let mesh = &l.scene.objects[0].mesh;
    assert_eq!(mesh.triangle_count(), 2);
    assert!(mesh.normals.as_ref().unwrap().iter().all(|n| *n == Vec3::Z));
    assert!(mesh.colors.is_some());
    // OBJ's v = 1 is the image's top row: lumen's v = 0.
    assert!(mesh.uvs.as_ref().unwrap().iter().any(|uv| uv.y == 0.0));
    assert_eq!(l.info.with_normals, 1);
}

#[test]
fn translucent_mtl_is_blended() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("a.obj"),
        "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glass\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("a.mtl"),
        "newmtl glass\nKd 1 1 1\nTr 0.75\n",
    )
    .unwrap();
    let l = load(&dir.path().join("a.obj"), &LoadOptions::default()).unwrap();
    assert_eq!(l.scene.objects[0].materials.front.alpha, 0.25);
    assert_eq!(l.scene.objects[0].alpha_mode, AlphaMode::Blend);
}

const PLY_ASCII: &str = "ply
format ascii 1.0
comment a coloured square
element vertex 4
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
element face 1
property list uchar int vertex_indices
end_header
0 0 0 255 0 0
1 0 0 0 255 0
1 1 0 0 0 255
0 1 0 255 255 255
4 0 1 2 3
";

fn ply_binary(little: bool) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_{}_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
         element face 1\nproperty list uchar uint vertex_indices\nend_header\n",
        if little { "little" } else { "big" }
    )
    .into_bytes();
    let f = |b: &mut Vec<u8>, v: f32| {
        b.extend(if little {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        });
    };
    for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for v in p {
            f(&mut b, v);
        }
        for v in [0.0, 0.0, 1.0] {
            f(&mut b, v);
        }
    }
    b.push(3);
    for i in 0u32..3 {
        b.extend(if little {
            i.to_le_bytes()
        } else {
            i.to_be_bytes()
        });
    }
    b
}

#[test]
fn ply_ascii_and_binary() {
    let l = slice(PLY_ASCII.as_bytes(), Format::Ply).unwrap();
    let mesh = &l.scene.objects[0].mesh;
    assert_eq!(mesh.triangle_count(), 2);
    assert_eq!(mesh.colors.as_ref().unwrap()[0], Color::new(1.0, 0.0, 0.0));
    assert_eq!(l.info.format, "PLY ascii");
    for little in [true, false] {
        let l = slice(&ply_binary(little), Format::Ply).unwrap();
        let mesh = &l.scene.objects[0].mesh;
        assert_eq!(mesh.triangle_count(), 1);
        assert_eq!(mesh.positions[1], Vec3::X);
        assert_eq!(mesh.normals.as_ref().unwrap()[2], Vec3::Z);
    }
}

fn stl_binary(header: &[u8; 5]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b[..5].copy_from_slice(header);
    b.extend(2u32.to_le_bytes());
    let tris = [
        [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];
    for t in tris {
        b.extend([0u8; 12]);
        for v in t {
            for c in v {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

#[test]
fn stl_ascii_and_binary_even_with_solid_in_the_header() {
    let ascii = "solid sq\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  \
                 vertex 1 1 0\n endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  \
                 vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid sq\n";
    for (bytes, variant) in [
        (ascii.as_bytes().to_vec(), "STL ASCII"),
        (stl_binary(b"hello"), "STL binary"),
        (stl_binary(b"solid"), "STL binary"),
    ] {
        let l = slice(&bytes, Format::Stl).unwrap();
        let mesh = &l.scene.objects[0].mesh;
        assert_eq!(mesh.triangle_count(), 2, "{variant}");
        // Shared positions: the square's 4 corners, one smooth normal.
        assert_eq!(mesh.vertex_count(), 4, "{variant}");
        assert!(
            mesh.normals
                .as_ref()
                .unwrap()
                .iter()
                .all(|n| (*n - Vec3::Z).length() < 1e-6)
        );
        assert_eq!(l.info.format, variant);
    }
}

#[test]
fn errors_name_the_line_or_byte() {
    let cases: &[(&[u8], Format, Option<At>, &str)] = &[
        (
            b"v 0 0 0\nv 1 0\n",
            Format::Obj,
            Some(At::Line(2)),
            "v x y z",
        ),
        (
            b"v 0 0 0\nf 1 2 3\n",
            Format::Obj,
            Some(At::Line(2)),
            "out of range",
        ),
        (b"v 0 0 \xff\n", Format::Obj, Some(At::Byte(6)), "UTF-8"),
        (
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
              property float z\nend_header\n0 0 zero\n",
            Format::Ply,
            Some(At::Line(8)),
            "",
        ),
        (
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
            Format::Stl,
            Some(At::Line(4)),
            "vertex x y z",
        ),
        (
            &[0u8; 90],
            Format::Stl,
            Some(At::Byte(80)),
            "promises 0 triangles",
        ),
    ];
    for (bytes, format, at, text) in cases {
        let e = slice(bytes, *format).unwrap_err();
        assert_eq!(e.at, *at, "{e}");
        assert!(e.to_string().contains(text), "{e}");
        assert!(!e.to_string().contains('\n'));
        assert!(e.to_string().starts_with("test: "));
    }
}
