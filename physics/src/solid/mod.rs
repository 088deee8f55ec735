//! Elastoplastic solid dynamics of one material (Eulerian, hypo-elastic, J2 plasticity).
//!
//! The equations are those of the flyer-impact paper's SI 1: mass, momentum and total
//! energy with the deviatoric stress (eqs. S1.1-S1.3; the reaction heat and heat
//! conduction optionally, see [`reaction`] and [`conduction`]), the deviatoric stress
//! in conservative form with the Jaumann terms (eq. S1.4), and the plastic and elastic
//! athermal energies (eqs. S1.9-S1.10) that, with the EOS's cold energy, give the
//! temperature of eq. S1.5. In conservative form
//!
//! ```text
//! d(rho)/dt     + div(rho u)                      = 0
//! d(rho u)/dt   + div(rho u u + p I - S)          = 0
//! d(rho E)/dt   + div((rho E + p) u - S u)        = 0
//! d(rho S)/dt   + div(rho S u)                    = rho (Omega S - S Omega) + 2 rho G D^d
//! d(rho eps)/dt + div(rho eps u)                  = 0            (+ plastic return)
//! d(rho e_pl)/dt + div(rho e_pl u)                = 0            (+ (1 - beta) S_vM d eps)
//! d(rho e_el)/dt + div(rho e_el u)                = S : D^d      (- S_vM d eps)
//! ```
//!
//! Space: finite volumes, dimension by dimension, WENO-Z on characteristic variables
//! ([`sweep`]) and an HLLC solver that carries the deviatoric stress ([`hllc`]). The
//! stress sources use the face velocities of the Riemann solutions: their dominant
//! part `2 rho0 G0 D^d` as fluxes (so refluxing keeps coarse-fine faces consistent),
//! the rest with cell-centred velocity gradients ([`sources`]). Time: the framework's
//! SSP-RK3; after every stage the plastic corrector of the paper's two-step split
//! (elastic predictor, then radial return onto the yield surface, melting to an
//! inviscid liquid) runs through [`amr::physics::PhysicsModule::correct_state`]
//! ([`plasticity`]). EOS, shear modulus, yield stress, melt rule and temperature all
//! come from the material library ([`crate::materials`]).
//!
//! Boundaries: `Reflecting` is a rigid free-slip wall (normal velocity and shear
//! stresses odd, normal stresses even); a moving piston is such a wall in the piston's
//! frame.
//!
//! State components ([`layout`]): `density`, the momenta, `total_energy`, the stored
//! `rho_dev_stress_*` components, `rho_plastic_strain`, `rho_plastic_energy`,
//! `rho_elastic_energy`, and, not transported, the `plastic_strain_rate` of the last
//! correction and the M-JC localization latch `localized`; with reaction
//! ([`SolidOptions::reaction`]) Tarver's four species partial densities `rho_Y_*`
//! after them.
//!
//! Reaction ([`reaction`]): the species are advected in conservative form by the
//! sweeps (their fluxes the mass flux times the upwind mass fractions) and react in
//! the module's [`PhysicsModule::split_step`], once per step of a level after the RK
//! stages and their plastic corrections (Lie splitting, the order of eqs.
//! S1.11-S1.12: the flow step gives `e*` and `T*`, the chemistry then raises `T` and
//! `e` at constant density and velocity). `total_energy` holds kinetic and internal
//! energy only; the chemical energy is `sum_j h_j rho Y_j` with Tarver's species
//! enthalpies, and their sum is what the split conserves.

pub mod conduction;
pub mod fields;
pub mod hllc;
pub mod layout;
mod operator;
pub mod plasticity;
pub mod reaction;
pub mod sources;
pub mod state;
pub mod sweep;

