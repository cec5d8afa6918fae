//! `jetcut run STUDY.json`: plan the study, skip what the store already has, run the rest on
//! all cores and store every result.

use super::{CliError, CliResult};
use super::{EXIT_FAILED, EXIT_OK};
use crate::engine::PHYSICS_VERSION;
use crate::store::{verdict, Journal, Provenance, QueuedJob, Status, Store, Verdict};
use crate::study::{self, pool, PlannedJob};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Study file (studies/*.json).
    pub study: PathBuf,
    /// SQLite store (created if missing).
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
    /// Worker threads shared by all jobs (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Re-run jobs that are already done (or held by another process).
    #[arg(long)]
    pub force: bool,
    /// Re-run jobs that failed or went unstable before.
    #[arg(long)]
    pub retry_failed: bool,
    /// Stop starting new jobs after the first failure.
    #[arg(long)]
    pub fail_fast: bool,
    /// Do not write the study's report at the end.
    #[arg(long)]
    pub no_report: bool,
    /// Folder for the report, as `<out>/<study>/`.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Run only the jobs whose keys this file lists (one per line; the SLURM task script
    /// passes its task's share).
    #[arg(long, value_name = "FILE")]
    pub keys: Option<PathBuf>,
    /// This process is the store's only writer (a SLURM task's own shard): `running` rows
    /// left by an earlier, killed attempt are run again whatever host wrote them, and the
    /// store uses a rollback journal (readable from other hosts over a network filesystem).
    #[arg(long)]
    pub sole_writer: bool,
    /// Refuse any job whose estimated cost is over this many core-hours (a guard against a
    /// mistyped end time or spacing; `inf` for none).
    #[arg(long, default_value_t = crate::study::planner::DEFAULT_MAX_CORE_HOURS)]
    pub max_core_hours: f64,
}

/// Restrict the plan to the keys listed in `file`; every listed key must be in the plan.
fn only_keys(plan: &mut study::Plan, file: &std::path::Path) -> Result<(), String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("{}: cannot read the key list: {e}", file.display()))?;
    let mut wanted = std::collections::BTreeSet::new();
    for (n, line) in text.lines().enumerate() {
        let k = line.trim();
        if k.is_empty() || k.starts_with('#') {
            continue;
        }
        if !plan.jobs.iter().any(|j| j.key == k) {
            return Err(format!(
                "{}: line {}: key {k} is not a job of study {} (was the study file changed?)",
                file.display(),
                n + 1,
                plan.study.name
            ));
        }
        wanted.insert(k.to_string());
    }
    plan.jobs.retain(|j| wanted.contains(&j.key));
    Ok(())
}

fn decide(
    store: &Store,
    j: &PlannedJob,
    a: &Args,
    who: &Provenance,
) -> Result<Verdict, crate::store::StoreError> {
    Ok(match store.state(&j.key)? {
        None => Verdict::Run,
        Some(s) => verdict(&s, who, a.force, a.retry_failed),
    })
}

pub fn run(a: Args) -> CliResult {
    if let Some(Err(e)) = a.threads.map(|n| super::check_threads("--threads", n)) {
        return Err(CliError::BadInput(e.to_string()));
    }
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // Everything about the input is checked before the store is touched.
    let mut plan = match study::load(&a.study) {
        Ok(p) => p,
        Err(e) => {
            return Err(CliError::BadInput(e.to_string()));
        }
    };
    if let Some(f) = &a.keys {
        if let Err(e) = only_keys(&mut plan, f) {
            return Err(CliError::BadInput(e.to_string()));
        }
    }
    if let Err(e) = plan.within_cap(a.max_core_hours) {
        return Err(CliError::BadInput(e.to_string()));
    }
    // A shard (one writer, maybe on a network filesystem read from other hosts) uses a
    // rollback journal; WAL needs shared memory between its readers and writer.
    let journal = if a.sole_writer {
        Journal::Delete
    } else {
        Journal::Wal
    };
    let mut store = Store::open_with(&a.db, journal)?;
    let store_fail = |e: crate::store::StoreError| Err(CliError::Failed(format!("store {e}")));
    let queued: Vec<QueuedJob> = plan.jobs.iter().map(|j| j.queued()).collect();
    // Decide before registering: a new row is `queued`, which decides Run either way.
    let who = Provenance {
        sole_writer: a.sole_writer,
        ..Provenance::here(threads)
    };
    let mut decisions = Vec::new();
    for j in &plan.jobs {
        match decide(&store, j, &a, &who) {
            Ok(d) => decisions.push(d),
            Err(e) => return store_fail(e),
        }
    }
    let definition = serde_json::to_string(&plan.study).expect("serialises");
    if let Err(e) = store.register(
        &plan.study.name,
        &plan.study.description,
        &plan.file,
        &definition,
        &queued,
        PHYSICS_VERSION,
    ) {
        return store_fail(e);
    }
    let to_run: Vec<&PlannedJob> = plan
        .jobs
        .iter()
        .zip(&decisions)
        .filter(|(_, d)| matches!(d, Verdict::Run | Verdict::Stale))
        .map(|(j, _)| j)
        .collect();
    let stale = decisions.iter().filter(|d| **d == Verdict::Stale).count();
    eprintln!(
        "study {}: {} jobs, {} to run{}, {} skipped; store {}",
        plan.study.name,
        plan.jobs.len(),
        to_run.len(),
        if stale > 0 {
            format!(" ({stale} left `running` by a process that is gone)")
        } else {
            String::new()
        },
        plan.jobs.len() - to_run.len(),
        a.db.display()
    );
    for (j, d) in plan.jobs.iter().zip(&decisions) {
        match d {
            Verdict::Has(Status::Done) => {
                eprintln!("  skip {}  {}: done", &j.key[..12], j.label)
            }
            Verdict::Has(status) => eprintln!(
                "  skip {}  {}: {status} before (--retry-failed re-runs)",
                &j.key[..12],
                j.label
            ),
            Verdict::Busy(why) => eprintln!("  skip {}  {}: {why}", &j.key[..12], j.label),
            Verdict::Run | Verdict::Stale => {}
        }
    }
    let opts = pool::PoolOptions {
        threads,
        fail_fast: a.fail_fast,
        force: a.force,
        retry_failed: a.retry_failed,
        sole_writer: a.sole_writer,
    };
    let started = std::time::Instant::now();
    let outcomes = match pool::run_jobs(store, &to_run, &opts) {
        Ok(o) => o,
        Err(e) => return store_fail(e),
    };
    let (mut done, mut failed, mut unstable) = (0, 0, 0);
    for (j, o) in to_run.iter().zip(&outcomes) {
        match o {
            pool::Outcome::Done { wall_s } => {
                done += 1;
                eprintln!("  done {}  {}  ({wall_s:.1} s)", &j.key[..12], j.label);
            }
            pool::Outcome::Failed(m) => {
                failed += 1;
                eprintln!("  FAIL {}  {}: {m}", &j.key[..12], j.label);
            }
            pool::Outcome::Unstable(m) => {
                unstable += 1;
                eprintln!("  UNSTABLE {}  {}: {m}", &j.key[..12], j.label);
            }
            pool::Outcome::Taken(why) => {
                eprintln!("  skip {}  {}: {why}", &j.key[..12], j.label)
            }
            pool::Outcome::NotStarted => {
                eprintln!("  not started {}  {} (--fail-fast)", &j.key[..12], j.label)
            }
        }
    }
    eprintln!(
        "study {}: {done} done, {failed} failed, {unstable} unstable, {} skipped in {:.1} s on \
         {threads} threads",
        plan.study.name,
        plan.jobs.len() - done - failed - unstable,
        started.elapsed().as_secs_f64()
    );
    // The jobs are stored whatever becomes of the report: a report that cannot be written
    // is reported here and makes the exit code 1.
    let report_ok = a.no_report
        || match super::report::write(&a.db, &plan.study.name, &a.out) {
            Ok(code) => code == EXIT_OK,
            Err(e) => {
                eprintln!("error: {e}");
                false
            }
        };
    if failed + unstable > 0 || !report_ok {
        Ok(EXIT_FAILED)
    } else {
        Ok(EXIT_OK)
    }
}
