//! Measurements taken while a job runs: peaks on the jet axis, strain rate in the impact
//! zone, probe histories, energy and momentum budgets; and the cut geometry at the end.

use super::job::{
    EnergyBudget, FinalState, HistoryRow, JobResult, Metrics, ProbeHistory, RunFigures,
};
use super::kernel::Kernel;
use super::material::Material;
use super::particles::{Particles, Phase, Props};
use super::scene::BuiltScene;
use super::scheme::{Rates, Scheme};
use super::terms::Derived;
use rayon::prelude::*;
use std::collections::{HashMap, HashSet, VecDeque};

const MM: f64 = 1e-3;

/// Particles per piece of [`ordered_sum`].
const SUM_CHUNK: usize = 8192;

/// `Σ_i f(i)` over `0..n`, component by component, summed in order within fixed pieces of
/// [`SUM_CHUNK`] particles and then over the pieces in order: parallel, and the same bits for
/// any number of threads.
fn ordered_sum<const K: usize>(n: usize, f: impl Fn(usize) -> [f64; K] + Sync) -> [f64; K] {
    let add = |mut a: [f64; K], b: [f64; K]| {
        for (a, b) in a.iter_mut().zip(b) {
            *a += b;
        }
        a
    };
    let piece = |k: usize| {
        (k * SUM_CHUNK..((k + 1) * SUM_CHUNK).min(n))
            .map(&f)
            .fold([0.0; K], add)
    };
    let pieces = n.div_ceil(SUM_CHUNK);
    if pieces <= 1 {
        return piece(0);
    }
    let sums: Vec<[f64; K]> = (0..pieces).into_par_iter().map(piece).collect();
    sums.into_iter().fold([0.0; K], add)
}

#[derive(Default, Clone, Copy)]
struct Peak {
    value: Option<f64>,
    time_us: Option<f64>,
}

impl Peak {
    fn offer(&mut self, v: Option<f64>, t_us: f64) {
        if let Some(v) = v {
            if self.value.is_none_or(|p| v > p) {
                self.value = Some(v);
                self.time_us = Some(t_us);
            }
        }
    }
}

/// Running measurements of one job.
pub struct Monitor<'a> {
    scene: &'a BuiltScene,
    scheme: &'a Scheme,
    interval: f64,
    next_sample: f64,
    rock_p: Peak,
    rock_syy: Peak,
    water_p: Peak,
    strain: Peak,
    /// Target particles in the impact zone (reference configuration), each with the fraction
    /// of its lattice cell inside the zone.
    zone: Vec<(usize, f64)>,
    /// Target particles in the rock contact window (reference configuration), each with the
    /// fraction of its lattice cell inside the window.
    rock_window: Vec<(usize, f64)>,
    /// The rock window's top row (see [`surface_layer_of`]), each with its cell's share across
    /// the window's width: their mean vertical displacement is the surface's under the jet,
    /// which the water window follows.
    surface_layer: Vec<(usize, f64)>,
    /// The reference top of that layer's cells [m] (the impact's `surface_y` without one).
    surface_top: f64,
    history: Vec<HistoryRow>,
    probes: Vec<ProbeHistory>,
    e0: Option<f64>,
    max_growth: f64,
    /// Energy the absorbing boundaries have taken out [J/m].
    absorbed: f64,
    last_energy: [f64; 4],
    p0: Option<[f64; 2]>,
    mv0: f64,
    mass: f64,
    max_momentum_drift: f64,
    /// Impulse the fixed walls gave the bodies so far, `Σ_steps Δt Σ_i m_i a_wall,i` [N s/m].
    wall_impulse: [f64; 2],
    max_free_drift: f64,
    max_wall_impulse: f64,
    mass0: f64,
    /// Particle snapshots every this many seconds after the origin (None: none).
    snapshot_interval: Option<f64>,
    next_snapshot: f64,
    snapshots: Vec<FinalState>,
}

