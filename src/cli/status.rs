//! `jetcut status STUDY.json`: done / running / failed across the main store and the SLURM
//! shards, task by task, with each array task's place in the SLURM queue; tasks that left the
//! queue with unfinished jobs (killed, timed out, failed) are named for resubmission.

use super::table::render;
use super::{out, Format, EXIT_OK};
use super::{CliError, CliResult};
use crate::store::Status;
use crate::study;
use crate::study::slurm::{self, Manifest};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Study file (studies/*.json).
    pub study: PathBuf,
    /// Main store.
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
    /// Results folder of `jetcut submit` (default `slurm/<study>`).
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(a: Args) -> CliResult {
    let plan = match study::load(&a.study) {
        Ok(p) => p,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    let name = &plan.study.name;
    let dir = a
        .results
        .clone()
        .unwrap_or_else(|| slurm::default_results(name));
    let manifest = match Manifest::load(&dir, name) {
        Ok(m) => m,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    let main = match slurm::statuses(&a.db) {
        Ok(s) => s,
        Err(e) => {
            return Err(CliError::Failed(format!("store {e}")));
        }
    };
    let mut shard_states: BTreeMap<usize, BTreeMap<String, Status>> = BTreeMap::new();
    for (t, p) in slurm::shards(&dir) {
        match slurm::statuses(&p) {
            Ok(s) => {
                shard_states.insert(t, s);
            }
            Err(e) => {
                return Err(CliError::Failed(format!("shard {e}")));
            }
        }
    }
    let ids: Vec<String> = manifest
        .rounds
        .iter()
        .flat_map(|r| r.submissions.iter().map(|s| s.array_job_id.clone()))
        .collect();
    let (queue, queue_note) = match slurm::queue(&ids) {
        Ok(q) => (Some(q), None),
        Err(e) => (None, Some(e)),
    };
    let slurm_state = |task: usize| -> String {
        let Some(q) = &queue else {
            return "?".into();
        };
        for r in &manifest.rounds {
            for s in &r.submissions {
                if (s.offset..s.offset + s.count).contains(&task) {
                    return q
                        .get(&(s.array_job_id.clone(), task - s.offset))
                        .cloned()
                        .unwrap_or_else(|| "-".into());
                }
            }
        }
        "not submitted".into()
    };

    // The further status of each key across the store and every shard: a job a killed task
    // left unfinished and a later task finished counts as done for both.
    let mut all = main.clone();
    for s in shard_states.values() {
        slurm::combine(&mut all, s.clone());
    }
    let mut rows = Vec::new();
    let mut json = Vec::new();
    let mut incomplete = Vec::new();
    for (t, round, keys) in manifest.tasks() {
        let c = Tally::of(keys.iter().map(|k| all.get(k)));
        let sl = slurm_state(t);
        // Whatever squeue lists has not ended (the same rule as `submit`'s).
        let in_queue = !matches!(sl.as_str(), "-" | "?" | "not submitted");
        let open = c.not_started + c.running;
        let verdict = if open == 0 {
            "complete"
        } else if sl == "not submitted" {
            "not submitted"
        } else if in_queue || sl == "?" {
            "in progress"
        } else {
            incomplete.push(t);
            "incomplete"
        };
        rows.push(vec![
            t.to_string(),
            round.to_string(),
            keys.len().to_string(),
            c.done.to_string(),
            c.failed.to_string(),
            c.running.to_string(),
            c.not_started.to_string(),
            sl.clone(),
            verdict.to_string(),
        ]);
        json.push(serde_json::json!({
            "task": t, "round": round, "jobs": keys.len(), "done": c.done,
            "failed": c.failed, "running": c.running, "not_started": c.not_started,
            "slurm": sl, "state": verdict,
        }));
    }
    // The study as a whole.
    let t = Tally::of(plan.jobs.iter().map(|j| all.get(&j.key)));
    let merged = plan
        .jobs
        .iter()
        .filter(|j| main.get(&j.key) == Some(&Status::Done))
        .count();
    match a.format {
        Format::Json => {
            if let Err(code) = out::println(
                &serde_json::to_string_pretty(&serde_json::json!({
                    "study": name, "jobs": plan.jobs.len(), "done": t.done,
                    "running": t.running, "failed": t.failed, "not_done": t.not_started,
                    "merged": merged, "tasks": json, "incomplete_tasks": incomplete,
                }))
                .expect("serialises"),
            ) {
                return Ok(code);
            }
        }
        Format::Csv | Format::Table => {
            let header: Vec<String> = [
                "task",
                "round",
                "jobs",
                "done",
                "failed",
                "running",
                "not_started",
                "slurm",
                "state",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            if a.format == Format::Csv {
                if let Err(code) = out::print(&super::table::csv(&header, &rows)) {
                    return Ok(code);
                }
            } else {
                if !rows.is_empty() {
                    if let Err(code) = out::print(&render(&header, &rows)) {
                        return Ok(code);
                    }
                }
                if let Err(code) = out::println(&format!(
                    "study {name}: {} jobs: {} done, {} running, {} failed, {} not done; {merged} done in the store {}",
                    plan.jobs.len(),
                    t.done,
                    t.running,
                    t.failed,
                    t.not_started,
                    a.db.display()
                )) { return Ok(code); }
            }
        }
    }
    if let Some(n) = queue_note {
        eprintln!("note: SLURM queue not read ({n}); task states marked ?");
    }
    if !incomplete.is_empty() {
        let list: Vec<String> = incomplete.iter().map(|t| t.to_string()).collect();
        eprintln!(
            "incomplete tasks (left the queue with jobs unfinished): {}; `jetcut submit {} --slurm --results {}` resubmits their jobs alone",
            list.join(", "),
            a.study.display(),
            dir.display()
        );
    }
    Ok(EXIT_OK)
}

/// Jobs counted by the columns of the task table: unstable counts as failed, queued (or not
/// in any store) as not started.
#[derive(Default)]
struct Tally {
    done: usize,
    failed: usize,
    running: usize,
    not_started: usize,
}

impl Tally {
    fn of<'a>(states: impl Iterator<Item = Option<&'a Status>>) -> Tally {
        let mut t = Tally::default();
        for s in states {
            *match s {
                Some(Status::Done) => &mut t.done,
                Some(Status::Failed | Status::Unstable) => &mut t.failed,
                Some(Status::Running) => &mut t.running,
                Some(Status::Queued) | None => &mut t.not_started,
            } += 1;
        }
        t
    }
}
