//! Physics terms, one type each (in the spirit of PySPH's equations). Pair terms act on a
//! particle i from a neighbour j and accumulate into i's [`Acc`]; the
//! [`Scheme`](super::scheme::Scheme) decides which terms act between which phases.

pub mod antoci2007_interface_stress;
pub mod continuity;
pub mod cullen2010_viscosity_switch;
pub mod gray2001_artificial_stress;
pub mod hooke_jaumann;
pub mod lysmer1969_absorbing;
pub mod molteni2009_density_diffusion;
pub mod momentum;
pub mod monaghan1992_viscosity;
pub mod partition_correction;
pub mod velocity_gradient;

use super::kernel::Kernel;
use super::lanes::choose;
pub use super::lanes::{Lanes, Mask};
use super::particles::{Phase, Props, State};

/// Per-particle values derived from the state before the pair loop.
#[derive(Debug, Clone, Default)]
pub struct Derived {
    /// Pressure [Pa] (after damage: a failed particle carries no tension).
    pub p: Vec<f64>,
    /// Sound speed [m/s].
    pub c: Vec<f64>,
    /// In-plane total Cauchy stress σ = −p I + (1 − D) S, tension positive [Pa] (the state's
    /// `sxx, syy, sxy` are the deviatoric S).
    pub sigma_xx: Vec<f64>,
    pub sigma_yy: Vec<f64>,
    pub sigma_xy: Vec<f64>,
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
    /// σ/ρ² (the stress divergence within one material).
    pub txx: Vec<f64>,
    pub tyy: Vec<f64>,
    pub txy: Vec<f64>,
    pub vol: Vec<f64>,
    /// Axisymmetric scenes only (empty in plane ones): the planar mass `m/(2π r)` of each
    /// particle, ρ times its cell's area in the r–z plane, which the pair terms use in place
    /// of m, so that their sums are derivatives in that plane (Petschek & Libersky 1993; see
    /// [`crate::engine::scheme::Scheme::with_geometry`]); `vol` is then the cell's area.
    pub pair_mass: Vec<f64>,
    /// Ring-mass r–z pairs only (else empty): `1/r̃` of each particle, r̃ its kernel-smoothed
    /// radius ([`crate::engine::kernel::Kernel::smoothed_radius`]).
    pub inv_r_tilde: Vec<f64>,
    /// Ring-mass r–z pairs only: `f1 = r/r̃` of each particle (1 from 2h off the axis).
    pub f1: Vec<f64>,
    /// `1/h` and, with artificial stress, `1/W(Δp, h)` of the particle's own spacing.
    pub inv_h: Vec<f64>,
    pub inv_w_dp: Vec<f64>,
    /// With the viscosity's shock switch: each particle's α
    /// ([`crate::engine::terms::cullen2010_viscosity_switch`]); zeros and unread without it.
    pub alpha: Vec<f64>,
    /// With the partition correction: each particle's multipliers λ
    /// ([`crate::engine::terms::partition_correction`]); zeros and unread without it.
    pub lambda_x: Vec<f64>,
    pub lambda_y: Vec<f64>,
    /// With the partition correction: 1 on the constrained particles (a neighbour of the other
    /// phase and no free surface within the support, ∇·r ≥ 1.5), 0 elsewhere; a pair is
    /// corrected where both are constrained.
    pub constrained: Vec<f64>,
}

impl Derived {
    pub fn resize(&mut self, n: usize) {
        for v in [
            &mut self.p,
            &mut self.c,
            &mut self.sigma_xx,
            &mut self.sigma_yy,
            &mut self.sigma_xy,
            &mut self.rxx,
            &mut self.ryy,
            &mut self.rxy,
            &mut self.gxx,
            &mut self.gyy,
            &mut self.gxy,
            &mut self.keep,
            &mut self.inv_rho2,
            &mut self.txx,
            &mut self.tyy,
            &mut self.txy,
            &mut self.vol,
            &mut self.inv_h,
            &mut self.inv_w_dp,
            &mut self.alpha,
            &mut self.lambda_x,
            &mut self.lambda_y,
            &mut self.constrained,
        ] {
            super::particles::resize_zeroed(v, n, 0.0);
        }
    }
}

