//! Vector figures: the same drawing as PNG, SVG and PDF, at column and page width. The SVG is
//! parsed (roxmltree) and the PDF opened (lopdf): both must carry the title, the axis labels
//! and the legend as text, the PDF with its font embedded, and both must have the physical
//! width of their size.

use reports::*;
use std::path::{Path, PathBuf};

/// Physical widths are written with three decimals (inches) and PDF points are rounded by
/// the converter: a thousandth of an inch either way, a little more for the PDF's points.
const WIDTH_TOL_IN: f64 = 0.01;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reports-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every `<text>` of an SVG document, whitespace trimmed, and the root's width in inches.
fn svg_texts(path: &Path) -> (Vec<String>, f64) {
    let src = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&src)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let width = root.attribute("width").expect("svg width");
    let width_in: f64 = width
        .strip_suffix("in")
        .unwrap_or_else(|| panic!("svg width {width} is not in inches"))
        .parse()
        .unwrap();
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect();
    (texts, width_in)
}

/// A ToUnicode CMap's `bfchar` and `bfrange` entries: 2-byte code -> text. (lopdf's own
/// text extraction stops at the PostScript comments svg2pdf writes in its CMaps.)
fn to_unicode(cmap: &str) -> std::collections::HashMap<u16, String> {
    let hex = |t: &str| t.trim_matches(|c| c == '<' || c == '>').to_string();
    let utf16 = |h: &str| {
        let units: Vec<u16> = (0..h.len() / 4)
            .map(|i| u16::from_str_radix(&h[4 * i..4 * i + 4], 16).unwrap())
            .collect();
        String::from_utf16_lossy(&units)
    };
    let mut map = std::collections::HashMap::new();
    let mut mode = "";
    for line in cmap.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.last().copied() {
            Some("beginbfchar") => mode = "char",
            Some("beginbfrange") => mode = "range",
            Some("endbfchar") | Some("endbfrange") => mode = "",
            _ if mode == "char" && t.len() == 2 => {
                map.insert(
                    u16::from_str_radix(&hex(t[0]), 16).unwrap(),
                    utf16(&hex(t[1])),
                );
            }
            _ if mode == "range" && t.len() == 3 => {
                let lo = u16::from_str_radix(&hex(t[0]), 16).unwrap();
                let hi = u16::from_str_radix(&hex(t[1]), 16).unwrap();
                let first = u32::from_str_radix(&hex(t[2]), 16).unwrap();
                for (k, code) in (lo..=hi).enumerate() {
                    let c = char::from_u32(first + k as u32).unwrap_or('?');
                    map.insert(code, c.to_string());
                }
            }
            _ => {}
        }
    }
    map
}

/// The PDF's page text (the shown strings decoded through their fonts' ToUnicode maps, one
/// string per line), its page width in inches and whether some font descriptor embeds a
/// font program.
fn pdf_facts(path: &Path) -> (String, f64, bool) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.starts_with(b"%PDF-"),
        "{} is not a PDF",
        path.display()
    );
    let doc = lopdf::Document::load_mem(&bytes)
        .unwrap_or_else(|e| panic!("{} does not open: {e}", path.display()));
    let pages = doc.get_pages();
    assert_eq!(pages.len(), 1, "one figure, one page");
    let page_id = pages[&1];
    let mut maps = std::collections::HashMap::new();
    for (name, font) in doc.get_page_fonts(page_id).unwrap() {
        let stream = font
            .get(b"ToUnicode")
            .and_then(|o| o.as_reference())
            .and_then(|r| doc.get_object(r))
            .and_then(|o| o.as_stream())
            .expect("every font has a ToUnicode map");
        let data = stream
            .decompressed_content()
            .unwrap_or_else(|_| stream.content.clone());
        maps.insert(name, to_unicode(&String::from_utf8_lossy(&data)));
    }
    let content = lopdf::content::Content::decode(&doc.get_page_content(page_id).unwrap()).unwrap();
    let mut font = Vec::new();
    let mut text = String::new();
    let show = |bytes: &[u8], font: &[u8], text: &mut String| {
        let map = &maps[font];
        for pair in bytes.chunks(2) {
            let code = u16::from_be_bytes([pair[0], *pair.get(1).unwrap_or(&0)]);
            text.push_str(map.get(&code).map(String::as_str).unwrap_or("\u{fffd}"));
        }
    };
    for op in &content.operations {
        match op.operator.as_str() {
            "Tf" => font = op.operands[0].as_name().unwrap().to_vec(),
            "Tj" => show(op.operands[0].as_str().unwrap(), &font, &mut text),
            "TJ" => {
                for item in op.operands[0].as_array().unwrap() {
                    if let Ok(b) = item.as_str() {
                        show(b, &font, &mut text);
                    }
                }
            }
            "ET" => text.push('\n'),
            _ => {}
        }
    }
    let media = doc
        .get_dictionary(page_id)
        .unwrap()
        .get(b"MediaBox")
        .unwrap()
        .as_array()
        .unwrap();
    let num = |o: &lopdf::Object| {
        o.as_float()
            .or_else(|_| o.as_i64().map(|v| v as f32))
            .unwrap() as f64
    };
    let width_in = (num(&media[2]) - num(&media[0])) / 72.0;
    let embedded = doc.objects.values().any(|o| {
        o.as_dict()
            .is_ok_and(|d| d.has(b"FontFile2") || d.has(b"FontFile3") || d.has(b"FontFile"))
    });
    (text, width_in, embedded)
}

