//! Exact 1D plane impact of a fluid half-space on an elastic solid half-space.
//!
//! A fluid moving at speed v hits a solid at rest. A shock runs back into the fluid and an
//! elastic longitudinal wave into the solid; the contact pressure p and the interface velocity
//! u follow from
//!
//! * the solid's linear impedance (uniaxial strain): `p = ρ_s c_p u`, `c_p = √((K + 4G/3)/ρ_s)`;
//! * the fluid's Rankine–Hugoniot jump for a particle-velocity change `up = v − u`:
//!   mass `ρ1 (Us − up) = ρ0 Us` and momentum `p = ρ0 Us up`, with `p = p_EOS(ρ1)` for a
//!   barotropic EOS (linear: `Us = (up + √(up² + 4c0²))/2`; Tait: solved numerically), and the
//!   Hugoniot `Us = c0 + s up` itself for Mie–Grüneisen (its reference curve).
//!
//! At 885 m/s on granite: linear 1.449 GPa, Tait 2.045 GPa, Mie–Grüneisen (s = 2) 2.08 GPa.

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
    /// Longitudinal wave speed of the solid [m/s].
    pub solid_wave_speed_m_s: f64,
}

/// Shock speed Us for a particle-velocity jump `up` into fluid at rest (each EOS's own
/// Rankine–Hugoniot jump, `src/engine/eos/`).
pub fn shock_speed(fluid: &Fluid, up: f64) -> f64 {
    fluid.eos.shock_speed(fluid, up)
}

/// Solve the plane impact of `fluid` at `velocity` on `solid`.
pub fn plane_impact(fluid: &Fluid, solid: &Solid, velocity: f64) -> ImpactSolution {
    let z = solid.impedance();
    let rho0 = fluid.rho0;
    let f = |up: f64| rho0 * shock_speed(fluid, up) * up - z * (velocity - up);
    let up = bisect(0.0, velocity, f);
    let us = shock_speed(fluid, up);
    let u = velocity - up;
    ImpactSolution {
        pressure_pa: z * u,
        interface_velocity_m_s: u,
        shock_speed_m_s: us,
        fluid_density_kg_m3: rho0 * us / (us - up),
        solid_wave_speed_m_s: solid.c_p,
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
        assert!((lin.pressure_pa - 1.4492e9).abs() < 1e6, "{lin:?}");
        assert!((tait.pressure_pa - 2.0448e9).abs() < 1e6, "{tait:?}");
        assert!((mg.pressure_pa - 2.0757e9).abs() < 2e6, "{mg:?}");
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
    }
}
