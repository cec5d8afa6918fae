//! Brittle damage: one interface, [`DamageModel`]; each model is one file (its law, the
//! check of its parameters, the per-particle history it keeps) plus one line in the
//! `failure_models!` list below, which makes it a value of [`FailureSpec`]
//! (`"failure": "<name>"` in a solid).
//!
//! Convention: tension positive. A particle's damage D ∈ [0, 1] scales what it carries
//! (see [`effective_stress`]): D = 1 means no tension and no deviatoric stress.

mod collins2004;
mod grady_kipp;
mod mohr_coulomb;

pub use collins2004::{Collins, GradyKippCollins};
pub use grady_kipp::GradyKipp;
pub use mohr_coulomb::MohrCoulomb;

use super::material::{Solid, SolidSpec};
use super::InputError;
use serde::{Deserialize, Serialize};

/// Full Cauchy stress of a plane-strain particle (tension positive) [Pa].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stress {
    pub xx: f64,
    pub yy: f64,
    pub xy: f64,
    pub zz: f64,
}

impl Stress {
    /// Largest and smallest principal stress (σ1 ≥ σ3) including the out-of-plane σzz.
    pub fn principal_extremes(&self) -> (f64, f64) {
        let m = 0.5 * (self.xx + self.yy);
        let r = (0.25 * (self.xx - self.yy).powi(2) + self.xy * self.xy).sqrt();
        let (a, b) = (m + r, m - r);
        (a.max(self.zz), b.min(self.zz))
    }
}

/// A damage law: given the stress a particle would carry intact, its damage so far and its
/// own history values, return its new damage after a step of length `dt`.
pub trait DamageModel: Send + Sync {
    fn name(&self) -> &'static str;

    /// How many history values (f64, starting at 0) each particle of this model keeps
    /// between steps beside its damage (a plastic strain, an activated-flaw count, ...). The
    /// simulation allocates them; only the model reads and writes them. Default 0.
    fn history_len(&self) -> usize {
        0
    }

    /// The new damage; `history` holds this particle's [`DamageModel::history_len`] values.
    fn update(&self, stress: &Stress, damage: f64, history: &mut [f64], dt: f64) -> f64;

    /// A strength model's yield strength on √J2 [Pa] at pressure `pressure` (compression
    /// positive) and damage `damage`: the deviatoric stress is returned radially onto it after
    /// each step, and damage acts through it alone (the deviator is not scaled by 1 − D nor
    /// dropped at failure). Default None: no strength model; the deviator carried is
    /// (1 − D) S and a failed particle drops it.
    fn yield_strength(&self, _pressure: f64, _damage: f64) -> Option<f64> {
        None
    }
}

/// How a registered model is made from a resolved solid, and the check of its parameters.
pub trait FailureLaw: DamageModel + Sized + 'static {
    fn from_solid(s: &Solid) -> Self;

    /// Check the spec's parameters this model uses (`path` is the solid's field path).
    fn validate(_s: &SolidSpec, _path: &str) -> Result<(), InputError> {
        Ok(())
    }
}

