//! Elastoplastic solids (`physics::solid`) in the program: `physics: Solid(material:
//! "copper")`, one material of the library per run, named by file or given inline.
//!
//! Comparisons are written `!(x > 0.0)` on purpose: they also refuse NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{primitive, Converter, Module, ModuleDeck};
use crate::deck::{PhysicsDeck, ReactionDeck, StateDeck, TimedState};
use crate::validate::{refuse, Refusal};
use amr::boundary::BoundaryCondition;
use amr::physics::PhysicsModule;
use physics::euler::Primitive;
use physics::materials::eos::Eos;
use physics::materials::thermal::SpecificHeat;
use physics::materials::Material;
use physics::solid::{ReactionOptions, Solid, SolidOptions};
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::sync::Arc;

/// The material of a solid: `"copper"` or `"path/to/file.ron"` (a material file, or
/// the name of one in `inputs/materials/` or `$AMR_MATERIALS`), or the parameters
/// themselves, `(name: "cu", eos: MieGruneisen((rho0: 8930.0, ...)), ...)` (the
/// material-file schema, with newtype variants in double parentheses). Loading a deck
/// replaces a file by its contents, so the resolved deck (and a checkpoint) records
/// the parameters the run used.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialDeck {
    File(String),
    Inline(Box<Material>),
}

impl Serialize for MaterialDeck {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            MaterialDeck::File(name) => serializer.serialize_str(name),
            MaterialDeck::Inline(material) => material.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for MaterialDeck {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> serde::de::Visitor<'de> for Either {
            type Value = MaterialDeck;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a material file name in quotes, or a material's parameters `(name: ..., eos: ...)`")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<MaterialDeck, E> {
                Ok(MaterialDeck::File(v.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<MaterialDeck, A::Error> {
                let material = Material::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(MaterialDeck::Inline(Box::new(material)))
            }
        }
        deserializer.deserialize_any(Either)
    }
}

/// The deck's `Solid` section: its material, the chemistry switch, the specific heat
/// that replaces the material's and the conduction switch (see
/// [`PhysicsDeck::Solid`]). Strength (EPP or
/// M-JC) is the material file's choice: `hmx_epp` (EPP, constant Cv) or `hmx` (M-JC,
/// Debye Cv).
pub struct SolidDeck<'a> {
    pub material: &'a MaterialDeck,
    pub reaction: &'a Option<ReactionDeck>,
    pub specific_heat: &'a Option<SpecificHeat>,
    pub conduction: bool,
}

impl SolidDeck<'_> {
    /// The module of a validated section in `dim` dimensions.
    pub fn solid(&self, dim: usize) -> Solid {
        let material = self
            .material()
            .expect("a parsed deck holds its solid material, not a file name");
        let options = SolidOptions {
            reaction: self.reaction.as_ref().map(|r| ReactionOptions {
                threshold_temperature: r.threshold_temperature,
            }),
            conduction: self.conduction,
        };
        Solid::with_options(dim, material, options)
    }

    /// The loaded material with the deck's specific heat, if it gives one.
    pub fn material(&self) -> Result<Material, Refusal> {
        let MaterialDeck::Inline(m) = self.material else {
            return refuse("physics.material", "has not been loaded");
        };
        let mut m = (**m).clone();
        if let Some(cv) = self.specific_heat {
            m.thermal.specific_heat = cv.clone();
        }
        Ok(m)
    }
}

impl ModuleDeck for SolidDeck<'_> {
    /// A material file is replaced by the material it holds (see [`MaterialDeck`]); the
    /// error names the material file, line and field.
    fn loaded(&self) -> Result<Option<PhysicsDeck>, Refusal> {
        let MaterialDeck::File(name) = self.material else {
            return Ok(None);
        };
        let material = crate::materials_cli::find_material(name).map_err(|reason| Refusal {
            field: "physics.material".into(),
            reason,
        })?;
        Ok(Some(PhysicsDeck::Solid {
            material: MaterialDeck::Inline(Box::new(material)),
            reaction: self.reaction.clone(),
            specific_heat: self.specific_heat.clone(),
            conduction: self.conduction,
        }))
    }

    fn validate(&self) -> Result<(), Refusal> {
        let m = match self.material {
            MaterialDeck::Inline(m) => m,
            MaterialDeck::File(name) => return refuse("physics.material", format!("`{name}` has not been loaded")),
        };
        validate_material(m, "physics.material")?;
        if let Some(cv) = self.specific_heat {
            cv.validate().map_err(|e| Refusal {
                field: format!("physics.specific_heat.{}", e.field),
                reason: e.reason,
            })?;
        }
        if let Some(r) = self.reaction {
            if m.reaction.is_none() {
                return refuse(
                    "physics.reaction",
                    format!("`{}` has no `reaction` kinetics: it cannot react", m.name),
                );
            }
            let t = r.threshold_temperature;
            if !(t >= 0.0 && t.is_finite()) {
                return refuse(
                    "physics.reaction.threshold_temperature",
                    format!("is {t}; it must be zero or positive and finite"),
                );
            }
        }
        Ok(())
    }

    fn validate_state(&self, s: &StateDeck, field: &str) -> Result<(), Refusal> {
        let m = &self.material()?;
        if s.material != m.name {
            return refuse(
                format!("{field}.material"),
                format!(
                    "`{}` is not the solid's material, whose name is `{}`",
                    s.material, m.name
                ),
            );
        }
        validate_solid_state(m, s, field)
    }

    fn build(&self, dim: usize) -> Box<dyn Module> {
        Box::new(self.solid(dim))
    }
}

