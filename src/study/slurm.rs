//! A study as SLURM array jobs: the jobs not yet done are packed into tasks, each task runs
//! `jetcut run --keys` into its own SQLite shard in a shared results folder (never many
//! writers on one SQLite file over a network filesystem), and `jetcut merge` brings the shards
//! into the main store.
//!
//! Results folder (`--results`, default `slurm/<study>`):
//!
//! ```text
//! manifest.json                 rounds, tasks (their job keys) and array submissions
//! rounds/<r>/study.json         the study as submitted in round r (frozen copy)
//! rounds/<r>/jetcut.sbatch      the array script of round r
//! tasks/<t>.keys                the job keys of task t (tasks are numbered across rounds)
//! shards/task-<t>.sqlite        task t's store
//! logs/<array job>_<index>.out  SLURM's output of each array task
//! ```
//!
//! Each `submit` is a round: it packs the jobs that no store or shard has finished and that
//! no queued or running task holds, so a killed task's unfinished jobs are resubmitted alone.

use crate::store::Status;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The results folder's record of what was submitted.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Study name.
    pub study: String,
    pub rounds: Vec<Round>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Round {
    /// First task index of the round; its tasks are `first_task..first_task + tasks.len()`.
    pub first_task: usize,
    /// Job keys of each task.
    pub tasks: Vec<Vec<String>>,
    /// Array jobs submitted for the round (empty after `--dry-run`).
    pub submissions: Vec<Submission>,
}

/// One `sbatch --array` call: array indices `0..count` run tasks `offset + index`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Submission {
    pub array_job_id: String,
    pub offset: usize,
    pub count: usize,
}

impl Manifest {
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("manifest.json")
    }

    /// The manifest of `dir`, or an empty one for a new folder.
    pub fn load(dir: &Path, study: &str) -> Result<Manifest, String> {
        let p = Manifest::path(dir);
        if !p.exists() {
            return Ok(Manifest {
                study: study.to_string(),
                rounds: Vec::new(),
            });
        }
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let m: Manifest =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
        // Its ids go to squeue and scontrol, its study name into the next script.
        crate::names::check_stored_study_name(&m.study)
            .map_err(|e| format!("{}: {e}", p.display()))?;
        if let Some(id) = m
            .rounds
            .iter()
            .flat_map(|r| &r.submissions)
            .map(|s| &s.array_job_id)
            .find(|id| id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()))
        {
            return Err(format!(
                "{}: array job id \"{}\" is not a SLURM job id (digits)",
                p.display(),
                id.escape_debug()
            ));
        }
        m.check()
            .map_err(|e| format!("{}: {e} (was the manifest edited?)", p.display()))?;
        if m.study != study {
            return Err(format!(
                "{}: holds study {}, not {study} (use another --results folder)",
                p.display(),
                m.study
            ));
        }
        Ok(m)
    }

    /// The manifest's own consistency: rounds numbered on from each other from task 0, job
    /// keys as jetcut writes them (64 hex digits), each submission inside its round.
    fn check(&self) -> Result<(), String> {
        let mut next = 0usize;
        let mut ids = std::collections::BTreeSet::new();
        for (r, round) in self.rounds.iter().enumerate() {
            for sub in &round.submissions {
                if !ids.insert(&sub.array_job_id) {
                    return Err(format!("array job {} is listed twice", sub.array_job_id));
                }
            }
            let mut seen = std::collections::BTreeSet::new();
            if let Some(k) = round.tasks.iter().flatten().find(|k| !seen.insert(*k)) {
                return Err(format!("round {r}: job {k} is in two tasks"));
            }
            if round.first_task != next {
                return Err(format!(
                    "round {r} starts at task {}, not {next}",
                    round.first_task
                ));
            }
            let end = next
                .checked_add(round.tasks.len())
                .ok_or_else(|| format!("round {r}: too many tasks"))?;
            if let Some(k) = round
                .tasks
                .iter()
                .flatten()
                .find(|k| !crate::names::is_job_key(k))
            {
                return Err(format!(
                    "round {r}: \"{}\" is not a job key",
                    k.escape_debug()
                ));
            }
            for sub in &round.submissions {
                let inside = sub.count >= 1
                    && sub.offset >= round.first_task
                    && sub.offset.checked_add(sub.count).is_some_and(|e| e <= end);
                if !inside {
                    return Err(format!(
                        "round {r}: array job {} covers tasks {}+{}, outside the round's {}..{end}",
                        sub.array_job_id, sub.offset, sub.count, round.first_task
                    ));
                }
            }
            next = end;
        }
        Ok(())
    }

    /// Write atomically (temporary file, then rename).
    pub fn save(&self, dir: &Path) -> Result<(), String> {
        let p = Manifest::path(dir);
        let tmp = dir.join("manifest.json.tmp");
        let text = serde_json::to_string_pretty(self).expect("manifest serialises");
        std::fs::write(&tmp, text + "\n").map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, &p).map_err(|e| format!("{}: {e}", p.display()))
    }

    /// Number of tasks over all rounds (the next task index).
    pub fn task_count(&self) -> usize {
        self.rounds
            .last()
            .map_or(0, |r| r.first_task + r.tasks.len())
    }

    /// Every task: (task index, round index, keys).
    pub fn tasks(&self) -> Vec<(usize, usize, &[String])> {
        let mut v = Vec::new();
        for (ri, r) in self.rounds.iter().enumerate() {
            for (k, keys) in r.tasks.iter().enumerate() {
                v.push((r.first_task + k, ri, keys.as_slice()));
            }
        }
        v
    }

    /// The task an array element runs, if it belongs to this manifest.
    pub fn task_of(&self, array_job_id: &str, index: usize) -> Option<usize> {
        self.rounds.iter().find_map(|r| {
            r.submissions
                .iter()
                .find(|s| s.array_job_id == array_job_id && index < s.count)
                .map(|s| s.offset + index)
        })
    }
}

