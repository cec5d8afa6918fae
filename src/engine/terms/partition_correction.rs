//! Partition correction of the fluid–solid pair gradients (`numerics.partition_correction`):
//! symmetric factors on the gradients of the pairs between a fluid and a solid particle that
//! make the kernel's partition of unity hold for their stress, `Σ_j V_j ∇̃W_ij = 0`, on every
//! particle with neighbours across the contact.
//!
//! Why: where water and rock of different spacings meet, a pair kernel of the mean smoothing
//! length leaves the sums `D_i = Σ_j V_j ∇W_ij` of the particles within a support of the
//! contact away from 0, so a uniform stress pushes them (the symmetric forms' self-term
//! `2σ_i D_i/ρ_i`), and the stress settles to a layer that is wrong by O(1) within a support:
//! at water/rock 0.25/0.125 mm the top rock rows read 0.51 and 0.87 of the contact pressure.
//! No single pair smoothing length can zero both sides (docs/contact_next.md). A free surface's
//! `D_i` is physics (its traction) and is not touched: only particles with neighbours of the
//! other phase are constrained.
//!
//! How: the gradient of a fluid–solid pair becomes `∇̃W_ij = f_ij ∇W_ij` with
//!
//! `f_ij = 1 + (λ_i V_j − λ_j V_i)·∇W_ij`,
//!
//! the least-norm change of the pairs' factors (`min Σ (f_ij − 1)²`) that meets the
//! constraints: `f_ij = f_ji`, so every pair force stays antisymmetric (momentum exact), and
//! the fluid's continuity uses the same gradient, so the pair's pressure work stays stored.
//! The multipliers λ_i (a vector per constrained particle) solve `(C Cᵀ + ε) λ = −D'` by
//! conjugate gradients, `C` the constraints' matrix over the cross pairs. Two details make
//! it solvable:
//!
//! - antisymmetric factors cannot change `Σ_i V_i D_i` over the constrained set (its left
//!   null vector is `V_i`), so that part of D is left (`D' = D − V (Σ V D)/(Σ V²)`, which in
//!   a continuum vanishes: the set's two faces cancel);
//! - a particle that has just come within reach of the other body has a weak coupling and
//!   would take a huge λ: `ε = 10⁻²` of the mean diagonal of `C Cᵀ` lets such a particle keep
//!   part of its defect. Measured (plane impact, 0.25/0.125 mm, window peaks, linear water,
//!   100 / 300 m/s): ε = 0 diverges at the first contact, ε = 10⁻² gives water +0.75 / −0.26 %,
//!   rock −0.30 / −0.97 % with no energy growth, ε = 10⁻¹ +3.9 / +0.4 % and +3.8 / +0.5 % with
//!   the energy growing 1.4 % at 100 m/s.
//!
//! Plane scenes only (the r–z mirror images are not in the sums yet); the constraints are
//! solved serially, in a fixed order, so results are bit-identical for any thread count.

use crate::engine::contact;
use crate::engine::kernel::Kernel;
use crate::engine::neighbours::CellGrid;
use crate::engine::particles::{Phase, Props, State};
use rayon::prelude::*;

/// ε relative to the mean diagonal of `C Cᵀ`.
pub const REGULARISATION: f64 = 1e-2;
/// Conjugate-gradient stop: residual below this fraction of the right-hand side's norm.
const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 500;

/// Whether a pair of these phases is corrected: a fluid and a solid.
#[inline(always)]
pub fn corrected(a: Phase, b: Phase) -> bool {
    matches!(
        (a, b),
        (Phase::Fluid, Phase::Solid) | (Phase::Solid, Phase::Fluid)
    )
}

/// One constrained particle: its defect and its cross pairs `(j, ∇W_ij)`.
struct Row {
    i: usize,
    defect: [f64; 2],
    pairs: Vec<(usize, f64, f64)>,
}

