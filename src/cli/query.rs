//! `jetcut query`: list stored runs with filters, chosen columns and a format. The store is
//! opened read-only; filter values are bound parameters, column names are checked against
//! the schema.

use super::table::{csv, num, render};
use super::{out, Format, EXIT_OK};
use super::{CliError, CliResult};
use crate::store::{Status, Store};
use rusqlite::types::Value as Sql;
use rusqlite::OptionalExtension;
use std::path::PathBuf;

const DEFAULT_COLUMNS: &str = "key,status,velocity_m_s,rock_dx_mm,water_dx_mm,eos,coupling,\
cut_depth_mm,cut_width_mm,peak_water_pressure_pa,peak_rock_compressive_syy_pa,wall_time_s";

#[derive(clap::Args, Debug)]
pub struct Args {
    /// SQLite store.
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
    /// Only runs of this study (adds the `study` and `label` columns).
    #[arg(long)]
    pub study: Option<String>,
    /// Only runs with this status (queued, running, done, failed, unstable); repeatable.
    #[arg(long)]
    pub status: Vec<String>,
    /// Condition `COLUMN OP VALUE` with OP one of = != < <= > >=, e.g. `velocity_m_s>=300`;
    /// repeatable (all must hold).
    #[arg(long = "filter", value_name = "COND")]
    pub filters: Vec<String>,
    /// Range `COLUMN=LOW..HIGH` (inclusive), e.g. `rock_dx_mm=0.1..0.3`; repeatable.
    #[arg(long = "range", value_name = "COLUMN=LOW..HIGH")]
    pub ranges: Vec<String>,
    /// Comma-separated columns (`all` for every column of the runs table).
    #[arg(long, default_value = DEFAULT_COLUMNS)]
    pub columns: String,
    /// Sort by this column (default: velocity, spacing, EOS, key).
    #[arg(long)]
    pub sort: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

fn bad(msg: String) -> CliResult {
    Err(CliError::BadInput(msg))
}

/// How a column's values compare: its declared SQL type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Number,
    Text,
}

/// The comparison operators of `--filter`, longest first so `<=` is not read as `<`.
const OPS: [&str; 6] = ["<=", ">=", "!=", "=", "<", ">"];

/// A parsed `--filter`: `COLUMN OP VALUE`, the value typed by the column.
#[derive(Debug, Clone, PartialEq)]
struct Filter {
    column: String,
    op: &'static str,
    value: Sql,
}

/// Parse `COLUMN OP VALUE` (spaces allowed around OP): COLUMN a known column name, OP one
/// of `= != < <= > >=`, VALUE a finite number for a numeric column, any non-empty text for a
/// text column (one of the statuses for `status`). Anything else is refused with the reason.
fn parse_filter(f: &str, kind: &dyn Fn(&str) -> Option<Kind>) -> Result<Filter, String> {
    let t = f.trim();
    let end = t
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(t.len());
    let column = &t[..end];
    let rest = t[end..].trim_start();
    if column.is_empty() {
        return Err("expected COLUMN OP VALUE, but it does not start with a column name".into());
    }
    let Some(op) = OPS.into_iter().find(|op| rest.starts_with(op)) else {
        return Err(format!(
            "expected one of = != < <= > >= after `{column}`, found `{}`",
            rest.chars().take(8).collect::<String>()
        ));
    };
    let value = rest[op.len()..].trim();
    if value.is_empty() {
        return Err(format!("no value after `{column}{op}`"));
    }
    if value.starts_with(['=', '<', '>', '!']) {
        return Err(format!(
            "`{op}{}` is not an operator (use one of = != < <= > >=)",
            value.chars().next().unwrap_or(' ')
        ));
    }
    let Some(k) = kind(column) else {
        return Err(format!("unknown column `{column}`"));
    };
    let value = match k {
        Kind::Number => match value.parse::<f64>() {
            Ok(x) if x.is_finite() => Sql::Real(x),
            _ => {
                return Err(format!(
                    "`{column}` is a number column, and `{value}` is not a finite number"
                ))
            }
        },
        Kind::Text if column == "status" && Status::parse(value).is_none() => {
            return Err(format!("`{value}` is not a status ({})", Status::names()))
        }
        Kind::Text => Sql::Text(value.to_string()),
    };
    Ok(Filter {
        column: column.to_string(),
        op,
        value,
    })
}