/// `v[k]` without a bounds check, for the pair loop's per-particle reads (the bounds checks
/// cost 12 % of the pair loop: 25 per pair, measured on the rings and the paper case).
///
/// # Safety
/// `k < v.len()`.
#[inline(always)]
pub(crate) unsafe fn at<T: Copy>(v: &[T], k: usize) -> T {
    debug_assert!(k < v.len());
    // SAFETY: k < v.len() by the caller's contract.
    unsafe { *v.get_unchecked(k) }
}

/// A per-particle `f64` array the pair terms read through a [`Pair`] (by name, so that no
/// term can hand the unchecked reads an array of another length).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Col {
    /// Density ρ [kg/m³].
    Rho,
    /// Smoothing length h [m].
    H,
    /// Initial particle spacing Δp [m].
    Spacing,
    /// Pressure p [Pa].
    P,
    /// Sound speed c [m/s].
    C,
    /// Total in-plane Cauchy stress σ [Pa].
    SigmaXx,
    SigmaYy,
    SigmaXy,
    /// Artificial stress R [Pa m⁶/kg²].
    Rxx,
    Ryy,
    Rxy,
    /// Interface ghost stress σ̃ [Pa].
    Gxx,
    Gyy,
    Gxy,
    /// σ/ρ² [Pa m⁶/kg²].
    Txx,
    Tyy,
    Txy,
    /// Volume m/ρ [m²].
    Vol,
    /// `1/W(Δp, h)` of the particle's own spacing.
    InvWDp,
    /// The particle's viscosity coefficient α (with the shock switch).
    Alpha,
    /// The partition correction's multipliers λ (x, y parts).
    LambdaX,
    LambdaY,
    /// 1 on the partition correction's constrained particles, else 0.
    Constrained,
}

impl Col {
    /// An xy component: it changes sign in the mirror image across x = 0.
    #[inline(always)]
    pub const fn is_shear(self) -> bool {
        matches!(self, Col::SigmaXy | Col::Rxy | Col::Gxy | Col::Txy)
    }
}

/// Read-only view of everything a pair term may need; every per-particle array in it holds
/// exactly [`Fields::len`] values (checked once, when the view is made).
pub struct Fields<'a> {
    s: &'a State,
    props: &'a Props,
    d: &'a Derived,
    /// The masses the pair terms use: `props.mass`, or `d.pair_mass` where it is filled.
    mass: &'a [f64],
    kernel: Kernel,
    n: usize,
    /// r–z with ring-mass symmetric pairs: the pair terms carry `q = r_j/r̃_i` on i's part.
    ring: bool,
}

impl<'a> Fields<'a> {
    /// The view, after checking that every per-particle array the pair loop reads unchecked
    /// holds exactly `props.len()` values (what makes those reads sound).
    pub fn checked(s: &'a State, props: &'a Props, d: &'a Derived, kernel: Kernel) -> Self {
        let n = props.len();
        let lens = [
            s.x.len(),
            s.y.len(),
            s.vx.len(),
            s.vy.len(),
            s.rho.len(),
            props.mass.len(),
            props.h.len(),
            props.spacing.len(),
            props.phase.len(),
            props.material.len(),
            d.p.len(),
            d.c.len(),
            d.sigma_xx.len(),
            d.sigma_yy.len(),
            d.sigma_xy.len(),
            d.rxx.len(),
            d.ryy.len(),
            d.rxy.len(),
            d.gxx.len(),
            d.gyy.len(),
            d.gxy.len(),
            d.inv_rho2.len(),
            d.txx.len(),
            d.tyy.len(),
            d.txy.len(),
            d.vol.len(),
            d.inv_h.len(),
            d.inv_w_dp.len(),
            d.alpha.len(),
            d.lambda_x.len(),
            d.lambda_y.len(),
            d.constrained.len(),
        ];
        assert!(
            lens.iter().all(|&l| l == n),
            "per-particle arrays of unequal length: {lens:?} for {n} particles"
        );
        assert!(
            d.inv_r_tilde.is_empty()
                || (d.inv_r_tilde.len() == n && d.f1.len() == n && d.pair_mass.len() == n),
            "smoothed radii of another particle count"
        );
        let mass = if d.pair_mass.is_empty() {
            &props.mass
        } else {
            assert_eq!(
                d.pair_mass.len(),
                n,
                "planar masses of another particle count"
            );
            &d.pair_mass
        };
        Fields {
            s,
            props,
            d,
            mass,
            kernel,
            n,
            ring: !d.inv_r_tilde.is_empty(),
        }
    }

