//! A job: a scene plus numerical settings and an end time; and what a job returns.

use super::kernel::Kernel;
use super::scene::SceneSpec;
use super::InputError;
use serde::{Deserialize, Serialize};

/// Fluid–solid coupling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// Every pair through eq. 7 with each particle's own stress.
    #[default]
    Monolithic,
    /// The paper's eqs. 14–17 (Antoci et al. 2007): fluid neighbours act on the solid as
    /// ghost particles carrying an interface stress.
    InterfaceStress,
}

/// When bodies start to interact (`engine::contact`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactMode {
    /// A fluid body and another body interact once their surfaces meet (particle cells
    /// `(Δx_i + Δx_j)/2` apart), and from then on through every pair within the kernel
    /// support. Two solid bodies interact as in plain SPH (see `engine::contact::gated`).
    #[default]
    Surface,
    /// Plain SPH: every pair within the kernel support interacts, so bodies load each other
    /// from `h_i + h_j − (Δx_i + Δx_j)/2` before they touch (the engine before physics
    /// version 9).
    Kernel,
}

/// Between which particles the viscosity also damps separation (`engine::terms::
/// monaghan1992_viscosity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ViscosityExpansion {
    /// Approaching pairs only, everywhere (Monaghan 1992 as the paper has it).
    None,
    /// Solid–solid and solid–wall pairs also when receding: the release fronts in the rock
    /// stop ringing into tension that fails it.
    #[default]
    Solid,
    /// Every pair also when receding.
    All,
}

/// The impedance the viscosity's linear term uses in a pair of two materials
/// (`engine::terms::monaghan1992_viscosity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceViscosity {
    /// The pair's mean density times its mean sound speed, ρ̄c̄, as within one material
    /// (Monaghan 1992).
    #[default]
    Mean,
    /// The two-sided acoustic impedance 2Z_iZ_j/(Z_i + Z_j), Z = ρc, the dissipation of the
    /// acoustic Riemann solution at a contact of two materials (Parshikov & Medin 2002):
    /// 0.56 of the mean form's for water on granite.
    Impedance,
}

impl InterfaceViscosity {
    fn is_mean(&self) -> bool {
        *self == InterfaceViscosity::Mean
    }
}

/// How the pair terms of an axisymmetric (r–z) scene weight a pair (see
/// `engine::scheme::Scheme::with_geometry`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RzPairs {
    /// Petschek & Libersky (1993): the pairs sum with the planar masses `m_j/(2π r_j)`;
    /// exact for linear fields up to the axis, axial momentum conserved only to the
    /// truncation error.
    #[default]
    PlanarMass,
    /// Ring-mass symmetric pairs: `m_j (w_i X_i + w_j X_j)` with `w = 1/(2π r̃)`, r̃ the
    /// lattice-smoothed radius (after García-Senz et al. 2009), and hoop terms that share one
    /// factor between force and strain rate: axial momentum and energy conserved to round-off.
    RingMass,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl RzPairs {
    pub fn is_planar_mass(&self) -> bool {
        *self == RzPairs::PlanarMass
    }
}

