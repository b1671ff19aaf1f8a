//! The HTTP server: the page and its assets, and one WebSocket per tab.
//!
//! # Protocol
//!
//! The page sends JSON text messages, each with a `type` and an `id`:
//!
//! - `{"type":"state","id":N,"state":STATE}`: render this state; the answer
//!   is a binary frame (or an error) tagged with `N`;
//! - `{"type":"open","id":N,"model":MODEL,"state":STATE}`: the state a newly
//!   opened model starts from, answered `{"type":"opened","id":N,"state":...,"objects":[names]}`;
//! - `{"type":"export","id":N,"state":STATE}`: the scene file of a state,
//!   answered `{"type":"export","id":N,"toml":"..."}`;
//! - `{"type":"list","id":N}`: the files under the root, answered
//!   `{"type":"files","id":N,"files":[...],"argument":NAME|null}`.
//!
//! A frame is a binary message: a 4-byte little-endian length, a JSON header
//! of that length (`id`, `width`, `height`, `format`, `render_ms`,
//! `encode_ms`, `server_ms`, `triangles`, `dropped`), then the image (raw
//! RGBA rows, PNG or JPEG). Anything wrong (malformed JSON, unknown keys,
//! values out of range, a message above [`MAX_MESSAGE_BYTES`], a binary
//! message) is answered `{"type":"error","id":N|null,"message":"..."}` and
//! the connection stays open; messages above 1 MiB close it.
//!
//! # Latest state wins
//!
//! States go into a `tokio::sync::watch` channel, which holds only the
//! newest; the tab's render task takes it, renders on a blocking thread,
//! and drops the frame if a newer state arrived meanwhile. So a slider
//! dragged faster than frames render never builds a queue: the next frame
//! is always of the newest state. `server_ms` is the time from the state
//! message's arrival to the frame's hand-over to the socket.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Instant;

use axum::Router;
use axum::extract::State as AxumState;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use futures_util::{SinkExt, StreamExt};
use serde::Deserialize;
use serde_json::json;
use tokio::sync::{Semaphore, mpsc, watch};

use crate::files::Files;
use crate::frame::Session;
use crate::model;
use crate::state::{Model, State};

/// The largest message the server reads; larger ones are refused with an
/// error (up to 1 MiB; beyond, the WebSocket layer closes the connection).
pub const MAX_MESSAGE_BYTES: usize = 64 << 10;
const MAX_WS_BYTES: usize = 1 << 20;

/// The page and its assets, compiled into the binary.
const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const STYLE_CSS: &str = include_str!("../assets/style.css");

/// What every connection shares.
pub struct App {
    files: Files,
    clients: Arc<Semaphore>,
}

/// One client message.
#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
enum ClientMessage {
    State {
        id: u64,
        state: Box<State>,
    },
    Open {
        id: u64,
        model: Model,
        state: Box<State>,
    },
    Export {
        id: u64,
        state: Box<State>,
    },
    List {
        id: u64,
    },
}

struct Job {
    id: u64,
    state: Box<State>,
    received: Instant,
}

/// The router: `/` (the page), `/app.js`, `/style.css`, `/ws`.
pub fn router(files: Files, max_clients: usize) -> Router {
    let app = Arc::new(App {
        files,
        clients: Arc::new(Semaphore::new(max_clients)),
    });
    Router::new()
        .route(
            "/",
            get(|| async { asset("text/html; charset=utf-8", INDEX_HTML) }),
        )
        .route(
            "/app.js",
            get(|| async { asset("text/javascript; charset=utf-8", APP_JS) }),
        )
        .route(
            "/style.css",
            get(|| async { asset("text/css; charset=utf-8", STYLE_CSS) }),
        )
        .route("/ws", get(upgrade))
        .with_state(app)
}

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
        .into_response()
}

async fn upgrade(ws: WebSocketUpgrade, AxumState(app): AxumState<Arc<App>>) -> Response {
    ws.max_message_size(MAX_WS_BYTES)
        .max_frame_size(MAX_WS_BYTES)
        .on_upgrade(move |socket| client(socket, app))
}

