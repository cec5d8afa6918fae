//! Materials and equations of state (SI units throughout).
//!
//! Water (paper Table 2): ρ0 = 1000 kg/m³, c0 = 1450 m/s. Granite (Table 3): ρ0 = 2500 kg/m³,
//! E = 52 GPa, ν = 0.25, σt = 10.7 MPa, σc = 160 MPa.

pub use super::damage::FailureSpec;
pub use super::eos::{Eos, EosKind};
use serde::{Deserialize, Serialize};

/// Water's cavitation pressure relative to the ambient: vapour pressure at 20 °C (2339 Pa)
/// minus one atmosphere (101 325 Pa). See [`FluidSpec::cavitation_pressure_pa`].
pub const WATER_CAVITATION_PRESSURE_PA: f64 = 2339.0 - 101_325.0;

/// A fluid material. Every field defaults to water (paper Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidSpec {
    /// Reference density ρ0 [kg/m³]. Default 1000.
    pub density_kg_m3: f64,
    /// Reference (bulk) sound speed c0 [m/s]. Default 1450 (Table 2).
    pub sound_speed_m_s: f64,
    /// Equation of state. Default `linear`.
    pub eos: EosKind,
    /// Tait exponent γ. Default 7.
    pub tait_gamma: f64,
    /// Hugoniot slope s of `Us = c0 + s·up` (Mie–Grüneisen). Default 2.0: the low-pressure
    /// slope `s = (1 + K0')/4` (Ruoff 1967, J. Appl. Phys. 38, 4976) with K0' = 7, the
    /// pressure derivative of water's bulk modulus that the Tait exponent also encodes;
    /// measured low-pressure water Hugoniots give s ≈ 2 (Nagayama et al. 2002, J. Appl. Phys. 91, 476).
    pub hugoniot_slope: f64,
    /// Grüneisen parameter Γ0 (Mie–Grüneisen). Default 0.11 = α K_s/(ρ c_p) of water at 20 °C.
    pub gruneisen_gamma0: f64,
    /// Cavitation pressure p_cav [Pa], relative to the ambient pressure (p = 0 at ρ0): the
    /// fluid's pressure never falls below it, `p = max(p_EOS(ρ, e), p_cav)` (a one-phase
    /// cavitation cut-off, the pressure cut-off of hydrocodes, e.g. LS-DYNA `*MAT_NULL`'s PC).
    /// Water that holds nuclei cavitates at about its vapour pressure (Brennen 1995,
    /// *Cavitation and Bubble Dynamics*, §1.2): 2.339 kPa at 20 °C (Wagner & Pruß 2002,
    /// J. Phys. Chem. Ref. Data 31, 387) against an ambient 101.325 kPa gives the default
    /// −98 986 Pa. `null`: no cut-off (the fluid carries any tension).
    pub cavitation_pressure_pa: Option<f64>,
}

impl Default for FluidSpec {
    fn default() -> Self {
        FluidSpec {
            density_kg_m3: 1000.0,
            sound_speed_m_s: 1450.0,
            eos: EosKind::Linear,
            tait_gamma: 7.0,
            hugoniot_slope: 2.0,
            gruneisen_gamma0: 0.11,
            cavitation_pressure_pa: Some(WATER_CAVITATION_PRESSURE_PA),
        }
    }
}

/// A solid material. Every field defaults to granite (paper Table 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolidSpec {
    /// Reference density ρ0 [kg/m³]. Default 2500.
    pub density_kg_m3: f64,
    /// Young's modulus E [Pa]. Default 52e9.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, in (−1, 0.5). Default 0.25.
    pub poisson_ratio: f64,
    /// Uniaxial tensile strength σt [Pa]. Default 10.7e6.
    pub tensile_strength_pa: f64,
    /// Uniaxial compressive strength σc [Pa]. Default 160e6.
    pub compressive_strength_pa: f64,
    /// Friction angle φ [degrees] of the Mohr–Coulomb envelope. Default: none, meaning the
    /// envelope through both uniaxial strengths, `sin φ = (σc − σt)/(σc + σt)` (61° for granite).
    pub friction_angle_deg: Option<f64>,
    /// Failure model: `grady_kipp_collins` (default: rate-dependent Grady–Kipp damage with the
    /// Collins et al. 2004 strength, so damaged rock keeps its friction under compression),
    /// `mohr_coulomb` (instantaneous, static strength), `grady_kipp` (damage only: a failed
    /// particle drops its deviator) or `none` (elastic).
    pub failure: FailureSpec,
    /// Weibull modulus m of the flaw population `n(ε) = k ε^m` (Grady–Kipp). Default 9,
    /// the value Benz & Asphaug (1995, Comput. Phys. Commun. 87, 253) use for basalt; Grady &
    /// Kipp (1980, Int. J. Rock Mech. Min. Sci. 17, 147) report m ≈ 6–10 for rocks.
    pub weibull_modulus: f64,
    /// Volume V_ref [m³] of the specimen the static tensile strength was measured on; with it
    /// the flaw density follows from σt: `k = 1/(V_ref (σt/E)^m)` (the weakest flaw of a
    /// specimen activates at the static strength). Default 6.2e-5, an ISRM Brazilian disc
    /// (54 mm diameter, 27 mm thick).
    pub flaw_reference_volume_m3: f64,
    /// Flaw density k [m⁻³] given directly; overrides `flaw_reference_volume_m3`. Default none.
    pub weibull_k_per_m3: Option<f64>,
    /// Crack growth speed as a fraction of the P-wave speed, `c_g = f c_p`. Default 0.4
    /// (Melosh, Ryan & Asphaug 1992, J. Geophys. Res. 97, 14735).
    pub crack_speed_fraction: f64,
    /// Strength of intact and damaged rock for `failure: grady_kipp_collins`.
    pub collins: CollinsSpec,
}

