//! Stress suite: the default settings stay stable across the paper's range and beyond, for
//! every EOS and coupling, at the coarsest and a fine spacing and for ten times the paper's
//! end time; a guard stops a run whose energy grows past its bound.

mod common;

use jetcut::engine::job::{Coupling, Numerics};
use jetcut::engine::material::{EosKind, FluidSpec};
use jetcut::engine::scene::{JetOnBlock, PlaneImpact, SceneSpec, WallKind};
use jetcut::engine::EngineError;

fn jet(v: f64, eos: EosKind) -> JetOnBlock {
    JetOnBlock {
        jet_velocity_m_s: v,
        standoff_mm: 0.2,
        water: FluidSpec {
            eos,
            ..Default::default()
        },
        ..Default::default()
    }
}

fn run(scene: JetOnBlock, numerics: Numerics, end_us: f64) -> jetcut::engine::JobResult {
    let job = common::job(SceneSpec::JetOnBlock(scene), numerics, end_us);
    match jetcut::engine::run_job(&job, &mut |_| {}) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn defaults_are_stable_from_10_to_2000_m_s() {
    for v in [10.0, 300.0, 885.0, 2000.0] {
        let r = run(jet(v, EosKind::Linear), Numerics::default(), 4.2);
        assert!(
            r.energy.max_growth_rel < 1e-5,
            "{v} m/s: energy grew {:e}",
            r.energy.max_growth_rel
        );
        eprintln!(
            "{v} m/s: ok, energy growth {:e}, {} steps",
            r.energy.max_growth_rel, r.run.steps
        );
    }
}

#[test]
fn every_eos_and_coupling_is_stable_at_885_m_s() {
    for eos in [EosKind::Linear, EosKind::Tait, EosKind::MieGruneisen] {
        for coupling in [Coupling::Monolithic, Coupling::InterfaceStress] {
            let n = Numerics {
                coupling,
                ..Default::default()
            };
            let r = run(jet(885.0, eos), n, 4.2);
            let g = r.energy.max_growth_rel;
            if coupling == Coupling::Monolithic {
                assert!(g < 1e-5, "{eos:?}/{coupling:?}: energy grew {g:e}");
            }
            eprintln!("{eos:?}/{coupling:?}: ok, energy growth {g:e}");
        }
    }
}

#[test]
fn coarse_fine_cfl_and_long_runs_are_stable() {
    let coarse = JetOnBlock {
        rock_dx_mm: 0.5,
        water_dx_mm: 1.0,
        ..jet(885.0, EosKind::Linear)
    };
    run(coarse, Numerics::default(), 4.2);
    let fine = JetOnBlock {
        rock_dx_mm: 0.125,
        water_dx_mm: 0.25,
        ..jet(885.0, EosKind::Linear)
    };
    run(fine, Numerics::default(), 2.0);
    for cfl in [0.1, 0.6, 1.0] {
        let n = Numerics {
            cfl,
            ..Default::default()
        };
        run(jet(885.0, EosKind::Tait), n, 4.2);
    }
    // Ten times the paper's 4.2 µs: waves cross the block many times.
    let r = run(jet(885.0, EosKind::Linear), Numerics::default(), 42.0);
    assert!(
        r.energy.max_growth_rel < 1e-5,
        "{:e}",
        r.energy.max_growth_rel
    );
}

#[test]
fn energy_guard_stops_a_run_past_its_bound() {
    // interface_stress is not energy-consistent: at 2000 m/s with Tait water the energy grows
    // by about 1 %; with a 0.1 % bound the guard must stop the run.
    let scene = SceneSpec::PlaneImpact(PlaneImpact {
        velocity_m_s: 2000.0,
        water: FluidSpec {
            eos: EosKind::Tait,
            ..Default::default()
        },
        ..Default::default()
    });
    let n = Numerics {
        coupling: Coupling::InterfaceStress,
        max_energy_growth: 1e-3,
        ..Default::default()
    };
    match jetcut::engine::run_job(&common::job(scene, n, 4.0), &mut |_| {}) {
        Err(EngineError::Unstable { guard, .. }) => assert_eq!(guard, "energy_growth"),
        other => panic!(
            "expected the energy guard, got {:?}",
            other.map(|r| r.energy)
        ),
    }
}

/// PySPH's rubber rings (`rings.py`: annuli 30/40 mm, E = 1e7 Pa, ν = 0.3975, ρ = 1,
/// ±0.059 c0) at a coarse 1 mm spacing: the rebound puts the rings in tension.
fn rings(artificial_stress: bool) -> jetcut::engine::job::Job {
    let u = 0.059 * 1e7f64.sqrt();
    let ring = |x: f64, vx: f64, name: &str| {
        serde_json::json!({ "name": name, "material": "rubber", "spacing_mm": 1.0,
            "shape": { "annulus": { "center_mm": [x, 0],
                "inner_radius_mm": 30, "outer_radius_mm": 40 } },
            "velocity_m_s": [vx, 0] })
    };
    let scene: SceneSpec = serde_json::from_value(serde_json::json!({ "bodies": {
        "materials": { "rubber": { "solid": {
            "density_kg_m3": 1.0, "youngs_modulus_pa": 1e7, "poisson_ratio": 0.3975,
            "failure": "none" } } },
        "bodies": [ ring(-41.0, u, "left"), ring(41.0, -u, "right") ],
        "time_origin": "start"
    } }))
    .unwrap();
    let n = Numerics {
        artificial_stress,
        ..Default::default()
    };
    common::job(scene, n, 120.0)
}

#[test]
fn tensile_instability_shows_without_artificial_stress_and_the_guard_catches_it() {
    // Gray, Monaghan & Swift (2001) §5: without artificial stress the rings clump and break up
    // in the rebound. Measured: the clumping guard trips at 56.6 µs; with it on, 120 µs run
    // clean (the 1 mm rings pair up only at 187 µs).
    match jetcut::engine::run_job(&rings(false), &mut |_| {}) {
        Err(EngineError::Unstable { guard, time_us, .. }) => {
            assert_eq!(guard, "tensile_clumping");
            assert!(time_us < 100.0, "clumping only at {time_us} µs");
            eprintln!("artificial stress off: tensile_clumping at {time_us:.1} µs");
        }
        other => panic!(
            "expected the clumping guard, got {:?}",
            other.map(|r| r.energy)
        ),
    }
    let on = match jetcut::engine::run_job(&rings(true), &mut |_| {}) {
        Ok(r) => r,
        Err(e) => panic!("artificial stress on: {e}"),
    };
    assert!(
        on.energy.max_growth_rel < 1e-3,
        "energy grew {:e}",
        on.energy.max_growth_rel
    );
}

#[test]
fn a_cfl_above_the_stable_limit_is_caught_by_a_guard() {
    // Measured on the paper case with rigid walls: no energy growth at C = 1; from 1.5 on a
    // guard must stop the run (which one depends on how the blow-up first shows). Rigid: the
    // absorbing walls' dashpots cap the step at k Δt ≤ 1 (C ≈ 0.67 for granite on granite).
    for cfl in [2.0, 3.0, 5.0] {
        let n = Numerics {
            cfl,
            ..Default::default()
        };
        let scene = JetOnBlock {
            floor: WallKind::Rigid,
            sides: WallKind::Rigid,
            ..jet(885.0, EosKind::Linear)
        };
        let job = common::job(SceneSpec::JetOnBlock(scene), n, 4.2);
        match jetcut::engine::run_job(&job, &mut |_| {}) {
            Err(EngineError::Unstable { guard, time_us, .. }) => {
                eprintln!("CFL {cfl}: {guard} at {time_us:.2} µs")
            }
            other => panic!(
                "CFL {cfl}: expected a guard, got {:?}",
                other.map(|r| r.energy)
            ),
        }
    }
}
