//! The one error type of the subcommands: its message and its exit code together.

use super::{EXIT_BAD_INPUT, EXIT_FAILED};
use crate::store::StoreError;

/// Why a command stopped, with the exit code it gives.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CliError {
    /// Bad input (a file, a field, a value, a path): exit 2. Nothing was run or stored.
    #[error("{0}")]
    BadInput(String),
    /// The work itself failed (the store, the file system, a job): exit 1.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => EXIT_BAD_INPUT,
            CliError::Failed(_) => EXIT_FAILED,
        }
    }
}

/// A store error: a path that cannot hold a store (or a file that is not one) is bad input;
/// a failing store is a failure.
impl From<StoreError> for CliError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::Open { .. } => CliError::BadInput(e.to_string()),
            StoreError::Sql { .. } => CliError::Failed(e.to_string()),
        }
    }
}

/// What a subcommand returns: its exit code when it ran to the end (1 when some jobs failed,
/// already reported), or the error that stopped it (printed once, by [`super::main`]).
pub type CliResult = Result<i32, CliError>;
