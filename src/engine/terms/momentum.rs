//! Momentum, paper eq. 7 (stress part), with the full Cauchy stress σ = −p I + S:
//!
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ/ρ_i² + σ_j^αβ/ρ_j²) ∂W_ij/∂x_i^β`   within one material, and
//! `Dv_i^α/Dt = Σ_j m_j (σ_i^αβ + σ_j^αβ)/(ρ_i ρ_j) ∂W_ij/∂x_i^β`   across a material
//! interface (the form that matches the multi-phase continuity of [`super::continuity`]).
//!
//! Both are antisymmetric in i, j, so total momentum is conserved to round-off. Used for
//! every pair in `monolithic` coupling; with `interface_stress` the fluid–solid pairs use
//! [`super::antoci2007_interface_stress`] instead.

use super::{Col, Contrib, Lanes, Mask, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct StressDivergence;

/// `σ_i/ρ_i² + σ_j/ρ_j²` (xx, yy, xy) from the per-particle σ/ρ² (within one material). A
/// function, not a closure, so that it is inlined into the vector code.
#[inline(always)]
fn own_material<L: Lanes>(p: &Pair<L>) -> (L, L, L) {
    (
        p.bracket(Col::Txx),
        p.bracket(Col::Tyy),
        p.bracket(Col::Txy),
    )
}

impl PairTerm for StressDivergence {
    fn name(&self) -> &'static str {
        "stress_divergence"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let (txx, tyy, txy) = if p.same_material.all() {
            own_material(p)
        } else {
            let a = L::splat(1.0) / (p.of_i(Col::Rho) * p.of_j(Col::Rho));
            let (ai, aj) = if p.ring() {
                (p.q * a, p.fj * a)
            } else {
                (a, a)
            };
            let across = (
                p.of_i(Col::SigmaXx) * ai + p.of_j(Col::SigmaXx) * aj,
                p.of_i(Col::SigmaYy) * ai + p.of_j(Col::SigmaYy) * aj,
                p.of_i(Col::SigmaXy) * ai + p.of_j(Col::SigmaXy) * aj,
            );
            if p.same_material.none() {
                across
            } else {
                let w = own_material(p);
                (
                    L::select(p.same_material, w.0, across.0),
                    L::select(p.same_material, w.1, across.1),
                    L::select(p.same_material, w.2, across.2),
                )
            }
        };
        let mj = p.mj;
        c.ax = c.ax + mj * (txx * p.gx + txy * p.gy);
        c.ay = c.ay + mj * (txy * p.gx + tyy * p.gy);
        if p.ring() {
            // The same bracket for σ = I (the hoop terms' balance).
            let (ri, rj) = (p.of_i(Col::Rho), p.of_j(Col::Rho));
            // Less the kernel's partition defect, which a free surface's traction lives in.
            let fi = p.f1_i();
            let (dq, dj) = (p.q - fi, p.fj - fi);
            let own = dq / (ri * ri) + dj / (rj * rj);
            let across = (dq + dj) / (ri * rj);
            c.hoop = c.hoop + mj * L::select(p.same_material, own, across) * p.gx;
        }
    }
}
