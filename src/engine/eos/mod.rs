//! Equations of state of fluids: one file per EOS, each with its pressure and sound speed,
//! stored compression energy, shock speed (for the exact 1D impact of
//! [`crate::engine::oracle`]) and the check of its parameters, plus one line in the `eos!`
//! list below, which makes it a value of [`EosKind`] (`"eos": "<name>"` in a fluid).

mod linear;
mod mie_gruneisen;
mod tait;

pub use linear::Linear;
pub use mie_gruneisen::MieGruneisen;
pub use tait::Tait;

use super::material::{Fluid, FluidSpec};
use super::InputError;
use serde::{Deserialize, Serialize};

/// One equation of state with its constants resolved from a [`FluidSpec`].
pub trait EquationOfState: Sized {
    /// Its constants from the fluid's spec.
    fn from_spec(s: &FluidSpec) -> Self;

    /// Check the spec's parameters this EOS uses (`path` is the fluid's field path).
    fn validate(_s: &FluidSpec, _path: &str) -> Result<(), InputError> {
        Ok(())
    }

    /// Pressure [Pa] and sound speed [m/s] at density ρ and specific internal energy e
    /// [J/kg], for reference density ρ0 and sound speed c0.
    fn pressure_and_sound_speed(&self, rho0: f64, c0: f64, rho: f64, e: f64) -> (f64, f64);

    /// Whether pressure depends on internal energy (the energy equation must then be
    /// integrated for the pressure, not only for the energy budget). Default false.
    fn needs_energy(&self) -> bool {
        false
    }

    /// Stored compression energy per unit mass `u(ρ) = ∫_{ρ0}^{ρ} p(ρ')/ρ'² dρ'` of a
    /// barotropic EOS (for the energy budget); an EOS that carries its energy in `e`
    /// returns 0.
    fn compression_energy(&self, rho0: f64, c0: f64, rho: f64) -> f64;

    /// Shock speed Us for a particle-velocity jump `up` into the fluid at rest (the
    /// Rankine–Hugoniot jump with this EOS).
    fn shock_speed(&self, fluid: &Fluid, up: f64) -> f64;
}

/// The registered equations of state: `Variant(Type)`, one line each (the serde name is
/// the variant's `snake_case`).
macro_rules! eos {
    ($( $(#[$doc:meta])* $variant:ident($ty:ty), )*) => {
        /// Water equation of state, as named in a fluid's `eos` field.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
        #[serde(rename_all = "snake_case")]
        pub enum EosKind {
            #[default]
            $( $(#[$doc])* $variant, )*
        }

        impl EosKind {
            /// Every EOS.
            pub const ALL: &'static [EosKind] = &[$(EosKind::$variant),*];
        }

        /// An equation of state with its constants.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Eos {
            $( $variant($ty), )*
        }

        impl Eos {
            /// The EOS a spec names, with its constants.
            pub fn from_spec(s: &FluidSpec) -> Eos {
                match s.eos {
                    $( EosKind::$variant => Eos::$variant(<$ty>::from_spec(s)), )*
                }
            }

            /// Check the parameters of every EOS, not only the chosen one's: a study's `eos`
            /// axis may switch the fluid to any of them.
            pub fn validate_parameters(s: &FluidSpec, path: &str) -> Result<(), InputError> {
                $( <$ty>::validate(s, path)?; )*
                Ok(())
            }

            #[inline(always)]
            pub fn pressure_and_sound_speed(&self, rho0: f64, c0: f64, rho: f64, e: f64) -> (f64, f64) {
                match self {
                    $( Eos::$variant(t) => t.pressure_and_sound_speed(rho0, c0, rho, e), )*
                }
            }

            pub fn needs_energy(&self) -> bool {
                match self {
                    $( Eos::$variant(t) => t.needs_energy(), )*
                }
            }

            pub fn compression_energy(&self, rho0: f64, c0: f64, rho: f64) -> f64 {
                match self {
                    $( Eos::$variant(t) => t.compression_energy(rho0, c0, rho), )*
                }
            }

            pub fn shock_speed(&self, fluid: &Fluid, up: f64) -> f64 {
                match self {
                    $( Eos::$variant(t) => t.shock_speed(fluid, up), )*
                }
            }
        }
    };
}

eos! {
    /// Morris et al. (1997), paper eq. 12: `p = c0² (ρ − ρ0)`.
    Linear(Linear),
    /// Tait (Monaghan 1994): `p = B ((ρ/ρ0)^γ − 1)`, `B = ρ0 c0²/γ`.
    Tait(Tait),
    /// Mie–Grüneisen with a linear `Us = c0 + s·up` Hugoniot as reference curve
    /// (e.g. Meyers, *Dynamic Behavior of Materials*, 1994, §5).
    MieGruneisen(MieGruneisen),
}

/// Bisection of a sign change of `f` on [a, b] (200 halvings).
pub(crate) fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let fm = f(m);
        if (fm > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