    /// The particle count: the length of every array in the view.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.n
    }

    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    #[inline(always)]
    pub fn state(&self) -> &'a State {
        self.s
    }

    #[inline(always)]
    pub fn props(&self) -> &'a Props {
        self.props
    }

    #[inline(always)]
    pub fn derived(&self) -> &'a Derived {
        self.d
    }

    #[inline(always)]
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The array `c` (of [`Fields::len`] values).
    #[inline(always)]
    pub fn col(&self, c: Col) -> &'a [f64] {
        let (s, p, d) = (self.s, self.props, self.d);
        match c {
            Col::Rho => &s.rho,
            Col::H => &p.h,
            Col::Spacing => &p.spacing,
            Col::P => &d.p,
            Col::C => &d.c,
            Col::SigmaXx => &d.sigma_xx,
            Col::SigmaYy => &d.sigma_yy,
            Col::SigmaXy => &d.sigma_xy,
            Col::Rxx => &d.rxx,
            Col::Ryy => &d.ryy,
            Col::Rxy => &d.rxy,
            Col::Gxx => &d.gxx,
            Col::Gyy => &d.gyy,
            Col::Gxy => &d.gxy,
            Col::Txx => &d.txx,
            Col::Tyy => &d.tyy,
            Col::Txy => &d.txy,
            Col::Vol => &d.vol,
            Col::InvWDp => &d.inv_w_dp,
            Col::Alpha => &d.alpha,
            Col::LambdaX => &d.lambda_x,
            Col::LambdaY => &d.lambda_y,
            Col::Constrained => &d.constrained,
        }
    }
}

/// Geometry of interacting pairs (i, j): one pair, or one per lane of `L`, all of the same i;
/// computed once ([`Pair::new`]) and shared by all terms, which read per-particle values of i
/// and j through it ([`Pair::of_i`], [`Pair::of_j`]).
#[derive(Clone, Copy)]
pub struct Pair<'f, L: Lanes> {
    f: &'f Fields<'f>,
    i: usize,
    j: L::Idx,
    /// `x_i − x_j` (minimum image).
    pub dx: L,
    pub dy: L,
    pub r: L,
    /// Pair-averaged smoothing length `(h_i + h_j)/2` and its inverse.
    pub h: L,
    pub inv_h: L,
    /// `∇_i W_ij`.
    pub gx: L,
    pub gy: L,
    /// `v_i − v_j`.
    pub vx: L,
    pub vy: L,
    /// Mass and smoothing length of j (read once for all terms).
    pub mj: L,
    pub hj: L,
    /// Whether j is of i's material.
    pub same_material: L::Mask,
    /// `r_j/r̃_i` in ring-mass r–z, else 1: the factor of i's part of a pair bracket.
    pub q: L,
    /// `f1_j = r_j/r̃_j` in ring-mass r–z, else 1: the factor of j's part.
    pub fj: L,
    /// Ring-mass r–z pairs (a copy of the view's flag, for the terms' branches).
    ring: bool,

    /// The neighbours are the mirror images of the j across the axis x = 0 (axisymmetric
    /// scenes): at (−x_j, y_j), with vx, and every xy component, of the opposite sign.
    mirror: bool,
}