/// Up to 12 distinct values of a column, for errors about a value no run has.
fn some_values(conn: &rusqlite::Connection, sql_column: &str, from: &str) -> String {
    let q = format!("SELECT DISTINCT {sql_column} FROM {from} WHERE {sql_column} IS NOT NULL ORDER BY 1 LIMIT 13");
    let vals: Vec<String> = conn
        .prepare(&q)
        .and_then(|mut st| {
            st.query_map([], |r| r.get::<_, Sql>(0))?
                .map(|v| v.map(|v| cell(&v, true)))
                .collect()
        })
        .unwrap_or_default();
    match vals.len() {
        0 => "it has none".into(),
        n if n > 12 => format!("values include {}, ...", vals[..12].join(", ")),
        _ => format!("values: {}", vals.join(", ")),
    }
}

/// The columns a query can name: the store's `runs` columns with their SQL types, plus
/// `study` and `label` when the query is limited to a study.
struct Schema {
    columns: Vec<(String, String)>,
    with_study: bool,
}

impl Schema {
    fn read(conn: &rusqlite::Connection, with_study: bool) -> rusqlite::Result<Schema> {
        let columns = conn
            .prepare("SELECT name, type FROM pragma_table_info('runs')")
            .and_then(|mut s| s.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())?;
        Ok(Schema {
            columns,
            with_study,
        })
    }

    /// How a column's values compare, if it is one.
    fn kind(&self, c: &str) -> Option<Kind> {
        if self.with_study && (c == "study" || c == "label") {
            return Some(Kind::Text);
        }
        self.columns.iter().find(|(n, _)| n == c).map(|(_, t)| {
            if matches!(t.to_ascii_uppercase().as_str(), "REAL" | "INTEGER") {
                Kind::Number
            } else {
                Kind::Text
            }
        })
    }

    fn known(&self, c: &str) -> bool {
        self.kind(c).is_some()
    }

    /// The column as a quoted identifier of its table: a column name of the store cannot
    /// end up as SQL syntax.
    fn qualify(c: &str) -> String {
        let q = c.replace('"', "\"\"");
        if c == "study" || c == "label" {
            format!("s.\"{q}\"")
        } else {
            format!("r.\"{q}\"")
        }
    }

    /// The known column names, for messages.
    fn known_list(&self) -> String {
        let mut k: Vec<&str> = self.columns.iter().map(|(n, _)| n.as_str()).collect();
        if self.with_study {
            k.extend(["study", "label"]);
        }
        k.join(", ")
    }
}

/// A query's WHERE clauses and their bound values.
#[derive(Default)]
struct Clauses {
    wheres: Vec<String>,
    binds: Vec<Sql>,
}

impl Clauses {
    /// Bind `v`; returns its placeholder.
    fn bind(&mut self, v: Sql) -> String {
        self.binds.push(v);
        format!("?{}", self.binds.len())
    }
}

pub fn run(a: Args) -> CliResult {
    let conn = match Store::open_read_only(&a.db) {
        Ok(c) => c,
        Err(e) => return bad(e.to_string()),
    };
    let failed = |e: rusqlite::Error| CliError::Failed(format!("{}: {e}", a.db.display()));
    let schema = Schema::read(&conn, a.study.is_some()).map_err(failed)?;
    if let Some(st) = &a.study {
        let found: Option<i64> = conn
            .query_row("SELECT 1 FROM studies WHERE name = ?1", [st], |r| r.get(0))
            .optional()
            .map_err(failed)?;
        if found.is_none() {
            return bad(format!(
                "--study: {}: no study `{st}` in this store ({})",
                a.db.display(),
                super::report::known_studies(&conn)
            ));
        }
    }
    let columns = selected_columns(&a, &schema)?;
    let from = if schema.with_study {
        "runs r JOIN study_runs s ON s.key = r.key"
    } else {
        "runs r"
    };
    let mut cl = Clauses::default();
    if let Some(s) = &a.study {
        let m = cl.bind(Sql::Text(s.clone()));
        cl.wheres.push(format!("s.study = {m}"));
    }
    if !a.status.is_empty() {
        let mut marks = Vec::new();
        for s in &a.status {
            if Status::parse(s).is_none() {
                return bad(format!(
                    "--status: unknown status `{s}` ({})",
                    Status::names()
                ));
            }
            marks.push(cl.bind(Sql::Text(s.clone())));
        }
        cl.wheres
            .push(format!("r.status IN ({})", marks.join(", ")));
    }
    for f in &a.filters {
        filter_clause(&a, &conn, &schema, from, f, &mut cl)?;
    }
    for rg in &a.ranges {
        range_clauses(&schema, rg, &mut cl)?;
    }
    let order = match &a.sort {
        Some(c) if schema.known(c) => Schema::qualify(c),
        Some(c) => {
            return bad(format!(
                "--sort: unknown column `{c}` (known: {})",
                schema.known_list()
            ))
        }
        None => "r.velocity_m_s, r.rock_dx_mm, r.eos, r.key".into(),
    };
    let sql = format!(
        "SELECT {} FROM {from} {} ORDER BY {order}",
        columns
            .iter()
            .map(|c| Schema::qualify(c))
            .collect::<Vec<_>>()
            .join(", "),
        if cl.wheres.is_empty() {
            String::new()
        } else {
            format!("WHERE {}", cl.wheres.join(" AND "))
        },
    );
    let rows: Vec<Vec<Sql>> = conn
        .prepare(&sql)
        .and_then(|mut st| {
            let n = columns.len();
            st.query_map(rusqlite::params_from_iter(cl.binds.iter()), |r| {
                (0..n).map(|k| r.get::<_, Sql>(k)).collect()
            })?
            .collect()
        })
        .map_err(failed)?;
    for (r, row) in rows.iter().enumerate() {
        for (c, x) in columns.iter().zip(row) {
            if let Sql::Text(t) = x {
                if c.ends_with("_json") && serde_json::from_str::<serde_json::Value>(t).is_err() {
                    eprintln!(
                        "warning: row {}: {c} is not valid JSON (a damaged row; `jetcut run --force` on its study rewrites it)",
                        r + 1
                    );
                }
            }
        }
    }
    print_rows(a.format, &columns, &rows)
}

