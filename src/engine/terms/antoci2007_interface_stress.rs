//! Fluid–solid interface stress after Antoci, Gallati & Sibilla (2007, Comput. Struct. 85,
//! 879), paper eqs. 14–17.
//!
//! Fluid neighbours of a solid particle act as ghost solid particles. For a fluid particle b
//! the solid stress is extrapolated to its position by a Shepard sum over its solid
//! neighbours c (eq. 14): `σ'_b = Σ_c V_c σ_c W_bc / Σ_c V_c W_bc`. The ghost stress reflects
//! the normal components about the fluid's own stress and keeps the shear (eqs. 15–16):
//! `σ̃_b^αα = 2(−p_b) − σ'_b^αα`, `σ̃_b^αβ = σ'_b^αβ` (α ≠ β), so the mean of solid and ghost
//! normal stress equals the fluid's at the interface. The solid particle a then feels (eq. 17)
//!
//! `Dv_a/Dt += Σ_b m_b (σ_a + σ̃_b)/(ρ_a ρ_b)·∇_a W_ab`.
//!
//! The densities are written `ρ_a ρ_b` (the paper writes `σ_a/ρ_a² + σ̃_b/ρ_b²`, which
//! weights the ghost by the water's density although it stands for solid material; both
//! agree for equal densities). The fluid particle b receives the opposite pair force
//! (`m_a m_b` times the same bracket), which the paper leaves unstated: this keeps
//! Newton's third law and exact momentum conservation.

use super::{Col, Contrib, Derived, Lanes, Pair, PairTerm};
use crate::engine::kernel::Kernel;
use crate::engine::neighbours::CellGrid;
use crate::engine::particles::{Phase, Props, State};
use rayon::prelude::*;

#[derive(Debug, Clone)]
pub struct InterfaceStress;

impl PairTerm for InterfaceStress {
    fn name(&self) -> &'static str {
        "antoci2007_interface_stress"
    }
    #[inline(always)]
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>) {
        let k = p.mj / (p.of_i(Col::Rho) * p.of_j(Col::Rho));
        // (solid a, fluid b) whichever way round the pair is.
        let (txx, tyy, txy) = if p.phase_i() == Phase::Solid {
            (
                p.of_i(Col::SigmaXx) + p.of_j(Col::Gxx),
                p.of_i(Col::SigmaYy) + p.of_j(Col::Gyy),
                p.of_i(Col::SigmaXy) + p.of_j(Col::Gxy),
            )
        } else {
            (
                p.of_j(Col::SigmaXx) + p.of_i(Col::Gxx),
                p.of_j(Col::SigmaYy) + p.of_i(Col::Gyy),
                p.of_j(Col::SigmaXy) + p.of_i(Col::Gxy),
            )
        };
        c.ax = c.ax + k * (txx * p.gx + txy * p.gy);
        c.ay = c.ay + k * (txy * p.gx + tyy * p.gy);
    }
}

/// The ghost stress σ̃ of every fluid particle (eqs. 14–16, see the module docs) into
/// `d.gxx, d.gyy, d.gxy`, from the solids within its kernel support (`grid` built for `s`).
pub fn ghost_stresses(props: &Props, s: &State, grid: &CellGrid, kernel: Kernel, d: &mut Derived) {
    let (sxx, syy, sxy, p, vol) = (&d.sigma_xx, &d.sigma_yy, &d.sigma_xy, &d.p, &d.vol);
    let ghosts: Vec<(f64, f64, f64)> = (0..s.len())
        .into_par_iter()
        .map(|b| {
            if props.phase[b] != Phase::Fluid {
                return (0.0, 0.0, 0.0);
            }
            let (mut nxx, mut nyy, mut nxy, mut den) = (0.0, 0.0, 0.0, 0.0);
            grid.for_each_candidate(b, &s.x, &s.y, |c| {
                if props.phase[c] != Phase::Solid {
                    return;
                }
                let dx = grid.dx(s.x[b], s.x[c]);
                let dy = s.y[b] - s.y[c];
                let r2 = dx * dx + dy * dy;
                let h = 0.5 * (props.h[b] + props.h[c]);
                let rs = Kernel::SUPPORT * h;
                if r2 >= rs * rs {
                    return;
                }
                // The cell's volume (planar in r–z, as the pair terms count it).
                let wv = kernel.w(r2.sqrt(), h) * vol[c];
                nxx += wv * sxx[c];
                nyy += wv * syy[c];
                nxy += wv * sxy[c];
                den += wv;
            });
            if den > 0.0 {
                (-2.0 * p[b] - nxx / den, -2.0 * p[b] - nyy / den, nxy / den)
            } else {
                (-p[b], -p[b], 0.0)
            }
        })
        .collect();
    for (b, g) in ghosts.into_iter().enumerate() {
        d.gxx[b] = g.0;
        d.gyy[b] = g.1;
        d.gxy[b] = g.2;
    }
}