use crate::materials::eos::Eos;
use crate::materials::strength::{Melt, Strength, YieldModel};
use crate::materials::Material;
use amr::component::{ComponentInfo, Interpolation};
use amr::patch::Patch;
use amr::physics::{BadCell, FaceFluxes, PatchGeometry, PhysicsModule};
use hllc::FaceState;
use layout::{stress_pairs, Layout, NSLOT, P, RHO, SPECIES};
use ndarray::Array4;
pub use reaction::ReactionOptions;
use state::CellState;

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// The solid-dynamics module for one material.
#[derive(Clone, Debug)]
pub struct Solid {
    layout: Layout,
    material: Material,
    components: Vec<ComponentInfo>,
    /// Whether the plastic corrector needs the temperature (a melt rule or a
    /// temperature-dependent yield stress); otherwise it skips computing it.
    thermal_strength: bool,
    /// `K0 = rho0 G(p0)` of the ambient state: the part of `rho G` whose stress source
    /// is written as fluxes (see [`sweep`]).
    reference_stiffness: f64,
    /// The chemistry, when the module reacts.
    reaction: Option<reaction::Chemistry>,
    /// Whether heat conducts ([`conduction`]).
    conduction: bool,
}

/// What a solid module includes beyond its material's mechanics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolidOptions {
    /// Tarver's chemistry (the material must have `reaction` kinetics); `None`: inert,
    /// no species in the state.
    pub reaction: Option<ReactionOptions>,
    /// Heat conduction `chi lap T` with the material's conductivity ([`conduction`]).
    pub conduction: bool,
}

impl Solid {
    /// An inert module for `dim` dimensions of `material` (a validated material).
    pub fn new(dim: usize, material: Material) -> Self {
        Self::with_options(dim, material, SolidOptions::default())
    }

    /// A module for `dim` dimensions of `material` (a validated material) with
    /// `options`. Panics if reaction is asked of a material without kinetics (the
    /// deck's validation refuses that first).
    pub fn with_options(dim: usize, material: Material, options: SolidOptions) -> Self {
        assert!((1..=3).contains(&dim));
        let reaction = options.reaction.map(|o| {
            let kinetics = material
                .reaction
                .clone()
                .expect("a reacting solid's material has reaction kinetics");
            reaction::Chemistry::new(kinetics, o)
        });
        let layout = Layout::with_species(dim, if reaction.is_some() { SPECIES.len() } else { 0 });
        let mut components = vec![ComponentInfo::conserved_scalar("density")];
        for (d, axis) in AXIS_NAMES.iter().enumerate().take(dim) {
            components.push(ComponentInfo::conserved_vector_component(
                &format!("{axis}_momentum"),
                d,
            ));
        }
        components.push(ComponentInfo::conserved_scalar("total_energy"));
        for &(i, j) in stress_pairs(dim) {
            // S_ij changes sign in a mirror across a wall normal to i or to j, unless
            // i = j: shear stresses are odd, normal stresses even.
            let mut info =
                ComponentInfo::conserved_scalar(&format!("rho_dev_stress_{}{}", AXIS_NAMES[i], AXIS_NAMES[j]));
            if i != j {
                info.reflect_parity[i] = -1.0;
                info.reflect_parity[j] = -1.0;
            }
            components.push(info);
        }
        for name in ["rho_plastic_strain", "rho_plastic_energy", "rho_elastic_energy"] {
            components.push(ComponentInfo::conserved_scalar(name));
        }
        components.push(ComponentInfo::pointwise_scalar("plastic_strain_rate"));
        // 0 or 1; piecewise constant so that refinement copies the latch, never blends it.
        components.push(ComponentInfo {
            interpolation: Interpolation::PiecewiseConstant,
            ..ComponentInfo::pointwise_scalar("localized")
        });
        for name in SPECIES.iter().take(layout.nspecies) {
            components.push(ComponentInfo::conserved_scalar(&format!("rho_Y_{name}")));
        }
        debug_assert_eq!(components.len(), layout.ncomp);
        let eos = &material.eos;
        let rho0 = eos.reference_density();
        let p0 = eos.pressure(rho0, eos.reference_energy());
        set_limiter_noise(
            &mut components,
            &layout,
            rho0,
            eos.sound_speed(rho0, eos.reference_energy()),
        );
        let thermal_strength = material.strength.as_ref().is_some_and(|s| {
            s.melt != Melt::Never
                || matches!(
                    s.yield_model,
                    YieldModel::JohnsonCook(_) | YieldModel::ModifiedJohnsonCook(_)
                )
        });
        let reference_stiffness = rho0 * material.strength.as_ref().map_or(0.0, |s| s.shear_modulus_at(p0));
        Solid {
            layout,
            material,
            components,
            thermal_strength,
            reference_stiffness,
            reaction,
            conduction: options.conduction,
        }
    }