/// The particle state now, for pictures and VTK files.
fn state_of(scene: &BuiltScene, parts: &Particles, d: &Derived, t: f64) -> FinalState {
    let (p, s) = (&parts.props, &parts.state);
    FinalState {
        t_us: t * 1e6,
        bodies: scene.bodies.iter().map(|b| b.name.clone()).collect(),
        body: p.body.clone(),
        spacing_mm: p.spacing.iter().map(|v| v / MM).collect(),
        x_mm: s.x.iter().map(|v| v / MM).collect(),
        y_mm: s.y.iter().map(|v| v / MM).collect(),
        x0_mm: p.x0.iter().map(|v| v / MM).collect(),
        y0_mm: p.y0.iter().map(|v| v / MM).collect(),
        vx_m_s: s.vx.clone(),
        vy_m_s: s.vy.clone(),
        pressure_pa: d.p.clone(),
        density_kg_m3: s.rho.clone(),
        syy_pa: d.sigma_yy.clone(),
        damage: parts.damage.clone(),
    }
}

impl<'a> Monitor<'a> {
    pub fn new(
        scene: &'a BuiltScene,
        props: &Props,
        scheme: &'a Scheme,
        interval: f64,
        snapshot_interval: Option<f64>,
    ) -> Self {
        let zone = match &scene.impact {
            Some(imp) => (0..props.len())
                .filter(|&i| props.body[i] as usize == imp.target)
                .map(|i| {
                    let a = imp.half_width + props.h[i];
                    let r = Rect {
                        x: [imp.axis_x - a, imp.axis_x + a],
                        y: [imp.surface_y - 2.0 * imp.half_width, f64::INFINITY],
                    };
                    (
                        i,
                        r.cell_fraction(props.x0[i], props.y0[i], props.spacing[i]),
                    )
                })
                .filter(|&(_, f)| f > FRACTION_ROUND_OFF)
                .collect(),
            None => Vec::new(),
        };
        let rock_window = match &scene.impact {
            Some(imp) => {
                let a = imp.half_width;
                let full = Rect {
                    x: [imp.axis_x - 0.5 * a, imp.axis_x + 0.5 * a],
                    y: [imp.surface_y - a, imp.surface_y],
                };
                (0..props.len())
                    .filter(|&i| props.body[i] as usize == imp.target)
                    .map(|i| {
                        (
                            i,
                            full.cell_fraction(props.x0[i], props.y0[i], props.spacing[i]),
                        )
                    })
                    .filter(|&(_, f)| f > FRACTION_ROUND_OFF)
                    .collect()
            }
            None => Vec::new(),
        };
        let (surface_layer, surface_top) = match &scene.impact {
            Some(imp) => {
                let (layer, top) =
                    surface_layer_of(props, &rock_window, imp.axis_x, imp.half_width);
                let top = if layer.is_empty() { imp.surface_y } else { top };
                (layer, top)
            }
            None => (Vec::new(), 0.0),
        };
        let probes = scene
            .probes
            .iter()
            .map(|p| ProbeHistory {
                name: p.name.clone(),
                body: scene.bodies[p.body].name.clone(),
                mode: if p.particle.is_some() {
                    "particle"
                } else {
                    "point"
                }
                .into(),
                t_us: vec![],
                pressure_pa: vec![],
                density_kg_m3: vec![],
                syy_pa: vec![],
                x_mm: vec![],
                y_mm: vec![],
            })
            .collect();
        let mass0 = props.mass.iter().sum();
        Monitor {
            scene,
            scheme,
            interval,
            next_sample: 0.0,
            rock_p: Peak::default(),
            rock_syy: Peak::default(),
            water_p: Peak::default(),
            strain: Peak::default(),
            zone,
            rock_window,
            surface_layer,
            surface_top,
            history: Vec::new(),
            probes,
            e0: None,
            max_growth: f64::NEG_INFINITY,
            absorbed: 0.0,
            last_energy: [0.0; 4],
            p0: None,
            mv0: 0.0,
            mass: 0.0,
            max_momentum_drift: 0.0,
            wall_impulse: [0.0, 0.0],
            max_free_drift: 0.0,
            max_wall_impulse: 0.0,
            mass0,
            snapshot_interval,
            next_snapshot: 0.0,
            snapshots: Vec::new(),
        }
    }

    /// Energy `[kinetic, internal, elastic, total]` (gravity potential in the total) and
    /// the momentum drift, at simulation time `t`.
    /// Largest relative growth of total energy so far.
    pub fn energy_growth(&self) -> f64 {
        self.max_growth.max(0.0)
    }