/// The columns to show: `--columns` (or all), each checked against the schema.
fn selected_columns(a: &Args, schema: &Schema) -> Result<Vec<String>, CliError> {
    let mut columns: Vec<String> = if a.columns.trim() == "all" {
        schema.columns.iter().map(|(n, _)| n.clone()).collect()
    } else {
        a.columns
            .split(',')
            .map(|c| c.trim().to_string())
            .filter(|c| !c.is_empty())
            .collect()
    };
    if columns.is_empty() {
        return Err(CliError::BadInput(format!(
            "--columns `{}`: names no column (known: {})",
            a.columns,
            schema.known_list()
        )));
    }
    if schema.with_study && a.columns == DEFAULT_COLUMNS {
        columns.insert(1, "label".into());
    }
    for c in &columns {
        if !schema.known(c) {
            return Err(CliError::BadInput(format!(
                "--columns: unknown column `{c}` (known: {})",
                schema.known_list()
            )));
        }
    }
    Ok(columns)
}

/// One `--filter`: parsed, and for `=`, checked to be met by some stored run (else the
/// error lists the values there are).
fn filter_clause(
    a: &Args,
    conn: &rusqlite::Connection,
    schema: &Schema,
    from: &str,
    f: &str,
    cl: &mut Clauses,
) -> Result<(), CliError> {
    let flt = match parse_filter(f, &|c| schema.kind(c)) {
        Ok(x) => x,
        Err(e) if e.starts_with("unknown column") => {
            return Err(CliError::BadInput(format!(
                "--filter `{f}`: {e} (known: {})",
                schema.known_list()
            )))
        }
        Err(e) => return Err(CliError::BadInput(format!("--filter `{f}`: {e}"))),
    };
    let col = Schema::qualify(&flt.column);
    // An equality no run of the store (or study) can meet names the values there are.
    if flt.op == "=" && flt.column != "status" {
        let (q, study) = match &a.study {
            Some(st) => (
                format!("SELECT 1 FROM {from} WHERE {col} = ?1 AND s.study = ?2 LIMIT 1"),
                Sql::Text(st.clone()),
            ),
            None => (
                format!("SELECT 1 FROM {from} WHERE {col} = ?1 AND ?2 IS NULL LIMIT 1"),
                Sql::Null,
            ),
        };
        let met = conn
            .query_row(&q, [&flt.value, &study], |r| r.get::<_, i64>(0))
            .optional()
            .map_err(|e| CliError::Failed(format!("{}: {e}", a.db.display())))?;
        if met.is_none() {
            return Err(CliError::BadInput(format!(
                "--filter `{f}`: no run has {} = {} ({})",
                flt.column,
                cell(&flt.value, true),
                some_values(conn, &col, from)
            )));
        }
    }
    let m = cl.bind(flt.value);
    // `!=` keeps runs where the column is empty (SQL's `!=` would drop them).
    let op = if flt.op == "!=" { "IS NOT" } else { flt.op };
    cl.wheres.push(format!("{col} {op} {m}"));
    Ok(())
}

