//! Momentum, paper eq. 7 (stress part), with the full Cauchy stress σ = −p I + S:
//!
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ/ρ_i² + σ_j^αβ/ρ_j²) ∂W_ij/∂x_i^β`   within one material, and
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ + σ_j^αβ)/(ρ_i ρ_j) ∂W_ij/∂x_i^β`   across a material
//! interface (the form that matches the multi-phase continuity of [`super::continuity`]).
//!
//! Both are antisymmetric in i, j, so total momentum is conserved to round-off. Used for
//! every pair in `monolithic` coupling; with `interface_stress` the fluid–solid pairs use
//! [`super::antoci2007_interface_stress`] instead.

use super::{at, Acc, Fields, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct StressDivergence;

impl PairTerm for StressDivergence {
    fn name(&self) -> &'static str {
        "stress_divergence"
    }
    #[inline(always)]
    fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc) {
        let (i, j) = (p.i, p.j);
        let d = f.d;
        let mj = at(&f.props.mass, j);
        let (ai, aj) = if at(&f.props.material, i) == at(&f.props.material, j) {
            (at(&d.inv_rho2, i), at(&d.inv_rho2, j))
        } else {
            let a = 1.0 / (at(&f.s.rho, i) * at(&f.s.rho, j));
            (a, a)
        };
        let txx = at(&d.sxx, i) * ai + at(&d.sxx, j) * aj;
        let tyy = at(&d.syy, i) * ai + at(&d.syy, j) * aj;
        let txy = at(&d.sxy, i) * ai + at(&d.sxy, j) * aj;
        acc.ax += mj * (txx * p.gx + txy * p.gy);
        acc.ay += mj * (txy * p.gx + tyy * p.gy);
    }
}
