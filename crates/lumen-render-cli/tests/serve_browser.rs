//! `lumen serve` in a real browser: Debian's headless Chromium driven through
//! chromedriver (WebDriver, fantoccini). The test starts `lumen serve` on a
//! free port, opens the page, moves the shininess, a light's position, the
//! spot cutoff, the attenuation and the shading switch, waits for each new
//! frame, and checks that the canvas holds exactly the pixels `lumen render`
//! draws from the page's exported scene file (lossless raw frames, the
//! canvas at the frame's size, no CSS scaling); then that a burst of 100
//! slider events ends on the frame of the last state. It saves a screenshot
//! of the page (`LUMEN_SCREENSHOT=PATH`, default in the test's temporary
//! folder).
//!
//! Skips with a message when chromedriver or chromium is absent, unless
//! `LUMEN_REQUIRE_BROWSER=1` (CI), where that is a failure.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use fantoccini::{Client, ClientBuilder};
use serde_json::{Value, json};

/// Kills a child process when dropped.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn find(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| names.iter().map(move |n| d.join(n)))
        .find(|p| p.is_file())
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Starts `lumen serve` on a free port and returns it with its URL.
fn start_lumen() -> (Killed, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(["serve", "--port", "0", "--root"])
        .arg(workspace().join("scenes"))
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("lumen serve printed no URL: {line:?}"))
        .to_owned();
    (Killed(child), url)
}

async fn browser(driver: &Path, chromium: &Path, profile: &Path) -> (Killed, Client) {
    let port = free_port();
    let child = Command::new(driver)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let guard = Killed(child);
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "chromedriver did not start");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let caps = json!({
        "goog:chromeOptions": {
            "binary": chromium,
            "args": [
                "--headless=new", "--no-sandbox", "--disable-gpu",
                "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--no-first-run", "--window-size=1480,1020",
                "--force-device-scale-factor=1",
                format!("--user-data-dir={}", profile.display()),
            ],
        }
    });
    let Value::Object(caps) = caps else {
        unreachable!()
    };
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    let client = ClientBuilder::new(connector)
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{port}"))
        .await
        .unwrap();
    (guard, client)
}

async fn js(c: &Client, script: &str, args: Vec<Value>) -> Value {
    c.execute(script, args)
        .await
        .unwrap_or_else(|e| panic!("{script}: {e}"))
}

