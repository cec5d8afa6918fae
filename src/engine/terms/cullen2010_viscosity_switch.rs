//! Shock switch of the fluids' viscosity coefficient α, updated between steps: raised at once
//! where a shock compresses the fluid, then decaying (Cullen & Dehnen 2010, MNRAS 408, 669,
//! §2.2: `α_i = α_loc,i` where that is larger, else `α_i → α_loc,i` with the time scale
//! `τ_i = h_i/(ℓ c_i)` of Morris & Monaghan 1997, J. Comput. Phys. 136, 41).
//!
//! The level a shock needs comes from the theory of dispersive shocks. A discretised shock is
//! a KdV–Burgers front, `u_t + N u u_x = ν u_xx + μ u_xxx`, whose profile is monotone only if
//! `ν² ≥ 4 μ N Δu` (Johnson 1970, J. Fluid Mech. 42, 49); below that it is an undular bore
//! whose leading crest overshoots the shocked state. SPH's dispersion scales as `μ ∝ c h²` and
//! Monaghan viscosity's as `ν ∝ α c h`, so a monotone front needs `α ≥ K √(N Δu/c)`,
//! independent of the spacing — which is what the plane impacts show (a fixed α = 1 leaves
//! +6 / +14 / +16 % crests behind Tait shocks at 300 / 885 / 2000 m/s at every spacing, and the
//! α that removes them grows as √(Δu/c)). Per fluid particle:
//!
//! - `Δu_i = h_i max(0, −∇·v_i)`, with `∇·v_i = −(Dρ/Dt)_i/ρ_i` from the continuity rate,
//! - `N_i = 1 + (ρ/c) ∂c/∂ρ`, the simple wave's nonlinearity `d(u + c)/du` of the particle's
//!   EOS at its state (1 for the linear EOS, (γ + 1)/2 for Tait),
//! - `α_loc,i = min(α_cap, max(α_0, K √(N_i Δu_i/c_i)))`, α_0 = `numerics.viscosity_alpha`.
//!
//! Solids and walls keep α_0; a pair uses the mean of its two particles' α.

use crate::engine::material::Material;
use crate::engine::particles::{Phase, Props, State};

/// The switch's constants.
#[derive(Debug, Clone, PartialEq)]
pub struct ViscositySwitch {
    /// α_0: the floor, and every solid's and wall's α.
    pub alpha0: f64,
    /// Largest α: `max(α_0, 1/C)`, C the Courant number ([`ViscositySwitch::new`]).
    pub cap: f64,
}

/// K = 4. The KdV–Burgers criterion with SPH's continuum dispersion (the cubic spline's
/// transform `1 − k²h²/6`: `ω = ck(1 − k²h²/6)`, `μ = ch²/6`) and Monaghan viscosity's
/// continuum form (`ν = αhc/8` in 2D acting as `ν(∇²v + 2∇∇·v)`, Monaghan 2005, Rep. Prog.
/// Phys. 68, 1703, §4: `3ν` on a plane compression) gives `α ≥ 2.2 √(NΔu/c)` for the whole jump
/// Δu and the sound speed ahead; at the particle that compresses fastest, `h|∇·v| ≈ Δu/1.4` and
/// its own c ≈ 1.7 times that ahead (measured through a Tait front at 885 m/s), which makes
/// K ≈ 3.4. Measured crests behind Tait shocks at 300 / 885 / 2000 m/s (largest water row mean
/// 1 mm or more above the contact over the median of the loaded rows, 3 µs, 0.25/0.125 mm):
/// K = 3: 1.7 / 3.0 / 1.9 %, K = 3.5: 2.1 / 1.3 / 1.2 %, K = 4: 0.9 / 1.0 / 0.8 % (0.125/0.0625
/// mm: 1.2 / 1.4 / 0.8 %), against 6.2 / 14.3 / 15.7 % with α = 1 fixed; the upper end of the
/// estimate is taken.
pub const GAIN: f64 = 4.0;

/// ℓ = 0.1: α decays over about ten smoothing lengths' sound crossing, Spheral's default for
/// the Morris–Monaghan switch (`nhL = 10`, `MorrisMonaghanReducingViscosity`); the undular
/// train it must cover is 3–4 h long.
pub const DECAY: f64 = 0.1;

impl ViscositySwitch {
    /// For the floor α_0 (`numerics.viscosity_alpha`) and Courant number C. The cap `1/C` keeps
    /// the viscous diffusion number `α c Δt/h` at or below 1, the range measured stable with the
    /// fixed α (α = 1 runs at C = 1; Morris, Fox & Zhu 1997, J. Comput. Phys. 136, 214, bound
    /// an explicit SPH viscosity by `Δt ≤ 0.125 h²/ν`, which is `αcΔt/h ≤ 1` for `ν = αhc/8`).
    pub fn new(alpha0: f64, cfl: f64) -> ViscositySwitch {
        ViscositySwitch {
            alpha0,
            cap: alpha0.max(1.0 / cfl),
        }
    }

