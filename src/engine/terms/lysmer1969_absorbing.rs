//! Absorbing (non-reflecting) boundary: viscous dashpots on the faces of a body that the scene
//! continues beyond with a half-space of a given material (Lysmer & Kuhlemeyer 1969, "Finite
//! dynamic model for infinite media", J. Eng. Mech. Div. ASCE 95 (EM4), 859–877).
//!
//! A face with outward unit normal n, of length A per metre of depth (the particle's lattice
//! spacing Δx in 2D), receives the traction of the half-space's outgoing plane waves,
//!
//! `t = −ρ_b c_p,b (v·n) n − ρ_b c_s,b (v − (v·n) n)`,
//!
//! with ρ_b, c_p,b, c_s,b of the medium beyond (c_s = 0 for a fluid beyond, and on a fluid
//! particle's face, which carries no shear): so the particle's acceleration is
//! `a = t A / m_i`. For a plane wave at normal incidence the reflection
//! coefficient is `(Z − Z_b)/(Z + Z_b)`, Z = ρc of the body: zero when the medium beyond is the
//! body's own material, at every frequency. At oblique incidence the dashpots reflect part of
//! the wave, and on the particle lattice part of the shortest waves; `tests/absorbing.rs`
//! measures the reflection of P and S pulses.
//!
//! The dashpots are attached to the particles whose lattice cells face the boundary at the
//! start (a boundary of the reference configuration, as in the finite-element method); they
//! suit small displacements of that face. Their impulse counts with the walls'
//! (`wall_impulse_rel`), and the energy they take out is `energy.absorbed_j_m`. They limit
//! the time step to `k Δt ≤ 1` ([`crate::engine::scheme::Scheme::damping_time_step`]).

use crate::engine::particles::State;

/// One dashpot face on one particle (a corner particle has two).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dashpot {
    pub particle: usize,
    /// Outward unit normal of the face.
    pub normal: [f64; 2],
    /// `ρ_b c_p,b A / m_i` [1/s]: normal velocity → normal acceleration.
    pub normal_rate: f64,
    /// `ρ_b c_s,b A / m_i` [1/s]: tangential velocity → tangential acceleration.
    pub shear_rate: f64,
}

impl Dashpot {
    /// A face of length `area` [m per m of depth] with `normal`, on a particle of mass `mass`
    /// [kg/m], towards a medium of density `rho_b` and wave speeds `c_p`, `c_s`.
    pub fn new(
        particle: usize,
        normal: [f64; 2],
        area: f64,
        mass: f64,
        rho_b: f64,
        c_p: f64,
        c_s: f64,
    ) -> Dashpot {
        Dashpot {
            particle,
            normal,
            normal_rate: rho_b * c_p * area / mass,
            shear_rate: rho_b * c_s * area / mass,
        }
    }

    /// The face's acceleration of its particle at velocity `v`.
    #[inline]
    pub fn acceleration(&self, v: [f64; 2]) -> [f64; 2] {
        let [nx, ny] = self.normal;
        let vn = v[0] * nx + v[1] * ny;
        let (tx, ty) = (v[0] - vn * nx, v[1] - vn * ny);
        [
            -self.normal_rate * vn * nx - self.shear_rate * tx,
            -self.normal_rate * vn * ny - self.shear_rate * ty,
        ]
    }
}

/// Add the dashpots' accelerations at state `s` to `ax, ay` and to the boundary part
/// `wall_ax, wall_ay`, in list order (deterministic); return their power `Σ m_i a·v` [W/m]
/// (never positive).
pub fn apply(
    dashpots: &[Dashpot],
    s: &State,
    mass: &[f64],
    [ax, ay]: [&mut [f64]; 2],
    [wall_ax, wall_ay]: [&mut [f64]; 2],
) -> f64 {
    let mut power = 0.0;
    for d in dashpots {
        let i = d.particle;
        let v = [s.vx[i], s.vy[i]];
        let [dax, day] = d.acceleration(v);
        ax[i] += dax;
        ay[i] += day;
        wall_ax[i] += dax;
        wall_ay[i] += day;
        power += mass[i] * (dax * v[0] + day * v[1]);
    }
    power
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dashpot opposes the velocity with the P impedance along the normal and the S
    /// impedance across it, and never does positive work.
    #[test]
    fn normal_and_shear_parts_oppose_the_velocity() {
        // A 1 mm cell of ρ = 2500 kg/m³ against its own medium: the rates are c/Δx.
        let d = Dashpot::new(0, [0.0, -1.0], 1e-3, 2.5e-3, 2500.0, 5000.0, 3000.0);
        assert!((d.normal_rate / 5e6 - 1.0).abs() < 1e-12, "{d:?}");
        assert!((d.shear_rate / 3e6 - 1.0).abs() < 1e-12, "{d:?}");
        let a = d.acceleration([2.0, -1.0]);
        assert!((a[0] / -6e6 - 1.0).abs() < 1e-12, "{a:?}");
        assert!((a[1] / 5e6 - 1.0).abs() < 1e-12, "{a:?}");
        for v in [[1.0, 0.0], [0.0, 1.0], [-3.0, 2.0], [0.3, -0.7]] {
            let a = d.acceleration(v);
            assert!(a[0] * v[0] + a[1] * v[1] < 0.0);
        }
    }
}
