//! Reports for people: tables rendered as HTML, Markdown and LaTeX (booktabs), and a
//! document of sections that becomes one self-contained HTML file (plots inlined as
//! SVG) or a Markdown file. Output depends only on the inputs, so a re-run on unchanged
//! input gives identical files.

use std::fmt::Write as _;

/// A table: caption, header, rows of cells (text; numbers already formatted).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Caption.
    pub caption: String,
    /// Column headings.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

/// Escapes text for HTML.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes text for LaTeX (outside math): [`crate::present::latex::text`].
pub fn latex_escape(s: &str) -> String {
    crate::present::latex::text(s)
}

impl Table {
    /// GitHub Markdown.
    pub fn to_markdown(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|");
        let mut s = String::new();
        if !self.caption.is_empty() {
            let _ = writeln!(s, "**{}**\n", self.caption);
        }
        let _ = writeln!(
            s,
            "| {} |",
            self.header
                .iter()
                .map(|h| esc(h))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(s, "|{}", "---|".repeat(self.header.len()));
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| {} |",
                r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")
            );
        }
        s
    }

    /// An HTML table (escaped).
    pub fn to_html(&self) -> String {
        let mut s = String::from("<table>\n");
        if !self.caption.is_empty() {
            let _ = writeln!(s, "<caption>{}</caption>", html_escape(&self.caption));
        }
        s.push_str("<thead><tr>");
        for h in &self.header {
            let _ = write!(s, "<th>{}</th>", html_escape(h));
        }
        s.push_str("</tr></thead>\n<tbody>\n");
        for r in &self.rows {
            s.push_str("<tr>");
            for c in r {
                let cell = crate::present::latex::html_name(c).unwrap_or_else(|| html_escape(c));
                let _ = write!(s, "<td>{cell}</td>");
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</tbody>\n</table>\n");
        s
    }

    /// A LaTeX table in booktabs style (`\toprule`, `\midrule`, `\bottomrule`);
    /// derivative names typeset (`$Y_{\dot{v}vv}$`), numbers right-aligned.
    pub fn to_latex(&self) -> String {
        let mut s = String::from("\\begin{table}[H]\n\\centering\n\\small\n");
        if !self.caption.is_empty() {
            let _ = writeln!(s, "\\caption{{{}}}", latex_escape(&self.caption));
        }
        // Columns of numbers right-aligned, others left.
        let align: String = (0..self.header.len())
            .map(|k| {
                let mut col = self
                    .rows
                    .iter()
                    .filter_map(|r| r.get(k))
                    .filter(|c| !c.is_empty());
                if col.clone().next().is_some() && col.all(|c| crate::present::latex::is_number(c))
                {
                    'r'
                } else {
                    'l'
                }
            })
            .collect();
        let _ = writeln!(s, "\\begin{{tabular}}{{{align}}}");
        s.push_str("\\toprule\n");
        let _ = writeln!(
            s,
            "{} \\\\",
            self.header
                .iter()
                .map(|h| latex_escape(h))
                .collect::<Vec<_>>()
                .join(" & ")
        );
        s.push_str("\\midrule\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{} \\\\",
                r.iter()
                    .map(|c| crate::present::latex::cell(c))
                    .collect::<Vec<_>>()
                    .join(" & ")
            );
        }
        s.push_str("\\bottomrule\n\\end{tabular}\n\\end{table}\n");
        s
    }
}

/// One block of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of text.
    Text(String),
    /// A list of items.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// An SVG plot (its file name in the output folder, its caption, its SVG text).
    Plot {
        /// Path relative to the report.
        file: String,
        /// Caption.
        caption: String,
        /// The SVG document, inlined in HTML.
        svg: String,
    },
}

/// A section of a report.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Heading.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

