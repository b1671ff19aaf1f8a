//! lumen for Python: the PyPI package `lumen-render`, imported as
//! `lumen_render`. It sits on top of the crate ladder, beside the command
//! (lumen-render-cli, whose input dispatch and batch runner it calls), and
//! mirrors the facade (lumen-render): scenes of meshes from NumPy arrays,
//! materials, lights and cameras, rendered to NumPy arrays (RGBA `uint8`,
//! depth `float32`, object IDs `uint32`), with the GIL released while
//! rendering. Errors are Python exceptions carrying lumen's messages
//! ([`LumenError`], or `ValueError` for bad arrays).
//!
//! Built by maturin (`pip install ./crates/lumen-py`); its tests are pytest
//! (`crates/lumen-py/tests`). From Python:
//!
//! ```python
//! import numpy as np, lumen_render as lr
//! rgba = lr.render("model.glb", 256, 256)               # (256, 256, 4) uint8
//! rgba, depth, ids = lr.render("model.glb", 256, 256, depth=True, ids=True)
//! mesh = lr.Mesh.from_arrays(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]])
//! scene = lr.Scene()
//! scene.add(mesh, lr.Material(diffuse=(0.8, 0.2, 0.1)))
//! scene.add_light(lr.Light.directional((0, 0, 1)))
//! img = scene.render(128, 128, camera=lr.Camera.look_at((0.3, 0.3, 3), (0.3, 0.3, 0)))
//! ```

use std::path::PathBuf;

use ::lumen_render::light::{Attenuation, Light as LLight, Material as LMaterial, Materials};
use ::lumen_render::math::{Color, Mat4, Mesh as LMesh, NormalWeighting, Vec3};
use ::lumen_render::passes::{linear_depth, object_ids};
use ::lumen_render::shade::{DebugView, Encoding, Shading};
use ::lumen_render::views::{TURNTABLE_ELEVATION, orbit};
use ::lumen_render::{
    Camera as LCamera, FrameRenderer, Object, Projection, RenderOptions, Scene as LScene,
    try_resolve,
};
use lumen_render_cli::batch::{self, BatchConfig, DepthFormat, report::Record};
use lumen_render_cli::cli::{INPUT_EXTENSIONS, ShadingArg, check_size, load_input};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

pyo3::create_exception!(
    lumen_render,
    LumenError,
    PyException,
    "An error from lumen: its message names the file and what is wrong."
);

fn lumen_err(e: impl std::fmt::Display) -> PyErr {
    LumenError::new_err(e.to_string())
}

fn color3(c: (f32, f32, f32)) -> Color {
    Color::new(c.0, c.1, c.2)
}

/// A point as a Python tuple.
type Tuple3 = (f32, f32, f32);

fn vec3(v: (f32, f32, f32)) -> Vec3 {
    Vec3::new(v.0, v.1, v.2)
}

/// `numpy.ascontiguousarray(obj, dtype)` as an (N, cols) array.
fn array2<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    dtype: &str,
    name: &str,
    cols: &[usize],
) -> PyResult<PyReadonlyArray2<'py, T>> {
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("ascontiguousarray", (obj, dtype))?;
    let a = if a.getattr("ndim")?.extract::<usize>()? == 1
        && a.getattr("size")?.extract::<usize>()? == 0
    {
        a.call_method1("reshape", (0, cols[0]))?
    } else {
        a
    };
    let arr: PyReadonlyArray2<'py, T> = a.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a 2-D array of shape (N, {})",
            cols[0]
        ))
    })?;
    let shape = arr.as_array().shape().to_vec();
    if !cols.contains(&shape[1]) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (N, {}), got ({}, {})",
            cols.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(" or "),
            shape[0],
            shape[1]
        )));
    }
    Ok(arr)
}

/// A triangle mesh (object space).
#[pyclass(module = "lumen_render", frozen)]
#[derive(Clone)]
struct Mesh {
    mesh: LMesh,
}