/// Waits until the page shows the frame of its latest state.
async fn wait_idle(c: &Client) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let idle = js(c, "return !!(window.lumen && window.lumen.idle());", vec![]).await;
        if idle == json!(true) {
            return;
        }
        let err = js(
            c,
            "const e = document.getElementById('error'); return e.hidden ? null : e.textContent;",
            vec![],
        )
        .await;
        assert!(
            Instant::now() < deadline,
            "no frame for the latest state (error shown: {err})"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Moves a control as a user does: sets its value and fires `input` and
/// `change`.
async fn set(c: &Client, id: &str, value: impl Into<Value>) {
    js(
        c,
        "const e = document.getElementById(arguments[0]);
         if (!e) throw new Error('no control ' + arguments[0]);
         e.value = arguments[1];
         e.dispatchEvent(new Event('input', { bubbles: true }));
         e.dispatchEvent(new Event('change', { bubbles: true }));",
        vec![json!(id), value.into()],
    )
    .await;
    wait_idle(c).await;
}

/// The canvas pixels, and the exported scene rendered by `lumen render`:
/// they must be equal. Returns the pixels (RGBA rows).
async fn check(c: &Client, what: &str, dir: &Path) -> Vec<u8> {
    let got = js(
        c,
        "const c = document.getElementById('frame');
         const r = c.getBoundingClientRect();
         const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
         let s = '';
         for (let i = 0; i < d.length; i += 32768) s += String.fromCharCode.apply(null, d.subarray(i, i + 32768));
         return [c.width, c.height, r.width, r.height, btoa(s)];",
        vec![],
    )
    .await;
    let (w, h) = (
        got[0].as_u64().unwrap() as u32,
        got[1].as_u64().unwrap() as u32,
    );
    assert_eq!(
        (got[2].as_f64().unwrap(), got[3].as_f64().unwrap()),
        (f64::from(w), f64::from(h)),
        "{what}: the canvas is drawn at its own size (no CSS scaling)"
    );
    let pixels = base64::engine::general_purpose::STANDARD
        .decode(got[4].as_str().unwrap())
        .unwrap();
    let toml = c
        .execute_async("window.lumen.exportToml().then(arguments[0]);", vec![])
        .await
        .unwrap();
    let toml = toml.as_str().unwrap();
    let scene = dir.join("exported.toml");
    let out = dir.join("expected.png");
    std::fs::write(&scene, toml).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(["render", "--quiet"])
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "{what}: lumen render failed on\n{toml}");
    let expected = image::open(&out).unwrap().to_rgba8();
    assert_eq!(expected.dimensions(), (w, h), "{what}: frame size");
    let differing = expected
        .as_raw()
        .chunks_exact(4)
        .zip(pixels.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        differing, 0,
        "{what}: {differing} pixels of the canvas differ from lumen render of\n{toml}"
    );
    eprintln!("{what}: the canvas equals lumen render of the export ({w}x{h})");
    pixels
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_shows_what_lumen_render_draws() {
    let required = std::env::var("LUMEN_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    let (Some(driver), Some(chromium)) = (
        find(&["chromedriver"]),
        find(&["chromium", "chromium-browser"]),
    ) else {
        assert!(
            !required,
            "LUMEN_REQUIRE_BROWSER=1 but chromedriver or chromium is not installed \
             (apt-get install chromium chromium-driver)"
        );
        eprintln!(
            "skipped: chromedriver or chromium is not installed (apt-get install chromium chromium-driver)"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (_lumen, url) = start_lumen();
    let (_driver, c) = browser(&driver, &chromium, &dir.path().join("profile")).await;
    c.goto(&url).await.unwrap();
    wait_idle(&c).await;

    // Lossless frames, a spot light to move.
    js(
        &c,
        "const s = window.lumen.state;
         s.frame.format = 'raw';
         s.lights[0].kind = 'spot';
         s.lights[0].position = [-1.5, 2.5, 2.5];
         s.lights[0].direction = [0.5, -0.8, -0.7];
         s.lights[0].cutoff = 40;
         s.lights[0].exponent = 4;
         window.lumen.changed();",
        vec![],
    )
    .await;
    wait_idle(&c).await;
    check(&c, "the start", dir.path()).await;
    set(&c, "mat-shininess", 90).await;
    check(&c, "shininess 90", dir.path()).await;
    set(&c, "light-pos-x-value", 0.5).await;
    check(&c, "light position x 0.5", dir.path()).await;
    set(&c, "light-cutoff", 22).await;
    check(&c, "spot cutoff 22", dir.path()).await;
    set(&c, "light-att-b", 0.25).await;
    check(&c, "linear attenuation 0.25", dir.path()).await;
    set(&c, "shading", "gouraud").await;
    check(&c, "Gouraud shading", dir.path()).await;
    set(&c, "shading", "flat").await;
    check(&c, "flat shading", dir.path()).await;
    set(&c, "specular-model", "phong").await;
    check(&c, "Phong's specular", dir.path()).await;

    // A light dragged in the view: its ring moves with the pointer.
    let before = js(&c, "return window.lumen.state.lights[0].position;", vec![]).await;
    js(
        &c,
        "const o = document.getElementById('overlay');
         const p = window.lumen.project(window.lumen.state.lights[0].position);
         if (!p) throw new Error('the light is behind the camera');
         const [x, y] = [p.x, p.y - 8];
         const r = o.getBoundingClientRect();
         const at = (dx, dy) => ({ bubbles: true, pointerId: 1, clientX: r.left + x + dx, clientY: r.top + y + 8 + dy });
         o.dispatchEvent(new PointerEvent('pointerdown', at(0, 0)));
         for (let k = 1; k <= 10; k++) o.dispatchEvent(new PointerEvent('pointermove', at(4 * k, 2 * k)));
         o.dispatchEvent(new PointerEvent('pointerup', at(40, 20)));",
        vec![],
    )
    .await;
    wait_idle(&c).await;
    let after = js(&c, "return window.lumen.state.lights[0].position;", vec![]).await;
    assert_ne!(before, after, "dragging the light's ring moves it");
    check(&c, "a light dragged in the view", dir.path()).await;

    // A burst of 100 slider events: the page ends on the last state.
    js(
        &c,
        "const e = document.getElementById('mat-shininess');
         for (let k = 1; k <= 100; k++) {
           e.value = String(k * 1.25);
           e.dispatchEvent(new Event('input', { bubbles: true }));
         }",
        vec![],
    )
    .await;
    wait_idle(&c).await;
    let shininess = js(
        &c,
        "return window.lumen.state.materials[0].front.shininess;",
        vec![],
    )
    .await;
    assert_eq!(shininess.as_f64(), Some(125.0));
    check(&c, "the last of 100 slider events", dir.path()).await;

    // A scene file under --root, opened from the picker, then the screenshot.
    set(&c, "model", "file:spheres.toml").await;
    let deadline = Instant::now() + Duration::from_secs(60);
    while js(&c, "return window.lumen.state.model.kind;", vec![]).await != json!("file") {
        assert!(Instant::now() < deadline, "the scene file did not open");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    js(
        &c,
        "const s = window.lumen.state; s.frame.format = 'raw'; s.render.width = 800; s.render.height = 500;
         window.lumen.changed();",
        vec![],
    )
    .await;
    wait_idle(&c).await;
    set(&c, "light-cutoff", 30).await;
    check(&c, "scenes/spheres.toml", dir.path()).await;
    let shot = c.screenshot().await.unwrap();
    let path = std::env::var_os("LUMEN_SCREENSHOT")
        .map_or_else(|| dir.path().join("lumen-serve.png"), PathBuf::from);
    std::fs::write(&path, shot).unwrap();
    eprintln!("screenshot: {}", path.display());

    // The traced renderer: switching it on moves to the traced size; the
    // frame is still exactly `lumen render` of the export; shadows darken
    // the floor under the spheres.
    set(&c, "renderer", "trace").await;
    let size = js(
        &c,
        "const r = window.lumen.state.render; return [r.width, r.height];",
        vec![],
    )
    .await;
    assert_eq!(size, json!([320, 200]), "the traced size");
    set(&c, "trace-depth", 2).await;
    let lit = check(&c, "traced, no shadows", dir.path()).await;
    js(&c, "document.getElementById('shadows').click();", vec![]).await;
    wait_idle(&c).await;
    assert_eq!(
        js(&c, "return window.lumen.state.tracer.shadows;", vec![]).await,
        json!(true)
    );
    let shadowed = check(&c, "traced, with shadows", dir.path()).await;
    let luma = |p: &[u8]| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
    let darker = lit
        .chunks_exact(4)
        .zip(shadowed.chunks_exact(4))
        .filter(|(a, b)| luma(b) + 30 < luma(a))
        .count();
    let brighter = lit
        .chunks_exact(4)
        .zip(shadowed.chunks_exact(4))
        .filter(|(a, b)| luma(b) > luma(a))
        .count();
    assert!(
        darker > 500 && brighter == 0,
        "shadows darken {darker} pixels and brighten {brighter}"
    );
    eprintln!("shadows darken {darker} of {} pixels", lit.len() / 4);
    let shot = c.screenshot().await.unwrap();
    let traced = path.with_file_name("lumen-serve-traced.png");
    std::fs::write(&traced, shot).unwrap();
    eprintln!("screenshot: {}", traced.display());
    // Back to the rasterizer: its size comes back.
    set(&c, "renderer", "raster").await;
    let size = js(
        &c,
        "const r = window.lumen.state.render; return [r.width, r.height];",
        vec![],
    )
    .await;
    assert_eq!(size, json!([800, 500]), "the rasterizer's size restored");
    check(&c, "back to the rasterizer", dir.path()).await;
    c.close().await.unwrap();
}