/// Numerical settings. Defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Smoothing kernel. Default `cubic_spline`.
    pub kernel: Kernel,
    /// h = h_factor · Δx for each particle. Default 1.5.
    pub h_factor: f64,
    /// Courant number C in `Δt = C min(h/(c + |v|), √(h/|a|))`, in (0, 5]. Default 0.2.
    /// Measured on the paper case with rigid walls: no energy growth up to 1.0; at 1.5, 2, 3
    /// and 5 the guards stop the run (energy growth, time-step collapse). Absorbing walls also
    /// cap the step at k Δt ≤ 1 for their dashpots (k = ρ_b c_b Δx/m), which holds C near
    /// 0.67 for a granite face on granite. Values above 1 exist for stability studies.
    pub cfl: f64,
    /// Fluid–solid coupling. Default `monolithic`.
    pub coupling: Coupling,
    /// When two bodies start to interact: `surface` (default) or `kernel`.
    pub contact: ContactMode,
    /// Monaghan viscosity α. Default 1.
    pub viscosity_alpha: f64,
    /// Raise the fluids' α in shocks to the level a monotone shock front needs and let it
    /// decay behind them (`engine::terms::cullen2010_viscosity_switch`); α never falls below
    /// `viscosity_alpha`, and solids keep it. Removes the crest behind Tait and Mie–Grüneisen
    /// shocks (+14 → +1.7 % at 885 m/s). Default false (off, so job keys and results stay as
    /// they were): with it the contact-window peaks show the interface layer's own deficit,
    /// which the crest had partly hidden (README, Known limits).
    #[serde(skip_serializing_if = "is_false")]
    pub viscosity_switch: bool,
    /// Correct the pair gradients near a fluid–solid contact so that the kernel's partition of
    /// unity holds across it (`engine::terms::partition_correction`): the contact-window peaks
    /// then lose the first-order error of the layer where water and rock of different spacings
    /// meet (verified on the plane impact from water/rock 0.25/0.125 mm, either coupling).
    /// Plane scenes only. Default false: on jets from about 1600 m/s (paper case) it lets the
    /// jet's edge interpenetrate the rock, and the guard stops the job (README, Known limits).
    #[serde(skip_serializing_if = "is_false")]
    pub partition_correction: bool,
    /// The impedance of the viscosity's linear term between two materials: `mean` (default,
    /// ρ̄c̄) or `impedance` (2Z_iZ_j/(Z_i + Z_j)). With `impedance` the plane impact's rock
    /// window no longer overshoots at first contact where the water is coarse (0.5/0.5 mm,
    /// 300 m/s: +2.0 % against +11.1 %).
    #[serde(skip_serializing_if = "InterfaceViscosity::is_mean")]
    pub interface_viscosity: InterfaceViscosity,
    /// Monaghan viscosity β. Default 2.
    pub viscosity_beta: f64,
    /// η²/h² in the viscosity denominator. Default 0.01.
    pub viscosity_eta2_h2: f64,
    /// Where the viscosity's linear term also acts on receding pairs: `none`, `solid`
    /// (default) or `all`.
    pub viscosity_expansion: ViscosityExpansion,
    /// Gray–Monaghan–Swift artificial stress in solids. Default on.
    pub artificial_stress: bool,
    /// Artificial stress ε. Default 0.3.
    pub artificial_stress_epsilon: f64,
    /// Artificial stress exponent n. Default 4.
    pub artificial_stress_exponent: i32,
    /// δ of the Molteni–Colagrossi density diffusion between fluid particles of one material;
    /// 0 leaves the term out. Default 0.
    pub density_diffusion_delta: f64,
    /// Skip quiescent pairs: two particles both at rest state (zero stress and pressure,
    /// reference density) with exactly the same velocity give each other exactly zero rates,
    /// so results are bit-identical; only the work changes. Default true.
    pub skip_quiescent: bool,
    /// Evaluate the pair terms four pairs at a time in AVX2 vector lanes where the CPU has
    /// AVX2 (x86-64); the terms are written once over the lane type and compute every pair
    /// with the scalar path's operations, so results are bit-identical; only the speed
    /// changes. Default true.
    pub vector_lanes: bool,
    /// Steps between the periodic stability guards (domain, walls, interpenetration,
    /// clumping, energy growth; see `engine::guards`). Default 10.
    pub guard_every_steps: u64,
    /// Pair weighting in axisymmetric scenes: `planar_mass` (default) or `ring_mass`
    /// (conservative; `engine::scheme::Scheme::with_geometry`). Ignored in plane scenes.
    #[serde(skip_serializing_if = "RzPairs::is_planar_mass")]
    pub rz_pairs: RzPairs,
    /// Largest relative growth of total energy before the job is stopped as unstable.
    /// Default 0.05.
    pub max_energy_growth: f64,
    /// Longest flight before first contact [µs]; a job that has not made contact by then
    /// fails. Default 1000.
    pub max_flight_us: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            kernel: Kernel::CubicSpline,
            h_factor: 1.5,
            cfl: 0.2,
            coupling: Coupling::Monolithic,
            contact: ContactMode::Surface,
            viscosity_alpha: 1.0,
            viscosity_switch: false,
            partition_correction: false,
            interface_viscosity: InterfaceViscosity::Mean,
            viscosity_beta: 2.0,
            viscosity_eta2_h2: 0.01,
            viscosity_expansion: ViscosityExpansion::Solid,
            artificial_stress: true,
            artificial_stress_epsilon: 0.3,
            artificial_stress_exponent: 4,
            density_diffusion_delta: 0.0,
            skip_quiescent: true,
            vector_lanes: true,
            guard_every_steps: 10,
            rz_pairs: RzPairs::PlanarMass,
            max_energy_growth: 0.05,
            max_flight_us: 1000.0,
        }
    }
}

/// What to keep of a run besides the metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Interval of history rows and probe samples [µs]. Default: end time / 200.
    pub history_interval_us: Option<f64>,
    /// Include the final particle state in the result. Default true.
    pub final_state: bool,
    /// Particle snapshots every this many µs after the origin (for VTK time series).
    /// Default none.
    pub snapshot_interval_us: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            history_interval_us: None,
            final_state: true,
            snapshot_interval_us: None,
        }
    }
}

