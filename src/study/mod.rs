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
    plan(&file, &spec)
}
