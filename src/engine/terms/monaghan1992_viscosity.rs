//! Monaghan artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543;
//! paper eq. 8). For approaching pairs, `v_ij·x_ij < 0`:
//!
//! `φ_ij = h_ij v_ij·x_ij/(|x_ij|² + η²)`, `Π_ij = (−α c̄_ij φ_ij + β φ_ij²)/ρ̄_ij`,
//!
//! acting as `Dv_i/Dt −= Σ_j m_j Π_ij ∇_i W_ij`, with the matching heating
//! `De_i/Dt += ½ Σ_j m_j Π_ij v_ij·∇_i W_ij`. Defaults α = 1, β = 2, η² = 0.01 h_ij².
//! (The paper writes `+Π δ` inside eq. 7; with Π ≥ 0 for approaching pairs the dissipative
//! sign is the one used here.)
//!
//! With `impedance` (`numerics.interface_viscosity`), a pair of two materials (fluid–solid,
//! fluid–wall, and solids of different materials) takes the
//! two-sided acoustic impedance in the linear term: `ρ̄c̄ → Z_h = 2 Z_i Z_j/(Z_i + Z_j)`,
//! Z = ρc, i.e. `Π_ij = (−α Z_h φ_ij ρ̄_ij/(ρ_i ρ_j) + β φ_ij²)/ρ̄_ij`. Within one material
//! `α c̄ φ/ρ̄` is the acoustic Riemann solution's dissipation ½ρc Δu per pair; at a contact of
//! two materials that solution dissipates `Z_iZ_j/(Z_i + Z_j) Δu` (the interparticle contact
//! of Parshikov & Medin 2002), which the mean ρ̄c̄ overstates 1.8× for water on granite
//! (Z_h = 2.6e6 kg/(m² s) against the mean form's ρ_i ρ_j c̄/ρ̄ = 4.6e6 in the pair). That
//! excess loads the rock at first contact: plane impact, linear water, 300 m/s, rock window
//! peak at water/rock 0.5/0.5 mm +11.1 % with the mean, +2.0 % with Z_h (0.25/0.25 mm −1.1 /
//! −1.8 %).
//!
//! With `expansion`, receding pairs (`v_ij·x_ij > 0`) take the linear term as well,
//! `Π_ij = −α c̄_ij φ_ij/ρ̄_ij` (< 0: it opposes the separation, and heats, `v_ij·∇_i W_ij < 0`),
//! so the dissipation acts on both signs of the velocity jump as an acoustic Riemann solver's
//! does (the interparticle contact algorithm of Parshikov & Medin 2002, J. Comput. Phys. 180,
//! 358, whose pair pressure carries `½ ρc (u_L − u_R)` for either sign). Measured on a granite
//! flyer plate impact (0.125 mm): behind the unloading edge of the compressive pulse the
//! lattice rings into tension of 13 % of the pulse amplitude with compression-only viscosity,
//! 3.7 % with it (1 % after 5 mm of travel), and the spall tension comes out at 1.01 of the
//! exact ρ c_p v/2 instead of 1.18.

use super::{Col, Contrib, Lanes, Mask, Pair, PairTerm};

#[derive(Debug, Clone)]
pub struct MonaghanViscosity {
    pub alpha: f64,
    pub beta: f64,
    /// η²/h² (default 0.01).
    pub eta2: f64,
    /// Also damp receding pairs (linear term only).
    pub expansion: bool,
    /// α per particle ([`Col::Alpha`], the shock switch's), the pair taking the mean of its two.
    pub switch: bool,
    /// Across two materials the linear term's impedance ρ̄c̄ becomes 2Z_iZ_j/(Z_i + Z_j).
    pub impedance: bool,
}

impl PairTerm for MonaghanViscosity {
    fn name(&self) -> &'static str {
        match (self.expansion, self.switch, self.impedance) {
            (false, false, false) => "monaghan_viscosity",
            (true, false, false) => "monaghan_viscosity_both_signs",
            (false, true, false) => "monaghan_viscosity_shock_switch",
            (true, true, false) => "monaghan_viscosity_both_signs_shock_switch",
            (false, false, true) => "monaghan_viscosity_impedance",
            (true, false, true) => "monaghan_viscosity_both_signs_impedance",
            (false, true, true) => "monaghan_viscosity_shock_switch_impedance",
            (true, true, true) => "monaghan_viscosity_both_signs_shock_switch_impedance",
        }
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let vr = p.vx * p.dx + p.vy * p.dy;
        let approaching = vr.lt(L::splat(0.0));
        if !self.expansion && approaching.none() {
            return;
        }
        // φ = h v·r/D with D = r² + η²h²; Π = (−α c̄ φ + β φ²)/ρ̄, in one division.
        let den = p.r * p.r + L::splat(self.eta2) * p.h * p.h;
        let hv = p.h * vr;
        let (ci, cj) = (p.of_i(Col::C), p.of_j(Col::C));
        let (rhoi, rhoj) = (p.of_i(Col::Rho), p.of_j(Col::Rho));
        let rho = L::splat(0.5) * (rhoi + rhoj);
        let cbar = L::splat(0.5) * (ci + cj);
        // With `impedance`, across materials c̄ becomes ρ̄ Z_h/(ρ_i ρ_j), so that the linear
        // term's impedance ρ̄c̄ becomes Z_h = 2Z_iZ_j/(Z_i + Z_j).
        let cbar = if !self.impedance || p.same_material.all() {
            cbar
        } else {
            let (zi, zj) = (rhoi * ci, rhoj * cj);
            let zh = L::splat(2.0) * zi * zj / (zi + zj);
            L::select(p.same_material, cbar, rho * zh / (rhoi * rhoj))
        };
        let alpha = if self.switch {
            L::splat(-0.5) * (p.of_i(Col::Alpha) + p.of_j(Col::Alpha))
        } else {
            L::splat(-self.alpha)
        };
        let pi = (alpha * cbar * hv * den + L::splat(self.beta) * hv * hv) / (den * den * rho);
        let pi = if self.expansion {
            let linear = alpha * cbar * hv / (den * rho);
            L::select(approaching, pi, linear)
        } else {
            // Receding lanes add zero (a no-op on the sums).
            L::select(approaching, pi, L::splat(0.0))
        };
        let mj = if p.ring() {
            p.mj * L::splat(0.5) * (p.q + p.fj)
        } else {
            p.mj
        };
        c.ax = c.ax - mj * pi * p.gx;
        c.ay = c.ay - mj * pi * p.gy;
        c.heat = c.heat + L::splat(0.5) * mj * pi * (p.vx * p.gx + p.vy * p.gy);
    }
}