/// One job: what `jetcut simulate` reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    pub scene: SceneSpec,
    #[serde(default)]
    pub numerics: Numerics,
    /// Simulated time after the time origin (first contact by default) [µs].
    pub end_time_us: f64,
    #[serde(default)]
    pub output: OutputSpec,
}

/// Most particle snapshots a job may ask for (each holds every particle).
pub const MAX_SNAPSHOTS: f64 = 1e4;
/// Most history rows a job may ask for.
pub const MAX_HISTORY_ROWS: f64 = 1e6;

fn bad(field: &str, message: String) -> InputError {
    InputError {
        field: field.to_string(),
        message,
    }
}

impl Numerics {
    pub fn validate(&self) -> Result<(), InputError> {
        let n = self;
        if !(n.h_factor.is_finite() && (1.0..=3.0).contains(&n.h_factor)) {
            return Err(bad(
                "numerics.h_factor",
                format!("must lie in [1, 3], got {}", n.h_factor),
            ));
        }
        if !(n.cfl.is_finite() && n.cfl > 0.0 && n.cfl <= 5.0) {
            return Err(bad(
                "numerics.cfl",
                format!("must lie in (0, 5], got {}", n.cfl),
            ));
        }
        for (f, v) in [
            ("numerics.viscosity_alpha", n.viscosity_alpha),
            ("numerics.viscosity_beta", n.viscosity_beta),
            (
                "numerics.artificial_stress_epsilon",
                n.artificial_stress_epsilon,
            ),
            (
                "numerics.density_diffusion_delta",
                n.density_diffusion_delta,
            ),
            ("numerics.max_energy_growth", n.max_energy_growth),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(f, format!("must be ≥ 0, got {v}")));
            }
        }
        if !(n.viscosity_eta2_h2.is_finite() && n.viscosity_eta2_h2 > 0.0) {
            return Err(bad(
                "numerics.viscosity_eta2_h2",
                format!("must be > 0, got {}", n.viscosity_eta2_h2),
            ));
        }
        if !(1..=12).contains(&n.artificial_stress_exponent) {
            return Err(bad(
                "numerics.artificial_stress_exponent",
                format!("must lie in 1..=12, got {}", n.artificial_stress_exponent),
            ));
        }
        if n.guard_every_steps == 0 {
            return Err(bad(
                "numerics.guard_every_steps",
                "must be at least 1".to_string(),
            ));
        }
        if !(n.max_flight_us.is_finite() && n.max_flight_us >= 0.0) {
            return Err(bad(
                "numerics.max_flight_us",
                format!("must be ≥ 0, got {}", n.max_flight_us),
            ));
        }
        Ok(())
    }
}

impl Job {
    /// The same computation with the defaults that have an explicit spelling written out, so
    /// that both spellings share one job key: `output.history_interval_us` (end time / 200),
    /// `jet_on_block.wall_layers` (4), and `bodies.gravity_m_s2` of zero (none).
    pub fn canonical(mut self) -> Job {
        // (An end time so small that a 200th of it is 0 keeps no default interval.)
        if self.output.history_interval_us.is_none() && self.end_time_us / 200.0 > 0.0 {
            self.output.history_interval_us = Some(self.end_time_us / 200.0);
        }
        self.scene = self.scene.canonical();
        // The r–z pair weighting means nothing in a plane scene: one key for one computation.
        let axisymmetric = self
            .scene
            .to_bodies()
            .is_ok_and(|b| b.geometry == crate::engine::scene::Geometry::Axisymmetric);
        if !axisymmetric {
            self.numerics.rz_pairs = RzPairs::PlanarMass;
        }
        self
    }

