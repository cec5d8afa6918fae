//! `jetcut report STUDY`: rebuild a study's report from the store alone (no simulation).

use super::EXIT_OK;
use super::{CliError, CliResult};
use crate::report;
use crate::store::Store;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Study name, or its study file (the name is read from it).
    pub study: String,
    /// SQLite store (opened read-only).
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
    /// Folder the report goes into, as `<out>/<study>/`.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
}

/// The study name of a name-or-file argument.
pub fn study_name(arg: &str) -> Result<String, String> {
    if arg.ends_with(".json") || Path::new(arg).is_file() {
        let spec: crate::study::StudySpec =
            crate::input::read_json(Path::new(arg)).map_err(|e| e.to_string())?;
        crate::names::check_study_name(&spec.name)
            .map_err(|e| format!("{arg}: field `name`: {e}"))?;
        Ok(spec.name)
    } else {
        crate::names::check_stored_study_name(arg)?;
        Ok(arg.to_string())
    }
}

/// Build and announce a report; returns an exit code.
pub fn write(db: &Path, study: &str, out: &Path) -> CliResult {
    let conn = match Store::open_read_only(db) {
        Ok(c) => c,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    match report::build(&conn, study, out) {
        Ok(w) => {
            for warning in &w.warnings {
                eprintln!("  warning: {warning}");
            }
            eprintln!(
                "report {}: {} files in {}/; open {}",
                study,
                w.files.len(),
                w.dir.display(),
                w.dir.join("index.html").display()
            );
            Ok(EXIT_OK)
        }
        Err(report::ReportError::NoStudy(s)) => Err(CliError::BadInput(format!(
            "{}: no study `{s}` in this store (run it first; {})",
            db.display(),
            known_studies(&conn)
        ))),
        Err(e) => Err(CliError::Failed(format!("report {study}: {e}"))),
    }
}

/// "known: a, b" (or "it holds none") for errors about an unknown study.
pub fn known_studies(conn: &rusqlite::Connection) -> String {
    let names: Vec<String> = conn
        .prepare("SELECT name FROM studies ORDER BY name")
        .and_then(|mut st| st.query_map([], |r| r.get(0))?.collect())
        .unwrap_or_default();
    if names.is_empty() {
        "it holds none".into()
    } else {
        format!("known: {}", names.join(", "))
    }
}

pub fn run(a: Args) -> CliResult {
    let name = match study_name(&a.study) {
        Ok(n) => n,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    write(&a.db, &name, &a.out)
}
