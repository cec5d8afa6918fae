//! Plate impact and spall: damage only where the physics puts it (issue 19, point 3).
//!
//! A granite flyer of thickness d = 2 mm hits a granite target of thickness D = 10 mm at v
//! (periodic in x, 1 mm wide, 0.125 mm spacing). Exact 1D elasticity: a square compressive
//! pulse of amplitude σ = ρ c_p v/2 and length 2d runs through the target; it reflects at the
//! target's free rear face as tension, and the two meet first at the spall plane, d above the
//! rear face (y = −D + d), at t = (D + d)/c_p, where the tension reaches σ. Before that time
//! there is no tension anywhere; the static spall threshold is v = 2σt/(ρ c_p) = 1.71 m/s.

mod common;

use jetcut::engine::job::{FinalState, Job, JobResult, Numerics, OutputSpec, ViscosityExpansion};
use jetcut::engine::scene::SceneSpec;
use serde_json::json;

const D_MM: f64 = 10.0;
const FLYER_MM: f64 = 2.0;
const DX_MM: f64 = 0.125;
const RHO: f64 = 2500.0;
const SIGMA_T: f64 = 10.7e6;

fn c_p() -> f64 {
    let (k, g) = (52e9 / 1.5, 52e9 / 2.5);
    ((k + 4.0 * g / 3.0) / RHO).sqrt()
}

/// The exact meeting time of the release waves at the spall plane [µs].
fn t_spall_us() -> f64 {
    (D_MM + FLYER_MM) * 1e-3 / c_p() * 1e6
}

fn plate_impact(
    v: f64,
    failure: &str,
    end_us: f64,
    snapshot_us: Option<f64>,
    num: Numerics,
) -> JobResult {
    plate_impact_at(v, failure, end_us, snapshot_us, num, DX_MM, 1.0)
}

/// [`plate_impact`] at spacing `dx` [mm] on a periodic strip `width` [mm] wide.
fn plate_impact_at(
    v: f64,
    failure: &str,
    end_us: f64,
    snapshot_us: Option<f64>,
    num: Numerics,
    dx: f64,
    width: f64,
) -> JobResult {
    let rect =
        |y0: f64, y1: f64| json!({ "rectangle": { "x_mm": [0.0, width], "y_mm": [y0, y1] } });
    let scene = json!({ "bodies": {
        "materials": { "granite": { "solid": { "failure": failure } } },
        "bodies": [
            { "name": "target", "material": "granite", "shape": rect(-D_MM, 0.0), "spacing_mm": dx },
            { "name": "flyer", "material": "granite", "shape": rect(0.0, FLYER_MM),
              "spacing_mm": dx, "velocity_m_s": [0.0, -v] }
        ],
        "periodic_x_mm": [0.0, width],
        "time_origin": "start"
    } });
    common::run(&Job {
        scene: serde_json::from_value::<SceneSpec>(scene).expect("scene parses"),
        numerics: num,
        end_time_us: end_us,
        output: OutputSpec {
            snapshot_interval_us: snapshot_us,
            ..Default::default()
        },
    })
}

