//! Self-contained HTML pages for the reports (`report.html` of `compare` and `run`,
//! `check.html`, `ablation.html`, `sweep.html`): real tables, PASS/FAIL in colour, the
//! versions, the commit and the date, the scenario files, and every figure embedded as a
//! `data:` URI, so that one file opens offline and can be mailed or attached to a CI run
//! with nothing beside it.
use std::fmt::Write as _;
use std::path::Path;

use crate::error::HarnessError;

/// `s` with `&`, `<`, `>` and `"` escaped: text and attribute values of HTML and XML (the
/// reports, and the JUnit XML of `check`).
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The PASS (true) or FAIL (false) badge, as HTML.
pub fn badge(pass: bool) -> &'static str {
    if pass {
        "<span class=\"pass\">PASS</span>"
    } else {
        "<span class=\"fail\">FAIL</span>"
    }
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= c.len() {
                out.push(A[(n >> shift) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The current UTC date and time, `2026-12-14 23:05 UTC` (no time-zone data needed).
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Howard Hinnant's civil-from-days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

/// A table cell: its text and how it is shown.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// Text, left-aligned.
    Text(String),
    /// A number, right-aligned.
    Num(String),
    /// A PASS (true) or FAIL (false) badge.
    Pass(bool),
    /// What went wrong, in the FAIL badge's red (a sweep row that did not finish).
    Failed(String),
}

impl Cell {
    /// A number with `decimals` decimals (a dash where it is not finite).
    pub fn num(v: f64, decimals: usize) -> Self {
        if v.is_finite() {
            Cell::Num(format!("{v:.decimals$}"))
        } else {
            Cell::Num("–".into())
        }
    }

    /// An optional number (a dash where there is none).
    pub fn opt(v: Option<f64>, decimals: usize) -> Self {
        v.map_or(Cell::Num("–".into()), |v| Cell::num(v, decimals))
    }
}

/// A page under construction.
#[derive(Debug, Default)]
pub struct Page {
    body: String,
    /// The tables added, for a test or a caller to count.
    pub tables: usize,
    /// The figures added.
    pub figures: usize,
}

const STYLE: &str = "body{font-family:system-ui,-apple-system,'DejaVu Sans',sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:2em;border-bottom:1px solid #ddd;padding-bottom:.2em}\
.meta{color:#555;font-size:.92em}.meta code{background:#f3f3f3;padding:0 .3em}\
table{border-collapse:collapse;margin:1em 0;font-size:.93em}caption{text-align:left;color:#555;padding-bottom:.3em}th,td{border:1px solid #d8d8d8;padding:.3em .6em}\
th{background:#f1f4f8;text-align:left}td.num{text-align:right;font-variant-numeric:tabular-nums;font-family:ui-monospace,'DejaVu Sans Mono',monospace}\
tr:nth-child(even) td{background:#fafafa}.pass{background:#1e7d32;color:#fff;padding:.1em .5em;border-radius:3px;font-weight:600}\
.fail{background:#c62828;color:#fff;padding:.1em .5em;border-radius:3px;font-weight:600}\
pre{background:#f6f6f6;padding:1em;overflow-x:auto;font-size:.85em}img{max-width:100%;border:1px solid #ddd}\
figure{margin:1.5em 0}.wide{overflow-x:auto}figcaption{color:#555}details{margin:1em 0}summary{cursor:pointer;color:#1a4f8a}";

const CHECK: &str = "var gsErrors=0;window.addEventListener('error',function(){gsErrors++;});\
window.addEventListener('load',function(){var im=Array.prototype.slice.call(document.images);\
var b=document.body;b.setAttribute('data-images',im.length);\
b.setAttribute('data-images-loaded',im.filter(function(i){return i.complete&&i.naturalWidth>0;}).length);\
b.setAttribute('data-errors',gsErrors);});";

impl Page {
    /// An empty page.
    pub fn new() -> Self {
        Self::default()
    }

    /// A section heading.
    pub fn h2(&mut self, title: &str) {
        let _ = writeln!(self.body, "<h2>{}</h2>", escape(title));
    }

    /// A paragraph.
    pub fn p(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", escape(text));
    }

    /// Raw HTML (already escaped by the caller).
    pub fn raw(&mut self, html: &str) {
        self.body.push_str(html);
    }

    /// A table with a caption, a header row and rows of cells.
    pub fn table(&mut self, id: &str, caption: &str, header: &[&str], rows: &[Vec<Cell>]) {
        let _ = write!(
            self.body,
            "<div class=\"wide\"><table id=\"{}\"><caption>{}</caption><thead><tr>",
            escape(id),
            escape(caption)
        );
        for h in header {
            let _ = write!(self.body, "<th>{}</th>", escape(h));
        }
        self.body.push_str("</tr></thead><tbody>\n");
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                match c {
                    Cell::Text(t) => {
                        let _ = write!(self.body, "<td>{}</td>", escape(t));
                    }
                    Cell::Num(t) => {
                        let _ = write!(self.body, "<td class=\"num\">{}</td>", escape(t));
                    }
                    Cell::Failed(t) => {
                        let _ = write!(self.body, "<td><span class=\"fail\">{}</span></td>", escape(t));
                    }
                    Cell::Pass(ok) => {
                        let _ = write!(self.body, "<td>{}</td>", badge(*ok));
                    }
                }
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</tbody></table></div>\n");
        self.tables += 1;
    }

    /// A text block, folded under `summary`.
    pub fn details_pre(&mut self, summary: &str, text: &str) {
        let _ = writeln!(
            self.body,
            "<details><summary>{}</summary><pre>{}</pre></details>",
            escape(summary),
            escape(text)
        );
    }

    /// A figure: the PNG at `png` embedded, with its caption and a link to the SVG beside it.
    pub fn figure(&mut self, png: &Path, title: &str, caption: &str, svg_name: &str) -> Result<(), HarnessError> {
        let bytes = std::fs::read(png).map_err(|err| HarnessError::Read {
            path: png.to_path_buf(),
            err,
        })?;
        let _ = writeln!(
            self.body,
            "<figure><img src=\"data:image/png;base64,{}\" alt=\"{}\"><figcaption>{} (<a href=\"{}\">SVG</a>)</figcaption></figure>",
            base64(&bytes),
            escape(title),
            escape(caption),
            escape(svg_name)
        );
        self.figures += 1;
        Ok(())
    }

    /// The whole page: head with the style, the title, the meta line, the body, and a check
    /// that, once loaded, writes on `<body>` how many images there are and how many decoded
    /// (`data-images`, `data-images-loaded`) and how many script errors occurred
    /// (`data-errors`): what the CI's headless browser reads back (`.ci/browser-check`).
    pub fn finish(&self, title: &str, meta: &str) -> String {
        format!(
            "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{t}</title>\n<style>{STYLE}</style>\n<script>{CHECK}</script></head><body>\n<h1>{t}</h1>\n<p class=\"meta\">{meta}</p>\n{body}</body></html>\n",
            t = escape(title),
            body = self.body
        )
    }
}

/// The versions, `commit` and the date, as the meta line of a report.
pub fn meta_line(commit: &str) -> String {
    format!(
        "gantry-suite <code>{}</code> · commit <code>{}</code> · MuJoCo <code>{}</code> (mujoco-rs <code>{}</code>) · made {}",
        escape(crate::SUITE_VERSION),
        escape(commit),
        escape(crate::MUJOCO_VERSION),
        escape(crate::MUJOCO_RS_VERSION),
        now_utc()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn tables_escape_and_colour_their_cells() {
        let mut p = Page::new();
        p.table(
            "t",
            "a <caption>",
            &["x", "ok"],
            &[vec![Cell::Text("<b>".into()), Cell::Pass(false)]],
        );
        let html = p.finish("T & U", "m");
        assert!(html.contains("&lt;b&gt;") && html.contains("class=\"fail\">FAIL") && html.contains("T &amp; U"));
        assert_eq!(p.tables, 1);
    }
}