fn check_vector_files(target: &FigureTarget, expected: &[&str]) {
    let width_in = target.options.size.width_in();
    let (texts, svg_w) = svg_texts(&target.file(FigureFormat::Svg));
    assert!(
        (svg_w - width_in).abs() < WIDTH_TOL_IN,
        "svg is {svg_w} in wide, expected {width_in}"
    );
    for want in expected {
        assert!(
            texts.iter().any(|t| t.contains(want)),
            "no SVG text contains {want:?}; texts: {texts:?}"
        );
    }
    let (text, pdf_w, embedded) = pdf_facts(&target.file(FigureFormat::Pdf));
    assert!(embedded, "the PDF embeds no font program");
    assert!(
        (pdf_w - width_in).abs() < WIDTH_TOL_IN,
        "pdf is {pdf_w} in wide, expected {width_in}"
    );
    // Text extraction may split or space words differently; compare without whitespace.
    let squeeze = |s: &str| s.chars().filter(|c| !c.is_whitespace()).collect::<String>();
    let flat = squeeze(&text);
    for want in expected {
        assert!(
            flat.contains(&squeeze(want)),
            "the PDF's text lacks {want:?}; it reads: {text}"
        );
    }
}

fn all_formats(size: FigureSize) -> FigureOptions {
    FigureOptions::new(&FigureFormat::ALL, size).unwrap()
}

#[test]
fn cdf_comes_out_as_png_svg_and_pdf_at_both_sizes() {
    let dir = scratch("cdf");
    let a = [1.0, 2.5, 3.0, 4.2];
    let b = [0.5, 1.5, 2.0];
    for size in [FigureSize::Column, FigureSize::Page] {
        let target = FigureTarget::new(dir.join(format!("cdf_{size:?}.png")), all_formats(size));
        let px = cdf_plot(
            &target,
            "R1 errors",
            "axis error (°)",
            &[("ours", &a), ("paper", &b)],
        )
        .unwrap();
        for f in target.files() {
            assert!(f.is_file(), "{} missing", f.display());
        }
        let png = image::open(target.file(FigureFormat::Png)).unwrap();
        assert_eq!((png.width(), png.height()), px);
        check_vector_files(
            &target,
            &[
                "R1 errors",
                "axis error (°)",
                "fraction of trials",
                "ours (median",
                "paper (median",
            ],
        );
    }
}

#[test]
fn column_figures_are_narrower_canvases_than_page_figures() {
    let dir = scratch("sizes");
    let pts = [(1.0, 2.0), (2.0, 3.0), (3.0, 2.5)];
    let size_of = |size| {
        line_plot(
            FigureTarget::new(dir.join(format!("l_{size:?}.png")), all_formats(size)),
            "t",
            "x",
            "y",
            &[("s", &pts)],
            &LineOverlay::default(),
        )
        .unwrap()
    };
    let column = size_of(FigureSize::Column);
    let page = size_of(FigureSize::Page);
    assert_eq!(
        page, FIGURE_SIZE_PX,
        "page size is the PNG size figures always had"
    );
    let ratio = column.0 as f64 / page.0 as f64;
    let want = FigureSize::COLUMN_WIDTH_IN / FigureSize::PAGE_WIDTH_IN;
    assert!(
        (ratio - want).abs() < 0.01,
        "column/page canvas width {ratio}, expected {want}"
    );
}

#[test]
fn radio_map_and_heatmap_carry_labels_and_legend_in_every_format() {
    let dir = scratch("maps");
    let x = [0.5, 1.5, 2.5, 3.5];
    let y = [0.5, 1.5];
    let values = [-40.0, -45.0, -50.0, f64::NAN, -42.0, -47.0, -52.0, -60.0];
    let grid = Grid {
        x: &x,
        y: &y,
        values: &values,
    };
    let segments = [Segment {
        a_m: [0.0, 0.0],
        b_m: [4.0, 0.0],
        kind: SegmentKind::Wall,
    }];
    let markers = [Marker {
        x: 1.0,
        y: 1.0,
        label: "AP1",
        kind: MarkerKind::AccessPoint,
    }];
    for size in [FigureSize::Column, FigureSize::Page] {
        let target = FigureTarget::new(dir.join(format!("map_{size:?}.png")), all_formats(size));
        radio_map(
            &target,
            &RadioMapSpec {
                title: "hall, AP1",
                grid,
                value_range: None,
                segments: &segments,
                markers: &markers,
            },
        )
        .unwrap();
        check_vector_files(
            &target,
            &[
                "hall, AP1",
                "x (m)",
                "y (m)",
                "received power (dBm)",
                "wall",
                "AP1",
            ],
        );
        let target = FigureTarget::new(dir.join(format!("heat_{size:?}.png")), all_formats(size));
        orientation_heatmap(&target, "heat", &grid, (1.0, 1.0), Some((2.0, 1.0))).unwrap();
        check_vector_files(
            &target,
            &["local antenna E_angle α (°)", "received power (dB)"],
        );
    }
}

#[test]
fn only_the_formats_asked_for_are_written() {
    let dir = scratch("subset");
    let opts = FigureOptions::parse("svg, pdf", "column").unwrap();
    assert_eq!(opts.formats(), &[FigureFormat::Svg, FigureFormat::Pdf]);
    assert_eq!(opts.display_format(), FigureFormat::Svg);
    let target = FigureTarget::new(dir.join("c.png"), opts);
    cdf_plot(&target, "t", "x", &[("s", &[1.0, 2.0])]).unwrap();
    assert!(!target.file(FigureFormat::Png).exists());
    assert!(target.file(FigureFormat::Svg).is_file());
    assert!(target.file(FigureFormat::Pdf).is_file());
    assert!(FigureOptions::parse("png,tiff", "page").is_err());
    assert!(FigureOptions::parse("", "page").is_err());
    assert!(FigureOptions::parse("png", "poster").is_err());
    // Bare paths stay PNG-only at page size.
    let t: FigureTarget = dir.join("d.png").into();
    assert_eq!(t.options, FigureOptions::default());
}
