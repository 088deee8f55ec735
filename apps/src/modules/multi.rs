//! Several materials with sharp interfaces (`physics::multi`) in the program:
//!
//! ```text
//! physics: MultiMaterial(materials: [
//!     (name: "air", model: Gas(gamma: 1.4)),
//!     (name: "water", model: Gas(gamma: 4.4, p_inf: 6e8)),
//!     (name: "flyer", model: Solid(material: "aluminum")),
//! ])
//! ```
//!
//! A solid names a material of the library (a file, or inline); states name the
//! material by the deck's `name`. Materials in the deck's order (the `material` plot field numbers them so). A
//! `Regions` initial condition places them: each material is where the regions of its
//! states paint it (later regions on top, the background where none does), its level
//! set the signed distance to that set.
//!
//! Comparisons are written `!(x > 0.0)` on purpose: they also refuse NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::solid::{pressure_at_temperature, validate_solid_state, SolidDeck};
use super::{primitive, Converter, Module, ModuleDeck, VOID};
use crate::deck::{MaterialEntry, PhaseDeck, PhysicsDeck, StateDeck, TimedState};
use crate::problems::InitialState;
use crate::shapes::Shape;
use crate::validate::{refuse, Refusal};
use amr::boundary::BoundaryCondition;
use amr::physics::PhysicsModule;
use physics::euler::eos::StiffenedGas;
use physics::euler::Primitive;
use physics::materials::Material;
use physics::multi::phase::{GasPhase, Phase, SolidPhase};
use physics::multi::MultiMaterial;
use std::sync::Arc;

/// What a level set holds where its material fills the whole domain or none of it:
/// farther than any interface could be.
const FAR: f64 = 1e30;

/// The deck's `MultiMaterial` section.
pub struct MultiDeck<'a> {
    pub materials: &'a [MaterialEntry],
    pub void_pressure: f64,
}

impl MultiDeck<'_> {
    fn index(&self, name: &str) -> Option<usize> {
        self.materials.iter().position(|m| m.name == name)
    }
}

/// A solid entry as the `Solid` module's section, so that both validate and build alike.
fn solid_deck(model: &PhaseDeck) -> Option<SolidDeck<'_>> {
    match model {
        PhaseDeck::Solid {
            material,
            reaction,
            specific_heat,
            conduction,
        } => Some(SolidDeck {
            material,
            reaction,
            specific_heat,
            conduction: *conduction,
        }),
        PhaseDeck::Gas { .. } => None,
    }
}

/// A refusal of the `Solid` module's section, moved to entry `n`'s model.
fn of_entry(refusal: Refusal, n: usize) -> Refusal {
    let field = refusal.field.strip_prefix("physics.").unwrap_or(&refusal.field);
    Refusal {
        field: format!("physics.materials.{n}.model.{field}"),
        reason: refusal.reason,
    }
}

