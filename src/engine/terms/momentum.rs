//! Momentum, paper eq. 7 (stress part), with the full Cauchy stress σ = −p I + S:
//!
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ/ρ_i² + σ_j^αβ/ρ_j²) ∂W_ij/∂x_i^β`   within one material, and
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ + σ_j^αβ)/(ρ_i ρ_j) ∂W_ij/∂x_i^β`   across a material
//! interface (the form that matches the multi-phase continuity of [`super::continuity`]).
//!
//! Both are antisymmetric in i, j, so total momentum is conserved to round-off. Used for
//! every pair in `monolithic` coupling; with `interface_stress` the fluid–solid pairs use
//! [`super::antoci2007_interface_stress`] instead.

use super::{Contrib, Fields, Lanes, Mask, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct StressDivergence;

impl PairTerm for StressDivergence {
    fn name(&self) -> &'static str {
        "stress_divergence"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, f: &Fields, p: &Pair<L>, c: &mut Contrib<L>) {
        let d = f.d;
        let (ai, aj) = if p.same_material.all() {
            (p.of_i(&d.inv_rho2), p.of_j(&d.inv_rho2))
        } else {
            let a = L::splat(1.0) / (p.of_i(&f.s.rho) * p.of_j(&f.s.rho));
            (
                L::select(p.same_material, p.of_i(&d.inv_rho2), a),
                L::select(p.same_material, p.of_j(&d.inv_rho2), a),
            )
        };
        let txx = p.of_i(&d.sxx) * ai + p.of_j(&d.sxx) * aj;
        let tyy = p.of_i(&d.syy) * ai + p.of_j(&d.syy) * aj;
        let txy = p.of_i(&d.sxy) * ai + p.of_j(&d.sxy) * aj;
        let mj = p.of_j(&f.props.mass);
        c.ax = c.ax + mj * (txx * p.gx + txy * p.gy);
        c.ay = c.ay + mj * (txy * p.gx + tyy * p.gy);
    }
}
