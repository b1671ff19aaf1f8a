//! A summary of a loaded file, for `lumen info`.

use std::fmt;

/// Lights of the drawn scene by kind (`KHR_lights_punctual`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LightCounts {
    /// Directional lights.
    pub directional: usize,
    /// Point lights.
    pub point: usize,
    /// Spot lights.
    pub spot: usize,
}

impl LightCounts {
    /// All lights.
    #[must_use]
    pub fn total(&self) -> usize {
        self.directional + self.point + self.spot
    }
}

/// Cameras of the drawn scene by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CameraCounts {
    /// Perspective cameras.
    pub perspective: usize,
    /// Orthographic cameras.
    pub orthographic: usize,
}

impl CameraCounts {
    /// All cameras.
    #[must_use]
    pub fn total(&self) -> usize {
        self.perspective + self.orthographic
    }
}

/// What a file holds and what was drawn of it. Document-wide counts
/// (`meshes`, `nodes`, ...) count the file's arrays; `objects`,
/// `triangles`, `lights` and `cameras` count what the drawn scene
/// instances.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Info {
    /// The file's name as given.
    pub file: String,
    /// `asset.generator`, if any.
    pub generator: Option<String>,
    /// The drawn scene (`index` and name).
    pub scene: String,
    /// Scenes in the file.
    pub scenes: usize,
    /// Meshes in the file.
    pub meshes: usize,
    /// Primitives over all meshes of the file.
    pub primitives: usize,
    /// Objects drawn (one per triangle primitive per mesh instance).
    pub objects: usize,
    /// Triangles drawn, over all mesh instances of the scene.
    pub triangles: usize,
    /// Triangles of the distinct primitives drawn (each counted once
    /// however often it is instanced).
    pub unique_triangles: usize,
    /// Nodes in the file.
    pub nodes: usize,
    /// Materials in the file.
    pub materials: usize,
    /// Textures in the file.
    pub textures: usize,
    /// Images in the file.
    pub images: usize,
    /// Lights placed in the scene, by kind (not counting the default rig).
    pub lights: LightCounts,
    /// Cameras placed in the scene, by kind.
    pub cameras: CameraCounts,
    /// `extensionsUsed`.
    pub extensions_used: Vec<String>,
    /// `extensionsRequired`.
    pub extensions_required: Vec<String>,
    /// Whether the default light rig was added.
    pub default_lights: bool,
    /// Whether the default camera frames the bounds (no camera in the
    /// scene).
    pub default_camera: bool,
    /// The loader's warnings.
    pub warnings: Vec<crate::Warning>,
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

impl fmt::Display for Info {
    /// A multi-line report:
    ///
    /// ```text
    /// file:        Box.glb (generator COLLADA2GLTF)
    /// scene:       0 of 1
    /// meshes:      1 (1 primitive, 1 object drawn)
    /// triangles:   12 drawn (12 unique)
    /// ...
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural = |n: usize, s: &str| {
            if n == 1 {
                format!("{n} {s}")
            } else {
                format!("{n} {s}s")
            }
        };
        write!(f, "file:        {}", self.file)?;
        if let Some(g) = &self.generator {
            write!(f, " (generator {g})")?;
        }
        writeln!(f)?;
        writeln!(f, "scene:       {} of {}", self.scene, self.scenes)?;
        writeln!(
            f,
            "meshes:      {} ({}, {} drawn)",
            self.meshes,
            plural(self.primitives, "primitive"),
            plural(self.objects, "object")
        )?;
        writeln!(
            f,
            "triangles:   {} drawn ({} unique)",
            self.triangles, self.unique_triangles
        )?;
        writeln!(f, "nodes:       {}", self.nodes)?;
        writeln!(
            f,
            "materials:   {} ({}, {})",
            self.materials,
            plural(self.textures, "texture"),
            plural(self.images, "image")
        )?;
        let l = &self.lights;
        write!(
            f,
            "lights:      {} ({} directional, {} point, {} spot)",
            l.total(),
            l.directional,
            l.point,
            l.spot
        )?;
        if self.default_lights {
            write!(f, "; default rig used")?;
        }
        writeln!(f)?;
        let c = &self.cameras;
        write!(
            f,
            "cameras:     {} ({} perspective, {} orthographic)",
            c.total(),
            c.perspective,
            c.orthographic
        )?;
        if self.default_camera {
            write!(f, "; default camera frames the bounds")?;
        }
        writeln!(f)?;
        writeln!(f, "extensions:  used: {}", list(&self.extensions_used))?;
        writeln!(
            f,
            "             required: {}",
            list(&self.extensions_required)
        )?;
        if self.warnings.is_empty() {
            write!(f, "warnings:    none")?;
        } else {
            write!(f, "warnings:    {}", self.warnings.len())?;
            for w in &self.warnings {
                write!(f, "\n  - {w}")?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_lists_counts_extensions_and_warnings() {
        let info = Info {
            file: "lamp.gltf".into(),
            scene: "0".into(),
            scenes: 1,
            meshes: 3,
            primitives: 3,
            objects: 3,
            triangles: 6000,
            unique_triangles: 6000,
            lights: LightCounts {
                point: 5,
                ..LightCounts::default()
            },
            extensions_used: vec!["KHR_lights_punctual".into()],
            warnings: vec![crate::Warning::SkinsIgnored],
            default_camera: true,
            ..Info::default()
        };
        let s = info.to_string();
        assert!(s.contains("triangles:   6000 drawn"), "{s}");
        assert!(
            s.contains("lights:      5 (0 directional, 5 point, 0 spot)"),
            "{s}"
        );
        assert!(s.contains("used: KHR_lights_punctual"), "{s}");
        assert!(s.contains("required: none"), "{s}");
        assert!(s.contains("  - skins are ignored"), "{s}");
        assert!(s.contains("default camera"), "{s}");
        assert!(!s.contains("default rig"), "{s}");
    }
}