    /// α of every particle at the start.
    pub fn initial(&self, n: usize) -> Vec<f64> {
        vec![self.alpha0; n]
    }

    /// One step `dt` of each fluid particle's α from the continuity rates `drho` of the
    /// corrector's evaluation, at its (predicted) state `s` with sound speeds `c`.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        materials: &[Material],
        props: &Props,
        s: &State,
        c: &[f64],
        drho: &[f64],
        alpha: &mut [f64],
        dt: f64,
    ) {
        use rayon::prelude::*;
        alpha.par_iter_mut().enumerate().for_each(|(i, a)| {
            if props.phase[i] != Phase::Fluid {
                return;
            }
            let Material::Fluid(f) = &materials[props.material[i] as usize] else {
                return;
            };
            let rho = s.rho[i];
            let du = props.h[i] * (drho[i] / rho).max(0.0);
            let n = f.nonlinearity(rho, s.e[i]);
            let loc = (GAIN * (n * du / c[i]).max(0.0).sqrt()).clamp(self.alpha0, self.cap);
            *a = if loc >= *a {
                loc
            } else {
                loc + (*a - loc) * (-DECAY * c[i] * dt / props.h[i]).exp()
            };
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::eos::EosKind;
    use crate::engine::material::{Fluid, FluidSpec, Solid, SolidSpec};
    use crate::engine::particles::Particles;

    fn fluid(eos: EosKind) -> Fluid {
        Fluid::from_spec(&FluidSpec {
            eos,
            ..Default::default()
        })
    }

    #[test]
    fn nonlinearity_of_each_eos() {
        // Linear: c = c0, N = 1. Tait: c ∝ ρ^((γ−1)/2), N = (γ + 1)/2 = 4 at any density.
        for rho in [1000.0, 1200.0, 1500.0] {
            let lin = fluid(EosKind::Linear).nonlinearity(rho, 0.0);
            let tait = fluid(EosKind::Tait).nonlinearity(rho, 0.0);
            assert!((lin - 1.0).abs() < 1e-8, "linear {lin}");
            assert!((tait - 4.0).abs() < 1e-6, "tait {tait}");
        }
        // Mie–Grüneisen at the reference state: near Tait's 4, its Hugoniot slope s = 2 coming
        // from the same K0' = 7 (N = 2s there for a Hugoniot Us = c0 + s up).
        let mg = fluid(EosKind::MieGruneisen).nonlinearity(1000.0, 0.0);
        assert!(mg > 2.0 && mg < 6.0, "mie_gruneisen {mg}");
    }

    /// Raised at once where a fluid compresses, decaying as exp(−ℓ c Δt/h) afterwards, never
    /// below α_0 or above the cap; solids keep α_0.
    #[test]
    fn raise_then_decay() {
        let mats = vec![
            Material::Fluid(fluid(EosKind::Tait)),
            Material::Solid(Solid::from_spec(&SolidSpec::default())),
        ];
        let mut parts = Particles::default();
        let h = 1.5e-4;
        parts.push(0.0, 0.0, [0.0; 2], 1000.0, 1e-4, h, Phase::Fluid, 0, 0);
        parts.push(1e-3, 0.0, [0.0; 2], 2650.0, 1e-4, h, Phase::Solid, 1, 1);
        let sw = ViscositySwitch::new(1.0, 0.2);
        assert_eq!(sw.cap, 5.0);
        let mut alpha = sw.initial(2);
        let c = [1450.0, 4996.0];
        // Δu = h ρ̇/ρ = 100 m/s: α_loc = 4 √(4 · 100/1450) = 2.10.
        let drho = [1000.0 * 100.0 / h, 1e9];
        let dt = 1e-8;
        sw.step(&mats, &parts.props, &parts.state, &c, &drho, &mut alpha, dt);
        let loc = 4.0 * (4.0_f64 * 100.0 / 1450.0).sqrt();
        assert!((alpha[0] - loc).abs() < 1e-6, "{alpha:?}");
        assert_eq!(alpha[1], 1.0);
        // Expanding: decays towards α_0.
        let a0 = alpha[0];
        sw.step(
            &mats,
            &parts.props,
            &parts.state,
            &c,
            &[-1e9, 0.0],
            &mut alpha,
            dt,
        );
        let want = 1.0 + (a0 - 1.0) * (-0.1 * 1450.0 * dt / h).exp();
        assert!((alpha[0] - want).abs() < 1e-12, "{} vs {want}", alpha[0]);
        // A compression far beyond any shock: capped at 1/C.
        sw.step(
            &mats,
            &parts.props,
            &parts.state,
            &c,
            &[1e15, 0.0],
            &mut alpha,
            dt,
        );
        assert_eq!(alpha[0], 5.0);
    }
}