    /// Add one step's wall impulse: the corrector's wall accelerations of the bodies times
    /// their masses and `dt` (the update `v += dt a` of the corrector), summed in particle
    /// order.
    pub fn add_wall_impulse(&mut self, props: &Props, r: &Rates, dt: f64) {
        let [jx, jy] = ordered_sum(props.len(), |i| {
            [props.mass[i] * r.wall_ax[i], props.mass[i] * r.wall_ay[i]]
        });
        // In r–z only the axial impulse belongs to a conserved total (see `energy`).
        let jx = if self.scheme.is_axisymmetric() {
            0.0
        } else {
            jx
        };
        self.wall_impulse[0] += dt * jx;
        self.wall_impulse[1] += dt * jy;
        // The corrector's rates are those of the half step: the midpoint rule.
        self.absorbed -= dt * r.boundary_power;
    }

    pub fn energy(&mut self, parts: &Particles, d: &Derived, t: f64) {
        let (props, s) = (&parts.props, &parts.state);
        let [gx, gy] = self.scheme.gravity;
        let materials = &self.scheme.materials;
        let axisymmetric = self.scheme.is_axisymmetric();
        // [kinetic, internal, elastic, potential, px, py, Σ m|v|, moving mass] of one particle.
        let one = |i: usize| -> [f64; 8] {
            let mi = props.mass[i];
            let mat = &materials[props.material[i] as usize];
            let mut out = [0.0; 8];
            match props.phase[i] {
                Phase::Wall => out[2] = mi * mat.compression_energy(s.rho[i]),
                ph => {
                    let v2 = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i];
                    out[0] = 0.5 * mi * v2;
                    out[1] = mi * s.e[i];
                    out[3] = -mi * (gx * s.x[i] + gy * s.y[i]);
                    // In r–z only the axial momentum is a conserved total (Σ m v_r is not).
                    out[4] = if axisymmetric { 0.0 } else { mi * s.vx[i] };
                    out[5] = mi * s.vy[i];
                    out[6] = mi * v2.sqrt();
                    out[7] = mi;
                    if ph == Phase::Solid {
                        if let Material::Solid(sm) = mat {
                            let keep = d.keep[i];
                            // A damaged particle carries no (or less) tension: its volumetric
                            // energy counts from compression only.
                            let rho = if parts.damage[i] > 0.0 {
                                s.rho[i].max(sm.rho0)
                            } else {
                                s.rho[i]
                            };
                            let ss = s.sxx[i].powi(2)
                                + s.syy[i].powi(2)
                                + s.szz[i].powi(2)
                                + 2.0 * s.sxy[i].powi(2);
                            out[2] = mi
                                * (mat.compression_energy(rho)
                                    + keep * ss / (4.0 * sm.shear * s.rho[i]));
                        }
                    }
                }
            }
            out
        };
        let [ke, int, ela, pot, px, py, mv, m] = ordered_sum(props.len(), one);
        let total = ke + int + ela + pot;
        self.last_energy = [ke, int, ela, total];
        match self.e0 {
            None => {
                self.e0 = Some(total);
                self.max_growth = 0.0;
                self.p0 = Some([px, py]);
                self.mv0 = mv;
                self.mass = m;
            }
            Some(e0) => {
                // What left through absorbing boundaries is not lost to the balance.
                let kept = total + self.absorbed;
                let g = if e0.abs() > 0.0 {
                    (kept - e0) / e0.abs()
                } else {
                    kept - e0
                };
                self.max_growth = self.max_growth.max(g);
                let p0 = self.p0.unwrap_or([0.0, 0.0]);
                let dx = px - p0[0] - self.mass * gx * t;
                let dy = py - p0[1] - self.mass * gy * t;
                let scale = if self.mv0 > 0.0 { self.mv0 } else { 1.0 };
                self.max_momentum_drift = self
                    .max_momentum_drift
                    .max((dx * dx + dy * dy).sqrt() / scale);
                // The same without what the walls gave: the bodies' own balance.
                let [jx, jy] = self.wall_impulse;
                let (fx, fy) = (dx - jx, dy - jy);
                self.max_free_drift = self.max_free_drift.max((fx * fx + fy * fy).sqrt() / scale);
                self.max_wall_impulse = self
                    .max_wall_impulse
                    .max((jx * jx + jy * jy).sqrt() / scale);
            }
        }
    }

    /// Peaks every step; history rows and probe samples every interval. `t` is after the
    /// time origin.
    pub fn measure(&mut self, parts: &Particles, d: &Derived, r: &Rates, t: f64) {
        let scene = self.scene;
        if let Some(iv) = self.snapshot_interval {
            if t >= self.next_snapshot {
                self.snapshots.push(state_of(scene, parts, d, t));
                while self.next_snapshot <= t {
                    self.next_snapshot += iv;
                }
            }
        }
        let Some(imp) = &scene.impact else {
            self.sample(parts, d, t, None, None, None, None);
            return;
        };
        let (props, s) = (&parts.props, &parts.state);
        let t_us = t * 1e6;
        // Means over the contact windows weighted by volume (in r–z the ring's, so a mean
        // over the solid of revolution) times the fraction of each particle's lattice cell
        // inside (see `Metrics`).
        let a = imp.half_width;
        let xs = [imp.axis_x - 0.5 * a, imp.axis_x + 0.5 * a];
        let vol = |i: usize| props.mass[i] / s.rho[i];
        let mean = |idx: &mut dyn Iterator<Item = (usize, f64)>, f: &dyn Fn(usize) -> f64| {
            let (mut w, mut sum) = (0.0, 0.0);
            for (i, frac) in idx {
                let wi = vol(i) * frac;
                w += wi;
                sum += wi * f(i);
            }
            (w > 0.0).then(|| sum / w)
        };
        let rock_p = mean(&mut self.rock_window.iter().copied(), &|i| d.p[i]);
        let rock_syy = mean(&mut self.rock_window.iter().copied(), &|i| -d.sigma_yy[i]);
        // The water window rides on the rock's surface under the jet, so it holds the water
        // at the contact however far the surface has moved (at 2000 m/s the rock's surface
        // outruns a window fixed in space while the water's shock climbs at 505 m/s).
        let lift = {
            let (mut w, mut sum) = (0.0, 0.0);
            for &(i, frac) in &self.surface_layer {
                w += frac;
                sum += frac * (s.y[i] - props.y0[i]);
            }
            if w > 0.0 {
                sum / w
            } else {
                0.0
            }
        };
        let base = self.surface_top + lift;
        let water_rect = Rect {
            x: xs,
            y: [base, base + a],
        };
        let water_p = imp.impactor.and_then(|w| {
            mean(
                &mut (0..props.len())
                    .filter(|&i| props.body[i] as usize == w)
                    .map(|i| {
                        (
                            i,
                            // The cell of its current volume, side √(m/ρ) (in r–z the
                            // cell's area in the r–z plane, not its ring's volume).
                            water_rect.cell_fraction(s.x[i], s.y[i], d.vol[i].sqrt()),
                        )
                    })
                    .filter(|&(_, f)| f > 0.0),
                &|i| d.p[i],
            )
        });
        let strain = mean(&mut self.zone.iter().copied(), &|i| r.strain_rate[i]);
        self.rock_p.offer(rock_p, t_us);
        self.rock_syy.offer(rock_syy, t_us);
        self.water_p.offer(water_p, t_us);
        self.strain.offer(strain, t_us);
        self.sample(parts, d, t, water_p, rock_p, rock_syy, strain);
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        parts: &Particles,
        d: &Derived,
        t: f64,
        wp: Option<f64>,
        rp: Option<f64>,
        rs: Option<f64>,
        sr: Option<f64>,
    ) {
        if t + 1e-15 < self.next_sample {
            return;
        }
        self.next_sample = (((t + 1e-15) / self.interval).floor() + 1.0) * self.interval;
        let failed = match &self.scene.impact {
            Some(imp) => (0..parts.len())
                .filter(|&i| parts.props.body[i] as usize == imp.target && parts.damage[i] >= 1.0)
                .count() as u64,
            None => parts.damage.iter().filter(|&&x| x >= 1.0).count() as u64,
        };
        self.history.push(HistoryRow {
            t_us: t * 1e6,
            kinetic_j_m: self.last_energy[0],
            total_energy_j_m: self.last_energy[3],
            axis_water_pressure_pa: wp,
            axis_rock_pressure_pa: rp,
            axis_rock_compressive_syy_pa: rs,
            zone_strain_rate_1_s: sr,
            failed_particles: failed,
        });
        let (props, s) = (&parts.props, &parts.state);
        for (k, p) in self.scene.probes.iter().enumerate() {
            let (pr, rho, syy, x, y) = match p.particle {
                Some(i) => (
                    Some(d.p[i]),
                    Some(s.rho[i]),
                    Some(d.sigma_yy[i]),
                    Some(s.x[i] / MM),
                    Some(s.y[i] / MM),
                ),
                None => {
                    // Shepard-weighted kernel average at the point over the continuum of the
                    // probe body's material (all its bodies, walls excluded).
                    let (mut w, mut sp, mut sr_, mut ss) = (0.0, 0.0, 0.0, 0.0);
                    let material = self.scene.bodies[p.body].material as u16;
                    for i in 0..props.len() {
                        if props.material[i] != material || props.phase[i] == Phase::Wall {
                            continue;
                        }
                        let dx = match self.scene.periodic {
                            Some(per) => {
                                let dd = p.at[0] - s.x[i];
                                dd - per.length * (dd / per.length).round()
                            }
                            None => p.at[0] - s.x[i],
                        };
                        let dy = p.at[1] - s.y[i];
                        let rr = (dx * dx + dy * dy).sqrt();
                        if rr >= Kernel::SUPPORT * props.h[i] {
                            continue;
                        }
                        // The cell's volume as the pair terms count it (its area in r–z).
                        let wi = self.scheme.kernel.w(rr, props.h[i]) * d.vol[i];
                        w += wi;
                        sp += wi * d.p[i];
                        sr_ += wi * s.rho[i];
                        ss += wi * d.sigma_yy[i];
                    }
                    if w > 0.0 {
                        (
                            Some(sp / w),
                            Some(sr_ / w),
                            Some(ss / w),
                            Some(p.at[0] / MM),
                            Some(p.at[1] / MM),
                        )
                    } else {
                        (None, None, None, Some(p.at[0] / MM), Some(p.at[1] / MM))
                    }
                }
            };
            let h = &mut self.probes[k];
            h.t_us.push(t * 1e6);
            h.pressure_pa.push(pr);
            h.density_kg_m3.push(rho);
            h.syy_pa.push(syy);
            h.x_mm.push(x);
            h.y_mm.push(y);
        }
    }

    /// Cut geometry, budgets and the final state.
    pub fn finish(self, parts: &Particles, d: &Derived, final_state: bool, t: f64) -> JobResult {
        let mut metrics = Metrics {
            peak_rock_pressure_pa: self.rock_p.value,
            peak_rock_pressure_time_us: self.rock_p.time_us,
            peak_rock_compressive_syy_pa: self.rock_syy.value,
            peak_rock_compressive_syy_time_us: self.rock_syy.time_us,
            peak_water_pressure_pa: self.water_p.value,
            peak_water_pressure_time_us: self.water_p.time_us,
            peak_strain_rate_1_s: self.strain.value,
            peak_strain_rate_time_us: self.strain.time_us,
            ..Default::default()
        };
        if let Some(imp) = &self.scene.impact {
            let seeds: Vec<usize> = self.zone.iter().map(|&(i, _)| i).collect();
            let c = cut(
                parts,
                imp.target,
                &seeds,
                imp.surface_y,
                self.scheme.is_axisymmetric(),
                1.0,
            );
            metrics.cut_depth_mm = Some(c.depth / MM);
            metrics.cut_width_mm = Some(c.width / MM);
            metrics.damaged_area_mm2 = Some(c.area / (MM * MM));
            metrics.failed_particles = Some(c.failed);
            let zone = cut(
                parts,
                imp.target,
                &seeds,
                imp.surface_y,
                self.scheme.is_axisymmetric(),
                DAMAGE_ZONE,
            );
            metrics.damage_depth_mm = Some(zone.depth / MM);
            metrics.boundary_damage = Some(boundary_damage(
                parts,
                imp.target,
                self.scene.periodic.is_some(),
                self.scheme.is_axisymmetric(),
            ));
        }
        let e0 = self.e0.unwrap_or(0.0);
        let [ke, int, ela, total] = self.last_energy;
        let energy = EnergyBudget {
            initial_total_j_m: e0,
            final_total_j_m: total,
            final_kinetic_j_m: ke,
            final_internal_j_m: int,
            final_elastic_j_m: ela,
            max_growth_rel: self.max_growth.max(0.0),
            absorbed_j_m: self.scheme.has_absorbing().then_some(self.absorbed),
        };
        let mass1: f64 = parts.props.mass.iter().sum();
        let run = RunFigures {
            mass_drift_rel: (mass1 - self.mass0) / self.mass0,
            momentum_drift_rel: self.max_momentum_drift,
            free_body_momentum_drift_rel: Some(self.max_free_drift),
            wall_impulse_rel: Some(self.max_wall_impulse),
            ..Default::default()
        };
        let final_state = final_state.then(|| state_of(self.scene, parts, d, t));
        JobResult {
            metrics,
            energy,
            run,
            history: self.history,
            probes: self.probes,
            final_state,
            snapshots: self.snapshots,
        }
    }
}

