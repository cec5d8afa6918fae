//! Merging SLURM task shards into a store: transactional (one transaction per shard),
//! idempotent (a second merge finds only duplicates) and deduplicated by job key. A run is
//! copied whole (its row with provenance: host, array job and task id; its history, probe
//! samples and final state).
//!
//! Per key, shard row against store row:
//! - store has none, or `queued`, or a `running` row of a process that is gone → copied;
//! - store `failed`/`unstable`, shard `done` → replaced by the result;
//! - both `done` → duplicate when every result column is equal, else a conflict: the store
//!   keeps its row and the merge reports the key; both failed/unstable → duplicate or kept;
//! - shard not finished (`queued`, `running`) → not merged (the task is still on it or was
//!   killed: `jetcut status` shows it, `jetcut submit` resubmits it).

use super::{
    hostname, pid_alive, sql_err, CheckedShard, Status, Store, StoreError, FIGURE_COLUMNS,
};
use crate::engine::metric_registry::METRICS;
use rusqlite::{params, OptionalExtension, TransactionBehavior};
use std::path::Path;

/// Columns that make a result; two `done` rows of one key must agree on all of them: the
/// status, the configuration, every metric ([`METRICS`]) and the run figures.
fn result_columns() -> impl Iterator<Item = &'static str> {
    ["status", "config_json"]
        .into_iter()
        .chain(METRICS.iter().map(|d| d.name))
        .chain(FIGURE_COLUMNS)
}

/// What one shard brought.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MergeReport {
    pub inserted: usize,
    pub replaced: usize,
    pub duplicates: usize,
    /// Keys whose stored result differs from the shard's (the store's row is kept).
    pub conflicts: Vec<String>,
    /// Shard rows that lost to a better store row (shard failed, store done), or whose store
    /// row is held by a live local process.
    pub kept: usize,
    /// Shard rows not finished (queued or running).
    pub unfinished: usize,
}

enum Action {
    Copy {
        replace: bool,
    },
    /// Both have a result; unequal results are a conflict when both are `done`.
    Compare {
        conflict_if_unequal: bool,
    },
    Keep,
}

impl Store {
    /// Merge one shard (a store written by `jetcut run --sole-writer`, checked by
    /// [`Store::check_shard`]) into this store.
    pub fn merge_shard(&mut self, shard: &CheckedShard) -> Result<MergeReport, StoreError> {
        let shard = shard.path();
        let p = shard.display().to_string();
        let abs = std::fs::canonicalize(shard).map_err(|e| StoreError::Open {
            path: p.clone(),
            message: e.to_string(),
        })?;
        let uri = format!("file:{}?mode=ro", super::uri_escape(&abs.to_string_lossy()));
        let sql = sql_err(&self.path);
        // Rows are replaced in place (delete children, then INSERT OR REPLACE the run) while
        // study_runs keeps pointing at the key, so foreign keys are off during the merge.
        self.conn
            .pragma_update(None, "foreign_keys", "OFF")
            .map_err(&sql)?;
        self.conn
            .execute("ATTACH DATABASE ?1 AS shard", [&uri])
            .map_err(sql_err(shard))?;
        let result = self.merge_attached(shard);
        let _ = self.conn.execute("DETACH DATABASE shard", []);
        let _ = self.conn.pragma_update(None, "foreign_keys", "ON");
        result
    }

