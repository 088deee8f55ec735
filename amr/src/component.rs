//! What the framework needs to know about each component of a state vector.

/// How a component is carried from a coarse level to a fine one. The framework uses it
/// when it fills fine cells from coarse data (refinement and coarse-fine ghost cells).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Conservative linear reconstruction, MC-limited with one factor per axis and cell
    /// shared by the components of the same `group` (see [`crate::interpolate`]): the
    /// components of one material's state share a group, so a contact limits all of
    /// them alike, while a jump in another material's state does not flatten their
    /// slopes.
    ConservativeLinear { group: usize },
    /// Linear reconstruction with the central-difference slopes, unlimited: for smooth
    /// fields whose kinks are not jumps, such as a level set (a limiter would flatten
    /// its slope at every extremum of the distance). Still conservative.
    UnlimitedLinear,
    /// Piecewise constant: every fine cell takes the coarse value.
    PiecewiseConstant,
}

/// How refluxing corrects a component in the coarse cells beside a finer level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reflux {
    /// Not at all: a value the module sets pointwise after each stage (a rate, a flag).
    None,
    /// A conservation law: by the difference of the fine and the coarse flux.
    Conserved,
    /// A scalar phi advected in quasi-conservative form, d phi/dt = -div(u phi) + phi div u
    /// (Johnsen & Colonius, J. Comput. Phys. 219, 2006): its face-flux slot holds
    /// u_face phi and slot `face_velocity` (beyond the components, see
    /// [`crate::physics::PhysicsModule::face_slots`]) the normal face velocity u_face; the
    /// correction is the flux difference minus phi times the face-velocity difference.
    Advected { face_velocity: usize },
}

/// Name and transfer rules of one state component.
#[derive(Clone, Debug, PartialEq)]
pub struct ComponentInfo {
    pub name: String,
    pub reflux: Reflux,
    pub interpolation: Interpolation,
    /// Sign the component takes in a mirror image across a wall normal to each axis:
    /// -1 for the vector component along that axis (normal momentum), +1 otherwise.
    pub reflect_parity: [f64; 3],
    /// For [`Interpolation::ConservativeLinear`]: differences between neighbouring
    /// coarse cells no larger than this are noise to the shared limiter. Where both
    /// one-sided differences of this component are within it, the component imposes no
    /// limit on its group (default 0: every extremum limits). A module sets a tiny
    /// fraction of the component's physical scale, so that round-off or acoustic noise
    /// in a resting material (a momentum of either sign) does not flatten the slopes of
    /// its whole group, the temperature's among them.
    pub limiter_noise: f64,
}

impl ComponentInfo {
    /// A conserved scalar (density, energy): even under every reflection.
    pub fn conserved_scalar(name: &str) -> Self {
        ComponentInfo {
            name: name.to_string(),
            reflux: Reflux::Conserved,
            interpolation: Interpolation::ConservativeLinear { group: 0 },
            reflect_parity: [1.0; 3],
            limiter_noise: 0.0,
        }
    }

    /// The `axis` component of a conserved vector (momentum): odd across walls normal to it.
    pub fn conserved_vector_component(name: &str, axis: usize) -> Self {
        let mut parity = [1.0; 3];
        parity[axis] = -1.0;
        ComponentInfo {
            reflect_parity: parity,
            ..Self::conserved_scalar(name)
        }
    }

    /// A value the module sets pointwise after each stage, not refluxed.
    pub fn pointwise_scalar(name: &str) -> Self {
        ComponentInfo {
            reflux: Reflux::None,
            ..Self::conserved_scalar(name)
        }
    }

    /// A scalar advected in quasi-conservative form (material parameters) whose face
    /// velocity the module writes to face-flux slot `face_velocity`.
    pub fn advected_scalar(name: &str, face_velocity: usize) -> Self {
        ComponentInfo {
            reflux: Reflux::Advected { face_velocity },
            ..Self::conserved_scalar(name)
        }
    }
}
