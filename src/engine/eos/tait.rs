//! Tait EOS (Monaghan 1994, J. Comput. Phys. 110, 399): `p = B ((ρ/ρ0)^γ − 1)`,
//! `B = ρ0 c0²/γ`, sound speed `c = c0 (ρ/ρ0)^((γ−1)/2)`.

use super::{bisect, EquationOfState};
use crate::engine::material::{Fluid, FluidSpec};
use crate::engine::InputError;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tait {
    /// Exponent γ (`tait_gamma`, default 7).
    pub gamma: f64,
    /// B = ρ0 c0²/γ [Pa].
    pub b: f64,
}

impl EquationOfState for Tait {
    fn from_spec(s: &FluidSpec) -> Self {
        Tait {
            gamma: s.tait_gamma,
            b: s.density_kg_m3 * s.sound_speed_m_s.powi(2) / s.tait_gamma,
        }
    }

    fn validate(s: &FluidSpec, path: &str) -> Result<(), InputError> {
        if !(s.tait_gamma.is_finite() && s.tait_gamma > 1.0) {
            return Err(InputError {
                field: format!("{path}.tait_gamma"),
                message: format!("must be > 1, got {}", s.tait_gamma),
            });
        }
        Ok(())
    }

    #[inline(always)]
    fn pressure_and_sound_speed(&self, rho0: f64, c0: f64, rho: f64, _e: f64) -> (f64, f64) {
        let r = rho / rho0;
        let rg1 = r.powf(self.gamma - 1.0);
        (self.b * (rg1 * r - 1.0), c0 * rg1.sqrt())
    }

    /// `B ((ρ^(γ−1)/ρ0^γ − 1/ρ0)/(γ − 1) + 1/ρ − 1/ρ0)`.
    fn compression_energy(&self, rho0: f64, _c0: f64, rho: f64) -> f64 {
        let (gamma, b, r0) = (self.gamma, self.b, rho0);
        b * ((rho.powf(gamma - 1.0) / r0.powf(gamma) - 1.0 / r0) / (gamma - 1.0) + 1.0 / rho
            - 1.0 / r0)
    }

    /// Solved numerically: `p_Tait(ρ0 Us/(Us − up)) = ρ0 Us up`.
    fn shock_speed(&self, fluid: &Fluid, up: f64) -> f64 {
        let (rho0, c0) = (fluid.rho0, fluid.c0);
        if up <= 0.0 {
            return c0;
        }
        let g = |us: f64| {
            let rho1 = rho0 * us / (us - up);
            fluid.pressure_and_sound_speed(rho1, 0.0).0 - rho0 * us * up
        };
        bisect(up * (1.0 + 1e-9), up + 100.0 * c0, g)
    }
}
