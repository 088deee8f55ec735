//! Compressible flow (`physics::euler`) in the program: `physics: Euler(materials:
//! {"gas": (gamma: 1.4)})`, stiffened gases by name, mixed through the advected
//! mixture parameters when there are two or more.
//!
//! Comparisons are written `!(x > 0.0)` on purpose: they also refuse NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{primitive, Converter, Module, ModuleDeck};
use crate::deck::{StateDeck, TimedState};
use crate::validate::{refuse, Refusal};
use amr::boundary::BoundaryCondition;
use amr::physics::PhysicsModule;
use physics::euler::eos::StiffenedGas;
use physics::euler::{Euler, Primitive};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The deck's `Euler` section: its gases by name.
pub struct EulerDeck<'a>(pub &'a BTreeMap<String, StiffenedGas>);

impl ModuleDeck for EulerDeck<'_> {
    fn validate(&self) -> Result<(), Refusal> {
        if self.0.is_empty() {
            return refuse("physics.materials", "lists no material");
        }
        for (name, m) in self.0 {
            validate_gas(m, &format!("physics.materials.{name}"))?;
        }
        Ok(())
    }

    fn validate_state(&self, s: &StateDeck, field: &str) -> Result<(), Refusal> {
        let Some(m) = self.0.get(&s.material) else {
            let known: Vec<&String> = self.0.keys().collect();
            return refuse(
                format!("{field}.material"),
                format!("`{}` is not among physics.materials {known:?}", s.material),
            );
        };
        validate_gas_state(m, s, field)
    }

    fn gases(&self) -> Option<&BTreeMap<String, StiffenedGas>> {
        Some(self.0)
    }

    fn build(&self, dim: usize) -> Box<dyn Module> {
        let mats: Vec<StiffenedGas> = self.0.values().copied().collect();
        Box::new(EulerModule {
            euler: Euler::new(dim, &mats),
            gases: self.0.clone(),
        })
    }
}

/// Refuses the parameters of a stiffened gas that no state can have; `field` is the
/// gas's path in the deck (also the multi-material module's gases).
pub(super) fn validate_gas(gas: &StiffenedGas, field: &str) -> Result<(), Refusal> {
    if !(gas.gamma > 1.0 && gas.gamma.is_finite()) {
        return refuse(format!("{field}.gamma"), "must be greater than 1");
    }
    if !(gas.p_inf >= 0.0 && gas.p_inf.is_finite()) {
        return refuse(format!("{field}.p_inf"), "must be zero or positive");
    }
    Ok(())
}

/// Refuses a state `s` of the stiffened gas `gas` (`field` is its path): a temperature
/// instead of a pressure (the gases have no caloric EOS), or a pressure at or below
/// -p_inf.
pub(super) fn validate_gas_state(gas: &StiffenedGas, s: &StateDeck, field: &str) -> Result<(), Refusal> {
    let Some(pressure) = s.pressure else {
        return refuse(
            format!("{field}.temperature"),
            "cannot set a gas's state: the stiffened gases have no caloric EOS; give `pressure`",
        );
    };
    if !(pressure + gas.p_inf > 0.0 && pressure.is_finite()) {
        let why = if gas.p_inf == 0.0 {
            format!("is {pressure}; pressure must be positive")
        } else {
            format!(
                "is {pressure}; it must exceed -p_inf = {} of `{}`",
                -gas.p_inf, s.material
            )
        };
        return refuse(format!("{field}.pressure"), why);
    }
    Ok(())
}

/// The Euler module with the deck's gases, which its conversions take by name.
struct EulerModule {
    euler: Euler,
    gases: BTreeMap<String, StiffenedGas>,
}

impl Module for EulerModule {
    fn module(&self) -> &dyn PhysicsModule {
        &self.euler
    }

    fn converter(&self, material: &str) -> Converter {
        let (e, gas) = (self.euler.clone(), self.gases[material]);
        Arc::new(move |w| e.conserved(w, &gas))
    }

    fn moving_wall(&self, wall: super::WallVelocity) -> Option<BoundaryCondition> {
        Some(super::piston(self.euler.dim(), wall))
    }

    fn inflow(&self, points: &[TimedState]) -> BoundaryCondition {
        let points: Vec<GasInflowPoint> = points
            .iter()
            .map(|p| {
                let (state, gas) = (primitive(self, &p.state), self.gases[&p.state.material]);
                GasInflowPoint {
                    time: p.time,
                    state,
                    gas,
                    conserved: self.euler.conserved(&state, &gas),
                }
            })
            .collect();
        let euler = self.euler.clone();
        BoundaryCondition::Prescribed(Arc::new(move |t, _x| inflow_at(&euler, &points, t)))
    }
}

/// A gas inflow state at one time of the list: its primitive variables, its material
/// and its conserved state (used as it is before the first time and after the last).
struct GasInflowPoint {
    time: f64,
    state: Primitive,
    gas: StiffenedGas,
    conserved: Vec<f64>,
}

/// The inflow state at time `t`: primitive variables (and material parameters, through
/// the conserved mixture components) interpolated linearly between the listed times.
fn inflow_at(physics: &Euler, points: &[GasInflowPoint], t: f64) -> Vec<f64> {
    let first = &points[0];
    let last = &points[points.len() - 1];
    if t <= first.time {
        return first.conserved.clone();
    }
    if t >= last.time {
        return last.conserved.clone();
    }
    let n = points
        .iter()
        .position(|p| p.time > t)
        .expect("t lies before the last point");
    let (a, b) = (&points[n - 1], &points[n]);
    let s = (t - a.time) / (b.time - a.time);
    let mix = |x: f64, y: f64| x + s * (y - x);
    let mut velocity = [0.0; 3];
    for (d, v) in velocity.iter_mut().enumerate() {
        *v = mix(a.state.velocity[d], b.state.velocity[d]);
    }
    let w = Primitive {
        rho: mix(a.state.rho, b.state.rho),
        velocity,
        p: mix(a.state.p, b.state.p),
    };
    let gas = StiffenedGas {
        gamma: 1.0 + 1.0 / mix(a.gas.alpha(), b.gas.alpha()),
        p_inf: mix(a.gas.p_inf, b.gas.p_inf),
    };
    physics.conserved(&w, &gas)
}