/// The members of the rock window in its top row (the cells whose top lies within half a
/// spacing of the highest in the window), each with the fraction of its cell inside the
/// window's width `axis ± a/2`, and that highest cell top [m].
fn surface_layer_of(
    props: &Props,
    window: &[(usize, f64)],
    axis: f64,
    a: f64,
) -> (Vec<(usize, f64)>, f64) {
    let across = [axis - 0.5 * a, axis + 0.5 * a];
    // The window's topmost row, wherever the lattice's top lies against the impact's
    // `surface_y` (a bodies scene may put it a fraction of a spacing below).
    let top = |i: usize| props.y0[i] + 0.5 * props.spacing[i];
    let highest = window
        .iter()
        .map(|&(i, _)| top(i))
        .fold(f64::NEG_INFINITY, f64::max);
    let layer = window
        .iter()
        .filter(|&&(i, _)| top(i) > highest - 0.5 * props.spacing[i])
        .map(|&(i, _)| {
            let r = Rect {
                x: across,
                y: [f64::NEG_INFINITY, f64::INFINITY],
            };
            (i, r.cell_fraction(props.x0[i], 0.0, props.spacing[i]))
        })
        .filter(|&(_, f)| f > FRACTION_ROUND_OFF)
        .collect();
    (layer, highest)
}

