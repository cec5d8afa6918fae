//! Pressure-dependent strength of intact and damaged rock (Collins, Melosh & Ivanov 2004,
//! Meteorit. Planet. Sci. 39, 217), with Grady–Kipp damage.

use super::{DamageModel, FailureLaw, GradyKipp, Stress};
use crate::engine::material::{CollinsSpec, Solid, SolidSpec};
use crate::engine::InputError;

/// The yield strength Y on √J2 of Collins, Melosh & Ivanov (2004), P the pressure
/// (compression positive):
///
/// - intact: `Y_i = Y_0 + μ_i P/(1 + μ_i P/(Y_M − Y_0))` for P ≥ 0, `Y_0` below;
/// - damaged: `Y_d = Y_0d + μ_d P`, at least 0 and at most Y_i;
/// - at damage D: `Y = (1 − D) Y_i + D Y_d`.
///
/// So fully damaged rock keeps a frictional strength μ_d P under compression and has none at
/// zero or negative pressure. Granite values (the defaults of [`CollinsSpec`]) as tabulated
/// from Collins et al. (2004) in miluphcuda's `material-config/material_data/
/// granite.plasticity.cfg`: Y_0 = 90 MPa, μ_i = 2.0, Y_M = 1.5 GPa, Y_0d = 0, μ_d = 0.8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collins {
    pub spec: CollinsSpec,
}

impl Collins {
    /// Yield strength on √J2 [Pa] at pressure `p` [Pa] and damage `d`.
    pub fn yield_strength(&self, p: f64, d: f64) -> f64 {
        let c = &self.spec;
        let (y0, mu, ym) = (c.cohesion_pa, c.friction, c.limit_pa);
        let intact = if p > 0.0 {
            y0 + mu * p / (1.0 + mu * p / (ym - y0))
        } else {
            y0
        };
        // max/min, not clamp: an infinite pressure makes `intact` NaN, and clamp would panic.
        let damaged = (c.damaged_cohesion_pa + c.damaged_friction * p)
            .max(0.0)
            .min(intact);
        (1.0 - d) * intact + d * damaged
    }
}

/// Grady–Kipp damage ([`GradyKipp`]) with the Collins et al. (2004) strength ([`Collins`]):
/// damage grows by flaw activation as in `grady_kipp`, and it lowers the strength from the
/// intact to the frictional damaged one, instead of scaling the deviatoric stress away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradyKippCollins {
    pub damage: GradyKipp,
    pub strength: Collins,
}

impl FailureLaw for GradyKippCollins {
    fn from_solid(s: &Solid) -> Self {
        GradyKippCollins {
            damage: GradyKipp::from_solid(s),
            strength: Collins { spec: s.collins },
        }
    }

    fn validate(s: &SolidSpec, path: &str) -> Result<(), InputError> {
        let c = &s.collins;
        let bad = |f: &str, message: String| InputError {
            field: format!("{path}.collins.{f}"),
            message,
        };
        for (f, v) in [
            ("cohesion_pa", c.cohesion_pa),
            ("friction", c.friction),
            ("damaged_cohesion_pa", c.damaged_cohesion_pa),
            ("damaged_friction", c.damaged_friction),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(f, format!("must be ≥ 0, got {v}")));
            }
        }
        if !(c.limit_pa.is_finite() && c.limit_pa > c.cohesion_pa) {
            return Err(bad(
                "limit_pa",
                format!(
                    "must exceed cohesion_pa ({}), got {}",
                    c.cohesion_pa, c.limit_pa
                ),
            ));
        }
        Ok(())
    }
}

impl DamageModel for GradyKippCollins {
    fn name(&self) -> &'static str {
        "grady_kipp_collins"
    }
    fn update(&self, stress: &Stress, damage: f64, history: &mut [f64], dt: f64) -> f64 {
        self.damage.update(stress, damage, history, dt)
    }
    fn yield_strength(&self, pressure: f64, damage: f64) -> Option<f64> {
        Some(self.strength.yield_strength(pressure, damage))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strength_rises_with_pressure_and_damaged_rock_keeps_only_friction() {
        let c = Collins {
            spec: CollinsSpec::default(),
        };
        // Intact: Y_0 at zero pressure, rising, bounded by the von Mises limit.
        assert_eq!(c.yield_strength(0.0, 0.0), 90e6);
        assert_eq!(c.yield_strength(-50e6, 0.0), 90e6);
        let y1 = c.yield_strength(100e6, 0.0);
        assert!(
            (y1 - (90e6 + 200e6 / (1.0 + 200e6 / 1.41e9))).abs() < 1.0,
            "{y1}"
        );
        assert!(c.yield_strength(1e12, 0.0) < 1.5e9);
        assert!(c.yield_strength(1e12, 0.0) > 1.49e9);
        // Damaged: μ_d P in compression, nothing without it.
        assert!((c.yield_strength(100e6, 1.0) - 80e6).abs() < 1.0);
        assert_eq!(c.yield_strength(0.0, 1.0), 0.0);
        assert_eq!(c.yield_strength(-10e6, 1.0), 0.0);
        // Never above the intact strength; linear in D between.
        assert_eq!(c.yield_strength(10e9, 1.0), c.yield_strength(10e9, 0.0));
        let mid = c.yield_strength(100e6, 0.5);
        assert!((mid - 0.5 * (y1 + 80e6)).abs() < 1.0);
    }
}
