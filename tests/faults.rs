//! Faults: `kill -9` at random moments with resume, and two runs on one store at once.

mod common;

use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jetcut"))
}

/// 12 small jobs of ≈0.1 s each (12 µs on the coarse block: at 4 µs, without wall particles
/// since the walls absorb, a job took ≈40 ms and the process start-up so large a part of the
/// run that in one CI run none of the 12 kills landed inside a job).
fn study() -> Value {
    common::coarse_study(
        "faults",
        12.0,
        json!({ "velocity_m_s": [100, 200, 300, 400, 500, 600], "eos": ["linear", "tait"] }),
    )
}

/// `jetcut run` of the study into `db` on one thread, without the report.
fn run_cmd(f: &Path, db: &Path) -> Command {
    let mut c = bin();
    c.args([
        "run",
        f.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--threads",
        "1",
        "--no-report",
    ]);
    c
}

fn run_to_end(f: &Path, db: &Path, threads: &str) -> std::process::Output {
    bin()
        .args([
            "run",
            f.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--threads",
            threads,
            "--no-report",
        ])
        .output()
        .unwrap()
}

/// Everything a result consists of except wall-clock figures, per key.
#[test]
fn kill_minus_nine_at_random_moments_then_resume() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.json");
    std::fs::write(&f, study().to_string()).unwrap();
    let reference = d.path().join("reference.sqlite");
    let t0 = std::time::Instant::now();
    assert!(run_to_end(&f, &reference, "1").status.success());
    let full_ms = t0.elapsed().as_millis() as u64;
    let expected = common::stored_results(&reference);
    assert_eq!(expected.len(), 12);

    let db = d.path().join("killed.sqlite");
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut finished: BTreeMap<String, String> = BTreeMap::new();
    let trials = 12;
    let mut interrupted = 0;
    for trial in 0..trials {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        // Kill somewhere within the first quarter of an uninterrupted run: each trial then
        // finishes ~1.5 jobs, so most of the 12 trials still find work to interrupt.
        let delay = 20 + (seed >> 33) % (full_ms / 4).max(50);
        let mut child = run_cmd(&f, &db)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        // Jobs finished before a kill are never run again.
        let c = rusqlite::Connection::open(&db).unwrap();
        let ok: String = c
            .query_row("PRAGMA integrity_check", [], |r| r.get(0))
            .unwrap();
        assert_eq!(ok, "ok", "trial {trial}");
        let mut st = c
            .prepare("SELECT key, finished_at FROM runs WHERE status = 'done'")
            .unwrap();
        let done: Vec<(String, String)> = st
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
            .unwrap()
            .map(|x| x.unwrap())
            .collect();
        let running: i64 = c
            .query_row(
                "SELECT count(*) FROM runs WHERE status = 'running'",
                [],
                |r| r.get(0),
            )
            .unwrap();
        interrupted += (running > 0) as usize;
        for (k, at) in done {
            if let Some(prev) = finished.insert(k.clone(), at.clone()) {
                assert_eq!(prev, at, "trial {trial}: job {k} was run again");
            }
        }
    }
    let last = run_to_end(&f, &db, "1");
    assert!(
        last.status.success(),
        "{}",
        String::from_utf8_lossy(&last.stderr)
    );
    let c = rusqlite::Connection::open(&db).unwrap();
    let ok: String = c
        .query_row("PRAGMA integrity_check", [], |r| r.get(0))
        .unwrap();
    assert_eq!(ok, "ok");
    let links: i64 = c
        .query_row("SELECT count(*) FROM study_runs", [], |r| r.get(0))
        .unwrap();
    assert_eq!(links, 12, "each job once in the study");
    let got = common::stored_results(&db);
    assert_eq!(got.len(), 12);
    for (k, v) in &expected {
        assert_eq!(
            got.get(k),
            Some(v),
            "job {k} differs from the uninterrupted run"
        );
    }
    assert!(interrupted > 0, "no kill landed inside a running job");
    eprintln!(
        "{trials} kills (uninterrupted run {full_ms} ms), {interrupted} inside a running job; {} of 12 jobs done before the final resume",
        finished.len()
    );
}

