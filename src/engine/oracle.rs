//! Exact 1D plane impact of a fluid half-space on an elastic solid half-space.
//!
//! A fluid moving at speed v hits a solid at rest. A shock runs back into the fluid and one
//! into the solid; the contact pressure p and the interface velocity u follow from
//!
//! * the solid's own elastic law under uniaxial strain, as the engine integrates it: pressure
//!   `K(x − 1)` (x = ρ/ρ_s) and the Jaumann-rate deviator `s_yy = −(4G/3) ln x`, so
//!   `−σ_yy = S(x) = K(x − 1) + (4G/3) ln x`. S is convex in the strain `1 − 1/x`, so the
//!   compression is a shock, and its Rankine–Hugoniot jump from rest gives the particle speed
//!   `u = √(S (1 − 1/x)/ρ_s)` (mass `ρ_s U = ρ (U − u)`, momentum `S = ρ_s U u`). For small u
//!   this is the linear impedance `S = ρ_s c_p u`, `c_p = √((K + 4G/3)/ρ_s)`; at 2000 m/s the
//!   stiffening raises the contact pressure by 0.6 % (linear water) and 1.4 % (Tait);
//! * the fluid's Rankine–Hugoniot jump for a particle-velocity change `up = v − u`:
//!   mass `ρ1 (Us − up) = ρ0 Us` and momentum `p = ρ0 Us up`, with `p = p_EOS(ρ1)` for a
//!   barotropic EOS (linear: `Us = (up + √(up² + 4c0²))/2`; Tait: solved numerically), and the
//!   Hugoniot `Us = c0 + s up` itself for Mie–Grüneisen (its reference curve).
//!
//! At 885 m/s on granite: linear 1.451 GPa, Tait 2.051 GPa, Mie–Grüneisen (s = 2) 2.08 GPa
//! (the acoustic solid's 1.449, 2.045 and 2.076).

use super::eos::bisect;
use super::material::{Fluid, Solid};

/// The exact state behind the two waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactSolution {
    /// Contact pressure [Pa] (= −σyy in the solid).
    pub pressure_pa: f64,
    /// Velocity of the interface (and of the shocked fluid and the loaded solid) [m/s].
    pub interface_velocity_m_s: f64,
    /// Shock speed relative to the unshocked fluid [m/s].
    pub shock_speed_m_s: f64,
    /// Shocked fluid density [kg/m³].
    pub fluid_density_kg_m3: f64,
    /// Longitudinal wave speed of the solid at rest, c_p [m/s].
    pub solid_wave_speed_m_s: f64,
    /// Speed of the solid's shock [m/s] (c_p in the acoustic limit).
    pub solid_shock_speed_m_s: f64,
    /// Contact pressure had the solid its linear impedance ρ_s c_p [Pa].
    pub acoustic_pressure_pa: f64,
}

/// Shock speed Us for a particle-velocity jump `up` into fluid at rest (each EOS's own
/// Rankine–Hugoniot jump, `src/engine/eos/`).
pub fn shock_speed(fluid: &Fluid, up: f64) -> f64 {
    fluid.eos.shock_speed(fluid, up)
}

/// Compressive stress `S(x) = K(x − 1) + (4G/3) ln x` of the solid at density ratio x under
/// uniaxial strain.
fn solid_stress(solid: &Solid, x: f64) -> f64 {
    solid.bulk * (x - 1.0) + 4.0 * solid.shear / 3.0 * x.ln()
}

/// Density ratio x behind the solid's shock that moves its particles at `u` from rest.
fn solid_shock_ratio(solid: &Solid, u: f64) -> f64 {
    let speed = |x: f64| (solid_stress(solid, x) * (1.0 - 1.0 / x) / solid.rho0).sqrt();
    // speed grows without bound (S ~ Kx), so doubling brackets the root.
    let mut hi = 2.0;
    while speed(hi) < u && hi < 1e9 {
        hi *= 2.0;
    }
    bisect(1.0, hi, |x| speed(x) - u)
}