    /// Whether heat conducts ([`conduction`]).
    pub fn conducts(&self) -> bool {
        self.conduction
    }

    /// The chemistry, when the module reacts.
    pub fn chemistry(&self) -> Option<&reaction::Chemistry> {
        self.reaction.as_ref()
    }

    /// The state's layout (component indices).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn dim(&self) -> usize {
        self.layout.dim
    }

    pub fn material(&self) -> &Material {
        &self.material
    }

    fn strength(&self) -> Option<&Strength> {
        self.material.strength.as_ref()
    }

    /// The conserved state of a stress-free, undeformed-history cell at density `rho`,
    /// velocity `velocity` and pressure `p` (unreacted: all HMX, `Y_hmx = 1`, when
    /// the module reacts).
    pub fn conserved(&self, rho: f64, velocity: [f64; 3], p: f64) -> Vec<f64> {
        self.conserved_at_energy(rho, velocity, self.material.eos.energy(rho, p))
    }

    /// [`Solid::conserved`] at temperature `temperature` instead of a pressure (the
    /// caloric EOS, [`Material::energy_at_temperature`], with no athermal elastic or
    /// plastic energy).
    pub fn conserved_at_temperature(&self, rho: f64, velocity: [f64; 3], temperature: f64) -> Vec<f64> {
        self.conserved_at_energy(
            rho,
            velocity,
            self.material.energy_at_temperature(rho, temperature, 0.0),
        )
    }

    /// The conserved state at specific internal energy `e`.
    fn conserved_at_energy(&self, rho: f64, velocity: [f64; 3], e: f64) -> Vec<f64> {
        let l = &self.layout;
        let mut u = vec![0.0; l.ncomp];
        u[0] = rho;
        let mut ke = 0.0;
        for d in 0..l.dim {
            u[1 + d] = rho * velocity[d];
            ke += 0.5 * rho * velocity[d] * velocity[d];
        }
        u[l.energy] = rho * e + ke;
        if l.nspecies > 0 {
            u[l.species] = rho;
        }
        u
    }

    /// Pressure at density `rho` and specific internal energy `e`.
    pub fn pressure(&self, rho: f64, e: f64) -> f64 {
        self.material.eos.pressure(rho, e)
    }

    /// Shear modulus at pressure `p` (zero for a material without strength).
    pub fn shear_modulus(&self, p: f64) -> f64 {
        self.strength().map_or(0.0, |s| s.shear_modulus_at(p))
    }

    /// `(c_L^2, G)`: squared longitudinal sound speed `c^2 + 4 G / (3 rho)` and shear
    /// modulus of a state at `(rho, e)` with pressure `p` (given, so that only the
    /// EOS's derivatives are evaluated: `c^2 = (dp/drho)_e + p / rho^2 (dp/de)_rho`).
    #[inline]
    pub fn longitudinal_sound_speed_sq(&self, rho: f64, e: f64, p: f64) -> (f64, f64) {
        let g = self.shear_modulus(p);
        let (dp_drho, dp_de) = self.material.eos.pressure_derivatives(rho, e);
        (dp_drho + p / (rho * rho) * dp_de + (4.0 / 3.0) * g / rho, g)
    }

    /// Temperature of a cell (eq. S1.5 with the athermal energy of eq. S1.6).
    pub fn temperature(&self, c: &CellState) -> f64 {
        self.material
            .temperature(c.rho, c.e, c.plastic_energy + c.elastic_energy)
    }

    /// A reconstructed rotated primitive state completed by the EOS, if it is one the
    /// Riemann solver can take (positive density and squared longitudinal sound speed).
    fn face_state(&self, w: [f64; NSLOT]) -> Option<FaceState> {
        let (rho, p) = (w[RHO], w[P]);
        if rho.is_nan() || rho <= 0.0 {
            return None;
        }
        let e = self.material.eos.energy(rho, p);
        let (cl2, g) = self.longitudinal_sound_speed_sq(rho, e, p);
        (cl2 > 0.0 && e.is_finite()).then(|| FaceState {
            w,
            e,
            cl: cl2.sqrt(),
            g,
        })
    }
}