/// The Collins, Melosh & Ivanov (2004) strength parameters (`engine::damage::Collins`).
/// Defaults: granite, as tabulated from Collins et al. (2004) in miluphcuda's
/// `material-config/material_data/granite.plasticity.cfg`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollinsSpec {
    /// Intact cohesion Y_0 [Pa] (strength on √J2 at zero pressure). Default 90e6.
    pub cohesion_pa: f64,
    /// Intact internal friction μ_i. Default 2.0.
    pub friction: f64,
    /// Von Mises limit Y_M [Pa] of intact rock at high pressure. Default 1.5e9.
    pub limit_pa: f64,
    /// Cohesion Y_0d [Pa] of fully damaged rock. Default 0.
    pub damaged_cohesion_pa: f64,
    /// Friction μ_d of fully damaged rock. Default 0.8.
    pub damaged_friction: f64,
}

impl Default for CollinsSpec {
    fn default() -> Self {
        CollinsSpec {
            cohesion_pa: 90e6,
            friction: 2.0,
            limit_pa: 1.5e9,
            damaged_cohesion_pa: 0.0,
            damaged_friction: 0.8,
        }
    }
}

impl Default for SolidSpec {
    fn default() -> Self {
        SolidSpec {
            density_kg_m3: 2500.0,
            youngs_modulus_pa: 52e9,
            poisson_ratio: 0.25,
            tensile_strength_pa: 10.7e6,
            compressive_strength_pa: 160e6,
            friction_angle_deg: None,
            failure: FailureSpec::GradyKippCollins,
            weibull_modulus: 9.0,
            flaw_reference_volume_m3: 6.2e-5,
            weibull_k_per_m3: None,
            crack_speed_fraction: 0.4,
            collins: CollinsSpec::default(),
        }
    }
}

/// A material definition as users write it: a preset name or an explicit fluid or solid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MaterialSpec {
    /// Named preset: `water` or `granite`.
    Preset(String),
    Fluid(FluidSpec),
    Solid(SolidSpec),
}

impl MaterialSpec {
    /// Resolve presets. Errors name the unknown preset.
    pub fn resolve(&self) -> Result<MaterialSpec, String> {
        match self {
            MaterialSpec::Preset(p) => match p.as_str() {
                "water" => Ok(MaterialSpec::Fluid(FluidSpec::default())),
                "granite" => Ok(MaterialSpec::Solid(SolidSpec::default())),
                other => Err(format!("unknown preset `{other}` (known: water, granite)")),
            },
            m => Ok(m.clone()),
        }
    }
}

/// A resolved fluid with its equation of state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    pub rho0: f64,
    pub c0: f64,
    pub eos: Eos,
    /// Cavitation pressure [Pa] (−∞: none).
    pub p_cav: f64,
    /// The density at which the barotropic EOS reaches `p_cav` (0: no cut-off, an EOS that
    /// never falls to it, or an EOS whose pressure depends on the internal energy).
    pub rho_cav: f64,
}