/// Solve the plane impact of `fluid` at `velocity` on `solid`.
pub fn plane_impact(fluid: &Fluid, solid: &Solid, velocity: f64) -> ImpactSolution {
    let rho0 = fluid.rho0;
    let stress = |u: f64| solid_stress(solid, solid_shock_ratio(solid, u));
    let f = |up: f64| rho0 * shock_speed(fluid, up) * up - stress(velocity - up);
    let up = bisect(0.0, velocity, f);
    let us = shock_speed(fluid, up);
    let u = velocity - up;
    let x = solid_shock_ratio(solid, u);
    let z = solid.impedance();
    let up_acoustic = bisect(0.0, velocity, |up| {
        rho0 * shock_speed(fluid, up) * up - z * (velocity - up)
    });
    ImpactSolution {
        pressure_pa: solid_stress(solid, x),
        interface_velocity_m_s: u,
        shock_speed_m_s: us,
        fluid_density_kg_m3: rho0 * us / (us - up),
        solid_wave_speed_m_s: solid.c_p,
        solid_shock_speed_m_s: if u > 0.0 {
            u * x / (x - 1.0)
        } else {
            solid.c_p
        },
        acoustic_pressure_pa: z * (velocity - up_acoustic),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::material::{EosKind, FluidSpec, SolidSpec};

    fn water(eos: EosKind) -> Fluid {
        Fluid::from_spec(&FluidSpec {
            eos,
            ..Default::default()
        })
    }

    #[test]
    fn paper_case_values() {
        let g = Solid::from_spec(&SolidSpec::default());
        let lin = plane_impact(&water(EosKind::Linear), &g, 885.0);
        let tait = plane_impact(&water(EosKind::Tait), &g, 885.0);
        let mg = plane_impact(&water(EosKind::MieGruneisen), &g, 885.0);
        assert!((lin.acoustic_pressure_pa - 1.4492e9).abs() < 1e6, "{lin:?}");
        assert!(
            (tait.acoustic_pressure_pa - 2.0448e9).abs() < 1e6,
            "{tait:?}"
        );
        assert!((mg.acoustic_pressure_pa - 2.0757e9).abs() < 2e6, "{mg:?}");
        // The stiffening solid (an independent Python solve of the same jump conditions).
        assert!((lin.pressure_pa - 1.4513e9).abs() < 1e6, "{lin:?}");
        assert!((tait.pressure_pa - 2.0513e9).abs() < 1e6, "{tait:?}");
        assert!((mg.pressure_pa - 2.0825e9).abs() < 1e6, "{mg:?}");
    }

    #[test]
    fn acoustic_limit_and_linear_closed_form() {
        let g = Solid::from_spec(&SolidSpec::default());
        for &eos in EosKind::ALL {
            let w = water(eos);
            let v = 0.01;
            let p = plane_impact(&w, &g, v).pressure_pa;
            let acoustic = v / (1.0 / (1000.0 * 1450.0) + 1.0 / g.impedance());
            assert!(
                (p / acoustic - 1.0).abs() < 1e-4,
                "{eos:?}: {p} vs {acoustic}"
            );
        }
        // Tait's numerically solved shock speed satisfies the jump conditions.
        let w = water(EosKind::Tait);
        let up = 700.0;
        let us = shock_speed(&w, up);
        let rho1 = 1000.0 * us / (us - up);
        let p = w.pressure_and_sound_speed(rho1, 0.0).0;
        assert!((p / (1000.0 * us * up) - 1.0).abs() < 1e-9);
        // The solid's shock satisfies its momentum jump, and 2000 m/s on Tait water
        // stiffens the contact by 1.35 % (the Python solve: 6.3679 against 6.2832 GPa).
        let s = plane_impact(&w, &g, 2000.0);
        let momentum = 2500.0 * s.solid_shock_speed_m_s * s.interface_velocity_m_s;
        // (Mass holds by construction: U = u x/(x − 1).)
        assert!((s.pressure_pa / momentum - 1.0).abs() < 1e-9, "{s:?}");
        assert!((s.pressure_pa - 6.3679e9).abs() < 1e6, "{s:?}");
        assert!((s.acoustic_pressure_pa - 6.2832e9).abs() < 1e6, "{s:?}");
    }
}
