//! Monaghan artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543;
//! paper eq. 8). For approaching pairs, `v_ij·x_ij < 0`:
//!
//! `φ_ij = h_ij v_ij·x_ij/(|x_ij|² + η²)`, `Π_ij = (−α c̄_ij φ_ij + β φ_ij²)/ρ̄_ij`,
//!
//! acting as `Dv_i/Dt −= Σ_j m_j Π_ij ∇_i W_ij`, with the matching heating
//! `De_i/Dt += ½ Σ_j m_j Π_ij v_ij·∇_i W_ij`. Defaults α = 1, β = 2, η² = 0.01 h_ij².
//! (The paper writes `+Π δ` inside eq. 7; with Π ≥ 0 for approaching pairs the dissipative
//! sign is the one used here.)

use super::{at, Acc, Fields, Pair, PairTerm};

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
    fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc) {
        let vr = p.vx * p.dx + p.vy * p.dy;
        if vr >= 0.0 {
            return;
        }
        let (i, j) = (p.i, p.j);
        // φ = h v·r/D with D = r² + η²h²; Π = (−α c̄ φ + β φ²)/ρ̄, in one division.
        let den = p.r * p.r + self.eta2 * p.h * p.h;
        let hv = p.h * vr;
        let c = 0.5 * (at(&f.d.c, i) + at(&f.d.c, j));
        let rho = 0.5 * (at(&f.s.rho, i) + at(&f.s.rho, j));
        let pi = (-self.alpha * c * hv * den + self.beta * hv * hv) / (den * den * rho);
        let mj = at(&f.props.mass, j);
        acc.ax -= mj * pi * p.gx;
        acc.ay -= mj * pi * p.gy;
        acc.heat += 0.5 * mj * pi * (p.vx * p.gx + p.vy * p.gy);
    }
}
