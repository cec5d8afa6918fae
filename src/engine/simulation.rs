//! Predictor–corrector time integration and the run loop of one job.
//!
//! Step (Monaghan 1989): with rates F, `u* = uⁿ + ½Δt F(uⁿ)`, `uⁿ⁺¹ = uⁿ + Δt F(u*)`
//! (equivalently `u^{n+½} = uⁿ + ½Δt F(u*)`, `uⁿ⁺¹ = 2u^{n+½} − uⁿ`). Time step, paper eq. 13
//! plus the force criterion: `Δt = C min_i min(h_i/(c_i + |v_i|), √(h_i/|a_i|))`.

use super::contact;
use super::diagnostics::Monitor;
use super::guards::Guards;
use super::job::{ContactMode, Job, JobResult, RunFigures};
use super::kernel::Kernel;
use super::neighbours::CellGrid;
use super::particles::{Phase, Props, State};
use super::scene::TimeOrigin;
use super::scheme::{Rates, Scheme};
use super::terms::Derived;
use super::{EngineError, Progress};
use rayon::prelude::*;
use std::time::Instant;

/// Predictor `out = base + dt·rate`, positions moving with `base`'s velocity; walls keep
/// position, velocity, energy and stress.
fn predict(out: &mut State, base: &State, r: &Rates, dt: f64, phases: &[Phase]) {
    (
        out.x.par_iter_mut(),
        out.y.par_iter_mut(),
        out.vx.par_iter_mut(),
        out.vy.par_iter_mut(),
        out.rho.par_iter_mut(),
        out.e.par_iter_mut(),
        out.sxx.par_iter_mut(),
        out.sxy.par_iter_mut(),
        out.syy.par_iter_mut(),
        out.szz.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (x, y, vx, vy, rho, e, sxx, sxy, syy, szz))| {
            *rho = base.rho[i] + dt * r.drho[i];
            if phases[i] == Phase::Wall {
                (*x, *y, *vx, *vy, *e) = (base.x[i], base.y[i], base.vx[i], base.vy[i], base.e[i]);
                (*sxx, *sxy, *syy, *szz) = (base.sxx[i], base.sxy[i], base.syy[i], base.szz[i]);
                return;
            }
            *x = base.x[i] + dt * base.vx[i];
            *y = base.y[i] + dt * base.vy[i];
            *vx = base.vx[i] + dt * r.ax[i];
            *vy = base.vy[i] + dt * r.ay[i];
            *e = base.e[i] + dt * r.de[i];
            let ds = r.ds[i];
            *sxx = base.sxx[i] + dt * ds[0];
            *sxy = base.sxy[i] + dt * ds[1];
            *syy = base.syy[i] + dt * ds[2];
            *szz = base.szz[i] + dt * ds[3];
        });
}

/// Corrector in place, `u += dt·rate`, positions moving with `vel`'s velocity (the
/// predicted state); walls keep everything but density.
fn correct(u: &mut State, r: &Rates, dt: f64, phases: &[Phase], vel: &State) {
    (
        u.x.par_iter_mut(),
        u.y.par_iter_mut(),
        u.vx.par_iter_mut(),
        u.vy.par_iter_mut(),
        u.rho.par_iter_mut(),
        u.e.par_iter_mut(),
        u.sxx.par_iter_mut(),
        u.sxy.par_iter_mut(),
        u.syy.par_iter_mut(),
        u.szz.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .for_each(|(i, (x, y, vx, vy, rho, e, sxx, sxy, syy, szz))| {
            *rho += dt * r.drho[i];
            if phases[i] == Phase::Wall {
                return;
            }
            *x += dt * vel.vx[i];
            *y += dt * vel.vy[i];
            *vx += dt * r.ax[i];
            *vy += dt * r.ay[i];
            *e += dt * r.de[i];
            let ds = r.ds[i];
            *sxx += dt * ds[0];
            *sxy += dt * ds[1];
            *syy += dt * ds[2];
            *szz += dt * ds[3];
        });
}

/// Largest stable step for the state and its rates.
fn time_step(cfl: f64, s: &State, h: &[f64], phases: &[Phase], d: &Derived, r: &Rates) -> f64 {
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let v = (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]).sqrt();
            let mut dt = h[i] / (d.c[i] + v);
            if phases[i] != Phase::Wall {
                let a = (r.ax[i] * r.ax[i] + r.ay[i] * r.ay[i]).sqrt();
                if a > 0.0 {
                    dt = dt.min((h[i] / a).sqrt());
                }
            }
            cfl * dt
        })
        .reduce(|| f64::INFINITY, f64::min)
}

