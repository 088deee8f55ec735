//! What the hierarchy reports about itself: the integral of every component (and of the
//! module's totals) over the composite grid, and what it was doing last (for the message of a failed step).

use super::Hierarchy;
use crate::geometry::IndexBox;

/// A level and what was being done on it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Activity {
    pub(super) level: usize,
    pub(super) what: &'static str,
}

/// The densities of a cell: `(patch, the level's cell size, cell, out)`.
type CellDensity<'a> = dyn Fn(&crate::patch::Patch, [f64; 3], crate::IntVect, &mut [f64]) + 'a;

impl Hierarchy<'_> {
    /// Where the hierarchy was last: the level and what was being done on it (after a
    /// panic, where the step failed).
    pub fn activity(&self) -> String {
        format!("level {}, {}", self.activity.level, self.activity.what)
    }

    /// Integral of every component over the composite grid: each level's cells that no
    /// finer level covers, times their volume.
    pub fn composite_integrals(&self) -> Vec<f64> {
        self.composite_sum(self.comps().len(), &|p, _dx, q, out| {
            for (c, v) in out.iter_mut().enumerate() {
                *v = p.get(c, q);
            }
        })
    }

    /// The module's totals ([`crate::physics::PhysicsModule::totals`]) over the
    /// composite grid (collective).
    pub fn composite_totals(&self) -> Vec<f64> {
        let physics = self.physics;
        self.composite_sum(physics.totals().len(), &|p, dx, q, out| {
            physics.total_densities(p, dx, q, out)
        })
    }

    /// The sum over the composite grid of `n` densities per cell, `density(patch, dx,
    /// cell, out)` (dx: the level's cell size), times the cell volume (collective: the same bits on every rank count).
    fn composite_sum(&self, n: usize, density: &CellDensity) -> Vec<f64> {
        let mut sums = vec![0.0; n];
        let mut cell = vec![0.0; n];
        for (l, lev) in self.levels.iter().enumerate() {
            let dx = self.geoms[l].dx();
            let vol = dx[0] * dx[1] * dx[2];
            let dim = self.geoms[l].dim;
            let covered: Vec<IndexBox> = self
                .levels
                .get(l + 1)
                .map(|f| {
                    f.level
                        .boxes()
                        .iter()
                        .map(|b| b.coarsen(self.params.ref_ratios[l], dim))
                        .collect()
                })
                .unwrap_or_default();
            // Per-patch sums, gathered from every rank and added in patch order, so the
            // total is the same bits on any rank count.
            let mut mine = Vec::new();
            for (_, p) in lev
                .level
                .patches
                .iter()
                .enumerate()
                .filter(|(i, _)| lev.level.is_local(*i))
            {
                let mut part = vec![0.0; n];
                for q in p.valid.cells() {
                    if covered.iter().any(|b| b.contains(q)) {
                        continue;
                    }
                    density(p, dx, q, &mut cell);
                    for (s, v) in part.iter_mut().zip(&cell) {
                        *s += v * vol;
                    }
                }
                mine.extend(part);
            }
            let parts = self.comm.all_gather(&mine);
            let mut read = vec![0usize; self.comm.size()];
            for &owner in &lev.level.owners {
                for (c, s) in sums.iter_mut().enumerate() {
                    *s += parts[owner][read[owner] + c];
                }
                read[owner] += n;
            }
        }
        sums
    }
}
