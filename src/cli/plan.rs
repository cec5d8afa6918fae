//! `jetcut plan STUDY.json`: the jobs a study expands into, with their keys, parameters and
//! estimated cost, without running anything (and, given a store, what is already done).

use super::table::{num, render};
use super::{out, Format, EXIT_OK};
use super::{CliError, CliResult};
use crate::store::Store;
use crate::study;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Study file (studies/*.json).
    pub study: PathBuf,
    /// Store to compare against (read-only); jobs found done there are marked `done`.
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Warn about jobs whose estimated cost is over this many core-hours (`run` and
    /// `submit` refuse them unless given a higher cap).
    #[arg(long, default_value_t = crate::study::planner::DEFAULT_MAX_CORE_HOURS)]
    pub max_core_hours: f64,
}

pub fn run(a: Args) -> CliResult {
    let plan = match study::load(&a.study) {
        Ok(p) => p,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    if let Err(e) = crate::study::planner::check_cap(a.max_core_hours) {
        return Err(CliError::BadInput(e.to_string()));
    }
    if let Err(e) = plan.within_cap(a.max_core_hours) {
        eprintln!("warning: {e}");
    }
    // One read-only connection for all status lookups; no store means every job is new.
    // A missing store means every job is new; one that cannot be read is an error.
    let conn = match &a.db {
        None => None,
        Some(db) if !db.exists() => {
            eprintln!("note: no store at {}: every job is new", db.display());
            Some(None)
        }
        Some(db) => match Store::open_read_only(db) {
            Ok(c) => Some(Some(c)),
            Err(e) => {
                return Err(CliError::BadInput(format!("--db {e}")));
            }
        },
    };
    let status = |key: &str| -> String {
        match &conn {
            None => "-".into(),
            Some(None) => "new".into(),
            Some(Some(c)) => c
                .query_row("SELECT status FROM runs WHERE key = ?1", [key], |r| {
                    r.get::<_, String>(0)
                })
                .unwrap_or_else(|_| "new".into()),
        }
    };
    let header: Vec<String> = [
        "key",
        "parameters",
        "particles",
        "steps",
        "est_pairs",
        "est_s_1core",
        "status",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = plan
        .jobs
        .iter()
        .map(|j| {
            vec![
                j.key[..12].to_string(),
                if j.label.is_empty() {
                    "(base)".into()
                } else {
                    j.label.clone()
                },
                j.estimate.particles.to_string(),
                j.estimate.steps.to_string(),
                num(j.estimate.pair_evaluations),
                num(j.estimate.seconds_one_core),
                status(&j.key),
            ]
        })
        .collect();
    let total_s: f64 = plan.jobs.iter().map(|j| j.estimate.seconds_one_core).sum();
    match a.format {
        Format::Table => {
            if let Err(code) = out::println(&format!(
                "study {} ({}): {} jobs, estimated {} core-seconds{}",
                plan.study.name,
                plan.file,
                plan.jobs.len(),
                num(total_s),
                if plan.duplicates > 0 {
                    format!(" ({} duplicate grid points merged)", plan.duplicates)
                } else {
                    String::new()
                }
            )) {
                return Ok(code);
            }
            if let Err(code) = out::print(&render(&header, &rows)) {
                return Ok(code);
            }
        }
        Format::Csv => {
            if let Err(code) = out::print(&super::table::csv(&header, &rows)) {
                return Ok(code);
            }
        }
        Format::Json => {
            let v: Vec<serde_json::Value> = plan
                .jobs
                .iter()
                .zip(&rows)
                .map(|(j, r)| {
                    serde_json::json!({
                        "key": j.key,
                        "label": j.label,
                        "parameters": j.params,
                        "particles": j.estimate.particles,
                        "steps": j.estimate.steps,
                        "estimated_pair_evaluations": j.estimate.pair_evaluations,
                        "estimated_seconds_one_core": j.estimate.seconds_one_core,
                        "status": r[6],
                    })
                })
                .collect();
            if let Err(code) = out::println(&serde_json::to_string_pretty(&v).expect("serialises"))
            {
                return Ok(code);
            }
        }
    }
    Ok(EXIT_OK)
}