#[pymethods]
impl Mesh {
    /// A mesh from `vertices` (N, 3), `faces` (M, 3) of vertex indices
    /// (counter-clockwise seen from the front), optional `normals` (N, 3)
    /// (else averaged from the faces, `N_v = sum N_i / |sum N_i|`) and
    /// `colors` (N, 3) or (N, 4) in [0, 1] (multiplying the diffuse colour).
    #[staticmethod]
    #[pyo3(signature = (vertices, faces, normals=None, colors=None))]
    fn from_arrays(
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let v = array2::<f32>(vertices, "float32", "vertices", &[3])?;
        let f = array2::<i64>(faces, "int64", "faces", &[3])?;
        let positions: Vec<Vec3> = v
            .as_array()
            .rows()
            .into_iter()
            .map(|r| Vec3::new(r[0], r[1], r[2]))
            .collect();
        if positions.iter().any(|p| !p.is_finite()) {
            return Err(PyValueError::new_err(
                "vertices: NaN or infinite coordinates",
            ));
        }
        let n = positions.len() as i64;
        let mut indices = Vec::with_capacity(f.as_array().len());
        for (t, r) in f.as_array().rows().into_iter().enumerate() {
            for &i in r {
                if !(0..n).contains(&i) {
                    return Err(PyValueError::new_err(format!(
                        "faces: triangle {t} refers to vertex {i}, but there are {n} vertices"
                    )));
                }
                indices.push(i as u32);
            }
        }
        let mut mesh = LMesh::new(positions, indices);
        match normals {
            Some(nrm) => {
                let a = array2::<f32>(nrm, "float32", "normals", &[3])?;
                let a = a.as_array();
                if a.nrows() as i64 != n {
                    return Err(PyValueError::new_err(format!(
                        "normals: {} rows for {n} vertices",
                        a.nrows()
                    )));
                }
                mesh.normals = Some(
                    a.rows()
                        .into_iter()
                        .map(|r| Vec3::new(r[0], r[1], r[2]))
                        .collect(),
                );
            }
            None => mesh.compute_vertex_normals(NormalWeighting::Uniform),
        }
        if let Some(c) = colors {
            let a = array2::<f32>(c, "float32", "colors", &[3, 4])?;
            let a = a.as_array();
            if a.nrows() as i64 != n {
                return Err(PyValueError::new_err(format!(
                    "colors: {} rows for {n} vertices",
                    a.nrows()
                )));
            }
            mesh.colors = Some(
                a.rows()
                    .into_iter()
                    .map(|r| Color::new(r[0], r[1], r[2]))
                    .collect(),
            );
        }
        mesh.validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { mesh })
    }

    /// A UV sphere of radius 1.
    #[staticmethod]
    #[pyo3(signature = (slices=32, stacks=16))]
    fn sphere(slices: u32, stacks: u32) -> Self {
        Self {
            mesh: ::lumen_render::math::uv_sphere(slices.clamp(3, 4096), stacks.clamp(2, 4096)),
        }
    }

    /// The cube from -1 to 1.
    #[staticmethod]
    fn cube() -> Self {
        Self {
            mesh: ::lumen_render::math::cube(),
        }
    }

    /// The number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    /// The number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.mesh.triangle_count()
    }

    fn __repr__(&self) -> String {
        format!(
            "Mesh(vertices={}, triangles={})",
            self.mesh.vertex_count(),
            self.mesh.triangle_count()
        )
    }
}

/// A material: the lecture's reflectances `k_a`, `k_d`, `k_s`, the
/// shininess exponent and the emission `e_cm`.
#[pyclass(module = "lumen_render", frozen)]
#[derive(Clone)]
struct Material {
    material: LMaterial,
}

