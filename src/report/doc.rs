//! A report document rendered both as Markdown and as HTML, and its tables as CSV (polars).

use polars::prelude::*;
use polars_io::csv::write::CsvWriter;
use polars_io::SerWriter;
use std::path::Path;

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Num(f64),
    Text(String),
    Empty,
}

impl From<f64> for Cell {
    fn from(x: f64) -> Cell {
        if x.is_finite() {
            Cell::Num(x)
        } else {
            Cell::Empty
        }
    }
}
impl From<Option<f64>> for Cell {
    fn from(x: Option<f64>) -> Cell {
        x.map_or(Cell::Empty, Cell::from)
    }
}
impl From<&str> for Cell {
    fn from(s: &str) -> Cell {
        Cell::Text(s.to_string())
    }
}
impl From<String> for Cell {
    fn from(s: String) -> Cell {
        Cell::Text(s)
    }
}

impl Cell {
    fn show(&self) -> String {
        match self {
            Cell::Num(x) => super::fmt_num(*x),
            Cell::Text(t) => t.clone(),
            Cell::Empty => "–".into(),
        }
    }
}

/// A table: a CSV file `name.csv` and its rendering in the document.
#[derive(Debug, Clone)]
pub struct Table {
    pub name: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(name: &str, header: &[&str]) -> Table {
        Table {
            name: name.to_string(),
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// A row as shown in the document: keys shortened to 12 characters.
    fn shown(&self, r: &[Cell]) -> Vec<String> {
        self.header
            .iter()
            .zip(r)
            .map(|(h, c)| match c {
                Cell::Text(t) if h == "key" => t.chars().take(12).collect(),
                c => c.show(),
            })
            .collect()
    }

    /// The table as a polars frame: numeric columns whose values are all whole as integers,
    /// other numeric columns as f64 rounded to 12 significant digits (so that a length summed
    /// from lattice spacings reads 19.5, not 19.500000000000004), the others as text.
    pub fn frame(&self) -> PolarsResult<DataFrame> {
        let cols = self
            .header
            .iter()
            .enumerate()
            .map(|(k, h)| {
                let numeric = self.rows.iter().all(|r| !matches!(r[k], Cell::Text(_)));
                if numeric {
                    let v: Vec<Option<f64>> = self
                        .rows
                        .iter()
                        .map(|r| match r[k] {
                            Cell::Num(x) => Some(x),
                            _ => None,
                        })
                        .collect();
                    let whole = v
                        .iter()
                        .flatten()
                        .all(|x| x.fract() == 0.0 && x.abs() < 9e15);
                    if whole {
                        // Counts (and whole lengths) as integers: 2464, not 2464.0.
                        let v: Vec<Option<i64>> = v.iter().map(|x| x.map(|x| x as i64)).collect();
                        Column::new(h.as_str().into(), v)
                    } else {
                        let v: Vec<Option<f64>> = v.iter().map(|x| x.map(readable)).collect();
                        Column::new(h.as_str().into(), v)
                    }
                } else {
                    let v: Vec<Option<String>> = self
                        .rows
                        .iter()
                        .map(|r| match &r[k] {
                            Cell::Text(t) => Some(t.clone()),
                            Cell::Num(x) => Some(x.to_string()),
                            Cell::Empty => None,
                        })
                        .collect();
                    Column::new(h.as_str().into(), v)
                }
            })
            .collect();
        DataFrame::new_infer_height(cols)
    }

    /// The table as CSV in `dir/<name>.csv`: numbers as [`Table::frame`] gives them.
    pub fn write_csv(&self, dir: &Path) -> Result<(), String> {
        let path = dir.join(format!("{}.csv", self.name));
        let mut df = self
            .frame()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let mut f = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        CsvWriter::new(&mut f)
            .include_header(true)
            .finish(&mut df)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

#[derive(Debug, Clone)]
pub enum Block {
    Heading(usize, String),
    Para(String),
    Warning(String),
    Table(Table),
    /// A table written as CSV and only linked from the document (long series).
    TableLink(Table, String),
    /// Figure stem (PNG and SVG beside it) and caption.
    Figure(String, String),
}

#[derive(Debug, Clone, Default)]
pub struct Doc {
    pub blocks: Vec<Block>,
}

/// Text for HTML element content and double- or single-quoted attribute values.
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

/// Text for one Markdown table cell: `|` would end the cell and a newline the row.
fn md_cell(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('|', "\\|")
        .replace(['\n', '\r'], " ")
}

impl Doc {
    pub fn h(&mut self, level: usize, t: impl Into<String>) {
        self.blocks.push(Block::Heading(level, t.into()));
    }
    pub fn p(&mut self, t: impl Into<String>) {
        self.blocks.push(Block::Para(t.into()));
    }
    pub fn warn(&mut self, t: impl Into<String>) {
        self.blocks.push(Block::Warning(t.into()));
    }
    pub fn table(&mut self, t: Table) {
        self.blocks.push(Block::Table(t));
    }
    pub fn figure(&mut self, stem: &str, caption: impl Into<String>) {
        self.blocks
            .push(Block::Figure(stem.to_string(), caption.into()));
    }

    pub fn table_link(&mut self, t: Table, what: impl Into<String>) {
        self.blocks.push(Block::TableLink(t, what.into()));
    }

    pub fn tables(&self) -> impl Iterator<Item = &Table> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Table(t) | Block::TableLink(t, _) => Some(t),
            _ => None,
        })
    }

    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s.push_str(&format!("{} {t}\n\n", "#".repeat(*l))),
                Block::Para(t) => s.push_str(&format!("{t}\n\n")),
                Block::Warning(t) => s.push_str(&format!("> **Warning:** {t}\n\n")),
                Block::TableLink(t, what) => {
                    s.push_str(&format!("{what}: [{0}.csv]({0}.csv)\n\n", t.name))
                }
                Block::Table(t) => {
                    let header: Vec<String> = t.header.iter().map(|h| md_cell(h)).collect();
                    s.push_str(&format!("| {} |\n", header.join(" | ")));
                    s.push_str(&format!("|{}\n", "---|".repeat(t.header.len())));
                    for r in &t.rows {
                        let cells: Vec<String> = t.shown(r).iter().map(|c| md_cell(c)).collect();
                        s.push_str(&format!("| {} |\n", cells.join(" | ")));
                    }
                    s.push_str(&format!("\n([{0}.csv]({0}.csv))\n\n", t.name));
                }
                Block::Figure(stem, cap) => s.push_str(&format!(
                    "![{cap}]({stem}.png)\n\n*{cap}* ([SVG]({stem}.svg))\n\n"
                )),
            }
        }
        s
    }

    pub fn html(&self, title: &str) -> String {
        let mut s = format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title>\n<style>\
body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}}\
table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px}}\
td{{text-align:right}}th{{background:#eee}}img{{max-width:100%}}\
.warn{{background:#fff3cd;border-left:4px solid #e0a800;padding:6px 10px}}</style></head><body>\n",
            html_escape(title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s.push_str(&format!("<h{l}>{}</h{l}>\n", html_escape(t))),
                Block::Para(t) => s.push_str(&format!("<p>{}</p>\n", html_escape(t))),
                Block::Warning(t) => s.push_str(&format!(
                    "<p class=\"warn\"><b>Warning:</b> {}</p>\n",
                    html_escape(t)
                )),
                Block::Table(t) => {
                    s.push_str("<table><tr>");
                    for h in &t.header {
                        s.push_str(&format!("<th>{}</th>", html_escape(h)));
                    }
                    s.push_str("</tr>\n");
                    for r in &t.rows {
                        s.push_str("<tr>");
                        for c in t.shown(r) {
                            s.push_str(&format!("<td>{}</td>", html_escape(&c)));
                        }
                        s.push_str("</tr>\n");
                    }
                    s.push_str(&format!(
                        "</table>\n<p><a href=\"{0}.csv\">{0}.csv</a></p>\n",
                        t.name
                    ));
                }
                Block::TableLink(t, what) => s.push_str(&format!(
                    "<p>{}: <a href=\"{1}.csv\">{1}.csv</a></p>\n",
                    html_escape(what),
                    t.name
                )),
                Block::Figure(stem, cap) => s.push_str(&format!(
                    "<figure><img src=\"{stem}.png\" alt=\"{0}\"><figcaption>{0} (<a href=\"{stem}.svg\">SVG</a>)</figcaption></figure>\n",
                    html_escape(cap)
                )),
            }
        }
        s.push_str("</body></html>\n");
        s
    }
}

/// `x` rounded to 12 significant digits: far below any physical precision of the reports'
/// numbers, and above the round-off of sums of lattice spacings.
fn readable(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_characters_in_text_cannot_break_the_page_or_the_table() {
        let mut d = Doc::default();
        d.p("<script>alert(1)</script> & more");
        let mut t = Table::new("t", &["label", "x"]);
        t.rows.push(vec![Cell::from("a|b\nc"), Cell::from(1.0)]);
        d.table(t);
        d.figure("fig", "v=\"1\" onerror=\"alert(1)\" it's");
        let html = d.html("title \"x\"");
        assert!(!html.contains("<script>"), "{html}");
        assert!(!html.contains("onerror=\""), "{html}");
        assert!(html.contains("alt=\"v=&quot;1&quot; onerror=&quot;alert(1)&quot; it&#39;s\""));
        let md = d.markdown();
        let row = md
            .lines()
            .find(|l| l.contains("a\\|b"))
            .expect("escaped row");
        // Three unescaped bars: the row's two cells.
        let bars = row.replace("\\|", "").matches('|').count();
        assert_eq!(bars, 3, "{row}");
        assert!(!md.contains("a|b"), "{md}");
    }

    #[test]
    fn csv_numbers_read_as_a_person_writes_them() {
        let mut t = Table::new("n", &["count", "width_mm", "p_pa"]);
        t.rows.push(vec![
            Cell::from(2464.0),
            Cell::from(19.500000000000004),
            Cell::from(5950013.169840471),
        ]);
        t.rows
            .push(vec![Cell::from(20.0), Cell::from(0.1 + 0.2), Cell::Empty]);
        let dir = tempfile::tempdir().unwrap();
        t.write_csv(dir.path()).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("n.csv")).unwrap();
        assert_eq!(
            csv, "count,width_mm,p_pa\n2464,19.5,5950013.16984\n20,0.3,\n",
            "{csv}"
        );
    }
}
