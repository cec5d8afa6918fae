//! Artificial stress against the tensile instability (Gray, Monaghan & Swift 2001, Comput.
//! Methods Appl. Mech. Eng. 190, 6641; Monaghan 2000).
//!
//! Per particle, in the principal frame of σ: `R'_aa = −ε σ'_aa/ρ²` where `σ'_aa > 0`, else 0;
//! R is that rotated back. Per pair, `Dv_i/Dt += Σ_j m_j f_ij^n (R_i + R_j)·∇_i W_ij` with
//! `f_ij = W(r_ij)/W(Δp)`, Δp the mean initial spacing of the pair. Defaults ε = 0.3, n = 4.
//! Solid–solid pairs only. Its work `−½ Σ_j m_j f_ij^n v_ij·(R_i + R_j)·∇_i W_ij` enters the
//! particle's internal energy, as the viscous heating does.

use super::{Col, Contrib, Lanes, Mask, Pair, PairTerm};
use crate::engine::lanes::choose;

#[derive(Debug, Clone)]
pub struct ArtificialStress {
    pub epsilon: f64,
    pub exponent: i32,
}

impl ArtificialStress {
    /// R of one particle from its in-plane stress and density. The principal stresses are
    /// `s₁,₂ = (σxx + σyy)/2 ± √(((σxx − σyy)/2)² + σxy²)` and the projector on the first
    /// principal direction is `½ [[1 + cos 2θ, sin 2θ], [sin 2θ, 1 − cos 2θ]]` with
    /// `cos 2θ = (σxx − σyy)/(2 rad)`, `sin 2θ = σxy/rad` (no trigonometric calls).
    #[inline]
    pub fn tensor(&self, sxx: f64, syy: f64, sxy: f64, rho: f64) -> (f64, f64, f64) {
        let mean = 0.5 * (sxx + syy);
        let half = 0.5 * (sxx - syy);
        let rad = (half * half + sxy * sxy).sqrt();
        let (s1, s2) = (mean + rad, mean - rad);
        if s1 <= 0.0 {
            // Both principal stresses compressive: nothing to counter.
            return (0.0, 0.0, 0.0);
        }
        let k = -self.epsilon / (rho * rho);
        let r1 = k * s1;
        let r2 = if s2 > 0.0 { k * s2 } else { 0.0 };
        if rad == 0.0 {
            return (r1, r1, 0.0);
        }
        let (cc, ss, cs) = (
            0.5 * (1.0 + half / rad),
            0.5 * (1.0 - half / rad),
            0.5 * sxy / rad,
        );
        (cc * r1 + ss * r2, ss * r1 + cc * r2, cs * (r1 - r2))
    }
}

impl PairTerm for ArtificialStress {
    fn name(&self) -> &'static str {
        "gray2001_artificial_stress"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let zero = L::splat(0.0);
        let (rxx, ryy, rxy) = (
            p.bracket(Col::Rxx),
            p.bracket(Col::Ryy),
            p.bracket(Col::Rxy),
        );
        // Lanes with R_i + R_j = 0 add zero (a no-op on the sums).
        let active = rxx.eq(zero).and(ryy.eq(zero)).and(rxy.eq(zero)).flip();
        if active.none() {
            return;
        }
        let (si, sj) = (p.of_i(Col::Spacing), p.of_j(Col::Spacing));
        let own = si.eq(sj).and(p.of_i(Col::H).eq(p.hj));
        let inv_w_dp = choose!(
            L,
            own,
            p.of_i(Col::InvWDp),
            L::splat(1.0) / p.kernel().w_lanes(L::splat(0.5) * (si + sj), p.inv_h)
        );
        let fij = p.kernel().w_lanes(p.r, p.inv_h) * inv_w_dp;
        let fn_ = fij.powi(self.exponent.unsigned_abs());
        let mj = p.mj;
        let fx = L::select(active, mj * fn_ * (rxx * p.gx + rxy * p.gy), zero);
        let fy = L::select(active, mj * fn_ * (rxy * p.gx + ryy * p.gy), zero);
        c.ax = c.ax + fx;
        c.ay = c.ay + fy;
        // The pair's work is booked as internal energy, half to each side, so the energy
        // budget closes: the artificial stress is part of the numerical stress.
        c.heat = c.heat - L::splat(0.5) * (p.vx * fx + p.vy * fy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_tensile_principal_stresses_are_countered() {
        let a = ArtificialStress {
            epsilon: 0.3,
            exponent: 4,
        };
        // Pure compression: nothing.
        assert_eq!(a.tensor(-1e6, -2e6, 0.0, 1.0), (0.0, 0.0, 0.0));
        // Uniaxial tension along x.
        let (xx, yy, xy) = a.tensor(1e6, 0.0, 0.0, 1.0);
        assert!((xx + 0.3e6).abs() < 1e-6 && yy.abs() < 1e-9 && xy.abs() < 1e-9);
        // The same tension rotated by 45°: σ = ½[[1,1],[1,1]]·1e6 gives R = −0.3·σ.
        let (xx, yy, xy) = a.tensor(0.5e6, 0.5e6, 0.5e6, 1.0);
        for v in [xx, yy, xy] {
            assert!((v + 0.15e6).abs() < 1e-6, "{v}");
        }
    }
}