    fn merge_attached(&mut self, shard: &Path) -> Result<MergeReport, StoreError> {
        // Errors name both files: a failing statement may be the shard's.
        let sql = sql_err(Path::new(&format!(
            "{} (merging {})",
            self.path.display(),
            shard.display()
        )));
        let here = hostname();
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let mut report = MergeReport::default();
        // The main store's columns of each copied table, quoted, in its own order.
        let mut cols = std::collections::BTreeMap::new();
        for t in ["runs", "history", "probe_samples", "final_states"] {
            let names: Vec<String> = {
                let mut st = tx
                    .prepare(&format!(
                        "SELECT name FROM pragma_table_info('{t}', 'main')"
                    ))
                    .map_err(&sql)?;
                let it = st.query_map([], |r| r.get(0)).map_err(&sql)?;
                it.collect::<Result<_, _>>().map_err(&sql)?
            };
            let list: Vec<String> = names
                .iter()
                .map(|n| format!("\"{}\"", n.replace('"', "\"\"")))
                .collect();
            cols.insert(t, list.join(", "));
        }
        let rows: Vec<(String, Status)> = {
            let mut st = tx
                .prepare("SELECT key, status FROM shard.runs ORDER BY key")
                .map_err(&sql)?;
            let it = st
                .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
                .map_err(&sql)?;
            it.collect::<Result<_, _>>().map_err(&sql)?
        };
        let same = format!(
            "SELECT {} FROM main.runs m JOIN shard.runs s ON m.key = s.key WHERE m.key = ?1",
            result_columns()
                .map(|c| format!("(m.{c} IS s.{c})"))
                .collect::<Vec<_>>()
                .join(" AND ")
        );
        for (key, status) in rows {
            if !status.is_finished() {
                report.unfinished += 1;
                continue;
            }
            let mine: Option<(Status, Option<u32>, Option<String>)> = tx
                .query_row(
                    "SELECT status, pid, host FROM main.runs WHERE key = ?1",
                    [&key],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
                )
                .optional()
                .map_err(&sql)?;
            let action = match &mine {
                None => Action::Copy { replace: false },
                Some((s, pid, host)) => match s {
                    Status::Queued => Action::Copy { replace: true },
                    Status::Running => {
                        let live =
                            host.as_deref() == Some(here.as_str()) && pid.is_some_and(pid_alive);
                        if live {
                            Action::Keep
                        } else {
                            Action::Copy { replace: true }
                        }
                    }
                    Status::Done if status == Status::Done => Action::Compare {
                        conflict_if_unequal: true,
                    },
                    Status::Done => Action::Keep,
                    // failed/unstable in the store
                    _ if status == Status::Done => Action::Copy { replace: true },
                    // Both failed or unstable: no result either way; the store's record stays.
                    _ => Action::Compare {
                        conflict_if_unequal: false,
                    },
                },
            };
            match action {
                Action::Keep => report.kept += 1,
                Action::Compare {
                    conflict_if_unequal,
                } => {
                    let equal: bool = tx.query_row(&same, [&key], |r| r.get(0)).map_err(&sql)?;
                    if equal {
                        report.duplicates += 1;
                    } else if conflict_if_unequal {
                        report.conflicts.push(key);
                    } else {
                        report.kept += 1;
                    }
                }
                Action::Copy { replace } => {
                    for t in ["history", "probe_samples", "final_states"] {
                        tx.execute(&format!("DELETE FROM main.{t} WHERE key = ?1"), [&key])
                            .map_err(&sql)?;
                    }
                    // By column name, not position: a shard's columns may be in another order.
                    tx.execute(
                        &format!(
                            "INSERT OR REPLACE INTO main.runs ({0}) SELECT {0} FROM shard.runs WHERE key = ?1",
                            cols["runs"]
                        ),
                        [&key],
                    )
                    .map_err(&sql)?;
                    for t in ["history", "probe_samples", "final_states"] {
                        tx.execute(
                            &format!(
                                "INSERT INTO main.{t} ({0}) SELECT {0} FROM shard.{t} WHERE key = ?1",
                                cols[t]
                            ),
                            params![&key],
                        )
                        .map_err(&sql)?;
                    }
                    if replace {
                        report.replaced += 1;
                    } else {
                        report.inserted += 1;
                    }
                }
            }
        }
        // The study rows are read, checked and written by value: what is checked is what is
        // stored, whatever the shard's column order or a view would give on a second read.
        type StudyRow = (String, String, String, String, String);
        let studies: Vec<StudyRow> = {
            let mut st = tx
                .prepare(
                    "SELECT name, description, file, definition_json, updated_at FROM shard.studies",
                )
                .map_err(&sql)?;
            let it = st
                .query_map([], |r| {
                    Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?))
                })
                .map_err(&sql)?;
            it.collect::<Result<_, _>>().map_err(&sql)?
        };
        for (n, ..) in &studies {
            if let Err(e) = crate::names::check_stored_study_name(n) {
                return Err(StoreError::Open {
                    path: shard.display().to_string(),
                    message: format!(
                        "holds a study row whose name is not valid ({e}); nothing merged"
                    ),
                });
            }
        }
        for row in &studies {
            tx.execute(
                "INSERT OR IGNORE INTO main.studies (name, description, file, definition_json, updated_at)
                 VALUES (?1, ?2, ?3, ?4, ?5)",
                params![row.0, row.1, row.2, row.3, row.4],
            )
            .map_err(&sql)?;
        }
        tx.execute(
            "INSERT OR IGNORE INTO main.study_runs (study, key, label, params_json)
             SELECT study, key, label, params_json FROM shard.study_runs
             WHERE key IN (SELECT key FROM main.runs) AND study IN (SELECT name FROM main.studies)",
            [],
        )
        .map_err(&sql)?;
        tx.commit().map_err(&sql)?;
        Ok(report)
    }
}