    /// Check everything that can be checked without building particles.
    pub fn validate(&self) -> Result<(), InputError> {
        self.numerics.validate()?;
        if !(self.end_time_us.is_finite() && self.end_time_us >= 0.0) {
            return Err(bad(
                "end_time_us",
                format!("must be a finite time ≥ 0, got {}", self.end_time_us),
            ));
        }
        for (field, interval, cap) in [
            (
                "output.snapshot_interval_us",
                self.output.snapshot_interval_us,
                MAX_SNAPSHOTS,
            ),
            (
                "output.history_interval_us",
                self.output.history_interval_us,
                MAX_HISTORY_ROWS,
            ),
        ] {
            let Some(dt) = interval else { continue };
            if !(dt.is_finite() && dt > 0.0) {
                return Err(bad(field, format!("must be > 0, got {dt}")));
            }
            let count = self.end_time_us / dt;
            if count > cap {
                return Err(bad(
                    field,
                    format!(
                        "{dt} µs over the {} µs run is {count:.3e} records, more than the {cap:.0e} \
                         jetcut keeps; use an interval of at least {:.3e} µs",
                        self.end_time_us,
                        self.end_time_us / cap
                    ),
                ));
            }
        }
        let axisymmetric = self
            .scene
            .to_bodies()
            .is_ok_and(|b| b.geometry == crate::engine::scene::Geometry::Axisymmetric);
        if axisymmetric {
            // Neither term has its r–z form yet: the interface ghosts see no mirror images,
            // and δ-SPH's Laplacian is the plane's.
            if self.numerics.coupling == Coupling::InterfaceStress {
                return Err(bad(
                    "numerics.coupling",
                    "`interface_stress` is not available in an axisymmetric scene; use \
                     `monolithic`"
                        .into(),
                ));
            }
            if self.numerics.density_diffusion_delta != 0.0 {
                return Err(bad(
                    "numerics.density_diffusion_delta",
                    "density diffusion is not available in an axisymmetric scene; use 0".into(),
                ));
            }
            if self.numerics.partition_correction {
                return Err(bad(
                    "numerics.partition_correction",
                    "the partition correction is not available in an axisymmetric scene yet; \
                     use false"
                        .into(),
                ));
            }
        }
        Ok(())
    }
}

/// The job's measurements. Lengths in mm, stresses in Pa, times in µs after the time origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Metrics {
    /// Depth of the cut: from the target's surface to the lowest reference-configuration edge
    /// (y0 − Δx/2) of the failed target particles connected (8-neighbour lattice connectivity,
    /// reference distance ≤ 1.5Δx) to a failed particle in the impact zone. 0 without damage.
    pub cut_depth_mm: Option<f64>,
    /// Width of that connected failed region: max(x0 + Δx/2) − min(x0 − Δx/2); in an
    /// axisymmetric scene its diameter, 2 max(r0 + Δx/2).
    pub cut_width_mm: Option<f64>,
    /// Area of all failed target particles, Σ Δx² [mm²] (in the r–z half-plane of an
    /// axisymmetric scene).
    pub damaged_area_mm2: Option<f64>,
    /// Number of failed target particles.
    pub failed_particles: Option<u64>,
    /// Peak over time of the mean pressure in the rock contact window: target particles whose
    /// reference position lies within a/2 of the jet axis and within a below the surface,
    /// a = the jet half-width (1 mm for the paper's jet), volume-weighted (m/ρ). A window of
    /// fixed physical size, so the value does not follow the single-particle spike at the
    /// contact that grows as the spacing shrinks.
    pub peak_rock_pressure_pa: Option<f64>,
    pub peak_rock_pressure_time_us: Option<f64>,
    /// Peak over time of the mean compressive normal stress −σyy in the rock contact window.
    pub peak_rock_compressive_syy_pa: Option<f64>,
    pub peak_rock_compressive_syy_time_us: Option<f64>,
    /// Peak over time of the mean pressure of impactor particles in the water contact window
    /// (now within a/2 of the axis and within a above the rock's surface as it is now: the
    /// window rides on the mean displacement of the rock window's top layer), volume-weighted.
    pub peak_water_pressure_pa: Option<f64>,
    pub peak_water_pressure_time_us: Option<f64>,
    /// Peak over time of the volume-weighted mean von Mises equivalent strain rate
    /// `√(⅔ ε̇':ε̇')` over the impact zone (target particles whose reference position lies within
    /// the half-width + h of the axis and within two half-widths of the surface) [1/s].
    pub peak_strain_rate_1_s: Option<f64>,
    pub peak_strain_rate_time_us: Option<f64>,
    /// The largest damage D (0–1) at the end among the target particles of its floor and
    /// sides: the two outer rows and columns of its reference configuration, except its top
    /// (the impact face), the axis of an axisymmetric scene and periodic sides. A value
    /// above 0.01 means the damage has reached the domain's boundary, so the block is too
    /// small to stand for a half-space (the report warns).
    pub boundary_damage: Option<f64>,
    /// Depth of the damage zone: as `cut_depth_mm`, for the target particles damaged to
    /// D ≥ 0.5 (more than half of the particle's volume cracked, in the Grady–Kipp reading of
    /// D) connected to such a particle of the impact zone. Under refinement this depth
    /// converges where the cut's (D = 1) does not. 0 without such damage.
    pub damage_depth_mm: Option<f64>,
}