/// The multipliers λ (x and y parts, 0 off the contact) for the state `s`; `vol` is each
/// particle's volume m/ρ and `contact` the contact states the pair loop uses.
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
    let rows: Vec<Row> = (0..s.len())
        .into_par_iter()
        .filter_map(|i| {
            if props.phase[i] == Phase::Wall {
                return None;
            }
            let mut defect = [0.0, 0.0];
            let mut pairs = Vec::new();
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
                let (gx, gy) = (dx * f, dy * f);
                defect[0] += vol[j] * gx;
                defect[1] += vol[j] * gy;
                if corrected(props.phase[i], props.phase[j]) {
                    pairs.push((j, gx, gy));
                }
            });
            (!pairs.is_empty()).then_some(Row { i, defect, pairs })
        })
        .collect();
    let m = rows.len();
    if m == 0 {
        return;
    }
    let mut slot = vec![usize::MAX; s.len()];
    for (k, row) in rows.iter().enumerate() {
        slot[row.i] = k;
    }
    let (mut sx, mut sy, mut vv, mut diag) = (0.0, 0.0, 0.0, 0.0);
    for row in &rows {
        let v = vol[row.i];
        sx += v * row.defect[0];
        sy += v * row.defect[1];
        vv += v * v;
        for &(j, gx, gy) in &row.pairs {
            diag += vol[j] * vol[j] * (gx * gx + gy * gy);
        }
    }
    let eps = REGULARISATION * diag / (2.0 * m as f64);
    let b: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| {
            let v = vol[r.i] / vv;
            [-(r.defect[0] - sx * v), -(r.defect[1] - sy * v)]
        })
        .collect();
    // (C Cᵀ + ε) λ: row a gets Σ_j V_j ∇W_aj [V_j ∇W_aj·λ_a − V_a ∇W_aj·λ_j] + ε λ_a.
    let apply = |lam: &[[f64; 2]], out: &mut [[f64; 2]]| {
        for (k, row) in rows.iter().enumerate() {
            let (la, va) = (lam[k], vol[row.i]);
            let mut o = [eps * la[0], eps * la[1]];
            for &(j, gx, gy) in &row.pairs {
                let lj = match slot[j] {
                    usize::MAX => [0.0, 0.0],
                    q => lam[q],
                };
                let t = vol[j] * (gx * la[0] + gy * la[1]) - va * (gx * lj[0] + gy * lj[1]);
                o[0] += vol[j] * gx * t;
                o[1] += vol[j] * gy * t;
            }
            out[k] = o;
        }
    };
    let dot = |a: &[[f64; 2]], c: &[[f64; 2]]| -> f64 {
        a.iter()
            .zip(c)
            .map(|(x, y)| x[0] * y[0] + x[1] * y[1])
            .sum()
    };
    let mut x = vec![[0.0; 2]; m];
    let mut r = b.clone();
    let mut p = r.clone();
    let mut ap = vec![[0.0; 2]; m];
    let mut rr = dot(&r, &r);
    let stop = TOLERANCE * TOLERANCE * rr;
    for _ in 0..MAX_ITERATIONS {
        if rr <= stop {
            break;
        }
        apply(&p, &mut ap);
        let pap = dot(&p, &ap);
        // Stop on a zero or non-finite curvature (nothing left to reduce, or a NaN state).
        if pap.is_nan() || pap <= 0.0 {
            break;
        }
        let alpha = rr / pap;
        for k in 0..m {
            for c in 0..2 {
                x[k][c] += alpha * p[k][c];
                r[k][c] -= alpha * ap[k][c];
            }
        }
        let rr_next = dot(&r, &r);
        let beta = rr_next / rr;
        rr = rr_next;
        for k in 0..m {
            for c in 0..2 {
                p[k][c] = r[k][c] + beta * p[k][c];
            }
        }
    }
    for (row, l) in rows.iter().zip(&x) {
        lx[row.i] = l[0];
        ly[row.i] = l[1];
    }
}
