//! The study layer: study files ([`spec`]), the planner that expands them into keyed jobs
//! ([`planner`]), the job pool that runs them into the store ([`pool`]), and SLURM array
//! submission into per-task shards ([`slurm`]).

pub mod planner;
pub mod pool;
pub mod slurm;
pub mod spec;

pub use planner::{plan, Plan, PlannedJob};
pub use spec::StudySpec;

use crate::input::{read_json, FileError};
use std::path::Path;

/// Read and plan a study file: nothing runs and nothing is stored.
pub fn load(path: &Path) -> Result<Plan, FileError> {
    let spec: StudySpec = read_json(path)?;
    plan(&path.display().to_string(), &spec)
}
