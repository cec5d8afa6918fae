//! The result store: one SQLite file (WAL mode), schema in `migrations/*.sql` applied on open.
//!
//! Lifecycle of a run row: `queued` → `running` (pid, host, start time) → `done` / `failed` /
//! `unstable`. A finished job is written in one transaction with its history, probe samples
//! and final state. Only one connection writes (the job pool's writer thread).

use crate::engine::job::JobResult;
use crate::engine::metric_registry::{MetricKind, METRICS};
use rusqlite::{params, Connection, OpenFlags, OptionalExtension, TransactionBehavior};
mod merge;
pub mod status;
pub use merge::MergeReport;
use rusqlite_migration::{Migrations, M};
pub use status::Status;
use std::path::{Path, PathBuf};

/// Why the store cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    Open { path: String, message: String },
    #[error("{path}: {source}{hint}", hint = hint(source))]
    Sql {
        path: String,
        #[source]
        source: rusqlite::Error,
    },
}

/// What the user can do about the SQLite errors a long study meets in the field.
fn hint(e: &rusqlite::Error) -> &'static str {
    match e.sqlite_error_code() {
        Some(rusqlite::ErrorCode::DiskFull) => {
            " (free space on the store's disk and run again: finished jobs are kept, the \
             unfinished ones re-run)"
        }
        Some(rusqlite::ErrorCode::ReadOnly) => {
            " (the store is read-only: `query` and `report` still read it; run into a \
             writable store with --db)"
        }
        Some(rusqlite::ErrorCode::CannotOpen) => {
            " (is the store's folder missing or read-only? `query` and `report` still read an \
             existing store on read-only media)"
        }
        _ => "",
    }
}

/// Percent-encode what a SQLite URI path cannot hold literally.
fn uri_escape(path: &str) -> String {
    path.chars()
        .map(|c| match c {
            '%' | '?' | '#' => format!("%{:02X}", c as u32),
            c => c.to_string(),
        })
        .collect()
}

/// A shard that passed [`Store::check_shard`].
#[derive(Debug, Clone)]
pub struct CheckedShard(PathBuf);

impl CheckedShard {
    pub fn path(&self) -> &Path {
        &self.0
    }
}

/// Number of migrations (the schema's `user_version` once applied).
pub const SCHEMA_VERSION: i64 = 4;

/// Run one write transaction again while SQLite answers BUSY beyond the busy timeout (a long
/// merge holding the write lock of a shared store), waiting 50 ms, 100 ms, … up to 5 s
/// between attempts, for at most 10 minutes in all. Each attempt is a whole
/// IMMEDIATE transaction, rolled back on error, so a retry never applies half of one.
fn retry_busy<T>(mut attempt: impl FnMut() -> Result<T, StoreError>) -> Result<T, StoreError> {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(600);
    let mut wait = std::time::Duration::from_millis(50);
    loop {
        match attempt() {
            Err(StoreError::Sql { source, .. })
                if source.sqlite_error_code() == Some(rusqlite::ErrorCode::DatabaseBusy)
                    && std::time::Instant::now() + wait < deadline =>
            {
                std::thread::sleep(wait);
                wait = (wait * 2).min(std::time::Duration::from_secs(5));
            }
            r => return r,
        }
    }
}

/// Maps SQLite errors to [`StoreError::Sql`] naming the store's file.
fn sql_err(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError {
    let path = path.display().to_string();
    move |e| StoreError::Sql {
        path: path.clone(),
        source: e,
    }
}

/// Refuse a store written by a newer jetcut (its schema is ahead of this binary's).
fn check_version(conn: &Connection, path: &str) -> Result<(), StoreError> {
    let version: i64 = conn
        .pragma_query_value(None, "user_version", |r| r.get(0))
        .map_err(|e| StoreError::Sql {
            path: path.to_string(),
            source: e,
        })?;
    if version > SCHEMA_VERSION {
        return Err(StoreError::Open {
            path: path.to_string(),
            message: format!(
                "store schema version {version} is newer than this jetcut's ({SCHEMA_VERSION}): use a newer jetcut"
            ),
        });
    }
    Ok(())
}

/// The migrations, embedded at compile time (`include_str!` makes Cargo track the files).
fn migrations() -> Migrations<'static> {
    Migrations::new(vec![
        M::up(include_str!("../../migrations/0001_init.sql")),
        M::up(include_str!("../../migrations/0002_slurm_provenance.sql")),
        M::up(include_str!("../../migrations/0003_boundary_damage.sql")),
        M::up(include_str!("../../migrations/0004_damage_depth.sql")),
    ])
}