#[pymethods]
impl Material {
    /// `ambient` defaults to `diffuse` (OpenGL's usual choice of equal
    /// ambient and diffuse reflectance).
    #[new]
    #[pyo3(signature = (diffuse=(0.8, 0.8, 0.8), ambient=None, specular=(0.0, 0.0, 0.0), shininess=0.0, emission=(0.0, 0.0, 0.0), alpha=1.0))]
    fn new(
        diffuse: (f32, f32, f32),
        ambient: Option<(f32, f32, f32)>,
        specular: (f32, f32, f32),
        shininess: f32,
        emission: (f32, f32, f32),
        alpha: f32,
    ) -> PyResult<Self> {
        if !(0.0..=128.0).contains(&shininess) {
            return Err(PyValueError::new_err(format!(
                "shininess {shininess} is not 0 to 128"
            )));
        }
        let mut m = LMaterial::matte(color3(diffuse));
        m.ambient = color3(ambient.unwrap_or(diffuse));
        m.specular = color3(specular);
        m.shininess = shininess;
        m.emission = color3(emission);
        m.alpha = alpha.clamp(0.0, 1.0);
        Ok(Self { material: m })
    }
}

/// A light: distant (`w = 0`), point (`w = 1`) or spot.
#[pyclass(module = "lumen_render", frozen)]
#[derive(Clone)]
struct Light {
    light: LLight,
}

#[pymethods]
impl Light {
    /// A distant light; `direction` points from the surface towards it.
    #[staticmethod]
    #[pyo3(signature = (direction, color=(1.0, 1.0, 1.0)))]
    fn directional(direction: (f32, f32, f32), color: (f32, f32, f32)) -> Self {
        Self {
            light: LLight::directional(vec3(direction), color3(color)),
        }
    }

    /// A point light, attenuated by `1 / (a + b d + c d^2)` with
    /// `attenuation = (a, b, c)` (default none).
    #[staticmethod]
    #[pyo3(signature = (position, color=(1.0, 1.0, 1.0), attenuation=(1.0, 0.0, 0.0)))]
    fn point(
        position: (f32, f32, f32),
        color: (f32, f32, f32),
        attenuation: (f32, f32, f32),
    ) -> Self {
        let mut a = Attenuation::NONE;
        (a.constant, a.linear, a.quadratic) = attenuation;
        Self {
            light: LLight::point(vec3(position), color3(color)).with_attenuation(a),
        }
    }

    /// An OpenGL spot light: cone half-angle `cutoff` degrees, falloff
    /// `cos^exponent phi`.
    #[staticmethod]
    #[pyo3(signature = (position, direction, cutoff=30.0, exponent=0.0, color=(1.0, 1.0, 1.0)))]
    fn spot(
        position: (f32, f32, f32),
        direction: (f32, f32, f32),
        cutoff: f32,
        exponent: f32,
        color: (f32, f32, f32),
    ) -> Self {
        Self {
            light: LLight::spot_cutoff(
                vec3(position),
                vec3(direction),
                lumen_render::math::Degrees(cutoff),
                exponent,
                color3(color),
            ),
        }
    }
}

/// A camera: a view matrix and a perspective projection.
#[pyclass(module = "lumen_render", frozen)]
#[derive(Clone)]
struct Camera {
    camera: LCamera,
}

#[pymethods]
impl Camera {
    /// `gluLookAt(eye, target, up)` with a vertical field of view `fovy`
    /// degrees and near and far planes.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=(0.0, 1.0, 0.0), fovy=45.0, near=0.1, far=100.0))]
    fn look_at(
        eye: (f32, f32, f32),
        target: (f32, f32, f32),
        up: (f32, f32, f32),
        fovy: f32,
        near: f32,
        far: f32,
    ) -> PyResult<Self> {
        if !(near > 0.0 && far > near && fovy > 0.0 && fovy < 180.0) {
            return Err(PyValueError::new_err(format!(
                "need 0 < near < far and 0 < fovy < 180, got near {near}, far {far}, fovy {fovy}"
            )));
        }
        let camera = LCamera::look_at(vec3(eye), vec3(target), vec3(up), fovy).with_projection(
            Projection::Perspective {
                fovy_deg: fovy,
                aspect: None,
                near,
                far: Some(far),
            },
        );
        Ok(Self { camera })
    }