#[test]
fn two_runs_on_one_store_share_the_work() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.json");
    std::fs::write(&f, study().to_string()).unwrap();
    let db = d.path().join("shared.sqlite");
    let spawn = || {
        run_cmd(&f, &db)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (oa, ob) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let (ea, eb) = (
        String::from_utf8_lossy(&oa.stderr),
        String::from_utf8_lossy(&ob.stderr),
    );
    assert!(oa.status.success(), "{ea}");
    assert!(ob.status.success(), "{eb}");
    for e in [&ea, &eb] {
        assert!(!e.contains("locked"), "{e}");
    }
    let done_lines = |e: &str| -> Vec<String> {
        e.lines()
            .filter_map(|l| l.trim().strip_prefix("done "))
            .map(|l| l[..12].to_string())
            .collect()
    };
    let (da, db_) = (done_lines(&ea), done_lines(&eb));
    let all: BTreeSet<String> = da.iter().chain(&db_).cloned().collect();
    assert_eq!(all.len(), 12, "every job done: {da:?} {db_:?}");
    assert_eq!(da.len() + db_.len(), 12, "no job ran twice: {da:?} {db_:?}");
    let rows = common::stored_results(&db);
    assert!(rows.values().all(|v| v[0] == "Text(\"done\")"), "{rows:?}");
}

/// A small tmpfs of our own, unmounted on drop. `None` where mounting is not permitted.
struct Tmpfs(std::path::PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        ok.then(|| Tmpfs(dir.to_path_buf()))
    }
    fn remount(&self, options: &str) {
        let s = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(s.success(), "remount {options}");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn integrity(db: &Path) -> String {
    let c = rusqlite::Connection::open_with_flags(db, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .unwrap();
    c.query_row("PRAGMA integrity_check", [], |r| r.get(0))
        .unwrap()
}

fn file_bytes(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

#[test]
#[ignore = "needs root (mounts a small tmpfs); .ci/run runs it"]
fn a_full_disk_and_a_read_only_store_fail_cleanly() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.json");
    std::fs::write(&f, study().to_string()).unwrap();
    let reference = d.path().join("reference.sqlite");
    assert!(run_to_end(&f, &reference, "1").status.success());
    let expected = common::stored_results(&reference);
    // The 12 jobs need ≈1.8 MB; 800 kB holds a few of them.
    let Some(fs) = Tmpfs::mount(&d.path().join("small_disk"), "800k") else {
        panic!("this test mounts a tmpfs, which needs root (.ci/run runs it as root)");
    };
    let db = fs.0.join("store.sqlite");
    let o = run_to_end(&f, &db, "1");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("disk is full") && err.contains("free space"),
        "{err}"
    );
    assert_eq!(integrity(&db), "ok");
    let partial = common::stored_results(&db);
    let done: Vec<_> = partial
        .iter()
        .filter(|(_, v)| v[0] == "Text(\"done\")")
        .collect();
    assert!(!done.is_empty() && done.len() < 12, "{} done", done.len());
    for (k, v) in &done {
        assert_eq!(
            Some(*v),
            expected.get(*k),
            "{k} stored before the disk filled"
        );
    }
    eprintln!("disk full after {} of 12 jobs", done.len());

    // Space again: the run resumes and ends equal to the reference, bit for bit.
    fs.remount("size=8m");
    let o = run_to_end(&f, &db, "1");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(integrity(&db), "ok");
    assert_eq!(common::stored_results(&db), expected);

    // Read-only: writing fails with a clear error and changes no byte; reading still works.
    fs.remount("ro");
    let before = file_bytes(&fs.0);
    let mut c = run_cmd(&f, &db);
    let o = c.arg("--force").output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // SQLite says "readonly" or, when it cannot create the -shm file, "unable to open".
    assert!(
        err.contains("store.sqlite") && err.contains("read-only"),
        "{err}"
    );
    let q = bin()
        .args(["query", "--db", db.to_str().unwrap(), "--columns", "status"])
        .output()
        .unwrap();
    assert!(q.status.success(), "{}", String::from_utf8_lossy(&q.stderr));
    let listed = String::from_utf8_lossy(&q.stdout);
    assert_eq!(
        listed.lines().filter(|l| l.trim() == "done").count(),
        12,
        "{listed}"
    );
    assert_eq!(
        file_bytes(&fs.0),
        before,
        "the read-only store's bytes changed"
    );
}
