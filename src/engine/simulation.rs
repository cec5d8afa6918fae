//! Predictor–corrector time integration and the run loop of one job.
//!
//! Step (Monaghan 1989): with rates F, `u* = uⁿ + ½Δt F(uⁿ)`, `uⁿ⁺¹ = uⁿ + Δt F(u*)`
//! (equivalently `u^{n+½} = uⁿ + ½Δt F(u*)`, `uⁿ⁺¹ = 2u^{n+½} − uⁿ`). Time step, paper eq. 13
//! plus the force criterion: `Δt = C min_i min(h_i/(c_i + |v_i|), √(h_i/|a_i|))`.

use super::diagnostics::Monitor;
use super::guards::Guards;
use super::job::{Job, JobResult};
use super::neighbours::CellGrid;
use super::particles::{Phase, State};
use super::scene::{BuiltScene, TimeOrigin};
use super::scheme::{Rates, Scheme};
use super::terms::Derived;
use super::{EngineError, Progress};
use rayon::prelude::*;
use std::time::Instant;

/// Advance `out = base + dt·rate` for every integrated field (walls keep position and velocity).
fn advance(out: &mut State, base: &State, r: &Rates, dt: f64, phases: &[Phase], vel: &State) {
    let n = base.len();
    for i in 0..n {
        out.rho[i] = base.rho[i] + dt * r.drho[i];
        if phases[i] == Phase::Wall {
            continue;
        }
        out.x[i] = base.x[i] + dt * vel.vx[i];
        out.y[i] = base.y[i] + dt * vel.vy[i];
        out.vx[i] = base.vx[i] + dt * r.ax[i];
        out.vy[i] = base.vy[i] + dt * r.ay[i];
        out.e[i] = base.e[i] + dt * r.de[i];
        let ds = r.ds[i];
        out.sxx[i] = base.sxx[i] + dt * ds[0];
        out.sxy[i] = base.sxy[i] + dt * ds[1];
        out.syy[i] = base.syy[i] + dt * ds[2];
        out.szz[i] = base.szz[i] + dt * ds[3];
    }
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
    fn touching(&self, b: &BuiltScene, s: &State, grid: &CellGrid) -> Vec<bool> {
        let props = &b.particles.props;
        let nb = self.nbody;
        let hits: Vec<Vec<usize>> = (0..s.len())
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::new();
                let bi = props.body[i] as usize;
                grid.for_each_candidate(i, |j| {
                    let bj = props.body[j] as usize;
                    if bj <= bi {
                        return;
                    }
                    let dx = grid.dx(s.x[i], s.x[j]);
                    let dy = s.y[i] - s.y[j];
                    let d = 0.5 * (props.spacing[i] + props.spacing[j]) * (1.0 + 1e-9);
                    if dx.abs().max(dy.abs()) <= d && !out.contains(&(bi * nb + bj)) {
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

    /// If any candidate cross-body pair is within the kernel support, the earliest
    /// ballistic contact time from now among those pairs.
    fn scan(&self, b: &BuiltScene, s: &State, grid: &CellGrid) -> Option<f64> {
        let props = &b.particles.props;
        let nb = self.nbody;
        (0..s.len())
            .into_par_iter()
            .filter_map(|i| {
                let mut best: Option<f64> = None;
                let bi = props.body[i] as usize;
                grid.for_each_candidate(i, |j| {
                    let bj = props.body[j] as usize;
                    if bj <= bi || !self.candidate[bi * nb + bj] {
                        return;
                    }
                    let dx = grid.dx(s.x[i], s.x[j]);
                    let dy = s.y[i] - s.y[j];
                    let rs = super::kernel::Kernel::SUPPORT * 0.5 * (props.h[i] + props.h[j]);
                    if dx * dx + dy * dy < rs * rs {
                        let tau = ballistic_contact(
                            [dx, dy],
                            [s.vx[i] - s.vx[j], s.vy[i] - s.vy[j]],
                            0.5 * (props.spacing[i] + props.spacing[j]),
                        );
                        best = Some(best.map_or(tau, |b: f64| b.min(tau)));
                    }
                });
                best
            })
            .reduce_with(f64::min)
    }
}

/// Time until two particles at separation `d` closing at relative velocity `w` touch, each
/// owning the lattice square of its spacing: the first τ ≥ 0 with
/// `max(|d_x + w_x τ|, |d_y + w_y τ|) ≤ s`, `s = (Δx_i + Δx_j)/2`. Pairs that would pass
/// without touching count from now (0).
fn ballistic_contact(d: [f64; 2], w: [f64; 2], s: f64) -> f64 {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..2 {
        if w[k] == 0.0 {
            if d[k].abs() > s {
                return 0.0;
            }
        } else {
            let (a, b) = ((-s - d[k]) / w[k], (s - d[k]) / w[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    if lo <= hi && hi >= 0.0 {
        lo.max(0.0)
    } else {
        0.0
    }
}

/// Run one job to completion. `progress` is called now and then (no I/O here).
pub fn run(job: &Job, progress: &mut dyn FnMut(&Progress)) -> Result<JobResult, EngineError> {
    job.validate()?;
    let started = Instant::now();
    let bodies = job.scene.to_bodies()?;
    let scene = bodies.build(job.scene.path(), job.numerics.h_factor)?;
    let num = &job.numerics;
    let props = scene.particles.props.clone();
    let n = props.len();
    let mut present = [false; Phase::COUNT];
    for p in &props.phase {
        present[p.index()] = true;
    }
    let scheme = Scheme::assemble(&scene.materials, present, num, scene.gravity);
    let max_h = props.h.iter().fold(0.0f64, |m, &h| m.max(h));
    let cell = super::kernel::Kernel::SUPPORT * max_h;
    let end = job.end_time_us * 1e-6;

    let mut parts = scene.particles.clone();
    let mut grid = CellGrid::default();
    let mut derived = Derived::default();
    let mut r0 = Rates::default();
    let mut r1 = Rates::default();
    let mut half = parts.state.clone();
    let mut next = parts.state.clone();
    let grid_err = |e: super::neighbours::GridError, t: f64| EngineError::Unstable {
        guard: "non_finite_position".into(),
        time_us: t * 1e6,
        particle: None,
        message: e.0,
    };

    // Time origin.
    let nb = scene.bodies.len();
    grid.build(&parts.state.x, &parts.state.y, cell, scene.periodic)
        .map_err(|e| grid_err(e, 0.0))?;
    let mut watch = ContactWatch {
        nbody: nb,
        candidate: vec![false; nb * nb],
    };
    let touching0 = watch.touching(&scene, &parts.state, &grid);
    for a in 0..nb {
        for b in a + 1..nb {
            watch.candidate[a * nb + b] = !touching0[a * nb + b];
        }
    }
    let mut t = 0.0f64;
    let mut t_contact: Option<f64> = match scene.time_origin {
        TimeOrigin::Start => Some(0.0),
        TimeOrigin::Contact if watch.candidate.iter().any(|&c| c) => None,
        TimeOrigin::Contact => Some(0.0),
    };
    // The default is computed in µs exactly as `Job::canonical` writes it out.
    let interval = match job.output.history_interval_us {
        Some(v) => v * 1e-6,
        None if job.end_time_us > 0.0 => job.end_time_us / 200.0 * 1e-6,
        None => 1.0,
    };
    let mut monitor = Monitor::new(
        &scene,
        &scheme,
        interval,
        job.output.snapshot_interval_us.map(|v| v * 1e-6),
    );
    let mut steps = 0u64;
    let mut steps_before_contact = 0u64;
    let mut pairs = 0u64;
    let mut skipped = 0u64;
    let (mut min_dt, mut max_dt) = (f64::INFINITY, 0.0f64);
    let mut dt_first: Option<f64> = None;
    let max_flight = num.max_flight_us * 1e-6;
    let vmax = (0..n)
        .map(|i| parts.state.vx[i].hypot(parts.state.vy[i]))
        .fold(0.0, f64::max);
    // Material may travel a few times the fastest initial speed (splash jets run faster).
    let reach = 5.0 * vmax * (end + job.scene.flight_estimate_s());
    let guards = Guards::new(
        &parts,
        scene.periodic.is_some(),
        reach,
        num.max_energy_growth,
    );
    loop {
        if steps > 0 {
            grid.build(&parts.state.x, &parts.state.y, cell, scene.periodic)
                .map_err(|e| grid_err(e, t))?;
        }
        if t_contact.is_none() {
            match watch.scan(&scene, &parts.state, &grid) {
                Some(tau) => t_contact = Some(t + tau),
                _ if t > max_flight => {
                    return Err(EngineError::NoContact { flight_us: t * 1e6 });
                }
                _ => {}
            }
        }
        scheme.rates(&parts, &parts.state, &grid, &mut derived, &mut r0);
        pairs += r0.pairs;
        skipped += r0.pairs_skipped;
        monitor.energy(&parts, &derived, t);
        match t_contact {
            Some(tc) if t >= tc => {
                monitor.measure(&parts, &derived, &r0, t - tc);
                if t - tc >= end {
                    // The last state is checked too: a short blow-up between two periodic
                    // checks must not end as a result.
                    guards.check(&parts, &grid, monitor.energy_growth(), t)?;
                    break;
                }
            }
            _ => steps_before_contact = steps + 1,
        }
        if steps.is_multiple_of(20) {
            progress(&Progress {
                time_us: t_contact.filter(|&tc| t >= tc).map(|tc| (t - tc) * 1e6),
                end_time_us: job.end_time_us,
                step: steps,
            });
        }
        let dt = time_step(num.cfl, &parts.state, &props.h, &props.phase, &derived, &r0);
        if !dt.is_finite() || dt <= 0.0 {
            return Err(EngineError::Unstable {
                guard: "time_step".into(),
                time_us: t * 1e6,
                particle: None,
                message: format!("time step {dt:e} s is not positive and finite"),
            });
        }
        let dt0 = *dt_first.get_or_insert(dt);
        if dt < 1e-4 * dt0 {
            return Err(EngineError::Unstable {
                guard: "time_step_collapse".into(),
                time_us: t * 1e6,
                particle: None,
                message: format!("time step fell to {dt:e} s from {dt0:e} s"),
            });
        }
        min_dt = min_dt.min(dt);
        max_dt = max_dt.max(dt);
        // Predictor.
        half.copy_from(&parts.state);
        advance(
            &mut half,
            &parts.state,
            &r0,
            0.5 * dt,
            &props.phase,
            &parts.state,
        );
        grid.build(&half.x, &half.y, cell, scene.periodic)
            .map_err(|e| grid_err(e, t))?;
        scheme.rates(&parts, &half, &grid, &mut derived, &mut r1);
        pairs += r1.pairs;
        skipped += r1.pairs_skipped;
        // Corrector.
        next.copy_from(&parts.state);
        advance(&mut next, &parts.state, &r1, dt, &props.phase, &half);
        std::mem::swap(&mut parts.state, &mut next);
        t += dt;
        steps += 1;
        Guards::finite(&parts, t)?;
        if steps.is_multiple_of(num.guard_every_steps) {
            guards.check(&parts, &grid, monitor.energy_growth(), t)?;
        }
        // Damage between steps.
        for i in 0..n {
            if props.phase[i] != Phase::Solid || parts.damage[i] >= 1.0 {
                continue;
            }
            if let Some(model) = &scheme.damage[props.material[i] as usize] {
                let st = scheme.intact_stress(&parts, i);
                let d = model.update(&st, parts.damage[i], dt);
                parts.damage[i] = d;
                if d >= 1.0 {
                    parts.state.sxx[i] = 0.0;
                    parts.state.sxy[i] = 0.0;
                    parts.state.syy[i] = 0.0;
                    parts.state.szz[i] = 0.0;
                }
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let tc = t_contact.unwrap_or(0.0);
    let mut result = monitor.finish(&parts, &derived, job.output.final_state, t - tc);
    let run = &mut result.run;
    run.particles = n as u64;
    run.fluid_particles = props.phase.iter().filter(|p| **p == Phase::Fluid).count() as u64;
    run.solid_particles = props.phase.iter().filter(|p| **p == Phase::Solid).count() as u64;
    run.wall_particles = props.phase.iter().filter(|p| **p == Phase::Wall).count() as u64;
    run.steps = steps;
    run.steps_before_contact = steps_before_contact;
    run.contact_time_us = tc * 1e6;
    run.final_time_us = (t - tc) * 1e6;
    run.min_dt_s = if min_dt.is_finite() { min_dt } else { 0.0 };
    run.max_dt_s = max_dt;
    run.pair_evaluations = pairs;
    run.pair_evaluations_skipped = skipped;
    run.wall_time_s = wall;
    run.pair_evaluations_per_s = if wall > 0.0 { pairs as f64 / wall } else { 0.0 };
    run.terms = scheme.term_names.clone();
    Ok(result)
}