    /// The turntable camera of `lumen batch`: around the scene's bounds at
    /// `azimuth` degrees (from +Z towards +X) and `elevation` degrees.
    #[staticmethod]
    #[pyo3(signature = (scene, azimuth=0.0, elevation=TURNTABLE_ELEVATION, aspect=1.0))]
    fn orbit(scene: &Scene, azimuth: f32, elevation: f32, aspect: f32) -> Self {
        Self {
            camera: orbit(scene.scene.bounds(), azimuth, elevation, aspect),
        }
    }

    /// The 4x4 view matrix (world to eye), row-major.
    fn view_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        mat4(py, &self.camera.view)
    }

    /// The 4x4 OpenGL projection matrix for an output of this aspect
    /// ratio, row-major.
    #[pyo3(signature = (aspect=1.0))]
    fn projection_matrix<'py>(&self, py: Python<'py>, aspect: f32) -> PyResult<Bound<'py, PyAny>> {
        mat4(py, &self.camera.projection.matrix(aspect))
    }

    /// The eye position in world space.
    #[getter]
    fn position(&self) -> (f32, f32, f32) {
        let p = self.camera.position();
        (p.x, p.y, p.z)
    }

    /// `(fovy degrees, near, far)` of a perspective camera (far `inf` for
    /// an infinite far plane), else `None`.
    #[getter]
    fn perspective(&self) -> Option<(f32, f32, f32)> {
        match self.camera.projection {
            Projection::Perspective {
                fovy_deg,
                near,
                far,
                ..
            } => Some((fovy_deg, near, far.unwrap_or(f32::INFINITY))),
            _ => None,
        }
    }
}

fn mat4<'py>(py: Python<'py>, m: &Mat4) -> PyResult<Bound<'py, PyAny>> {
    let rows: Vec<f32> = (0..4)
        .flat_map(|r| (0..4).map(move |c| m.col(c)[r]))
        .collect();
    Ok(PyArray1::from_vec(py, rows).reshape([4, 4])?.into_any())
}

/// A scene: objects (meshes with materials and transforms) and lights.
#[pyclass(module = "lumen_render")]
#[derive(Clone)]
struct Scene {
    scene: LScene,
    /// The input's own cameras (a loaded file's), for `camera=INDEX`.
    cameras: Vec<LCamera>,
    /// The input's render options (size ignored).
    options: RenderOptions,
}

#[pymethods]
impl Scene {
    /// An empty scene with this background colour (linear).
    #[new]
    #[pyo3(signature = (background=(0.0, 0.0, 0.0)))]
    fn new(background: (f32, f32, f32)) -> Self {
        let mut scene = LScene::new();
        scene.background = color3(background);
        Self {
            scene,
            cameras: Vec::new(),
            options: RenderOptions::default(),
        }
    }

    /// Adds an object and returns its ID in the `ids` mask (its index + 1).
    /// `transform` is a 4x4 model matrix (row-major, column vectors).
    #[pyo3(signature = (mesh, material=None, transform=None, name=None, double_sided=true))]
    fn add(
        &mut self,
        mesh: &Mesh,
        material: Option<&Material>,
        transform: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
        double_sided: bool,
    ) -> PyResult<usize> {
        let m = material.map_or_else(|| LMaterial::matte(Color::splat(0.8)), |m| m.material);
        let index = self.scene.objects.len();
        let mut object = Object::new(
            name.unwrap_or_else(|| format!("object{index}")),
            mesh.mesh.clone(),
            Materials::same(m),
        );
        if let Some(t) = transform {
            let a = array2::<f32>(t, "float32", "transform", &[4])?;
            let a = a.as_array();
            if a.nrows() != 4 || a.iter().any(|v| !v.is_finite()) {
                return Err(PyValueError::new_err(
                    "transform: expected a finite 4x4 matrix",
                ));
            }
            let cols: [[f32; 4]; 4] = std::array::from_fn(|c| std::array::from_fn(|r| a[[r, c]]));
            object = object.with_transform(Mat4::from_cols_array_2d(&cols));
        }
        object.double_sided = double_sided;
        self.scene.add(object);
        Ok(index + 1)
    }

