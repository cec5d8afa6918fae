//! Verification 1: the periodic plane impact reproduces the exact 1D impact solution
//! (Rankine–Hugoniot shock in the water, elastic impedance ρ_s c_p in the rock) on both
//! sides of the interface, for every water EOS and both coupling modes, at 100, 300, 885,
//! 1234 and 2000 m/s (the threshold region to beyond the paper's jet).
//!
//! Measured quantity: at 4 µs after contact, the water pressure over the middle half of the
//! shocked layer (from 20 % to 70 % of the way from the exact interface position to the exact
//! shock front) and the rock −σyy over the middle half of the loaded rock (20 % to 70 % of
//! c_p t below the interface), each relative to the exact contact pressure. Two errors per
//! side: the band mean (the contact pressure the scheme transmits) and the RMS of the
//! particle errors in the band, a norm that the ringing behind a shock in a linear acoustic
//! medium cannot cancel in.
//!
//! Tolerance 3 % on both means at water/rock spacing 0.25/0.125 mm, at every velocity. Under
//! refinement from 0.5/0.25 to 0.25/0.125 mm the larger RMS of the two sides must shrink, and
//! so must the energy defect `|E_end/E_0 − 1|` (the work of the coupling across the
//! fluid–solid velocity jump, which neither side stores: first order in the spacing). With
//! monolithic coupling energy must never grow; with interface stress its growth must fall
//! under refinement.

mod common;

use jetcut::engine::job::{Coupling, Numerics};
use jetcut::engine::material::{EosKind, Fluid, FluidSpec, Solid};
use jetcut::engine::oracle;
use jetcut::engine::scene::{PlaneImpact, SceneSpec};

/// The velocities of the matrix [m/s]: the threshold region to beyond the paper's jet.
const VELOCITIES: [f64; 5] = [100.0, 300.0, 885.0, 1234.0, 2000.0];
const T_US: f64 = 4.0;
/// Initial gap [mm]: bodies interact only once their surfaces meet (`tests/contact.rs`), so
/// the gap only costs flight time.
const GAP_MM: f64 = 0.1;

/// Errors of one run.
#[derive(Debug, Clone, Copy)]
struct Errors {
    /// Band means, relative.
    water: f64,
    rock: f64,
    /// Band RMS, relative.
    water_rms: f64,
    rock_rms: f64,
    /// `|E_end/E_0 − 1|`.
    energy_defect: f64,
    /// Largest relative growth of the total energy over the run.
    energy_growth: f64,
}

impl Errors {
    fn rms(&self) -> f64 {
        self.water_rms.max(self.rock_rms)
    }
}

fn errors(eos: EosKind, coupling: Coupling, v: f64, water_dx_mm: f64, rock_dx_mm: f64) -> Errors {
    let water = FluidSpec {
        eos,
        ..Default::default()
    };
    let pi = PlaneImpact {
        velocity_m_s: v,
        gap_mm: GAP_MM,
        water_dx_mm,
        rock_dx_mm,
        water: water.clone(),
        ..Default::default()
    };
    let exact = oracle::plane_impact(&Fluid::from_spec(&water), &Solid::from_spec(&pi.rock), v);
    let numerics = Numerics {
        coupling,
        ..Default::default()
    };
    let r = common::run(&common::job(SceneSpec::PlaneImpact(pi), numerics, T_US));
    let f = r.final_state.expect("final state");
    let t = r.run.final_time_us * 1e-6;
    let p = exact.pressure_pa;
    let (wp, rs) = common::impact_bands(&f, &exact, v, t, |_| true);
    let rms = |v: &[f64], what: &str| {
        let sq: Vec<f64> = v.iter().map(|e| e * e).collect();
        common::mean(&sq, what).sqrt()
    };
    if coupling == Coupling::Monolithic {
        // Every pair's pressure work within one phase is stored as compression energy; what
        // the fluid–solid pairs do across their velocity jump only ever leaves the budget.
        assert!(
            r.energy.max_growth_rel < 1e-9,
            "{eos:?}/{coupling:?}: energy grew by {:e}",
            r.energy.max_growth_rel
        );
    }
    let e = Errors {
        water: common::mean(&wp, "water band"),
        rock: common::mean(&rs, "rock band"),
        water_rms: rms(&wp, "water band"),
        rock_rms: rms(&rs, "rock band"),
        energy_defect: (r.energy.final_total_j_m / r.energy.initial_total_j_m - 1.0).abs(),
        energy_growth: r.energy.max_growth_rel,
    };
    eprintln!(
        "{eos:?} {coupling:?} {v} m/s {water_dx_mm}/{rock_dx_mm} mm: exact {:.4} GPa, water {:+.2} % \
         (RMS {:.2} %), rock {:+.2} % (RMS {:.2} %), energy defect {:.2} %, growth {:.2e}",
        p / 1e9,
        e.water * 100.0,
        e.water_rms * 100.0,
        e.rock * 100.0,
        e.rock_rms * 100.0,
        e.energy_defect * 100.0,
        e.energy_growth
    );
    e
}

