//! Mohr–Coulomb failure with a tension cut-off: instantaneous, static strength.

use super::{DamageModel, FailureLaw, Stress};
use crate::engine::material::{Solid, SolidSpec};
use crate::engine::InputError;

/// Mohr–Coulomb failure with a tension cut-off (e.g. Jaeger, Cook & Zimmerman,
/// *Fundamentals of Rock Mechanics*, 4th ed., §4.5–4.6).
///
/// With σ1 ≥ σ3 the principal stresses (tension positive), friction angle φ and cohesion
/// c = σc (1 − sin φ)/(2 cos φ) (so the envelope passes through the uniaxial compressive
/// strength σc), the particle fails when
///
/// `σ1 (1 + sin φ) − σ3 (1 − sin φ) ≥ σc (1 − sin φ)`   (shear) or   `σ1 ≥ σt`   (tension).
///
/// By default φ is taken from the two strengths, `sin φ = (σc − σt)/(σc + σt)`; the shear line
/// then reads `σ1/σt − σ3/σc ≥ 1` and meets the tension cut-off exactly at uniaxial tension.
/// Failure is instantaneous: D jumps from 0 to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MohrCoulomb {
    pub tensile: f64,
    pub compressive: f64,
    pub sin_phi: f64,
}

impl MohrCoulomb {
    pub fn new(tensile: f64, compressive: f64, friction_angle_deg: Option<f64>) -> Self {
        let sin_phi = match friction_angle_deg {
            Some(phi) => phi.to_radians().sin(),
            None => (compressive - tensile) / (compressive + tensile),
        };
        MohrCoulomb {
            tensile,
            compressive,
            sin_phi,
        }
    }

    /// Loading function `F = max(σ1/σt, (σ1(1 + sin φ) − σ3(1 − sin φ))/(σc(1 − sin φ)))`:
    /// F ≥ 1 on or outside the envelope.
    pub fn loading(&self, s: &Stress) -> f64 {
        let (s1, s3) = s.principal_extremes();
        let sp = self.sin_phi;
        (s1 / self.tensile)
            .max((s1 * (1.0 + sp) - s3 * (1.0 - sp)) / (self.compressive * (1.0 - sp)))
    }

    /// Whether a stress state lies on or outside the failure envelope.
    pub fn fails(&self, s: &Stress) -> bool {
        self.loading(s) >= 1.0
    }
}

impl FailureLaw for MohrCoulomb {
    fn from_solid(s: &Solid) -> Self {
        MohrCoulomb::new(s.tensile, s.compressive, s.friction_angle_deg)
    }

    fn validate(s: &SolidSpec, path: &str) -> Result<(), InputError> {
        if let Some(phi) = s.friction_angle_deg {
            if !(0.0..90.0).contains(&phi) {
                return Err(InputError {
                    field: format!("{path}.friction_angle_deg"),
                    message: format!("must lie in [0, 90), got {phi}"),
                });
            }
        }
        Ok(())
    }
}

impl DamageModel for MohrCoulomb {
    fn name(&self) -> &'static str {
        "mohr_coulomb"
    }
    fn update(&self, stress: &Stress, damage: f64, _history: &mut [f64], _dt: f64) -> f64 {
        if damage >= 1.0 || self.fails(stress) {
            1.0
        } else {
            damage
        }
    }
}
