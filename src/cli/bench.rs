//! `jetcut bench`: engine throughput on fixed cases, with 1 thread and all threads:
//! particle-steps and pair evaluations per second, speed-up, and peak memory per particle.
//!
//! Cases: the paper case (885 m/s to 4.2 µs), pairs of granite blocks of 10³, 10⁴, 10⁵ and
//! (the large case) ≈10⁶ particles for a few steps, so the cost per particle-step can be
//! compared across sizes, and PySPH's elastic rings (`rings.py`: two rubber annuli, inner
//! radius 30 mm, outer 40 mm, E = 1e7 Pa, ν = 0.3975, ρ = 1 kg/m³, Δx = 0.5 mm, h = 1.5 Δx,
//! ±0.059 c0 with c0 = √(E/ρ), artificial stress on). The blocks and the rings run with
//! quiescent skipping off, so their pair rates are the pair loop's throughput; the paper case
//! and a second rings run keep the default (on) and report the fraction skipped.
//!
//! Rates and speed-ups are over the stepping: the wall time less the setup (building the
//! scene's particles), which the table shows apart. Each row's peak memory is the process's
//! peak during the row's first run, after the allocator's free memory is handed back and the
//! peak reset, so it holds the process's baseline and that run's own need.

use super::table::{num, render};
use super::{out, Format, EXIT_OK};
use super::{CliError, CliResult};
use crate::engine::estimate::estimate;
use crate::engine::job::{Job, Numerics, OutputSpec, ViscosityExpansion};
use crate::engine::scene::SceneSpec;
use crate::engine::{self};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Particles of the large granite block (0 leaves the case out).
    #[arg(long, default_value_t = 1_000_000)]
    pub large_particles: u64,
    /// Smaller granite blocks, for the cost per particle-step against size.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000")]
    pub sizes: Vec<u64>,
    /// Steps of the large block and of the rings.
    #[arg(long, default_value_t = 10)]
    pub steps: u64,
    /// Thread counts to run each case with (default: 1 and all cores).
    #[arg(long, value_delimiter = ',')]
    pub threads: Vec<usize>,
    /// Cases to run (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub cases: Vec<Case>,
    /// Runs of each case and thread count; the fastest is reported (run times on a shared
    /// machine vary from run to run, the fastest is the least disturbed). The thread counts
    /// take turns, so a busy spell falls on all of them alike.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// The bench cases.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// The paper case (885 m/s, 4.2 µs).
    Paper,
    /// Pairs of granite blocks of `--sizes` and `--large-particles` particles.
    Blocks,
    /// PySPH's elastic rings, without and with quiescent skipping.
    Rings,
}

fn job(scene: serde_json::Value, numerics: Numerics, end_time_us: f64) -> Job {
    Job {
        scene: serde_json::from_value::<SceneSpec>(scene).expect("bench scenes are valid"),
        numerics,
        end_time_us,
        output: OutputSpec {
            history_interval_us: None,
            final_state: false,
            snapshot_interval_us: None,
        },
    }
}

/// End time giving about `steps` steps at the initial time step.
fn for_steps(mut j: Job, steps: u64) -> Job {
    j.end_time_us = 1.0;
    let e = estimate(&j, f64::INFINITY).expect("bench job is valid");
    j.end_time_us = 1.0 * steps as f64 / e.steps.max(1) as f64;
    j
}

/// Every pair evaluated: the throughput of the pair loop itself. (The blocks move rigidly at
/// first, so with skipping almost all of their pairs would be skipped.)
fn no_skipping() -> Numerics {
    Numerics {
        skip_quiescent: false,
        ..Default::default()
    }
}

