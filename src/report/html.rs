//! The page's HTML: escaping, tables and the page shell (inline style, a content
//! security policy that forbids every network request and every script).

use std::fmt::Write;

/// `text` with `&`, `<`, `>` and `"` escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// One table cell: its text, and the exact value a reader (or a test) can take from its
/// `data-value` attribute.
pub struct Cell {
    /// What the cell shows.
    pub text: String,
    /// The value behind it, exactly (a number in its shortest round-trip form).
    pub value: Option<String>,
    /// An `id` for links to this row's first cell.
    pub id: Option<String>,
    /// A link the text leads to (`#failures`).
    pub href: Option<String>,
}

impl Cell {
    /// A cell of text.
    pub fn text(text: impl Into<String>) -> Cell {
        Cell { text: text.into(), value: None, id: None, href: None }
    }

    /// A number shown to 4 significant digits, its value exact.
    pub fn number(x: Option<f64>) -> Cell {
        match x {
            Some(x) => Cell { value: Some(format!("{x}")), ..Cell::text(shown(x)) },
            None => Cell::text("—"),
        }
    }

    /// A count.
    pub fn count(n: u64) -> Cell {
        Cell { value: Some(n.to_string()), ..Cell::text(n.to_string()) }
    }
}

/// `x` as the report's tables show it: 4 significant digits.
pub fn shown(x: f64) -> String {
    crate::model::shown::sig(x, 4)
}

/// A table with `header` (none where every name is empty) and `rows`; `class` names it
/// for the tests and the style.
pub fn table(class: &str, header: &[String], rows: &[Vec<Cell>]) -> String {
    let mut s = format!("<table class=\"{}\">\n", escape(class));
    if header.iter().any(|h| !h.is_empty()) {
        s.push_str("<thead><tr>");
        for h in header {
            let _ = write!(s, "<th>{}</th>", escape(h));
        }
        s.push_str("</tr></thead>\n");
    }
    s.push_str("<tbody>\n");
    for row in rows {
        s.push_str("<tr>");
        for c in row {
            s.push_str("<td");
            if let Some(id) = &c.id {
                let _ = write!(s, " id=\"{}\"", escape(id));
            }
            if let Some(v) = &c.value {
                let _ = write!(s, " data-value=\"{}\"", escape(v));
            }
            match &c.href {
                Some(h) => {
                    let _ = write!(s, "><a href=\"{}\">{}</a></td>", escape(h), escape(&c.text));
                }
                None => {
                    let _ = write!(s, ">{}</td>", escape(&c.text));
                }
            }
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody></table>\n");
    s
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:2em}\
table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}\
th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}pre{background:#f7f7f7;padding:0.6em;overflow:auto}\
.chart svg{max-width:100%;height:auto}.wide{overflow-x:auto}.read{color:#444;font-style:italic}.state{font-weight:bold}";

/// The whole page: `title` and the already-built `body`.
pub fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; img-src data:\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(title)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_numbers_keep_their_exact_value() {
        assert_eq!(escape("a < b & \"c\" > d"), "a &lt; b &amp; &quot;c&quot; &gt; d");
        let t = table("t", &["x".into()], &[vec![Cell::number(Some(0.1 + 0.2))]]);
        assert!(t.contains("data-value=\"0.30000000000000004\">0.3000</td>"), "{t}");
        assert_eq!(shown(1234.5678), "1235");
        assert_eq!(shown(0.5), "0.5000");
    }
}
