//! `report.html`: the report as one self-contained page. The Markdown of `report.md` is
//! rendered with pulldown-cmark (tables included), every figure it shows is inlined as a
//! `data:` URI (PNG or SVG; a PDF-only figure becomes a link to its file), and the style
//! sheet is inline, so the page opens from disk with no network and no other file, except
//! the relative links it keeps (the 3-D views in `view/`, CSV files).

use crate::ReportsError;
use base64::Engine as _;
use pulldown_cmark::{CowStr, Event, Options, Parser, Tag, TagEnd};
use std::path::Path;

/// File name of the page inside the output folder.
pub const REPORT_HTML: &str = "report.html";

const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,'DejaVu Sans',sans-serif;\
margin:0 auto;max-width:70em;padding:1em 2em;line-height:1.45;color:#1d2026;background:#fff}\
h1,h2,h3{line-height:1.2}h2{border-bottom:1px solid #d8d8d8;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.92em;display:block;overflow-x:auto}\
th,td{border:1px solid #c8c8c8;padding:.25em .6em;text-align:left;vertical-align:top}\
th{background:#f2f2f2}tr:nth-child(even) td{background:#fafafa}\
img{max-width:100%;height:auto;display:block;margin:.5em 0}td img{max-width:30em}\
code{background:#f2f2f2;padding:0 .2em;border-radius:3px}a{color:#0072b2}";

/// The MIME type of a figure file this page can show inline, by extension.
fn inline_mime(path: &str) -> Option<&'static str> {
    let ext = path.rsplit('.').next()?.to_ascii_lowercase();
    match ext.as_str() {
        "png" => Some("image/png"),
        "svg" => Some("image/svg+xml"),
        _ => None,
    }
}

/// A relative link into the folder (not a URL, not absolute, no `..`).
fn is_local(dest: &str) -> bool {
    !dest.contains("://")
        && !dest.starts_with('/')
        && !dest.starts_with("data:")
        && !dest.starts_with('#')
        && !dest.split('/').any(|c| c == "..")
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page of `markdown` (a `report.md` text) whose relative figure paths are read from
/// `dir`. A figure that is not there (or a PDF) becomes a link to its path, never a broken
/// image; an image from outside `dir` is an error.
pub fn report_html(title: &str, markdown: &str, dir: &Path) -> Result<String, ReportsError> {
    let mut opts = Options::empty();
    opts.insert(Options::ENABLE_TABLES);
    let mut events = Vec::new();
    // Whether each open image became a link (a PDF figure), to close it the same way.
    let mut open_images: Vec<bool> = Vec::new();
    for event in Parser::new_ext(markdown, opts) {
        match event {
            Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            }) if is_local(&dest_url) => {
                let path = dir.join(dest_url.as_ref());
                let as_link = inline_mime(&dest_url).is_none() || !path.is_file();
                if as_link {
                    events.push(Event::Start(Tag::Link {
                        link_type,
                        dest_url,
                        title,
                        id,
                    }));
                } else {
                    let bytes = std::fs::read(&path)
                        .map_err(|e| ReportsError::io("read figure", &path, e))?;
                    let uri = format!(
                        "data:{};base64,{}",
                        inline_mime(&dest_url).unwrap_or("application/octet-stream"),
                        base64::engine::general_purpose::STANDARD.encode(bytes)
                    );
                    events.push(Event::Start(Tag::Image {
                        link_type,
                        dest_url: CowStr::from(uri),
                        title,
                        id,
                    }));
                }
                open_images.push(as_link);
            }
            Event::Start(Tag::Image { .. }) => {
                return Err(ReportsError::invalid(
                    "report.html",
                    "an image outside the report folder would need the network or another file",
                ));
            }
            Event::End(TagEnd::Image) => {
                if open_images.pop() == Some(true) {
                    events.push(Event::End(TagEnd::Link));
                } else {
                    events.push(Event::End(TagEnd::Image));
                }
            }
            // Raw HTML in the Markdown could load anything; show it as text instead.
            Event::Html(h) | Event::InlineHtml(h) => events.push(Event::Text(h)),
            e => events.push(e),
        }
    }
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, events.into_iter());
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<main>\n{body}</main>\n\
         </body>\n</html>\n",
        escape(title)
    ))
}

/// Rewrites the figure links of `markdown` (`](figures/NAME.png)`) to `extension`, for a
/// report whose figures were written in another format than PNG.
pub(crate) fn figure_links_as(markdown: &str, extension: &str) -> String {
    const KEY: &str = "](figures/";
    let mut out = String::with_capacity(markdown.len());
    let mut rest = markdown;
    while let Some(i) = rest.find(KEY) {
        let (head, tail) = rest.split_at(i + KEY.len());
        out.push_str(head);
        let end = tail.find(')').unwrap_or(tail.len());
        let dest = &tail[..end];
        match dest.strip_suffix(".png") {
            Some(stem) if !dest.contains(char::is_whitespace) => {
                out.push_str(stem);
                out.push('.');
                out.push_str(extension);
            }
            _ => out.push_str(dest),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_links_change_extension_only_for_figures() {
        let md = "![a](figures/x.png) and [csv](csv/x.png) ![b](figures/y.png)\n";
        assert_eq!(
            figure_links_as(md, "svg"),
            "![a](figures/x.svg) and [csv](csv/x.png) ![b](figures/y.svg)\n"
        );
    }

    #[test]
    fn raw_html_and_outside_images_are_not_passed_through() {
        let dir = std::env::temp_dir();
        let page = report_html("t", "<script>alert(1)</script>\n\ntext", &dir).unwrap();
        assert!(!page.contains("<script>"));
        assert!(report_html("t", "![x](https://example.invalid/a.png)", &dir).is_err());
        assert!(report_html("t", "![x](../a.png)", &dir).is_err());
    }

    #[test]
    fn pdf_figures_become_links_and_tables_become_tables() {
        let dir = std::env::temp_dir();
        let md = "| a | b |\n|---|---|\n| 1 | 2 |\n\n![cap](figures/f.pdf)\n";
        let page = report_html("t", md, &dir).unwrap();
        assert!(
            page.contains("<table>") && page.contains("<td>2</td>"),
            "{page}"
        );
        assert!(page.contains("<a href=\"figures/f.pdf\">cap</a>"), "{page}");
        assert!(!page.contains("<img"));
    }
}