fn cases(a: &Args) -> Vec<(String, Job)> {
    let want = |c: Case| a.cases.is_empty() || a.cases.contains(&c);
    let mut v = Vec::new();
    if want(Case::Paper) {
        for (geometry, what) in [
            ("axisymmetric", "round jet (axisymmetric)"),
            ("plane", "slot jet (plane strain)"),
        ] {
            v.push((
                format!("paper case 885 m/s, 4.2 µs, {what}"),
                job(
                    serde_json::json!({ "jet_on_block": {
                        "jet_velocity_m_s": 885, "standoff_mm": 0.2, "geometry": geometry } }),
                    Numerics::default(),
                    4.2,
                ),
            ));
        }
    }
    let mut sizes = a.sizes.clone();
    if a.large_particles > 0 {
        sizes.push(a.large_particles);
    }
    if !want(Case::Blocks) {
        sizes.clear();
    }
    for n in sizes.into_iter().filter(|&n| n >= 2) {
        // Two granite blocks of half the particles each, meeting at 50 m/s.
        let side = ((n as f64 / 2.0).sqrt()).round().max(1.0);
        let dx = 0.25;
        let l = side * dx;
        let block = serde_json::json!({ "bodies": {
            "materials": { "granite": { "solid": { "failure": "none" } } },
            "bodies": [
                { "name": "upper", "material": "granite", "spacing_mm": dx,
                  "shape": { "rectangle": { "x_mm": [0, l], "y_mm": [0.5 * dx, l + 0.5 * dx] } },
                  "velocity_m_s": [0, -25] },
                { "name": "lower", "material": "granite", "spacing_mm": dx,
                  "shape": { "rectangle": { "x_mm": [0, l], "y_mm": [-l - 0.5 * dx, -0.5 * dx] } },
                  "velocity_m_s": [0, 25] }
            ],
            "time_origin": "start"
        } });
        v.push((
            format!(
                "granite blocks, {} particles, no skipping",
                (2.0 * side * side) as u64
            ),
            for_steps(job(block, no_skipping(), 1.0), a.steps),
        ));
    }
    let c0 = (1e7f64 / 1.0).sqrt();
    let u = 0.059 * c0;
    let ring = |x: f64, vx: f64, name: &str| {
        serde_json::json!({ "name": name, "material": "rubber", "spacing_mm": 0.5,
            "shape": { "annulus": { "center_mm": [x, 0], "inner_radius_mm": 30, "outer_radius_mm": 40 } },
            "velocity_m_s": [vx, 0] })
    };
    let rings = serde_json::json!({ "bodies": {
        "materials": { "rubber": { "solid": {
            "density_kg_m3": 1.0, "youngs_modulus_pa": 1e7, "poisson_ratio": 0.3975,
            "failure": "none" } } },
        "bodies": [ ring(-41.0, u, "left"), ring(41.0, -u, "right") ],
        "time_origin": "start"
    } });
    if !want(Case::Rings) {
        return v;
    }
    // PySPH's scheme: viscosity on approaching pairs only.
    let pysph = |n: Numerics| Numerics {
        viscosity_expansion: ViscosityExpansion::None,
        ..n
    };
    v.push((
        "PySPH rings (2 rubber annuli), no skipping".to_string(),
        for_steps(job(rings.clone(), pysph(no_skipping()), 1.0), a.steps * 20),
    ));
    v.push((
        "PySPH rings (2 rubber annuli)".to_string(),
        for_steps(job(rings, pysph(Numerics::default()), 1.0), a.steps * 20),
    ));
    v
}

