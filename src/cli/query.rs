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

pub fn run(a: Args) -> CliResult {
    let conn = match Store::open_read_only(&a.db) {
        Ok(c) => c,
        Err(e) => return bad(e.to_string()),
    };
    let schema: Vec<(String, String)> = match conn
        .prepare("SELECT name, type FROM pragma_table_info('runs')")
        .and_then(|mut s| s.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())
    {
        Ok(c) => c,
        Err(e) => {
            return Err(CliError::Failed(format!("{}: {e}", a.db.display())));
        }
    };
    let with_study = a.study.is_some();
    let kind = |c: &str| -> Option<Kind> {
        if with_study && (c == "study" || c == "label") {
            return Some(Kind::Text);
        }
        schema.iter().find(|(n, _)| n == c).map(|(_, t)| {
            if matches!(t.to_ascii_uppercase().as_str(), "REAL" | "INTEGER") {
                Kind::Number
            } else {
                Kind::Text
            }
        })
    };
    let known = |c: &str| kind(c).is_some();
    // Quoted identifiers: a column name of the store cannot end up as SQL syntax.
    let qualify = |c: &str| {
        let q = c.replace('"', "\"\"");
        if c == "study" || c == "label" {
            format!("s.\"{q}\"")
        } else {
            format!("r.\"{q}\"")
        }
    };
    let known_list = || {
        let mut k: Vec<&str> = schema.iter().map(|(n, _)| n.as_str()).collect();
        if with_study {
            k.extend(["study", "label"]);
        }
        k.join(", ")
    };

    if let Some(st) = &a.study {
        let found: Result<Option<i64>, _> = conn
            .query_row("SELECT 1 FROM studies WHERE name = ?1", [st], |r| r.get(0))
            .optional();
        match found {
            Ok(Some(_)) => {}
            Ok(None) => {
                return bad(format!(
                    "--study: {}: no study `{st}` in this store ({})",
                    a.db.display(),
                    super::report::known_studies(&conn)
                ))
            }
            Err(e) => {
                return Err(CliError::Failed(format!("{}: {e}", a.db.display())));
            }
        }
    }
    let mut columns: Vec<String> = if a.columns.trim() == "all" {
        schema.iter().map(|(n, _)| n.clone()).collect()
    } else {
        a.columns
            .split(',')
            .map(|c| c.trim().to_string())
            .filter(|c| !c.is_empty())
            .collect()
    };
    if columns.is_empty() {
        return bad(format!(
            "--columns `{}`: names no column (known: {})",
            a.columns,
            known_list()
        ));
    }
    if with_study && a.columns == DEFAULT_COLUMNS {
        columns.insert(1, "label".into());
    }
    for c in &columns {
        if !known(c) {
            return bad(format!(
                "--columns: unknown column `{c}` (known: {})",
                known_list()
            ));
        }
    }

    let mut wheres: Vec<String> = Vec::new();
    let mut binds: Vec<Sql> = Vec::new();
    if let Some(s) = &a.study {
        binds.push(Sql::Text(s.clone()));
        wheres.push(format!("s.study = ?{}", binds.len()));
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
            binds.push(Sql::Text(s.clone()));
            marks.push(format!("?{}", binds.len()));
        }
        wheres.push(format!("r.status IN ({})", marks.join(", ")));
    }
    let from = if with_study {
        "runs r JOIN study_runs s ON s.key = r.key"
    } else {
        "runs r"
    };
    for f in &a.filters {
        let flt = match parse_filter(f, &kind) {
            Ok(x) => x,
            Err(e) if e.starts_with("unknown column") => {
                return bad(format!("--filter `{f}`: {e} (known: {})", known_list()))
            }
            Err(e) => return bad(format!("--filter `{f}`: {e}")),
        };
        let col = qualify(&flt.column);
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
            match conn
                .query_row(&q, [&flt.value, &study], |r| r.get::<_, i64>(0))
                .optional()
            {
                Ok(Some(_)) => {}
                Ok(None) => {
                    return bad(format!(
                        "--filter `{f}`: no run has {} = {} ({})",
                        flt.column,
                        cell(&flt.value, true),
                        some_values(&conn, &col, from)
                    ))
                }
                Err(e) => {
                    return Err(CliError::Failed(format!("{}: {e}", a.db.display())));
                }
            }
        }
        binds.push(flt.value);
        // `!=` keeps runs where the column is empty (SQL's `!=` would drop them).
        let op = if flt.op == "!=" { "IS NOT" } else { flt.op };
        wheres.push(format!("{col} {op} ?{}", binds.len()));
    }
    for rg in &a.ranges {
        let parsed = rg
            .split_once('=')
            .and_then(|(c, r)| r.split_once("..").map(|(lo, hi)| (c.trim(), lo, hi)));
        let Some((col, lo, hi)) = parsed else {
            return bad(format!("--range `{rg}`: expected COLUMN=LOW..HIGH"));
        };
        match kind(col) {
            None => {
                return bad(format!(
                    "--range `{rg}`: unknown column `{col}` (known: {})",
                    known_list()
                ))
            }
            Some(Kind::Text) => {
                return bad(format!(
                    "--range `{rg}`: `{col}` is a text column; a range needs a number column"
                ))
            }
            Some(Kind::Number) => {}
        }
        if lo.trim().is_empty() && hi.trim().is_empty() {
            return bad(format!("--range `{rg}`: give LOW, HIGH or both"));
        }
        if hi.starts_with('.') {
            return bad(format!(
                "--range `{rg}`: expected COLUMN=LOW..HIGH with two dots"
            ));
        }
        if let (Ok(l), Ok(h)) = (lo.trim().parse::<f64>(), hi.trim().parse::<f64>()) {
            if l > h {
                return bad(format!("--range `{rg}`: LOW {l} is above HIGH {h}"));
            }
        }
        for (v, op) in [(lo, ">="), (hi, "<=")] {
            if v.trim().is_empty() {
                continue;
            }
            match v.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => binds.push(Sql::Real(x)),
                _ => return bad(format!("--range `{rg}`: `{v}` is not a finite number")),
            }
            wheres.push(format!("{} {op} ?{}", qualify(col), binds.len()));
        }
    }
    let order = match &a.sort {
        Some(c) if known(c) => qualify(c),
        Some(c) => {
            return bad(format!(
                "--sort: unknown column `{c}` (known: {})",
                known_list()
            ))
        }
        None => "r.velocity_m_s, r.rock_dx_mm, r.eos, r.key".into(),
    };
    let sql = format!(
        "SELECT {} FROM {from} {} ORDER BY {order}",
        columns
            .iter()
            .map(|c| qualify(c))
            .collect::<Vec<_>>()
            .join(", "),
        if wheres.is_empty() {
            String::new()
        } else {
            format!("WHERE {}", wheres.join(" AND "))
        },
    );
    let rows: Result<Vec<Vec<Sql>>, rusqlite::Error> = conn.prepare(&sql).and_then(|mut st| {
        let n = columns.len();
        st.query_map(rusqlite::params_from_iter(binds.iter()), |r| {
            (0..n).map(|k| r.get::<_, Sql>(k)).collect()
        })?
        .collect()
    });
    let rows = match rows {
        Ok(r) => r,
        Err(e) => {
            return Err(CliError::Failed(format!("{}: {e}", a.db.display())));
        }
    };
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
    match a.format {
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
            if let Err(code) = out::print(&csv(&columns, &text)) {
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
            if let Err(code) = out::print(&render(&columns, &text)) {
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