    /// Adds a light: in world space, or with `eye_space=True` moving with
    /// the camera (a headlight).
    #[pyo3(signature = (light, eye_space=false))]
    fn add_light(&mut self, light: &Light, eye_space: bool) {
        if eye_space {
            self.scene.camera_lights.push(light.light);
        } else {
            self.scene.lights.push(light.light);
        }
    }

    /// The world-space bounds `((x0, y0, z0), (x1, y1, z1))`, or `None`.
    fn bounds(&self) -> Option<(Tuple3, Tuple3)> {
        self.scene
            .bounds()
            .map(|(a, b)| ((a.x, a.y, a.z), (b.x, b.y, b.z)))
    }

    /// The number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.scene.triangle_count()
    }

    /// The number of objects.
    #[getter]
    fn object_count(&self) -> usize {
        self.scene.objects.len()
    }

    /// Renders the scene; see the module's `render` for the arguments and
    /// the result.
    #[pyo3(signature = (width, height, camera=None, shading=None, azimuth=0.0, elevation=TURNTABLE_ELEVATION, ssaa=1, srgb=None, depth=false, ids=false, normals=false, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
        camera: Option<&Bound<'py, PyAny>>,
        shading: Option<&str>,
        azimuth: f32,
        elevation: f32,
        ssaa: u32,
        srgb: Option<bool>,
        depth: bool,
        ids: bool,
        normals: bool,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let req = Request {
            width,
            height,
            shading,
            azimuth,
            elevation,
            ssaa,
            srgb,
            depth,
            ids,
            normals,
            threads,
        };
        render_scene(py, self, camera, &req)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(objects={}, triangles={}, lights={})",
            self.scene.objects.len(),
            self.scene.triangle_count(),
            self.scene.lights.len() + self.scene.camera_lights.len()
        )
    }
}

struct Request<'a> {
    width: u32,
    height: u32,
    shading: Option<&'a str>,
    azimuth: f32,
    elevation: f32,
    ssaa: u32,
    srgb: Option<bool>,
    depth: bool,
    ids: bool,
    normals: bool,
    threads: Option<usize>,
}

fn parse_shading(s: &str) -> PyResult<ShadingArg> {
    <ShadingArg as clap::ValueEnum>::from_str(s, true).map_err(|_| {
        let names: Vec<String> = <ShadingArg as clap::ValueEnum>::value_variants()
            .iter()
            .filter_map(|v| clap::ValueEnum::to_possible_value(v).map(|p| p.get_name().to_owned()))
            .collect();
        PyValueError::new_err(format!(
            "unknown shading {s:?}: one of {}",
            names.join(", ")
        ))
    })
}

/// What one render produces.
struct Frame {
    color: Vec<u8>,
    depth: Option<Vec<f32>>,
    ids: Option<Vec<u32>>,
    normals: Option<Vec<u8>>,
}

