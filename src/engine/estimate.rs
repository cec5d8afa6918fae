//! Cost estimate of a job before running it (for the planner and the job pool's order).

use super::job::Job;
use super::scene::BodiesScene;
use super::EngineError;

/// Pair evaluations per second of one core (`jetcut bench`: 2.5e7 on the paper case, 3.3e7
/// on the rings, 3.7e7 on the granite blocks; README).
pub const PAIRS_PER_CORE_S: f64 = 3.0e7;

/// Memory per particle while a job runs [bytes]: two copies of the state (current and
/// predicted; 10 f64 each), constant properties (5 f64 + 3 small), derived values (16 f64),
/// one rate set (9 f64), the cell list and the diagnostics' per-particle sets. Measured peak:
/// 466 B per particle on 10⁶ particles (`jetcut bench`); rounded up.
pub const BYTES_PER_PARTICLE: f64 = 600.0;

/// What a job will cost, roughly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub particles: u64,
    /// Steps at the initial time step over the flight and the simulated time.
    pub steps: u64,
    /// particles × steps × neighbours within the kernel support.
    pub pair_evaluations: f64,
    /// `pair_evaluations / PAIRS_PER_CORE_S`.
    pub seconds_one_core: f64,
}

/// Refuse a scene whose particles would need more than `memory_bytes` (from areas and
/// spacings, before anything is allocated).
pub fn fits_memory(bodies: &BodiesScene, memory_bytes: f64) -> Result<(), EngineError> {
    let n = bodies.particle_estimate();
    if n.is_finite() && n * BYTES_PER_PARTICLE <= memory_bytes {
        Ok(())
    } else {
        Err(EngineError::TooLarge {
            particles: n,
            bytes: n * BYTES_PER_PARTICLE,
            available: memory_bytes,
        })
    }
}

/// Validate the job, refuse it if its particles would need more than `memory_bytes`, build
/// them and estimate its cost: the time step is the CFL bound at rest speeds,
/// `Δt = C min h/(c + |v|)`.
pub fn estimate(job: &Job, memory_bytes: f64) -> Result<Estimate, EngineError> {
    job.validate()?;
    let bodies = job.scene.to_bodies()?;
    fits_memory(&bodies, memory_bytes)?;
    let built = bodies.build(&job.scene.path(), job.numerics.h_factor)?;
    let props = &built.particles.props;
    let s = &built.particles.state;
    let mut dt = f64::INFINITY;
    for i in 0..props.len() {
        let c = built.materials[props.material[i] as usize]
            .pressure_and_sound_speed(s.rho[i], 0.0)
            .1;
        let v = (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]).sqrt();
        dt = dt.min(props.h[i] / (c + v));
    }
    let dt = job.numerics.cfl * dt;
    let time = job.scene.template().flight_estimate_s() + job.end_time_us * 1e-6;
    let steps = if dt.is_finite() && dt > 0.0 {
        (time / dt).ceil()
    } else {
        0.0
    };
    let n = props.len() as f64;
    let neighbours = std::f64::consts::PI * (2.0 * job.numerics.h_factor).powi(2);
    let pairs = n * steps * neighbours;
    Ok(Estimate {
        particles: props.len() as u64,
        steps: steps as u64,
        pair_evaluations: pairs,
        seconds_one_core: pairs / PAIRS_PER_CORE_S,
    })
}
