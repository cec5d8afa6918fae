//! Velocity gradient for the solid's stress rate:
//!
//! `(∇v)_i^{αβ} = ∂v^α/∂x^β |_i = −Σ_j (m_j/ρ_j) (v_i − v_j)^α ∂W_ij/∂x_i^β`.
//!
//! Summed over solid and wall neighbours only: the water sliding over the rock is not part of
//! the rock's continuum and must not shear it.

use super::{Col, Contrib, Lanes, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct VelocityGradient;

impl PairTerm for VelocityGradient {
    fn name(&self) -> &'static str {
        "velocity_gradient"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let vj = if p.ring() {
            p.of_j(Col::Vol) * p.q
        } else {
            p.of_j(Col::Vol)
        };
        c.l[0] = c.l[0] - vj * p.vx * p.gx;
        c.l[1] = c.l[1] - vj * p.vx * p.gy;
        c.l[2] = c.l[2] - vj * p.vy * p.gx;
        c.l[3] = c.l[3] - vj * p.vy * p.gy;
    }
}
