//! `jetcut merge SHARD... --db FILE`: bring SLURM task shards into the main store, one
//! transaction per shard, deduplicated by job key; merging twice changes nothing. A results
//! folder stands for all of its shards.

use super::{CliError, CliResult};
use super::{EXIT_FAILED, EXIT_OK};
use crate::store::Store;
use crate::study::slurm;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Shard files (`shards/task-<t>.sqlite`) or results folders of `jetcut submit`.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Main store (created if missing).
    #[arg(long, default_value = "jetcut.sqlite")]
    pub db: PathBuf,
}

pub fn run(a: Args) -> CliResult {
    // Every path is checked before the store is touched.
    let mut files = Vec::new();
    for p in &a.shards {
        if p.is_dir() {
            let found = slurm::shards(p);
            if found.is_empty() {
                return Err(CliError::BadInput(format!(
                    "{}: no shards/task-*.sqlite in this folder",
                    p.display()
                )));
            }
            files.extend(found.into_iter().map(|(_, f)| f));
        } else if p.is_file() {
            files.push(p.clone());
        } else {
            return Err(CliError::BadInput(format!(
                "{}: no such shard file or results folder",
                p.display()
            )));
        }
    }
    // The same file by any name: path, symlink or hard link (same device and inode).
    let same_file = |x: &std::path::Path, y: &std::path::Path| -> bool {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(x), std::fs::metadata(y)) {
            (Ok(m), Ok(n)) => m.dev() == n.dev() && m.ino() == n.ino(),
            _ => false,
        }
    };
    if files.iter().any(|f| same_file(f, &a.db)) {
        return Err(CliError::BadInput(format!(
            "{}: a store cannot be merged into itself",
            a.db.display()
        )));
    }
    // Every shard's contents are checked before the store is created or changed.
    let mut checked = Vec::new();
    for f in &files {
        if slurm::shard_is_empty(f) {
            checked.push(None);
            continue;
        }
        match Store::upgrade_shard(f) {
            Ok(Some(v)) => eprintln!(
                "  {}: written by an older jetcut (schema version {v}): brought to version {} (columns added, nothing changed)",
                f.display(),
                crate::store::SCHEMA_VERSION
            ),
            Ok(None) => {}
            Err(e) => {
                return Err(CliError::BadInput(format!(
                    "{e}\nnothing merged; {} left as it was",
                    a.db.display()
                )));
            }
        }
        match Store::check_shard(f) {
            Ok(c) => checked.push(Some(c)),
            Err(e) => {
                return Err(CliError::BadInput(format!(
                    "{e}\nnothing merged; {} left as it was",
                    a.db.display()
                )));
            }
        }
    }
    let mut store = Store::open(&a.db)?;
    let (mut ins, mut rep, mut dup, mut kept, mut unf) = (0, 0, 0, 0, 0);
    let mut conflicts = Vec::new();
    for (f, shard) in files.iter().zip(&checked) {
        let Some(shard) = shard else {
            eprintln!(
                "  {}: empty (its task had not started), skipped",
                f.display()
            );
            continue;
        };
        match store.merge_shard(shard) {
            Ok(r) => {
                eprintln!(
                    "  {}: {} new, {} replaced, {} duplicates, {} conflicts, {} kept, {} unfinished",
                    f.display(),
                    r.inserted,
                    r.replaced,
                    r.duplicates,
                    r.conflicts.len(),
                    r.kept,
                    r.unfinished
                );
                for k in &r.conflicts {
                    eprintln!(
                        "  conflict {}: the store's result differs from {}'s; the store's is kept",
                        k.chars().take(12).collect::<String>(),
                        f.display()
                    );
                }
                ins += r.inserted;
                rep += r.replaced;
                dup += r.duplicates;
                kept += r.kept;
                unf += r.unfinished;
                conflicts.extend(r.conflicts);
            }
            Err(e) => return Err(e.into()),
        }
    }
    eprintln!(
        "merged {} shard(s) into {}: {ins} new, {rep} replaced, {dup} duplicates, {} conflicts, {kept} kept, {unf} unfinished",
        files.len(),
        a.db.display(),
        conflicts.len()
    );
    if conflicts.is_empty() {
        Ok(EXIT_OK)
    } else {
        Ok(EXIT_FAILED)
    }
}
