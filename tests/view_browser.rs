//! `anteumbler view` and `evaluate`'s `report.html` in a real browser: headless Chromium (WebGL through SwiftShader) opens
//! the page from `file://` with the network off. The page writes what it drew into
//! `<pre id="view-status">` (read with `--dump-dom`); a screenshot shows that the canvas is
//! not blank. Chromium must be installed (`tests/run.sh` installs Debian's package): without
//! it these tests fail, they do not skip.
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::{run, scratch_dir, small_evaluate, view_data};

/// Longest a Chromium run may take before the test gives up on it.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(180);
/// Browser window, px.
const WINDOW: (u32, u32) = (1280, 800);
/// The page's background colour (`view.css`).
const BACKGROUND: [u8; 3] = [0x1d, 0x20, 0x26];

/// The Chromium binary: `$ANTEUMBLER_CHROMIUM`, else the first of the usual names on PATH.
fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("ANTEUMBLER_CHROMIUM") {
        let p = PathBuf::from(p);
        assert!(
            p.is_file(),
            "$ANTEUMBLER_CHROMIUM is {}, which is not a file: the view's browser tests need \
             Chromium",
            p.display()
        );
        return p;
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return p;
            }
        }
    }
    panic!(
        "Chromium not found (looked for chromium, chromium-browser, google-chrome on PATH, and \
         $ANTEUMBLER_CHROMIUM): the view's browser tests need it. Install it with \
         `apt-get install chromium` (tests/run.sh does so when it is missing)."
    );
}

/// Runs headless Chromium on `url` with `mode` (`--dump-dom` or `--screenshot=FILE`) and
/// returns its stdout. Network off: every host resolves to nothing and the proxy is a closed
/// port, so a page that fetched anything would show it (the page also counts its resources).
fn browse(profile: &Path, url: &str, mode: &str) -> String {
    let mut child = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--hide-scrollbars",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--proxy-server=127.0.0.1:9",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(mode)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromium");
    let mut stdout = child.stdout.take().expect("chromium's stdout");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).map(|_| s)
    });
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            assert!(status.success(), "chromium {mode} {url}: {status}");
            break;
        }
        if t0.elapsed() > BROWSER_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium {mode} {url}: no answer in {BROWSER_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    reader
        .join()
        .expect("reader")
        .expect("chromium's stdout is text")
}

/// The text of `<pre id="view-status">` in a `--dump-dom` document, parsed.
fn status_of(dom: &str) -> serde_json::Value {
    let open = dom
        .find("<pre id=\"view-status\"")
        .unwrap_or_else(|| panic!("no view-status element in the DOM:\n{dom:.2000}"));
    let body = &dom[open..];
    let start = body.find('>').expect("pre tag closes") + 1;
    let end = body.find("</pre>").expect("pre ends");
    let text = body[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("view-status is not JSON ({e}): {text:.2000}"))
}

