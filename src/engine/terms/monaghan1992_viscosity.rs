//! Monaghan artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543;
//! paper eq. 8). For approaching pairs, `v_ij·x_ij < 0`:
//!
//! `φ_ij = h_ij v_ij·x_ij/(|x_ij|² + η²)`, `Π_ij = (−α c̄_ij φ_ij + β φ_ij²)/ρ̄_ij`,
//!
//! acting as `Dv_i/Dt −= Σ_j m_j Π_ij ∇_i W_ij`, with the matching heating
//! `De_i/Dt += ½ Σ_j m_j Π_ij v_ij·∇_i W_ij`. Defaults α = 1, β = 2, η² = 0.01 h_ij².
//! (The paper writes `+Π δ` inside eq. 7; with Π ≥ 0 for approaching pairs the dissipative
//! sign is the one used here.)

use super::{Col, Contrib, Lanes, Mask, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct MonaghanViscosity {
    pub alpha: f64,
    pub beta: f64,
    /// η²/h² (default 0.01).
    pub eta2: f64,
}

impl PairTerm for MonaghanViscosity {
    fn name(&self) -> &'static str {
        "monaghan_viscosity"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let vr = p.vx * p.dx + p.vy * p.dy;
        let approaching = vr.lt(L::splat(0.0));
        if approaching.none() {
            return;
        }
        // φ = h v·r/D with D = r² + η²h²; Π = (−α c̄ φ + β φ²)/ρ̄, in one division.
        let den = p.r * p.r + L::splat(self.eta2) * p.h * p.h;
        let hv = p.h * vr;
        let cbar = L::splat(0.5) * (p.of_i(Col::C) + p.of_j(Col::C));
        let rho = L::splat(0.5) * (p.of_i(Col::Rho) + p.of_j(Col::Rho));
        let pi = (L::splat(-self.alpha) * cbar * hv * den + L::splat(self.beta) * hv * hv)
            / (den * den * rho);
        // Receding lanes add zero (a no-op on the sums).
        let pi = L::select(approaching, pi, L::splat(0.0));
        let mj = p.mj;
        c.ax = c.ax - mj * pi * p.gx;
        c.ay = c.ay - mj * pi * p.gy;
        c.heat = c.heat + L::splat(0.5) * mj * pi * (p.vx * p.gx + p.vy * p.gy);
    }
}
