//! Verification 1: the periodic plane impact reproduces the exact 1D impact solution
//! (Rankine–Hugoniot shock in the water, the rock's own elastic shock: `engine::oracle`) on both
//! sides of the interface, for every water EOS and both coupling modes, at 100, 300, 885,
//! 1234 and 2000 m/s (the threshold region to beyond the paper's jet).
//!
//! Two measured quantities, each relative to the exact contact pressure:
//!
//! * **Bands**, at 4 µs after contact: the water pressure over the middle half of the shocked
//!   layer (from 20 % to 70 % of the way from the exact interface position to the exact shock
//!   front) and the rock −σyy over the middle half of the loaded rock (20 % to 70 % of c_p t
//!   below the interface). Two errors per side: the band mean (the contact pressure the scheme
//!   transmits) and the RMS of the particle errors in the band, a norm that the ringing behind
//!   a shock in a linear acoustic medium cannot cancel in. Tolerance 3 % on both means at
//!   water/rock spacing 0.25/0.125 mm, at every velocity. Under refinement from 0.5/0.25 to
//!   0.25/0.125 mm the larger RMS of the two sides must shrink, and so must the energy defect
//!   `|E_end/E_0 − 1|` (the work of the coupling across the fluid–solid velocity jump, which
//!   neither side stores: first order in the spacing). With monolithic coupling energy must
//!   never grow; with interface stress its growth must fall under refinement.
//! * **Contact-window peaks**, the metrics a study stores (`peak_water_pressure_pa`,
//!   `peak_rock_compressive_syy_pa`: the largest mean over time over a window of the jet's
//!   half-width, 2 mm here, against the surface). They include the layer within a kernel
//!   support of the interface, where the SPH sums straddle water and rock of different
//!   spacings (at 885 m/s the top rock rows read 0.51 and 0.87 of the bulk −σyy); that layer's
//!   share of the window is first order in the spacing. Tolerance 3 % (5 % for interface
//!   stress) at 0.25/0.125 mm, or, where that level misses it, at 0.125/0.0625 mm with the
//!   error shrinking on the way (CI runs that third level for the worst miss of each EOS and
//!   coupling and holds the others within 1.5 times the tolerance at 0.25/0.125 mm; every
//!   miss: `window_peaks_one_level_finer`, ignored, 8.4 min on 2 cores); the larger of the two sides' errors must shrink from
//!   0.5/0.25 mm; and each peak must be an inside-the-run value, not a still-rising window's:
//!   the window mean reaches 98 % of its peak within the first three quarters of the run.

mod common;

use jetcut::engine::job::{Coupling, InterfaceViscosity, Numerics};
use jetcut::engine::material::{EosKind, Fluid, FluidSpec, Solid};
use jetcut::engine::oracle::{self, ImpactSolution};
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
    /// Contact-window peaks, relative.
    window_water: f64,
    window_rock: f64,
    /// Largest window mean in the first three quarters of the run over its peak.
    plateau_water: f64,
    plateau_rock: f64,
}

impl Errors {
    fn rms(&self) -> f64 {
        self.water_rms.max(self.rock_rms)
    }
    fn window(&self) -> f64 {
        self.window_water.abs().max(self.window_rock.abs())
    }
}

/// The plane impact of the matrix and its exact 1D solution.
fn impact(
    eos: EosKind,
    v: f64,
    water_dx_mm: f64,
    rock_dx_mm: f64,
) -> (PlaneImpact, ImpactSolution) {
    let water = FluidSpec {
        eos,
        ..Default::default()
    };
    let mut pi = PlaneImpact {
        velocity_m_s: v,
        gap_mm: GAP_MM,
        water_dx_mm,
        rock_dx_mm,
        water: water.clone(),
        ..Default::default()
    };
    let exact = oracle::plane_impact(&Fluid::from_spec(&water), &Solid::from_spec(&pi.rock), v);
    // A water column deep enough that the shock does not reach its free top within the run,
    // with a quarter to spare: at 2000 m/s Mie–Grüneisen's shock (4.4 km/s) crossed the
    // template's 16 mm at 3.6 µs, and the release from the top fell into the water band.
    let depth = 1.25 * exact.shock_speed_m_s * T_US * 1e-3;
    pi.water_depth_mm = pi.water_depth_mm.max(depth.ceil());
    (pi, exact)
}

fn errors(eos: EosKind, coupling: Coupling, v: f64, water_dx_mm: f64, rock_dx_mm: f64) -> Errors {
    let numerics = Numerics {
        coupling,
        ..Default::default()
    };
    errors_with(eos, numerics, v, water_dx_mm, rock_dx_mm)
}

