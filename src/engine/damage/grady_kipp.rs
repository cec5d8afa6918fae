//! Grady–Kipp rate-dependent flaw-activation damage (Benz & Asphaug 1995's incremental form).

use super::{DamageModel, FailureLaw, MohrCoulomb, Stress};
use crate::engine::material::{Solid, SolidSpec};
use crate::engine::InputError;

/// Grady–Kipp flaw-activation damage in the incremental form of Benz & Asphaug (1995,
/// Comput. Phys. Commun. 87, 253, eqs. 9–11; Grady & Kipp 1980, Int. J. Rock Mech. Min. Sci.
/// 17, 147), driven by the Mohr–Coulomb loading function so tension and shear share one law.
///
/// The equivalent strain is `ε = (σt/E)·F(σ)`, with F the loading function of
/// [`MohrCoulomb`] (F = 1 on the static envelope; in uniaxial tension `ε = σ1/E`, Benz &
/// Asphaug's strain). Flaws with activation strain ≤ ε number `N(ε) = k ε^m` per volume; each
/// active flaw grows a crack at `c_g`, and a particle of volume V = (4π/3) R³ holding
/// `n = N V` active flaws damages as `dD^(1/3)/dt = n^(1/3) c_g / R`, i.e.
///
/// `dD^(1/3)/dt = c_g (4π k ε^m / 3)^(1/3)`   while ε > 0,
///
/// independent of the particle size, while the particle is on or outside the static envelope
/// (F ≥ 1, ε ≥ ε_t = σt/E). Cracks grow only while so loaded: unloading stops damage.
///
/// The threshold: k is set so that the reference specimen (volume V_ref) holds one flaw
/// weaker than ε_t, `k V_ref ε_t^m = 1`. A particle of volume V holds on average
/// `V/V_ref` such flaws — 2.5e-7 for a 0.25 mm particle against the 54 mm disc — so in Benz &
/// Asphaug's explicit flaw assignment it has none below the envelope; the continuum form
/// without the threshold let any tension damage, however small, which made the quasi-static
/// strength fall towards zero with the loading rate and let SPH ringing of a few per cent of a
/// wave's amplitude damage a whole block.
///
/// Under a constant strain rate ε̇ from zero this integrates, from t_0 = ε_t/ε̇ on, to
/// `D^(1/3) = c_g (4πk/3)^(1/3) ε̇^(m/3) (t^(m/3+1) − t_0^(m/3+1))/(m/3 + 1)`: slow loading
/// fails at the static envelope, fast loading above it, the dynamic strength rising towards
/// ε̇^(3/(m+3)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradyKipp {
    pub youngs: f64,
    pub m: f64,
    /// `c_g (4π k / 3)^(1/3)` [1/s at ε = 1].
    pub rate: f64,
    pub envelope: MohrCoulomb,
}

impl FailureLaw for GradyKipp {
    fn from_solid(s: &Solid) -> Self {
        GradyKipp {
            youngs: s.youngs,
            m: s.weibull_m,
            rate: s.crack_speed * (4.0 * std::f64::consts::PI * s.weibull_k / 3.0).cbrt(),
            envelope: MohrCoulomb::new(s.tensile, s.compressive, s.friction_angle_deg),
        }
    }

    fn validate(s: &SolidSpec, path: &str) -> Result<(), InputError> {
        let bad = |f: &str, message: String| InputError {
            field: format!("{path}.{f}"),
            message,
        };
        if !(s.weibull_modulus.is_finite() && s.weibull_modulus >= 1.0) {
            return Err(bad(
                "weibull_modulus",
                format!("must be ≥ 1, got {}", s.weibull_modulus),
            ));
        }
        let v = s.flaw_reference_volume_m3;
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(
                "flaw_reference_volume_m3",
                format!("must be a positive number, got {v}"),
            ));
        }
        if let Some(k) = s.weibull_k_per_m3 {
            if !(k.is_finite() && k > 0.0) {
                return Err(bad(
                    "weibull_k_per_m3",
                    format!("must be a positive number, got {k}"),
                ));
            }
        }
        let f = s.crack_speed_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(bad(
                "crack_speed_fraction",
                format!("must lie in (0, 1] (cracks do not outrun the P wave), got {f}"),
            ));
        }
        Ok(())
    }
}

impl GradyKipp {
    /// Equivalent strain `(σt/E)·F(σ)`.
    pub fn equivalent_strain(&self, s: &Stress) -> f64 {
        self.envelope.tensile / self.youngs * self.envelope.loading(s)
    }
}

impl DamageModel for GradyKipp {
    fn name(&self) -> &'static str {
        "grady_kipp"
    }
    fn update(&self, stress: &Stress, damage: f64, _history: &mut [f64], dt: f64) -> f64 {
        let eps = self.equivalent_strain(stress);
        // Inside the static envelope (F < 1) no flaw is active.
        if damage >= 1.0 || eps < self.envelope.tensile / self.youngs {
            return damage;
        }
        let root = damage.cbrt() + dt * self.rate * eps.powf(self.m / 3.0);
        (root * root * root).min(1.0)
    }
}