fn error(id: Option<u64>, message: impl Into<String>) -> Message {
    let m: String = message.into();
    Message::Text(
        json!({"type": "error", "id": id, "message": m})
            .to_string()
            .into(),
    )
}

/// One tab: reads messages, renders the newest state, writes frames. Its
/// session (buffers, meshes) is freed when the tab disconnects.
async fn client(socket: WebSocket, app: Arc<App>) {
    let (mut sink, mut stream) = socket.split();
    let Ok(_permit) = app.clients.clone().try_acquire_owned() else {
        let _ = sink
            .send(error(
                None,
                "too many clients are connected; try again later",
            ))
            .await;
        let _ = sink.close().await;
        return;
    };
    let (out, mut out_rx) = mpsc::channel::<Message>(4);
    let writer = tokio::spawn(async move {
        while let Some(m) = out_rx.recv().await {
            if sink.send(m).await.is_err() {
                break;
            }
        }
        let _ = sink.close().await;
    });
    let (jobs, jobs_rx) = watch::channel::<Option<Job>>(None);
    let renderer = tokio::spawn(render_loop(
        Session::new(app.files.clone()),
        jobs_rx,
        out.clone(),
    ));
    let mut export = Some(Session::new(app.files.clone()));
    while let Some(Ok(msg)) = stream.next().await {
        let text = match msg {
            Message::Text(t) => t,
            Message::Binary(_) => {
                let _ = out
                    .send(error(None, "binary messages are not accepted"))
                    .await;
                continue;
            }
            Message::Close(_) => break,
            _ => continue,
        };
        if text.len() > MAX_MESSAGE_BYTES {
            let m = format!(
                "message of {} bytes refused: at most {MAX_MESSAGE_BYTES}",
                text.len()
            );
            let _ = out.send(error(None, m)).await;
            continue;
        }
        let msg: ClientMessage = match serde_json::from_str(text.as_str()) {
            Ok(m) => m,
            Err(e) => {
                let _ = out
                    .send(error(None, format!("malformed message: {e}")))
                    .await;
                continue;
            }
        };
        let reply = match msg {
            ClientMessage::State { id, state } => {
                jobs.send_replace(Some(Job {
                    id,
                    state,
                    received: Instant::now(),
                }));
                continue;
            }
            ClientMessage::List { id } => {
                let files = app.files.clone();
                let listed = tokio::task::spawn_blocking(move || files.list()).await;
                let argument = app
                    .files
                    .argument()
                    .and_then(|p| p.file_name())
                    .map(|n| n.to_string_lossy().into_owned());
                match listed {
                    Ok(list) => Message::Text(
                        json!({"type": "files", "id": id, "files": list, "argument": argument})
                            .to_string()
                            .into(),
                    ),
                    Err(_) => error(Some(id), "internal error while listing files"),
                }
            }
            ClientMessage::Open { id, model, state } => {
                let files = app.files.clone();
                let r = tokio::task::spawn_blocking(move || {
                    let s = model::initial_state(&files, &model, &state)?;
                    let names = model::entries(&files, &model)?.names;
                    Ok::<_, String>((s, names))
                })
                .await;
                match r {
                    Ok(Ok((s, names))) => Message::Text(
                        json!({"type": "opened", "id": id, "state": s, "objects": names})
                            .to_string()
                            .into(),
                    ),
                    Ok(Err(e)) => error(Some(id), e),
                    Err(_) => error(Some(id), "internal error while opening the model"),
                }
            }
            ClientMessage::Export { id, state } => {
                let mut session = export
                    .take()
                    .unwrap_or_else(|| Session::new(app.files.clone()));
                let r = tokio::task::spawn_blocking(move || {
                    let t = session.export(&state);
                    (session, t)
                })
                .await;
                match r {
                    Ok((session, t)) => {
                        export = Some(session);
                        match t {
                            Ok(toml) => Message::Text(
                                json!({"type": "export", "id": id, "toml": toml})
                                    .to_string()
                                    .into(),
                            ),
                            Err(e) => error(Some(id), e),
                        }
                    }
                    Err(_) => error(Some(id), "internal error while exporting"),
                }
            }
        };
        if out.send(reply).await.is_err() {
            break;
        }
    }
    drop(jobs);
    let _ = renderer.await;
    drop(out);
    let _ = writer.await;
}