/// Energy budget [J per metre of depth; in an axisymmetric scene J, the whole solid of
/// revolution, under the same `_j_m` names]. Total = kinetic + internal (fluid compression and
/// heat, solid heat) + elastic (solid volumetric and deviatoric, wall compression) + gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct EnergyBudget {
    pub initial_total_j_m: f64,
    pub final_total_j_m: f64,
    pub final_kinetic_j_m: f64,
    pub final_internal_j_m: f64,
    pub final_elastic_j_m: f64,
    /// max_t (E(t) + E_abs(t) − E(0)) / E(0): positive means energy grew.
    pub max_growth_rel: f64,
    /// E_abs: the energy that left through absorbing walls (the work of their dashpots), if
    /// the scene has any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absorbed_j_m: Option<f64>,
}

/// Run figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct RunFigures {
    pub particles: u64,
    pub fluid_particles: u64,
    pub solid_particles: u64,
    pub wall_particles: u64,
    pub steps: u64,
    pub steps_before_contact: u64,
    /// Simulation time of first contact since the start [µs].
    pub contact_time_us: f64,
    pub final_time_us: f64,
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    pub pair_evaluations: u64,
    /// Pairs within the support not evaluated because both particles were at rest state with
    /// the same velocity (their rates from each other are exactly zero).
    #[serde(default)]
    pub pair_evaluations_skipped: u64,
    pub wall_time_s: f64,
    /// Of the wall time, the part spent building the scene's particles and assembling the
    /// scheme, before the first step [s].
    #[serde(default)]
    pub setup_time_s: f64,
    pub pair_evaluations_per_s: f64,
    /// (Σm(end) − Σm(start))/Σm(start).
    pub mass_drift_rel: f64,
    /// max_t |P(t) − P(0) − M g t| / Σ m|v(0)| over non-wall particles: with fixed walls in
    /// the scene this includes the momentum the walls took up (see the two below).
    pub momentum_drift_rel: f64,
    /// max_t |P(t) − P(0) − M g t − J(t)| / Σ m|v(0)|, with J the impulse the fixed walls gave
    /// the bodies: the free bodies' own momentum balance (round-off for a conservative
    /// scheme). None in results stored before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_body_momentum_drift_rel: Option<f64>,
    /// max_t |J(t)| / Σ m|v(0)|: the impulse the fixed walls gave the bodies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_impulse_rel: Option<f64>,
    /// The assembled scheme: terms per phase pair.
    pub terms: Vec<String>,
}

/// A row of the time history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    pub t_us: f64,
    pub kinetic_j_m: f64,
    pub total_energy_j_m: f64,
    /// Mean pressure in the water contact window now (see `Metrics`; null if empty).
    pub axis_water_pressure_pa: Option<f64>,
    pub axis_rock_pressure_pa: Option<f64>,
    pub axis_rock_compressive_syy_pa: Option<f64>,
    pub zone_strain_rate_1_s: Option<f64>,
    pub failed_particles: u64,
}

/// One probe's samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeHistory {
    pub name: String,
    pub body: String,
    pub mode: String,
    pub t_us: Vec<f64>,
    pub pressure_pa: Vec<Option<f64>>,
    pub density_kg_m3: Vec<Option<f64>>,
    pub syy_pa: Vec<Option<f64>>,
    pub x_mm: Vec<Option<f64>>,
    pub y_mm: Vec<Option<f64>>,
}

/// Final particle state, for pictures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct FinalState {
    /// Time after the origin [µs].
    #[serde(default)]
    pub t_us: f64,
    pub bodies: Vec<String>,
    pub body: Vec<u16>,
    /// Lattice spacing of each particle [mm].
    #[serde(default)]
    pub spacing_mm: Vec<f64>,
    pub x_mm: Vec<f64>,
    pub y_mm: Vec<f64>,
    pub x0_mm: Vec<f64>,
    pub y0_mm: Vec<f64>,
    pub vx_m_s: Vec<f64>,
    pub vy_m_s: Vec<f64>,
    pub pressure_pa: Vec<f64>,
    pub density_kg_m3: Vec<f64>,
    pub syy_pa: Vec<f64>,
    pub damage: Vec<f64>,
}

/// Everything a job returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobResult {
    pub metrics: Metrics,
    pub energy: EnergyBudget,
    pub run: RunFigures,
    pub history: Vec<HistoryRow>,
    pub probes: Vec<ProbeHistory>,
    pub final_state: Option<FinalState>,
    /// Particle snapshots every `output.snapshot_interval_us` (empty unless asked for).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub snapshots: Vec<FinalState>,
}
