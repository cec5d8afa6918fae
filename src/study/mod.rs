//! The study layer: study files ([`spec`]), the planner that expands them into keyed jobs
//! ([`planner`]), the job pool that runs them into the store ([`pool`]), and SLURM array
//! submission into per-task shards ([`slurm`]).

pub mod planner;
pub mod pool;
pub mod slurm;
pub mod spec;

pub use planner::{plan, Plan, PlannedJob};
pub use spec::StudySpec;

use crate::input::{parse_json, FileError};
use std::path::Path;

/// Read and plan a study file: nothing runs and nothing is stored.
pub fn load(path: &Path) -> Result<Plan, FileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| FileError {
        file: file.clone(),
        what: format!("cannot read: {e}"),
    })?;
    let spec: StudySpec = parse_json(&file, &text)?;
    // The base job typed straight from the text, so that an error inside it (an unknown field
    // of the scene) carries its line and column as well as its path.
    #[derive(serde::Deserialize)]
    struct Base {
        #[allow(dead_code)]
        base: crate::engine::Job,
    }
    parse_json::<Base>(&file, &text)?;
    plan(&file, &spec).map_err(|e| with_position(e, &text))
}

/// A planning error names the study field it comes from (`field \`axes.parameters.x[1]\`: ...`);
/// add where that field's value stands in the file.
fn with_position(mut e: FileError, text: &str) -> FileError {
    let field = e
        .what
        .strip_prefix("field `")
        .and_then(|r| r.split_once("`: "))
        .map(|(f, _)| f.to_string());
    if let Some(f) = field {
        let at = crate::input::position_of(text, &f);
        if !at.is_empty() {
            e.what = format!("{}{at}", e.what);
        }
    }
    e
}