/// Contact watch over body pairs that did not touch at the start. Contact is the moment the
/// bodies' surfaces (each particle owning the lattice square of its spacing) meet in the
/// ballistic motion that holds until the first cross-body pair enters the kernel support;
/// it is extrapolated from the pairs within the support at that moment.
struct ContactWatch {
    nbody: usize,
    candidate: Vec<bool>,
}

impl ContactWatch {
    /// Body pairs touching (surface distance) now.
    fn touching(&self, props: &Props, s: &State, grid: &CellGrid) -> Vec<bool> {
        let nb = self.nbody;
        let hits: Vec<Vec<usize>> = (0..s.len())
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::new();
                let bi = props.body[i] as usize;
                grid.for_each_candidate(i, &s.x, &s.y, |j| {
                    let bj = props.body[j] as usize;
                    if bj <= bi {
                        return;
                    }
                    let dx = grid.dx(s.x[i], s.x[j]);
                    let dy = s.y[i] - s.y[j];
                    if contact::touches(dx, dy, props.spacing[i], props.spacing[j])
                        && !out.contains(&(bi * nb + bj))
                    {
                        out.push(bi * nb + bj);
                    }
                });
                out
            })
            .collect();
        let mut t = vec![false; nb * nb];
        for v in hits {
            for k in v {
                t[k] = true;
            }
        }
        t
    }

    /// The earliest ballistic contact time from now among the candidate cross-body pairs
    /// within the kernel support that will touch (None: no such pair yet).
    fn scan(&self, props: &Props, s: &State, grid: &CellGrid) -> Option<f64> {
        let nb = self.nbody;
        (0..s.len())
            .into_par_iter()
            .filter_map(|i| {
                let mut best: Option<f64> = None;
                let bi = props.body[i] as usize;
                grid.for_each_candidate(i, &s.x, &s.y, |j| {
                    let bj = props.body[j] as usize;
                    if bj <= bi || !self.candidate[bi * nb + bj] {
                        return;
                    }
                    let dx = grid.dx(s.x[i], s.x[j]);
                    let dy = s.y[i] - s.y[j];
                    let rs = super::kernel::Kernel::SUPPORT * 0.5 * (props.h[i] + props.h[j]);
                    if dx * dx + dy * dy < rs * rs {
                        if let Some(tau) = ballistic_contact(
                            [dx, dy],
                            [s.vx[i] - s.vx[j], s.vy[i] - s.vy[j]],
                            0.5 * (props.spacing[i] + props.spacing[j]),
                        ) {
                            best = Some(best.map_or(tau, |b: f64| b.min(tau)));
                        }
                    }
                });
                best
            })
            .reduce_with(f64::min)
    }
}

