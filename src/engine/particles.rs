//! Particle storage in structure-of-arrays form.

/// What a particle is, which decides the terms acting on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Weakly compressible fluid: pressure only.
    Fluid = 0,
    /// Hypoelastic solid: pressure plus deviatoric stress, may fail.
    Solid = 1,
    /// Fixed dynamic boundary particle (Crespo et al. 2007): density evolves, never moves.
    Wall = 2,
}

impl Phase {
    pub const COUNT: usize = 3;
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The integrated state of all particles (what the predictor–corrector advances).
#[derive(Debug, Clone, Default)]
pub struct State {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub rho: Vec<f64>,
    /// Specific internal energy [J/kg] (fluids; drives Mie–Grüneisen pressure).
    pub e: Vec<f64>,
    /// Deviatoric stress components, plane strain (S_zz kept, so the trace is zero in 3D).
    pub sxx: Vec<f64>,
    pub sxy: Vec<f64>,
    pub syy: Vec<f64>,
    pub szz: Vec<f64>,
}

impl State {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Constant per-particle properties.
#[derive(Debug, Clone, Default)]
pub struct Props {
    pub mass: Vec<f64>,
    /// Smoothing length h = h_factor · Δx.
    pub h: Vec<f64>,
    /// Initial lattice spacing Δx.
    pub spacing: Vec<f64>,
    pub phase: Vec<Phase>,
    /// Index into the scene's material table.
    pub material: Vec<u16>,
    /// Index into the scene's body table (walls included).
    pub body: Vec<u16>,
    /// Initial position (reference configuration, used for damage geometry).
    pub x0: Vec<f64>,
    pub y0: Vec<f64>,
}

impl Props {
    pub fn len(&self) -> usize {
        self.mass.len()
    }
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }
}

/// Everything about the particles: constant properties, state, and damage (which only grows
/// and is updated between steps, not integrated).
#[derive(Debug, Clone, Default)]
pub struct Particles {
    pub props: Props,
    pub state: State,
    /// Scalar damage D in [0, 1]; D = 1 is a failed particle.
    pub damage: Vec<f64>,
    /// The damage models' per-particle history values, `stride` per particle (the largest
    /// [`crate::engine::damage::DamageModel::history_len`] of the scene's models; empty when
    /// no model keeps any). Allocated and used by [`crate::engine::scheme::Scheme::damage_step`].
    pub damage_history: Vec<f64>,
    /// With the viscosity's shock switch: each particle's α, updated between steps
    /// ([`crate::engine::terms::cullen2010_viscosity_switch`]); empty without it.
    pub visc_alpha: Vec<f64>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.props.len()
    }
    pub fn is_empty(&self) -> bool {
        self.props.is_empty()
    }

    /// Append one particle at rest density with zero stress.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        x: f64,
        y: f64,
        v: [f64; 2],
        rho0: f64,
        spacing: f64,
        h: f64,
        phase: Phase,
        material: u16,
        body: u16,
    ) {
        let p = &mut self.props;
        p.mass.push(rho0 * spacing * spacing);
        p.h.push(h);
        p.spacing.push(spacing);
        p.phase.push(phase);
        p.material.push(material);
        p.body.push(body);
        p.x0.push(x);
        p.y0.push(y);
        let s = &mut self.state;
        s.x.push(x);
        s.y.push(y);
        s.vx.push(v[0]);
        s.vy.push(v[1]);
        s.rho.push(rho0);
        s.e.push(0.0);
        s.sxx.push(0.0);
        s.sxy.push(0.0);
        s.syy.push(0.0);
        s.szz.push(0.0);
        self.damage.push(0.0);
    }
}

/// Resize `v` to `n` values of `zero`. A new vector of a value with all bits zero comes zeroed
/// from the allocator (untouched pages), so its memory is first touched, and the kernel's page
/// clearing done, by whichever (parallel) loop writes it first rather than here on one thread.
pub(crate) fn resize_zeroed<T: Clone>(v: &mut Vec<T>, n: usize, zero: T) {
    if v.is_empty() {
        *v = vec![zero; n];
    } else {
        v.resize(n, zero);
    }
}
