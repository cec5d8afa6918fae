//! The SPH engine: 2D weakly compressible water, hypoelastic brittle granite, fluid–solid
//! coupling. No file, database or terminal I/O: a [`Job`] goes in, a [`JobResult`] comes out.

// Structure-of-arrays loops index several arrays by the particle index.
#![allow(clippy::needless_range_loop)]

pub mod contact;
pub mod damage;
pub mod diagnostics;
pub mod eos;
pub mod estimate;
pub mod guards;
pub mod job;
pub mod kernel;
pub mod lanes;
pub mod material;
pub mod metric_registry;
pub mod neighbours;
pub mod oracle;
pub mod particles;
pub mod scene;
pub mod scheme;
pub mod simulation;
pub mod terms;

pub use job::{Job, JobResult};

/// Version of the physics: part of every job's identity. Bump on any change that can alter
/// results.
pub const PHYSICS_VERSION: u32 = 25;

/// Bad input: the field path and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct InputError {
    pub field: String,
    pub message: String,
}

/// Why a job did not produce a result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    #[error("invalid input: {0}")]
    Input(#[from] InputError),
    /// A stability guard tripped; the job's numbers are not a result.
    #[error("unstable ({guard}) at t = {time_us:.4} µs{}: {message}", particle.map(|p| format!(", particle {p}")).unwrap_or_default())]
    Unstable {
        guard: String,
        time_us: f64,
        particle: Option<usize>,
        message: String,
    },
    #[error(
        "no contact between bodies after {flight_us:.1} µs of flight (numerics.max_flight_us)"
    )]
    NoContact { flight_us: f64 },
    /// The job would not fit in memory.
    #[error("about {particles:.3e} particles need ≈ {:.2} GiB, more than the {:.2} GiB available", bytes / GIB, available / GIB)]
    TooLarge {
        particles: f64,
        bytes: f64,
        available: f64,
    },
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Progress of a running job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Time since the origin [µs], None during the flight before contact.
    pub time_us: Option<f64>,
    pub end_time_us: f64,
    pub step: u64,
}

/// Run one job.
pub fn run_job(job: &Job, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult, EngineError> {
    simulation::run(job, progress)
}
