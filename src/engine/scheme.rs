//! The scheme: which terms act between which phases, decided in one place
//! ([`Scheme::assemble`]) from what the scene contains, and the rate evaluation that runs them.
//!
//! No solid → no stress rate, artificial stress, velocity gradient or damage work; no fluid →
//! no fluid EOS or interface work; wall–wall pairs are never visited.

use super::contact;
use super::damage::{self, DamageModel, Stress};
use super::job::{Coupling, InterfaceViscosity, Numerics, ViscosityExpansion};
use super::kernel::Kernel;
use super::lanes::Lanes;
use super::material::Material;
use super::neighbours::CellGrid;
use super::particles::{resize_zeroed, Particles, Phase, Props, State};
use super::terms::antoci2007_interface_stress::{self, InterfaceStress};
use super::terms::continuity::Continuity;
use super::terms::cullen2010_viscosity_switch::ViscositySwitch;
use super::terms::gray2001_artificial_stress::ArtificialStress;
use super::terms::hooke_jaumann;
use super::terms::lysmer1969_absorbing::{self, Dashpot};
use super::terms::molteni2009_density_diffusion::DensityDiffusion;
use super::terms::momentum::StressDivergence;
use super::terms::monaghan1992_viscosity::MonaghanViscosity;
use super::terms::partition_correction;
use super::terms::velocity_gradient::VelocityGradient;
use super::terms::{at, Acc, Contrib, Derived, Fields, Pair, Term, TermSet};
use rayon::prelude::*;

type Terms = Vec<Term>;

/// Rates of the integrated state.
#[derive(Debug, Clone, Default)]
pub struct Rates {
    pub drho: Vec<f64>,
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub de: Vec<f64>,
    /// `[Ṡxx, Ṡxy, Ṡyy, Ṡzz]` per particle (solids).
    pub ds: Vec<[f64; 4]>,
    /// Effective strain rate (solids) [1/s].
    pub strain_rate: Vec<f64>,
    /// The part of (ax, ay) from wall neighbours [m/s²] (0 for walls), for the wall impulse.
    pub wall_ax: Vec<f64>,
    pub wall_ay: Vec<f64>,
    /// Power of the absorbing boundaries' dashpots `Σ m a·v` at this state [W/m] (≤ 0).
    pub boundary_power: f64,
    /// Pairs evaluated in this call.
    pub pairs: u64,
    /// Pairs within the support not evaluated because both particles were at rest state with
    /// the same velocity (their rates from each other are exactly zero).
    pub pairs_skipped: u64,
}

/// The assembled scheme.
pub struct Scheme {
    pub kernel: Kernel,
    /// `sets[phase_i][phase_j]`: the terms acting on i from j, as straight-line term sets.
    sets: [[TermSet; Phase::COUNT]; Phase::COUNT],
    artificial_stress: Option<ArtificialStress>,
    interface: bool,
    /// Damage model per material index (None: elastic or not a solid).
    pub damage: Vec<Option<Box<dyn DamageModel>>>,
    pub materials: Vec<Material>,
    pub gravity: [f64; 2],
    /// Names of the assembled terms, for the run record.
    pub term_names: Vec<String>,
    /// Skip the pair loop of quiescent particles (bit-identical results).
    pub skip_quiescent: bool,
    /// Evaluate pairs four at a time in AVX2 lanes where the CPU has them (bit-identical
    /// results).
    pub vector_lanes: bool,
    /// Per phase of i: whether some phase present in the scene has no terms towards it (its
    /// neighbours are then dropped from the pair buffer before the terms run).
    row_has_empty: [bool; Phase::COUNT],
    /// The absorbing walls' dashpot faces ([`Scheme::with_absorbing`]).
    absorbing: Vec<Dashpot>,
    /// Per material index: its damage model is a strength model
    /// ([`DamageModel::yield_strength`]).
    strength: Vec<bool>,
    /// r–z geometry ([`Scheme::with_geometry`]).
    axisymmetric: bool,
    /// `numerics.rz_pairs` is `ring_mass` (acts in axisymmetric scenes only).
    ring_mass: bool,
    /// The fluids' viscosity shock switch (`numerics.viscosity_switch`, scenes with fluid).
    pub viscosity_switch: Option<ViscositySwitch>,
    /// `numerics.partition_correction` in a scene with fluid and solid.
    partition_correction: bool,
}