/// Time until two particles at separation `d` closing at relative velocity `w` touch, each
/// owning the lattice square of its spacing: the first τ ≥ 0 with
/// `max(|d_x + w_x τ|, |d_y + w_y τ|) ≤ s`, `s = (Δx_i + Δx_j)/2`; None for a pair that
/// passes without touching (it does not set the origin: bodies interact only once their
/// surfaces meet, `engine::contact`).
fn ballistic_contact(d: [f64; 2], w: [f64; 2], s: f64) -> Option<f64> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..2 {
        if w[k] == 0.0 {
            if d[k].abs() > s {
                return None;
            }
        } else {
            let (a, b) = ((-s - d[k]) / w[k], (s - d[k]) / w[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    (lo <= hi && hi >= 0.0).then(|| lo.max(0.0))
}

/// Run one job to completion. `progress` is called now and then (no I/O here).
pub fn run(job: &Job, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult, EngineError> {
    job.validate()?;
    let started = Instant::now();
    let bodies = job.scene.to_bodies()?;
    let mut scene = bodies.build(&job.scene.path(), job.numerics.h_factor)?;
    // The run owns the particles; the scene keeps the rest.
    let mut parts = std::mem::take(&mut scene.particles);
    let scene = scene;
    let num = &job.numerics;
    let props = &parts.props;
    let n = props.len();
    let mut present = [false; Phase::COUNT];
    for p in &props.phase {
        present[p.index()] = true;
    }
    let scheme = Scheme::assemble(&scene.materials, present, num, scene.gravity)
        .with_absorbing(scene.absorbing.clone())
        .with_geometry(scene.geometry);
    let axisymmetric = scheme.is_axisymmetric();
    if let Some(sw) = &scheme.viscosity_switch {
        parts.visc_alpha = sw.initial(n);
    }
    let with_contact = num.contact == ContactMode::Surface && contact::needed(props);
    // Contact states at the positions of the rates being evaluated, and the touch latch.
    let (mut cstate, mut touch, mut latched) = (Vec::new(), Vec::new(), Vec::new());
    let end = job.end_time_us * 1e-6;

    let mut grid = CellGrid::default();
    let mut derived = Derived::default();
    // One rates buffer: F(uⁿ) is used up by the predictor before F(u*) is evaluated.
    let mut rates = Rates::default();
    let mut half = parts.state.clone();
    let setup = started.elapsed().as_secs_f64();
    let grid_err = |e: super::neighbours::GridError, t: f64| EngineError::Unstable {
        guard: "non_finite_position".into(),
        time_us: t * 1e6,
        particle: None,
        message: e.0,
    };

    // Time origin.
    let nb = scene.bodies.len();
    grid.build(
        &parts.state.x,
        &parts.state.y,
        &props.h,
        Kernel::SUPPORT,
        scene.periodic,
    )
    .map_err(|e| grid_err(e, 0.0))?;
    let (watch, mut t_contact) = time_origin(scene.time_origin, nb, props, &parts.state, &grid);
    let mut t = 0.0f64;
    // The default is computed in µs exactly as `Job::canonical` writes it out.
    let interval = match job.output.history_interval_us {
        Some(v) => v * 1e-6,
        None if job.end_time_us > 0.0 => job.end_time_us / 200.0 * 1e-6,
        None => 1.0,
    };
    let mut monitor = Monitor::new(
        &scene,
        props,
        &scheme,
        interval,
        job.output.snapshot_interval_us.map(|v| v * 1e-6),
    );
    let mut tally = Tally::default();
    let max_flight = num.max_flight_us * 1e-6;
    let vmax = (0..n)
        .map(|i| parts.state.vx[i].hypot(parts.state.vy[i]))
        .fold(0.0, f64::max);
    // Material may travel a few times the fastest initial speed (splash jets run faster).
    let reach = 5.0 * vmax * (end + job.scene.template().flight_estimate_s());
    let guards = Guards::new(
        &parts,
        scene.periodic.is_some(),
        reach,
        num.max_energy_growth,
    )
    .axisymmetric(scene.geometry == super::scene::Geometry::Axisymmetric);
    loop {
        if tally.steps > 0 {
            grid.build(
                &parts.state.x,
                &parts.state.y,
                &props.h,
                Kernel::SUPPORT,
                scene.periodic,
            )
            .map_err(|e| grid_err(e, t))?;
        }
        if t_contact.is_none() {
            match watch.scan(props, &parts.state, &grid) {
                Some(tau) => t_contact = Some(t + tau),
                _ if t > max_flight => {
                    return Err(EngineError::NoContact { flight_us: t * 1e6 });
                }
                _ => {}
            }
        }
        if with_contact {
            contact::states(
                props,
                &parts.state,
                &grid,
                &latched,
                true,
                &mut touch,
                &mut cstate,
            );
            contact::latch(&touch, &mut latched);
        }
        scheme.rates(
            &parts,
            &parts.state,
            &grid,
            &cstate,
            &mut derived,
            &mut rates,
        );
        tally.pairs += rates.pairs;
        tally.skipped += rates.pairs_skipped;
        monitor.energy(&parts, &derived, t);
        match t_contact {
            Some(tc) if t >= tc => {
                monitor.measure(&parts, &derived, &rates, t - tc);
                if t - tc >= end {
                    // The last state is checked too: a short blow-up between two periodic
                    // checks must not end as a result. If the periodic check has just seen
                    // these positions (damage since then only removes clumping candidates),
                    // only the energy is new.
                    if tally.steps > 0 && tally.steps.is_multiple_of(num.guard_every_steps) {
                        guards.check_energy(monitor.energy_growth(), t)?;
                    } else {
                        guards.check(&parts, &grid, monitor.energy_growth(), t)?;
                    }
                    break;
                }
            }
            _ => tally.steps_before_contact = tally.steps + 1,
        }
        if tally.steps.is_multiple_of(20) {
            progress(&Progress {
                time_us: t_contact.filter(|&tc| t >= tc).map(|tc| (t - tc) * 1e6),
                end_time_us: job.end_time_us,
                step: tally.steps,
            });
        }
        let dt = time_step(
            num.cfl,
            &parts.state,
            &props.h,
            &props.phase,
            &derived,
            &rates,
        )
        .min(scheme.damping_time_step());
        tally.check_time_step(dt, t)?;
        // Predictor.
        predict(&mut half, &parts.state, &rates, 0.5 * dt, &props.phase);
        if axisymmetric {
            // A particle the half step carries across the axis continues as its mirror image,
            // in the base state too, so that the corrector applies the image's rates to it.
            for i in 0..half.len() {
                if half.x[i] < 0.0 {
                    mirror(&mut half, i, 0.05 * props.spacing[i]);
                    // The base state exactly mirrored (it may lie at x < 0 until corrected).
                    mirror(&mut parts.state, i, f64::NEG_INFINITY);
                }
            }
        }
        grid.build(&half.x, &half.y, &props.h, Kernel::SUPPORT, scene.periodic)
            .map_err(|e| grid_err(e, t))?;
        if with_contact {
            contact::states(
                props,
                &half,
                &grid,
                &latched,
                false,
                &mut touch,
                &mut cstate,
            );
        }
        scheme.rates(&parts, &half, &grid, &cstate, &mut derived, &mut rates);
        tally.pairs += rates.pairs;
        tally.skipped += rates.pairs_skipped;
        // Corrector.
        correct(&mut parts.state, &rates, dt, &props.phase, &half);
        if axisymmetric {
            for i in 0..parts.state.len() {
                if parts.state.x[i] < 0.0 {
                    mirror(&mut parts.state, i, 0.05 * props.spacing[i]);
                }
            }
        }
        monitor.add_wall_impulse(props, &rates, dt);
        t += dt;
        tally.steps += 1;
        Guards::finite(&parts, t)?;
        if tally.steps.is_multiple_of(num.guard_every_steps) {
            guards.check(&parts, &grid, monitor.energy_growth(), t)?;
        }
        // Between steps, so that both rate evaluations of a step use the same α: from the
        // corrector's rates at the predicted state.
        if let Some(sw) = &scheme.viscosity_switch {
            sw.step(
                &scheme.materials,
                props,
                &half,
                &derived.c,
                &rates.drho,
                &mut parts.visc_alpha,
                dt,
            );
        }
        scheme.damage_step(
            props,
            &mut parts.state,
            &mut parts.damage,
            &mut parts.damage_history,
            dt,
        );
    }
    let wall = started.elapsed().as_secs_f64();
    let tc = t_contact.unwrap_or(0.0);
    let mut result = monitor.finish(&parts, &derived, job.output.final_state, t - tc);
    let run = &mut result.run;
    tally.fill(run, &props.phase, (tc, t), (wall, setup));
    run.terms = scheme.term_names.clone();
    Ok(result)
}

/// r–z: particle i as its mirror image across the axis (x → −x, v_r → −v_r, σ_rz → −σ_rz),
/// at x ≥ `floor`. States the rates are evaluated at keep particles at least Δx/20 off the axis
/// (their planar mass m/(2π r) and v_r/r stay bounded): no particle there has r ≤ 0.
fn mirror(s: &mut State, i: usize, floor: f64) {
    s.x[i] = (-s.x[i]).max(floor);
    s.vx[i] = -s.vx[i];
    s.sxy[i] = -s.sxy[i];
}

/// Where t = 0 is: the watch of body pairs that do not touch at the start, and the time of
/// first contact if it is already known (`start`, or no pair that could still meet).
fn time_origin(
    origin: TimeOrigin,
    nb: usize,
    props: &Props,
    state: &State,
    grid: &CellGrid,
) -> (ContactWatch, Option<f64>) {
    let mut watch = ContactWatch {
        nbody: nb,
        candidate: vec![false; nb * nb],
    };
    let touching0 = watch.touching(props, state, grid);
    for a in 0..nb {
        for b in a + 1..nb {
            watch.candidate[a * nb + b] = !touching0[a * nb + b];
        }
    }
    let t_contact = match origin {
        TimeOrigin::Start => Some(0.0),
        TimeOrigin::Contact if watch.candidate.iter().any(|&c| c) => None,
        TimeOrigin::Contact => Some(0.0),
    };
    (watch, t_contact)
}

/// The run's counters: steps, pair evaluations and the time-step range.
struct Tally {
    steps: u64,
    steps_before_contact: u64,
    pairs: u64,
    skipped: u64,
    min_dt: f64,
    max_dt: f64,
    dt_first: Option<f64>,
}

impl Default for Tally {
    fn default() -> Self {
        Tally {
            steps: 0,
            steps_before_contact: 0,
            pairs: 0,
            skipped: 0,
            min_dt: f64::INFINITY,
            max_dt: 0.0,
            dt_first: None,
        }
    }
}

impl Tally {
    /// Refuse a time step that is not positive and finite, or below 1e-4 of the first
    /// (guards `time_step`, `time_step_collapse`); record the range.
    fn check_time_step(&mut self, dt: f64, t: f64) -> Result<(), EngineError> {
        if !dt.is_finite() || dt <= 0.0 {
            return Err(EngineError::Unstable {
                guard: "time_step".into(),
                time_us: t * 1e6,
                particle: None,
                message: format!("time step {dt:e} s is not positive and finite"),
            });
        }
        let dt0 = *self.dt_first.get_or_insert(dt);
        if dt < 1e-4 * dt0 {
            return Err(EngineError::Unstable {
                guard: "time_step_collapse".into(),
                time_us: t * 1e6,
                particle: None,
                message: format!("time step fell to {dt:e} s from {dt0:e} s"),
            });
        }
        self.min_dt = self.min_dt.min(dt);
        self.max_dt = self.max_dt.max(dt);
        Ok(())
    }

    /// The run figures: counts, times (contact `tc`, end `t`) and rates.
    fn fill(
        &self,
        run: &mut RunFigures,
        phase: &[Phase],
        (tc, t): (f64, f64),
        (wall, setup): (f64, f64),
    ) {
        let count = |ph: Phase| phase.iter().filter(|p| **p == ph).count() as u64;
        run.particles = phase.len() as u64;
        run.fluid_particles = count(Phase::Fluid);
        run.solid_particles = count(Phase::Solid);
        run.wall_particles = count(Phase::Wall);
        run.steps = self.steps;
        run.steps_before_contact = self.steps_before_contact;
        run.contact_time_us = tc * 1e6;
        run.final_time_us = (t - tc) * 1e6;
        run.min_dt_s = if self.min_dt.is_finite() {
            self.min_dt
        } else {
            0.0
        };
        run.max_dt_s = self.max_dt;
        run.pair_evaluations = self.pairs;
        run.pair_evaluations_skipped = self.skipped;
        run.wall_time_s = wall;
        run.setup_time_s = setup;
        run.pair_evaluations_per_s = if wall > 0.0 {
            self.pairs as f64 / wall
        } else {
            0.0
        };
    }
}
