//! Physics terms, one type each (in the spirit of PySPH's equations). Pair terms act on a
//! particle i from a neighbour j and accumulate into i's [`Acc`]; the
//! [`Scheme`](super::scheme::Scheme) decides which terms act between which phases.

pub mod antoci2007_interface_stress;
pub mod continuity;
pub mod gray2001_artificial_stress;
pub mod hooke_jaumann;
pub mod molteni2009_density_diffusion;
pub mod momentum;
pub mod monaghan1992_viscosity;
pub mod velocity_gradient;

use super::kernel::Kernel;
use super::particles::{Props, State};

/// Per-particle values derived from the state before the pair loop.
#[derive(Debug, Clone, Default)]
pub struct Derived {
    /// Pressure [Pa] (after damage: a failed particle carries no tension).
    pub p: Vec<f64>,
    /// Sound speed [m/s].
    pub c: Vec<f64>,
    /// In-plane Cauchy stress σ = −p I + (1 − D) S, tension positive [Pa].
    pub sxx: Vec<f64>,
    pub syy: Vec<f64>,
    pub sxy: Vec<f64>,
    /// Artificial stress R (Gray et al. 2001) [Pa m⁶/kg²], solids only.
    pub rxx: Vec<f64>,
    pub ryy: Vec<f64>,
    pub rxy: Vec<f64>,
    /// Interface ghost stress σ̃ of fluid particles (Antoci et al. 2007), when used.
    pub gxx: Vec<f64>,
    pub gyy: Vec<f64>,
    pub gxy: Vec<f64>,
    /// Damage factor 1 − D that multiplies the deviatoric stress.
    pub keep: Vec<f64>,
    /// `1/ρ²` and the particle volume `m/ρ`, so pair terms need no division for them.
    pub inv_rho2: Vec<f64>,
    pub vol: Vec<f64>,
    /// `1/h` and, with artificial stress, `1/W(Δp, h)` of the particle's own spacing.
    pub inv_h: Vec<f64>,
    pub inv_w_dp: Vec<f64>,
}

impl Derived {
    pub fn resize(&mut self, n: usize) {
        for v in [
            &mut self.p,
            &mut self.c,
            &mut self.sxx,
            &mut self.syy,
            &mut self.sxy,
            &mut self.rxx,
            &mut self.ryy,
            &mut self.rxy,
            &mut self.gxx,
            &mut self.gyy,
            &mut self.gxy,
            &mut self.keep,
            &mut self.inv_rho2,
            &mut self.vol,
            &mut self.inv_h,
            &mut self.inv_w_dp,
        ] {
            v.resize(n, 0.0);
        }
    }
}

/// Read-only view of everything a pair term may need.
pub struct Fields<'a> {
    pub s: &'a State,
    pub props: &'a Props,
    pub d: &'a Derived,
    pub kernel: Kernel,
}

/// Geometry of one interacting pair (i, j), computed once and shared by all terms.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    pub i: usize,
    pub j: usize,
    /// `x_i − x_j` (minimum image).
    pub dx: f64,
    pub dy: f64,
    pub r: f64,
    /// Pair-averaged smoothing length `(h_i + h_j)/2` and its inverse.
    pub h: f64,
    pub inv_h: f64,
    /// `∇_i W_ij`.
    pub gx: f64,
    pub gy: f64,
    /// `v_i − v_j`.
    pub vx: f64,
    pub vy: f64,
}

/// Accumulated rates of particle i from its pairs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Acc {
    pub drho: f64,
    pub ax: f64,
    pub ay: f64,
    /// Viscous heating [W/kg].
    pub heat: f64,
    /// Velocity gradient ∂v_α/∂x_β: [xx, xy, yx, yy] (xy = ∂vx/∂y).
    pub l: [f64; 4],
}

/// A term acting on particle i from neighbour j.
pub trait PairTerm: Send + Sync {
    fn name(&self) -> &'static str;
    fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc);
}

/// The pair terms, for static dispatch: the scheme's tables hold these, so each term's `eval`
/// is inlined into the pair loop instead of called through a vtable.
#[derive(Debug, Clone)]
pub enum Term {
    Continuity(continuity::Continuity),
    StressDivergence(momentum::StressDivergence),
    Viscosity(monaghan1992_viscosity::MonaghanViscosity),
    VelocityGradient(velocity_gradient::VelocityGradient),
    ArtificialStress(gray2001_artificial_stress::ArtificialStress),
    InterfaceStress(antoci2007_interface_stress::InterfaceStress),
    DensityDiffusion(molteni2009_density_diffusion::DensityDiffusion),
}

impl Term {
    fn term(&self) -> &dyn PairTerm {
        match self {
            Term::Continuity(t) => t,
            Term::StressDivergence(t) => t,
            Term::Viscosity(t) => t,
            Term::VelocityGradient(t) => t,
            Term::ArtificialStress(t) => t,
            Term::InterfaceStress(t) => t,
            Term::DensityDiffusion(t) => t,
        }
    }

    pub fn name(&self) -> &'static str {
        self.term().name()
    }

    #[inline(always)]
    pub fn eval(&self, f: &Fields, p: &Pair, acc: &mut Acc) {
        match self {
            Term::Continuity(t) => t.eval(f, p, acc),
            Term::StressDivergence(t) => t.eval(f, p, acc),
            Term::Viscosity(t) => t.eval(f, p, acc),
            Term::VelocityGradient(t) => t.eval(f, p, acc),
            Term::ArtificialStress(t) => t.eval(f, p, acc),
            Term::InterfaceStress(t) => t.eval(f, p, acc),
            Term::DensityDiffusion(t) => t.eval(f, p, acc),
        }
    }
}