/// One `--range COLUMN=LOW..HIGH` (either bound may be left out) on a number column.
fn range_clauses(schema: &Schema, rg: &str, cl: &mut Clauses) -> Result<(), CliError> {
    let bad = |m: String| Err(CliError::BadInput(format!("--range `{rg}`: {m}")));
    let parsed = rg
        .split_once('=')
        .and_then(|(c, r)| r.split_once("..").map(|(lo, hi)| (c.trim(), lo, hi)));
    let Some((col, lo, hi)) = parsed else {
        return bad("expected COLUMN=LOW..HIGH".into());
    };
    match schema.kind(col) {
        None => {
            return bad(format!(
                "unknown column `{col}` (known: {})",
                schema.known_list()
            ))
        }
        Some(Kind::Text) => {
            return bad(format!(
                "`{col}` is a text column; a range needs a number column"
            ))
        }
        Some(Kind::Number) => {}
    }
    if lo.trim().is_empty() && hi.trim().is_empty() {
        return bad("give LOW, HIGH or both".into());
    }
    if hi.starts_with('.') {
        return bad("expected COLUMN=LOW..HIGH with two dots".into());
    }
    if let (Ok(l), Ok(h)) = (lo.trim().parse::<f64>(), hi.trim().parse::<f64>()) {
        if l > h {
            return bad(format!("LOW {l} is above HIGH {h}"));
        }
    }
    for (v, op) in [(lo, ">="), (hi, "<=")] {
        if v.trim().is_empty() {
            continue;
        }
        let m = match v.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => cl.bind(Sql::Real(x)),
            _ => return bad(format!("`{v}` is not a finite number")),
        };
        cl.wheres.push(format!("{} {op} {m}", Schema::qualify(col)));
    }
    Ok(())
}

/// The rows on stdout as JSON, CSV or an aligned table (with the run count on stderr).
fn print_rows(format: Format, columns: &[String], rows: &[Vec<Sql>]) -> CliResult {
    match format {
        Format::Json => {
            let v: Vec<serde_json::Value> = rows
                .iter()
                .map(|r| {
                    let mut m = serde_json::Map::new();
                    for (c, x) in columns.iter().zip(r) {
                        m.insert(c.clone(), json(c, x));
                    }
                    serde_json::Value::Object(m)
                })
                .collect();
            if let Err(code) = out::println(&serde_json::to_string_pretty(&v).expect("serialises"))
            {
                return Ok(code);
            }
        }
        Format::Csv => {
            let text: Vec<Vec<String>> = rows
                .iter()
                .map(|r| r.iter().map(|x| cell(x, false)).collect())
                .collect();
            if let Err(code) = out::print(&csv(columns, &text)) {
                return Ok(code);
            }
        }
        Format::Table => {
            let text: Vec<Vec<String>> = rows
                .iter()
                .map(|r| {
                    columns
                        .iter()
                        .zip(r)
                        .map(|(c, x)| match (c.as_str(), x) {
                            ("key", Sql::Text(k)) => k.chars().take(12).collect(),
                            _ => cell(x, true),
                        })
                        .collect()
                })
                .collect();
            if let Err(code) = out::print(&render(columns, &text)) {
                return Ok(code);
            }
            eprintln!("{} runs", rows.len());
        }
    }
    Ok(EXIT_OK)
}

fn cell(x: &Sql, human: bool) -> String {
    match x {
        Sql::Null => String::new(),
        Sql::Integer(i) => i.to_string(),
        Sql::Real(f) if human => num(*f),
        Sql::Real(f) => f.to_string(),
        Sql::Text(t) => t.clone(),
        Sql::Blob(b) => format!("<{} bytes>", b.len()),
    }
}

fn json(column: &str, x: &Sql) -> serde_json::Value {
    match x {
        Sql::Null => serde_json::Value::Null,
        Sql::Integer(i) => (*i).into(),
        Sql::Real(f) => {
            serde_json::Number::from_f64(*f).map_or(serde_json::Value::Null, Into::into)
        }
        // JSON columns come back as JSON, not as strings holding JSON.
        Sql::Text(t) if column.ends_with("_json") => {
            serde_json::from_str(t).unwrap_or_else(|_| t.clone().into())
        }
        Sql::Text(t) => t.clone().into(),
        Sql::Blob(b) => format!("<{} bytes>", b.len()).into(),
    }
}