/// The registered damage models, `Variant(Type)`, one line each; the first is the default
/// (a model's serde name is its variant's `snake_case`; `none` is the elastic solid).
macro_rules! failure_models {
    ($(#[$d0:meta])* $v0:ident($t0:ty), $( $(#[$doc:meta])* $variant:ident($ty:ty), )*) => {
        /// Failure (damage) model of a solid.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
        #[serde(rename_all = "snake_case", deny_unknown_fields)]
        pub enum FailureSpec {
            /// Never fails (elastic).
            None,
            $(#[$d0])*
            #[default]
            $v0,
            $( $(#[$doc])* $variant, )*
        }

        /// Build the damage model of a solid, `None` for an elastic solid.
        pub fn model_for(solid: &Solid) -> Option<Box<dyn DamageModel>> {
            match solid.failure {
                FailureSpec::None => None,
                FailureSpec::$v0 => Some(Box::new(<$t0>::from_solid(solid))),
                $( FailureSpec::$variant => Some(Box::new(<$ty>::from_solid(solid))), )*
            }
        }

        /// Check the parameters of every model, not only the chosen one's: a study may
        /// switch the solid's `failure` through its parameters.
        pub fn validate_parameters(s: &SolidSpec, path: &str) -> Result<(), InputError> {
            <$t0>::validate(s, path)?;
            $( <$ty>::validate(s, path)?; )*
            Ok(())
        }
    };
}

failure_models! {
    /// Grady–Kipp damage with the pressure-dependent strength of intact and damaged rock of
    /// Collins, Melosh & Ivanov (2004), see [`GradyKippCollins`]: the default.
    GradyKippCollins(GradyKippCollins),
    /// Mohr–Coulomb with tension cut-off, see [`MohrCoulomb`].
    MohrCoulomb(MohrCoulomb),
    /// Rate-dependent flaw-activation damage (Grady & Kipp 1980 in the form of Benz & Asphaug
    /// 1995) driven by the Mohr–Coulomb loading function, see [`GradyKipp`].
    GradyKipp(GradyKipp),
}

/// Peak axial stress magnitude [Pa] of a material point under unconfined uniaxial loading at
/// the strain rate `rate` [1/s] (`sign` +1 tension, −1 compression): the intact stress is
/// uniaxial, ±E ε̇ t along y, the model integrates its damage along it, and the point carries
/// (1 − D) E ε̇ t (unconfined: failed, it holds nothing). The strain advances by 1e-4 of
/// `eps_scale` per step, up to 30 × it.
pub fn unconfined_strength(
    model: &dyn DamageModel,
    youngs: f64,
    rate: f64,
    sign: f64,
    eps_scale: f64,
) -> f64 {
    let d_eps = 1e-4 * eps_scale;
    let dt = d_eps / rate;
    let (mut d, mut peak) = (0.0f64, 0.0f64);
    let mut history = vec![0.0; model.history_len()];
    for n in 1..=300_000 {
        let eps = (n as f64 - 0.5) * d_eps;
        let s = Stress {
            xx: 0.0,
            yy: sign * youngs * eps,
            xy: 0.0,
            zz: 0.0,
        };
        d = model.update(&s, d, &mut history, dt);
        peak = peak.max((1.0 - d) * youngs * eps);
        if d >= 1.0 {
            break;
        }
    }
    peak
}

/// The dynamic increase factor of a solid's model against strain rate: `(rates, DIF)` for
/// unconfined tension (`sign` +1) or compression (−1), relative to the strength at the slowest
/// rate, 1e-3 1/s; rates in half decades up to 1e5 1/s.
pub fn dif_curve(model: &dyn DamageModel, solid: &Solid, sign: f64) -> (Vec<f64>, Vec<f64>) {
    let target = if sign > 0.0 {
        solid.tensile
    } else {
        solid.compressive
    };
    let scale = target / solid.youngs;
    let rates: Vec<f64> = (-6..=10).map(|k| 10f64.powf(k as f64 * 0.5)).collect();
    let s: Vec<f64> = rates
        .iter()
        .map(|&r| unconfined_strength(model, solid.youngs, r, sign, scale))
        .collect();
    let dif = s.iter().map(|x| x / s[0]).collect();
    (rates, dif)
}

/// A curve's value at `rate`, linear in log rate between its points (clamped at its ends).
pub fn at_rate(rates: &[f64], values: &[f64], rate: f64) -> f64 {
    let x = rate.log10();
    for k in 1..rates.len() {
        let (a, b) = (rates[k - 1].log10(), rates[k].log10());
        if x <= b {
            let w = ((x - a) / (b - a)).clamp(0.0, 1.0);
            return values[k - 1] + w * (values[k] - values[k - 1]);
        }
    }
    values.last().copied().unwrap_or(f64::NAN)
}

/// Split-Hopkinson-bar data of Rae, Kenkmann, Padmanabha, Poelchau & Schäfer (2020) for
/// Malsburg granite: `(strain rate [1/s], DIF)` of the 16 failed samples, DIF on their
/// quasi-static 149.3 MPa (the CSV beside this file gives the source and the strengths).
pub fn rae2020_malsburg_granite() -> Vec<(f64, f64)> {
    RAE2020_CSV
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("id"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((f.get(1)?.parse().ok()?, f.get(3)?.parse().ok()?))
        })
        .collect()
}

/// The data file itself (shipped with the source).
pub const RAE2020_CSV: &str = include_str!("rae2020_malsburg_granite_shpb.csv");

/// What a damaged particle carries: `p_eff = p` in compression and `(1 − D) p` in tension,
/// `S_eff = (1 − D) S`.
#[inline]
pub fn effective_stress(p: f64, d: f64) -> (f64, f64) {
    let keep = 1.0 - d;
    (if p >= 0.0 { p } else { keep * p }, keep)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uni(sigma: f64) -> Stress {
        Stress {
            xx: 0.0,
            yy: sigma,
            xy: 0.0,
            zz: 0.0,
        }
    }

    #[test]
    fn envelope_passes_through_both_uniaxial_strengths() {
        let mc = MohrCoulomb::new(10.7e6, 160e6, None);
        assert!(!mc.fails(&uni(10.6e6)));
        assert!(mc.fails(&uni(10.8e6)));
        assert!(!mc.fails(&uni(-159e6)));
        assert!(mc.fails(&uni(-161e6)));
        // Confinement strengthens: σ3 = −200 MPa with σ1 = −30 MPa holds.
        let confined = Stress {
            xx: -30e6,
            yy: -200e6,
            xy: 0.0,
            zz: -30e6,
        };
        assert!(!mc.fails(&confined));
        // Pure shear τ fails at τ where τ/σt + τ/σc = 1.
        let tau = 1.0 / (1.0 / 10.7e6 + 1.0 / 160e6);
        assert!(!mc.fails(&Stress {
            xx: 0.0,
            yy: 0.0,
            xy: 0.99 * tau,
            zz: 0.0
        }));
        assert!(mc.fails(&Stress {
            xx: 0.0,
            yy: 0.0,
            xy: 1.01 * tau,
            zz: 0.0
        }));
    }

    /// Constant strain rate: the update must converge to the closed form
    /// `D^(1/3) = r ε̇^(m/3) (t^(m/3+1) − t_0^(m/3+1))/(m/3 + 1)` from `t_0 = ε_t/ε̇` (no damage
    /// inside the static envelope); holding the load keeps damaging, unloading stops it.
    #[test]
    fn grady_kipp_matches_constant_rate_closed_form() {
        let g = crate::engine::material::Solid::from_spec(&Default::default());
        let gk = GradyKipp::from_solid(&g);
        let m = gk.m;
        let q = m / 3.0 + 1.0;
        for rate in [1e4_f64, 1e5, 1e6] {
            let t0 = g.tensile / g.youngs / rate;
            let root = |t: f64| gk.rate * rate.powf(m / 3.0) * (t.powf(q) - t0.powf(q)) / q;
            // t_half: D = 1/2, i.e. root = 0.5^(1/3).
            let t_half =
                (0.5f64.cbrt() * q / (gk.rate * rate.powf(m / 3.0)) + t0.powf(q)).powf(1.0 / q);
            assert!((root(t_half).powi(3) - 0.5).abs() < 1e-9);
            let steps = 4000;
            let dt = t_half / steps as f64;
            let mut d = 0.0;
            for n in 1..=steps {
                let t = (n as f64 - 0.5) * dt;
                d = gk.update(&uni(g.youngs * rate * t), d, &mut [], dt);
                if t < t0 {
                    assert_eq!(d, 0.0, "rate {rate}: damage inside the static envelope");
                }
            }
            assert!((d - 0.5).abs() < 2e-3, "rate {rate}: D = {d}");
            let sigma_f = g.youngs * rate * t_half;
            assert!(sigma_f > g.tensile, "rate {rate}: {sigma_f}");
            // Unloaded to hydrostatic compression (F < 0): no further damage.
            let hydro = Stress {
                xx: -50e6,
                yy: -50e6,
                xy: 0.0,
                zz: -50e6,
            };
            assert_eq!(gk.update(&hydro, d, &mut [], dt), d);
            // Held: keeps growing.
            assert!(gk.update(&uni(g.youngs * rate * t_half), d, &mut [], dt) > d);
        }
        // Static calibration: the reference specimen's weakest flaw sits at σt.
        let n_at_st = g.weibull_k * (g.tensile / g.youngs).powf(m) * 6.2e-5;
        assert!((n_at_st - 1.0).abs() < 1e-9);
    }

    #[test]
    fn grady_kipp_equivalent_strain_is_tensile_strain_in_uniaxial_tension() {
        let g = crate::engine::material::Solid::from_spec(&Default::default());
        let gk = GradyKipp::from_solid(&g);
        let e = gk.equivalent_strain(&uni(5e6));
        assert!((e - 5e6 / g.youngs).abs() < 1e-12 * e);
        // Uniaxial compression at σc sits on the static envelope as σt does in tension.
        let c = gk.equivalent_strain(&uni(-160e6));
        assert!((c - g.tensile / g.youngs).abs() < 1e-12);
    }

    #[test]
    fn given_friction_angle_keeps_compressive_strength() {
        let mc = MohrCoulomb::new(10.7e6, 160e6, Some(45.0));
        assert!(!mc.fails(&uni(-159e6)));
        assert!(mc.fails(&uni(-161e6)));
        assert!(mc.fails(&uni(10.8e6)));
    }
}