fn errors_with(
    eos: EosKind,
    numerics: Numerics,
    v: f64,
    water_dx_mm: f64,
    rock_dx_mm: f64,
) -> Errors {
    let coupling = numerics.coupling;
    let (pi, exact) = impact(eos, v, water_dx_mm, rock_dx_mm);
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
        // Every pair's pressure work within one phase is stored as compression energy; the
        // rock stress's share of the fluid–solid pair force is not (the rock's density and
        // stress follow its own continuum), so those pairs can do net work of either sign.
        // Measured (300 m/s, Tait, 0.125/0.0625 mm): −0.28 % at contact, then a steady rise
        // of ~6e-4 per µs to 1.4e-4 above E_0 at 4 µs (Mie–Grüneisen 1.5e-4; 1.7e-4 at half
        // the time step, so not the integrator). At the coarser spacings the contact loss
        // is larger and the energy never exceeds E_0.
        let bound = if water_dx_mm < 0.2 { 5e-4 } else { 1e-9 };
        assert!(
            r.energy.max_growth_rel < bound,
            "{eos:?}/{coupling:?} {v} m/s {water_dx_mm}/{rock_dx_mm} mm: energy grew by {:e}",
            r.energy.max_growth_rel
        );
    }
    let m = &r.metrics;
    let peak = |v: Option<f64>, what: &str| v.unwrap_or_else(|| panic!("no {what} window peak"));
    let (pw, pr) = (
        peak(m.peak_water_pressure_pa, "water"),
        peak(m.peak_rock_compressive_syy_pa, "rock"),
    );
    let early = |f: &dyn Fn(&jetcut::engine::job::HistoryRow) -> Option<f64>| {
        r.history
            .iter()
            .filter(|h| h.t_us <= 0.75 * T_US)
            .filter_map(f)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let e = Errors {
        window_water: pw / p - 1.0,
        window_rock: pr / p - 1.0,
        plateau_water: early(&|h| h.axis_water_pressure_pa) / pw,
        plateau_rock: early(&|h| h.axis_rock_compressive_syy_pa) / pr,
        water: common::mean(&wp, "water band"),
        rock: common::mean(&rs, "rock band"),
        water_rms: rms(&wp, "water band"),
        rock_rms: rms(&rs, "rock band"),
        energy_defect: (r.energy.final_total_j_m / r.energy.initial_total_j_m - 1.0).abs(),
        energy_growth: r.energy.max_growth_rel,
    };
    eprintln!(
        "{eos:?} {coupling:?} {v} m/s {water_dx_mm}/{rock_dx_mm} mm: exact {:.4} GPa, water {:+.2} % \
         (RMS {:.2} %), rock {:+.2} % (RMS {:.2} %), energy defect {:.2} %, growth {:.2e}; \
         window peaks water {:+.2} % (plateau {:.3}), rock {:+.2} % (plateau {:.3})",
        p / 1e9,
        e.water * 100.0,
        e.water_rms * 100.0,
        e.rock * 100.0,
        e.rock_rms * 100.0,
        e.energy_defect * 100.0,
        e.energy_growth,
        e.window_water * 100.0,
        e.plateau_water,
        e.window_rock * 100.0,
        e.plateau_rock,
    );
    e
}