fn render_scene<'py>(
    py: Python<'py>,
    scene: &Scene,
    camera: Option<&Bound<'py, PyAny>>,
    req: &Request<'_>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut options = scene.options;
    options.width = req.width;
    options.height = req.height;
    options.ssaa = req.ssaa;
    if let Some(s) = req.shading {
        options.shading = parse_shading(s)?.shading();
    }
    if let Some(srgb) = req.srgb {
        options.encoding = if srgb {
            Encoding::Srgb
        } else {
            Encoding::Linear
        };
    }
    options.threads = req.threads;
    check_size(options.width, options.height, options.ssaa).map_err(PyValueError::new_err)?;
    let aspect = req.width as f32 / req.height as f32;
    let cam = match camera {
        None => orbit(scene.scene.bounds(), req.azimuth, req.elevation, aspect),
        Some(c) => {
            if let Ok(c) = c.cast::<Camera>() {
                c.get().camera
            } else if let Ok(i) = c.extract::<usize>() {
                let mut cam = *scene.cameras.get(i).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "camera {i}: the input has {} camera(s)",
                        scene.cameras.len()
                    ))
                })?;
                if let Projection::Perspective { aspect, .. }
                | Projection::Orthographic { aspect, .. } = &mut cam.projection
                {
                    *aspect = None;
                }
                cam
            } else {
                return Err(PyValueError::new_err(
                    "camera: expected None (turntable), a Camera, or the index of the file's camera",
                ));
            }
        }
    };
    let (want_depth, want_ids, want_normals) = (req.depth, req.ids, req.normals);
    let lscene = &scene.scene;
    // Everything below runs without the GIL: other Python threads go on.
    let frame = py
        .detach(|| -> Result<Frame, ::lumen_render::Error> {
            let mut fr = FrameRenderer::new();
            let target = fr.render(lscene, &cam, &options)?;
            // Fallible: a huge render under an address-space limit is a
            // LumenError ("could not allocate"), never an abort.
            let color = try_resolve(target, options.ssaa, options.encoding)?.into_raw();
            let depth = want_depth.then(|| linear_depth(target, &cam, &options));
            let ids = if want_ids {
                Some(object_ids(lscene, &cam, &options)?)
            } else {
                None
            };
            let normals = if want_normals {
                let mut o = options;
                o.shading = Shading::Debug(DebugView::Normals);
                let t = fr.render(lscene, &cam, &o)?;
                Some(try_resolve(t, o.ssaa, o.encoding)?.into_raw())
            } else {
                None
            };
            Ok(Frame {
                color,
                depth,
                ids,
                normals,
            })
        })
        .map_err(lumen_err)?;
    let (w, h) = (req.width as usize, req.height as usize);
    let color = PyArray1::from_vec(py, frame.color)
        .reshape([h, w, 4])?
        .into_any();
    if !(want_depth || want_ids || want_normals) {
        return Ok(color);
    }
    let mut items = vec![color];
    if let Some(d) = frame.depth {
        items.push(PyArray1::from_vec(py, d).reshape([h, w])?.into_any());
    }
    if let Some(i) = frame.ids {
        items.push(PyArray1::from_vec(py, i).reshape([h, w])?.into_any());
    }
    if let Some(n) = frame.normals {
        items.push(PyArray1::from_vec(py, n).reshape([h, w, 4])?.into_any());
    }
    Ok(PyTuple::new(py, items)?.into_any())
}

/// Loads any file lumen reads (`.toml` scene files, `.gltf`/`.glb`
/// models, by extension) as a Scene.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<Scene> {
    let input = py
        .detach(|| load_input(&path, &lumen_render::math::budget::Budget::default()))
        .map_err(lumen_err)?;
    let cameras = match &input.gltf {
        Some(g) => (0..input.cameras)
            .filter_map(|i| g.camera(i).copied())
            .collect(),
        None => vec![input.camera],
    };
    Ok(Scene {
        scene: input.scene,
        cameras,
        options: input.options,
    })
}

/// Renders a file. Returns the RGBA image, a (height, width, 4) uint8
/// array; with `depth`, `ids` or `normals` a tuple of the image then, in
/// this order, the requested ones: depth (height, width) float32, eye-space
/// distance along the view axis, 0 where nothing was drawn; ids (height,
/// width) uint32, object index + 1, 0 = nothing; normals (height, width, 4)
/// uint8, `0.5 n + 0.5` in eye space. `camera`: None for the turntable
/// camera at `azimuth` and `elevation` degrees, a Camera, or the index of
/// the file's own camera.
#[pyfunction]
#[pyo3(signature = (path, width=512, height=512, shading=None, camera=None, azimuth=0.0, elevation=TURNTABLE_ELEVATION, ssaa=1, srgb=None, depth=false, ids=false, normals=false, threads=None))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    path: PathBuf,
    width: u32,
    height: u32,
    shading: Option<&str>,
    camera: Option<&Bound<'py, PyAny>>,
    azimuth: f32,
    elevation: f32,
    ssaa: u32,
    srgb: Option<bool>,
    depth: bool,
    ids: bool,
    normals: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let scene = load(py, path)?;
    let req = Request {
        width,
        height,
        shading,
        azimuth,
        elevation,
        ssaa,
        srgb,
        depth,
        ids,
        normals,
        threads,
    };
    render_scene(py, &scene, camera, &req)
}