/// Refuses a state of solid material `m` (`field` is its path) the solver cannot start
/// from: one without a pressure or temperature, or with no finite energy and positive
/// squared longitudinal sound speed (tension beyond what the EOS sustains).
pub fn validate_solid_state(m: &Material, s: &StateDeck, field: &str) -> Result<(), Refusal> {
    let (pressure, what, value) = match (s.pressure, s.temperature) {
        (Some(p), _) => (p, "pressure", p),
        (None, Some(t)) => (pressure_at_temperature(m, s.density, t), "temperature", t),
        (None, None) => return refuse(format!("{field}.pressure"), "is missing"),
    };
    let e = m.eos.energy(s.density, pressure);
    let c2 = m.eos.sound_speed_squared(s.density, e);
    let g = m.strength.as_ref().map_or(0.0, |st| st.shear_modulus_at(pressure));
    if !(pressure.is_finite() && e.is_finite() && c2 + 4.0 * g / (3.0 * s.density) > 0.0) {
        return refuse(
            format!("{field}.{what}"),
            format!(
                "is {value}; `{}` has no sound speed at this density and {what} (tension beyond its limit)",
                m.name
            ),
        );
    }
    Ok(())
}

/// Refuses a material's parameters (`field` is its path): the library's checks.
pub fn validate_material(m: &Material, field: &str) -> Result<(), Refusal> {
    m.validate().map_err(|e| Refusal {
        field: format!("{field}.{}", e.field),
        reason: e.reason,
    })
}

/// The pressure of `m` at density `rho` and temperature `t` with no athermal elastic
/// or plastic energy (the caloric EOS, then the EOS).
pub fn pressure_at_temperature(m: &Material, rho: f64, t: f64) -> f64 {
    m.eos.pressure(rho, m.energy_at_temperature(rho, t, 0.0))
}

/// The solid has one material: every state converts the same way.
impl Module for Solid {
    fn module(&self) -> &dyn PhysicsModule {
        self
    }

    fn pressure_at_temperature(&self, _material: &str, rho: f64, temperature: f64) -> Option<f64> {
        Some(pressure_at_temperature(self.material(), rho, temperature))
    }

    fn converter(&self, _material: &str) -> Converter {
        let s = self.clone();
        Arc::new(move |w| s.conserved(w.rho, w.velocity, w.p))
    }

    fn moving_wall(&self, wall: super::WallVelocity) -> Option<BoundaryCondition> {
        Some(super::piston(self.dim(), wall))
    }

    fn inflow(&self, points: &[TimedState]) -> BoundaryCondition {
        let points: Vec<InflowPoint> = points
            .iter()
            .map(|p| InflowPoint {
                time: p.time,
                state: primitive(self, &p.state),
            })
            .collect();
        let solid = self.clone();
        BoundaryCondition::Prescribed(Arc::new(move |t, _x| {
            let w = interpolate_primitive(&points, t);
            solid.conserved(w.rho, w.velocity, w.p)
        }))
    }
}

impl dyn Module {
    /// The solid module, if the deck runs one (tests read its material).
    pub fn solid(&self) -> Option<&Solid> {
        (self as &dyn Any).downcast_ref()
    }
}

/// A solid's inflow state at one time of the list.
#[derive(Clone, Copy)]
struct InflowPoint {
    time: f64,
    state: Primitive,
}

/// Density, velocity and pressure at time `t`, linear between the listed times and
/// constant outside them (a solid's inflow: one material, no mixture to interpolate).
fn interpolate_primitive(points: &[InflowPoint], t: f64) -> Primitive {
    let n = points.partition_point(|p| p.time <= t);
    if n == 0 {
        return points[0].state;
    }
    if n == points.len() {
        return points[n - 1].state;
    }
    let (InflowPoint { time: ta, state: a }, InflowPoint { time: tb, state: b }) = (points[n - 1], points[n]);
    let s = (t - ta) / (tb - ta);
    let mix = |x: f64, y: f64| x + s * (y - x);
    Primitive {
        rho: mix(a.rho, b.rho),
        velocity: [0, 1, 2].map(|d| mix(a.velocity[d], b.velocity[d])),
        p: mix(a.p, b.p),
    }
}
