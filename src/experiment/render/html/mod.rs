//! The report as one self-contained web page (`report.html`), and the pieces every navrec
//! page shares (the sweep's `sweep.html` uses them too): text escaping, the data embedded as
//! JSON, the page frame with its inline styles and scripts. A page fetches nothing when it
//! is opened (no network, no other file), so it can be mailed or opened from a cluster's
//! file system; its numbers are plain HTML tables, there with scripts off, and its scripts
//! draw the plots from the embedded data and set `window.navrecReady` when they have run
//! (what the browser test and `docs/pages_bench.py` wait for).

mod paths;
mod report;

pub use report::report_html;

use serde::Serialize;

/// The styles every page shares.
pub(crate) const PAGE_CSS: &str = include_str!("page.css");
/// The scripts every page shares (tooltip, SVG, sortable tables, copying commands).
pub(crate) const COMMON_JS: &str = include_str!("common.js");

/// `s` as HTML text or attribute value.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `v` as JSON that can sit inside `<script type="application/json">`: a `</` in a string
/// would end the script element early, so it is written `<\/` (the same string to a JSON
/// parser), and `<!--` is broken up for the same reason.
pub(crate) fn script_json<T: Serialize>(v: &T) -> anyhow::Result<String> {
    let text = serde_json::to_string(v)
        .map_err(|e| anyhow::anyhow!("cannot write the page's data as JSON: {e}"))?;
    Ok(text.replace("</", "<\\/").replace("<!--", "<\\u0021--"))
}

/// A word of a shell command line: as it is when it needs no quoting, else in single quotes
/// (so a copied command works for a folder with a space in its name).
pub(crate) fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+,=:@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// A number rounded to `decimals` places, for the embedded data (fewer bytes; NaN and the
/// infinities, which JSON cannot hold, become null).
pub(crate) fn rounded(v: f64, decimals: i32) -> Option<f64> {
    let k = 10f64.powi(decimals);
    v.is_finite().then(|| (v * k).round() / k)
}

/// One page: its title, the HTML of its body (rendered here, numbers included), its data
/// and its own styles and script after the shared ones.
pub(crate) struct Page<'a> {
    pub title: &'a str,
    pub body: String,
    /// The data the scripts read, as [`script_json`] wrote it.
    pub data_json: String,
    pub css: &'a str,
    pub js: &'a str,
}

impl Page<'_> {
    /// The whole document.
    pub fn render(&self) -> String {
        let mut s = String::with_capacity(self.body.len() + self.data_json.len() + 40_000);
        s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
        s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
        // Nothing may be fetched: no source but the page itself for anything.
        s += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:\">\n";
        s += &format!("<title>{}</title>\n<style>\n", escape(self.title));
        s += PAGE_CSS;
        s += self.css;
        s += "</style>\n</head>\n<body>\n";
        s += &self.body;
        s += "\n<div id=\"tooltip\" role=\"tooltip\" hidden></div>\n";
        s += "<script type=\"application/json\" id=\"navrec-data\">";
        s += &self.data_json;
        s += "</script>\n<script>\n";
        s += COMMON_JS;
        s += self.js;
        s += "</script>\n</body>\n</html>\n";
        s
    }
}

/// An HTML table: `head` cells (already HTML) and rows of cells (already HTML), with
/// `attrs` on the table element; a wide one scrolls by itself, not the page.
pub(crate) fn table(attrs: &str, head: &[String], rows: &[String]) -> String {
    let mut s = format!("<div class=\"scroll\"><table {attrs}>\n<thead><tr>");
    for h in head {
        s += &format!("<th>{h}</th>");
    }
    s += "</tr></thead>\n<tbody>\n";
    for r in rows {
        s += r;
        s += "\n";
    }
    s += "</tbody>\n</table></div>\n";
    s
}

/// A list of problems (recordings left out, points not done, warnings) as a warning box;
/// empty when there are none.
pub(crate) fn problems(title: &str, items: &[String]) -> String {
    if items.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "<section class=\"problems\" id=\"problems\">\n<h2>{}</h2>\n<ul>\n",
        escape(title)
    );
    for i in items {
        s += &format!("<li>{i}</li>\n");
    }
    s += "</ul>\n</section>\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_data_cannot_end_its_element() {
        let j = script_json(&serde_json::json!({"f": "a</script><!--b"})).unwrap();
        assert!(!j.contains("</") && !j.contains("<!--"), "{j}");
        let back: serde_json::Value = serde_json::from_str(&j).unwrap();
        assert_eq!(back["f"], "a</script><!--b");
    }

    #[test]
    fn text_and_shell_words_are_quoted() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        assert_eq!(shell_word("out/exp-1/a.mcap"), "out/exp-1/a.mcap");
        assert_eq!(shell_word("my dir/it's"), "'my dir/it'\\''s'");
        assert_eq!(rounded(1.23456, 2), Some(1.23));
        assert_eq!(rounded(f64::NAN, 2), None);
    }
}