impl ModuleDeck for MultiDeck<'_> {
    /// Each solid's material file replaced by the material it holds; the error names
    /// the entry and the file's problem.
    fn loaded(&self) -> Result<Option<PhysicsDeck>, Refusal> {
        let mut materials = self.materials.to_vec();
        let mut changed = false;
        for (n, entry) in materials.iter_mut().enumerate() {
            if let Some(loaded) = solid_deck(&entry.model)
                .map(|d| d.loaded())
                .transpose()
                .map_err(|r| of_entry(r, n))?
                .flatten()
            {
                let PhysicsDeck::Solid {
                    material,
                    reaction,
                    specific_heat,
                    conduction,
                } = loaded
                else {
                    unreachable!("a solid section loads as one")
                };
                entry.model = PhaseDeck::Solid {
                    material,
                    reaction,
                    specific_heat,
                    conduction,
                };
                changed = true;
            }
        }
        Ok(changed.then_some(PhysicsDeck::MultiMaterial {
            materials,
            void_pressure: self.void_pressure,
        }))
    }

    fn validate(&self) -> Result<(), Refusal> {
        if self.materials.is_empty() {
            return refuse("physics.materials", "lists no material");
        }
        for (n, m) in self.materials.iter().enumerate() {
            let field = format!("physics.materials.{n}");
            if m.name.is_empty() || m.name == "void" || m.name.contains(['.', ' ']) {
                return refuse(
                    format!("{field}.name"),
                    "must be a non-empty word other than `void`, without dots or spaces",
                );
            }
            if self.materials[..n].iter().any(|o| o.name == m.name) {
                return refuse(format!("{field}.name"), format!("`{}` is listed twice", m.name));
            }
            match &m.model {
                &PhaseDeck::Gas { gamma, p_inf } => {
                    super::euler::validate_gas(&StiffenedGas { gamma, p_inf }, &format!("{field}.model"))?
                }
                model @ PhaseDeck::Solid { .. } => {
                    let deck = solid_deck(model).expect("a solid entry");
                    deck.validate().map_err(|r| of_entry(r, n))?
                }
            }
        }
        if !self.void_pressure.is_finite() {
            return refuse("physics.void_pressure", "must be a finite number");
        }
        Ok(())
    }

    fn validate_state(&self, s: &StateDeck, field: &str) -> Result<(), Refusal> {
        let Some(m) = self.index(&s.material) else {
            let known: Vec<&str> = self.materials.iter().map(|m| m.name.as_str()).collect();
            return refuse(
                format!("{field}.material"),
                format!("`{}` is not among physics.materials {known:?}", s.material),
            );
        };
        match &self.materials[m].model {
            &PhaseDeck::Gas { gamma, p_inf } => {
                super::euler::validate_gas_state(&StiffenedGas { gamma, p_inf }, s, field)
            }
            model @ PhaseDeck::Solid { .. } => {
                let material = solid_deck(model).expect("a solid entry").material()?;
                validate_solid_state(&material, s, field)
            }
        }
    }

    fn material_names(&self) -> Option<Vec<String>> {
        Some(self.materials.iter().map(|m| m.name.clone()).collect())
    }

    /// A region or background of `void`: no material, every level set positive there.
    fn has_void(&self) -> bool {
        true
    }

    /// Not yet: an inflow face would need the level sets continued into its ghost
    /// cells, not set.
    fn has_inflow(&self) -> bool {
        false
    }

    fn build(&self, dim: usize) -> Box<dyn Module> {
        let phases: Vec<Arc<dyn Phase>> = self
            .materials
            .iter()
            .map(|m| match &m.model {
                &PhaseDeck::Gas { gamma, p_inf } => {
                    Arc::new(GasPhase::new(&m.name, StiffenedGas { gamma, p_inf }, dim)) as Arc<dyn Phase>
                }
                model @ PhaseDeck::Solid { .. } => {
                    let solid = solid_deck(model).expect("a solid entry").solid(dim);
                    Arc::new(SolidPhase::new(&m.name, solid)) as Arc<dyn Phase>
                }
            })
            .collect();
        Box::new(MultiModule {
            multi: MultiMaterial::new(dim, phases, self.void_pressure),
            names: self.materials.iter().map(|m| m.name.clone()).collect(),
            solids: self
                .materials
                .iter()
                .map(|m| solid_deck(&m.model).map(|d| d.material().expect("validated: loaded")))
                .collect(),
        })
    }
}

/// The module with the names of its materials, by which states name them, and the
/// library material of each solid (for states given by temperature).
struct MultiModule {
    multi: MultiMaterial,
    names: Vec<String>,
    solids: Vec<Option<Material>>,
}

impl MultiModule {
    fn index(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .expect("validated material name")
    }
}

/// Every material's conserved state of the primitive states `w[m]`, then the level
/// sets `distance`: the state vector of a cell.
fn assemble(phases: &[Arc<dyn Phase>], w: &[Primitive], distance: &[f64]) -> Vec<f64> {
    let mut u = Vec::new();
    for (phase, w) in phases.iter().zip(w) {
        let mut own = vec![0.0; phase.solver().components().len()];
        phase.initial(w, &mut own);
        u.extend(own);
    }
    u.extend_from_slice(distance);
    u
}

impl Module for MultiModule {
    fn module(&self) -> &dyn PhysicsModule {
        &self.multi
    }

