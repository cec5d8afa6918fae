//! Regression tests of the outside probe's defects (issue 16), each by the class behind it:
//! values written into generated scripts, names that become paths, closed pipes, query
//! filters, merges of bad shards, damaged rows, runaway jobs and store creation races.

mod common;

use common::text;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn jetcut(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jetcut"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write_study(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

/// Two velocities on the coarse block (≈0.1 s a job).
fn small(name: &str) -> Value {
    common::coarse_study(name, 0.3, json!({ "velocity_m_s": [300, 885] }))
}

/// A bad-input exit: code 2, an error line, no panic.
fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", text(o));
    assert!(!err.contains("panicked"), "{}", text(o));
    assert!(err.contains(needle), "wanted {needle:?} in\n{}", text(o));
}

/// Every file below `dir`, relative.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
        }
    }
    out.sort();
    out
}

/// `jetcut submit F --slurm --dry-run --results R --db DB EXTRA...`.
fn dry_submit(f: &Path, results: &Path, db: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "submit",
        s(f),
        "--slurm",
        "--dry-run",
        "--results",
        s(results),
        "--db",
        s(db),
    ];
    args.extend_from_slice(extra);
    jetcut(&args)
}

// 1. Shell injection through `submit`.
#[test]
fn submit_refuses_every_value_that_could_break_its_script() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "sub", &small("sub"));
    let db = d.path().join("main.sqlite");
    let before = files(d.path());
    let awkward = [
        "\ntouch pwned\n",
        "\"",
        "'",
        "$(touch pwned)",
        "`touch pwned`",
        "100%",
        "a b",
        "a;b",
        "a\\b",
    ];
    for bad in awkward {
        let results = d.path().join(format!("res{bad}x"));
        let o = dry_submit(&f, &results, &db, &[]);
        refused(&o, "--results");
        for (flag, value) in [
            ("--partition", format!("short{bad}")),
            ("--time", format!("10{bad}")),
        ] {
            let o = dry_submit(&f, &d.path().join("ok"), &db, &[flag, &value]);
            refused(&o, flag);
        }
    }
    // Nothing was created or written by any refused submit.
    assert_eq!(files(d.path()), before);
    // The control: a plain path is accepted and its script holds only the expected lines.
    let ok = d.path().join("results-1");
    let o = dry_submit(
        &f,
        &ok,
        &db,
        &["--partition", "short", "--time", "01:00:00"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let script = std::fs::read_to_string(ok.join("rounds/0/jetcut.sbatch")).unwrap();
    let sbatch = script.lines().filter(|l| l.starts_with("#SBATCH")).count();
    assert_eq!(sbatch, 5, "{script}");
    assert!(!script.contains("pwned"), "{script}");
}

/// The jetcut binary's own path goes into the script too: one holding a space is refused.
#[test]
fn submit_refuses_a_binary_path_it_cannot_write_safely() {
    let d = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let dir = d.path().join("my tools");
    std::fs::create_dir(&dir).unwrap();
    let bin = dir.join("jetcut");
    if std::fs::hard_link(env!("CARGO_BIN_EXE_jetcut"), &bin).is_err() {
        std::fs::copy(env!("CARGO_BIN_EXE_jetcut"), &bin).unwrap();
    }
    let f = write_study(d.path(), "sub", &small("sub"));
    let results = d.path().join("results");
    let o = Command::new(&bin)
        .args([
            "submit",
            s(&f),
            "--slurm",
            "--dry-run",
            "--results",
            s(&results),
            "--db",
            s(&d.path().join("m.sqlite")),
        ])
        .output()
        .unwrap();
    refused(&o, "the jetcut binary");
    assert!(!results.join("rounds/0/jetcut.sbatch").exists());
}

/// Build a one-study store (`name` runs of the small study) and return its path.
fn store_with(d: &Path, name: &str, shard: bool) -> PathBuf {
    let f = write_study(d, name, &small(name));
    let db = d.join(format!("{name}.sqlite"));
    let mut args = vec!["run", s(&f), "--db", s(&db), "--no-report"];
    if shard {
        args.push("--sole-writer");
    }
    let o = jetcut(&args);
    assert!(o.status.success(), "{}", text(&o));
    db
}

fn exec(db: &Path, sql: &str) {
    let c = rusqlite::Connection::open(db).unwrap();
    c.execute_batch(&format!("PRAGMA foreign_keys = OFF; {sql}"))
        .unwrap();
}

// 2 and 7. A shard's study names become report folders; a rejected shard creates nothing.
#[test]
fn merge_refuses_bad_shards_before_creating_or_changing_the_store() {
    let d = tempfile::tempdir().unwrap();
    let outside = d.path().join("outside");
    for (k, evil) in [
        "../../outside".to_string(),
        outside.display().to_string(),
        "a/b".into(),
        "a b".into(),
    ]
    .iter()
    .enumerate()
    {
        let sub = d.path().join(format!("case{k}"));
        std::fs::create_dir(&sub).unwrap();
        let shard = store_with(&sub, "shard", true);
        let quoted = evil.replace('\'', "''");
        exec(
            &shard,
            &format!(
                "UPDATE studies SET name = '{quoted}'; UPDATE study_runs SET study = '{quoted}';"
            ),
        );
        let target = sub.join("main.sqlite");
        let o = jetcut(&["merge", s(&shard), "--db", s(&target)]);
        refused(&o, "not valid");
        assert!(!target.exists(), "a rejected merge created the store");
        // An existing store is left byte for byte as it was.
        let kept = store_with(&sub, "kept", false);
        let bytes = std::fs::read(&kept).unwrap();
        let o = jetcut(&["merge", s(&shard), "--db", s(&kept)]);
        refused(&o, "not valid");
        assert_eq!(std::fs::read(&kept).unwrap(), bytes);
        // A store holding such a row (edited by hand) is refused on open: no report, no
        // folder outside --out.
        let out = sub.join("reports");
        let o = jetcut(&["report", "shard", "--db", s(&shard), "--out", s(&out)]);
        refused(&o, "not valid");
        let o = jetcut(&["query", "--db", s(&shard)]);
        refused(&o, "not valid");
    }
    assert!(!outside.exists());
    // Files that are not jetcut stores of this schema.
    let sub = d.path().join("notstores");
    std::fs::create_dir(&sub).unwrap();
    let junk = sub.join("junk.sqlite");
    std::fs::write(
        &junk,
        "not a database at all, but long enough to not look empty",
    )
    .unwrap();
    let newer = store_with(&sub, "newer", true);
    exec(&newer, "PRAGMA user_version = 99;");
    for bad in [&junk, &newer] {
        let target = sub.join("main.sqlite");
        let o = jetcut(&["merge", s(bad), "--db", s(&target)]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(!target.exists(), "{}", text(&o));
    }
    // A name on the `report` command line is checked by the same rule.
    let o = jetcut(&["report", "../x", "--db", s(&newer)]);
    refused(&o, "study name");
}

// 3. A closed stdout.
#[test]
fn a_closed_stdout_ends_every_printing_command_quietly() {
    let d = tempfile::tempdir().unwrap();
    let db = store_with(d.path(), "pipes", false);
    let f = d.path().join("pipes.json");
    let job = d.path().join("job.json");
    std::fs::write(
        &job,
        json!({ "scene": small("x")["base"]["scene"], "end_time_us": 0.05 }).to_string(),
    )
    .unwrap();
    let runs: Vec<Vec<&str>> = vec![
        vec!["plan", s(&f)],
        vec!["plan", s(&f), "--format", "json"],
        vec!["plan", s(&f), "--format", "csv"],
        vec!["query", "--db", s(&db)],
        vec!["query", "--db", s(&db), "--format", "json"],
        vec!["query", "--db", s(&db), "--format", "csv"],
        vec!["simulate", s(&job)],
        vec!["status", s(&f), "--db", s(&db)],
        vec!["--help"],
    ];
    for args in runs {
        let mut child = Command::new(env!("CARGO_BIN_EXE_jetcut"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            matches!(o.status.code(), Some(0) | Some(141)),
            "{args:?}: {}",
            text(&o)
        );
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
    }
}

// 4. Study-name length, refused up front.
#[test]
fn long_study_names_are_refused_before_anything_runs() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    for n in [65, 300, 10_000] {
        let name = "n".repeat(n);
        let f = d.path().join(format!("long{n}.json"));
        std::fs::write(&f, small(&name).to_string()).unwrap();
        for cmd in ["plan", "run"] {
            let mut args = vec![cmd, s(&f)];
            if cmd == "run" {
                args.extend(["--db", s(&db)]);
            }
            refused(&jetcut(&args), "at most 64 characters");
        }
        assert!(!db.exists());
    }
    let f = write_study(d.path(), "ok", &small(&"n".repeat(64)));
    assert!(jetcut(&["plan", s(&f)]).status.success());
}

fn config_of(db: &Path) -> Vec<(String, String, Option<f64>)> {
    let c = rusqlite::Connection::open(db).unwrap();
    let mut st = c
        .prepare("SELECT key, config_json, velocity_m_s FROM runs ORDER BY key")
        .unwrap();
    st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

// 5. A forced run rewrites the whole row; report and query warn about a damaged one.
#[test]
fn a_forced_run_rewrites_a_damaged_row_and_reports_warn_about_it() {
    let d = tempfile::tempdir().unwrap();
    let db = store_with(d.path(), "damage", false);
    let f = d.path().join("damage.json");
    let sound = config_of(&db);
    exec(
        &db,
        "UPDATE runs SET config_json = '{garbage', velocity_m_s = -1;",
    );
    let out = d.path().join("reports");
    let o = jetcut(&["report", "damage", "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("config_json cannot be read"), "{err}");
    let md = std::fs::read_to_string(out.join("damage/index.md")).unwrap();
    assert!(md.contains("config_json cannot be read"), "{md}");
    let o = jetcut(&["query", "--db", s(&db), "--columns", "key,config_json"]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not valid JSON"),
        "{}",
        text(&o)
    );
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--force", "--no-report"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(config_of(&db), sound);
}

// 6. Query filters: a small grammar, typed values, errors that name the filter.
#[test]
fn query_filters_parse_or_refuse() {
    let d = tempfile::tempdir().unwrap();
    let db = store_with(d.path(), "filters", false);
    let q = |extra: &[&str]| {
        let mut args = vec!["query", "--db", s(&db), "--format", "json"];
        args.extend_from_slice(extra);
        jetcut(&args)
    };
    for (bad, needle) in [
        ("velocity_m_s<>1", "velocity_m_s<>1"),
        ("==885", "==885"),
        ("velocity_m_s=abc", "not a finite number"),
        ("velocity_m_s>=inf", "not a finite number"),
        ("velocity_m_s", "expected one of"),
        ("velocity_m_s=", "no value"),
        ("status=finished", "not a status"),
        ("nosuch=1", "unknown column"),
        ("eos=tait2", "no run has eos = tait2"),
        ("velocity_m_s=886", "values: 300, 885"),
    ] {
        refused(&q(&["--filter", bad]), needle);
    }
    for (bad, needle) in [
        ("--columns", ","),
        ("--columns", " , "),
        ("--range", "eos=a..b"),
        ("--range", "velocity_m_s=.."),
        ("--study", "nosuch"),
    ] {
        let o = q(&[bad, needle]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("syntax error"), "{err}");
        assert!(err.contains(bad), "{err}");
    }
    let o = q(&["--study", "nosuch"]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("known: filters"),
        "{}",
        text(&o)
    );
    // What should match does.
    let rows = |o: &Output| common::success_json(o).as_array().unwrap().len();
    assert_eq!(rows(&q(&["--filter", "velocity_m_s >= 300"])), 2);
    assert_eq!(rows(&q(&["--filter", "velocity_m_s>300"])), 1);
    assert_eq!(rows(&q(&["--filter", "velocity_m_s!=300"])), 1);
    assert_eq!(rows(&q(&["--filter", "velocity_m_s=885"])), 1);
    assert_eq!(rows(&q(&["--filter", "status=done"])), 2);
    assert_eq!(rows(&q(&["--filter", "eos=linear"])), 2);
    assert_eq!(
        rows(&q(&["--study", "filters", "--range", "velocity_m_s=..500"])),
        1
    );
}

// Also seen: runaway jobs are refused before they run.
#[test]
fn jobs_that_would_run_for_ever_are_refused_by_their_estimate() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    let mut st = small("forever");
    st["base"]["end_time_us"] = json!(1e30);
    let f = write_study(d.path(), "forever", &st);
    refused(&jetcut(&["run", s(&f), "--db", s(&db)]), "core-hours");
    assert!(!db.exists());
    refused(
        &jetcut(&["submit", s(&f), "--slurm", "--dry-run", "--db", s(&db)]),
        "core-hours",
    );
    let o = jetcut(&["plan", s(&f)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("warning"),
        "{}",
        text(&o)
    );
    refused(
        &jetcut(&["run", s(&f), "--db", s(&db), "--max-core-hours", "0"]),
        "--max-core-hours",
    );
    let job = d.path().join("job.json");
    std::fs::write(&job, st["base"].to_string()).unwrap();
    refused(&jetcut(&["simulate", s(&job)]), "core-hours");
    // A snapshot interval far below the run's length.
    let mut st = small("snaps");
    st["base"]["output"] = json!({ "snapshot_interval_us": 1e-300 });
    let f = write_study(d.path(), "snaps", &st);
    refused(&jetcut(&["plan", s(&f)]), "output.snapshot_interval_us");
    // The cap can be raised: a cheap job under a tiny cap is refused, under the default runs.
    let f = write_study(d.path(), "cheap", &small("cheap"));
    refused(
        &jetcut(&["run", s(&f), "--db", s(&db), "--max-core-hours", "1e-9"]),
        "core-hours",
    );
}

// Also seen: a reader never sees a store without its schema.
#[test]
fn a_store_being_created_is_never_seen_without_its_schema() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "race", &small("race"));
    let mut seen = 0;
    for k in 0..10 {
        let db = d.path().join(format!("r{k}.sqlite"));
        let mut run = Command::new(env!("CARGO_BIN_EXE_jetcut"))
            .args(["run", s(&f), "--db", s(&db), "--no-report"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        while run.try_wait().unwrap().is_none() {
            if db.exists() {
                let o = jetcut(&["query", "--db", s(&db), "--format", "csv"]);
                let err = String::from_utf8_lossy(&o.stderr);
                assert!(!err.contains("no schema"), "{err}");
                assert!(o.status.success(), "{}", text(&o));
                seen += 1;
            }
        }
        assert!(run.wait().unwrap().success());
        // No private creation file is left beside the store.
        let left: Vec<String> = files(d.path())
            .into_iter()
            .filter(|n| n.contains(".new-"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
    assert!(seen > 0, "no query ran while a store was being written");
}

// The second probe's findings (the rest of each class).

/// A shard whose `studies` columns are in another order, or a view: names are checked and
/// copied by value, views refused.
#[test]
fn merge_copies_checked_values_whatever_the_shards_layout() {
    let d = tempfile::tempdir().unwrap();
    let shard = store_with(d.path(), "layout", true);
    exec(
        &shard,
        "ALTER TABLE studies RENAME TO old_studies;
         CREATE TABLE studies (description TEXT NOT NULL, name TEXT PRIMARY KEY, file TEXT NOT NULL,
           definition_json TEXT NOT NULL, updated_at TEXT NOT NULL);
         INSERT INTO studies SELECT '../../escape', name, file, definition_json, updated_at FROM old_studies;
         DROP TABLE old_studies;",
    );
    let target = d.path().join("main.sqlite");
    let o = jetcut(&["merge", s(&shard), "--db", s(&target)]);
    assert!(o.status.success(), "{}", text(&o));
    let c = rusqlite::Connection::open(&target).unwrap();
    let (name, description): (String, String) = c
        .query_row("SELECT name, description FROM studies", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    assert_eq!(
        (name.as_str(), description.as_str()),
        ("layout", "../../escape")
    );
    assert!(jetcut(&["query", "--db", s(&target)]).status.success());
    // A view instead of a table is refused before the store is created.
    let shard = store_with(&mkdir(d.path().join("v")), "view", true);
    exec(
        &shard,
        "ALTER TABLE studies RENAME TO t; CREATE VIEW studies AS SELECT * FROM t;",
    );
    let target = d.path().join("v/main.sqlite");
    refused(
        &jetcut(&["merge", s(&shard), "--db", s(&target)]),
        "plain tables",
    );
    assert!(!target.exists());
}

fn mkdir(p: PathBuf) -> PathBuf {
    std::fs::create_dir_all(&p).unwrap();
    p
}

#[test]
fn a_closed_stderr_never_aborts_a_command() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "quiet", &small("quiet"));
    let db = d.path().join("q.sqlite");
    let out = d.path().join("reports");
    for args in [
        vec!["run", s(&f), "--db", s(&db), "--out", s(&out)],
        vec!["plan", "/nonexistent.json"],
        vec!["query", "--db", s(&db)],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_jetcut"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stderr.take());
        let code = child.wait().unwrap().code();
        assert_ne!(code, Some(101), "{args:?}");
    }
    assert!(out.join("quiet/index.html").exists());
}

#[test]
fn refusals_of_the_second_probe() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "second", &small("second"));
    let db = d.path().join("a.sqlite");
    // Thread counts that would stall the machine.
    for t in ["100000", "18446744073709551615"] {
        refused(
            &jetcut(&["run", s(&f), "--db", s(&db), "--threads", t]),
            "--threads",
        );
    }
    assert!(!db.exists());
    // An area that overflows f64 is too large, not empty.
    let mut st = small("huge");
    st["base"]["scene"]["jet_on_block"]["block_width_mm"] = json!(1e160);
    st["base"]["scene"]["jet_on_block"]["block_depth_mm"] = json!(1e160);
    let h = write_study(d.path(), "huge", &st);
    let o = jetcut(&["plan", s(&h)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // A store this jetcut refuses is not changed by the refusal (no journal-mode switch).
    let newer = store_with(d.path(), "newer", true);
    exec(&newer, "PRAGMA user_version = 99;");
    let bytes = std::fs::read(&newer).unwrap();
    refused(&jetcut(&["run", s(&f), "--db", s(&newer)]), "newer");
    assert_eq!(std::fs::read(&newer).unwrap(), bytes);
    // plan --db of something that is not a store.
    let junk = d.path().join("junk.sqlite");
    std::fs::write(&junk, "x".repeat(200)).unwrap();
    refused(&jetcut(&["plan", s(&f), "--db", s(&junk)]), "--db");
    // report FILE applies the name rule to the file's name.
    let mut bad = small("x");
    bad["name"] = json!("../../x");
    let b = d.path().join("badname.json");
    std::fs::write(&b, bad.to_string()).unwrap();
    refused(
        &jetcut(&["report", s(&b), "--db", s(&newer)]),
        "field `name`",
    );
    // One damaged number costs its run a warning, not the report.
    let good = store_with(d.path(), "cells", false);
    exec(
        &good,
        "UPDATE runs SET cut_depth_mm = 'deep' WHERE velocity_m_s = 300;",
    );
    let report = |out: &str| {
        let o = jetcut(&[
            "report",
            "cells",
            "--db",
            s(&good),
            "--out",
            s(&d.path().join(out)),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(report("r").contains("cut_depth_mm is not a number"));
    // A scene this build cannot read is named too (its run leaves the comparisons).
    exec(
        &good,
        "UPDATE runs SET config_json = json_set(config_json, '$.scene', json('{\"nope\": {}}'))
         WHERE velocity_m_s != 300;",
    );
    let err = report("r2");
    assert!(err.contains("scene cannot be read by this build"), "{err}");
    // A run an older build computed (another physics version) is left out, and said so.
    exec(
        &good,
        "UPDATE runs SET physics_version = physics_version - 1 WHERE velocity_m_s = 300;",
    );
    let err = report("r3");
    assert!(
        err.contains("1 run stored for this study by another build (physics version")
            && err.contains("is left out"),
        "{err}"
    );
    let md = std::fs::read_to_string(d.path().join("r3/cells/index.md")).unwrap();
    assert!(md.contains("by another build"), "{md}");
    assert!(!md.contains("| 300 |"), "{md}");
    // Query: ranges with three dots or upside down; != keeps empty cells.
    let q = |extra: &[&str]| {
        let mut args = vec!["query", "--db", s(&good), "--format", "json"];
        args.extend_from_slice(extra);
        jetcut(&args)
    };
    refused(&q(&["--range", "velocity_m_s=300...900"]), "two dots");
    refused(&q(&["--range", "velocity_m_s=885..300"]), "above HIGH");
    let n = common::success_json(&q(&["--filter", "error!=x"]));
    assert_eq!(n.as_array().unwrap().len(), 2);
}

#[test]
fn an_edited_manifest_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "man", &small("man"));
    let results = d.path().join("results");
    let db = d.path().join("m.sqlite");
    let submit = || dry_submit(&f, &results, &db, &[]);
    assert!(submit().status.success());
    let m = results.join("manifest.json");
    let sound: Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    for edit in [
        json!({ "first_task": 18446744073709551615u64 }),
        json!({ "tasks": [["../../../etc/passwd"]] }),
        json!({ "submissions": [{ "array_job_id": "12", "offset": 0, "count": 99 }] }),
    ] {
        let mut v = sound.clone();
        for (k, x) in edit.as_object().unwrap() {
            v["rounds"][0][k] = x.clone();
        }
        std::fs::write(&m, v.to_string()).unwrap();
        refused(&submit(), "manifest");
    }
}

#[test]
fn links_do_not_hide_a_store_or_a_results_folder() {
    let d = tempfile::tempdir().unwrap();
    let db = store_with(d.path(), "links", false);
    let f = d.path().join("links.json");
    let hard = d.path().join("hard.sqlite");
    std::fs::hard_link(&db, &hard).unwrap();
    refused(&jetcut(&["merge", s(&hard), "--db", s(&db)]), "into itself");
    // A results folder that is a link to a path the script cannot hold: nothing is created
    // in the link's target.
    let target = mkdir(d.path().join("bad place"));
    let link = d.path().join("results");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    refused(&dry_submit(&f, &link, &db, &[]), "--results");
    assert_eq!(std::fs::read_dir(&target).unwrap().count(), 0);
}

// The third probe's findings.

#[test]
fn shards_with_missing_columns_wrong_types_or_bad_keys_are_refused() {
    let d = tempfile::tempdir().unwrap();
    for (k, damage) in [
        "ALTER TABLE runs DROP COLUMN result_json;",
        "ALTER TABLE history DROP COLUMN kinetic_j_m;",
        "UPDATE runs SET eos = x'00ff' WHERE velocity_m_s = 300;",
        "UPDATE probe_samples SET t_us = 'soon';",
        "UPDATE runs SET key = 'ab' WHERE velocity_m_s = 300;",
        "UPDATE runs SET key = '../../../../tmp/evil' WHERE velocity_m_s = 300;",
        "PRAGMA user_version = 0;",
    ]
    .iter()
    .enumerate()
    {
        let sub = mkdir(d.path().join(format!("c{k}")));
        let shard = store_with(&sub, "cols", true);
        exec(&shard, damage);
        let target = sub.join("main.sqlite");
        let o = jetcut(&["merge", s(&shard), "--db", s(&target)]);
        assert_eq!(o.status.code(), Some(2), "{damage}: {}", text(&o));
        assert!(!target.exists(), "{damage}");
    }
}

/// A shard an older jetcut wrote (schema version 2: no `boundary_damage` column) is brought to
/// this schema and merged, its runs kept with the new metric not measured; a report reads such
/// a store as it is (read-only, not migrated).
#[test]
fn an_older_jetcuts_shard_is_upgraded_and_merged_and_its_store_reported() {
    let d = tempfile::tempdir().unwrap();
    let shard = store_with(d.path(), "old", true);
    exec(
        &shard,
        "ALTER TABLE runs DROP COLUMN boundary_damage; \
         ALTER TABLE runs DROP COLUMN damage_depth_mm; PRAGMA user_version = 2;",
    );
    let out = d.path().join("reports");
    let o = jetcut(&["report", "old", "--db", s(&shard), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let version = |db: &Path| -> i64 {
        rusqlite::Connection::open(db)
            .unwrap()
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .unwrap()
    };
    assert_eq!(version(&shard), 2, "a report changed the store");
    let target = d.path().join("main.sqlite");
    let o = jetcut(&["merge", s(&shard), "--db", s(&target)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("older jetcut"), "{}", text(&o));
    let c = rusqlite::Connection::open(&target).unwrap();
    let (n, measured): (i64, i64) = c
        .query_row(
            "SELECT count(*), count(boundary_damage) FROM runs",
            [],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .unwrap();
    assert!(
        n > 0 && measured == 0,
        "{n} runs, {measured} with boundary_damage"
    );
}

#[test]
fn special_store_names_are_plain_files_and_reports_skip_what_they_cannot_name() {
    let d = tempfile::tempdir().unwrap();
    let f = write_study(d.path(), "special", &small("special"));
    for name in [":memory:", "file:u.sqlite", "file:v.sqlite?mode=memory"] {
        let o = Command::new(env!("CARGO_BIN_EXE_jetcut"))
            .current_dir(d.path())
            .args(["run", s(&f), "--db", name, "--no-report"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
        let rows = common::stored_results(&d.path().join(name));
        assert_eq!(
            rows.len(),
            2,
            "{name}: the results are in the file of that name"
        );
    }
    assert!(!d.path().join("u.sqlite").exists());
    // A FIFO is not a store (reading one would wait for ever).
    let fifo = d.path().join("fifo.sqlite");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    refused(&jetcut(&["query", "--db", s(&fifo)]), "not a regular file");
    // A run row with a key jetcut never writes: left out with a warning, no panic.
    let db = store_with(d.path(), "keys", false);
    exec(&db, "UPDATE runs SET key = 'ab' WHERE velocity_m_s = 300; UPDATE study_runs SET key = 'ab' WHERE key NOT IN (SELECT key FROM runs);");
    let out = d.path().join("r");
    let o = jetcut(&["report", "keys", "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a job key"));
    // A link in place of the study's report folder is not followed.
    let victim = mkdir(d.path().join("victim"));
    let out = mkdir(d.path().join("out"));
    std::os::unix::fs::symlink(&victim, out.join("keys")).unwrap();
    let o = jetcut(&["report", "keys", "--db", s(&db), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(std::fs::read_dir(&victim).unwrap().count(), 0);
}
