//! `--figure-format` and `--figure-size` on the figure commands: every figure of `evaluate`
//! as PNG, SVG and PDF, the single-figure commands' files, and the report's links. What the
//! vector files contain (text, embedded font, physical size) is tested in depth in
//! `reports/tests/figure_formats.rs`; here each SVG is parsed and each PDF checked for a page
//! and an embedded font.
use std::path::{Path, PathBuf};

use crate::support::{run, scratch_dir, small_evaluate};

/// The `<text>` contents of an SVG file (whitespace trimmed) and its width attribute.
fn svg_texts(path: &Path) -> (Vec<String>, String) {
    let src = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&src)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    let width = doc
        .root_element()
        .attribute("width")
        .unwrap_or("")
        .to_string();
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect();
    (texts, width)
}

/// A PDF with a page and an embedded TrueType font program.
fn check_pdf(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.starts_with(b"%PDF-"),
        "{} is not a PDF",
        path.display()
    );
    let has = |needle: &[u8]| bytes.windows(needle.len()).any(|w| w == needle);
    assert!(has(b"/Type /Page"), "{}: no page", path.display());
    assert!(has(b"/FontFile2"), "{}: no embedded font", path.display());
}

fn files_with(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

#[test]
fn evaluate_writes_every_figure_in_all_three_formats() {
    let dir = scratch_dir("figures-all");
    let out = dir.join("out");
    small_evaluate(
        &out,
        &["--figure-format", "png,svg,pdf", "--figure-size", "column"],
    );
    let figures = out.join("figures");
    let pngs = files_with(&figures, "png");
    assert!(
        pngs.len() >= 3,
        "R1's two figures and a radio map: {pngs:?}"
    );
    assert_eq!(files_with(&figures, "svg").len(), pngs.len());
    assert_eq!(files_with(&figures, "pdf").len(), pngs.len());
    for png in &pngs {
        assert!(
            image::open(png).is_ok(),
            "{} does not decode",
            png.display()
        );
        let (texts, width) = svg_texts(&png.with_extension("svg"));
        assert_eq!(width, "3.500in", "{}: a column figure", png.display());
        assert!(!texts.is_empty(), "{}: no text", png.display());
        check_pdf(&png.with_extension("pdf"));
    }
    // R1's CDF: title, both axis labels and a legend entry per band, as text.
    let (texts, _) = svg_texts(&figures.join("r1_cdf.svg"));
    for want in [
        "R1",
        "E_angle error",
        "fraction of trials",
        "5 GHz",
        "2.4 GHz",
    ] {
        assert!(
            texts.iter().any(|t| t.contains(want)),
            "r1_cdf.svg lacks {want:?}: {texts:?}"
        );
    }
    // The report still shows the PNGs.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("](figures/r1_cdf.png)"), "{md}");
}

#[test]
fn evaluate_without_png_links_the_svg_figures() {
    let dir = scratch_dir("figures-svg");
    let out = dir.join("out");
    small_evaluate(&out, &["--figure-format", "svg"]);
    let figures = out.join("figures");
    assert!(files_with(&figures, "png").is_empty());
    assert!(files_with(&figures, "pdf").is_empty());
    let svgs = files_with(&figures, "svg");
    assert!(!svgs.is_empty());
    let (_, width) = svg_texts(&svgs[0]);
    assert_eq!(width, "7.160in", "page width by default");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("](figures/r1_cdf.svg)"), "{md}");
    assert!(!md.contains(".png)"), "{md}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("src=\"data:image/svg+xml;base64,"));
}

#[test]
fn single_figure_commands_write_the_formats_asked_for() {
    let dir = scratch_dir("figures-one");
    // The format follows the file's extension without --figure-format.
    let pdf = dir.join("dipole.pdf");
    let o = run(&[
        "antenna",
        "half_wave_dipole",
        "--plot",
        pdf.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_pdf(&pdf);
    assert!(!dir.join("dipole.png").exists());

    let png = dir.join("box.png");
    let o = run(&[
        "box",
        "--plot",
        png.to_str().unwrap(),
        "--figure-format",
        "png,svg",
        "--figure-size",
        "column",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(image::open(&png).is_ok());
    let (texts, width) = svg_texts(&dir.join("box.svg"));
    assert_eq!(width, "3.500in");
    assert!(
        texts.iter().any(|t| t.contains("angle off the box axis")),
        "{texts:?}"
    );
    assert!(!dir.join("box.pdf").exists());

    let map = dir.join("map.png");
    let o = run(&[
        "radiomap",
        "--scenario",
        "office",
        "--ap",
        "AP7",
        "--cell-m",
        "1",
        "--out",
        map.to_str().unwrap(),
        "--figure-format",
        "svg,pdf",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!map.exists());
    let (texts, _) = svg_texts(&dir.join("map.svg"));
    assert!(texts.iter().any(|t| t == "x (m)"), "{texts:?}");
    check_pdf(&dir.join("map.pdf"));

    let o = run(&[
        "box",
        "--plot",
        png.to_str().unwrap(),
        "--figure-format",
        "png,gif",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("gif") && err.contains("png, svg, pdf"),
        "{err}"
    );
}
