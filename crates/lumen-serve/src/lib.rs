//! `lumen serve`: the lecture as a live page. Every parameter of the
//! lighting model is a control on the page; lumen renders each new state on
//! the server and pushes the frame over a WebSocket into a canvas.
//!
//! On the crate ladder it sits above the facade and the glTF loader
//! (math <- light, raster <- shade <- render <- gltf <- **serve** <-
//! render-cli): the `lumen` command's `serve` subcommand calls
//! [`run_blocking`].
//!
//! - [`state`]: the page's state (JSON), checked, written as a scene file;
//! - [`frame`]: one tab's renderer (a [`lumen_render::FrameRenderer`] and
//!   the last scene's meshes), a state to an encoded frame;
//! - [`files`]: what the file picker may list and open (only under
//!   `--root`, no `..`, no symlink escapes, no absolute paths);
//! - [`model`]: a model's `[[object]]` entries, and the state it opens with;
//! - [`server`]: axum on tokio: the page (embedded in the binary, no CDN),
//!   the WebSocket protocol, latest-state-wins rendering.
//!
//! The page is plain HTML, CSS and JavaScript (`assets/`), no build step.
//! axum serves it because a well-kept HTTP and WebSocket stack is better
//! than a hand-written one.
//!
//! Every frame is rendered from the scene-file text the page's "Export"
//! downloads, so `lumen render export.toml` draws the identical image:
//!
//! ```
//! use lumen_serve::files::Files;
//! use lumen_serve::frame::Session;
//! use lumen_serve::state::State;
//! use lumen_serve::render::scene_file;
//!
//! let dir = std::env::temp_dir();
//! let mut session = Session::new(Files::new(&dir, None).unwrap());
//! let mut state = State::default();
//! state.render.width = 64;
//! state.render.height = 40;
//! state.materials[0].as_mut().unwrap().front.shininess = 100.0;
//! let frame = session.image(&state).unwrap();
//! assert_eq!(frame.dimensions(), (64, 40));
//!
//! // The exported scene file draws the same pixels.
//! let toml = session.export(&state).unwrap();
//! let file = scene_file::parse(&toml, &dir, &mut scene_file::refuse_models).unwrap();
//! let again = lumen_serve::render::render(&file.scene, &file.camera, &file.options).unwrap();
//! assert_eq!(frame, again);
//! ```

pub mod files;
pub mod frame;
pub mod model;
pub mod server;
pub mod state;

use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;

pub use server::Server;

/// The facade the pages render with, re-exported so that a user depending
/// only on lumen-serve can name its scenes and scene files.
pub use lumen_render as render;

/// The most tabs served at once (each holds its own buffers and meshes).
pub const MAX_CLIENTS: usize = 8;

/// What `lumen serve` was asked to do.
#[derive(Clone, Debug)]
pub struct Config {
    /// The folder whose files the picker lists and opens.
    pub root: PathBuf,
    /// The file given on the command line (also openable when outside the
    /// root).
    pub argument: Option<PathBuf>,
    /// The address to listen on (loopback unless the user asked).
    pub host: IpAddr,
    /// The port (0: any free port).
    pub port: u16,
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The root or the file is missing or not allowed.
    #[error("{0}")]
    Files(String),
    /// Binding or serving failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Starts the server, calls `on_ready` with its URL, and serves until
/// Ctrl-C, on a tokio runtime of its own (two worker threads; frames are
/// rendered on blocking threads with rayon's pool).
///
/// # Errors
/// The root or the file cannot be used, or the address cannot be bound.
pub fn run_blocking(config: &Config, on_ready: impl FnOnce(&str)) -> Result<(), ServeError> {
    let files =
        files::Files::new(&config.root, config.argument.as_deref()).map_err(ServeError::Files)?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(async {
        let server = Server::bind(
            SocketAddr::new(config.host, config.port),
            files,
            MAX_CLIENTS,
        )
        .await?;
        on_ready(&server.url()?);
        server
            .run(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await?;
        Ok(())
    })
}
