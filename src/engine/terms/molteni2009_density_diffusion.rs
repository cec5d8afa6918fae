//! δ-SPH density diffusion of Molteni & Colagrossi (2009, Comput. Phys. Commun. 180, 861):
//!
//! `Dρ_i/Dt += δ h c0 Σ_j ψ_ij·∇_i W_ij V_j`,   `ψ_ij = 2 (ρ_j − ρ_i) (x_j − x_i)/(|x_ij|² + η²)`,
//!
//! a Brookshaw Laplacian of the density scaled by δ h c0 that damps the high-frequency
//! pressure noise of weakly compressible SPH. It moves density between neighbours of one
//! fluid material (antisymmetric in i, j with the volume weights), so mass is untouched.
//! Without gravity the hydrostatic correction of Antuono et al. (2010) is not needed.

use super::{Col, Contrib, Lanes, Mask, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct DensityDiffusion {
    /// δ (Molteni & Colagrossi use 0.1).
    pub delta: f64,
    /// Reference sound speed c0 per material index [m/s] (0 for non-fluids).
    pub c0: Vec<f64>,
}

impl PairTerm for DensityDiffusion {
    fn name(&self) -> &'static str {
        "molteni2009_density_diffusion"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        // Between neighbours of one material only.
        if p.same_material.none() {
            return;
        }
        let (ri, rj) = (p.of_i(Col::Rho), p.of_j(Col::Rho));
        let xdw = -(p.dx * p.gx + p.dy * p.gy);
        let psi = L::splat(2.0) * (rj - ri) * xdw / (p.r * p.r + L::splat(0.01) * p.h * p.h);
        let c0 = self.c0[p.material_i() as usize];
        // Plane scenes only: an axisymmetric job with density diffusion is refused
        // (`Job::validate`), so no ring-mass pair weight enters here.
        debug_assert!(!p.ring());
        let v = L::splat(self.delta) * p.h * L::splat(c0) * psi * p.of_j(Col::Vol);
        c.drho = c.drho + L::select(p.same_material, v, L::splat(0.0));
    }
}