impl<'f, L: Lanes> Pair<'f, L> {
    /// The pairs of particle `i` with the neighbours `j` (one per lane) at separation
    /// `(dx, dy) = x_i − x_j`: `h = (h_i + h_j)/2`, `r = √(dx² + dy²)` (r² as the distance
    /// test computed it), `∇_i W_ij = (∂W/∂r)/r · (dx, dy)`, `v_i − v_j`, `m_j`, `h_j`. With
    /// `mirror`, j stands for its image across x = 0 and `(dx, dy)` is the separation from it.
    ///
    /// # Safety
    /// `i < f.len()`, and every lane's index in `j` is below `f.len()`.
    #[inline(always)]
    pub unsafe fn new(
        f: &'f Fields<'f>,
        i: usize,
        j: L::Idx,
        dx: L,
        dy: L,
        same_material: L::Mask,
        mirror: bool,
    ) -> Self {
        let (s, props, d) = (f.s, f.props, f.d);
        // SAFETY: i and every index of j are below f.len(), the arrays' length.
        let (hi, hj, inv_hi) = unsafe {
            (
                L::splat(at(&props.h, i)),
                L::gather(&props.h, j),
                at(&d.inv_h, i),
            )
        };
        let h = L::splat(0.5) * (hi + hj);
        let inv_h = choose!(L, hi.eq(hj), L::splat(inv_hi), L::splat(1.0) / h);
        let r = (dx * dx + dy * dy).sqrt();
        let g = f.kernel.dw_over_r_lanes(r, inv_h);
        Pair {
            f,
            i,
            j,
            dx,
            dy,
            r,
            h,
            inv_h,
            gx: g * dx,
            gy: g * dy,
            // SAFETY: as above.
            vx: unsafe {
                if mirror {
                    L::splat(at(&s.vx, i)) + L::gather(&s.vx, j)
                } else {
                    L::splat(at(&s.vx, i)) - L::gather(&s.vx, j)
                }
            },
            // SAFETY: as above.
            vy: unsafe { L::splat(at(&s.vy, i)) - L::gather(&s.vy, j) },
            // SAFETY: as above (`f.mass` holds f.len() values, checked in `Fields::checked`).
            mj: unsafe { L::gather(f.mass, j) },
            hj,
            same_material,
            q: if f.ring {
                // SAFETY: as above; `inv_r_tilde` holds f.len() values where `ring`
                // (`Fields::checked`).
                unsafe { L::gather(&s.x, j) * L::splat(at(&d.inv_r_tilde, i)) }
            } else {
                L::splat(1.0)
            },
            ring: f.ring,
            fj: if f.ring {
                // SAFETY: as above; `f1` holds f.len() values where `ring` (`Fields::checked`).
                unsafe { L::gather(&d.f1, j) }
            } else {
                L::splat(1.0)
            },
            mirror,
        }
    }

    /// A per-particle value of i, in every lane.
    #[inline(always)]
    pub fn of_i(&self, c: Col) -> L {
        // SAFETY: i < f.len() (Pair::new's contract), the length of every column.
        L::splat(unsafe { at(self.f.col(c), self.i) })
    }

    /// A per-particle value of each lane's j.
    #[inline(always)]
    pub fn of_j(&self, c: Col) -> L {
        // SAFETY: every index of j is below f.len() (Pair::new's contract), the length of
        // every column.
        let v = unsafe { L::gather(self.f.col(c), self.j) };
        if self.mirror && c.is_shear() {
            -v
        } else {
            v
        }
    }

    /// Ring-mass symmetric r–z pairs.
    #[inline(always)]
    pub fn ring(&self) -> bool {
        self.ring
    }

    /// The pair bracket `X_i + X_j` of a per-particle column, or with ring-mass r–z pairs
    /// `q X_i + f1_j X_j` (their weights `1/(2π r̃)` relative to j's planar mass).
    #[inline(always)]
    pub fn bracket(&self, c: Col) -> L {
        if self.ring {
            self.q * self.of_i(c) + self.fj * self.of_j(c)
        } else {
            self.of_i(c) + self.of_j(c)
        }
    }

