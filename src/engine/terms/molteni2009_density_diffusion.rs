//! δ-SPH density diffusion of Molteni & Colagrossi (2009, Comput. Phys. Commun. 180, 861):
//!
//! `Dρ_i/Dt += δ h c0 Σ_j ψ_ij·∇_i W_ij V_j`,   `ψ_ij = 2 (ρ_j − ρ_i) (x_j − x_i)/(|x_ij|² + η²)`,
//!
//! a Brookshaw Laplacian of the density scaled by δ h c0 that damps the high-frequency
//! pressure noise of weakly compressible SPH. It moves density between neighbours of one
//! fluid material (antisymmetric in i, j with the volume weights), so mass is untouched.
//! Without gravity the hydrostatic correction of Antuono et al. (2010) is not needed.

use super::{at, Acc, Fields, Pair, PairTerm};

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
    fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc) {
        let mi = at(&f.props.material, p.i);
        if mi != at(&f.props.material, p.j) {
            return;
        }
        let (ri, rj) = (at(&f.s.rho, p.i), at(&f.s.rho, p.j));
        let xdw = -(p.dx * p.gx + p.dy * p.gy);
        let psi = 2.0 * (rj - ri) * xdw / (p.r * p.r + 0.01 * p.h * p.h);
        acc.drho += self.delta * p.h * self.c0[mi as usize] * psi * at(&f.d.vol, p.j);
    }
}