impl Fluid {
    pub fn from_spec(s: &FluidSpec) -> Fluid {
        let (rho0, c0, eos) = (s.density_kg_m3, s.sound_speed_m_s, Eos::from_spec(s));
        let p_cav = s.cavitation_pressure_pa.unwrap_or(f64::NEG_INFINITY);
        let p_at = |r: f64| eos.pressure_and_sound_speed(rho0, c0, r, 0.0).0;
        let rho_cav = if eos.needs_energy() || !p_cav.is_finite() {
            // The cut-off density depends on e (or there is no cut-off): no closed-form energy.
            0.0
        } else if p_cav == 0.0 {
            rho0
        } else if p_at(1e-6 * rho0) >= p_cav {
            // The EOS never falls to p_cav: the cut-off never acts.
            0.0
        } else {
            // p_EOS(ρ, 0) rises with ρ and is 0 at ρ0 (a validated p_cav lies below 0).
            super::eos::bisect(1e-6 * rho0, rho0, |r| p_at(r) - p_cav)
        };
        Fluid {
            rho0,
            c0,
            eos,
            p_cav,
            rho_cav,
        }
    }

    /// Pressure and sound speed at density ρ and specific internal energy e [J/kg]: the
    /// EOS's, with the pressure cut off at the cavitation pressure (the sound speed stays
    /// the EOS's).
    #[inline]
    pub fn pressure_and_sound_speed(&self, rho: f64, e: f64) -> (f64, f64) {
        let (p, c) = self
            .eos
            .pressure_and_sound_speed(self.rho0, self.c0, rho, e);
        // Not `max`: a NaN pressure must stay NaN for the stability guards to see it.
        (if p < self.p_cav { self.p_cav } else { p }, c)
    }

    /// The simple wave's nonlinearity `N = d(u + c)/du = 1 + (ρ/c) ∂c/∂ρ` at (ρ, e), by a
    /// central difference of the EOS's sound speed (1 for the linear EOS, (γ + 1)/2 for Tait).
    pub fn nonlinearity(&self, rho: f64, e: f64) -> f64 {
        let d = 1e-5 * rho;
        let c = |r: f64| {
            self.eos
                .pressure_and_sound_speed(self.rho0, self.c0, r, e)
                .1
        };
        let c0 = c(rho);
        1.0 + rho / c0 * (c(rho + d) - c(rho - d)) / (2.0 * d)
    }

    /// Stored compression energy per unit mass `u(ρ) = ∫_{ρ0}^{ρ} p(ρ')/ρ'² dρ'` with the
    /// cut-off pressure: below ρ_cav, `u(ρ_cav) + p_cav (1/ρ_cav − 1/ρ)` (ρ_cav is 0 for an
    /// EOS whose pressure depends on the internal energy, so that branch never runs there).
    pub fn compression_energy(&self, rho: f64) -> f64 {
        if rho < self.rho_cav {
            self.eos
                .compression_energy(self.rho0, self.c0, self.rho_cav)
                + self.p_cav * (1.0 / self.rho_cav - 1.0 / rho)
        } else {
            self.eos.compression_energy(self.rho0, self.c0, rho)
        }
    }

    /// Whether pressure depends on internal energy (the energy equation must then be integrated
    /// for the pressure, not only for the energy budget).
    pub fn needs_energy(&self) -> bool {
        self.eos.needs_energy()
    }
}

/// A resolved hypoelastic solid (plane strain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    pub rho0: f64,
    /// Bulk modulus K = E/(3(1 − 2ν)).
    pub bulk: f64,
    /// Shear modulus G = E/(2(1 + ν)).
    pub shear: f64,
    /// P-wave speed `√((K + 4G/3)/ρ0)`: the fastest signal, used for the time step and viscosity.
    pub c_p: f64,
    pub tensile: f64,
    pub compressive: f64,
    pub friction_angle_deg: Option<f64>,
    pub failure: FailureSpec,
    /// Young's modulus E [Pa].
    pub youngs: f64,
    /// Weibull modulus m.
    pub weibull_m: f64,
    /// Flaw density k [m⁻³] of `n(ε) = k ε^m`.
    pub weibull_k: f64,
    /// Crack growth speed c_g [m/s].
    pub crack_speed: f64,
    pub collins: CollinsSpec,
}

impl Solid {
    pub fn from_spec(s: &SolidSpec) -> Solid {
        let e = s.youngs_modulus_pa;
        let nu = s.poisson_ratio;
        let bulk = e / (3.0 * (1.0 - 2.0 * nu));
        let shear = e / (2.0 * (1.0 + nu));
        let c_p = ((bulk + 4.0 * shear / 3.0) / s.density_kg_m3).sqrt();
        let m = s.weibull_modulus;
        let weibull_k = s.weibull_k_per_m3.unwrap_or_else(|| {
            1.0 / (s.flaw_reference_volume_m3 * (s.tensile_strength_pa / e).powf(m))
        });
        Solid {
            rho0: s.density_kg_m3,
            bulk,
            shear,
            c_p,
            tensile: s.tensile_strength_pa,
            compressive: s.compressive_strength_pa,
            friction_angle_deg: s.friction_angle_deg,
            failure: s.failure,
            youngs: e,
            weibull_m: m,
            weibull_k,
            crack_speed: s.crack_speed_fraction * c_p,
            collins: s.collins,
        }
    }