/// The largest damage among the target's particles whose reference centre lies within two
/// spacings of its reference extent's floor or sides (see [`Metrics::boundary_damage`]); the
/// sides are left out when the scene is periodic in x, the axis side (r = 0) in r–z.
fn boundary_damage(parts: &Particles, target: usize, periodic: bool, axisymmetric: bool) -> f64 {
    let p = &parts.props;
    let of_target = || (0..p.len()).filter(|&i| p.body[i] as usize == target);
    let edge = |f: fn(f64, f64) -> f64, side: f64, pos: &[f64]| {
        of_target()
            .map(|i| pos[i] + side * 0.5 * p.spacing[i])
            .fold(f64::NAN, f)
    };
    let floor = edge(f64::min, -1.0, &p.y0);
    let left = edge(f64::min, -1.0, &p.x0);
    let right = edge(f64::max, 1.0, &p.x0);
    of_target()
        .filter(|&i| {
            let layer = 2.0 * p.spacing[i];
            p.y0[i] < floor + layer
                || (!periodic && p.x0[i] > right - layer)
                || (!periodic && !axisymmetric && p.x0[i] < left + layer)
        })
        .map(|i| parts.damage[i])
        .fold(0.0, |a: f64, d| {
            if a.is_nan() || d.is_nan() {
                f64::NAN
            } else {
                a.max(d)
            }
        })
}

