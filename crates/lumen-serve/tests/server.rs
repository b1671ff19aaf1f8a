//! The server without a browser: states round-trip through the WebSocket
//! and the export, bad messages are refused (and the connection lives on),
//! `--root` escapes are refused, tabs are independent, and a burst of
//! states ends on the frame of the last one.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use image::RgbaImage;
use lumen_render::scene_file;
use lumen_serve::Server;
use lumen_serve::files::Files;
use lumen_serve::frame::Session;
use lumen_serve::state::{ImageFormat, LightKind, LightState, Model, RendererKind, State};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

async fn start(root: &Path) -> SocketAddr {
    let files = Files::new(root, None).unwrap();
    let server = Server::bind("127.0.0.1:0".parse().unwrap(), files, 4)
        .await
        .unwrap();
    let addr = server.local_addr().unwrap();
    tokio::spawn(server.run(std::future::pending()));
    addr
}

async fn connect(addr: SocketAddr) -> Ws {
    let (ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
        .await
        .unwrap();
    ws
}

/// A small state sent as lossless raw frames.
fn small() -> State {
    let mut s = State::default();
    s.render.width = 96;
    s.render.height = 64;
    s.frame.format = ImageFormat::Raw;
    s
}

enum Reply {
    Frame(Value, RgbaImage),
    Text(Value),
}

async fn next(ws: &mut Ws) -> Reply {
    loop {
        let m = tokio::time::timeout(Duration::from_secs(60), ws.next())
            .await
            .expect("the server answers within a minute")
            .expect("the connection stays open")
            .unwrap();
        match m {
            Message::Binary(b) => {
                let n = u32::from_le_bytes(b[..4].try_into().unwrap()) as usize;
                let header: Value = serde_json::from_slice(&b[4..4 + n]).unwrap();
                assert_eq!(header["format"], "raw");
                let w = header["width"].as_u64().unwrap() as u32;
                let h = header["height"].as_u64().unwrap() as u32;
                let img = RgbaImage::from_raw(w, h, b[4 + n..].to_vec()).unwrap();
                return Reply::Frame(header, img);
            }
            Message::Text(t) => return Reply::Text(serde_json::from_str(&t).unwrap()),
            _ => {}
        }
    }
}

async fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

async fn frame_of(ws: &mut Ws, id: u64, state: &State) -> RgbaImage {
    send(ws, json!({"type": "state", "id": id, "state": state})).await;
    match next(ws).await {
        Reply::Frame(h, img) => {
            assert_eq!(h["id"], id);
            img
        }
        Reply::Text(t) => panic!("expected a frame, got {t}"),
    }
}

async fn error_of(ws: &mut Ws, text: String) -> String {
    ws.send(Message::Text(text.into())).await.unwrap();
    match next(ws).await {
        Reply::Text(t) if t["type"] == "error" => t["message"].as_str().unwrap().to_owned(),
        Reply::Text(t) => panic!("expected an error, got {t}"),
        Reply::Frame(h, _) => panic!("expected an error, got frame {h}"),
    }
}

async fn export(ws: &mut Ws, state: &State) -> String {
    send(ws, json!({"type": "export", "id": 9000, "state": state})).await;
    match next(ws).await {
        Reply::Text(t) if t["type"] == "export" => t["toml"].as_str().unwrap().to_owned(),
        Reply::Text(t) => panic!("expected the export, got {t}"),
        Reply::Frame(..) => panic!("expected the export, got a frame"),
    }
}

/// What `lumen render` draws for a scene file's text.
fn render_toml(text: &str) -> RgbaImage {
    let f = scene_file::parse(text, Path::new("/"), &mut scene_file::refuse_models).unwrap();
    lumen_render::render(&f.scene, &f.camera, &f.options).unwrap()
}

#[test]
fn state_json_round_trips() {
    let mut s = State::default();
    let mut spot = LightState::point([1.0, 2.0, 3.0]);
    spot.kind = LightKind::Spot;
    spot.cutoff = 12.5;
    s.lights.push(spot);
    s.materials.push(None);
    let text = serde_json::to_string(&s).unwrap();
    let back: State = serde_json::from_str(&text).unwrap();
    assert_eq!(back, s);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_and_exports_round_trip() {
    let addr = start(&scenes_dir()).await;
    let mut ws = connect(addr).await;
    let mut state = small();
    for (i, shininess) in [3.0, 30.0, 128.0].into_iter().enumerate() {
        state.materials[0].as_mut().unwrap().front.shininess = shininess;
        state.lights[0].attenuation = [1.0, 0.1 * i as f64, 0.0];
        let frame = frame_of(&mut ws, i as u64 + 1, &state).await;
        let toml = export(&mut ws, &state).await;
        assert!(
            toml.contains(&format!("shininess = {shininess:?}")),
            "{toml}"
        );
        assert_eq!(frame, render_toml(&toml), "shininess {shininess}");
    }
    // A scene file under the root, opened as the page opens it.
    send(
        &mut ws,
        json!({"type": "open", "id": 50, "model": {"kind": "file", "path": "spheres.toml"}, "state": state}),
    )
    .await;
    let Reply::Text(opened) = next(&mut ws).await else {
        panic!("expected the opened state")
    };
    assert_eq!(opened["type"], "opened", "{opened}");
    assert_eq!(opened["objects"].as_array().unwrap().len(), 4);
    let mut sf: State = serde_json::from_value(opened["state"].clone()).unwrap();
    assert_eq!(sf.lights.len(), 3);
    sf.render.width = 96;
    sf.render.height = 54;
    sf.render.ssaa = 1;
    let frame = frame_of(&mut ws, 51, &sf).await;
    assert_eq!(frame, render_toml(&export(&mut ws, &sf).await));
    // Only the material changes: the kept meshes are reused, same pixels.
    sf.materials[1].as_mut().unwrap().front.shininess = 5.0;
    let frame = frame_of(&mut ws, 52, &sf).await;
    assert_eq!(frame, render_toml(&export(&mut ws, &sf).await));
    // The traced renderer, without and with shadows: each frame is what
    // `lumen render` of its export draws, and the shadows darken pixels.
    sf.tracer.renderer = RendererKind::Trace;
    sf.tracer.depth = 2;
    let mut frames = Vec::new();
    for (id, shadows) in [(53, false), (54, true)] {
        sf.tracer.shadows = shadows;
        let frame = frame_of(&mut ws, id, &sf).await;
        let toml = export(&mut ws, &sf).await;
        assert!(toml.contains("renderer = \"trace\""), "{toml}");
        assert!(toml.contains(&format!("shadows = {shadows}")), "{toml}");
        assert_eq!(frame, render_toml(&toml), "traced, shadows {shadows}");
        frames.push(frame);
    }
    let darker = frames[0]
        .pixels()
        .zip(frames[1].pixels())
        .filter(|(a, b)| {
            let sum = |p: &image::Rgba<u8>| p.0[..3].iter().map(|&c| u32::from(c)).sum::<u32>();
            sum(b) + 30 < sum(a)
        })
        .count();
    assert!(darker > 50, "shadows darken only {darker} pixels");
}

#[test]
fn kept_meshes_give_the_pixels_of_a_fresh_read() {
    let files = Files::new(&scenes_dir(), None).unwrap();
    let mut kept = Session::new(files.clone());
    let mut state = small();
    state.model = Model::File {
        path: "spheres.toml".into(),
    };
    state = lumen_serve::model::initial_state(&files, &state.model, &state).unwrap();
    state.render.ssaa = 1;
    kept.image(&state).unwrap();
    for step in 0..4 {
        let m = state.materials[step % 4].as_mut().unwrap();
        m.front.diffuse = [0.1 * step as f64, 0.5, 0.2];
        m.back.shininess = 10.0 * step as f64;
        state.lights[0].position[0] += 0.5;
        state.camera.yaw += 7.0;
        state.light_model.two_sided = step % 2 == 0;
        let a = kept.image(&state).unwrap();
        let b = Session::new(files.clone()).image(&state).unwrap();
        assert_eq!(a, b, "step {step}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_messages_are_refused_and_the_connection_lives_on() {
    let addr = start(&scenes_dir()).await;
    let mut ws = connect(addr).await;
    let good = small();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = json!({"type": "state", "id": 7, "state": good});
        f(&mut v);
        v.to_string()
    };
    let cases: Vec<(String, &str)> = vec![
        ("{not json".into(), "malformed"),
        (json!({"type": "launch", "id": 1}).to_string(), "malformed"),
        (with(&|v| v["state"]["extra"] = json!(1)), "unknown field"),
        (
            with(&|v| v["state"]["render"]["width"] = json!(0)),
            "render size",
        ),
        (
            with(&|v| v["state"]["render"]["width"] = json!(1_000_000)),
            "render size",
        ),
        (
            with(&|v| v["state"]["render"]["width"] = json!(-3)),
            "malformed",
        ),
        (with(&|v| v["state"]["render"]["ssaa"] = json!(9)), "ssaa"),
        (
            with(&|v| {
                v["state"]["render"]["width"] = json!(2048);
                v["state"]["render"]["height"] = json!(2048);
                v["state"]["render"]["ssaa"] = json!(4);
            }),
            "at most",
        ),
        (
            with(&|v| {
                let l = v["state"]["lights"][0].clone();
                v["state"]["lights"] = json!(vec![l; 9]);
            }),
            "lights",
        ),
        (
            with(&|v| v["state"]["camera"]["distance"] = json!(1e300)),
            "distance",
        ),
        (
            with(&|v| v["state"]["camera"]["pitch"] = json!(90)),
            "pitch",
        ),
        (
            with(&|v| {
                v["state"]["lights"][0]["kind"] = json!("spot");
                v["state"]["lights"][0]["cutoff"] = json!(95);
            }),
            "cutoff",
        ),
        (
            with(&|v| v["state"]["materials"][0]["front"]["shininess"] = json!(500)),
            "shininess",
        ),
        (
            with(&|v| v["state"]["lights"][0]["attenuation"] = json!([0, 0, 0])),
            "attenuation",
        ),
        (
            with(&|v| v["state"]["model"]["slices"] = json!(100_000)),
            "slices",
        ),
        (with(&|v| v["state"]["materials"] = json!([])), "material"),
        (
            with(&|v| {
                v["state"]["tracer"]["renderer"] = json!("trace");
                v["state"]["render"]["width"] = json!(1280);
                v["state"]["render"]["height"] = json!(720);
            }),
            "traces at most",
        ),
        (
            with(&|v| {
                v["state"]["tracer"]["renderer"] = json!("trace");
                v["state"]["tracer"]["depth"] = json!(99);
            }),
            "tracer.depth",
        ),
        (
            with(&|v| v["state"]["tracer"]["depth"] = json!(-1)),
            "malformed",
        ),
        (
            with(&|v| v["state"]["model"] = json!({"kind": "file", "path": "../etc/passwd"})),
            "..",
        ),
        (
            with(&|v| v["state"]["model"] = json!({"kind": "file", "path": "/etc/passwd"})),
            "absolute",
        ),
        (
            with(&|v| v["state"]["model"] = json!({"kind": "argument"})),
            "command line",
        ),
        ("x".repeat(70_000), "refused"),
    ];
    for (text, expect) in cases {
        let shown = text.chars().take(200).collect::<String>();
        let msg = error_of(&mut ws, text).await;
        assert!(
            msg.contains(expect),
            "{shown}: got {msg:?}, expected {expect:?}"
        );
    }
    ws.send(Message::Binary(vec![1, 2, 3].into()))
        .await
        .unwrap();
    match next(&mut ws).await {
        Reply::Text(t) => assert!(t["message"].as_str().unwrap().contains("binary")),
        Reply::Frame(..) => panic!("a binary message must be refused"),
    }
    // Still serving, and still exact.
    let frame = frame_of(&mut ws, 100, &good).await;
    assert_eq!(frame, render_toml(&export(&mut ws, &good).await));
}

#[cfg(unix)]
#[test]
fn root_escapes_are_refused() {
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("secret.toml"), "").unwrap();
    std::fs::create_dir(outside.path().join("dir")).unwrap();
    std::fs::write(outside.path().join("dir/also.glb"), "").unwrap();
    let root = tempfile::tempdir().unwrap();
    std::fs::create_dir(root.path().join("scenes")).unwrap();
    std::fs::write(root.path().join("scenes/ok.toml"), "").unwrap();
    std::fs::write(root.path().join("notes.txt"), "").unwrap();
    let link = |target: &Path, name: &str| {
        std::os::unix::fs::symlink(target, root.path().join(name)).unwrap();
    };
    link(&outside.path().join("secret.toml"), "escape.toml");
    link(&outside.path().join("dir"), "escape-dir");
    link(&root.path().join("scenes/ok.toml"), "inside.toml");
    let files = Files::new(root.path(), None).unwrap();
    assert_eq!(files.list(), vec!["inside.toml", "scenes/ok.toml"]);
    assert!(files.resolve("scenes/ok.toml").is_ok());
    assert!(files.resolve("inside.toml").is_ok());
    for bad in [
        "escape.toml",
        "escape-dir/also.glb",
        "../secret.toml",
        "scenes/../../secret.toml",
        "scenes/./ok.toml",
        "/etc/passwd",
        "notes.txt",
        "missing.toml",
        "",
        "scenes",
    ] {
        assert!(files.resolve(bad).is_err(), "{bad:?} must be refused");
    }
    let abs = outside.path().join("secret.toml");
    assert!(files.resolve(abs.to_str().unwrap()).is_err());
    // A scene file under the root may not pull a model from outside it.
    std::fs::write(
        root.path().join("scenes/pull.toml"),
        format!(
            "[[object]]\nfile = \"{}\"\n",
            outside.path().join("dir/also.glb").display()
        ),
    )
    .unwrap();
    let model = Model::File {
        path: "scenes/pull.toml".into(),
    };
    let err = lumen_serve::model::entries(&files, &model).unwrap_err();
    assert!(err.contains("outside the root"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_clients_are_independent() {
    let addr = start(&scenes_dir()).await;
    let mut a = connect(addr).await;
    let mut b = connect(addr).await;
    let mut sa = small();
    let mut sb = small();
    sa.materials[0].as_mut().unwrap().front.shininess = 4.0;
    sb.materials[0].as_mut().unwrap().front.shininess = 120.0;
    sb.render.width = 80;
    let fa = frame_of(&mut a, 1, &sa).await;
    let fb = frame_of(&mut b, 1, &sb).await;
    assert_ne!(fa.dimensions(), fb.dimensions());
    // A changes; B's next frame is still B's state.
    sa.lights[0].position = [3.0, 0.0, 3.0];
    let fa2 = frame_of(&mut a, 2, &sa).await;
    assert_ne!(fa, fa2);
    let fb2 = frame_of(&mut b, 2, &sb).await;
    assert_eq!(fb, fb2);
    assert_eq!(fa2, render_toml(&export(&mut a, &sa).await));
    assert_eq!(fb2, render_toml(&export(&mut b, &sb).await));
    // A leaves; B is served on.
    drop(a);
    let fb3 = frame_of(&mut b, 3, &sb).await;
    assert_eq!(fb, fb3);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_burst_of_states_ends_on_the_last_one() {
    let addr = start(&scenes_dir()).await;
    let mut ws = connect(addr).await;
    let mut state = small();
    state.render.width = 320;
    state.render.height = 200;
    for i in 1..=100u64 {
        state.materials[0].as_mut().unwrap().front.shininess = i as f64;
        send(&mut ws, json!({"type": "state", "id": i, "state": state})).await;
    }
    let mut ids = Vec::new();
    let last = loop {
        match next(&mut ws).await {
            Reply::Frame(h, img) => {
                let id = h["id"].as_u64().unwrap();
                ids.push(id);
                if id == 100 {
                    break img;
                }
            }
            Reply::Text(t) => panic!("unexpected {t}"),
        }
    };
    assert!(
        ids.windows(2).all(|w| w[0] < w[1]),
        "frames in order: {ids:?}"
    );
    assert!(ids.len() <= 100);
    assert_eq!(last, render_toml(&export(&mut ws, &state).await));
    eprintln!("a burst of 100 states gave {} frames", ids.len());
}