/// A report document.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Title.
    pub title: String,
    /// Sections.
    pub sections: Vec<Section>,
}

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{border-bottom:2px solid #246;padding-bottom:.2em}h2{color:#246;margin-top:2em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}caption{text-align:left;font-weight:bold;padding:.3em 0}\
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:right}th{background:#eef2f7}td:first-child,th:first-child{text-align:left}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:.9em;color:#555}\
.fail{color:#a00;font-weight:bold}.ok{color:#070}@media print{body{max-width:none;margin:0;font-size:.85em}nav{display:none}section#s1{page-break-after:always}figure,table{page-break-inside:avoid}}";

impl Document {
    /// One self-contained HTML file: style inline, plots inline as SVG.
    pub fn to_html(&self) -> String {
        let mut s = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            html_escape(&self.title),
            html_escape(&self.title)
        );
        s.push_str("<nav><ol>\n");
        for (k, sec) in self.sections.iter().enumerate() {
            let _ = writeln!(
                s,
                "<li><a href=\"#s{k}\">{}</a></li>",
                html_escape(&sec.title)
            );
        }
        s.push_str("</ol></nav>\n");
        for (k, sec) in self.sections.iter().enumerate() {
            let _ = writeln!(
                s,
                "<section id=\"s{k}\">\n<h2>{}</h2>",
                html_escape(&sec.title)
            );
            for b in &sec.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(s, "<p>{}</p>", html_escape(t));
                    }
                    Block::List(items) => {
                        s.push_str("<ul>\n");
                        for i in items {
                            let class = if i.starts_with("failed") {
                                " class=\"fail\""
                            } else {
                                ""
                            };
                            let _ = writeln!(s, "<li{class}>{}</li>", html_escape(i));
                        }
                        s.push_str("</ul>\n");
                    }
                    Block::Table(t) => s.push_str(&t.to_html()),
                    Block::Plot { caption, svg, .. } => {
                        // The SVG without its XML prolog, inline.
                        let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
                        let _ = writeln!(
                            s,
                            "<figure>\n{body}\n<figcaption>{}</figcaption>\n</figure>",
                            html_escape(caption)
                        );
                    }
                }
            }
            s.push_str("</section>\n");
        }
        s.push_str("</body>\n</html>\n");
        s
    }

    /// Markdown, plots linked by their file names.
    pub fn to_markdown(&self) -> String {
        let mut s = format!("# {}\n\n", self.title);
        for sec in &self.sections {
            let _ = writeln!(s, "## {}\n", sec.title);
            for b in &sec.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(s, "{t}\n");
                    }
                    Block::List(items) => {
                        for i in items {
                            let _ = writeln!(s, "- {i}");
                        }
                        s.push('\n');
                    }
                    Block::Table(t) => {
                        let _ = writeln!(s, "{}", t.to_markdown());
                    }
                    Block::Plot { file, caption, .. } => {
                        let _ = writeln!(s, "![{caption}]({file})\n");
                    }
                }
            }
        }
        s
    }

    /// The tables only, as LaTeX fragments (booktabs) one after another, for `\input`
    /// into a paper.
    pub fn to_latex_tables(&self) -> String {
        let mut s = format!(
            "% {} — tables (needs \\usepackage{{booktabs}} and \\usepackage{{float}})\n",
            self.title
        );
        for sec in &self.sections {
            for b in &sec.blocks {
                if let Block::Table(t) = b {
                    s.push('\n');
                    s.push_str(&t.to_latex());
                }
            }
        }
        s
    }

    /// A complete LaTeX document that pdflatex compiles: every section, its text, lists,
    /// tables and figures (the PNG twin of each SVG plot).
    pub fn to_latex(&self) -> String {
        let mut s = crate::present::latex::preamble(&self.title);
        for sec in &self.sections {
            let _ = writeln!(s, "\n\\section{{{}}}", latex_escape(&sec.title));
            for b in &sec.blocks {
                match b {
                    Block::Text(t) => {
                        let _ = writeln!(s, "{}\n", latex_escape(t));
                    }
                    Block::List(items) if !items.is_empty() => {
                        s.push_str("\\begin{itemize}\n");
                        for i in items {
                            let _ = writeln!(s, "\\item {}", latex_escape(i));
                        }
                        s.push_str("\\end{itemize}\n");
                    }
                    Block::List(_) => {}
                    Block::Table(t) => s.push_str(&t.to_latex()),
                    Block::Plot { file, caption, .. } => {
                        let png = file.strip_suffix(".svg").unwrap_or(file);
                        let _ = writeln!(
                            s,
                            "\\begin{{figure}}[H]\n\\centering\n\\includegraphics[width=0.85\\linewidth]{{{png}.png}}\n\\caption{{{}}}\n\\end{{figure}}",
                            latex_escape(caption)
                        );
                    }
                }
            }
        }
        s.push_str("\n\\end{document}\n");
        s
    }
}

#[cfg(test)]
mod tests {

    use crate::present::report::{Block, Document, Section, Table};
    fn t() -> Table {
        Table {
            caption: "Y_rrv & friends <1%>".into(),
            header: vec!["name".into(), "value".into()],
            rows: vec![vec!["Y_rrv".into(), "−1.0 ± 0.5".into()]],
        }
    }

    #[test]
    fn html_escapes_and_latex_is_booktabs() {
        let h = t().to_html();
        assert!(h.contains("&amp; friends &lt;1%&gt;"));
        let l = t().to_latex();
        assert!(l.contains("\\toprule") && l.contains("\\midrule") && l.contains("\\bottomrule"));
        assert!(l.contains("Y\\_rrv \\& friends $<$1\\%$>$"), "{l}");
        assert!(l.contains("$-1.0 \\pm  0.5$"), "{l}");
        assert!(l.contains("\\begin{tabular}{lr}"), "{l}");
        let m = t().to_markdown();
        assert!(m.contains("| Y_rrv | −1.0 ± 0.5 |"));
    }

    #[test]
    fn document_inlines_svg_without_prolog() {
        let d = Document {
            title: "r".into(),
            sections: vec![Section {
                title: "s".into(),
                blocks: vec![Block::Plot {
                    file: "a.svg".into(),
                    caption: "c".into(),
                    svg: "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>".into(),
                }],
            }],
        };
        let h = d.to_html();
        assert!(h.contains("<figure>\n<svg width=\"1\"></svg>"));
        assert!(!h.contains("<?xml"));
        assert!(d.to_markdown().contains("![c](a.svg)"));
    }
}
