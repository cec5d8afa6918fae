//! Helpers shared by the integration tests.
#![allow(dead_code)]

use jetcut::engine::job::{FinalState, Job, JobResult, Numerics, OutputSpec};
use jetcut::engine::oracle::ImpactSolution;
use jetcut::engine::scene::SceneSpec;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Output;

/// A command's exit code and output, for assertion messages.
pub fn text(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Stdout of a command that must have succeeded, as JSON.
pub fn success_json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", text(o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(o)))
}

/// Everything that makes a store's results, per key (no wall-clock times, hosts or dates):
/// the status first, then the result columns, history, probe samples, final state and study
/// membership. Two stores with equal maps hold the same results bit for bit.
pub fn stored_results(db: &Path) -> BTreeMap<String, Vec<String>> {
    let c = rusqlite::Connection::open_with_flags(db, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .unwrap();
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let q = |sql: &str, out: &mut BTreeMap<String, Vec<String>>| {
        let mut st = c.prepare(sql).unwrap();
        let n = st.column_count();
        let rows = st
            .query_map([], |r| {
                let key: String = r.get(0)?;
                let vals: Vec<String> = (1..n)
                    .map(|k| format!("{:?}", r.get::<_, rusqlite::types::Value>(k).unwrap()))
                    .collect();
                Ok((key, vals.join(",")))
            })
            .unwrap();
        for row in rows {
            let (k, v) = row.unwrap();
            out.entry(k).or_default().push(v);
        }
    };
    q("SELECT key, status FROM runs ORDER BY key", &mut out);
    q(
        "SELECT key, config_json, cut_depth_mm, cut_width_mm, damaged_area_mm2,
                failed_particles, peak_rock_pressure_pa, peak_rock_compressive_syy_pa,
                peak_water_pressure_pa, peak_strain_rate_1_s, particles, steps, pair_evaluations,
                mass_drift_rel, momentum_drift_rel, energy_growth_rel FROM runs ORDER BY key",
        &mut out,
    );
    q("SELECT * FROM history ORDER BY key, t_us", &mut out);
    q(
        "SELECT * FROM probe_samples ORDER BY key, probe, t_us",
        &mut out,
    );
    q("SELECT * FROM final_states ORDER BY key", &mut out);
    q(
        "SELECT key, study, label, params_json FROM study_runs ORDER BY key",
        &mut out,
    );
    out
}

/// A study on the coarse test block (12 × 3 mm granite at 0.5 mm, 6 mm jet at 1 mm, 0.2 mm
/// stand-off: ≈0.1 s a job at 0.3 µs) with the given end time and axes.
pub fn coarse_study(name: &str, end_time_us: f64, axes: Value) -> Value {
    json!({
        "name": name,
        "description": format!("{name}: integration test study"),
        "base": {
            "scene": { "jet_on_block": {
                "standoff_mm": 0.2, "rock_dx_mm": 0.5, "water_dx_mm": 1.0,
                "block_width_mm": 12, "block_depth_mm": 3, "jet_length_mm": 6
            } },
            "end_time_us": end_time_us
        },
        "axes": axes
    })
}

pub fn job(scene: SceneSpec, numerics: Numerics, end_time_us: f64) -> Job {
    Job {
        scene,
        numerics,
        end_time_us,
        output: OutputSpec::default(),
    }
}

pub fn run(job: &Job) -> JobResult {
    jetcut::engine::run_job(job, &mut |_| {}).expect("job runs")
}

/// Mean of `values`, panicking on an empty selection (a test selecting nothing is broken).
pub fn mean(values: &[f64], what: &str) -> f64 {
    assert!(!values.is_empty(), "no particles selected for {what}");
    values.iter().sum::<f64>() / values.len() as f64
}

/// The relative errors against the exact plane impact `exact` (velocity `v`) at time `t` [s]
/// of the particles of `f` that `keep(x_mm)` selects, in the two bands of
/// `tests/plane_impact_oracle.rs`: water pressure over 20–70 % of the way from the exact
/// interface to the exact shock front, rock −σyy over 20–70 % of c_p t below the interface.
pub fn impact_bands(
    f: &FinalState,
    exact: &ImpactSolution,
    v: f64,
    t: f64,
    keep: impl Fn(f64) -> bool,
) -> (Vec<f64>, Vec<f64>) {
    let y_int = -exact.interface_velocity_m_s * t * 1e3;
    let y_shock = (exact.shock_speed_m_s - v) * t * 1e3;
    let l_rock = exact.solid_wave_speed_m_s * t * 1e3;
    let p = exact.pressure_pa;
    let (mut wp, mut rs) = (Vec::new(), Vec::new());
    for k in 0..f.x_mm.len() {
        let y = f.y_mm[k];
        if !keep(f.x_mm[k]) {
            continue;
        }
        match f.bodies[f.body[k] as usize].as_str() {
            "water"
                if y > y_int + 0.2 * (y_shock - y_int) && y < y_int + 0.7 * (y_shock - y_int) =>
            {
                wp.push(f.pressure_pa[k] / p - 1.0)
            }
            "rock" if y < y_int - 0.2 * l_rock && y > y_int - 0.7 * l_rock => {
                rs.push(-f.syy_pa[k] / p - 1.0)
            }
            _ => {}
        }
    }
    (wp, rs)
}

/// The job's result on `threads` threads as JSON, the timings (which differ run to run) zeroed,
/// and its particle count: what a bit-identity check compares.
pub fn run_on_threads(job: &Job, threads: usize) -> (String, u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut r = pool.install(|| run(job));
    r.run.wall_time_s = 0.0;
    r.run.setup_time_s = 0.0;
    r.run.pair_evaluations_per_s = 0.0;
    (serde_json::to_string(&r).unwrap(), r.run.particles)
}