impl Scheme {
    /// Assemble the terms this scene needs.
    pub fn assemble(
        materials: &[Material],
        phases_present: [bool; Phase::COUNT],
        num: &Numerics,
        gravity: [f64; 2],
    ) -> Scheme {
        let [has_fluid, has_solid, has_wall] = phases_present;
        let continuity = Term::Continuity(Continuity);
        let stress = Term::StressDivergence(StressDivergence);
        let switch = (has_fluid && num.viscosity_switch)
            .then(|| ViscositySwitch::new(num.viscosity_alpha, num.cfl));
        let viscosity = |expansion: bool, switched: bool| {
            Term::Viscosity(MonaghanViscosity {
                alpha: num.viscosity_alpha,
                beta: num.viscosity_beta,
                eta2: num.viscosity_eta2_h2,
                expansion,
                switch: switched,
                impedance: num.interface_viscosity == InterfaceViscosity::Impedance,
            })
        };
        let visc = viscosity(
            num.viscosity_expansion == ViscosityExpansion::All,
            switch.is_some(),
        );
        let solid_visc = viscosity(num.viscosity_expansion != ViscosityExpansion::None, false);
        let interface = has_fluid && has_solid && num.coupling == Coupling::InterfaceStress;
        let art = (has_solid && num.artificial_stress).then_some(ArtificialStress {
            epsilon: num.artificial_stress_epsilon,
            exponent: num.artificial_stress_exponent,
        });
        let mut table: [[Terms; 3]; 3] = Default::default();
        let (f, s, w) = (
            Phase::Fluid.index(),
            Phase::Solid.index(),
            Phase::Wall.index(),
        );
        if has_fluid {
            table[f][f] = vec![continuity.clone(), stress.clone(), visc.clone()];
            if num.density_diffusion_delta > 0.0 {
                let c0 = materials
                    .iter()
                    .map(|m| match m {
                        Material::Fluid(fl) => fl.c0,
                        Material::Solid(_) => 0.0,
                    })
                    .collect();
                table[f][f].push(Term::DensityDiffusion(DensityDiffusion {
                    delta: num.density_diffusion_delta,
                    c0,
                }));
            }
            if has_wall {
                table[f][w] = vec![continuity.clone(), stress.clone(), visc.clone()];
                table[w][f] = vec![continuity.clone()];
            }
        }
        if has_solid {
            let mut ss: Terms = vec![
                continuity.clone(),
                stress.clone(),
                solid_visc.clone(),
                Term::VelocityGradient(VelocityGradient),
            ];
            if let Some(a) = &art {
                ss.push(Term::ArtificialStress(a.clone()));
            }
            table[s][s] = ss;
            if has_wall {
                table[s][w] = vec![
                    continuity.clone(),
                    stress.clone(),
                    solid_visc.clone(),
                    Term::VelocityGradient(VelocityGradient),
                ];
                table[w][s] = vec![continuity.clone()];
            }
        }
        if has_fluid && has_solid {
            // The solid's density follows its own continuum (solid and wall neighbours): summing
            // the impacting water's velocity into it would compress the rock's surface layer by
            // the water's velocity jump at contact (24 % at 885 m/s), not by any force. The
            // water's density does see the rock: that is how the water hammer arises.
            let coupling = if interface {
                Term::InterfaceStress(InterfaceStress)
            } else {
                stress.clone()
            };
            table[s][f] = vec![coupling.clone(), visc.clone()];
            table[f][s] = vec![continuity.clone(), coupling, visc.clone()];
        }
        let mut term_names: Vec<String> = Vec::new();
        let pn = ["fluid", "solid", "wall"];
        for (a, row) in table.iter().enumerate() {
            for (b, terms) in row.iter().enumerate() {
                if !terms.is_empty() {
                    let names: Vec<&str> = terms.iter().map(|t| t.name()).collect();
                    term_names.push(format!("{}<-{}: {}", pn[a], pn[b], names.join(", ")));
                }
            }
        }
        let damage: Vec<Option<Box<dyn DamageModel>>> = materials
            .iter()
            .map(|m| match m {
                Material::Solid(sm) if has_solid => damage::model_for(sm),
                _ => None,
            })
            .collect();
        let strength = damage
            .iter()
            .map(|m| {
                m.as_ref()
                    .is_some_and(|m| m.yield_strength(0.0, 0.0).is_some())
            })
            .collect();
        let sets = table.map(|row| row.map(|terms| TermSet::from_terms(&terms)));
        // Only phases the scene has: an absent phase's empty set never meets a neighbour.
        let row_has_empty = std::array::from_fn(|a| {
            (0..Phase::COUNT).any(|b| phases_present[b] && sets[a][b].is_empty())
        });
        Scheme {
            kernel: num.kernel,
            sets,
            row_has_empty,
            vector_lanes: num.vector_lanes,
            artificial_stress: art,
            interface,
            damage,
            materials: materials.to_vec(),
            gravity,
            term_names,
            skip_quiescent: num.skip_quiescent,
            absorbing: Vec::new(),
            strength,
            axisymmetric: false,
            ring_mass: num.rz_pairs == super::job::RzPairs::RingMass,
            viscosity_switch: switch,
            partition_correction: num.partition_correction && has_fluid && has_solid,
        }
    }

    /// Whether the scene has absorbing walls.
    pub fn has_absorbing(&self) -> bool {
        !self.absorbing.is_empty()
    }

    /// The longest step the dashpots allow [s]: the predictor–corrector damps `v̇ = −k v`
    /// stably for `k Δt ≤ 2`; `k Δt ≤ 1` is kept (at the defaults a matched granite face sits
    /// at ≈ 0.5, a water face on a granite half-space, Z_b/Z ≈ 8.6, would reach ≈ 2.6).
    pub fn damping_time_step(&self) -> f64 {
        self.absorbing
            .iter()
            .map(|d| 1.0 / d.normal_rate.max(d.shear_rate))
            .fold(f64::INFINITY, f64::min)
    }