    /// The partition correction of a pair whose i is constrained: its gradient times
    /// `f_ij = 1 + (λ_i V_j − λ_j V_i)·∇W_ij` in the lanes whose j is constrained too, unchanged
    /// in the others ([`crate::engine::terms::partition_correction`]).
    #[inline(always)]
    pub fn correct_partition(&mut self) {
        let (vi, vj) = (self.of_i(Col::Vol), self.of_j(Col::Vol));
        let f = L::splat(1.0)
            + (self.of_i(Col::LambdaX) * vj - self.of_j(Col::LambdaX) * vi) * self.gx
            + (self.of_i(Col::LambdaY) * vj - self.of_j(Col::LambdaY) * vi) * self.gy;
        let free = self.of_j(Col::Constrained).eq(L::splat(0.0));
        let f = L::select(free, L::splat(1.0), f);
        self.gx = self.gx * f;
        self.gy = self.gy * f;
    }

    /// `f1_i = r_i/r̃_i` in every lane (ring-mass pairs only; 1 otherwise).
    #[inline(always)]
    pub fn f1_i(&self) -> L {
        if self.ring {
            // SAFETY: i < f.len() (Pair::new's contract), the length of `f1` where `ring`.
            L::splat(unsafe { at(&self.f.d.f1, self.i) })
        } else {
            L::splat(1.0)
        }
    }

    /// The phase of i.
    #[inline(always)]
    pub fn phase_i(&self) -> Phase {
        // SAFETY: i < f.len() (Pair::new's contract) = props.phase.len().
        unsafe { at(&self.f.props.phase, self.i) }
    }

    /// The material index of i.
    #[inline(always)]
    pub fn material_i(&self) -> u16 {
        // SAFETY: i < f.len() (Pair::new's contract) = props.material.len().
        unsafe { at(&self.f.props.material, self.i) }
    }

    /// The kernel of the scheme.
    #[inline(always)]
    pub fn kernel(&self) -> Kernel {
        self.f.kernel
    }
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
    /// The part of (ax, ay) that wall neighbours gave (already in ax, ay; summed beside them
    /// for the impulse the fixed walls exchange with the bodies).
    pub wall: [f64; 2],
    /// Ring-mass r–z: the radial pair sum of a unit isotropic tension less the kernel's
    /// partition defect, `Σ_j μ_j [(q − f1_i)/ρ_i² + (f1_j − f1_i)/ρ_j²] ∂W/∂r` (planar
    /// masses μ; across materials `(q + f1_j − 2 f1_i)/(ρ_i ρ_j)`): Γ_i/ρ_i of the hoop terms.
    pub hoop: f64,
}

impl Acc {
    /// Add another sum of pairs of the same particle (its mirror pairs, in r–z).
    pub fn add(&mut self, o: &Acc) {
        self.drho += o.drho;
        self.ax += o.ax;
        self.ay += o.ay;
        self.heat += o.heat;
        for (a, b) in self.l.iter_mut().zip(&o.l) {
            *a += b;
        }
        self.wall[0] += o.wall[0];
        self.wall[1] += o.wall[1];
        self.hoop += o.hoop;
    }
}

/// What the terms give particle i from one pair (per lane): the terms add into it, and the
/// pair loop adds it to i's [`Acc`] pair by pair in neighbour order, in the scalar and the
/// vector path alike.
#[derive(Clone, Copy)]
pub struct Contrib<L: Lanes> {
    pub drho: L,
    pub ax: L,
    pub ay: L,
    pub heat: L,
    pub l: [L; 4],
    pub hoop: L,
}

impl<L: Lanes> Contrib<L> {
    /// All −0, the additive identity (`−0 + x = x` for every x, so the first term's value is
    /// taken as it is; a component no term writes adds nothing).
    #[inline(always)]
    pub fn empty() -> Self {
        let z = L::splat(-0.0);
        Contrib {
            drho: z,
            ax: z,
            ay: z,
            heat: z,
            l: [z; 4],
            hoop: z,
        }
    }

