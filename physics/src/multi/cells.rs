//! Indexing of a patch's grown box as flat arrays (x fastest), the form every
//! interface pass works in: the patch's component-major storage, and the scratch
//! arrays a pass keeps per cell of the grown box.

use amr::geometry::{IndexBox, IntVect};

/// The cells of a box, numbered x fastest.
#[derive(Clone, Copy, Debug)]
pub struct Cells {
    pub bx: IndexBox,
    /// From one cell to the next along each axis (0 on an axis of extent 1 never used).
    pub stride: [usize; 3],
    /// Cells in the box: the stride of one component in patch storage.
    pub len: usize,
}

impl Cells {
    pub fn of(bx: IndexBox) -> Self {
        let n = bx.size().map(|v| v as usize);
        Cells {
            bx,
            stride: [1, n[0], n[0] * n[1]],
            len: n[0] * n[1] * n[2],
        }
    }

    /// The flat index of cell `p` (inside the box).
    #[inline]
    pub fn at(&self, p: IntVect) -> usize {
        (0..3).map(|d| (p[d] - self.bx.lo[d]) as usize * self.stride[d]).sum()
    }

    /// Every cell of `region` (inside the box) with its flat index, x fastest.
    pub fn each(&self, region: IndexBox) -> impl Iterator<Item = (IntVect, usize)> + '_ {
        let lo = region.lo;
        let hi = region.hi;
        (lo[2]..=hi[2]).flat_map(move |k| {
            (lo[1]..=hi[1]).flat_map(move |j| {
                let row = self.at([lo[0], j, k]);
                (lo[0]..=hi[0]).map(move |i| ([i, j, k], row + (i - lo[0]) as usize))
            })
        })
    }
}

/// `bx` grown by `n` cells on the first `dim` axes (shrunk for negative `n`).
pub fn grown(bx: IndexBox, dim: usize, n: i64) -> IndexBox {
    let mut g = [0; 3];
    g[..dim].fill(n);
    bx.grow(g)
}
