//! Partition correction of the pair gradients at a fluid–solid contact
//! (`numerics.partition_correction`): symmetric factors on the gradients of the pairs near the
//! contact that make the kernel's partition of unity hold across it, `n_i·Σ_j V_j ∇̃W_ij = 0`,
//! on every constrained particle (below; n_i its contact normal).
//!
//! Why: where water and rock of different spacings meet, a pair kernel of the mean smoothing
//! length leaves the sums `D_i = Σ_j V_j ∇W_ij` of the particles within a support of the
//! contact away from 0, so a uniform stress pushes them (the symmetric forms' self-term
//! `2σ_i D_i/ρ_i`) and the stress settles to a layer that is wrong by O(1) within a support:
//! at water/rock 0.25/0.125 mm the top rock rows read 0.51 and 0.87 of the contact pressure.
//! No single pair smoothing length can zero both sides (docs/contact_next.md).
//!
//! How: the constrained particles are those with a neighbour of the other phase and no free
//! surface within their support (position divergence `∇·r ≥ 1.5`, the detector of Lee et al.
//! 2008; 1.9–2.4 at the flat 2:1 contact, about 1 at a free surface). There the partition sum
//! is physics, not error: a water sheet spreading along the rock has air above it, and
//! constraining the rock beneath it made that free surface push, so the paper case's elastic
//! slot jet clumped at rock 0.0625 mm. The gradient
//! of every pair of two constrained particles (across the contact or within one phase) becomes
//! `∇̃W_ij = f_ij ∇W_ij` with
//!
//! `f_ij = 1 + (μ_i V_j n_i − μ_j V_i n_j)·∇W_ij`,
//!
//! the least-norm change of those pairs' factors (`min Σ (f_ij − 1)²`) that meets the
//! constraints; every other pair keeps its gradient. `f_ij = f_ji`, so every pair force stays
//! antisymmetric (momentum exact), and the continuity and stress rates use the same gradient,
//! so the pair's work stays stored. `n_i` is the direction of i's partition sum over its
//! constrained neighbours of the other phase (the contact's normal; a particle whose
//! neighbours across the contact all sit at a free surface gets n = 0 and no correction): only that component is constrained, so a free
//! surface across it, as at the edge of a jet on rock, keeps its traction (constraining the
//! whole vector zeroed it too: the paper case's cut came out 14 mm wide instead of 6.5, with
//! energy growth 2.3e-4).
//!
//! The pairs within each phase are what keep the factors moderate: with the cross pairs alone
//! a rock particle two rows below the contact, coupled to the water only near the edge of the
//! support, had to fix its defect on a few weak pairs, and the factors ranged over
//! −0.54…2.30 (plane impact, Tait, 2000 m/s, 0.25/0.125 mm), reversing some pair forces:
//! with `interface_stress` at 2000 m/s (Mie–Grüneisen) the water clumped at 3.0 µs, and
//! clipping the factors at 0 or 0.5 let particles interpenetrate or the energy grow
//! (4.9e-3 at 100 m/s). With the same-phase pairs the measured range is 0.42…1.27 there and
//! 0.69…1.27 at 100 m/s.
//!
//! The multipliers solve `(C Cᵀ + ε) μ = −(n·D)'` by conjugate gradients, C the constraints'
//! matrix over the corrected pairs. Two details make it solvable:
//!
//! - a flat contact's constraints have the left null vector `w_i = V_i s_i` (s = +1 on fluid,
//!   −1 on solid particles, whose normals are opposite): no symmetric factors can change
//!   `Σ_i w_i n_i·D_i`. That part of the right-hand side is left out. (Projecting along `V_i`
//!   instead, the null vector of the whole-vector form, left 10–44 % of the defect's norm
//!   uncorrected; along `V_i s_i` the part left out is 0.5–2 %.);
//! - a particle that has just come within reach of the other body has a weak coupling and
//!   would take a huge μ (the run blew up at the first contact): `ε = 10⁻²` of the mean
//!   diagonal of `C Cᵀ` lets it keep part of its defect. Measured with the whole-vector form
//!   (plane impact, 0.25/0.125 mm, window peaks, linear water, 100 / 300 m/s): ε = 10⁻² water
//!   +0.75 / −0.26 %, rock −0.30 / −0.97 %, no energy growth; ε = 10⁻¹ water +3.9 / +0.4 %,
//!   rock +3.8 / +0.5 %, the energy growing 1.4 % at 100 m/s.
//!
//! Verified on the plane impact (`tests/plane_impact_oracle.rs`), where it holds the
//! contact-window peaks within 3 % from 0.25/0.125 mm. On the paper's slot jet on elastic
//! granite at 885 m/s it converges faster (rock window peak in GPa at rock spacing 0.25 /
//! 0.125 / 0.0625 / 0.03125 mm: 1.71 / 1.64 / 1.43 / 1.42 with it and the shock switch,
//! 1.36 / 1.31 / 1.33 / 1.44 with neither), but at the paper's spacing the coarse water's
//! start-up overshoot, which the interface deficit otherwise offsets, makes it the larger
//! error (docs/contact_next.md).
//!
//! Plane scenes (the r–z mirror images are not in the sums yet), either coupling (the
//! interface stress uses the same pair gradient); the constraints are solved serially, in a
//! fixed order, so results are bit-identical for any thread count.