/// Limiter noise of the solid's conserved components: [`LIMITER_NOISE`] of each one's
/// scale at the reference state (density `rho0`, sound speed `c0`): `rho0` for the
/// partial densities, `rho0 c0` for momentum, `rho0 c0^2` for energies and `rho0^2
/// c0^2` for the stored `rho S_ij`. Acoustic and round-off motion of a resting solid
/// (momentum of either sign) then leaves the group's slopes to the components that
/// vary, the energy of a hot spot among them, so that a conducting hot spot's
/// coarse-fine ghost cells are prolonged linearly, not piecewise constant.
fn set_limiter_noise(components: &mut [ComponentInfo], layout: &Layout, rho0: f64, c0: f64) {
    let energy = rho0 * c0 * c0;
    let mut scale = vec![0.0; layout.ncomp];
    scale[0] = rho0;
    scale[1..=layout.dim].fill(rho0 * c0);
    scale[layout.energy] = energy;
    scale[layout.stress..layout.stress + layout.nstress].fill(rho0 * energy);
    scale[layout.plastic_strain] = rho0;
    scale[layout.plastic_energy] = energy;
    scale[layout.elastic_energy] = energy;
    scale[layout.species..layout.species + layout.nspecies].fill(rho0);
    for (info, s) in components.iter_mut().zip(scale) {
        info.limiter_noise = LIMITER_NOISE * s;
    }
}

/// The fraction of a component's reference scale below which its variation between
/// neighbouring coarse cells is noise to the prolongation limiter: a velocity of 1e-6
/// of the sound speed (mm/s in a metal), a temperature difference of 1e-6 c0^2 / Cv
/// (0.03 K in aluminium).
const LIMITER_NOISE: f64 = 1e-6;

impl PhysicsModule for Solid {
    fn components(&self) -> &[ComponentInfo] {
        &self.components
    }

    fn ghost_width(&self) -> i64 {
        sweep::GHOST as i64
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, _t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        match self.layout.dim {
            1 => operator::rhs::<0>(self, state, geom, rhs, fluxes),
            2 => operator::rhs::<1>(self, state, geom, rhs, fluxes),
            _ => operator::rhs::<2>(self, state, geom, rhs, fluxes),
        }
    }

    fn correct_state(&self, state: &mut Patch, _geom: &PatchGeometry, dt: f64) {
        plasticity::correct(self, state, dt);
    }

    /// The chemistry over the step, after its RK stages (see [`reaction`]).
    fn split_step(&self, state: &mut Patch, _geom: &PatchGeometry, _t: f64, dt: f64) -> Result<(), BadCell> {
        match &self.reaction {
            Some(chemistry) => chemistry.split_step(self, state, dt),
            None => Ok(()),
        }
    }

    /// Refluxing corrects the conserved stress and energies of the coarse cells beside
    /// a finer level after the last stage's return: those cells are returned again.
    fn after_reflux(
        &self,
        state: &mut Patch,
        _geom: &PatchGeometry,
        cells: &[amr::IntVect],
        dt: f64,
    ) -> Result<(), BadCell> {
        plasticity::correct_refluxed(self, state, cells, dt);
        Ok(())
    }

    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        fields::max_dt(self, state, geom)
    }

    fn diffusion_rhs(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        _t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        if self.conduction {
            conduction::rhs(self, state, geom, rhs, fluxes);
        } else {
            rhs.fill(0.0);
        }
    }

    fn diffusion_max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        if self.conduction {
            conduction::max_dt(self, state, geom)
        } else {
            f64::INFINITY
        }
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        fields::check_state(self, state)
    }

    fn plot_fields(&self) -> Vec<String> {
        fields::plot_fields(self)
    }

    fn derive_plot_fields(&self, state: &Patch, region: &amr::IndexBox, out: &mut Array4<f64>) {
        fields::derive_plot_fields(self, state, region, out);
    }

    fn criteria(&self) -> Vec<&'static str> {
        fields::CRITERIA.to_vec()
    }

    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        fields::tag(self, name, threshold, state, geom)
    }
}
