//! Helpers shared by the integration tests.
#![allow(dead_code)]

use jetcut::engine::job::{Job, JobResult, Numerics, OutputSpec};
use jetcut::engine::scene::SceneSpec;
use serde_json::{json, Value};

/// A study on the coarse test block (12 × 3 mm granite at 0.5 mm, 6 mm jet at 1 mm, 0.2 mm
/// stand-off: ≈0.1 s a job at 0.3 µs) with the given end time and axes.
pub fn coarse_study(name: &str, end_time_us: f64, axes: Value) -> Value {
    json!({
        "name": name,
        "description": format!("{name}: integration test study"),
        "base": {
            "scene": { "jet_on_block": {
                "standoff_mm": 0.2, "rock_dx_mm": 0.5, "water_dx_mm": 1.0,
                "block_width_mm": 12, "block_depth_mm": 3, "jet_length_mm": 6
            } },
            "end_time_us": end_time_us
        },
        "axes": axes
    })
}

pub fn job(scene: SceneSpec, numerics: Numerics, end_time_us: f64) -> Job {
    Job {
        scene,
        numerics,
        end_time_us,
        output: OutputSpec::default(),
    }
}

pub fn run(job: &Job) -> JobResult {
    jetcut::engine::run_job(job, &mut |_| {}).expect("job runs")
}

/// Mean of `values`, panicking on an empty selection (a test selecting nothing is broken).
pub fn mean(values: &[f64], what: &str) -> f64 {
    assert!(!values.is_empty(), "no particles selected for {what}");
    values.iter().sum::<f64>() / values.len() as f64
}
