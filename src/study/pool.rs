//! The job pool: planned jobs run on a rayon pool, longest estimated job first, each job free
//! to use nested parallelism; one writer thread owns the store and commits each finished job.
//! A failing job (engine error, instability, panic) is recorded and the others go on.

use super::planner::PlannedJob;
use crate::engine::{self, EngineError};
use crate::store::{Claim, Provenance, Status, Store, StoreError};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// How a job ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Done {
        wall_s: f64,
    },
    /// Engine error or panic.
    Failed(String),
    /// A stability guard tripped.
    Unstable(String),
    /// Another process holds it or finished it meanwhile.
    Taken(String),
    /// Not started because of `--fail-fast`.
    NotStarted,
}

/// Pool options.
#[derive(Debug, Clone)]
pub struct PoolOptions {
    pub threads: usize,
    pub fail_fast: bool,
    /// Re-run done jobs and take over `running` rows of other processes (`--force`).
    pub force: bool,
    /// Re-run failed jobs (`--retry-failed`).
    pub retry_failed: bool,
    /// The store's only writer (a SLURM task's shard): stale `running` rows are re-run.
    pub sole_writer: bool,
}

enum Msg {
    Claim(usize, mpsc::Sender<Result<Claim, String>>),
    Finished(usize, Box<Result<engine::JobResult, EngineError>>),
    Panicked(usize, String),
}

/// Runs one job (the engine; tests substitute failing runners).
pub type Runner<'a> = dyn Fn(&engine::Job, &mut dyn FnMut(&engine::Progress)) -> Result<engine::JobResult, EngineError>
    + Sync
    + 'a;

/// Run `jobs` (already registered in the store), returning each job's outcome in order.
pub fn run_jobs(
    store: Store,
    jobs: &[&PlannedJob],
    opts: &PoolOptions,
) -> Result<Vec<Outcome>, StoreError> {
    run_jobs_with(store, jobs, opts, &|j, p| engine::run_job(j, p))
}