pub fn shard_path(dir: &Path, task: usize) -> PathBuf {
    dir.join("shards").join(format!("task-{task}.sqlite"))
}

pub fn keys_path(dir: &Path, task: usize) -> PathBuf {
    dir.join("tasks").join(format!("{task}.keys"))
}

pub fn round_dir(dir: &Path, round: usize) -> PathBuf {
    dir.join("rounds").join(round.to_string())
}

/// Pack jobs (key, estimated seconds) into `tasks` tasks: longest first, each to the least
/// loaded task (ties: lowest index), so the tasks' total work is balanced. Deterministic.
/// Each task's keys keep the input order.
pub fn pack(jobs: &[(String, f64)], tasks: usize) -> Vec<Vec<String>> {
    let tasks = tasks.clamp(1, jobs.len().max(1));
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| jobs[b].1.total_cmp(&jobs[a].1).then(a.cmp(&b)));
    let mut load = vec![0.0f64; tasks];
    let mut member: Vec<Vec<usize>> = vec![Vec::new(); tasks];
    for i in order {
        let t = (0..tasks)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .expect("at least one task");
        load[t] += jobs[i].1.max(0.0);
        member[t].push(i);
    }
    member
        .into_iter()
        .filter(|m| !m.is_empty())
        .map(|mut m| {
            m.sort_unstable();
            m.into_iter().map(|i| jobs[i].0.clone()).collect()
        })
        .collect()
}

/// Default task count: about ten minutes of estimated work per task, at most one per job.
pub fn default_tasks(total_estimate_s: f64, jobs: usize) -> usize {
    ((total_estimate_s / 600.0).ceil() as usize).clamp(1, jobs.max(1))
}

/// Split `tasks` tasks into arrays of at most `max_array_size` elements: (offset, count).
pub fn split_arrays(first_task: usize, tasks: usize, max_array_size: usize) -> Vec<(usize, usize)> {
    let m = max_array_size.max(1);
    (0..tasks)
        .step_by(m)
        .map(|s| (first_task + s, m.min(tasks - s)))
        .collect()
}