    /// The whole domain of one material; the other materials hold the same primitive
    /// state, unused: their level sets put them out of reach.
    fn converter(&self, material: &str) -> Converter {
        let m = self.index(material);
        let phases = self.multi.phases().to_vec();
        Arc::new(move |w| {
            let distance: Vec<f64> = (0..phases.len()).map(|k| if k == m { -FAR } else { FAR }).collect();
            assemble(&phases, &vec![*w; phases.len()], &distance)
        })
    }

    fn pressure_at_temperature(&self, material: &str, rho: f64, temperature: f64) -> Option<f64> {
        self.solids[self.index(material)]
            .as_ref()
            .map(|m| pressure_at_temperature(m, rho, temperature))
    }

    /// Each material's state is moved as the single-material modules move theirs; the
    /// level sets are mirrored (the wall is no interface).
    fn moving_wall(&self, wall: super::WallVelocity) -> Option<BoundaryCondition> {
        let firsts = (0..self.names.len()).map(|m| self.multi.offset(m)).collect();
        Some(super::piston_of_blocks(self.multi.dim(), wall, firsts))
    }

    fn inflow(&self, _points: &[TimedState]) -> BoundaryCondition {
        unreachable!("validated: a multi-material deck has no inflow face")
    }

    fn paint_regions(&self, background: &StateDeck, regions: &[(Shape, StateDeck)]) -> Option<InitialState> {
        // Each region's material, or `None` for void, and its primitive state.
        let placed = |s: &StateDeck| (s.material != VOID).then(|| (self.index(&s.material), primitive(self, s)));
        let regions: Vec<(Shape, Option<(usize, Primitive)>)> = regions
            .iter()
            .map(|(shape, state)| (shape.clone(), placed(state)))
            .collect();
        let background = placed(background);
        // Where a material is not painted, it holds the state of its last region (the
        // background's if it has none): a physical state for its ghost values to start
        // from. A material no state names takes the first state given.
        let any = background
            .or_else(|| regions.iter().find_map(|r| r.1))
            .map(|(_, w)| w)
            .expect("validated: some state names a material");
        let elsewhere: Vec<Primitive> = (0..self.names.len())
            .map(|m| {
                let of_m = |r: &Option<(usize, Primitive)>| r.filter(|(k, _)| *k == m).map(|(_, w)| w);
                regions
                    .iter()
                    .rev()
                    .find_map(|r| of_m(&r.1))
                    .or_else(|| of_m(&background))
                    .unwrap_or(any)
            })
            .collect();
        let painter = Painter {
            phases: self.multi.phases().to_vec(),
            regions,
            background,
            elsewhere,
        };
        Some(Arc::new(move |x| painter.at(x)))
    }
}

/// The initial state of a `Regions` deck: which material paints each point, and every
/// material's signed distance.
struct Painter {
    phases: Vec<Arc<dyn Phase>>,
    regions: Vec<(Shape, Option<(usize, Primitive)>)>,
    /// The background's material and state (`None`: void).
    background: Option<(usize, Primitive)>,
    elsewhere: Vec<Primitive>,
}

impl Painter {
    fn at(&self, x: [f64; 3]) -> Vec<f64> {
        let nm = self.phases.len();
        let d: Vec<f64> = self.regions.iter().map(|r| r.0.signed_distance(x)).collect();
        // The part region r paints (what no later region covers), and each material's
        // union of its parts; the background is what no region covers. Signed
        // distances compose by min (union) and max (intersection), exact in sign and
        // near the surfaces; the reinitialisation at the start makes them distances.
        let mut distance = vec![FAR; nm];
        for (r, region) in self.regions.iter().enumerate() {
            if let Some((m, _)) = region.1 {
                let part = d[r..].iter().skip(1).fold(d[r], |acc, later| acc.max(-later));
                distance[m] = distance[m].min(part);
            }
        }
        if let Some((m, _)) = self.background {
            let uncovered = -d.iter().copied().fold(FAR, f64::min);
            distance[m] = distance[m].min(uncovered);
        }
        let mut w = self.elsewhere.clone();
        let painting = match d.iter().rposition(|&v| v < 0.0) {
            Some(r) => self.regions[r].1,
            None => self.background,
        };
        if let Some((m, state)) = painting {
            w[m] = state;
        }
        assemble(&self.phases, &w, &distance)
    }
}