use crate::engine::contact;
use crate::engine::kernel::Kernel;
use crate::engine::neighbours::CellGrid;
use crate::engine::particles::{Phase, Props, State};
use rayon::prelude::*;

/// The free-surface detector of Lee et al. (2008, J. Comput. Phys. 227, 8417): a particle
/// whose position divergence `∇·r = −Σ_j V_j r_ij·∇W_ij` (2 inside a 2D body) is below this
/// has a free surface within its support, and is not constrained.
pub const FREE_SURFACE_DIV_R: f64 = 1.5;

/// ε relative to the mean diagonal of `C Cᵀ`.
pub const REGULARISATION: f64 = 1e-2;
/// Conjugate-gradient stop: residual below this fraction of the right-hand side's norm.
const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 500;

/// Whether a pair of these phases crosses the contact: a fluid and a solid.
#[inline(always)]
pub fn across(a: Phase, b: Phase) -> bool {
    matches!(
        (a, b),
        (Phase::Fluid, Phase::Solid) | (Phase::Solid, Phase::Fluid)
    )
}

/// One constrained particle: its defect and its corrected pairs `(j, ∇W_ij, cross)`, `cross`
/// for a neighbour of the other phase.
struct Row {
    i: usize,
    /// The sign `s_i` of the flat contact's null vector `V_i s_i`: +1 fluid, −1 solid.
    sign: f64,
    defect: [f64; 2],
    pairs: Vec<(usize, f64, f64, bool)>,
}