    /// The scene's geometry. Axisymmetric (x = r ≥ 0, y = z) is SPH in cylindrical
    /// coordinates after Petschek & Libersky (1993, J. Comput. Phys. 109, 76): a particle is a
    /// ring of mass `m = 2π r ρ ΔA`; the pair terms sum with the planar masses `m_j/(2π r_j)`,
    /// which makes them the derivatives in the r–z plane of the volumetric fields, and each
    /// particle adds the hoop terms of the cylindrical operators:
    ///
    /// - continuity `Dρ/Dt = −ρ (∇·v)_rz − ρ v_r/r`;
    /// - momentum `Dv_r/Dt = (∇·σ)_r,rz/ρ + (σ_rr − σ_θθ)/(ρ r)`,
    ///   `Dv_z/Dt = (∇·σ)_z,rz/ρ + σ_rz/(ρ r)` (a fluid's hoop pressure terms cancel);
    /// - the stress rate with the hoop strain rate `ε̇_θθ = v_r/r`, σ_θθ taking plane
    ///   strain's σ_zz ([`hooke_jaumann`]).
    ///
    /// The axis is a mirror: a particle within its support of r = 0 also interacts with the
    /// mirror images (−r_j, z_j) of its neighbours and of itself, v_r and the rz components
    /// reversed, which completes its kernel there. The artificial viscosity acts in the r–z
    /// plane only.
    ///
    /// With `numerics.rz_pairs` = `ring_mass` the pairs are symmetric in the ring masses
    /// instead, so that Σ m v_z and the energy are conserved to round-off (after García-Senz,
    /// Relaño, Cabezón & Bravo 2009, MNRAS 392, 346; docs/axisymmetric_near_axis.md). With
    /// w = 1/(2π r̃), r̃ the smoothed radius ([`Scheme::ring_radii`]):
    ///
    /// - momentum `a_i = Σ_j m_j (w_i σ_i/ρ_i² + w_j σ_j/ρ_j²)·∇W_ij − σ_θθ,i Γ_i/ρ_i ê_r`
    ///   (across materials `(w_i σ_i + w_j σ_j)/(ρ_i ρ_j)`), viscosity and artificial
    ///   stress with the weights `(w_i + w_j)/2` and `w_i R_i + w_j R_j`;
    /// - continuity `Dρ_i/Dt = w_i Σ_j m_j v_ij·∇W_ij − ρ_i Γ_i v_r,i`, the velocity
    ///   gradient `−w_i Σ_j (m_j/ρ_j) v_ij ⊗ ∇W_ij`, `ε̇_θθ = Γ_i v_r,i`;
    /// - `Γ_i = ρ_i Σ_j μ_j [(r_j − r_i)/(r̃_i ρ_i²) + (f1_j − f1_i)/ρ_j²] ∂W_ij/∂r_i`
    ///   (μ = m/(2π r), f1 = r/r̃; across materials `[(r_j − r_i)/r̃_i + f1_j − f1_i]/(ρ_i ρ_j)`):
    ///   the pairs' own radial sum of a unit isotropic stress less the kernel's partition
    ///   defect, where a free surface's traction lives (`Acc::hoop`); → 1/r. One Γ in force
    ///   and strain rate, so the hoop work is stored exactly.
    pub fn with_geometry(mut self, geometry: super::scene::Geometry) -> Scheme {
        self.axisymmetric = geometry == super::scene::Geometry::Axisymmetric;
        if self.axisymmetric {
            self.term_names.push(if self.ring_mass {
                "geometry: axisymmetric (ring_mass pairs, garcia_senz_2009 smoothed radius, \
                 mirror axis)"
                    .into()
            } else {
                "geometry: axisymmetric (petschek_libersky_1993 hoop terms, mirror axis)".into()
            });
        }
        self
    }

    /// Whether the pairs are ring-mass symmetric (an axisymmetric scene with
    /// `numerics.rz_pairs` = `ring_mass`).
    pub fn is_ring_mass(&self) -> bool {
        self.axisymmetric && self.ring_mass
    }

    /// Whether the scene is axisymmetric (r–z).
    pub fn is_axisymmetric(&self) -> bool {
        self.axisymmetric
    }

    /// Add the absorbing walls' dashpot faces (applied after the pair loop, as an external
    /// traction on the body particles that carry them).
    pub fn with_absorbing(mut self, faces: Vec<Dashpot>) -> Scheme {
        if !faces.is_empty() {
            self.term_names.push(format!(
                "boundary: lysmer_kuhlemeyer_dashpots ({} faces)",
                faces.len()
            ));
        }
        self.absorbing = faces;
        self
    }