/// Hand the allocator's free memory back to the system, then reset the peak resident memory
/// to the current one (Linux ≥ 4.0: `5` into `clear_refs`), so the next peak is one run's own
/// need. Where the reset is refused the peak keeps counting from the start.
fn reset_peak_rss() {
    release_free_memory();
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// glibc keeps freed memory for reuse; without this, each run's peak would also hold what the
/// allocator kept from the runs before (up to 750 instead of 460 B per particle measured for
/// the 10⁶ case after a few runs).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn release_free_memory() {
    extern "C" {
        fn malloc_trim(pad: usize) -> i32;
    }
    // SAFETY: glibc's malloc_trim takes a byte count and only returns free memory.
    unsafe {
        malloc_trim(0);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn release_free_memory() {}

/// Peak resident memory of this process [bytes] (Linux `VmHWM`).
fn peak_rss() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    l.split_whitespace()
        .nth(1)?
        .parse::<f64>()
        .ok()
        .map(|kb| kb * 1024.0)
}

pub fn run(a: Args) -> CliResult {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = if a.threads.is_empty() {
        if all > 1 {
            vec![1, all]
        } else {
            vec![1]
        }
    } else {
        a.threads.clone()
    };
    for &t in &threads {
        if let Err(e) = super::check_threads("--threads", t) {
            return Err(CliError::BadInput(e.to_string()));
        }
    }
    if a.repeat == 0 {
        return Err(CliError::BadInput(
            "--repeat: must be at least 1".to_string(),
        ));
    }
    let header: Vec<String> = [
        "case",
        "threads",
        "particles",
        "steps",
        "pair_evals",
        "skipped_pct",
        "wall_s",
        "setup_s",
        "particle_steps_per_s",
        "pairs_per_s",
        "pairs_per_s_per_thread",
        "speedup",
        "peak_mib",
        "bytes_per_particle",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // One pool per thread count for the whole bench: a pool started and dropped per run
    // would have its threads starting and ending beside the next run.
    let mut pools = Vec::new();
    for &t in &threads {
        match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
            Ok(p) => pools.push(p),
            Err(e) => {
                return Err(CliError::BadInput(format!("cannot start {t} threads: {e}")));
            }
        }
    }
    let mut rows = Vec::new();
    let mut json = Vec::new();
    // (particles, bytes per particle) of every row.
    let mut memory: Vec<(u64, Option<f64>)> = Vec::new();
    for (name, j) in cases(&a) {
        // The thread counts take turns, so a busy spell of this shared machine falls on all
        // of them alike; each row keeps its fastest run.
        let mut best: Vec<Option<engine::JobResult>> = threads.iter().map(|_| None).collect();
        let mut peaks: Vec<Option<f64>> = vec![None; threads.len()];
        for rep in 0..a.repeat {
            for (k, &t) in threads.iter().enumerate() {
                eprintln!(
                    "bench: {name}, {t} thread(s), run {} of {} ...",
                    rep + 1,
                    a.repeat
                );
                // The row's peak is its first run's: the process's baseline and the run's own
                // need. (Where the reset is refused, the process's peak so far, an upper bound.)
                if rep == 0 {
                    reset_peak_rss();
                }
                let r = match pools[k].install(|| engine::run_job(&j, &mut |_| {})) {
                    Ok(r) => r,
                    Err(e) => {
                        return Err(CliError::Failed(format!("{name}: {e}")));
                    }
                };
                if rep == 0 {
                    peaks[k] = peak_rss();
                }
                let stepping = |r: &engine::JobResult| r.run.wall_time_s - r.run.setup_time_s;
                if best[k].as_ref().is_none_or(|b| stepping(&r) < stepping(b)) {
                    best[k] = Some(r);
                }
            }
        }
        let mut base = None;
        for ((&t, r), peak) in threads.iter().zip(best).zip(peaks) {
            let r = r.expect("repeat ≥ 1");
            let f = &r.run;
            let per_particle = peak.map(|b| b / f.particles.max(1) as f64);
            memory.push((f.particles, per_particle));
            let wall = f.wall_time_s.max(1e-12);
            // Rates over the stepping, without the scene's construction.
            let stepping = (f.wall_time_s - f.setup_time_s).max(1e-12);
            let ps = (f.particles * f.steps) as f64 / stepping;
            let pairs = f.pair_evaluations as f64 / stepping;
            let skipped_pct = 100.0 * f.pair_evaluations_skipped as f64
                / (f.pair_evaluations + f.pair_evaluations_skipped).max(1) as f64;
            let speedup = match base {
                None => {
                    base = Some(stepping);
                    1.0
                }
                Some(b) => b / stepping,
            };
            rows.push(vec![
                name.clone(),
                t.to_string(),
                f.particles.to_string(),
                f.steps.to_string(),
                num(f.pair_evaluations as f64),
                num(skipped_pct),
                num(wall),
                num(f.setup_time_s),
                num(ps),
                num(pairs),
                num(pairs / t as f64),
                num(speedup),
                peak.map_or("-".into(), |b| num(b / 1048576.0)),
                per_particle.map_or("-".into(), num),
            ]);
            json.push(serde_json::json!({
                "case": name, "threads": t, "particles": f.particles, "steps": f.steps,
                "pair_evaluations": f.pair_evaluations,
                "pair_evaluations_skipped": f.pair_evaluations_skipped, "wall_time_s": wall,
                "setup_time_s": f.setup_time_s, "particle_steps_per_s": ps, "pair_evaluations_per_s": pairs,
                "speedup": speedup, "peak_rss_bytes": peak,
                "peak_rss_bytes_per_particle": per_particle,
            }));
        }
    }
    // The largest case's bytes per particle: the most any of its rows needed.
    let largest = memory.iter().map(|m| m.0).max().unwrap_or(0);
    let per_particle = memory
        .iter()
        .filter(|m| m.0 == largest)
        .filter_map(|m| m.1)
        .reduce(f64::max);
    let lanes = if crate::engine::lanes::avx2_available() {
        "AVX2 lanes (4 pairs)"
    } else {
        "scalar"
    };
    match a.format {
        Format::Json => {
            if let Err(code) = out::println(
                &serde_json::to_string_pretty(&serde_json::json!({
                    "cores": all,
                    "pair_loop": lanes,
                    "repeat": a.repeat,
                    "cases": json,
                    "peak_rss_bytes_per_particle_of_largest": per_particle,
                }))
                .expect("serialises"),
            ) {
                return Ok(code);
            }
        }
        Format::Csv => {
            if let Err(code) = out::print(&super::table::csv(&header, &rows)) {
                return Ok(code);
            }
        }
        Format::Table => {
            if let Err(code) = out::print(&render(&header, &rows)) {
                return Ok(code);
            }
            if let Err(code) = out::println(&format!(
                "cores: {all}; pair loop: {lanes}; fastest of {} run(s) per row",
                a.repeat
            )) {
                return Ok(code);
            }
            if let Some(b) = per_particle {
                if let Err(code) = out::println(&format!(
                    "peak memory: {} bytes per particle of the largest case ({largest} particles; \
                     the larger of its rows' first-run peaks)",
                    num(b)
                )) {
                    return Ok(code);
                }
            }
        }
    }
    Ok(EXIT_OK)
}
