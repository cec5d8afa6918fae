//! Linear (weakly compressible) EOS, Morris, Fox & Zhu (1997, J. Comput. Phys. 136, 214),
//! the paper's eq. 12: `p = c0² (ρ − ρ0)`, constant sound speed c0.

use super::EquationOfState;
use crate::engine::material::{Fluid, FluidSpec};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear;

impl EquationOfState for Linear {
    fn from_spec(_s: &FluidSpec) -> Self {
        Linear
    }

    #[inline(always)]
    fn pressure_and_sound_speed(&self, rho0: f64, c0: f64, rho: f64, _e: f64) -> (f64, f64) {
        (c0 * c0 * (rho - rho0), c0)
    }

    /// `c0² (ln(ρ/ρ0) + ρ0/ρ − 1)`.
    fn compression_energy(&self, rho0: f64, c0: f64, rho: f64) -> f64 {
        c0 * c0 * ((rho / rho0).ln() + rho0 / rho - 1.0)
    }

    /// `Us = (up + √(up² + 4c0²))/2`, from `ρ1 (Us − up) = ρ0 Us` and `c0²(ρ1 − ρ0) = ρ0 Us up`.
    fn shock_speed(&self, fluid: &Fluid, up: f64) -> f64 {
        let c0 = fluid.c0;
        0.5 * (up + (up * up + 4.0 * c0 * c0).sqrt())
    }
}
