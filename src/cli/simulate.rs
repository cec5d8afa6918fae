//! `jetcut simulate SCENE.json`: one job, result as JSON on stdout, progress on stderr.

use super::{with_threads, EXIT_OK};
use super::{CliError, CliResult};
use crate::engine::{self, EngineError, Job};
use crate::input::read_json;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Job file: {"scene": {...}, "numerics": {...}, "end_time_us": T, "output": {...}}.
    pub job: PathBuf,
    /// Worker threads (default: all cores). Results are bit-identical for any count.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override the end time [µs].
    #[arg(long)]
    pub end_time_us: Option<f64>,
    /// Leave the final particle state out of the output.
    #[arg(long)]
    pub no_final_state: bool,
    /// Print only the metrics and run figures, not histories and particles.
    #[arg(long)]
    pub summary: bool,
    /// Compact JSON (one line).
    #[arg(long)]
    pub compact: bool,
    /// Also write the particles as ParaView files into DIR: `particles.pvd` with the final
    /// state and any snapshots (`output.snapshot_interval_us` in the job file).
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// Refuse any job whose estimated cost is over this many core-hours (a guard against a
    /// mistyped end time or spacing; `inf` for none).
    #[arg(long, default_value_t = crate::study::planner::DEFAULT_MAX_CORE_HOURS)]
    pub max_core_hours: f64,
}

pub fn run(a: Args) -> CliResult {
    let mut job: Job = match read_json(&a.job) {
        Ok(j) => j,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    if let Some(t) = a.end_time_us {
        job.end_time_us = t;
    }
    if a.vtk.is_some() {
        job.output.final_state = true;
    } else if a.no_final_state || a.summary {
        job.output.final_state = false;
    }
    if let Some(Err(e)) = a.threads.map(|n| super::check_threads("--threads", n)) {
        return Err(CliError::BadInput(e.to_string()));
    }
    let file = a.job.display().to_string();
    if let Err(e) = crate::study::planner::check_cap(a.max_core_hours) {
        return Err(CliError::BadInput(e.to_string()));
    }
    // Validation, memory and cost before anything runs.
    let est = engine::estimate::estimate(&job, crate::study::planner::available_memory());
    match est {
        Err(EngineError::Input(e)) => {
            return Err(CliError::BadInput(format!(
                "{file}: field `{}`: {}",
                e.field, e.message
            )));
        }
        Err(e) => {
            return Err(CliError::BadInput(format!("{file}: {e}")));
        }
        Ok(est) => {
            if let Err(e) =
                crate::study::planner::within_cap("of this file", &est, a.max_core_hours)
            {
                return Err(CliError::BadInput(format!("{file}: {e}")));
            }
        }
    }
    let tty = std::io::stderr().is_terminal();
    let mut last = std::time::Instant::now();
    let mut progress = |p: &engine::Progress| {
        if tty && last.elapsed().as_millis() > 200 {
            last = std::time::Instant::now();
            match p.time_us {
                Some(t) => eprint!(
                    "\r  t = {t:8.4} / {:.4} µs  step {}   ",
                    p.end_time_us, p.step
                ),
                None => eprint!("\r  flight before contact, step {}   ", p.step),
            }
        }
    };
    let res = match with_threads(a.threads, || engine::run_job(&job, &mut progress)) {
        Ok(r) => r,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    if tty {
        eprintln!();
    }
    match res {
        Ok(mut r) => {
            if let Some(dir) = &a.vtk {
                let mut states: Vec<&engine::job::FinalState> = r.snapshots.iter().collect();
                if let Some(f) = &r.final_state {
                    if states.last().is_none_or(|s| s.t_us < f.t_us) {
                        states.push(f);
                    }
                }
                let round = job
                    .scene
                    .to_bodies()
                    .is_ok_and(|b| b.geometry == engine::scene::Geometry::Axisymmetric);
                let note = round.then_some(
                    "axisymmetric (r-z) run: x is the radius r >= 0 and y the axis z; each point \
                     is a ring about x = 0 (mirror it about x = 0 for the full section)",
                );
                match crate::report::vtk::write_series(dir, "particles", &states, note) {
                    Ok(files) => eprintln!(
                        "wrote {} VTK files ({})",
                        files.len(),
                        dir.join("particles.pvd").display()
                    ),
                    Err(e) => {
                        return Err(CliError::Failed(e.to_string()));
                    }
                }
                if a.no_final_state || a.summary {
                    r.final_state = None;
                }
            }
            let out = if a.summary {
                serde_json::json!({ "metrics": r.metrics, "energy": r.energy, "run": r.run })
            } else {
                serde_json::to_value(&r).expect("results serialise")
            };
            let text = if a.compact {
                serde_json::to_string(&out)
            } else {
                serde_json::to_string_pretty(&out)
            }
            .expect("results serialise");
            match super::out::println(&text) {
                Ok(()) => Ok(EXIT_OK),
                Err(code) => Ok(code),
            }
        }
        Err(EngineError::Input(e)) => Err(CliError::BadInput(format!(
            "{file}: field `{}`: {}",
            e.field, e.message
        ))),
        Err(e) => Err(CliError::Failed(format!("{file}: {e}"))),
    }
}