/// Largest σyy (tension positive) of the target's particles with reference y in `ys` [Pa].
fn max_tension(f: &FinalState, ys: std::ops::Range<f64>) -> f64 {
    (0..f.x_mm.len())
        .filter(|&k| ys.contains(&f.y0_mm[k]))
        .map(|k| f.syy_pa[k])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Elastic plate impact at 10 m/s: the tension the lattice rings into before the release
/// waves meet (exact: none), and the spall-plane tension after (exact: ρ c_p v/2), each
/// relative to the pulse amplitude. With the viscosity acting on receding solid pairs too
/// (the default) the ringing is 3.7 % and the spall tension 1.01; with compression-only
/// viscosity 13 % and 1.18. Tolerances: ringing ≤ 5 %, spall tension within 3 %.
#[test]
fn an_elastic_plate_impact_rings_little_and_gives_the_exact_spall_tension() {
    let v = 10.0;
    let amplitude = RHO * c_p() * v / 2.0;
    let ts = t_spall_us();
    let measure = |num: Numerics| {
        let r = plate_impact(v, "none", 1.3 * ts, Some(0.02), num);
        let ringing = r
            .snapshots
            .iter()
            .filter(|s| s.t_us < 0.97 * ts)
            .map(|s| max_tension(s, f64::NEG_INFINITY..f64::INFINITY))
            .fold(0.0, f64::max)
            / amplitude;
        let spall = r
            .snapshots
            .iter()
            .map(|s| max_tension(s, -D_MM + 0.5 * FLYER_MM..-D_MM + 2.0 * FLYER_MM))
            .fold(0.0, f64::max)
            / amplitude;
        (ringing, spall)
    };
    let (ringing, spall) = measure(Numerics::default());
    let (old_ringing, old_spall) = measure(Numerics {
        viscosity_expansion: ViscosityExpansion::None,
        ..Default::default()
    });
    eprintln!(
        "ringing before the spall time {ringing:.4} (compression-only viscosity {old_ringing:.4}); \
         spall tension {spall:.4} ({old_spall:.4}) of ρ c_p v/2"
    );
    assert!(
        ringing <= 0.05,
        "tension before the spall time: {ringing:.4} of the amplitude"
    );
    assert!(
        (spall - 1.0).abs() <= 0.03,
        "spall tension {spall:.4} of ρ c_p v/2"
    );
    // The measurement sees the ringing it is meant to catch.
    assert!(old_ringing > 2.0 * ringing, "{old_ringing} vs {ringing}");
}

/// The reference rows (y0) of the failed particles of `body`.
fn failed_rows(r: &JobResult, body: &str) -> Vec<f64> {
    let f = r.final_state.as_ref().expect("final state");
    let b = f.bodies.iter().position(|x| x == body).unwrap() as u16;
    let mut ys: Vec<f64> = (0..f.x_mm.len())
        .filter(|&k| f.body[k] == b && f.damage[k] >= 1.0)
        .map(|k| f.y0_mm[k])
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    ys
}

/// Mohr–Coulomb (instantaneous, static σt), Grady–Kipp (rate-dependent) and the default
/// Grady–Kipp with the Collins strength on the plate impact at multiples of the static
/// threshold, run to 1.05 (D + 2d)/c_p.
///
/// Held: below the threshold nothing fails; just above it (1.2×) Mohr–Coulomb fails within
/// one kernel support (2h = 0.375 mm) of the spall plane; up to 20× (Mohr–Coulomb) and 50×
/// (both Grady–Kipp models, whose dynamic threshold lies between 2× and 5× here; with the
/// Collins strength −8.56…−7.19 mm at 5× to −9.56…−6.06 mm at 50×) nothing fails in the
/// flyer or within 4 mm of the impact face, and the failed zone straddles the spall plane.
/// Not held (measured, see docs/physics.md): the failed zone widens with the amplitude,
/// Mohr–Coulomb ±0.56 mm at 2× to [−9.81, −5.56] mm at 50× (and 4 flyer rows), Grady–Kipp
/// [−8.56, −7.19] at 5× to [−9.56, −6.06] at 50×: a failed particle of the symmetric SPH
/// stress divergence still passes its neighbours' tension on, so a crack relieves the stress
/// only once it is wider than the support.
#[test]
fn spall_damage_forms_at_the_spall_plane_and_not_at_the_impact_face() {
    let threshold = 2.0 * SIGMA_T / (RHO * c_p());
    let end = 1.05 * (D_MM + 2.0 * FLYER_MM) * 1e-3 / c_p() * 1e6;
    let plane = -D_MM + FLYER_MM;
    let support = 3.0 * DX_MM;
    for (failure, multiples) in [
        ("mohr_coulomb", &[0.8, 1.2, 2.0, 5.0, 10.0, 20.0][..]),
        ("grady_kipp", &[0.8, 1.2, 2.0, 5.0, 10.0, 20.0, 50.0][..]),
        (
            "grady_kipp_collins",
            &[0.8, 1.2, 2.0, 5.0, 10.0, 20.0, 50.0][..],
        ),
    ] {
        for &k in multiples {
            let mut r = plate_impact(k * threshold, failure, end, None, Numerics::default());
            r.snapshots.clear();
            let target = failed_rows(&r, "target");
            let flyer = failed_rows(&r, "flyer");
            eprintln!(
                "{failure} {k}×: target rows {:?}..{:?}, flyer {}",
                target.first(),
                target.last(),
                flyer.len()
            );
            assert!(
                flyer.is_empty(),
                "{failure} {k}×: flyer rows {flyer:?} failed"
            );
            if k < 1.0 {
                assert!(target.is_empty(), "{failure} {k}×: {target:?} failed");
                continue;
            }
            if failure == "mohr_coulomb" || k >= 5.0 {
                assert!(!target.is_empty(), "{failure} {k}×: no spall");
            } else {
                // The rate-dependent models' dynamic threshold lies between 2× and 5× here.
                assert!(target.is_empty(), "{failure} {k}×: spalled {target:?}");
            }
            if failure == "mohr_coulomb" && k <= 1.2 {
                assert!(
                    target.iter().all(|y| (y - plane).abs() <= support),
                    "{failure} {k}×: failed rows {target:?}, spall plane {plane}"
                );
            }
            if let (Some(lo), Some(hi)) = (target.first(), target.last()) {
                assert!(
                    *hi < -4.0 && *lo <= plane + support && *hi >= plane - support,
                    "{failure} {k}×: failed rows {lo}..{hi}, spall plane {plane}"
                );
            }
        }
    }
}

/// The failed zone of a spall converges to the spall plane under refinement: the smeared
/// release fronts (their 10–90 % rise spans ~1.6 mm after 6 mm at 0.125 mm, the dissipation
/// growing as √(h L)) fail the rock wherever their overlap passes the strength, so the zone
/// narrows with the spacing instead of being one support wide at every amplitude. Measured
/// (failed-cell extent, rock 0.25 / 0.125 / 0.0625 mm): Mohr–Coulomb 5×: 3.25 / 2.50 / 1.62 mm,
/// 20×: 5.25 / 3.75 / 2.69 mm; `grady_kipp_collins` 5×: 1.75 / 1.50 / 1.06 mm, 20×: 4.00 /
/// 2.88 / 2.06 mm, every zone containing the spall plane (observed order ≈ 0.5, the √h of the
/// fronts' diffusion). Held: the zone contains the plane, narrows by at least 10 % per halving
/// and by at least 30 % over the two.
#[test]
fn the_spall_zone_narrows_to_the_spall_plane_under_refinement() {
    let threshold = 2.0 * SIGMA_T / (RHO * c_p());
    let end = 1.05 * (D_MM + 2.0 * FLYER_MM) * 1e-3 / c_p() * 1e6;
    let plane = -D_MM + FLYER_MM;
    for failure in ["mohr_coulomb", "grady_kipp_collins"] {
        for k in [5.0, 20.0] {
            let widths: Vec<f64> = [0.25, 0.125, 0.0625]
                .iter()
                .map(|&dx| {
                    let r = plate_impact_at(
                        k * threshold,
                        failure,
                        end,
                        None,
                        Numerics::default(),
                        dx,
                        (8.0 * dx).max(1.0),
                    );
                    let rows = failed_rows(&r, "target");
                    let (lo, hi) = (rows[0] - dx / 2.0, rows[rows.len() - 1] + dx / 2.0);
                    assert!(
                        lo <= plane && hi >= plane,
                        "{failure} {k}× at {dx} mm: failed [{lo}, {hi}] misses the plane {plane}"
                    );
                    hi - lo
                })
                .collect();
            eprintln!("{failure} {k}×: failed zone {widths:?} mm");
            for w in widths.windows(2) {
                assert!(
                    w[1] < 0.9 * w[0],
                    "{failure} {k}×: the zone does not narrow: {widths:?}"
                );
            }
            assert!(
                widths[2] < 0.7 * widths[0],
                "{failure} {k}×: the zone narrows too little: {widths:?}"
            );
        }
    }
}
