//! Hypoelastic stress rate, paper eqs. 9–11 with the Jaumann rate:
//!
//! `dS/dt = 2G (ε̇ − ⅓ tr ε̇ I) + Ω S − S Ω`, `ε̇ = ½(∇v + ∇vᵀ)`, `Ω = ½(∇v − ∇vᵀ)`.
//!
//! In 2D with `w = Ω_xy = ½(∂vx/∂y − ∂vy/∂x)` and the out-of-plane strain rate `ε̇_zz`:
//! `Ṡxx = 2G(ε̇xx − tr/3) + 2w Sxy`, `Ṡyy = 2G(ε̇yy − tr/3) − 2w Sxy`,
//! `Ṡxy = 2G ε̇xy + w(Syy − Sxx)`, `Ṡzz = 2G(ε̇_zz − tr/3)`, `tr = ε̇xx + ε̇yy + ε̇_zz`.
//! Plane strain has `ε̇_zz = 0`; in r–z (x = r) the z slot is the hoop direction θ, with
//! `ε̇_θθ = v_r/r` (Petschek & Libersky 1993), which the rotation leaves alone. Pressure
//! comes from the density (eq. 12), so only the deviator is integrated here.

/// Deviatoric stress rate `[Ṡxx, Ṡxy, Ṡyy, Ṡzz]` from the velocity gradient
/// `l = [∂vx/∂x, ∂vx/∂y, ∂vy/∂x, ∂vy/∂y]`, the out-of-plane strain rate `ezz` (0 in plane
/// strain, `v_r/r` in r–z) and the current deviator.
#[inline]
pub fn stress_rate(shear: f64, l: &[f64; 4], ezz: f64, sxx: f64, sxy: f64, syy: f64) -> [f64; 4] {
    let exx = l[0];
    let eyy = l[3];
    let exy = 0.5 * (l[1] + l[2]);
    let w = 0.5 * (l[1] - l[2]);
    let tr3 = (exx + eyy + ezz) / 3.0;
    let g2 = 2.0 * shear;
    [
        g2 * (exx - tr3) + 2.0 * w * sxy,
        g2 * exy + w * (syy - sxx),
        g2 * (eyy - tr3) - 2.0 * w * sxy,
        g2 * (ezz - tr3),
    ]
}

/// Von Mises equivalent strain rate `√(⅔ ε̇':ε̇')` with the out-of-plane rate `ezz` (0 in
/// plane strain) [1/s].
#[inline]
pub fn effective_strain_rate(l: &[f64; 4], ezz: f64) -> f64 {
    let tr3 = (l[0] + l[3] + ezz) / 3.0;
    let dxx = l[0] - tr3;
    let dyy = l[3] - tr3;
    let dzz = ezz - tr3;
    let dxy = 0.5 * (l[1] + l[2]);
    (2.0 / 3.0 * (dxx * dxx + dyy * dyy + dzz * dzz + 2.0 * dxy * dxy)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_rotation_rotates_stress_without_straining() {
        // v = ω(−y, x): ∂vx/∂y = −ω, ∂vy/∂x = ω.
        let om = 2.0;
        let l = [0.0, -om, om, 0.0];
        let r = stress_rate(1e9, &l, 0.0, 1.0, 0.0, -1.0);
        // S rotating with the body: dSxy/dt = ω (Sxx − Syy) = 2ω·... check against R S Rᵀ.
        assert!(r[0].abs() < 1e-12 && r[2].abs() < 1e-12 && r[3].abs() < 1e-12);
        assert!((r[1] - om * 2.0).abs() < 1e-12, "{r:?}");
        assert_eq!(effective_strain_rate(&l, 0.0), 0.0);
    }

    #[test]
    fn uniaxial_strain_gives_four_thirds_g() {
        // ε̇yy = −1: Syy rate = 2G(−1 + 1/3) = −4G/3.
        let r = stress_rate(3.0, &[0.0, 0.0, 0.0, -1.0], 0.0, 0.0, 0.0, 0.0);
        assert!(
            (r[2] + 4.0).abs() < 1e-12 && (r[0] - 2.0).abs() < 1e-12 && (r[3] - 2.0).abs() < 1e-12
        );
    }

    #[test]
    fn hoop_strain_alone_is_uniaxial_strain_along_z() {
        // ε̇_θθ = 1: Ṡzz = 2G(1 − 1/3) = 4G/3, Ṡxx = Ṡyy = −2G/3.
        let r = stress_rate(3.0, &[0.0; 4], 1.0, 0.0, 0.0, 0.0);
        assert!((r[3] - 4.0).abs() < 1e-12 && (r[0] + 2.0).abs() < 1e-12);
        assert!((r[2] + 2.0).abs() < 1e-12 && r[1] == 0.0);
        let e = effective_strain_rate(&[0.0; 4], 1.0);
        assert!((e - 2.0 / 3.0).abs() < 1e-12, "{e}");
    }
}