/// Every velocity of the matrix: all failures are collected and reported together.
fn check(eos: EosKind, coupling: Coupling) {
    let mut failures = Vec::new();
    for v in VELOCITIES {
        let c = errors(eos, coupling, v, 0.5, 0.25);
        let f = errors(eos, coupling, v, 0.25, 0.125);
        let mut fail = |ok: bool, what: String| {
            if !ok {
                failures.push(format!("{v} m/s: {what}"));
            }
        };
        fail(
            f.water.abs() < 0.03,
            format!("water pressure off by {:.2} %", f.water * 100.0),
        );
        fail(
            f.rock.abs() < 0.03,
            format!("rock −σyy off by {:.2} %", f.rock * 100.0),
        );
        fail(
            f.rms() < c.rms(),
            format!(
                "RMS error did not shrink under refinement: {:.4} → {:.4}",
                c.rms(),
                f.rms()
            ),
        );
        if coupling == Coupling::InterfaceStress {
            // The ghost stress is not the stress of any material whose energy is stored, so
            // the interface pairs can do net positive work; it must vanish with the spacing
            // (first order: 1.15 % → 0.57 % with Tait water at 885 m/s). At 100 m/s it falls
            // only by 0.81–0.84 per halving (2.5–2.7 % → 2.1–2.2 %), a known limit of the
            // coupling there (README): it must still fall.
            let rate = if v < 300.0 { 1.0 } else { 0.7 };
            fail(
                f.energy_growth < (rate * c.energy_growth).max(1e-9),
                format!(
                    "energy growth did not fall under refinement: {:.2e} → {:.2e}",
                    c.energy_growth, f.energy_growth
                ),
            );
        }
        fail(
            f.energy_defect < c.energy_defect,
            format!(
                "energy defect did not shrink under refinement: {:.4} → {:.4}",
                c.energy_defect, f.energy_defect
            ),
        );
    }
    assert!(
        failures.is_empty(),
        "{eos:?}/{coupling:?}:\n{}",
        failures.join("\n")
    );
}

#[test]
fn linear_monolithic() {
    check(EosKind::Linear, Coupling::Monolithic);
}
#[test]
fn tait_monolithic() {
    check(EosKind::Tait, Coupling::Monolithic);
}
#[test]
fn mie_gruneisen_monolithic() {
    check(EosKind::MieGruneisen, Coupling::Monolithic);
}
#[test]
fn linear_interface_stress() {
    check(EosKind::Linear, Coupling::InterfaceStress);
}
#[test]
fn tait_interface_stress() {
    check(EosKind::Tait, Coupling::InterfaceStress);
}
#[test]
fn mie_gruneisen_interface_stress() {
    check(EosKind::MieGruneisen, Coupling::InterfaceStress);
}

/// A third, finer resolution for `interface_stress` (about 2 min; `cargo test --release --
/// --ignored`): the RMS error and the energy defect keep shrinking.
#[test]
#[ignore]
fn linear_interface_stress_finest() {
    let m = errors(
        EosKind::Linear,
        Coupling::InterfaceStress,
        885.0,
        0.25,
        0.125,
    );
    let f = errors(
        EosKind::Linear,
        Coupling::InterfaceStress,
        885.0,
        0.125,
        0.0625,
    );
    assert!(f.rms() < m.rms(), "{m:?} → {f:?}");
    assert!(f.energy_defect < m.energy_defect, "{m:?} → {f:?}");
    assert!(f.water.abs() < 0.03 && f.rock.abs() < 0.03, "{f:?}");
}