    /// Add the first `n` lanes to `acc`, lane by lane; the hoop factor only with `ring`
    /// (ring-mass pairs are the only ones that write it).
    #[inline(always)]
    pub fn add_to(&self, acc: &mut Acc, n: usize, ring: bool) {
        for k in 0..n {
            acc.drho += self.drho.lane(k);
            acc.ax += self.ax.lane(k);
            acc.ay += self.ay.lane(k);
            acc.heat += self.heat.lane(k);
            if ring {
                acc.hoop += self.hoop.lane(k);
            }
            for (a, c) in acc.l.iter_mut().zip(&self.l) {
                *a += c.lane(k);
            }
        }
    }
}

/// A term acting on particle i from neighbour j.
pub trait PairTerm: Send + Sync {
    fn name(&self) -> &'static str;
    /// Add this term's part of the pair's rates to `c`, per lane.
    fn eval<L: Lanes>(&self, p: &Pair<L>, c: &mut Contrib<L>)
    where
        Self: Sized;
}

/// The pair terms the scheme assembles per phase combination (names for the run record; the
/// pair loop evaluates them through [`TermSet`], statically dispatched and inlined).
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
}

/// The terms of one (phase of i, phase of j) combination as fields in one fixed order
/// (continuity, stress divergence, interface stress, viscosity, velocity gradient, artificial
/// stress, density diffusion: every list the scheme assembles is in this order), evaluated as
/// straight-line code so the accumulator stays in registers across the terms.
#[derive(Debug, Clone, Default)]
pub struct TermSet {
    continuity: Option<continuity::Continuity>,
    stress: Option<momentum::StressDivergence>,
    interface: Option<antoci2007_interface_stress::InterfaceStress>,
    viscosity: Option<monaghan1992_viscosity::MonaghanViscosity>,
    velocity_gradient: Option<velocity_gradient::VelocityGradient>,
    artificial_stress: Option<gray2001_artificial_stress::ArtificialStress>,
    density_diffusion: Option<molteni2009_density_diffusion::DensityDiffusion>,
    empty: bool,
}

impl TermSet {
    /// From an assembled list; panics if the list is not in the fixed order (a scheme bug).
    pub fn from_terms(terms: &[Term]) -> TermSet {
        let rank = |t: &Term| match t {
            Term::Continuity(_) => 0,
            Term::StressDivergence(_) => 1,
            Term::InterfaceStress(_) => 2,
            Term::Viscosity(_) => 3,
            Term::VelocityGradient(_) => 4,
            Term::ArtificialStress(_) => 5,
            Term::DensityDiffusion(_) => 6,
        };
        assert!(
            terms.windows(2).all(|w| rank(&w[0]) < rank(&w[1])),
            "pair terms out of the fixed evaluation order"
        );
        let mut set = TermSet {
            empty: terms.is_empty(),
            ..Default::default()
        };
        for t in terms {
            match t.clone() {
                Term::Continuity(t) => set.continuity = Some(t),
                Term::StressDivergence(t) => set.stress = Some(t),
                Term::InterfaceStress(t) => set.interface = Some(t),
                Term::Viscosity(t) => set.viscosity = Some(t),
                Term::VelocityGradient(t) => set.velocity_gradient = Some(t),
                Term::ArtificialStress(t) => set.artificial_stress = Some(t),
                Term::DensityDiffusion(t) => set.density_diffusion = Some(t),
            }
        }
        set
    }

    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    #[inline(always)]
    pub fn eval<L: Lanes>(&self, p: &Pair<L>, acc: &mut Contrib<L>) {
        if let Some(t) = &self.continuity {
            t.eval(p, acc);
        }
        if let Some(t) = &self.stress {
            t.eval(p, acc);
        }
        if let Some(t) = &self.interface {
            t.eval(p, acc);
        }
        if let Some(t) = &self.viscosity {
            t.eval(p, acc);
        }
        if let Some(t) = &self.velocity_gradient {
            t.eval(p, acc);
        }
        if let Some(t) = &self.artificial_stress {
            t.eval(p, acc);
        }
        if let Some(t) = &self.density_diffusion {
            t.eval(p, acc);
        }
    }
}
