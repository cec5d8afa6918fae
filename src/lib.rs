//! jetcut: parameter studies of water-jet cutting of granite with an embedded 2D SPH engine.
//!
//! Layers, arrows pointing one way: [`cli`] → [`study`] → [`engine`] (physics, no I/O);
//! [`study`] → [`store`] (SQLite); [`input`] reads typed JSON files for all of them and
//! [`names`] holds the one rule for study names and for paths written into scripts.

// Every `unsafe` block says why it is sound; unsafe operations inside an `unsafe fn` need
// their own block (and comment) too.
#![deny(clippy::undocumented_unsafe_blocks, unsafe_op_in_unsafe_fn)]

/// `eprintln!` that never panics: a closed or failing stderr (`jetcut run S 2>&1 | head -1`)
/// loses the message instead of aborting the command (std's panics there). It shadows
/// std's macro in every module of the crate.
macro_rules! eprintln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// `eprint!` that never panics (see [`eprintln!`]).
macro_rules! eprint {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

pub mod cli;
pub mod engine;
pub mod input;
pub mod names;
pub mod report;
pub mod store;
pub mod study;