    /// Per-particle values from the state: pressure, sound speed, stress, artificial stress,
    /// and the inverses the pair terms use.
    pub fn derive(&self, parts: &Particles, s: &State, d: &mut Derived) {
        let n = s.len();
        d.resize(n);
        let props = &parts.props;
        if self.is_ring_mass() {
            resize_zeroed(&mut d.inv_r_tilde, n, 0.0);
            resize_zeroed(&mut d.f1, n, 0.0);
            // Filled by `ring_radii` (it needs the grid).
        } else {
            d.inv_r_tilde.clear();
            d.f1.clear();
        }
        if self.axisymmetric {
            resize_zeroed(&mut d.pair_mass, n, 0.0);
            let two_pi = 2.0 * std::f64::consts::PI;
            d.pair_mass
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, m)| *m = props.mass[i] / (two_pi * s.x[i]));
        }
        let mass: &[f64] = if self.axisymmetric {
            &d.pair_mass
        } else {
            &props.mass
        };
        (
            d.p.par_iter_mut(),
            d.c.par_iter_mut(),
            d.sigma_xx.par_iter_mut(),
            d.sigma_yy.par_iter_mut(),
            d.sigma_xy.par_iter_mut(),
            d.keep.par_iter_mut(),
            d.inv_rho2.par_iter_mut(),
            d.vol.par_iter_mut(),
            d.inv_h.par_iter_mut(),
            d.txx.par_iter_mut(),
            d.tyy.par_iter_mut(),
            d.txy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(
                |(i, (dp, dc, dsxx, dsyy, dsxy, dkeep, dir2, dvol, dih, txx, tyy, txy))| {
                    let m = &self.materials[props.material[i] as usize];
                    let (p, c) = m.pressure_and_sound_speed(s.rho[i], s.e[i]);
                    *dc = c;
                    *dir2 = 1.0 / (s.rho[i] * s.rho[i]);
                    *dvol = mass[i] / s.rho[i];
                    *dih = 1.0 / props.h[i];
                    if props.phase[i] == Phase::Solid {
                        let (p_eff, keep) = damage::effective_stress(p, parts.damage[i]);
                        // A strength model limits the deviator itself (`damage_step`).
                        let keep = if self.strength[props.material[i] as usize] {
                            1.0
                        } else {
                            keep
                        };
                        *dp = p_eff;
                        *dkeep = keep;
                        *dsxx = -p_eff + keep * s.sxx[i];
                        *dsyy = -p_eff + keep * s.syy[i];
                        *dsxy = keep * s.sxy[i];
                    } else {
                        *dp = p;
                        *dkeep = 1.0;
                        *dsxx = -p;
                        *dsyy = -p;
                        *dsxy = 0.0;
                    }
                    (*txx, *tyy, *txy) = (*dsxx * *dir2, *dsyy * *dir2, *dsxy * *dir2);
                },
            );

        if let Some(sw) = &self.viscosity_switch {
            if parts.visc_alpha.len() == n {
                d.alpha.copy_from_slice(&parts.visc_alpha);
            } else {
                d.alpha.fill(sw.alpha0);
            }
        }
        if let Some(a) = &self.artificial_stress {
            let kernel = self.kernel;
            let (sxx, syy, sxy, rho) = (&d.sigma_xx, &d.sigma_yy, &d.sigma_xy, &s.rho);
            (
                d.rxx.par_iter_mut(),
                d.ryy.par_iter_mut(),
                d.rxy.par_iter_mut(),
                d.inv_w_dp.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (rxx, ryy, rxy, iw))| {
                    if props.phase[i] == Phase::Solid {
                        (*rxx, *ryy, *rxy) = a.tensor(sxx[i], syy[i], sxy[i], rho[i]);
                        *iw = 1.0 / kernel.w(props.spacing[i], props.h[i]);
                    }
                });
        }
    }

    /// Damage between steps: each intact solid's model advances its damage (and its own
    /// history values, `history`, sized here on the first call) from the stress it would
    /// carry intact, `σ = −p I + S`. A strength model's particles, failed ones included, then
    /// have their deviator returned onto the yield strength (the released elastic energy
    /// becomes heat); with any other model a particle that fails drops its deviatoric stress.
    pub fn damage_step(
        &self,
        props: &Props,
        s: &mut State,
        damage: &mut [f64],
        history: &mut Vec<f64>,
        dt: f64,
    ) {
        if self.damage.iter().all(Option::is_none) {
            return;
        }
        let stride = self
            .damage
            .iter()
            .flatten()
            .map(|m| m.history_len())
            .max()
            .unwrap_or(0);
        resize_zeroed(history, damage.len() * stride, 0.0);
        let rho = &s.rho;
        let step = |i: usize,
                    (dmg, sxx, sxy, syy, szz, heat): (
            &mut f64,
            &mut f64,
            &mut f64,
            &mut f64,
            &mut f64,
            &mut f64,
        ),
                    hist: &mut [f64]| {
            if props.phase[i] != Phase::Solid {
                return;
            }
            let k = props.material[i] as usize;
            let Some(model) = &self.damage[k] else {
                return;
            };
            // A failed particle of a strength model keeps its frictional strength.
            if *dmg >= 1.0 && !self.strength[k] {
                return;
            }
            let p = self.materials[k].pressure_and_sound_speed(rho[i], *heat).0;
            let st = Stress {
                xx: -p + *sxx,
                yy: -p + *syy,
                xy: *sxy,
                zz: -p + *szz,
            };
            if *dmg < 1.0 {
                *dmg = model.update(&st, *dmg, &mut hist[..model.history_len()], dt);
            }
            match model.yield_strength(p, *dmg) {
                Some(y) => {
                    // Radial return of the deviator onto √J2 = Y; the elastic energy it
                    // releases, (J2 − Y²)/(2Gρ) per mass, becomes heat.
                    let j2 = 0.5 * (*sxx * *sxx + *syy * *syy + *szz * *szz) + *sxy * *sxy;
                    if j2 > y * y {
                        let f = y / j2.sqrt();
                        (*sxx, *sxy, *syy, *szz) = (f * *sxx, f * *sxy, f * *syy, f * *szz);
                        if let Material::Solid(sm) = &self.materials[k] {
                            *heat += (j2 - y * y) / (2.0 * sm.shear * rho[i]);
                        }
                    }
                }
                None if *dmg >= 1.0 => {
                    (*sxx, *sxy, *syy, *szz) = (0.0, 0.0, 0.0, 0.0);
                }
                None => {}
            }
        };
        let columns = (
            damage.par_iter_mut(),
            s.sxx.par_iter_mut(),
            s.sxy.par_iter_mut(),
            s.syy.par_iter_mut(),
            s.szz.par_iter_mut(),
            s.e.par_iter_mut(),
        );
        if stride == 0 {
            columns
                .into_par_iter()
                .enumerate()
                .for_each(|(i, t)| step(i, t, &mut []));
        } else {
            (columns.into_par_iter(), history.par_chunks_mut(stride))
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (t, h))| step(i, t, h));
        }
    }

    /// Ring-mass r–z: each particle's smoothed radius r̃ as the lattice itself gives it, the
    /// ratio of the axial first moments `Σ_j V_j |r_j| z_ij ∂W_ij/∂z_i` and
    /// `Σ_j V_j z_ij ∂W_ij/∂z_i` over the neighbours and their mirror images (so that a uniform
    /// axial strain rate compresses a near-axis particle as it does one off the axis); r̃ = r
    /// where no mirror image is in reach. Where the sums are thinner than a full support
    /// (`−Σ V z ∂W/∂z` below 1, e.g. at a free surface facing z) the kernel's continuous r̃
    /// fills the missing part: `r̃ = (−N + w r̃_c)/(−D + w)`, `w = max(0, 1 + D)`, so r̃ varies
    /// smoothly as a surface forms.
    fn ring_radii(&self, parts: &Particles, s: &State, grid: &CellGrid, d: &mut Derived) {
        if d.inv_r_tilde.is_empty() {
            return;
        }
        let props = &parts.props;
        let kernel = self.kernel;
        let vol = &d.vol;
        let h_max = props.h.iter().fold(0.0f64, |m, &h| m.max(h));
        (d.inv_r_tilde.par_iter_mut(), d.f1.par_iter_mut())
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (inv, f1))| {
                let x = s.x[i];
                // Images interact within x_i + x_j < h_i + h_j.
                let rt = if x >= props.h[i] + h_max {
                    x
                } else {
                    let (mut num, mut den) = (0.0, 0.0);
                    grid.for_each_candidate(i, &s.x, &s.y, |j| {
                        let dy = s.y[i] - s.y[j];
                        let h = 0.5 * (props.h[i] + props.h[j]);
                        let rs2 = (Kernel::SUPPORT * h).powi(2);
                        for dx in [x - s.x[j], x + s.x[j]] {
                            let r2 = dx * dx + dy * dy;
                            if r2 < rs2 && r2 > 0.0 {
                                let g = vol[j] * dy * dy * kernel.dw_over_r(r2.sqrt(), h);
                                num += g * s.x[j];
                                den += g;
                            }
                        }
                    });
                    let w = (1.0 + den).max(0.0);
                    (-num + w * kernel.smoothed_radius(x, props.h[i])) / (-den + w)
                };
                *inv = 1.0 / rt;
                *f1 = x / rt;
            });
    }

    /// Interface ghost stresses of fluid particles (eqs. 14–16), when the coupling needs them.
    fn interface_ghosts(&self, parts: &Particles, s: &State, grid: &CellGrid, d: &mut Derived) {
        if self.interface {
            antoci2007_interface_stress::ghost_stresses(&parts.props, s, grid, self.kernel, d);
        }
    }

    /// Evaluate all rates at state `s`. `grid` must be built for `s`'s positions, and
    /// `contact` holds the [`contact::states`] at them (empty: every pair within the support
    /// interacts).
    pub fn rates(
        &self,
        parts: &Particles,
        s: &State,
        grid: &CellGrid,
        contact: &[u8],
        d: &mut Derived,
        out: &mut Rates,
    ) {
        self.derive(parts, s, d);
        self.interface_ghosts(parts, s, grid, d);
        self.ring_radii(parts, s, grid, d);
        if self.partition_correction {
            let (mut lx, mut ly, mut on) = (
                std::mem::take(&mut d.lambda_x),
                std::mem::take(&mut d.lambda_y),
                std::mem::take(&mut d.constrained),
            );
            partition_correction::multipliers(
                &parts.props,
                s,
                grid,
                self.kernel,
                &d.vol,
                contact,
                &mut lx,
                &mut ly,
                &mut on,
            );
            (d.lambda_x, d.lambda_y, d.constrained) = (lx, ly, on);
        }
        let props = &parts.props;
        let n = s.len();
        let ring = self.is_ring_mass();
        let fields = Fields::checked(s, props, d, self.kernel);
        // The pair loop's neighbour indices come from this grid: it must cover these n
        // particles (what makes the unchecked reads of `terms::at` sound).
        assert_eq!(grid.len(), n, "cell grid built for another particle count");
        // A particle at rest state (zero stress and pressure, reference density) gets exactly
        // zero rates from a neighbour at rest state with exactly its velocity: every term is a
        // product with a zero velocity difference, stress or density difference, and IEEE
        // sums of ±0 starting from +0 are +0. Skipping such pairs changes no bit of the result
        // (tested), only the work.
        let quiescent: Vec<bool> = if self.skip_quiescent {
            (0..n)
                .into_par_iter()
                .map(|i| {
                    d.p[i] == 0.0
                        && d.sigma_xx[i] == 0.0
                        && d.sigma_yy[i] == 0.0
                        && d.sigma_xy[i] == 0.0
                        && s.rho[i] == self.materials[props.material[i] as usize].rho0()
                        // Ring-mass hoop terms take the radial sum of every pair.
                        && (!ring || (s.vx[i] == 0.0 && s.szz[i] == 0.0))
                        // Interface ghosts are built from solids up to a support away.
                        && (!self.interface
                            || (d.gxx[i] == 0.0 && d.gyy[i] == 0.0 && d.gxy[i] == 0.0))
                })
                .collect()
        } else {
            Vec::new()
        };
        for v in [
            &mut out.drho,
            &mut out.ax,
            &mut out.ay,
            &mut out.de,
            &mut out.strain_rate,
            &mut out.wall_ax,
            &mut out.wall_ay,
        ] {
            resize_zeroed(v, n, 0.0);
        }
        resize_zeroed(&mut out.ds, n, [0.0; 4]);
        assert!(
            contact.is_empty() || contact.len() == n,
            "contact states for another particle count"
        );
        let filter = Filter {
            quiescent: &quiescent,
            contact,
        };
        let [gx, gy] = self.gravity;
        let periodic = grid.is_periodic();
        // Within this of the axis a particle's support holds mirror images.
        let near_axis = if self.axisymmetric {
            2.0 * props.h.iter().fold(0.0f64, |m, &h| m.max(h))
        } else {
            f64::NEG_INFINITY
        };
        let vector = self.vector_lanes && super::lanes::avx2_available();
        let (pairs, skipped) = (
            out.drho.par_iter_mut(),
            out.ax.par_iter_mut(),
            out.ay.par_iter_mut(),
            out.de.par_iter_mut(),
            out.ds.par_iter_mut(),
            out.strain_rate.par_iter_mut(),
            out.wall_ax.par_iter_mut(),
            out.wall_ay.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            // Pieces of at most 256 particles, so idle workers can steal: a jet particle costs
            // more than a rock one, and the paper case's 2464 particles came in too few pieces.
            .with_max_len(256)
            .map_init(
                Within::default,
                |buf, (i, (drho, ax, ay, de, ds, strain, wall_ax, wall_ay))| {
                    let (mut acc, mut pairs, skipped) =
                        self.pair_loop_any(&fields, grid, &filter, buf, i, periodic, vector);
                    // r–z: the hoop parts of the cylindrical operators (`with_geometry`).
                    let mut e_tt = 0.0;
                    if self.axisymmetric {
                        if s.x[i] < near_axis {
                            // The images of i's neighbours are among its ordinary candidates:
                            // |x_j − x_i| ≤ x_i + x_j.
                            let (m, n, _) =
                                self.pair_loop(&fields, grid, &filter, buf, i, |a, b| a + b, true);
                            acc.add(&m);
                            pairs += n;
                        }
                        if ring && props.phase[i] != Phase::Wall {
                            // Ring-mass pairs: the hoop terms balance the pairs' own radial
                            // sum of an isotropic stress (`Acc::hoop`, → 1/(ρ r)).
                            let rho = s.rho[i];
                            e_tt = rho * acc.hoop * s.vx[i];
                            acc.drho -= rho * e_tt;
                            let s_tt = if props.phase[i] == Phase::Solid {
                                -d.p[i] + d.keep[i] * s.szz[i]
                            } else {
                                -d.p[i]
                            };
                            acc.ax -= s_tt * acc.hoop;
                        } else if props.phase[i] != Phase::Wall {
                            let (r, rho) = (s.x[i], s.rho[i]);
                            e_tt = s.vx[i] / r;
                            acc.drho -= rho * e_tt;
                            if props.phase[i] == Phase::Solid {
                                let s_tt = -d.p[i] + d.keep[i] * s.szz[i];
                                acc.ax += (d.sigma_xx[i] - s_tt) / (rho * r);
                                acc.ay += d.sigma_xy[i] / (rho * r);
                            }
                        }
                    }
                    *drho = acc.drho;
                    [*wall_ax, *wall_ay] = if props.phase[i] == Phase::Wall {
                        [0.0, 0.0]
                    } else {
                        acc.wall
                    };
                    match props.phase[i] {
                        Phase::Wall => {
                            (*ax, *ay, *de, *ds, *strain) = (0.0, 0.0, 0.0, [0.0; 4], 0.0);
                        }
                        Phase::Fluid => {
                            *ax = acc.ax + gx;
                            *ay = acc.ay + gy;
                            // de = (p/ρ²) dρ + viscous heating: the first law for an inviscid fluid.
                            *de = d.p[i] / (s.rho[i] * s.rho[i]) * acc.drho + acc.heat;
                            *ds = [0.0; 4];
                            *strain = 0.0;
                        }
                        Phase::Solid => {
                            *ax = acc.ax + gx;
                            *ay = acc.ay + gy;
                            *de = acc.heat;
                            *strain = hooke_jaumann::effective_strain_rate(&acc.l, e_tt);
                            let k = props.material[i] as usize;
                            *ds = match (
                                &self.materials[k],
                                parts.damage[i] < 1.0 || self.strength[k],
                            ) {
                                (Material::Solid(m), true) => hooke_jaumann::stress_rate(
                                    m.shear, &acc.l, e_tt, s.sxx[i], s.sxy[i], s.syy[i],
                                ),
                                // A failed particle carries no deviatoric stress: skip its stress
                                // work.
                                _ => [0.0; 4],
                            };
                        }
                    }
                    (pairs, skipped)
                },
            )
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        out.boundary_power = lysmer1969_absorbing::apply(
            &self.absorbing,
            s,
            &props.mass,
            [&mut out.ax, &mut out.ay],
            [&mut out.wall_ax, &mut out.wall_ay],
        );
        out.pairs = pairs;
        out.pairs_skipped = skipped;
    }

    /// [`Scheme::pair_loop`] compiled for the case at hand: open or periodic, and with AVX2
    /// lanes when `vector` (set only where the CPU has AVX2) or one pair at a time.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn pair_loop_any(
        &self,
        f: &Fields,
        grid: &CellGrid,
        filter: &Filter,
        buf: &mut Within,
        i: usize,
        periodic: bool,
        vector: bool,
    ) -> (Acc, u64, u64) {
        #[cfg(target_arch = "x86_64")]
        if vector {
            // SAFETY: `vector` is set only when the CPU has AVX2 (`lanes::avx2_available`).
            return unsafe { self.pair_loop_avx2(f, grid, filter, buf, i) };
        }
        let _ = vector;
        if periodic {
            self.pair_loop(f, grid, filter, buf, i, |a, b| grid.dx(a, b), false)
        } else {
            self.pair_loop(f, grid, filter, buf, i, |a, b| a - b, false)
        }
    }

    /// [`Scheme::pair_loop`] with AVX2: the distance test four candidates at a time
    /// ([`super::lanes::within_support`], the same buffer as the scalar test) and the terms
    /// on four lanes.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn pair_loop_avx2(
        &self,
        f: &Fields,
        grid: &CellGrid,
        filter: &Filter,
        buf: &mut Within,
        i: usize,
    ) -> (Acc, u64, u64) {
        let (s, props) = (f.state(), f.props());
        let mut acc = Acc::default();
        let mut count = (0u64, 0u64);
        let quiet_i = filter.quiet(i);
        let own = (s.x[i], s.y[i], props.h[i]);
        let period = grid.period();
        let mut nb = 0usize;
        for run in grid.candidate_runs(i, &s.x, &s.y) {
            let mut k = 0;
            while k < run.j.len() {
                // SAFETY: AVX2 is enabled here.
                let (used, n) = unsafe {
                    super::lanes::within_support(
                        run,
                        k,
                        i as u32,
                        own,
                        period,
                        (&mut buf.j, &mut buf.dx, &mut buf.dy),
                        nb,
                    )
                };
                k += used;
                nb = n;
                if nb + 4 > CHUNK {
                    self.eval_within_avx2(f, filter, quiet_i, i, buf, nb, &mut acc, &mut count);
                    nb = 0;
                }
            }
        }
        self.eval_within_avx2(f, filter, quiet_i, i, buf, nb, &mut acc, &mut count);
        (acc, count.0, count.1)
    }

    /// [`Scheme::eval_within`] on four AVX2 lanes, compiled apart (out of line) so that the
    /// distance test's loop keeps its values in registers (inlined, they were spilled to the
    /// stack around the vector code: 10 % slower).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn eval_within_avx2(
        &self,
        f: &Fields,
        filter: &Filter,
        quiet_i: bool,
        i: usize,
        buf: &mut Within,
        nb: usize,
        acc: &mut Acc,
        count: &mut (u64, u64),
    ) {
        self.eval_within::<super::lanes::F64x4>(f, filter, quiet_i, i, buf, nb, acc, count, false);
    }

    /// All pair terms acting on particle i, summed in the cell list's fixed neighbour order;
    /// returns the sums, the pairs evaluated and the pairs skipped as exactly zero (`quiescent`
    /// is empty when skipping is off).
    ///
    /// Two passes over each chunk of candidates: the distance test appends every candidate to
    /// a small buffer and advances its length only when the candidate is within the support
    /// (no branch on an outcome that is random half the time); the terms then run over the
    /// buffer in the same order, `L::LANES` pairs at a time.
    ///
    /// `dx_of(x_i, x_j)` is the x separation: the caller passes the periodic or the open one,
    /// so the distance test is compiled apart for each (4–6 % faster than checking per
    /// candidate, best of 6). With `mirror` (axisymmetric scenes) the neighbours are the
    /// mirror images across x = 0 of the candidates, i's own included, `dx_of = x_i + x_j`,
    /// and no pair is skipped as quiescent (an image moves against its particle).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn pair_loop(
        &self,
        f: &Fields,
        grid: &CellGrid,
        filter: &Filter,
        buf: &mut Within,
        i: usize,
        dx_of: impl Fn(f64, f64) -> f64,
        mirror: bool,
    ) -> (Acc, u64, u64) {
        let (s, props) = (f.state(), f.props());
        let mut acc = Acc::default();
        let mut count = (0u64, 0u64);
        let (xi, yi, hi) = (s.x[i], s.y[i], props.h[i]);
        let quiet_i = !mirror && filter.quiet(i);
        let mut nb = 0usize;
        for run in grid.candidate_runs(i, &s.x, &s.y) {
            for &j in run.j {
                // SAFETY: the grid's indices are below its length n (asserted in `rates`),
                // the length of every array in `f`.
                let (xj, yj, hj) = unsafe {
                    let j = j as usize;
                    (at(&s.x, j), at(&s.y, j), at(&props.h, j))
                };
                let dx = dx_of(xi, xj);
                let dy = yi - yj;
                let r2 = dx * dx + dy * dy;
                // The support radius 2 (h_i + h_j)/2, exactly h_i + h_j.
                let rs = hi + hj;
                buf.j[nb] = j;
                buf.dx[nb] = dx;
                buf.dy[nb] = dy;
                nb += ((r2 < rs * rs) & (mirror || j as usize != i)) as usize;
                if nb == CHUNK {
                    self.eval_within::<f64>(
                        f, filter, quiet_i, i, buf, nb, &mut acc, &mut count, mirror,
                    );
                    nb = 0;
                }
            }
        }
        self.eval_within::<f64>(f, filter, quiet_i, i, buf, nb, &mut acc, &mut count, mirror);
        (acc, count.0, count.1)
    }

    /// The terms acting on i from the first `nb` buffered neighbours (i itself is not among
    /// them), added to `acc` in order; `count` gets the pairs evaluated and skipped.
    ///
    /// Neighbours whose phase has no terms towards i's, and quiescent pairs, are dropped from
    /// the buffer first (their contributions are exactly zero: leaving them out changes no
    /// sum). The rest go `L::LANES` at a time through the vector path when they share a phase
    /// and i's material, else one at a time through the same terms on `f64`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn eval_within<L: Lanes>(
        &self,
        f: &Fields,
        filter: &Filter,
        quiet_i: bool,
        i: usize,
        buf: &mut Within,
        mut nb: usize,
        acc: &mut Acc,
        count: &mut (u64, u64),
        mirror: bool,
    ) {
        let (s, props) = (f.state(), f.props());
        let pi = props.phase[i].index();
        let row = &self.sets[pi];
        let nb_in = nb.min(CHUNK);
        let apart_i = filter.apart(i);
        if quiet_i || apart_i || self.row_has_empty[pi] {
            let (vxi, vyi) = (s.vx[i], s.vy[i]);
            let (body_i, phase_i) = (props.body[i], props.phase[i]);
            let mut m = 0;
            for k in 0..nb_in {
                let j = buf.j[k] as usize;
                // SAFETY: buffered indices come from the cell grid over f's n particles.
                let phase_j = unsafe { at(&props.phase, j) };
                if row[phase_j.index()].is_empty() {
                    continue;
                }
                // Two bodies of which neither particle is in contact: no interaction yet.
                if apart_i
                    && contact::gated(phase_i, phase_j)
                    // SAFETY: as above.
                    && unsafe { at(&props.body, j) } != body_i
                    && filter.contact[j] != contact::IN_CONTACT
                {
                    continue;
                }
                if quiet_i && filter.quiescent[j] {
                    // SAFETY: as above.
                    let (vxj, vyj) = unsafe { (at(&s.vx, j), at(&s.vy, j)) };
                    if vxj == vxi && vyj == vyi {
                        count.1 += 1;
                        continue;
                    }
                }
                buf.j[m] = buf.j[k];
                buf.dx[m] = buf.dx[k];
                buf.dy[m] = buf.dy[k];
                m += 1;
            }
            nb = m;
        } else {
            nb = nb_in;
        }
        count.0 += nb as u64;
        let mat_i = props.material[i];
        // The partition correction touches the pairs of constrained particles only.
        let correct = self.partition_correction && f.col(super::terms::Col::Constrained)[i] != 0.0;
        let mut k = 0;
        while k < nb {
            let n = (nb - k).min(L::LANES);
            if L::LANES > 1 {
                // SAFETY: buffered indices come from the cell grid over f's n particles.
                let pj = unsafe { at(&props.phase, buf.j[k] as usize) };
                let uniform = buf.j[k..k + n].iter().all(|&j| {
                    // SAFETY: as above.
                    unsafe {
                        at(&props.phase, j as usize) == pj
                            && at(&props.material, j as usize) == mat_i
                    }
                });
                if uniform {
                    // Lanes past n hold earlier candidates of this buffer (valid indices):
                    // computed, never added.
                    let wall = pj == Phase::Wall;
                    self.eval_pairs::<L>(
                        f,
                        &row[pj.index()],
                        i,
                        buf,
                        k,
                        L::mask(true),
                        (wall, correct),
                        acc,
                        n,
                        mirror,
                    );
                    k += n;
                    continue;
                }
            }
            for k in k..k + n {
                let j = buf.j[k] as usize;
                // SAFETY: buffered indices come from the cell grid over f's n particles.
                let (phase_j, mat_j) = unsafe { (at(&props.phase, j), at(&props.material, j)) };
                let same = mat_j == mat_i;
                let wall = phase_j == Phase::Wall;
                // Fluid–solid pairs are never in a vector chunk (it holds i's material only).
                self.eval_pairs::<f64>(
                    f,
                    &row[phase_j.index()],
                    i,
                    buf,
                    k,
                    same,
                    (wall, correct),
                    acc,
                    1,
                    mirror,
                );
            }
            k += n;
        }
    }

    /// The terms `set` acting on i from the buffered neighbours `k..k + L::LANES`, of which
    /// the first `n` are added to `acc` (and, when the neighbours are walls, their
    /// acceleration to `acc.wall` as well).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn eval_pairs<L: Lanes>(
        &self,
        f: &Fields,
        set: &TermSet,
        i: usize,
        buf: &Within,
        k: usize,
        same_material: L::Mask,
        (from_wall, correct): (bool, bool),
        acc: &mut Acc,
        n: usize,
        mirror: bool,
    ) {
        let j = L::load_idx(&buf.j, k);
        let (dx, dy) = (L::load(&buf.dx, k), L::load(&buf.dy, k));
        // SAFETY: i < n, and the buffer holds neighbour indices from the cell grid, which was
        // built over the same n particles (asserted in `rates`): all below f.len().
        let mut pair = unsafe { Pair::new(f, i, j, dx, dy, same_material, mirror) };
        if correct {
            // Refused in r–z scenes (`Job::validate`): no mirror pair is corrected.
            debug_assert!(!mirror, "partition correction on a mirror pair");
            pair.correct_partition();
        }
        let mut c = Contrib::empty();
        set.eval(&pair, &mut c);
        // Only ring-mass pairs write the hoop factor.
        c.add_to(acc, n, pair.ring());
        if from_wall {
            for k in 0..n {
                acc.wall[0] += c.ax.lane(k);
                acc.wall[1] += c.ay.lane(k);
            }
        }
    }
}