/// Damage from which a particle counts to the damage zone (`Metrics::damage_depth_mm`).
pub const DAMAGE_ZONE: f64 = 0.5;

/// Cell fractions below this are round-off of a cell edge lying on a window's edge.
const FRACTION_ROUND_OFF: f64 = 1e-9;

/// An axis-aligned rectangle [m].
struct Rect {
    x: [f64; 2],
    y: [f64; 2],
}

impl Rect {
    /// The fraction of the lattice cell of side `spacing` centred at (x, y) that lies inside:
    /// continuous in the position, so no particle's membership is decided by round-off when
    /// an edge falls on a lattice line (a rigid shift of the scene changes no metric).
    fn cell_fraction(&self, x: f64, y: f64, spacing: f64) -> f64 {
        let h = 0.5 * spacing;
        let part =
            |c: f64, [lo, hi]: [f64; 2]| ((c + h).min(hi) - (c - h).max(lo)).max(0.0) / spacing;
        part(x, self.x) * part(y, self.y)
    }
}

struct Cut {
    depth: f64,
    width: f64,
    area: f64,
    failed: u64,
}

/// Target particles damaged to at least `min_damage` (1: failed, the cut; [`DAMAGE_ZONE`]: the
/// damage zone) connected to such a particle of the impact zone, measured in the reference
/// configuration (see [`Metrics::cut_depth_mm`]); in r–z (`axisymmetric`) the width is the
/// diameter `2 max(r0 + Δx/2)`.
fn cut(
    parts: &Particles,
    target: usize,
    zone: &[usize],
    surface: f64,
    axisymmetric: bool,
    min_damage: f64,
) -> Cut {
    let p = &parts.props;
    let failed: Vec<usize> = (0..p.len())
        .filter(|&i| p.body[i] as usize == target && parts.damage[i] >= min_damage)
        .collect();
    let area: f64 = failed.iter().map(|&i| p.spacing[i] * p.spacing[i]).sum();
    let mut out = Cut {
        depth: 0.0,
        width: 0.0,
        area,
        failed: failed.len() as u64,
    };
    let Some(&first) = failed.first() else {
        return out;
    };
    let dx = p.spacing[first];
    let key = |i: usize| ((p.x0[i] / dx).floor() as i64, (p.y0[i] / dx).floor() as i64);
    let map: HashMap<(i64, i64), usize> = failed.iter().map(|&i| (key(i), i)).collect();
    let mut seen: HashSet<usize> = HashSet::new();
    let mut queue: VecDeque<usize> = zone
        .iter()
        .copied()
        .filter(|&i| parts.damage[i] >= min_damage)
        .collect();
    for &i in &queue {
        seen.insert(i);
    }
    let (mut xmin, mut xmax, mut ymin) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
    while let Some(i) = queue.pop_front() {
        let h = 0.5 * p.spacing[i];
        xmin = xmin.min(p.x0[i] - h);
        xmax = xmax.max(p.x0[i] + h);
        ymin = ymin.min(p.y0[i] - h);
        let (kx, ky) = key(i);
        for ox in -2..=2 {
            for oy in -2..=2 {
                if let Some(&j) = map.get(&(kx + ox, ky + oy)) {
                    let d2 = (p.x0[i] - p.x0[j]).powi(2) + (p.y0[i] - p.y0[j]).powi(2);
                    if d2 <= (1.5 * dx).powi(2) && seen.insert(j) {
                        queue.push_back(j);
                    }
                }
            }
        }
    }
    if xmin.is_finite() {
        out.depth = (surface - ymin).max(0.0);
        out.width = if axisymmetric {
            2.0 * xmax
        } else {
            xmax - xmin
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_sums_are_the_same_for_any_thread_count_and_sum_in_fixed_pieces() {
        let n = 5 * SUM_CHUNK + 123;
        let f = |i: usize| {
            let v = ((i as f64) * 0.618_033_988_75).fract() * 10f64.powi((i % 17) as i32 - 8);
            [v, -v * 3.0]
        };
        let mut want = [0.0; 2];
        for k in 0..n.div_ceil(SUM_CHUNK) {
            let mut piece = [0.0; 2];
            for i in k * SUM_CHUNK..((k + 1) * SUM_CHUNK).min(n) {
                piece[0] += f(i)[0];
                piece[1] += f(i)[1];
            }
            want[0] += piece[0];
            want[1] += piece[1];
        }
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| ordered_sum(n, f));
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "{threads} threads"
            );
        }
        // One piece: the plain sum in order.
        let small = ordered_sum(100, f);
        let plain = (0..100).fold(0.0, |a, i| a + f(i)[0]);
        assert_eq!(small[0].to_bits(), plain.to_bits());
    }
}