/// The multipliers λ (x and y parts, 0 off the contact) and the constrained flags (1 on the
/// particles with a neighbour of the other phase and ∇·r ≥ [`FREE_SURFACE_DIV_R`]) for the
/// state `s`; `vol` is each particle's
/// volume m/ρ and `contact` the contact states the pair loop uses.
#[allow(clippy::too_many_arguments)]
pub fn multipliers(
    props: &Props,
    s: &State,
    grid: &CellGrid,
    kernel: Kernel,
    vol: &[f64],
    contact_states: &[u8],
    lx: &mut [f64],
    ly: &mut [f64],
    constrained: &mut [f64],
) {
    lx.fill(0.0);
    ly.fill(0.0);
    // The pair loop's rule: two bodies of which neither particle is in contact do not interact.
    let interacts = |i: usize, j: usize| {
        contact_states.is_empty()
            || !(contact_states[i] == contact::APART
                && contact::gated(props.phase[i], props.phase[j])
                && props.body[i] != props.body[j]
                && contact_states[j] != contact::IN_CONTACT)
    };
    // Each interacting neighbour j of i within the pair support, with x_ij and ∇W_ij.
    let for_each_pair = |i: usize, visit: &mut dyn FnMut(usize, f64, f64, f64, f64)| {
        grid.for_each_candidate(i, &s.x, &s.y, |j| {
            if j == i || !interacts(i, j) {
                return;
            }
            let dx = grid.dx(s.x[i], s.x[j]);
            let dy = s.y[i] - s.y[j];
            let r2 = dx * dx + dy * dy;
            let h = 0.5 * (props.h[i] + props.h[j]);
            let rs = Kernel::SUPPORT * h;
            if r2 >= rs * rs || r2 == 0.0 {
                return;
            }
            let f = kernel.dw_over_r(r2.sqrt(), h);
            visit(j, dx, dy, dx * f, dy * f);
        });
    };
    let near = near_other_phase(props, s, grid);
    constrained.par_iter_mut().enumerate().for_each(|(i, on)| {
        let mut cross = false;
        let mut div_r = 0.0;
        if near[i] {
            for_each_pair(i, &mut |j, dx, dy, gx, gy| {
                cross |= across(props.phase[i], props.phase[j]);
                div_r -= vol[j] * (dx * gx + dy * gy);
            });
        }
        *on = if cross && div_r >= FREE_SURFACE_DIV_R {
            1.0
        } else {
            0.0
        };
    });
    let constrained = &*constrained;
    let rows: Vec<Row> = (0..s.len())
        .into_par_iter()
        .filter(|&i| constrained[i] != 0.0)
        .map(|i| {
            let mut defect = [0.0, 0.0];
            let mut pairs = Vec::new();
            for_each_pair(i, &mut |j, _, _, gx, gy| {
                defect[0] += vol[j] * gx;
                defect[1] += vol[j] * gy;
                if constrained[j] != 0.0 {
                    pairs.push((j, gx, gy, across(props.phase[i], props.phase[j])));
                }
            });
            let sign = if props.phase[i] == Phase::Fluid {
                1.0
            } else {
                -1.0
            };
            Row {
                i,
                sign,
                defect,
                pairs,
            }
        })
        .collect();
    let m = rows.len();
    if m == 0 {
        return;
    }
    let (lambda, normals) = solve(&rows, s.len(), vol);
    for ((row, mu), nrm) in rows.iter().zip(&lambda).zip(&normals) {
        lx[row.i] = mu * nrm[0];
        ly[row.i] = mu * nrm[1];
    }
}

