//! Fluid–solid interface stress after Antoci, Gallati & Sibilla (2007, Comput. Struct. 85,
//! 879), paper eqs. 14–17.
//!
//! Fluid neighbours of a solid particle act as ghost solid particles. For a fluid particle b
//! the solid stress is extrapolated to its position by a Shepard sum over its solid
//! neighbours c (eq. 14): `σ'_b = Σ_c V_c σ_c W_bc / Σ_c V_c W_bc`. The ghost stress reflects
//! the normal components about the fluid's own stress and keeps the shear (eqs. 15–16):
//! `σ̃_b^αα = 2(−p_b) − σ'_b^αα`, `σ̃_b^αβ = σ'_b^αβ` (α ≠ β), so the mean of solid and ghost
//! normal stress equals the fluid's at the interface. The solid particle a then feels (eq. 17)
//!
//! `Dv_a/Dt += Σ_b m_b (σ_a + σ̃_b)/(ρ_a ρ_b)·∇_a W_ab`.
//!
//! The densities are written `ρ_a ρ_b` (the paper writes `σ_a/ρ_a² + σ̃_b/ρ_b²`, which
//! weights the ghost by the water's density although it stands for solid material; both
//! agree for equal densities). The fluid particle b receives the opposite pair force
//! (`m_a m_b` times the same bracket), which the paper leaves unstated: this keeps
//! Newton's third law and exact momentum conservation.

use super::{Col, Contrib, Lanes, Pair, PairTerm};
use crate::engine::particles::Phase;

#[derive(Debug, Clone)]
pub struct InterfaceStress;

impl PairTerm for InterfaceStress {
    fn name(&self) -> &'static str {
        "antoci2007_interface_stress"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let k = p.mj / (p.of_i(Col::Rho) * p.of_j(Col::Rho));
        // (solid a, fluid b) whichever way round the pair is.
        let (txx, tyy, txy) = if p.phase_i() == Phase::Solid {
            (
                p.of_i(Col::Sxx) + p.of_j(Col::Gxx),
                p.of_i(Col::Syy) + p.of_j(Col::Gyy),
                p.of_i(Col::Sxy) + p.of_j(Col::Gxy),
            )
        } else {
            (
                p.of_j(Col::Sxx) + p.of_i(Col::Gxx),
                p.of_j(Col::Syy) + p.of_i(Col::Gyy),
                p.of_j(Col::Sxy) + p.of_i(Col::Gxy),
            )
        };
        c.ax = c.ax + k * (txx * p.gx + txy * p.gy);
        c.ay = c.ay + k * (txy * p.gx + tyy * p.gy);
    }
}