    /// Pressure from density, paper eq. 12 with `c² = K/ρ0`: `p = (K/ρ0)(ρ − ρ0)`.
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.bulk / self.rho0 * (rho - self.rho0)
    }

    /// Longitudinal impedance ρ0 c_p of the solid [kg/(m² s)].
    pub fn impedance(&self) -> f64 {
        self.rho0 * self.c_p
    }
}

/// A resolved material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    Fluid(Fluid),
    Solid(Solid),
}

impl Material {
    pub fn from_spec(spec: &MaterialSpec) -> Result<Material, String> {
        Ok(match spec.resolve()? {
            MaterialSpec::Fluid(f) => Material::Fluid(Fluid::from_spec(&f)),
            MaterialSpec::Solid(s) => Material::Solid(Solid::from_spec(&s)),
            MaterialSpec::Preset(_) => unreachable!("resolved above"),
        })
    }

    pub fn rho0(&self) -> f64 {
        match self {
            Material::Fluid(f) => f.rho0,
            Material::Solid(s) => s.rho0,
        }
    }

    /// Small-amplitude wave speeds `[c_p, c_s]` [m/s] at rest (a fluid: `[c0, 0]`).
    pub fn wave_speeds(&self) -> [f64; 2] {
        match self {
            Material::Fluid(f) => [f.c0, 0.0],
            Material::Solid(s) => [s.c_p, (s.shear / s.rho0).sqrt()],
        }
    }

    /// Pressure and sound speed of the material's equation of state (solids: volumetric part,
    /// sound speed c_p).
    #[inline]
    pub fn pressure_and_sound_speed(&self, rho: f64, e: f64) -> (f64, f64) {
        match self {
            Material::Fluid(f) => f.pressure_and_sound_speed(rho, e),
            Material::Solid(s) => (s.pressure(rho), s.c_p),
        }
    }