/// Settings of the array script.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptSettings {
    pub study: String,
    pub jetcut: PathBuf,
    pub results: PathBuf,
    pub round: usize,
    pub cpus_per_task: usize,
    pub partition: Option<String>,
    pub time: Option<String>,
    /// The cost cap the tasks apply (`jetcut run --max-core-hours`), as `submit` was given it.
    pub max_core_hours: f64,
}

/// `s` as one single-quoted shell word.
fn shq(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Check every value [`script`] writes: the study name by the study-name rule, the paths by
/// [`crate::names::check_script_path`], the partition and time by their SLURM patterns. A
/// value that fails is refused, never escaped.
pub fn check_settings(s: &ScriptSettings) -> Result<(), String> {
    crate::names::check_study_name(&s.study).map_err(|e| format!("study name: {e}"))?;
    crate::names::check_script_path("--results", &s.results)?;
    crate::names::check_script_path("the jetcut binary", &s.jetcut)?;
    if let Some(p) = &s.partition {
        crate::names::check_partition(p)?;
    }
    if let Some(t) = &s.time {
        if !valid_time(t) {
            return Err(format!(
                "--time \"{}\": not a SLURM time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS)",
                t.escape_debug()
            ));
        }
    }
    if s.cpus_per_task == 0 {
        return Err("--cpus-per-task: must be at least 1".into());
    }
    crate::study::planner::check_cap(s.max_core_hours)?;
    Ok(())
}

/// SLURM time formats: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
pub fn valid_time(t: &str) -> bool {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let num = |s: &str| !s.is_empty() && s.len() <= 4 && s.chars().all(|c| c.is_ascii_digit());
    let parts: Vec<&str> = rest.split(':').collect();
    days.is_none_or(num) && parts.len() <= 3 && parts.iter().all(|p| num(p))
}

/// The sbatch script of a round, after [`check_settings`] (so no value can end a line, open
/// a quote or expand in the shell). The array range and throttle are given on the `sbatch`
/// command line (a round may need several arrays); the task index is the array index plus
/// `JETCUT_TASK_OFFSET`.
pub fn script(s: &ScriptSettings) -> Result<String, String> {
    check_settings(s)?;
    let dir = s.results.display().to_string();
    let round = round_dir(&s.results, s.round).display().to_string();
    let mut out = String::new();
    out.push_str("#!/bin/bash\n");
    out.push_str(&format!("#SBATCH --job-name=jetcut-{}\n", s.study));
    out.push_str(&format!("#SBATCH --output=\"{dir}/logs/%A_%a.out\"\n"));
    out.push_str(&format!("#SBATCH --cpus-per-task={}\n", s.cpus_per_task));
    if let Some(p) = &s.partition {
        out.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &s.time {
        out.push_str(&format!("#SBATCH --time={t}\n"));
    }
    out.push_str("# Written by `jetcut submit`: one array element runs one task's jobs into its\n");
    out.push_str("# own SQLite shard; `jetcut merge` brings the shards into the main store.\n");
    out.push_str("set -eu\n");
    out.push_str("export JETCUT_TASK=$(( ${JETCUT_TASK_OFFSET:-0} + SLURM_ARRAY_TASK_ID ))\n");
    out.push_str(&format!("results={}\n", shq(&dir)));
    out.push_str(&format!(
        "exec {} run {} \\\n  --keys \"$results/tasks/$JETCUT_TASK.keys\" \\\n  --db \"$results/shards/task-$JETCUT_TASK.sqlite\" \\\n  --sole-writer --no-report --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --max-core-hours {}\n",
        shq(&s.jetcut.display().to_string()),
        shq(&format!("{round}/study.json")),
        s.max_core_hours,
    ));
    Ok(out)
}

/// Run a SLURM command, returning its stdout; errors name the command.
fn slurm(cmd: &str, args: &[String]) -> Result<String, String> {
    // A user's SQUEUE_STATES would make finished tasks look queued.
    let o = Command::new(cmd)
        .args(args)
        .env_remove("SQUEUE_STATES")
        .output()
        .map_err(|e| format!("cannot run `{cmd}` ({e}): is SLURM installed here?"))?;
    if !o.status.success() {
        return Err(format!(
            "`{cmd} {}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    Ok(String::from_utf8_lossy(&o.stdout).into_owned())
}

/// The cluster's `MaxArraySize` (SLURM's default 1001 when not reported). Array indices
/// run from 0 to MaxArraySize − 1.
pub fn max_array_size() -> Result<usize, String> {
    let out = slurm("scontrol", &["show".into(), "config".into()])?;
    Ok(parse_max_array_size(&out).unwrap_or(1001))
}

pub fn parse_max_array_size(config: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// `sbatch --parsable --hold --array=0-(count−1)[%throttle]` of `script` for tasks
/// `offset..offset + count`, after array job `after` has ended (so a throttle holds across
/// the arrays of a round); returns the array job id. The array is held until [`release`]:
/// the caller records it first, so no task runs untracked.
pub fn sbatch(
    script: &Path,
    offset: usize,
    count: usize,
    throttle: Option<usize>,
    after: Option<&str>,
) -> Result<String, String> {
    let mut array = format!("--array=0-{}", count.saturating_sub(1));
    if let Some(k) = throttle {
        array.push_str(&format!("%{k}"));
    }
    let mut args = vec!["--parsable".to_string(), "--hold".into(), array];
    if let Some(id) = after {
        args.push(format!("--dependency=afterany:{id}"));
    }
    args.push(format!("--export=ALL,JETCUT_TASK_OFFSET={offset}"));
    args.push(script.display().to_string());
    let out = slurm("sbatch", &args)?;
    // `--parsable` prints `jobid[;cluster]`.
    let id = out.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(format!("sbatch printed no job id: {out:?}"));
    }
    Ok(id)
}

/// Release a held array job.
pub fn release(array_job_id: &str) -> Result<(), String> {
    slurm("scontrol", &["release".into(), array_job_id.into()]).map(|_| ())
}

/// SLURM state of array elements still queued or running: (array job id, index) → state.
pub fn queue(array_job_ids: &[String]) -> Result<BTreeMap<(String, usize), String>, String> {
    if array_job_ids.is_empty() {
        return Ok(BTreeMap::new());
    }
    let out = slurm(
        "squeue",
        &[
            "--noheader".into(),
            "--array".into(),
            format!("--jobs={}", array_job_ids.join(",")),
            "--format=%i %T".into(),
        ],
    );
    // squeue refuses ids it no longer knows ("Invalid job id"): nothing of them is queued.
    let out = match out {
        Ok(o) => o,
        Err(e) if e.contains("Invalid job id") => String::new(),
        Err(e) => return Err(e),
    };
    Ok(parse_queue(&out))
}

/// Lines `<job>_<index> <STATE>`; pending ranges (`12_[3-5%2]`) expand to each index.
pub fn parse_queue(out: &str) -> BTreeMap<(String, usize), String> {
    let mut m = BTreeMap::new();
    for l in out.lines() {
        let mut it = l.split_whitespace();
        let (Some(id), Some(state)) = (it.next(), it.next()) else {
            continue;
        };
        let Some((job, idx)) = id.split_once('_') else {
            continue;
        };
        let idx = idx.trim_start_matches('[').trim_end_matches(']');
        let idx = idx.split('%').next().unwrap_or("");
        for part in idx.split(',') {
            let range = match part.split_once('-') {
                Some((a, b)) => a.parse::<usize>().ok().zip(b.parse::<usize>().ok()),
                None => part.parse::<usize>().ok().map(|a| (a, a)),
            };
            if let Some((a, b)) = range {
                for i in a..=b {
                    m.insert((job.to_string(), i), state.to_string());
                }
            }
        }
    }
    m
}

/// Status of every key in a store (read-only); a missing store has none, and so has a shard
/// its task created but had not yet given a schema (killed at its very start, or starting now).
pub fn statuses(db: &Path) -> Result<BTreeMap<String, Status>, crate::store::StoreError> {
    if !db.exists() || shard_is_empty(db) {
        return Ok(BTreeMap::new());
    }
    let c = crate::store::Store::open_read_only(db)?;
    let err = |e| crate::store::StoreError::Sql {
        path: db.display().to_string(),
        source: e,
    };
    let mut st = c.prepare("SELECT key, status FROM runs").map_err(err)?;
    let rows = st
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .map_err(err)?;
    rows.collect::<Result<_, _>>().map_err(err)
}

/// Whether a store file exists but holds nothing yet: no bytes, or `user_version` 0 and no
/// table (a task's shard at its very start).
pub fn shard_is_empty(db: &Path) -> bool {
    if std::fs::metadata(db).is_ok_and(|m| m.len() == 0) {
        return true;
    }
    // `user_version` 0 and no table at all: a file with tables but no version is not empty
    // (it is refused as not a jetcut store, never skipped with its rows).
    let abs = std::path::absolute(db).unwrap_or_else(|_| db.to_path_buf());
    rusqlite::Connection::open_with_flags(abs, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .and_then(|c| {
            let v: i64 = c.pragma_query_value(None, "user_version", |r| r.get(0))?;
            let n: i64 = c.query_row("SELECT count(*) FROM sqlite_schema", [], |r| r.get(0))?;
            Ok(v == 0 && n == 0)
        })
        .unwrap_or(false)
}

/// Keep the further of two statuses per key ([`Status::rank`]).
pub fn combine(into: &mut BTreeMap<String, Status>, from: BTreeMap<String, Status>) {
    for (k, s) in from {
        match into.get(&k) {
            Some(t) if t.rank() >= s.rank() => {}
            _ => {
                into.insert(k, s);
            }
        }
    }
}

/// The shard files of a results folder, by task index.
pub fn shards(dir: &Path) -> Vec<(usize, PathBuf)> {
    let mut v: Vec<(usize, PathBuf)> = std::fs::read_dir(dir.join("shards"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let t = name
                .strip_prefix("task-")?
                .strip_suffix(".sqlite")?
                .parse()
                .ok()?;
            Some((t, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// Default results folder of a study.
pub fn default_results(study: &str) -> PathBuf {
    Path::new("slurm").join(study)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_time_formats() {
        for t in ["30", "30:00", "01:00:00", "2-0", "2-12:00", "1-00:00:00"] {
            assert!(valid_time(t), "{t}");
        }
        for t in [
            "", "1h", "1:2:3:4", "a-1", "-1", "1:", "10\n", "1 0", "$(id)",
        ] {
            assert!(!valid_time(t), "{t}");
        }
    }

    #[test]
    fn packing_balances_estimated_work_and_keeps_every_job_once() {
        let jobs: Vec<(String, f64)> = [5.0, 1.0, 1.0, 1.0, 1.0, 4.0, 2.0]
            .iter()
            .enumerate()
            .map(|(i, &s)| (format!("k{i}"), s))
            .collect();
        let t = pack(&jobs, 3);
        assert_eq!(t.len(), 3);
        let mut all: Vec<&String> = t.iter().flatten().collect();
        all.sort();
        assert_eq!(all.len(), 7);
        all.dedup();
        assert_eq!(all.len(), 7);
        let load = |ks: &Vec<String>| -> f64 {
            ks.iter()
                .map(|k| jobs.iter().find(|j| &j.0 == k).unwrap().1)
                .sum()
        };
        // 15 s over 3 tasks: LPT gives 5 | 4+1 | 2+1+1+1.
        let loads: Vec<f64> = t.iter().map(load).collect();
        assert_eq!(loads, vec![5.0, 5.0, 5.0]);
        // More tasks than jobs: one job each.
        assert_eq!(pack(&jobs[..2], 10).len(), 2);
        assert_eq!(default_tasks(3000.0, 100), 5);
        assert_eq!(default_tasks(10.0, 4), 1);
    }

    #[test]
    fn arrays_respect_max_array_size() {
        assert_eq!(split_arrays(0, 5, 1001), vec![(0, 5)]);
        assert_eq!(
            split_arrays(7, 2500, 1000),
            vec![(7, 1000), (1007, 1000), (2007, 500)]
        );
        assert_eq!(
            parse_max_array_size("A = 1\nMaxArraySize            = 40\n"),
            Some(40)
        );
        assert_eq!(parse_max_array_size("A = 1\n"), None);
    }

    #[test]
    fn queue_lines_expand_pending_ranges() {
        let q = parse_queue("12_3 RUNNING\n12_[5-7%2] PENDING\n13_[0,2] PENDING\nbad\n");
        assert_eq!(
            q.get(&("12".into(), 3)).map(String::as_str),
            Some("RUNNING")
        );
        assert_eq!(
            q.get(&("12".into(), 6)).map(String::as_str),
            Some("PENDING")
        );
        assert!(q.contains_key(&("13".into(), 2)) && !q.contains_key(&("13".into(), 1)));
        assert_eq!(q.len(), 6);
    }

    #[test]
    fn the_script_runs_the_task_of_its_array_index_into_its_shard() {
        let s = script(&ScriptSettings {
            study: "sweep".into(),
            jetcut: "/opt/jetcut".into(),
            results: "/shared/slurm/sweep".into(),
            round: 1,
            cpus_per_task: 4,
            partition: Some("short".into()),
            time: Some("01:00:00".into()),
            max_core_hours: 100.0,
        })
        .unwrap();
        for want in [
            "#SBATCH --partition=short",
            "#SBATCH --time=01:00:00",
            "#SBATCH --cpus-per-task=4",
            "#SBATCH --output=\"/shared/slurm/sweep/logs/%A_%a.out\"",
            "JETCUT_TASK=$(( ${JETCUT_TASK_OFFSET:-0} + SLURM_ARRAY_TASK_ID ))",
            "results='/shared/slurm/sweep'",
            "exec '/opt/jetcut' run '/shared/slurm/sweep/rounds/1/study.json'",
            "--keys \"$results/tasks/$JETCUT_TASK.keys\"",
            "--db \"$results/shards/task-$JETCUT_TASK.sqlite\"",
            "--sole-writer --no-report",
            "--max-core-hours 100\n",
        ] {
            assert!(s.contains(want), "missing {want:?} in\n{s}");
        }
        // A value that could end a line, open a quote or expand is refused, never escaped.
        let base = ScriptSettings {
            study: "sweep".into(),
            jetcut: "/opt/jetcut".into(),
            results: "/shared/slurm/sweep".into(),
            round: 0,
            cpus_per_task: 1,
            partition: None,
            time: None,
            max_core_hours: 24.0,
        };
        assert!(script(&base).is_ok());
        for bad in ["\ntouch pwned", "\"", "'", "$(id)", "`id`", "%", " "] {
            let with = |f: &dyn Fn(&mut ScriptSettings)| {
                let mut s = base.clone();
                f(&mut s);
                script(&s)
            };
            assert!(with(&|s| s.results = format!("/shared/x{bad}y").into()).is_err());
            assert!(with(&|s| s.jetcut = format!("/opt/j{bad}").into()).is_err());
            assert!(with(&|s| s.partition = Some(format!("p{bad}"))).is_err());
            assert!(with(&|s| s.time = Some(format!("10{bad}"))).is_err());
            assert!(with(&|s| s.study = format!("s{bad}")).is_err());
        }
        // No line but the expected ones: every #SBATCH line is one of the five options.
        let text = script(&ScriptSettings {
            partition: Some("short".into()),
            time: Some("10".into()),
            ..base
        })
        .unwrap();
        let sbatch: Vec<&str> = text.lines().filter(|l| l.starts_with("#SBATCH")).collect();
        assert_eq!(sbatch.len(), 5, "{text}");
        assert_eq!(text.lines().count(), 15, "{text}");
    }
}