fn record_dict<'py>(py: Python<'py>, r: &Record) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("file", &r.file)?;
    d.set_item("key", &r.key)?;
    d.set_item("view", r.view)?;
    let status = match r.status {
        batch::report::Status::Ok => "ok",
        batch::report::Status::Skipped => "skipped",
        batch::report::Status::Error => "error",
    };
    d.set_item("status", status)?;
    d.set_item("error", r.error.as_deref())?;
    d.set_item("triangles", r.triangles)?;
    d.set_item("milliseconds", r.milliseconds)?;
    d.set_item("outputs", PyList::new(py, &r.outputs)?)?;
    d.set_item("depth_range", r.depth_range.map(|[a, b]| (a, b)))?;
    Ok(d)
}

/// Runs `lumen batch` on `inputs` (files, directories, manifests) into
/// `outdir` and returns its report lines as dicts (also written to
/// `outdir/report.jsonl`, or `report` when given). Never raises for a bad
/// model: its lines have status "error".
#[pyfunction]
#[pyo3(signature = (inputs, outdir, size=(512, 512), views=1, elevation=TURNTABLE_ELEVATION, shading=None, ssaa=1, depth=None, normals=false, ids=false, shard=None, threads=None, overwrite=false, report=None))]
#[allow(clippy::too_many_arguments)]
fn run_batch<'py>(
    py: Python<'py>,
    inputs: Vec<PathBuf>,
    outdir: PathBuf,
    size: (u32, u32),
    views: u32,
    elevation: f32,
    shading: Option<&str>,
    ssaa: u32,
    depth: Option<&str>,
    normals: bool,
    ids: bool,
    shard: Option<(u32, u32)>,
    threads: Option<usize>,
    overwrite: bool,
    report: Option<PathBuf>,
) -> PyResult<Bound<'py, PyList>> {
    let mut cfg = BatchConfig::new(outdir);
    check_size(size.0, size.1, ssaa).map_err(PyValueError::new_err)?;
    cfg.size = size;
    cfg.views = batch::inputs::check_views(views).map_err(PyValueError::new_err)?;
    cfg.elevation = elevation;
    cfg.shading = shading.map(parse_shading).transpose()?;
    cfg.ssaa = ssaa;
    cfg.depth = match depth {
        None => None,
        Some("npy") => Some(DepthFormat::Npy),
        Some("png16") => Some(DepthFormat::Png16),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "depth: {other:?} is not \"npy\" or \"png16\""
            )));
        }
    };
    cfg.normals = normals;
    cfg.ids = ids;
    if let Some((k, n)) = shard
        && (n == 0 || k >= n)
    {
        return Err(PyValueError::new_err(format!(
            "shard ({k}, {n}): K is 0-based and below N"
        )));
    }
    cfg.shard = shard;
    cfg.threads = threads;
    cfg.overwrite = overwrite;
    cfg.report = report;
    let bar = indicatif_hidden();
    let summary = py
        .detach(|| batch::run(&inputs, &cfg, &bar))
        .map_err(lumen_err)?;
    let list = PyList::empty(py);
    for r in &summary.records {
        list.append(record_dict(py, r)?)?;
    }
    Ok(list)
}

fn indicatif_hidden() -> lumen_render_cli::batch::ProgressBar {
    lumen_render_cli::batch::ProgressBar::hidden()
}

/// The Python module `lumen_render`.
#[pymodule(name = "lumen_render")]
fn lumen_render_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("INPUT_EXTENSIONS", PyTuple::new(m.py(), INPUT_EXTENSIONS)?)?;
    m.add("LumenError", m.py().get_type::<LumenError>())?;
    m.add_class::<Mesh>()?;
    m.add_class::<Material>()?;
    m.add_class::<Light>()?;
    m.add_class::<Camera>()?;
    m.add_class::<Scene>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(run_batch, m)?)?;
    // `batch` is the documented name; `run_batch` avoids a clash with the
    // Rust module of that name.
    m.add("batch", m.getattr("run_batch")?)?;
    Ok(())
}
