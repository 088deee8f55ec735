//! Physical boundary conditions, applied to ghost cells outside the domain.

use crate::component::ComponentInfo;
use crate::geometry::{Geometry, IndexBox};
use crate::patch::Patch;
use std::fmt;
use std::sync::Arc;

/// A prescribed state: conserved components at `(time, position)`.
pub type PrescribedState = Arc<dyn Fn(f64, [f64; 3]) -> Vec<f64> + Send + Sync>;

/// What lies beyond one face of the domain.
#[derive(Clone)]
pub enum BoundaryCondition {
    /// Zero gradient: ghost cells copy the nearest interior cell.
    Outflow,
    /// A wall: ghost cells mirror the interior, with the normal vector components negated.
    Reflecting,
    /// The opposite face: handled by the same-level exchange, nothing to do here.
    Periodic,
    /// Inflow with a state the problem prescribes, possibly changing in time.
    Prescribed(PrescribedState),
    /// A wall moving along the face normal (a piston): ghost cells mirror the interior
    /// as at a `Reflecting` wall, then the problem's closure, given the time and the
    /// axis, changes each mirrored state in place so that the face moves at the wall's
    /// velocity. Once the closure returns `false` the wall has gone, and the ghost cells
    /// copy the nearest interior cell (`Outflow`).
    Moving(MovingWall),
}

/// See [`BoundaryCondition::Moving`]: `(time, axis, mirrored ghost state) -> wall still there`.
pub type MovingWall = Arc<dyn Fn(f64, usize, &mut [f64]) -> bool + Send + Sync>;

impl fmt::Debug for BoundaryCondition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BoundaryCondition::Outflow => "Outflow",
            BoundaryCondition::Reflecting => "Reflecting",
            BoundaryCondition::Periodic => "Periodic",
            BoundaryCondition::Prescribed(_) => "Prescribed",
            BoundaryCondition::Moving(_) => "Moving",
        })
    }
}

/// The conditions on the low and high face of every axis.
#[derive(Clone, Debug)]
pub struct Boundaries {
    pub lo: [BoundaryCondition; 3],
    pub hi: [BoundaryCondition; 3],
}

impl Boundaries {
    /// Periodic on every axis.
    pub fn periodic() -> Self {
        use BoundaryCondition::Periodic;
        Boundaries {
            lo: [Periodic, Periodic, Periodic],
            hi: [Periodic, Periodic, Periodic],
        }
    }

    /// Fills the ghost cells of `patch` that lie outside the (non-periodic) domain.
    ///
    /// Axes are treated in order x, y, z, and each slab spans the full grown extent of the
    /// transverse axes, so edge and corner ghosts take values already filled on earlier
    /// axes (or by the same-level exchange). `time` is the time of the data in `patch`.
    pub fn fill(&self, patch: &mut Patch, geom: &Geometry, comps: &[ComponentInfo], time: f64) {
        let grown = patch.grown();
        let dom = geom.domain;
        for d in 0..geom.dim {
            if geom.periodic[d] {
                continue;
            }
            for side in [Side::Lo, Side::Hi] {
                let (bc, outside) = match side {
                    Side::Lo if grown.lo[d] < dom.lo[d] => {
                        let mut b = grown;
                        b.hi[d] = dom.lo[d] - 1;
                        (&self.lo[d], b)
                    }
                    Side::Hi if grown.hi[d] > dom.hi[d] => {
                        let mut b = grown;
                        b.lo[d] = dom.hi[d] + 1;
                        (&self.hi[d], b)
                    }
                    _ => continue,
                };
                fill_slab(patch, geom, comps, time, bc, &outside, d, side);
            }
        }
    }
}

#[derive(Clone, Copy)]
enum Side {
    Lo,
    Hi,
}

#[allow(clippy::too_many_arguments)]
fn fill_slab(
    patch: &mut Patch,
    geom: &Geometry,
    comps: &[ComponentInfo],
    time: f64,
    bc: &BoundaryCondition,
    outside: &IndexBox,
    d: usize,
    side: Side,
) {
    let (lo, hi) = (geom.domain.lo[d], geom.domain.hi[d]);
    let image = |p: [i64; 3], mirror: bool| {
        let mut q = p;
        q[d] = match (side, mirror) {
            (Side::Lo, false) => lo,
            (Side::Hi, false) => hi,
            (Side::Lo, true) => 2 * lo - 1 - p[d],
            (Side::Hi, true) => 2 * hi + 1 - p[d],
        };
        q
    };
    match bc {
        BoundaryCondition::Periodic => {}
        BoundaryCondition::Outflow => {
            for p in outside.cells() {
                let q = image(p, false);
                for c in 0..patch.ncomp() {
                    let v = patch.get(c, q);
                    patch.set(c, p, v);
                }
            }
        }
        BoundaryCondition::Reflecting => {
            for p in outside.cells() {
                let q = image(p, true);
                for (c, info) in comps.iter().enumerate() {
                    let v = patch.get(c, q) * info.reflect_parity[d];
                    patch.set(c, p, v);
                }
            }
        }
        BoundaryCondition::Moving(wall) => {
            let mut state = vec![0.0; patch.ncomp()];
            for p in outside.cells() {
                let q = image(p, true);
                for (c, info) in comps.iter().enumerate() {
                    state[c] = patch.get(c, q) * info.reflect_parity[d];
                }
                if !wall(time, d, &mut state) {
                    let q = image(p, false);
                    for (c, v) in state.iter_mut().enumerate() {
                        *v = patch.get(c, q);
                    }
                }
                for (c, v) in state.iter().enumerate() {
                    patch.set(c, p, *v);
                }
            }
        }
        BoundaryCondition::Prescribed(state) => {
            for p in outside.cells() {
                let values = state(time, geom.cell_center(p));
                for (c, v) in values.into_iter().enumerate() {
                    patch.set(c, p, v);
                }
            }
        }
    }
}
