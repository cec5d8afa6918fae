//! Continuity, paper eq. 6:
//!
//! `Dρ_i/Dt = Σ_j m_j (v_i − v_j)·∇_i W_ij`   for neighbours of i's own material, and the
//! multi-phase form of Colagrossi & Landrini (2003, J. Comput. Phys. 191, 448)
//! `Dρ_i/Dt = ρ_i Σ_j (m_j/ρ_j) (v_i − v_j)·∇_i W_ij`   across a material interface, which
//! counts a neighbour by its volume, not its mass (water–granite density ratio 2.5).
//!
//! Each form pairs with the matching form of [`super::momentum`], so that the pressure work
//! of every pair equals the compression energy it stores (`De/Dt = (p/ρ²) Dρ/Dt`): total
//! energy is conserved by the semi-discrete equations.

use super::{Col, Contrib, Lanes, Pair, PairTerm};
use crate::engine::lanes::choose;

#[derive(Debug, Clone)]
pub struct Continuity;

impl PairTerm for Continuity {
    fn name(&self) -> &'static str {
        "continuity"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let vdw = p.vx * p.gx + p.vy * p.gy;
        let vdw = if p.ring() { p.q * vdw } else { vdw };
        c.drho = c.drho
            + choose!(
                L,
                p.same_material,
                p.mj * vdw,
                p.of_i(Col::Rho) * p.of_j(Col::Vol) * vdw
            );
    }
}
