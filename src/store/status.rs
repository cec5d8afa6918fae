//! The status of a stored run: one enum, and its one mapping to the `runs.status` column
//! (whose `CHECK` constraint in `migrations/` lists the same five names; a test holds them
//! equal).

use rusqlite::types::{FromSql, FromSqlError, FromSqlResult, ToSql, ToSqlOutput, ValueRef};
use std::fmt;

/// Where a run stands: `queued` → `running` → `done` | `failed` | `unstable`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Status {
    /// Registered by a study, not started.
    Queued,
    /// Claimed by a process (its pid and host are in the row).
    Running,
    /// Finished with a result.
    Done,
    /// Stopped by an engine error or a panic; no result.
    Failed,
    /// Stopped by a stability guard; no result.
    Unstable,
}

impl Status {
    /// Every status, in the schema's order.
    pub const ALL: [Status; 5] = [
        Status::Queued,
        Status::Running,
        Status::Done,
        Status::Failed,
        Status::Unstable,
    ];

    /// The name stored in `runs.status`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Status::Queued => "queued",
            Status::Running => "running",
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Unstable => "unstable",
        }
    }

    /// The status of a stored name, if it is one.
    pub fn parse(s: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|t| t.as_str() == s)
    }

    /// The names, comma-separated (for messages).
    pub fn names() -> String {
        Status::ALL.map(Status::as_str).join(", ")
    }

    /// Ended without a result (`failed` or `unstable`).
    pub fn is_failure(self) -> bool {
        matches!(self, Status::Failed | Status::Unstable)
    }

    /// Ended, with or without a result: the row changes only if the job is run again.
    pub fn is_finished(self) -> bool {
        self == Status::Done || self.is_failure()
    }

    /// How far a run got: done > failed = unstable > running > queued (for combining the
    /// states of one job across a store and its shards).
    pub fn rank(self) -> u8 {
        match self {
            Status::Done => 4,
            Status::Failed | Status::Unstable => 3,
            Status::Running => 2,
            Status::Queued => 1,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl ToSql for Status {
    fn to_sql(&self) -> rusqlite::Result<ToSqlOutput<'_>> {
        Ok(ToSqlOutput::from(self.as_str()))
    }
}

impl FromSql for Status {
    fn column_result(v: ValueRef<'_>) -> FromSqlResult<Self> {
        let s = v.as_str()?;
        Status::parse(s).ok_or_else(|| {
            FromSqlError::Other(
                format!("unknown run status {s:?} (one of {})", Status::names()).into(),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The enum and the schema's `CHECK (status IN (...))` list the same names.
    #[test]
    fn statuses_match_the_schema() {
        let schema = include_str!("../../migrations/0001_init.sql");
        let check = schema
            .split("CHECK (status IN (")
            .nth(1)
            .and_then(|s| s.split("))").next())
            .expect("the runs table checks its status");
        let names: Vec<&str> = check
            .split(',')
            .map(|s| s.trim().trim_matches('\''))
            .collect();
        let ours: Vec<&str> = Status::ALL.iter().map(|s| s.as_str()).collect();
        assert_eq!(names, ours);
        for s in Status::ALL {
            assert_eq!(Status::parse(s.as_str()), Some(s));
        }
        assert_eq!(Status::parse("Done"), None);
    }
}
