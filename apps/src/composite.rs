//! The composite view of a plotfile on a uniform grid over its domain: every cell of the
//! grid takes the value of the finest level covering it.
//!
//! A cell of a coarser level is copied into every grid cell inside it (piecewise-constant
//! injection). Plotfile values are cell averages, so this is conservative: the grid cells
//! a coarse cell becomes average to its value, and every integral over the domain is
//! that of the hierarchy's composite data. `amr compare` samples two hierarchies onto
//! one grid this way.

use amr::geometry::IntVect;
use amr::plotfile::Plotfile;
use std::path::Path;

/// A plotfile seen on a uniform grid that refines each of its levels by a whole ratio.
pub struct Composite<'a> {
    pf: &'a Plotfile,
    cells: IntVect,
    /// Per level, the ratio per axis from that level's cells to the grid's.
    ratios: Vec<IntVect>,
}

impl<'a> Composite<'a> {
    /// The view of `pf` (read from `path`, for messages) on a grid of `cells` cells per
    /// axis (one on unused axes), or why that grid does not refine each level of `pf` by
    /// a whole number along every axis (the grid's cells could not then be filled from
    /// one cell each).
    pub fn new(pf: &'a Plotfile, path: &Path, cells: IntVect) -> Result<Self, String> {
        let mut ratios = Vec::with_capacity(pf.levels.len());
        for (l, level) in pf.levels.iter().enumerate() {
            let size = level.domain.size();
            let mut r = [1; 3];
            for d in 0..pf.dim {
                if cells[d] % size[d] != 0 {
                    return Err(format!(
                        "{}: level {l} has {} cells along {}, which do not divide the {} cells of the grid compared on",
                        path.display(),
                        size[d],
                        ["x", "y", "z"][d],
                        cells[d]
                    ));
                }
                r[d] = cells[d] / size[d];
            }
            ratios.push(r);
        }
        Ok(Composite { pf, cells, ratios })
    }

    /// Cells of the finest level of `pf` per axis.
    pub fn finest_cells(pf: &Plotfile) -> IntVect {
        pf.levels.last().expect("a plotfile has a level").domain.size()
    }

    /// Field `c` on the grid, x fastest (cell (i, j, k) at (k ny + j) nx + i), painted
    /// level by level from coarse to fine so that finer data overwrite coarser. A cell no
    /// level covers (there is none in a plotfile whose level 0 covers the domain) stays
    /// NaN, so that it shows in any norm taken over the grid.
    pub fn field(&self, c: usize) -> Vec<f64> {
        let [nx, ny, nz] = self.cells;
        let mut out = vec![f64::NAN; (nx * ny * nz) as usize];
        for (level, r) in self.pf.levels.iter().zip(&self.ratios) {
            for (b, a) in level.boxes.iter().zip(&level.data) {
                for k in b.lo[2] * r[2]..(b.hi[2] + 1) * r[2] {
                    let kb = (k / r[2] - b.lo[2]) as usize;
                    for j in b.lo[1] * r[1]..(b.hi[1] + 1) * r[1] {
                        let jb = (j / r[1] - b.lo[1]) as usize;
                        let row = ((k * ny + j) * nx) as usize;
                        for i in b.lo[0] * r[0]..(b.hi[0] + 1) * r[0] {
                            let ib = (i / r[0] - b.lo[0]) as usize;
                            out[row + i as usize] = a[[c, kb, jb, ib]];
                        }
                    }
                }
            }
        }
        out
    }
}
