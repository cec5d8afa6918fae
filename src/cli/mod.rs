//! Command line: clap parses raw arguments into validated values, then one module per
//! subcommand does the work. Exit codes: 0 ok, 1 a job failed, 2 bad input.

pub mod bench;
pub mod error;
pub mod merge;
pub mod out;
pub mod plan;
pub mod query;
pub mod report;
pub mod run;
pub mod simulate;
pub mod status;
pub mod submit;
pub mod table;

pub use error::{CliError, CliResult};

use clap::{Parser, Subcommand};

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: one or more jobs failed (unstable, engine error).
pub const EXIT_FAILED: i32 = 1;
/// Exit code: bad input (file, field, value).
pub const EXIT_BAD_INPUT: i32 = 2;

#[derive(Parser, Debug)]
#[command(
    name = "jetcut",
    version,
    about = "Parameter studies of water-jet cutting of granite (2D SPH)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a study: plan its grid, skip jobs already in the store, run the rest on all cores.
    Run(run::Args),
    /// Show the jobs a study expands into (keys, parameters, estimated cost); runs nothing.
    Plan(plan::Args),
    /// List stored runs with filters, chosen columns and a format (table, csv, json).
    Query(query::Args),
    /// Rebuild a study's report (tables, figures, index.md/html) from the store alone.
    Report(report::Args),
    /// Run one job (a scene with numerical settings) and print its result as JSON on stdout.
    Simulate(simulate::Args),
    /// Measure engine throughput (pairs and particle-steps per second) on fixed cases.
    Bench(bench::Args),
    /// Submit a study's unfinished jobs as a SLURM job array, one SQLite shard per task.
    Submit(submit::Args),
    /// Merge SLURM task shards into the main store (idempotent, deduplicated by job key).
    Merge(merge::Args),
    /// Done / running / failed across the store and the SLURM shards, task by task.
    Status(status::Args),
}

/// Output format of listing commands.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Table,
    Csv,
    Json,
}

/// Parse arguments and run; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() {
                EXIT_BAD_INPUT
            } else {
                EXIT_OK
            };
            let _ = e.print();
            return code;
        }
    };
    let r = match cli.command {
        Command::Run(a) => run::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Query(a) => query::run(a),
        Command::Report(a) => report::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Submit(a) => submit::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Status(a) => status::run(a),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

/// Most worker threads a command accepts: 4 per core, at least 64. More only slows a job
/// (results are the same for any count), and 10⁵ would stall the machine starting them.
pub fn max_threads() -> usize {
    (4 * std::thread::available_parallelism().map_or(1, |n| n.get())).max(64)
}

/// Check a `--threads` value: at least 1, at most [`max_threads`].
pub fn check_threads(flag: &str, n: usize) -> Result<(), String> {
    let max = max_threads();
    if n == 0 {
        Err(format!("{flag}: must be at least 1"))
    } else if n > max {
        Err(format!(
            "{flag}: {n} is more than {max} (4 per core here, at least 64); results do not depend on the thread count"
        ))
    } else {
        Ok(())
    }
}

/// Run `f` on a rayon pool of `threads` threads (all cores when None).
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    let pool = b
        .build()
        .map_err(|e| format!("cannot start {threads:?} threads: {e}"))?;
    Ok(pool.install(f))
}