/// Renders the newest state whenever one arrives; drops a frame whose state
/// was replaced while it rendered.
async fn render_loop(
    session: Session,
    mut jobs: watch::Receiver<Option<Job>>,
    out: mpsc::Sender<Message>,
) {
    let mut session = Some(session);
    let files = {
        // Kept to rebuild the session should a render panic.
        session.as_ref().map(|s| s.files().clone())
    };
    let mut dropped = 0u64;
    while jobs.changed().await.is_ok() {
        let Some((id, state, received)) = jobs
            .borrow_and_update()
            .as_ref()
            .map(|j| (j.id, j.state.clone(), j.received))
        else {
            continue;
        };
        let Some(mut s) = session.take() else { break };
        let r = tokio::task::spawn_blocking(move || {
            let f = s.render(&state);
            (s, f)
        })
        .await;
        let frame = match r {
            Ok((s, f)) => {
                session = Some(s);
                f
            }
            Err(_) => {
                session = files.clone().map(Session::new);
                Err("internal error while rendering (the server is still running)".into())
            }
        };
        match jobs.has_changed() {
            Ok(true) => {
                dropped += 1;
                continue;
            }
            Ok(false) => {}
            Err(_) => break,
        }
        let msg = match frame {
            Ok(f) => {
                let header = json!({
                    "id": id,
                    "width": f.width,
                    "height": f.height,
                    "format": f.format,
                    "render_ms": f.render.as_secs_f64() * 1e3,
                    "encode_ms": f.encode.as_secs_f64() * 1e3,
                    "server_ms": received.elapsed().as_secs_f64() * 1e3,
                    "triangles": f.triangles,
                    "dropped": dropped,
                })
                .to_string();
                let mut bytes = Vec::with_capacity(4 + header.len() + f.bytes.len());
                bytes.extend_from_slice(&(header.len() as u32).to_le_bytes());
                bytes.extend_from_slice(header.as_bytes());
                bytes.extend_from_slice(&f.bytes);
                Message::Binary(bytes.into())
            }
            Err(e) => error(Some(id), e),
        };
        if out.send(msg).await.is_err() {
            break;
        }
    }
}

/// A bound server, not yet serving.
pub struct Server {
    listener: tokio::net::TcpListener,
    router: Router,
}

impl Server {
    /// Binds `addr` (port 0: any free port).
    ///
    /// # Errors
    /// The address cannot be bound.
    pub async fn bind(addr: SocketAddr, files: Files, max_clients: usize) -> std::io::Result<Self> {
        let listener = tokio::net::TcpListener::bind(addr).await?;
        Ok(Self {
            listener,
            router: router(files, max_clients),
        })
    }

    /// The address it listens on.
    ///
    /// # Errors
    /// The socket has no local address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// The page's URL.
    ///
    /// # Errors
    /// The socket has no local address.
    pub fn url(&self) -> std::io::Result<String> {
        let a = self.local_addr()?;
        Ok(match a {
            SocketAddr::V6(v6) => format!("http://[{}]:{}/", v6.ip(), v6.port()),
            SocketAddr::V4(v4) => format!("http://{}:{}/", v4.ip(), v4.port()),
        })
    }

    /// Serves until `shutdown` completes.
    ///
    /// # Errors
    /// The server failed.
    pub async fn run(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        axum::serve(self.listener, self.router)
            .with_graceful_shutdown(shutdown)
            .await
    }
}
