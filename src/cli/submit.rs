//! `jetcut submit STUDY.json --slurm`: pack the study's unfinished jobs into SLURM array tasks,
//! write the array script and, unless `--dry-run`, submit it with `sbatch`. See
//! [`crate::study::slurm`] for the results folder.

use super::{out, EXIT_OK};
use super::{CliError, CliResult};
use crate::store::Status;
use crate::study::slurm::{self, Manifest, Round, ScriptSettings, Submission};
use crate::study::{self, Plan, PlannedJob};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Study file (studies/*.json).
    pub study: PathBuf,
    /// Submit as a SLURM job array (SLURM is the scheduler jetcut drives).
    #[arg(long, required = true)]
    pub slurm: bool,
    /// Array tasks to pack the jobs into (default: about 10 minutes of estimated work each,
    /// at most one per job).
    #[arg(long)]
    pub tasks: Option<usize>,
    /// At most this many tasks running at once (`%K` of `--array`).
    #[arg(long)]
    pub throttle: Option<usize>,
    /// SLURM partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task, in SLURM's format (`MM`, `HH:MM:SS`, `D-HH:MM`, ...).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task (the task's worker threads).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Shared results folder for the script, key lists, shards and logs (default
    /// `slurm/<study>`). It must be visible from every node.
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Main store: jobs done there are not submitted.
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
    /// Submit failed and unstable jobs again.
    #[arg(long)]
    pub retry_failed: bool,
    /// Write everything but do not call `sbatch`.
    #[arg(long)]
    pub dry_run: bool,
    /// Refuse any job whose estimated cost is over this many core-hours (a guard against a
    /// mistyped end time or spacing; `inf` for none).
    #[arg(long, default_value_t = crate::study::planner::DEFAULT_MAX_CORE_HOURS)]
    pub max_core_hours: f64,
}

/// `p` as it will be once created: its deepest existing ancestor with links resolved, then
/// the rest, so a results folder reached through a symlink is checked before anything is
/// created in it.
fn resolved(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut base = abs.as_path();
    let mut rest = Vec::new();
    while !base.exists() {
        match (base.parent(), base.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                base = parent;
            }
            _ => return abs.clone(),
        }
    }
    let mut out = std::fs::canonicalize(base).unwrap_or_else(|_| base.to_path_buf());
    out.extend(rest.iter().rev());
    out
}

pub fn run(a: Args) -> CliResult {
    let Prepared {
        plan,
        mut settings,
        dir,
        lock: _lock,
    } = prepare(&a)?;
    let name = plan.study.name.clone();
    let mut manifest = Manifest::load(&dir, &name).map_err(CliError::BadInput)?;
    let remaining = unfinished(&a, &plan, &manifest, &dir)?;
    if remaining.is_empty() {
        eprintln!("nothing to submit");
        return Ok(EXIT_OK);
    }
    let round = write_round(&a, &mut settings, &mut manifest, &dir, &remaining)?;
    submit_arrays(&a, &mut manifest, &dir, &round, remaining.len())?;
    eprintln!(
        "then: jetcut status {} --results {}; jetcut merge {} --db {}",
        a.study.display(),
        dir.display(),
        dir.display(),
        a.db.display()
    );
    Ok(EXIT_OK)
}

/// A checked submission: the plan, the script's values, the canonical results folder, and
/// the lock that keeps other submits out of it while this one runs.
struct Prepared {
    plan: Plan,
    settings: ScriptSettings,
    dir: PathBuf,
    lock: std::fs::File,
}

/// Check every value the script will hold and the study's cost before anything is written;
/// create and lock the results folder.
fn prepare(a: &Args) -> Result<Prepared, CliError> {
    for (flag, v) in [
        ("--tasks", a.tasks),
        ("--throttle", a.throttle),
        ("--cpus-per-task", Some(a.cpus_per_task)),
    ] {
        if v == Some(0) {
            return Err(CliError::BadInput(format!("{flag}: must be at least 1")));
        }
    }
    // Every value the script will hold is checked before anything is written.
    let jetcut = match std::env::current_exe().and_then(std::fs::canonicalize) {
        Ok(p) => p,
        Err(e) => {
            return Err(CliError::Failed(format!(
                "cannot locate the jetcut binary: {e}"
            )))
        }
    };
    let mut settings = ScriptSettings {
        study: String::new(),
        jetcut,
        results: PathBuf::new(),
        round: 0,
        cpus_per_task: a.cpus_per_task,
        partition: a.partition.clone(),
        time: a.time.clone(),
        max_core_hours: a.max_core_hours,
    };
    let plan = match study::load(&a.study) {
        Ok(p) => p,
        Err(e) => return Err(CliError::BadInput(e.to_string())),
    };
    if let Err(e) = plan.within_cap(a.max_core_hours) {
        return Err(CliError::BadInput(e));
    }
    let name = plan.study.name.clone();
    let dir = a
        .results
        .clone()
        .unwrap_or_else(|| slurm::default_results(&name));
    settings.study = name.clone();
    settings.results = resolved(&dir);
    if let Err(e) = slurm::check_settings(&settings) {
        return Err(CliError::BadInput(e));
    }
    for sub in ["rounds", "tasks", "shards", "logs"] {
        if let Err(e) = std::fs::create_dir_all(dir.join(sub)) {
            return Err(CliError::BadInput(format!(
                "{}: cannot create the results folder: {e}",
                dir.display()
            )));
        }
    }
    let dir = match std::fs::canonicalize(&dir) {
        Ok(d) => d,
        Err(e) => return Err(CliError::BadInput(format!("{}: {e}", dir.display()))),
    };
    // The canonical folder (links resolved) is what the script holds.
    settings.results = dir.clone();
    if let Err(e) = slurm::check_settings(&settings) {
        return Err(CliError::BadInput(e));
    }
    // One submit at a time per results folder (they would number the same tasks).
    let lock_path = dir.join(".submit.lock");
    let lock = match std::fs::File::create(&lock_path) {
        Ok(f) => f,
        Err(e) => return Err(CliError::Failed(format!("{}: {e}", lock_path.display()))),
    };
    if lock.try_lock().is_err() {
        return Err(CliError::Failed(format!(
            "{}: another `jetcut submit` is writing this results folder",
            dir.display()
        )));
    }
    Ok(Prepared {
        plan,
        settings,
        dir,
        lock,
    })
}

/// The study's jobs not finished in the store or any shard, and not held by a task still in
/// the queue (in this order: a task that ends in between is seen finished, not neither).
fn unfinished<'p>(
    a: &Args,
    plan: &'p Plan,
    manifest: &Manifest,
    dir: &Path,
) -> Result<Vec<&'p PlannedJob>, CliError> {
    let name = &plan.study.name;
    // What a live task still holds, then what is finished (main store and every shard): in
    // this order a task that ends in between is seen finished, not neither.
    let ids: Vec<String> = manifest
        .rounds
        .iter()
        .flat_map(|r| r.submissions.iter().map(|s| s.array_job_id.clone()))
        .collect();
    let queued = match slurm::queue(&ids) {
        Ok(q) => q,
        Err(e) if a.dry_run => {
            eprintln!("warning: {e}; treating no task as queued");
            BTreeMap::new()
        }
        Err(e) => return Err(CliError::Failed(e)),
    };
    let mut states = match slurm::statuses(&a.db) {
        Ok(s) => s,
        Err(e) => return Err(CliError::Failed(format!("store {e}"))),
    };
    for (_, shard) in slurm::shards(dir) {
        match slurm::statuses(&shard) {
            Ok(s) => slurm::combine(&mut states, s),
            Err(e) => return Err(CliError::Failed(format!("shard {e}"))),
        }
    }
    let live: BTreeSet<usize> = queued
        .keys()
        .filter_map(|(job, idx)| manifest.task_of(job, *idx))
        .collect();
    let in_flight: BTreeSet<&str> = manifest
        .tasks()
        .into_iter()
        .filter(|(t, _, _)| live.contains(t))
        .flat_map(|(_, _, keys)| keys.iter().map(String::as_str))
        .collect();
    let finished = |k: &str| match states.get(k) {
        Some(Status::Done) => true,
        Some(s) if s.is_failure() => !a.retry_failed,
        _ => false,
    };
    let remaining: Vec<&PlannedJob> = plan
        .jobs
        .iter()
        .filter(|j| !finished(&j.key) && !in_flight.contains(j.key.as_str()))
        .collect();
    let done = plan.jobs.iter().filter(|j| finished(&j.key)).count();
    let flying = plan
        .jobs
        .iter()
        .filter(|j| in_flight.contains(j.key.as_str()))
        .count();
    eprintln!(
        "study {name}: {} jobs: {done} finished, {flying} in queued or running tasks, {} to submit",
        plan.jobs.len(),
        remaining.len()
    );

    Ok(remaining)
}

/// A round written to the results folder: its number, first task, tasks and script.
struct WrittenRound {
    round: usize,
    first: usize,
    tasks: Vec<Vec<String>>,
    script_path: PathBuf,
}

/// Pack the jobs into tasks and write the round: study copy, script, key lists, manifest.
fn write_round(
    a: &Args,
    settings: &mut ScriptSettings,
    manifest: &mut Manifest,
    dir: &Path,
    remaining: &[&PlannedJob],
) -> Result<WrittenRound, CliError> {
    let jobs: Vec<(String, f64)> = remaining
        .iter()
        .map(|j| (j.key.clone(), j.estimate.seconds_one_core))
        .collect();
    let total: f64 = jobs.iter().map(|j| j.1).sum();
    let ntasks = a
        .tasks
        .unwrap_or_else(|| slurm::default_tasks(total, jobs.len()));
    let tasks = slurm::pack(&jobs, ntasks);
    let round = manifest.rounds.len();
    let first = manifest.task_count();
    let rdir = slurm::round_dir(dir, round);
    settings.round = round;
    let script = match slurm::script(settings) {
        Ok(s) => s,
        Err(e) => return Err(CliError::BadInput(e)),
    };
    let script_path = rdir.join("jetcut.sbatch");
    let write = |p: &Path, text: &[u8]| {
        std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    let written = std::fs::create_dir_all(&rdir)
        .map_err(|e| format!("{}: {e}", rdir.display()))
        .and_then(|_| {
            std::fs::copy(&a.study, rdir.join("study.json"))
                .map(|_| ())
                .map_err(|e| format!("{}: {e}", a.study.display()))
        })
        .and_then(|_| write(&script_path, script.as_bytes()))
        .and_then(|_| {
            tasks.iter().enumerate().try_for_each(|(k, keys)| {
                write(
                    &slurm::keys_path(dir, first + k),
                    (keys.join("\n") + "\n").as_bytes(),
                )
            })
        });
    if let Err(e) = written {
        return Err(CliError::Failed(e));
    }
    manifest.rounds.push(Round {
        first_task: first,
        tasks: tasks.clone(),
        submissions: Vec::new(),
    });
    if let Err(e) = manifest.save(dir) {
        return Err(CliError::Failed(e));
    }
    Ok(WrittenRound {
        round,
        first,
        tasks,
        script_path,
    })
}

/// Submit the round as held arrays, record each in the manifest, then release it.
fn submit_arrays(
    a: &Args,
    manifest: &mut Manifest,
    dir: &Path,
    w: &WrittenRound,
    jobs: usize,
) -> Result<(), CliError> {
    let (round, first, tasks, script_path) = (w.round, w.first, &w.tasks, &w.script_path);
    let max = if a.dry_run {
        slurm::max_array_size().unwrap_or(1001)
    } else {
        match slurm::max_array_size() {
            Ok(m) => m,
            Err(e) => return Err(CliError::Failed(e)),
        }
    };
    let arrays = slurm::split_arrays(first, tasks.len(), max);
    eprintln!(
        "round {round}: {} jobs in {} tasks ({first}–{}), {} array(s); script {}",
        jobs,
        tasks.len(),
        first + tasks.len() - 1,
        arrays.len(),
        script_path.display()
    );
    let mut previous: Option<String> = None;
    for (offset, count) in arrays {
        if a.dry_run {
            let throttle = a.throttle.map(|k| format!("%{k}")).unwrap_or_default();
            eprintln!(
                "  dry run, not submitted: sbatch --array=0-{}{throttle} --export=ALL,JETCUT_TASK_OFFSET={offset} {}",
                count - 1,
                script_path.display()
            );
            continue;
        }
        // Held until recorded in the manifest; each array after the previous one, so the
        // throttle holds for the round.
        match slurm::sbatch(script_path, offset, count, a.throttle, previous.as_deref()) {
            Ok(id)
                if manifest
                    .rounds
                    .iter()
                    .flat_map(|r| &r.submissions)
                    .any(|s| s.array_job_id == id) =>
            {
                return Err(CliError::Failed(format!(
                    "sbatch returned array job id {id}, which this results folder already records \
                     (was SLURM's job numbering reset?); the new array is held: `scancel {id}`, \
                     then submit with another --results folder"
                )));
            }
            Ok(id) => {
                eprintln!(
                    "  array job {id}: tasks {offset}–{}{}",
                    offset + count - 1,
                    previous
                        .as_ref()
                        .map(|p| format!(", after {p}"))
                        .unwrap_or_default()
                );
                manifest
                    .rounds
                    .last_mut()
                    .expect("round just pushed")
                    .submissions
                    .push(Submission {
                        array_job_id: id.clone(),
                        offset,
                        count,
                    });
                if let Err(e) = manifest.save(dir) {
                    return Err(CliError::Failed(e));
                }
                if let Err(e) = slurm::release(&id) {
                    return Err(CliError::Failed(format!(
                        "array job {id} is recorded but held: {e}"
                    )));
                }
                let _ = out::println(&id);
                previous = Some(id);
            }
            Err(e) => return Err(CliError::Failed(e)),
        }
    }
    Ok(())
}