/// Whether each particle may have a neighbour of the other phase (fluid against solid): its
/// cell, of side the largest pair support, or one of the eight around it holds a particle of
/// the other phase. A superset of the particles that have one, found without a neighbour
/// walk, so the exact test runs only near the contact. Walls are never in it.
fn near_other_phase(props: &Props, s: &State, grid: &CellGrid) -> Vec<bool> {
    let n = s.len();
    let side = |p: Phase| match p {
        Phase::Fluid => 1u8,
        Phase::Solid => 2u8,
        _ => 0u8,
    };
    let h_max = props.h.iter().fold(0.0f64, |a, &b| a.max(b));
    let support = Kernel::SUPPORT * h_max;
    let (mut y0, mut y1, mut x0, mut x1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for i in 0..n {
        if side(props.phase[i]) != 0 {
            (y0, y1) = (y0.min(s.y[i]), y1.max(s.y[i]));
            (x0, x1) = (x0.min(s.x[i]), x1.max(s.x[i]));
        }
    }
    let all = || (0..n).map(|i| side(props.phase[i]) != 0).collect();
    if !(support > 0.0 && y1 >= y0 && x1 >= x0) {
        return all();
    }
    let ny = ((y1 - y0) / support) as usize + 1;
    // Periodic x: whole columns of the period, each at least a support wide, wrapping.
    let periodic = grid.periodic();
    let (nx, w) = match periodic {
        Some(p) => {
            let nx = ((p.length / support) as usize).max(1);
            (nx, p.length / nx as f64)
        }
        None => (((x1 - x0) / support) as usize + 1, support),
    };
    if nx.saturating_mul(ny) > 16 * n + 4096 {
        return all();
    }
    let col = |x: f64| {
        let u = match periodic {
            Some(p) => (x - p.x0).rem_euclid(p.length),
            None => x - x0,
        };
        ((u / w) as usize).min(nx - 1)
    };
    let row = |y: f64| (((y - y0) / support) as usize).min(ny - 1);
    let mut mask = vec![0u8; nx * ny];
    for i in 0..n {
        let b = side(props.phase[i]);
        if b != 0 {
            mask[row(s.y[i]) * nx + col(s.x[i])] |= b;
        }
    }
    (0..n)
        .into_par_iter()
        .map(|i| {
            let other = 3 - side(props.phase[i]);
            if other == 3 {
                return false;
            }
            let (r, c) = (row(s.y[i]), col(s.x[i]));
            for rr in r.saturating_sub(1)..=(r + 1).min(ny - 1) {
                for dc in [-1i64, 0, 1] {
                    let cc = c as i64 + dc;
                    let cc = if periodic.is_some() {
                        cc.rem_euclid(nx as i64)
                    } else if cc < 0 || cc >= nx as i64 {
                        continue;
                    } else {
                        cc
                    };
                    if mask[rr * nx + cc as usize] & other != 0 {
                        return true;
                    }
                }
            }
            false
        })
        .collect()
}

/// The multipliers μ along each constrained particle's contact normal n (the direction of its
/// partition sum over the other phase) and those normals: `(C Cᵀ + ε) μ = −(n·D)'`.
fn solve(rows: &[Row], n: usize, vol: &[f64]) -> (Vec<f64>, Vec<[f64; 2]>) {
    let m = rows.len();
    let mut slot = vec![usize::MAX; n];
    for (k, row) in rows.iter().enumerate() {
        slot[row.i] = k;
    }
    let normals: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| {
            let (mut cx, mut cy) = (0.0, 0.0);
            for &(j, gx, gy, cross) in &r.pairs {
                if cross {
                    cx += vol[j] * gx;
                    cy += vol[j] * gy;
                }
            }
            let l = cx.hypot(cy);
            if l > 0.0 {
                [cx / l, cy / l]
            } else {
                [0.0, 0.0]
            }
        })
        .collect();
    let nrm = |j: usize| match slot[j] {
        usize::MAX => [0.0, 0.0],
        q => normals[q],
    };
    // n·D of each row.
    let nd: Vec<f64> = rows
        .iter()
        .zip(&normals)
        .map(|(r, n)| n[0] * r.defect[0] + n[1] * r.defect[1])
        .collect();
    let (mut s, mut vv, mut diag) = (0.0, 0.0, 0.0);
    for (k, r) in rows.iter().enumerate() {
        let v = vol[r.i] * r.sign;
        s += v * nd[k];
        vv += v * v;
        for &(j, gx, gy, _) in &r.pairs {
            let c = vol[j] * (normals[k][0] * gx + normals[k][1] * gy);
            diag += c * c;
        }
    }
    let eps = REGULARISATION * diag / m as f64;

    let b: Vec<f64> = rows
        .iter()
        .enumerate()
        .map(|(k, r)| -(nd[k] - s * vol[r.i] * r.sign / vv))
        .collect();
    // Each row's product on its own: the same sums in the same order for any thread count.
    let apply = |mu: &[f64], out: &mut [f64]| {
        out.par_iter_mut().enumerate().for_each(|(k, out_k)| {
            let r = &rows[k];
            let (na, va) = (normals[k], vol[r.i]);
            let mut o = eps * mu[k];
            for &(j, gx, gy, _) in &r.pairs {
                let nj = nrm(j);
                let muj = match slot[j] {
                    usize::MAX => 0.0,
                    q => mu[q],
                };
                let ca = na[0] * gx + na[1] * gy;
                let t = mu[k] * vol[j] * ca - muj * va * (nj[0] * gx + nj[1] * gy);
                o += vol[j] * ca * t;
            }
            *out_k = o;
        });
    };
    let dot = |a: &[f64], c: &[f64]| -> f64 { a.iter().zip(c).map(|(x, y)| x * y).sum() };
    let mut x = vec![0.0; m];
    let mut r = b.clone();
    let mut p = r.clone();
    let mut ap = vec![0.0; m];
    let mut rr = dot(&r, &r);
    let stop = TOLERANCE * TOLERANCE * rr;
    for _ in 0..MAX_ITERATIONS {
        if rr <= stop {
            break;
        }
        apply(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap.is_nan() || pap <= 0.0 {
            break;
        }
        let alpha = rr / pap;
        for k in 0..m {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        let rr_next = dot(&r, &r);
        let beta = rr_next / rr;
        rr = rr_next;
        for k in 0..m {
            p[k] = r[k] + beta * p[k];
        }
    }
    (x, normals)
}