/// Writes the view of `scenario` with a link and a radio map, opens it in Chromium, and
/// checks what the page drew against `paths --json` and the page's own data.
fn check_scenario(scenario: &str, tx: &str, rx: &str) {
    let dir = scratch_dir(&format!("view-browser-{scenario}"));
    let page = dir.join(format!("{scenario}.html"));
    let out = run(&[
        "view",
        "--scenario",
        scenario,
        "--tx",
        tx,
        "--rx",
        rx,
        "--radiomap",
        "--cell-m",
        "0.5",
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let paths = run(&[
        "paths", "--scene", scenario, "--tx", tx, "--rx", rx, "--json",
    ]);
    assert!(
        paths.status.success(),
        "{}",
        String::from_utf8_lossy(&paths.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&paths.stdout).unwrap();
    let num_paths = doc["num_paths"].as_u64().unwrap();
    assert!(num_paths > 1);
    let data = view_data(&std::fs::read_to_string(&page).unwrap());

    let url = format!("file://{}", page.display());
    let dom = browse(
        &dir.join("profile-dom"),
        &format!("{url}#selftest"),
        "--dump-dom",
    );
    let status = status_of(&dom);
    assert_eq!(
        status["errors"],
        serde_json::json!([]),
        "console errors in {scenario}'s page"
    );
    assert_eq!(status["ok"], true, "{status}");
    assert_eq!(
        status["resources_fetched"], 0,
        "the page fetched something: {status}"
    );
    assert_eq!(status["path_objects"].as_u64(), Some(num_paths), "{status}");
    assert_eq!(
        status["aps"].as_u64(),
        Some(data["aps"].as_array().unwrap().len() as u64)
    );
    assert!(status["aps"].as_u64().unwrap() > 0);
    assert!(status["radio_map"]["nx"].as_u64().unwrap() > 0, "{status}");
    assert!(status["drawn_triangles"].as_u64().unwrap() > 0, "{status}");
    // Every material toggle changes what is drawn by that material's triangles: a shown
    // group disappears, the hidden ceiling appears, and the second click restores the view.
    let toggles = status["toggles"].as_array().unwrap();
    assert_eq!(toggles.len(), data["groups"].as_array().unwrap().len());
    for (t, g) in toggles.iter().zip(data["groups"].as_array().unwrap()) {
        let before = t["drawn_before"].as_i64().unwrap();
        let after = t["drawn_after"].as_i64().unwrap();
        let n = t["triangles"].as_i64().unwrap();
        assert_eq!(t["label"], g["label"]);
        let expected = if g["visible"] == true {
            before - n
        } else {
            before + n
        };
        assert_eq!(after, expected, "toggle {}: {t}", t["label"]);
        assert_eq!(t["drawn_restored"].as_i64().unwrap(), before, "{t}");
    }

    // Hovering the strongest path shows its details; clicking pins them; the slider at 1
    // leaves one path drawn.
    let hover = status["hover"]
        .as_str()
        .unwrap_or_else(|| panic!("no tooltip: {status}"));
    assert!(
        hover.starts_with("path ") && hover.contains("delay") && hover.contains("gain"),
        "{hover}"
    );
    assert!(
        status["click"]
            .as_str()
            .is_some_and(|c| c.starts_with("path ")),
        "{status}"
    );
    assert_eq!(status["paths_visible_at_1"], 1, "{status}");
    assert_eq!(
        status["paths_visible"].as_u64(),
        Some(num_paths.min(50)),
        "the page starts with the strongest 50: {status}"
    );

    let shot = dir.join(format!("{scenario}.png"));
    browse(
        &dir.join("profile-shot"),
        &url,
        &format!("--screenshot={}", shot.display()),
    );
    let img = image::open(&shot).expect("a PNG screenshot").to_rgb8();
    assert_eq!(img.dimensions(), WINDOW);
    // Not blank: most of the window is scene (not background), in many colours.
    let mut colours = std::collections::HashSet::new();
    let mut scene_px = 0usize;
    for p in img.pixels() {
        colours.insert(p.0);
        let far = p.0.iter().zip(BACKGROUND).any(|(&a, b)| a.abs_diff(b) > 24);
        scene_px += usize::from(far);
    }
    let share = scene_px as f64 / (WINDOW.0 * WINDOW.1) as f64;
    assert!(
        colours.len() > 500,
        "{} colours in the screenshot",
        colours.len()
    );
    assert!(
        share > 0.3,
        "only {:.0} % of the screenshot differs from the background",
        100.0 * share
    );
    if let Some(keep) = std::env::var_os("ANTEUMBLER_VIEW_SCREENSHOTS") {
        let keep = PathBuf::from(keep);
        std::fs::create_dir_all(&keep).unwrap();
        std::fs::copy(&shot, keep.join(format!("view-{scenario}.png"))).unwrap();
    }
}

#[test]
fn hall_view_renders_in_chromium() {
    check_scenario("hall", "5,5,1.5", "20,8,1.2");
}

#[test]
fn office_view_renders_in_chromium() {
    check_scenario("office", "2,2,1.5", "6,4,1.2");
}

/// What the test adds to a copy of `report.html` (the page itself has no script): after
/// `load`, the images, whether each decoded, every resource the page fetched and the links,
/// written into `<pre id="view-status">` as the view's self-test does.
const REPORT_PROBE: &str = r#"<script>
window.addEventListener('load', () => {
  const imgs = Array.from(document.images);
  const status = {
    images: imgs.length,
    loaded: imgs.filter((i) => i.complete && i.naturalWidth > 0).length,
    inline: imgs.filter((i) => i.src.startsWith('data:')).length,
    resources: performance.getEntriesByType('resource').map((r) => r.name)
      .filter((n) => !n.startsWith('data:')),
    links: Array.from(document.querySelectorAll('a[href]')).map((a) => a.getAttribute('href')),
    tables: document.querySelectorAll('table').length,
    headings: Array.from(document.querySelectorAll('h2')).map((h) => h.textContent),
    height: document.documentElement.scrollHeight,
  };
  const pre = document.createElement('pre');
  pre.id = 'view-status';
  pre.textContent = JSON.stringify(status);
  document.body.appendChild(pre);
});
</script>"#;

/// Opens `out/report.html` (with [`REPORT_PROBE`]) from `file://` with the network off and
/// checks that it renders, fetches nothing and shows every image; returns the status.
fn check_report_page(out: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // Nothing in the page itself may reach out: no scripts, style sheets, frames, remote URLs.
    for needle in [
        "<script", "<link", "<iframe", "@import", "url(", "http://", "https://",
    ] {
        assert!(!html.contains(needle), "report.html contains {needle:?}");
    }
    let probe = out.join("report-probe.html");
    std::fs::write(
        &probe,
        html.replace("</body>", &format!("{REPORT_PROBE}\n</body>")),
    )
    .unwrap();
    let dom = browse(
        &out.join("profile-report"),
        &format!("file://{}", probe.display()),
        "--dump-dom",
    );
    let status = status_of(&dom);
    assert_eq!(
        status["resources"],
        serde_json::json!([]),
        "the page fetched: {status}"
    );
    let images = status["images"].as_u64().unwrap();
    assert!(images > 0, "{status}");
    assert_eq!(
        status["loaded"].as_u64(),
        Some(images),
        "an image did not load: {status}"
    );
    assert_eq!(status["inline"].as_u64(), Some(images), "{status}");
    assert!(status["tables"].as_u64().unwrap() > 0, "{status}");
    assert!(
        status["height"].as_u64().unwrap() > WINDOW.1 as u64,
        "{status}"
    );
    // The 3-D view is linked relatively and is there.
    let links: Vec<&str> = status["links"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|l| l.as_str())
        .collect();
    let views: Vec<&&str> = links.iter().filter(|l| l.starts_with("view/")).collect();
    assert!(!views.is_empty(), "no link to a 3-D view: {links:?}");
    for v in views {
        assert!(out.join(v).is_file(), "{v} is linked but missing");
    }
    status
}

#[test]
fn report_page_renders_offline_with_every_figure() {
    let dir = scratch_dir("report-browser");
    let out = dir.join("png");
    small_evaluate(&out, &[]);
    let status = check_report_page(&out);
    assert!(
        status["headings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|h| h.as_str().is_some_and(|h| h.starts_with("R1"))),
        "{status}"
    );
    // With SVG figures only, the page shows the SVGs, inline too.
    let out = dir.join("svg");
    small_evaluate(&out, &["--figure-format", "svg"]);
    check_report_page(&out);
}

/// The 3-D view of an audit (`audit/view.html`): the route and its stops are drawn, with
/// the AP axes, from `file://` with the network off.
#[test]
fn audit_view_draws_the_route_in_chromium() {
    let dir = scratch_dir("view-browser-audit");
    let out = dir.join("audit");
    let aps = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/audit/hall_aps.toml"
    );
    let o = run(&[
        "audit",
        "--scene",
        "hall",
        "--aps",
        aps,
        "--quick",
        "--max-edges",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let audit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("audit.json")).unwrap()).unwrap();
    let stops: usize = audit["aps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["stops"].as_array().unwrap().len())
        .sum();
    let url = format!("file://{}", out.join("view.html").display());
    let status = status_of(&browse(&dir.join("profile-dom"), &url, "--dump-dom"));
    assert_eq!(status["ok"], true, "{status}");
    assert_eq!(
        status["errors"].as_array().map(Vec::len),
        Some(0),
        "{status}"
    );
    assert_eq!(status["resources_fetched"], 0, "{status}");
    assert_eq!(
        status["route"]["stops"].as_u64(),
        Some(stops as u64),
        "{status}"
    );
    assert!(status["route"]["points"].as_u64().unwrap() >= 2, "{status}");
    assert_eq!(status["aps"].as_u64(), Some(2), "{status}");
}