/// Every velocity of the matrix: all failures are collected and reported together. The
/// worst case whose window peaks miss the tolerance at 0.25/0.125 mm also runs at
/// 0.125/0.0625 mm, where they must be within it; with `all_finer` every such case does
/// (`cargo test --release -- --ignored`: 8.4 min on 2 cores, too long for CI).
fn check(eos: EosKind, coupling: Coupling, all_finer: bool) {
    let tol = if coupling == Coupling::InterfaceStress {
        0.05
    } else {
        0.03
    };
    let mut failures = Vec::new();
    let mut misses: Vec<(f64, Errors)> = Vec::new();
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
        // Contact-window peaks.
        fail(
            f.window() < c.window(),
            format!(
                "window peak error did not shrink under refinement: {:.4} → {:.4}",
                c.window(),
                f.window()
            ),
        );
        let mut plateau = |e: &Errors, level: &str| {
            fail(
                e.plateau_water >= 0.98 && e.plateau_rock >= 0.98,
                format!(
                    "{level}: a window peak is still rising at the end (water {:.3}, rock {:.3} of \
                     the peak reached in the first 3/4 of the run)",
                    e.plateau_water, e.plateau_rock
                ),
            );
        };
        plateau(&f, "0.25/0.125 mm");
        fail(
            f.window() < 1.5 * tol,
            format!(
                "window peaks water {:+.2} %, rock {:+.2} % at 0.25/0.125 mm, beyond 1.5 times \
                 the tolerance",
                f.window_water * 100.0,
                f.window_rock * 100.0
            ),
        );
        if f.window() > tol {
            misses.push((v, f));
        }
    }
    if !all_finer {
        // The worst miss only.
        misses.sort_by(|a, b| b.1.window().total_cmp(&a.1.window()));
        misses.truncate(1);
    }
    for (v, f) in misses {
        let ff = errors(eos, coupling, v, 0.125, 0.0625);
        let mut fail = |ok: bool, what: String| {
            if !ok {
                failures.push(format!("{v} m/s: {what}"));
            }
        };
        fail(
            ff.window() <= tol && ff.window() < f.window(),
            format!(
                "window peaks off by water {:+.2} %, rock {:+.2} % at 0.25/0.125 mm and \
                 water {:+.2} %, rock {:+.2} % at 0.125/0.0625 mm",
                f.window_water * 100.0,
                f.window_rock * 100.0,
                ff.window_water * 100.0,
                ff.window_rock * 100.0
            ),
        );
        fail(
            ff.plateau_water >= 0.98 && ff.plateau_rock >= 0.98,
            format!(
                "0.125/0.0625 mm: a window peak is still rising at the end (water {:.3}, \
                 rock {:.3})",
                ff.plateau_water, ff.plateau_rock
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
    check(EosKind::Linear, Coupling::Monolithic, false);
}
#[test]
fn tait_monolithic() {
    check(EosKind::Tait, Coupling::Monolithic, false);
}
#[test]
fn mie_gruneisen_monolithic() {
    check(EosKind::MieGruneisen, Coupling::Monolithic, false);
}
#[test]
fn linear_interface_stress() {
    check(EosKind::Linear, Coupling::InterfaceStress, false);
}
#[test]
fn tait_interface_stress() {
    check(EosKind::Tait, Coupling::InterfaceStress, false);
}
#[test]
fn mie_gruneisen_interface_stress() {
    check(EosKind::MieGruneisen, Coupling::InterfaceStress, false);
}

/// The matrix with the third level for the window peaks that miss at 0.25/0.125 mm.
#[test]
#[ignore]
fn window_peaks_one_level_finer() {
    for coupling in [Coupling::Monolithic, Coupling::InterfaceStress] {
        for eos in [EosKind::Linear, EosKind::Tait, EosKind::MieGruneisen] {
            check(eos, coupling, true);
        }
    }
}

/// The partition correction (`numerics.partition_correction`) with the shock switch
/// (`numerics.viscosity_switch`), for `coupling`: every case of the matrix at water/rock
/// 0.25/0.125 mm has its contact-window peaks within `tol` of the exact value (without the
/// correction the monolithic rock window reads −3.2 to −4.2 % at 100–300 m/s, the interface
/// layer), band means within `tol`, the worse window error smaller than at 0.5/0.25 mm where
/// that level misses `tol`, and energy never grows.
fn corrected_matrix(coupling: Coupling, tol: f64) {
    let mut failures = Vec::new();
    for eos in [EosKind::Linear, EosKind::Tait, EosKind::MieGruneisen] {
        let numerics = Numerics {
            coupling,
            partition_correction: true,
            viscosity_switch: true,
            ..Default::default()
        };
        for v in VELOCITIES {
            let f = errors_with(eos, numerics.clone(), v, 0.25, 0.125);
            let c = errors_with(eos, numerics.clone(), v, 0.5, 0.25);
            let mut fail = |ok: bool, what: String| {
                if !ok {
                    failures.push(format!("{eos:?} {v} m/s: {what}"));
                }
            };
            fail(
                f.window() < tol,
                format!(
                    "window peaks water {:+.2} %, rock {:+.2} %",
                    f.window_water * 100.0,
                    f.window_rock * 100.0
                ),
            );
            fail(
                f.water.abs() < tol && f.rock.abs() < tol,
                format!(
                    "band means water {:+.2} %, rock {:+.2} %",
                    f.water * 100.0,
                    f.rock * 100.0
                ),
            );
            // Where 0.5/0.25 mm misses the tolerance (monolithic: the rock window +12 to
            // +21 % at 100–2000 m/s for linear water, at 100–300 m/s for the others: a
            // start-up transient of the corrected layer, as deep as the window there)
            // refinement must bring the error down.
            fail(
                c.window() < tol || f.window() < c.window(),
                format!(
                    "window error did not shrink: {:.4} → {:.4}",
                    c.window(),
                    f.window()
                ),
            );
            fail(
                f.energy_growth < 1e-9 && c.energy_growth < 1e-9,
                format!(
                    "energy grew: {:.2e} / {:.2e}",
                    c.energy_growth, f.energy_growth
                ),
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{coupling:?}:\n{}",
        failures.join("\n")
    );
}

#[test]
fn partition_correction_monolithic() {
    corrected_matrix(Coupling::Monolithic, 0.03);
}

#[test]
fn partition_correction_interface_stress() {
    corrected_matrix(Coupling::InterfaceStress, 0.05);
}

/// `numerics.interface_viscosity = impedance`: with equal spacings of 0.5 mm (no spacing
/// jump, so no interface layer to offset anything), the mean ρ̄c̄ of a water–rock pair's
/// viscosity loads the rock at first contact beyond the exact value (linear water, 300 m/s:
/// rock window peak +11.1 %, 0.7 µs after contact); the two-sided impedance 2Z_iZ_j/(Z_i + Z_j)
/// of the acoustic contact solution keeps it within 3 % (+2.0 %), as at 0.25/0.25 mm
/// (−1.8 %). Energy never grows.
#[test]
fn impedance_viscosity_has_no_first_contact_overshoot() {
    let window = |viscosity: InterfaceViscosity, dx: f64| {
        let numerics = Numerics {
            interface_viscosity: viscosity,
            ..Default::default()
        };
        let e = errors_with(EosKind::Linear, numerics, 300.0, dx, dx);
        assert!(e.energy_growth < 1e-9, "{viscosity:?} {dx} mm: energy grew");
        e.window()
    };
    let mean = window(InterfaceViscosity::Mean, 0.5);
    let impedance = window(InterfaceViscosity::Impedance, 0.5);
    let fine = window(InterfaceViscosity::Impedance, 0.25);
    println!(
        "0.5/0.5 mm window error: mean {mean:.4}, impedance {impedance:.4}; 0.25/0.25 mm {fine:.4}"
    );
    assert!(
        mean > 0.08,
        "the mean form's overshoot is gone ({mean:.4}): the check cannot fail"
    );
    assert!(impedance < 0.03, "impedance: window error {impedance:.4}");
    assert!(
        fine < 0.03,
        "impedance at 0.25/0.25 mm: window error {fine:.4}"
    );
}

/// The largest water row mean (particles grouped by their initial row) more than 1 mm above
/// the exact interface, 3 µs after contact at water/rock 0.25/0.125 mm, relative to the exact
/// contact pressure, minus 1: the crest an undular shock front carries behind it.
fn crest(eos: EosKind, v: f64, switch: bool) -> f64 {
    let (pi, exact) = impact(eos, v, 0.25, 0.125);
    let numerics = Numerics {
        viscosity_switch: switch,
        ..Default::default()
    };
    let r = common::run(&common::job(SceneSpec::PlaneImpact(pi), numerics, 3.0));
    let f = r.final_state.expect("final state");
    let y_int = -exact.interface_velocity_m_s * r.run.final_time_us * 1e-3;
    let mut rows: std::collections::BTreeMap<i64, (f64, f64, f64)> = Default::default();
    for k in 0..f.x_mm.len() {
        if f.bodies[f.body[k] as usize] == "water" {
            let row = rows.entry((f.y0_mm[k] * 1e3).round() as i64).or_default();
            *row = (row.0 + f.y_mm[k], row.1 + f.pressure_pa[k], row.2 + 1.0);
        }
    }
    let top = rows
        .values()
        .filter(|(y, _, n)| y / n > y_int + 1.0)
        .map(|(_, p, n)| p / n)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        top.is_finite(),
        "{eos:?} {v} m/s: no water row more than 1 mm above the contact"
    );
    let c = top / exact.pressure_pa - 1.0;
    eprintln!(
        "{eos:?} {v} m/s, switch {switch}: crest {:+.2} %",
        c * 100.0
    );
    c
}

/// Shock fronts without a crest (`numerics.viscosity_switch`): behind Tait and Mie–Grüneisen
/// shocks at 300, 885 and 2000 m/s no water row reads 3 % or more above the exact contact
/// pressure (measured +1.4 to +2.7 %, the plateau's own offset included); the linear EOS's
/// front carries none either. With the switch off (the default) the same measure finds the
/// undular front's crest (+17 % at 885 m/s, Tait), so it can see one.
#[test]
fn shock_fronts_have_no_crest() {
    let mut failures = Vec::new();
    for eos in [EosKind::Tait, EosKind::MieGruneisen] {
        for v in [300.0, 885.0, 2000.0] {
            let c = crest(eos, v, true);
            if c >= 0.03 {
                failures.push(format!("{eos:?} {v} m/s: crest {:+.2} %", c * 100.0));
            }
        }
    }
    let c = crest(EosKind::Linear, 885.0, true);
    if c >= 0.03 {
        failures.push(format!("Linear 885 m/s: crest {:+.2} %", c * 100.0));
    }
    let off = crest(EosKind::Tait, 885.0, false);
    if off < 0.08 {
        failures.push(format!(
            "without the switch the crest is only {:+.2} %: the measure does not see it",
            off * 100.0
        ));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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