/// Where and by whom a run happens.
#[derive(Debug, Clone)]
pub struct Provenance {
    pub jetcut_version: String,
    pub git_revision: String,
    pub host: String,
    pub pid: u32,
    pub threads: usize,
    /// SLURM array job and jetcut task index, when run as an array task (`SLURM_ARRAY_JOB_ID`,
    /// `JETCUT_TASK` set by the generated script).
    pub slurm_job_id: Option<String>,
    pub slurm_task_id: Option<i64>,
    /// This process is the store's only writer (a SLURM task's own shard): a `running` row
    /// is left over from an earlier, killed attempt and is run again whatever its host.
    pub sole_writer: bool,
}

impl Provenance {
    pub fn here(threads: usize) -> Provenance {
        let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        Provenance {
            jetcut_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: env!("JETCUT_GIT_REVISION").to_string(),
            host: hostname(),
            pid: std::process::id(),
            threads,
            slurm_job_id: env("SLURM_ARRAY_JOB_ID").or_else(|| env("SLURM_JOB_ID")),
            slurm_task_id: env("JETCUT_TASK").and_then(|v| v.parse().ok()),
            sole_writer: false,
        }
    }
}

/// The machine's host name (Linux `/proc`, then `$HOSTNAME`).
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` is alive on this machine.
pub fn pid_alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The run figures a finished job stores beside its metrics, compared by merge (wall time
/// and `result_json`, which holds timings, are not).
pub(crate) const FIGURE_COLUMNS: [&str; 6] = [
    "particles",
    "steps",
    "pair_evaluations",
    "mass_drift_rel",
    "momentum_drift_rel",
    "energy_growth_rel",
];

/// Every column a finished job writes (and a failed one clears): the metrics
/// ([`METRICS`]), the run figures, the wall time and `result_json`, in this order.
fn result_columns() -> impl Iterator<Item = &'static str> {
    let figures = [
        "particles",
        "steps",
        "pair_evaluations",
        "wall_time_s",
        "mass_drift_rel",
        "momentum_drift_rel",
        "energy_growth_rel",
        "result_json",
    ];
    METRICS.iter().map(|d| d.name).chain(figures)
}

/// What a stored state means for a process about to run the job.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Run,
    /// `running`, but its process is gone (same host, dead pid): run it again.
    Stale,
    /// It has a result with this status; left alone.
    Has(Status),
    /// Another live process holds it.
    Busy(String),
}

/// The one rule for whether to run a stored job: queued → run; done → only with `force`;
/// failed/unstable → with `force` or `retry_failed`; running → when it is this process, its
/// process is gone, or with `force`.
pub fn verdict(s: &RunState, who: &Provenance, force: bool, retry_failed: bool) -> Verdict {
    match s.status {
        Status::Done if !force => Verdict::Has(s.status),
        Status::Failed | Status::Unstable if !(force || retry_failed) => Verdict::Has(s.status),
        Status::Running if !force => {
            let same_host = s.host.as_deref() == Some(who.host.as_str());
            if who.sole_writer {
                Verdict::Stale
            } else if same_host && s.pid == Some(who.pid) {
                Verdict::Run
            } else if same_host && !s.pid.is_some_and(pid_alive) {
                Verdict::Stale
            } else {
                Verdict::Busy(format!(
                    "running in pid {} on {}",
                    s.pid.map_or_else(|| "?".into(), |p| p.to_string()),
                    s.host.clone().unwrap_or_else(|| "?".into())
                ))
            }
        }
        _ => Verdict::Run,
    }
}

fn read_state(conn: &Connection, key: &str) -> rusqlite::Result<Option<RunState>> {
    conn.query_row(
        "SELECT status, pid, host FROM runs WHERE key = ?1",
        [key],
        |r| {
            Ok(RunState {
                status: r.get(0)?,
                pid: r.get(1)?,
                host: r.get(2)?,
            })
        },
    )
    .optional()
}

/// The answer to a claim.
#[derive(Debug, Clone, PartialEq)]
pub enum Claim {
    /// This process runs it now.
    Mine,
    /// It already has a result (another process finished it meanwhile).
    Done,
    /// Another live process holds it.
    Busy(String),
}

/// Status of a stored run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunState {
    pub status: Status,
    pub pid: Option<u32>,
    pub host: Option<String>,
}

/// The typed columns of a run that users filter on.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub scene: &'static str,
    pub velocity_m_s: Option<f64>,
    pub rock_dx_mm: Option<f64>,
    pub water_dx_mm: Option<f64>,
    pub eos: Option<String>,
    pub coupling: String,
    pub failure: Option<String>,
    pub kernel: String,
    pub cfl: f64,
    pub end_time_us: f64,
}

/// A job as the store records it when queued.
#[derive(Debug, Clone)]
pub struct QueuedJob<'a> {
    pub key: &'a str,
    pub label: &'a str,
    pub params_json: String,
    pub config_json: &'a str,
    pub columns: &'a Columns,
}

pub struct Store {
    conn: Connection,
    path: PathBuf,
}

/// SQLite journal mode of a store opened for writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Journal {
    /// Write-ahead log: readers never wait for the writer (the default; one machine).
    Wal,
    /// Rollback journal: for a store with one writer on a network filesystem (a SLURM task's
    /// shard read from the login node), where WAL's shared-memory index is not shared
    /// between hosts.
    Delete,
}

const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

fn set_journal(conn: &Connection, journal: Journal) -> rusqlite::Result<()> {
    conn.pragma_update(
        None,
        "journal_mode",
        match journal {
            Journal::Wal => "WAL",
            Journal::Delete => "DELETE",
        },
    )
}

/// Create a new store so that it never exists without its schema: the schema is built in a
/// private file beside it, which is then hard-linked to `path` (a link fails if `path`
/// appeared meanwhile: another process created it first, and its store is used). A reader
/// opening `path` at any moment finds no file or a complete, migrated store, and two
/// processes creating one store never race on its schema or journal mode. Where the
/// filesystem has no hard links, nothing is linked and the caller creates the store in place.
fn create_atomically(path: &Path, journal: Journal) -> Result<(), StoreError> {
    let p = path.display().to_string();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "store".into());
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let tmp = path.with_file_name(format!(".{name}.new-{}-{nanos}", std::process::id()));
    let remove_tmp = || {
        for suffix in ["", "-wal", "-shm", "-journal"] {
            let mut f = tmp.clone().into_os_string();
            f.push(suffix);
            let _ = std::fs::remove_file(f);
        }
    };
    let sql = |e| StoreError::Sql {
        path: p.clone(),
        source: e,
    };
    let built = (|| -> Result<(), StoreError> {
        let mut conn = Connection::open(&tmp).map_err(sql)?;
        set_journal(&conn, journal).map_err(sql)?;
        migrations()
            .to_latest(&mut conn)
            .map_err(|e| StoreError::Open {
                path: p.clone(),
                message: format!("cannot apply the schema migrations: {e}"),
            })?;
        conn.close().map_err(|(_, e)| sql(e))
    })();
    if let Err(e) = built {
        remove_tmp();
        return Err(e);
    }
    // A link that fails because the store appeared meanwhile leaves the other creator's store.
    // Without hard links (some network or FUSE filesystems) nothing is linked and the caller
    // creates the store in place, where its migration retry loop handles a concurrent
    // creator. Never a rename: it would silently replace a store created meanwhile.
    let _ = std::fs::hard_link(&tmp, path);
    remove_tmp();
    Ok(())
}

/// The store's path as SQLite must see it: absolute, so that it is always a file name
/// (`:memory:` or `file:x?mode=memory` given as --db would otherwise be read as an in-memory
/// store or a URI), and refused where something other than a regular file is there (a FIFO
/// would block the open for ever).
fn file_path(path: &Path) -> Result<PathBuf, StoreError> {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    if abs.exists() && !abs.is_file() {
        return Err(StoreError::Open {
            path: path.display().to_string(),
            message: "not a regular file".into(),
        });
    }
    Ok(abs)
}

/// A double-quoted name is an identifier, never a string: with SQLite's default, a quoted
/// column a table lacks silently reads as its own name as text.
fn strict_identifiers(conn: &Connection) -> rusqlite::Result<()> {
    use rusqlite::config::DbConfig;
    conn.set_db_config(DbConfig::SQLITE_DBCONFIG_DQS_DML, false)?;
    conn.set_db_config(DbConfig::SQLITE_DBCONFIG_DQS_DDL, false)?;
    Ok(())
}

/// The tables of a store.
const TABLES: [&str; 6] = [
    "runs",
    "studies",
    "study_runs",
    "history",
    "probe_samples",
    "final_states",
];

/// A column: name and declared SQL type.
type Column = (String, String);

/// The columns (name, declared type) of each table of this binary's schema, from the
/// migrations applied to an empty in-memory database.
fn reference_schema() -> Result<Vec<(String, Vec<Column>)>, String> {
    let mut mem = Connection::open_in_memory().map_err(|e| e.to_string())?;
    migrations()
        .to_latest(&mut mem)
        .map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for t in TABLES {
        let cols = mem
            .prepare(&format!("SELECT name, type FROM pragma_table_info('{t}')"))
            .and_then(|mut st| st.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())
            .map_err(|e| e.to_string())?;
        out.push((t.to_string(), cols));
    }
    Ok(out)
}

/// Refuse a store holding a study name that breaks [`crate::names::check_stored_study_name`]:
/// no jetcut writes such a row (a hand edit, or a shard merged by other means), and its name
/// could make a report path leave `--out`.
fn check_names(conn: &Connection, path: &str) -> Result<(), StoreError> {
    let sql = |e| StoreError::Sql {
        path: path.to_string(),
        source: e,
    };
    let mut st = conn.prepare("SELECT name FROM studies").map_err(sql)?;
    let names: Vec<String> = st
        .query_map([], |r| r.get(0))
        .map_err(sql)?
        .collect::<Result<_, _>>()
        .map_err(sql)?;
    for n in names {
        if let Err(e) = crate::names::check_stored_study_name(&n) {
            return Err(StoreError::Open {
                path: path.to_string(),
                message: format!(
                    "holds a study row whose name is not valid ({e}); jetcut never writes one, so \
                     the store was edited or merged by other means: rename or delete that row \
                     of `studies` and `study_runs` with sqlite3"
                ),
            });
        }
    }
    Ok(())
}

impl Store {
    /// Open (creating if needed) and migrate the store for writing.
    pub fn open(path: &Path) -> Result<Store, StoreError> {
        Store::open_with(path, Journal::Wal)
    }

    /// Open for writing with the given journal mode.
    pub fn open_with(path: &Path, journal: Journal) -> Result<Store, StoreError> {
        let p = path.display().to_string();
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() && !dir.exists() {
                return Err(StoreError::Open {
                    path: p,
                    message: format!("folder {} does not exist", dir.display()),
                });
            }
        }
        let abs = file_path(path)?;
        let path = abs.as_path();
        if !path.exists() {
            create_atomically(path, journal)?;
        }
        let mut conn = Connection::open(path).map_err(|e| StoreError::Sql {
            path: p.clone(),
            source: e,
        })?;
        let sql = |e| StoreError::Sql {
            path: p.clone(),
            source: e,
        };
        strict_identifiers(&conn).map_err(&sql)?;
        conn.busy_timeout(std::time::Duration::from_secs(30))
            .map_err(&sql)?;
        // Refused before anything is changed (the journal mode is written to the file).
        check_version(&conn, &p)?;
        let version: i64 = conn
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .map_err(&sql)?;
        if version >= 1 {
            check_names(&conn, &p)?;
        }
        set_journal(&conn, journal).map_err(&sql)?;
        conn.pragma_update(None, "foreign_keys", "ON")
            .map_err(&sql)?;
        // Two processes opening a new store at once race to create the schema: the loser's
        // migration fails on tables that now exist; it then finds the schema current.
        let mut attempt = 0;
        loop {
            match migrations().to_latest(&mut conn) {
                Ok(()) => break,
                Err(e) => {
                    attempt += 1;
                    std::thread::sleep(std::time::Duration::from_millis(50));
                    let version: i64 = conn
                        .pragma_query_value(None, "user_version", |r| r.get(0))
                        .unwrap_or(0);
                    if version == SCHEMA_VERSION {
                        break;
                    }
                    if attempt >= 5 {
                        return Err(StoreError::Open {
                            path: p.clone(),
                            message: format!("cannot apply the schema migrations: {e}"),
                        });
                    }
                }
            }
        }
        Ok(Store {
            conn,
            path: PathBuf::from(&p),
        })
    }

    /// Open an existing store read-only (queries and reports). A WAL store on read-only
    /// media whose `-shm` file is gone cannot be opened the normal way (SQLite needs to create
    /// it); there the file is opened as `immutable`, which is right because nothing can write it.
    pub fn open_read_only(path: &Path) -> Result<Connection, StoreError> {
        let p = path.display().to_string();
        let abs = file_path(path)?;
        let path = abs.as_path();
        if !path.exists() {
            return Err(StoreError::Open {
                path: p,
                message: "no store here (run a study first, or pass --db)".into(),
            });
        }
        let sql = sql_err(path);
        let open = |immutable: bool| -> rusqlite::Result<(Connection, i64)> {
            let flags = OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX;
            let conn = if immutable {
                let abs = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
                let uri = format!("file:{}?immutable=1", uri_escape(&abs.to_string_lossy()));
                Connection::open_with_flags(uri, flags | OpenFlags::SQLITE_OPEN_URI)?
            } else {
                Connection::open_with_flags(path, flags)?
            };
            conn.busy_timeout(std::time::Duration::from_secs(30))?;
            strict_identifiers(&conn)?;
            let version = conn.pragma_query_value(None, "user_version", |r| r.get(0))?;
            Ok((conn, version))
        };
        let (conn, version) = match open(false) {
            Ok(c) => c,
            Err(e) if e.sqlite_error_code() == Some(rusqlite::ErrorCode::CannotOpen) => {
                open(true).map_err(|_| sql(e))?
            }
            Err(e) => return Err(sql(e)),
        };
        if version < 1 {
            return Err(StoreError::Open {
                path: p,
                message: "not a jetcut store (no schema)".into(),
            });
        }
        check_version(&conn, &p)?;
        check_names(&conn, &p)?;
        Ok(conn)
    }

    /// Bring a shard an older jetcut wrote (schema version 2 ≤ v < this one's) to this
    /// schema by applying the missing migrations, which only add columns (their values
    /// read as not measured); nothing stored changes. Returns the version it had when it
    /// was upgraded, None when it needed nothing (or is no store this can upgrade: the check
    /// that follows refuses those).
    pub fn upgrade_shard(path: &Path) -> Result<Option<i64>, StoreError> {
        let version: i64 = match Store::open_read_only(path) {
            Ok(ro) => ro
                .pragma_query_value(None, "user_version", |r| r.get(0))
                .map_err(sql_err(path))?,
            Err(_) => return Ok(None),
        };
        if !(2..SCHEMA_VERSION).contains(&version) {
            return Ok(None);
        }
        // A shard is written with a rollback journal (it may sit on a network filesystem).
        Store::open_with(path, Journal::Delete)?;
        Ok(Some(version))
    }

    /// Check that `path` is a store this jetcut can merge: a jetcut store (read-only open:
    /// schema present, names valid) of exactly this binary's schema version, its tables plain
    /// tables with every column of this schema, each value of its declared type, every job
    /// key as jetcut writes it. Nothing is written, to it or anywhere. The answer is what
    /// [`Store::merge_shard`] takes, so a shard is checked once and never merged unchecked.
    pub fn check_shard(path: &Path) -> Result<CheckedShard, StoreError> {
        let ro = Store::open_read_only(path)?;
        let version: i64 = ro
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .map_err(sql_err(path))?;
        if version != SCHEMA_VERSION {
            return Err(StoreError::Open {
                path: path.display().to_string(),
                message: format!(
                    "shard schema version {version}, this jetcut's is {SCHEMA_VERSION}: merge with a jetcut of its version or newer"
                ),
            });
        }
        // Real tables, not views (a view's rows can change between two reads of it).
        let list = TABLES.map(|t| format!("'{t}'")).join(", ");
        let tables: Vec<(String, String)> = ro
            .prepare(&format!(
                "SELECT name, type FROM sqlite_schema WHERE name IN ({list})"
            ))
            .and_then(|mut st| st.query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())
            .map_err(sql_err(path))?;
        let refuse = |message: String| StoreError::Open {
            path: path.display().to_string(),
            message,
        };
        if tables.len() != TABLES.len() || tables.iter().any(|(_, t)| t != "table") {
            return Err(refuse(
                "not a jetcut store: its six tables are missing or not plain tables".into(),
            ));
        }
        // Every column of this schema, each value of the type the schema declares (SQLite
        // itself stores any value in any column): one pass over each table.
        let reference = reference_schema().map_err(refuse)?;
        for (t, cols) in &reference {
            let have: Vec<String> = ro
                .prepare(&format!("SELECT name FROM pragma_table_info('{t}')"))
                .and_then(|mut st| st.query_map([], |r| r.get(0))?.collect())
                .map_err(sql_err(path))?;
            if let Some((c, _)) = cols.iter().find(|(c, _)| !have.contains(c)) {
                return Err(refuse(format!(
                    "table {t} has no column {c}: not a shard of this jetcut"
                )));
            }
            let wrong = |c: &str, ty: &str| {
                let allowed = match ty.to_ascii_uppercase().as_str() {
                    "REAL" => "'real', 'integer', 'null'",
                    "INTEGER" => "'integer', 'null'",
                    _ => "'text', 'null'",
                };
                format!("typeof(\"{c}\") NOT IN ({allowed})")
            };
            let cases: String = cols
                .iter()
                .map(|(c, ty)| format!(" WHEN {} THEN '{c}'", wrong(c, ty)))
                .collect();
            let any: Vec<String> = cols.iter().map(|(c, ty)| wrong(c, ty)).collect();
            let bad: Option<String> = ro
                .query_row(
                    &format!(
                        "SELECT CASE{cases} END FROM \"{t}\" WHERE {} LIMIT 1",
                        any.join(" OR ")
                    ),
                    [],
                    |r| r.get(0),
                )
                .optional()
                .map_err(sql_err(path))?;
            if let Some(c) = bad {
                let ty = &cols
                    .iter()
                    .find(|(n, _)| *n == c)
                    .expect("a listed column")
                    .1;
                return Err(refuse(format!(
                    "table {t}, column {c} holds a value that is not {ty}: a damaged shard, nothing merged"
                )));
            }
        }
        let bad_key: Option<String> = ro
            .query_row(
                "SELECT key FROM runs WHERE length(key) != 64 OR key GLOB '*[^0-9a-f]*' LIMIT 1",
                [],
                |r| r.get(0),
            )
            .optional()
            .map_err(sql_err(path))?;
        if let Some(k) = bad_key {
            return Err(refuse(format!(
                "holds a run whose key \"{}\" is not a job key (64 hex digits): a damaged shard, nothing merged",
                k.escape_debug()
            )));
        }
        Ok(CheckedShard(path.to_path_buf()))
    }

    fn err(&self, e: rusqlite::Error) -> StoreError {
        StoreError::Sql {
            path: self.path.display().to_string(),
            source: e,
        }
    }

    pub fn connection(&self) -> &Connection {
        &self.conn
    }

    /// State of a run, if stored.
    pub fn state(&self, key: &str) -> Result<Option<RunState>, StoreError> {
        read_state(&self.conn, key).map_err(|e| self.err(e))
    }

    /// Record the study and its jobs: new runs are inserted as `queued`; existing ones keep
    /// their status and results until a new result replaces them, and get their
    /// configuration columns (`config_json` and the typed columns) written again — these are
    /// functions of the key, so a sound row is unchanged and a damaged one is repaired. One
    /// transaction.
    pub fn register(
        &mut self,
        study: &str,
        description: &str,
        file: &str,
        definition_json: &str,
        jobs: &[QueuedJob],
        physics_version: u32,
    ) -> Result<(), StoreError> {
        retry_busy(|| {
            self.register_once(
                study,
                description,
                file,
                definition_json,
                jobs,
                physics_version,
            )
        })
    }

    fn register_once(
        &mut self,
        study: &str,
        description: &str,
        file: &str,
        definition_json: &str,
        jobs: &[QueuedJob],
        physics_version: u32,
    ) -> Result<(), StoreError> {
        let sql = sql_err(&self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        tx.execute(
            &format!(
                "INSERT INTO studies (name, description, file, definition_json, updated_at)
                 VALUES (?1, ?2, ?3, ?4, {NOW})
                 ON CONFLICT (name) DO UPDATE SET description = excluded.description,
                   file = excluded.file, definition_json = excluded.definition_json,
                   updated_at = excluded.updated_at"
            ),
            params![study, description, file, definition_json],
        )
        .map_err(&sql)?;
        for j in jobs {
            let c = j.columns;
            tx.execute(
                &format!(
                    "INSERT INTO runs (key, status, physics_version, scene, velocity_m_s,
                       rock_dx_mm, water_dx_mm, eos, coupling, failure, kernel, cfl, end_time_us,
                       config_json, queued_at)
                     VALUES (?1, ?14, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, {NOW})
                     ON CONFLICT (key) DO UPDATE SET physics_version = excluded.physics_version,
                       scene = excluded.scene, velocity_m_s = excluded.velocity_m_s,
                       rock_dx_mm = excluded.rock_dx_mm, water_dx_mm = excluded.water_dx_mm,
                       eos = excluded.eos, coupling = excluded.coupling,
                       failure = excluded.failure, kernel = excluded.kernel, cfl = excluded.cfl,
                       end_time_us = excluded.end_time_us, config_json = excluded.config_json"
                ),
                params![
                    j.key,
                    physics_version,
                    c.scene,
                    c.velocity_m_s,
                    c.rock_dx_mm,
                    c.water_dx_mm,
                    c.eos,
                    c.coupling,
                    c.failure,
                    c.kernel,
                    c.cfl,
                    c.end_time_us,
                    j.config_json,
                    Status::Queued
                ],
            )
            .map_err(&sql)?;
            tx.execute(
                "INSERT INTO study_runs (study, key, label, params_json) VALUES (?1, ?2, ?3, ?4)
                 ON CONFLICT (study, key) DO UPDATE SET label = excluded.label,
                   params_json = excluded.params_json",
                params![study, j.key, j.label, j.params_json],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)
    }

    /// Claim a run for this process, atomically (an IMMEDIATE transaction holds the write
    /// lock between reading the row and marking it `running`, so two processes never both
    /// take a job). A row done (or failed) meanwhile by someone else is not re-run unless
    /// `force` (or `retry_failed`); a `running` row is taken only from a process that is gone
    /// (same host, dead pid) or with `force`.
    pub fn claim(
        &mut self,
        key: &str,
        who: &Provenance,
        force: bool,
        retry_failed: bool,
    ) -> Result<Claim, StoreError> {
        retry_busy(|| self.claim_once(key, who, force, retry_failed))
    }

    fn claim_once(
        &mut self,
        key: &str,
        who: &Provenance,
        force: bool,
        retry_failed: bool,
    ) -> Result<Claim, StoreError> {
        let sql = sql_err(&self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let state = read_state(&tx, key).map_err(&sql)?;
        let verdict = match &state {
            None => Claim::Busy("not registered".into()),
            Some(st) => match verdict(st, who, force, retry_failed) {
                Verdict::Run | Verdict::Stale => Claim::Mine,
                Verdict::Has(_) => Claim::Done,
                Verdict::Busy(m) => Claim::Busy(m),
            },
        };
        if verdict == Claim::Mine {
            tx.execute(
                &format!(
                    "UPDATE runs SET status = ?9, pid = ?2, host = ?3, threads = ?4,
                       jetcut_version = ?5, git_revision = ?6, slurm_job_id = ?7,
                       slurm_task_id = ?8, started_at = {NOW}, finished_at = NULL
                     WHERE key = ?1"
                ),
                params![
                    key,
                    who.pid,
                    who.host,
                    who.threads as i64,
                    who.jetcut_version,
                    who.git_revision,
                    who.slurm_job_id,
                    who.slurm_task_id,
                    Status::Running
                ],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)?;
        Ok(verdict)
    }

    /// Store a finished job with its histories, in one transaction.
    pub fn finish(&mut self, key: &str, r: &JobResult) -> Result<(), StoreError> {
        retry_busy(|| self.finish_once(key, r))
    }

    fn finish_once(&mut self, key: &str, r: &JobResult) -> Result<(), StoreError> {
        let sql = sql_err(&self.path);
        let m = &r.metrics;
        let summary = serde_json::json!({ "metrics": m, "energy": r.energy, "run": r.run });
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        use rusqlite::types::Value as Sql;
        let mut values: Vec<Sql> = vec![
            Sql::Text(key.to_string()),
            Sql::Text(Status::Done.as_str().to_string()),
        ];
        values.extend(METRICS.iter().map(|d| match ((d.value)(m), d.kind) {
            (None, _) => Sql::Null,
            (Some(x), MetricKind::Count) => Sql::Integer(x as i64),
            (Some(x), MetricKind::Real) => Sql::Real(x),
        }));
        values.extend([
            Sql::Integer(r.run.particles as i64),
            Sql::Integer(r.run.steps as i64),
            Sql::Integer(r.run.pair_evaluations as i64),
            Sql::Real(r.run.wall_time_s),
            Sql::Real(r.run.mass_drift_rel),
            Sql::Real(r.run.momentum_drift_rel),
            Sql::Real(r.energy.max_growth_rel),
            Sql::Text(summary.to_string()),
        ]);
        let sets: Vec<String> = result_columns()
            .enumerate()
            .map(|(k, c)| format!("{c} = ?{}", k + 3))
            .collect();
        debug_assert_eq!(sets.len() + 2, values.len());
        tx.execute(
            &format!(
                "UPDATE runs SET status = ?2, error = NULL, {}, finished_at = {NOW}
                 WHERE key = ?1",
                sets.join(", ")
            ),
            rusqlite::params_from_iter(values),
        )
        .map_err(&sql)?;
        for t in ["history", "probe_samples", "final_states"] {
            tx.execute(&format!("DELETE FROM {t} WHERE key = ?1"), [key])
                .map_err(&sql)?;
        }
        {
            let mut h = tx
                .prepare(
                    "INSERT INTO history (key, t_us, kinetic_j_m, total_energy_j_m,
                       axis_water_pressure_pa, axis_rock_pressure_pa, axis_rock_compressive_syy_pa,
                       zone_strain_rate_1_s, failed_particles)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                )
                .map_err(&sql)?;
            for row in &r.history {
                h.execute(params![
                    key,
                    row.t_us,
                    row.kinetic_j_m,
                    row.total_energy_j_m,
                    row.axis_water_pressure_pa,
                    row.axis_rock_pressure_pa,
                    row.axis_rock_compressive_syy_pa,
                    row.zone_strain_rate_1_s,
                    row.failed_particles as i64
                ])
                .map_err(&sql)?;
            }
            let mut p = tx
                .prepare(
                    "INSERT INTO probe_samples (key, probe, body, mode, t_us, pressure_pa,
                       density_kg_m3, syy_pa, x_mm, y_mm)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
                )
                .map_err(&sql)?;
            for pr in &r.probes {
                for k in 0..pr.t_us.len() {
                    p.execute(params![
                        key,
                        pr.name,
                        pr.body,
                        pr.mode,
                        pr.t_us[k],
                        pr.pressure_pa[k],
                        pr.density_kg_m3[k],
                        pr.syy_pa[k],
                        pr.x_mm[k],
                        pr.y_mm[k]
                    ])
                    .map_err(&sql)?;
                }
            }
        }
        if let Some(fs) = &r.final_state {
            tx.execute(
                "INSERT INTO final_states (key, json) VALUES (?1, ?2)",
                params![key, serde_json::to_string(fs).expect("state serialises")],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)
    }

    /// Record a job that produced no result (`failed` or `unstable`) with the reason; its
    /// metrics are cleared so no stale numbers sit beside a failure.
    pub fn fail(&mut self, key: &str, status: Status, reason: &str) -> Result<(), StoreError> {
        debug_assert!(
            status.is_failure(),
            "fail() records failed or unstable runs"
        );
        retry_busy(|| self.fail_once(key, status, reason))
    }

    fn fail_once(&mut self, key: &str, status: Status, reason: &str) -> Result<(), StoreError> {
        let sql = sql_err(&self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let cleared: Vec<String> = result_columns().map(|c| format!("{c} = NULL")).collect();
        tx.execute(
            &format!(
                "UPDATE runs SET status = ?2, error = ?3, finished_at = {NOW}, {}
                 WHERE key = ?1",
                cleared.join(", ")
            ),
            params![key, status, reason],
        )
        .map_err(&sql)?;
        for t in ["history", "probe_samples", "final_states"] {
            tx.execute(&format!("DELETE FROM {t} WHERE key = ?1"), [key])
                .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sqlite(code: i32) -> StoreError {
        StoreError::Sql {
            path: "s.sqlite".into(),
            source: rusqlite::Error::SqliteFailure(rusqlite::ffi::Error::new(code), None),
        }
    }

    #[test]
    fn busy_is_retried_other_errors_are_not() {
        let mut calls = 0;
        let r = retry_busy(|| {
            calls += 1;
            match calls {
                1 => Err(sqlite(rusqlite::ffi::SQLITE_BUSY)),
                2 => Err(sqlite(rusqlite::ffi::SQLITE_BUSY)),
                _ => Ok(calls),
            }
        });
        assert_eq!(r.unwrap(), 3);
        // LOCKED comes from this connection itself: waiting cannot clear it.
        let mut calls = 0;
        let r: Result<(), _> = retry_busy(|| {
            calls += 1;
            Err(sqlite(rusqlite::ffi::SQLITE_LOCKED))
        });
        assert!(r.is_err());
        assert_eq!(calls, 1);
        let mut calls = 0;
        let r: Result<(), _> = retry_busy(|| {
            calls += 1;
            Err(sqlite(rusqlite::ffi::SQLITE_FULL))
        });
        assert!(r.is_err());
        assert_eq!(calls, 1);
    }

    #[test]
    fn a_new_store_appears_with_its_schema_and_leaves_no_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("new.sqlite");
        drop(Store::open(&p).unwrap());
        let c = Store::open_read_only(&p).unwrap();
        let v: i64 = c
            .pragma_query_value(None, "user_version", |r| r.get(0))
            .unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        let mode: String = c
            .pragma_query_value(None, "journal_mode", |r| r.get(0))
            .unwrap();
        assert_eq!(mode, "wal");
        let names: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".new-"))
            .collect();
        assert!(names.is_empty(), "{names:?}");
    }
}
