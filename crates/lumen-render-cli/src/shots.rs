//! A recorder of the scenes the gallery renders, for tests that compare
//! the rasterizer with the ray tracer on every figure's scenes.

use std::cell::RefCell;

use lumen_render::{Camera, RenderOptions, Scene};

/// One render a figure made: its scene, camera and options.
#[derive(Clone, Debug)]
pub struct RecordedShot {
    /// The scene.
    pub scene: Scene,
    /// The camera.
    pub camera: Camera,
    /// The options it was rendered with.
    pub options: RenderOptions,
}

thread_local! {
    static RECORDING: RefCell<Option<Vec<RecordedShot>>> = const { RefCell::new(None) };
}

/// Runs `f` and returns every scene the figures rendered on this thread
/// meanwhile (through the figures' shot helper), in order.
pub fn record<R>(f: impl FnOnce() -> R) -> (R, Vec<RecordedShot>) {
    RECORDING.with(|r| *r.borrow_mut() = Some(Vec::new()));
    let out = f();
    let shots = RECORDING
        .with(|r| r.borrow_mut().take())
        .unwrap_or_default();
    (out, shots)
}

/// Notes a render when recording (a no-op otherwise).
pub(crate) fn note(scene: &Scene, camera: &Camera, options: &RenderOptions) {
    RECORDING.with(|r| {
        if let Some(v) = r.borrow_mut().as_mut() {
            v.push(RecordedShot {
                scene: scene.clone(),
                camera: *camera,
                options: *options,
            });
        }
    });
}