/// Which buffered pairs the pair loop leaves out: quiescent pairs (empty when skipping is
/// off) and pairs of two bodies not yet in contact (empty when the scene needs no contact).
struct Filter<'a> {
    quiescent: &'a [bool],
    contact: &'a [u8],
}

impl Filter<'_> {
    #[inline(always)]
    fn quiet(&self, i: usize) -> bool {
        !self.quiescent.is_empty() && self.quiescent[i]
    }

    /// i has a particle of another body within its support and is not in contact.
    #[inline(always)]
    fn apart(&self, i: usize) -> bool {
        !self.contact.is_empty() && self.contact[i] == contact::APART
    }
}

/// Candidates per chunk of the pair loop's buffer.
const CHUNK: usize = 64;

/// The pair loop's buffer: candidates within the support and their separations.
struct Within {
    j: [u32; CHUNK],
    dx: [f64; CHUNK],
    dy: [f64; CHUNK],
}

impl Default for Within {
    fn default() -> Self {
        Within {
            j: [0; CHUNK],
            dx: [0.0; CHUNK],
            dy: [0.0; CHUNK],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::damage::DamageModel;
    use crate::engine::material::{Solid, SolidSpec};

    /// Fails a particle after its second loaded step, counting in its history values.
    struct Toy;

    impl DamageModel for Toy {
        fn name(&self) -> &'static str {
            "toy"
        }
        fn history_len(&self) -> usize {
            2
        }
        fn update(&self, stress: &Stress, damage: f64, history: &mut [f64], _dt: f64) -> f64 {
            assert_eq!(history.len(), 2);
            history[1] += 1.0;
            if stress.yy > 0.0 {
                history[0] += 1.0;
            }
            if history[0] >= 2.0 {
                1.0
            } else {
                damage
            }
        }
    }

    /// A model's history values are allocated, kept per particle between steps and seen by
    /// nothing else; a failed particle is not updated again.
    #[test]
    fn damage_models_keep_their_own_history_per_particle() {
        let solid = Material::Solid(Solid::from_spec(&SolidSpec::default()));
        let mut scheme = Scheme::assemble(
            std::slice::from_ref(&solid),
            [false, true, false],
            &Numerics::default(),
            [0.0, 0.0],
        );
        scheme.damage[0] = Some(Box::new(Toy));
        // Toy is no strength model: its failed particles are left alone.
        scheme.strength[0] = false;
        let mut parts = Particles::default();
        for k in 0..3 {
            parts.push(
                k as f64,
                0.0,
                [0.0, 0.0],
                solid.rho0(),
                1.0,
                1.5,
                Phase::Solid,
                0,
                0,
            );
        }
        // Particle 1 in tension (σyy > 0), the others unloaded.
        parts.state.syy[1] = 1e5;
        let props = parts.props.clone();
        for _ in 0..3 {
            scheme.damage_step(
                &props,
                &mut parts.state,
                &mut parts.damage,
                &mut parts.damage_history,
                1e-9,
            );
        }
        assert_eq!(parts.damage, vec![0.0, 1.0, 0.0]);
        // Particle 1 failed on its second step and was not updated on the third.
        assert_eq!(
            parts.damage_history,
            vec![0.0, 3.0, 2.0, 2.0, 0.0, 3.0],
            "[loaded, steps] per particle"
        );
        assert_eq!(
            parts.state.syy[1], 0.0,
            "a failed particle drops its deviatoric stress"
        );
    }
}