/// [`run_jobs`] with a given job runner.
pub fn run_jobs_with(
    store: Store,
    jobs: &[&PlannedJob],
    opts: &PoolOptions,
    runner: &Runner<'_>,
) -> Result<Vec<Outcome>, StoreError> {
    let who = Provenance {
        sole_writer: opts.sole_writer,
        ..Provenance::here(opts.threads)
    };
    // Longest estimated first; ties by key for a reproducible order.
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| {
        jobs[b]
            .estimate
            .pair_evaluations
            .total_cmp(&jobs[a].estimate.pair_evaluations)
            .then_with(|| jobs[a].key.cmp(&jobs[b].key))
    });
    let tty = std::io::stderr().is_terminal();
    let multi = MultiProgress::with_draw_target(if tty {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let study_bar = multi.add(ProgressBar::new(jobs.len() as u64));
    study_bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>8} [{bar:30}] {pos}/{len} jobs  {elapsed} (ETA {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    study_bar.set_prefix("study");
    let job_style = ProgressStyle::with_template("{prefix:>8} [{bar:30}] {msg}")
        .expect("valid template")
        .progress_chars("=> ");

    let (tx, rx) = mpsc::channel::<Msg>();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| StoreError::Open {
            path: "thread pool".into(),
            message: e.to_string(),
        })?;
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let workers = opts.threads.min(jobs.len()).max(1);

    let mut outcomes = vec![Outcome::NotStarted; jobs.len()];
    let mut store = store;
    std::thread::scope(|scope| -> Result<(), StoreError> {
        // Writer: the only user of the store while the pool runs.
        let writer = scope.spawn(|| -> Result<Vec<Outcome>, StoreError> {
            let mut out = vec![Outcome::NotStarted; jobs.len()];
            for msg in rx {
                match msg {
                    Msg::Claim(k, reply) => {
                        match store.claim(&jobs[k].key, &who, opts.force, opts.retry_failed) {
                            Ok(c) => {
                                match &c {
                                    Claim::Done => {
                                        out[k] = Outcome::Taken("done by another process".into())
                                    }
                                    Claim::Busy(m) => out[k] = Outcome::Taken(m.clone()),
                                    Claim::Mine => {}
                                }
                                let _ = reply.send(Ok(c));
                            }
                            Err(e) => {
                                // The store is unusable: no new job starts, the run reports it.
                                stop.store(true, Ordering::SeqCst);
                                let _ = reply.send(Err(e.to_string()));
                                return Err(e);
                            }
                        }
                    }
                    Msg::Finished(k, res) => {
                        let key = &jobs[k].key;
                        out[k] = match *res {
                            Ok(r) => {
                                store
                                    .finish(key, &r)
                                    .inspect_err(|_| stop.store(true, Ordering::SeqCst))?;
                                Outcome::Done {
                                    wall_s: r.run.wall_time_s,
                                }
                            }
                            Err(e @ EngineError::Unstable { .. }) => {
                                let m = e.to_string();
                                store
                                    .fail(key, Status::Unstable, &m)
                                    .inspect_err(|_| stop.store(true, Ordering::SeqCst))?;
                                Outcome::Unstable(m)
                            }
                            Err(e) => {
                                let m = e.to_string();
                                store
                                    .fail(key, Status::Failed, &m)
                                    .inspect_err(|_| stop.store(true, Ordering::SeqCst))?;
                                Outcome::Failed(m)
                            }
                        };
                    }
                    Msg::Panicked(k, m) => {
                        store
                            .fail(&jobs[k].key, Status::Failed, &m)
                            .inspect_err(|_| stop.store(true, Ordering::SeqCst))?;
                        out[k] = Outcome::Failed(m);
                    }
                }
            }
            Ok(out)
        });
        pool.scope(|s| {
            for _ in 0..workers {
                let tx = tx.clone();
                let (next, stop, order) = (&next, &stop, &order);
                let (multi, study_bar, job_style) = (&multi, &study_bar, &job_style);
                s.spawn(move |_| loop {
                    if stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let n = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&k) = order.get(n) else { return };
                    let pj = jobs[k];
                    let (rtx, rrx) = mpsc::channel();
                    if tx.send(Msg::Claim(k, rtx)).is_err() {
                        return;
                    }
                    match rrx.recv() {
                        Ok(Ok(Claim::Mine)) => {}
                        Ok(Ok(_)) => {
                            study_bar.inc(1);
                            continue;
                        }
                        _ => {
                            stop.store(true, Ordering::SeqCst);
                            return;
                        }
                    }
                    let bar = multi.insert_before(study_bar, ProgressBar::new(1000));
                    bar.set_style(job_style.clone());
                    bar.set_prefix(pj.key[..8].to_string());
                    bar.set_message(pj.label.clone());
                    let mut last = Instant::now();
                    let mut progress = |p: &engine::Progress| {
                        if last.elapsed().as_millis() >= 100 {
                            last = Instant::now();
                            if let Some(t) = p.time_us {
                                let f = if p.end_time_us > 0.0 {
                                    t / p.end_time_us
                                } else {
                                    1.0
                                };
                                bar.set_position((f.clamp(0.0, 1.0) * 1000.0) as u64);
                                bar.set_message(format!(
                                    "{}  t = {t:.3}/{} µs",
                                    pj.label, p.end_time_us
                                ));
                            } else {
                                bar.set_message(format!("{}  (flight before contact)", pj.label));
                            }
                        }
                    };
                    let res = catch_unwind(AssertUnwindSafe(|| runner(&pj.job, &mut progress)));
                    bar.finish_and_clear();
                    multi.remove(&bar);
                    study_bar.inc(1);
                    let failed = !matches!(res, Ok(Ok(_)));
                    let msg = match res {
                        Ok(r) => Msg::Finished(k, Box::new(r)),
                        Err(p) => Msg::Panicked(k, format!("panic: {}", panic_text(&p))),
                    };
                    if tx.send(msg).is_err() {
                        return;
                    }
                    if failed && opts.fail_fast {
                        stop.store(true, Ordering::SeqCst);
                    }
                });
            }
        });
        drop(tx);
        outcomes = writer.join().expect("writer thread")?;
        Ok(())
    })?;
    study_bar.finish_and_clear();
    Ok(outcomes)
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::QueuedJob;

    /// A panicking job is recorded as failed with its message; the other jobs still run on the
    /// same pool, including after the panic.
    #[test]
    fn a_panicking_job_is_isolated() {
        let spec: crate::study::StudySpec = serde_json::from_value(serde_json::json!({
            "name": "panics", "description": "",
            "base": { "scene": { "jet_on_block": { "standoff_mm": 0.2, "rock_dx_mm": 0.5,
                "water_dx_mm": 1.0, "block_width_mm": 12, "block_depth_mm": 3, "jet_length_mm": 6 } },
                "end_time_us": 0.2 },
            "axes": { "velocity_m_s": [100, 200, 300, 400] }
        }))
        .unwrap();
        let plan = crate::study::plan("test", &spec).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let mut store = Store::open(&dir.path().join("s.sqlite")).unwrap();
        let queued: Vec<QueuedJob> = plan.jobs.iter().map(|j| j.queued()).collect();
        store
            .register("panics", "", "test", "{}", &queued, 0)
            .unwrap();
        let jobs: Vec<&PlannedJob> = plan.jobs.iter().collect();
        let bad = plan.jobs[1].key.clone();
        let opts = PoolOptions {
            threads: 1,
            fail_fast: false,
            force: false,
            retry_failed: false,
            sole_writer: false,
        };
        let runner = |j: &engine::Job, p: &mut dyn FnMut(&engine::Progress)| {
            let key = &plan
                .jobs
                .iter()
                .find(|x| std::ptr::eq(&x.job, j))
                .unwrap()
                .key;
            if *key == bad {
                panic!("injected failure");
            }
            engine::run_job(j, p)
        };
        let out = run_jobs_with(store, &jobs, &opts, &runner).unwrap();
        for (j, o) in plan.jobs.iter().zip(&out) {
            if j.key == bad {
                assert_eq!(o, &Outcome::Failed("panic: injected failure".into()));
            } else {
                assert!(matches!(o, Outcome::Done { .. }), "{o:?}");
            }
        }
        let conn = Store::open_read_only(&dir.path().join("s.sqlite")).unwrap();
        let (status, err): (String, String) = conn
            .query_row(
                "SELECT status, error FROM runs WHERE key = ?1",
                [&bad],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .unwrap();
        assert_eq!(
            (status.as_str(), err.as_str()),
            ("failed", "panic: injected failure")
        );
        let done: i64 = conn
            .query_row("SELECT count(*) FROM runs WHERE status = 'done'", [], |r| {
                r.get(0)
            })
            .unwrap();
        assert_eq!(done, 3);
    }
}
