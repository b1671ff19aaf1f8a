//! OBJ, PLY and STL models named by a scene file (`file = "bunny.obj"`):
//! loaded with `lumen-meshio` without the default rig (the scene file
//! brings its lights), under the command's memory budget.

use std::path::Path;

use lumen_render::Object;
use lumen_render::math::budget::Budget;

/// The objects of `path` and its warnings (each naming the file).
///
/// # Errors
/// The loader's one-line message.
pub(crate) fn load_model(
    path: &Path,
    budget: &Budget,
) -> Result<(Vec<Object>, Vec<String>), String> {
    let opts = lumen_meshio::LoadOptions {
        default_lights: false,
        ..lumen_meshio::LoadOptions::default()
    };
    let loaded = lumen_meshio::load_with_budget(path, &opts, budget).map_err(|e| e.to_string())?;
    let warnings = loaded
        .warnings
        .iter()
        .map(|w| format!("{}: {w}", path.display()))
        .collect();
    Ok((loaded.scene.objects, warnings))
}
