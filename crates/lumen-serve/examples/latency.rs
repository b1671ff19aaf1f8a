//! How interactive `lumen serve` is: for the lecture's sphere and floor
//! scenes and a 1M-triangle sphere at 960x540, the time from a parameter
//! change arriving at the server to its frame leaving it (the frame
//! header's `server_ms`: parse, draw, encode, hand to the socket), and the
//! frames per second while a slider is dragged (events every 8 ms, sent the
//! way the page sends them: at most one state in flight, the newest
//! pending one sent when its frame arrives); then the traced renderer at
//! the page's traced size (320x200, shadows, depth 2) on the two scenes.
//!
//! ```sh
//! cargo run --release -p lumen-serve --example latency [-- FRAMES]
//! ```

use std::path::Path;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use lumen_serve::Server;
use lumen_serve::files::Files;
use lumen_serve::state::{ImageFormat, Model, ShapeKind, State};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

/// The next message: a frame's header, or a text message.
async fn next(ws: &mut Ws) -> Value {
    loop {
        match ws.next().await.unwrap().unwrap() {
            Message::Binary(b) => {
                let n = u32::from_le_bytes(b[..4].try_into().unwrap()) as usize;
                let mut h: Value = serde_json::from_slice(&b[4..4 + n]).unwrap();
                h["bytes"] = json!(b.len() - 4 - n);
                return h;
            }
            Message::Text(t) => {
                let v: Value = serde_json::from_str(&t).unwrap();
                assert_ne!(v["type"], "error", "{v}");
                return v;
            }
            _ => {}
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let frames: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let files = Files::new(&scenes, None).unwrap();
    let server = Server::bind("127.0.0.1:0".parse().unwrap(), files, 4)
        .await
        .unwrap();
    let addr = server.local_addr().unwrap();
    tokio::spawn(server.run(std::future::pending()));
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .unwrap();

    let mut cases: Vec<(&str, State)> = Vec::new();
    for (name, file) in [
        ("spheres.toml (3 spheres, floor)", "spheres.toml"),
        ("spot-floor.toml", "spot-floor.toml"),
    ] {
        let base = State::default();
        send(
            &mut ws,
            json!({"type": "open", "id": 1, "model": {"kind": "file", "path": file}, "state": base}),
        )
        .await;
        let opened = next(&mut ws).await;
        let state: State = serde_json::from_value(opened["state"].clone()).unwrap();
        cases.push((name, state));
    }
    let big = State {
        model: Model::Shape {
            shape: ShapeKind::Sphere,
            slices: 1024,
            stacks: 512,
            level: 3,
            n: 8,
            major_segments: 48,
            minor_segments: 24,
        },
        ..State::default()
    };
    cases.push(("sphere 1024x512 (1,046,528 triangles)", big));

    println!(
        "lumen serve at 960x540, ssaa 1, {} rayon threads; median over {frames} parameter changes",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "| scene | shading | frames as | server ms (median) | server ms (max) | render ms | encode ms | KiB | fps while dragging |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut id = 10u64;
    for (name, base) in &cases {
        for format in [ImageFormat::Jpeg, ImageFormat::Png, ImageFormat::Raw] {
            let mut state = base.clone();
            state.render.width = 960;
            state.render.height = 540;
            state.render.ssaa = 1;
            state.render.shading = lumen_serve::state::ShadingKind::Phong;
            state.frame.format = format;
            state.frame.quality = 85;
            let row = measure(&mut ws, &mut id, state, frames).await;
            println!("| {name} | phong | {format:?} | {row} |");
        }
    }
    // The traced renderer at the page's traced size (320x200), with
    // shadows, as the page's "Ray tracer" switch sets it.
    for (name, base) in cases.iter().take(2) {
        let mut state = base.clone();
        state.render.width = 320;
        state.render.height = 200;
        state.render.ssaa = 1;
        state.frame.format = ImageFormat::Png;
        state.tracer.renderer = lumen_serve::state::RendererKind::Trace;
        state.tracer.shadows = true;
        state.tracer.depth = 2;
        let row = measure(&mut ws, &mut id, state, frames).await;
        println!("| {name}, traced 320x200, shadows, depth 2 | per hit | Png | {row} |");
    }
}

/// Median and largest server time, render and encode medians, frame size
/// and the frames a second while a slider is dragged, as table cells.
async fn measure(ws: &mut Ws, id: &mut u64, mut state: State, frames: usize) -> String {
    // Warm up: the first frame reads the meshes.
    for _ in 0..3 {
        *id += 1;
        send(ws, json!({"type": "state", "id": *id, "state": state})).await;
        next(ws).await;
    }
    let (mut server, mut render, mut encode, mut bytes) = (Vec::new(), Vec::new(), Vec::new(), 0.0);
    for k in 0..frames {
        if let Some(m) = state.materials.iter_mut().flatten().next() {
            m.front.shininess = 5.0 + (k % 100) as f64;
        }
        *id += 1;
        send(ws, json!({"type": "state", "id": *id, "state": state})).await;
        let h = next(ws).await;
        server.push(h["server_ms"].as_f64().unwrap());
        render.push(h["render_ms"].as_f64().unwrap());
        encode.push(h["encode_ms"].as_f64().unwrap());
        bytes = h["bytes"].as_f64().unwrap();
    }
    let max = server.iter().copied().fold(0.0, f64::max);
    // Dragging: a slider event every 8 ms for 3 s.
    let start = Instant::now();
    let mut tick = tokio::time::interval(Duration::from_millis(8));
    let (mut in_flight, mut pending, mut shown) = (false, false, 0u32);
    let mut value = 0.0;
    while start.elapsed() < Duration::from_secs(3) {
        tokio::select! {
            _ = tick.tick() => {
                value += 1.0;
                if let Some(l) = state.lights.first_mut() {
                    l.position[0] = -3.0 + (value % 60.0) * 0.1;
                }
                pending = true;
            }
            m = next(ws), if in_flight => {
                assert!(m.get("id").is_some());
                in_flight = false;
                shown += 1;
            }
        }
        if pending && !in_flight {
            *id += 1;
            send(ws, json!({"type": "state", "id": *id, "state": state})).await;
            in_flight = true;
            pending = false;
        }
    }
    if in_flight {
        next(ws).await;
    }
    let fps = f64::from(shown) / start.elapsed().as_secs_f64();
    format!(
        "{:.1} | {max:.1} | {:.1} | {:.1} | {:.0} | {fps:.0}",
        median(&mut server),
        median(&mut render),
        median(&mut encode),
        bytes / 1024.0
    )
}