    /// Stored compression energy per unit mass `u(ρ) = ∫_{ρ0}^{ρ} p(ρ')/ρ'² dρ'` of a
    /// barotropic equation of state (for the energy budget). Mie–Grüneisen fluids carry their
    /// energy in `e` and return 0 here.
    pub fn compression_energy(&self, rho: f64) -> f64 {
        match self {
            // The linear EOS's energy with c² = K/ρ0.
            Material::Solid(s) => s.bulk / s.rho0 * ((rho / s.rho0).ln() + s.rho0 / rho - 1.0),
            Material::Fluid(f) => f.compression_energy(rho),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn granite_wave_speeds() {
        let g = Solid::from_spec(&SolidSpec::default());
        assert!((g.bulk - 34.6667e9).abs() < 1e6);
        assert!((g.shear - 20.8e9).abs() < 1e3);
        assert!((g.c_p - 4996.0).abs() < 1.0, "c_p = {}", g.c_p);
    }

    #[test]
    fn eos_reference_state_and_sound_speed() {
        for &eos in EosKind::ALL {
            let f = Fluid::from_spec(&FluidSpec {
                eos,
                ..Default::default()
            });
            let (p, c) = f.pressure_and_sound_speed(1000.0, 0.0);
            assert!(p.abs() < 1e-6, "{eos:?}");
            assert!((c - 1450.0).abs() < 1e-6, "{eos:?}: c = {c}");
            // Sound speed equals dp/dρ at e = 0 near the reference state (isentrope ≈ Hugoniot).
            let d = 1e-3;
            let dp = (f.pressure_and_sound_speed(1000.0 + d, 0.0).0
                - f.pressure_and_sound_speed(1000.0 - d, 0.0).0)
                / (2.0 * d);
            assert!((dp.sqrt() - 1450.0).abs() < 0.5, "{eos:?}: {}", dp.sqrt());
        }
    }

    #[test]
    fn compression_energy_is_integral_of_p_over_rho_squared() {
        for m in [
            Material::Fluid(Fluid::from_spec(&FluidSpec::default())),
            Material::Fluid(Fluid::from_spec(&FluidSpec {
                eos: EosKind::Tait,
                ..Default::default()
            })),
            Material::Solid(Solid::from_spec(&SolidSpec::default())),
        ] {
            let rho0 = m.rho0();
            // Compression, and expansion past the fluids' cavitation cut-off (ρ_cav ≈ 0.99995 ρ0).
            for rho in [rho0 * 1.2, rho0 * 0.9] {
                let n = 20000;
                let mut s = 0.0;
                for k in 0..n {
                    let r = rho0 + (k as f64 + 0.5) * (rho - rho0) / n as f64;
                    s += m.pressure_and_sound_speed(r, 0.0).0 / (r * r) * (rho - rho0) / n as f64;
                }
                let u = m.compression_energy(rho);
                assert!((u - s).abs() < 1e-6 * s.abs(), "{u} vs {s} at {rho}");
            }
        }
    }

    #[test]
    fn fluid_pressure_never_falls_below_the_cavitation_pressure() {
        for eos in EosKind::ALL {
            let spec = FluidSpec {
                eos: *eos,
                ..Default::default()
            };
            let f = Fluid::from_spec(&spec);
            let p_eos = |rho: f64| f.eos.pressure_and_sound_speed(f.rho0, f.c0, rho, 0.0).0;
            if f.needs_energy() {
                // p_EOS depends on e: no single cut-off density; the clamp still holds at e > 0.
                assert_eq!(f.rho_cav, 0.0, "{eos:?}");
                for (rho, e) in [(900.0, 0.0), (900.0, 1e3), (900.0, 1e5), (999.99, 1e5)] {
                    let p = f.pressure_and_sound_speed(rho, e).0;
                    let p_e = f.eos.pressure_and_sound_speed(f.rho0, f.c0, rho, e).0;
                    assert_eq!(
                        p,
                        p_e.max(WATER_CAVITATION_PRESSURE_PA),
                        "{eos:?} at {rho}, {e}"
                    );
                }
                // Heat lifts the pressure of slightly stretched water above the cut-off.
                let (p, _) = f.pressure_and_sound_speed(999.99, 1e5);
                assert!(p > WATER_CAVITATION_PRESSURE_PA, "{eos:?}: {p}");
            } else {
                assert!((p_eos(f.rho_cav) / WATER_CAVITATION_PRESSURE_PA - 1.0).abs() < 1e-9);
                assert!(
                    f.rho_cav > 999.9 && f.rho_cav < 1000.0,
                    "{eos:?}: {}",
                    f.rho_cav
                );
                // Right at the cut-off density: clamped below it, the EOS's own above it.
                let below = f.rho_cav * (1.0 - 1e-9);
                assert_eq!(
                    f.pressure_and_sound_speed(below, 0.0).0,
                    WATER_CAVITATION_PRESSURE_PA
                );
                let above = f.rho_cav * (1.0 + 1e-9);
                assert_eq!(f.pressure_and_sound_speed(above, 0.0).0, p_eos(above));
            }
            for rho in [900.0, 999.9] {
                let (p, c) = f.pressure_and_sound_speed(rho, 0.0);
                assert_eq!(p, WATER_CAVITATION_PRESSURE_PA, "{eos:?} at {rho}");
                assert_eq!(c, f.eos.pressure_and_sound_speed(f.rho0, f.c0, rho, 0.0).1);
            }
            // NaN stays NaN (the stability guards look for it).
            assert!(
                f.pressure_and_sound_speed(f64::NAN, 0.0).0.is_nan(),
                "{eos:?}"
            );
            if f.needs_energy() {
                assert!(f.pressure_and_sound_speed(900.0, f64::NAN).0.is_nan());
            }
            // Compression and small tension are the EOS's own.
            for rho in [999.99, 1000.0, 1001.0, 1100.0] {
                assert_eq!(f.pressure_and_sound_speed(rho, 0.0).0, p_eos(rho));
            }
            let free = Fluid::from_spec(&FluidSpec {
                cavitation_pressure_pa: None,
                ..spec
            });
            assert_eq!(free.pressure_and_sound_speed(900.0, 0.0).0, p_eos(900.0));
            assert_eq!(free.rho_cav, 0.0);
            let at_zero = Fluid::from_spec(&FluidSpec {
                cavitation_pressure_pa: Some(0.0),
                ..spec
            });
            assert_eq!(at_zero.pressure_and_sound_speed(900.0, 0.0).0, 0.0);
            if !f.needs_energy() {
                assert_eq!(at_zero.rho_cav, f.rho0);
                // A cut-off the EOS never falls to leaves it alone (Tait's floor is −ρ0c0²/7).
                let unreached = Fluid::from_spec(&FluidSpec {
                    cavitation_pressure_pa: Some(-1e15),
                    ..spec
                });
                assert_eq!(unreached.rho_cav, 0.0, "{eos:?}");
                assert_eq!(
                    unreached.compression_energy(900.0),
                    f.eos.compression_energy(f.rho0, f.c0, 900.0)
                );
            }
        }
    }
}
