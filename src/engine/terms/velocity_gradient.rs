//! Velocity gradient for the solid's stress rate:
//!
//! `(∇v)_i^{αβ} = ∂v^α/∂x^β |_i = −Σ_j (m_j/ρ_j) (v_i − v_j)^α ∂W_ij/∂x_i^β`.
//!
//! Summed over solid and wall neighbours only: the water sliding over the rock is not part of
//! the rock's continuum and must not shear it.

use super::{at, Acc, Fields, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct VelocityGradient;

impl PairTerm for VelocityGradient {
    fn name(&self) -> &'static str {
        "velocity_gradient"
    }
    #[inline(always)]
    fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc) {
        let vj = at(&f.d.vol, p.j);
        acc.l[0] -= vj * p.vx * p.gx;
        acc.l[1] -= vj * p.vx * p.gy;
        acc.l[2] -= vj * p.vy * p.gx;
        acc.l[3] -= vj * p.vy * p.gy;
    }
}
