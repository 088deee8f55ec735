//! One patch: a valid box, ghost cells around it and the data of all components.

use crate::geometry::{IndexBox, IntVect};
use ndarray::{Array4, ArrayView3, ArrayView4, ArrayViewMut3, ArrayViewMut4, Axis};

/// Data on a box grown by ghost cells. Storage is `[component][k][j][i]` with `i` (x)
/// fastest, the layout of AMReX's FArrayBox, so a component's x-lines are contiguous.
#[derive(Clone, Debug)]
pub struct Patch {
    /// The cells this patch owns.
    pub valid: IndexBox,
    /// Ghost cells on each side of each axis.
    pub ghost: IntVect,
    /// Shape `(ncomp, nz, ny, nx)` of the grown box.
    pub data: Array4<f64>,
}

impl Patch {
    pub fn new(valid: IndexBox, ghost: IntVect, ncomp: usize) -> Self {
        let g = valid.grow(ghost).size();
        Patch {
            valid,
            ghost,
            data: Array4::zeros((ncomp, g[2] as usize, g[1] as usize, g[0] as usize)),
        }
    }

    /// A patch another rank owns: its box, without data (no component is stored, so any
    /// access to its cells fails loudly).
    pub fn placeholder(valid: IndexBox, ghost: IntVect) -> Self {
        Patch {
            valid,
            ghost,
            data: Array4::zeros((0, 0, 0, 0)),
        }
    }

    /// A patch on `storage` reused from an earlier one ([`Patch::into_storage`]): resized
    /// to fit, and holding whatever values it had (the caller overwrites them).
    pub fn with_storage(valid: IndexBox, ghost: IntVect, ncomp: usize, mut storage: Vec<f64>) -> Self {
        let g = valid.grow(ghost).size();
        let shape = (ncomp, g[2] as usize, g[1] as usize, g[0] as usize);
        storage.resize(shape.0 * shape.1 * shape.2 * shape.3, 0.0);
        Patch {
            valid,
            ghost,
            data: Array4::from_shape_vec(shape, storage).expect("storage resized to the shape"),
        }
    }

    /// The patch's storage, for reuse by [`Patch::with_storage`].
    pub fn into_storage(self) -> Vec<f64> {
        let (storage, offset) = self.data.into_raw_vec_and_offset();
        debug_assert!(
            offset.is_none_or(|o| o == 0),
            "an owned standard-layout array starts its storage"
        );
        storage
    }

    /// The valid box grown by the ghost cells: every cell that has storage.
    pub fn grown(&self) -> IndexBox {
        self.valid.grow(self.ghost)
    }

    pub fn ncomp(&self) -> usize {
        self.data.shape()[0]
    }

    /// Storage index `(k, j, i)` of cell `p` (which must lie in the grown box).
    #[inline]
    pub fn local(&self, p: IntVect) -> (usize, usize, usize) {
        let lo = self.grown().lo;
        (
            (p[2] - lo[2]) as usize,
            (p[1] - lo[1]) as usize,
            (p[0] - lo[0]) as usize,
        )
    }

    #[inline]
    pub fn get(&self, c: usize, p: IntVect) -> f64 {
        let (k, j, i) = self.local(p);
        self.data[[c, k, j, i]]
    }

    #[inline]
    pub fn set(&mut self, c: usize, p: IntVect, v: f64) {
        let (k, j, i) = self.local(p);
        self.data[[c, k, j, i]] = v;
    }

    /// The valid cells of all components, without the ghost cells.
    pub fn valid_view(&self) -> ArrayView4<'_, f64> {
        self.data.slice(self.valid_window())
    }

    /// The valid cells of all components, writable.
    pub fn valid_view_mut(&mut self) -> ArrayViewMut4<'_, f64> {
        let w = self.valid_window();
        self.data.slice_mut(w)
    }

    fn valid_window(&self) -> ndarray::SliceInfo<[ndarray::SliceInfoElem; 4], ndarray::Ix4, ndarray::Ix4> {
        let (s, g) = (self.valid.size(), self.ghost);
        let range = |d: usize| g[d] as usize..(g[d] + s[d]) as usize;
        ndarray::s![.., range(2), range(1), range(0)]
    }

    pub fn component(&self, c: usize) -> ArrayView3<'_, f64> {
        self.data.index_axis(Axis(0), c)
    }

    pub fn component_mut(&mut self, c: usize) -> ArrayViewMut3<'_, f64> {
        self.data.index_axis_mut(Axis(0), c)
    }

    /// Sets cells `region` (all components) to `old + alpha (new - old)` of two patches
    /// that hold those cells in the same index space: exactly `new` when `alpha` is 1
    /// (a plain copy), exactly `old` when it is 0. Copies whole rows of storage.
    pub fn blend_from(&mut self, old: &Patch, new: &Patch, alpha: f64, region: &IndexBox) {
        let nx = region.size()[0] as usize;
        let rows = self.row_starts(region).zip(new.row_starts(region));
        let dst = self.data.as_slice_mut().expect("patch data is contiguous");
        let new_data = new.data.as_slice().expect("patch data is contiguous");
        if alpha == 1.0 {
            for (d, b) in rows {
                dst[d..d + nx].copy_from_slice(&new_data[b..b + nx]);
            }
            return;
        }
        let old_data = old.data.as_slice().expect("patch data is contiguous");
        for ((d, b), a) in rows.zip(old.row_starts(region)) {
            for ((x, &y), &z) in dst[d..d + nx]
                .iter_mut()
                .zip(&old_data[a..a + nx])
                .zip(&new_data[b..b + nx])
            {
                *x = y + alpha * (z - y);
            }
        }
    }

    /// Storage offsets of the first cell of every x-row of `region` (which must lie in
    /// the grown box), component slowest, then z, then y.
    fn row_starts(&self, region: &IndexBox) -> Rows {
        Rows::of(&self.grown(), self.ncomp(), region)
    }

    /// Appends the values of `region` to `out` (all components, component slowest, x
    /// fastest): a message's payload.
    pub fn pack(&self, region: &IndexBox, out: &mut Vec<f64>) {
        let nx = region.size()[0] as usize;
        let data = self.data.as_slice().expect("patch data is contiguous");
        out.reserve(self.ncomp() * region.num_cells() as usize);
        for o in self.row_starts(region) {
            out.extend_from_slice(&data[o..o + nx]);
        }
    }

    /// Writes values produced by [`Patch::pack`] into `region` of this patch.
    pub fn unpack(&mut self, region: &IndexBox, values: &[f64]) {
        let nx = region.size()[0] as usize;
        assert_eq!(
            values.len(),
            self.ncomp() * region.num_cells() as usize,
            "unpack: value count"
        );
        let rows = self.row_starts(region);
        let data = self.data.as_slice_mut().expect("patch data is contiguous");
        for (o, row) in rows.zip(values.chunks_exact(nx)) {
            data[o..o + nx].copy_from_slice(row);
        }
    }
}

/// The storage offsets of the x-rows of a region of a patch's grown box, component by
/// component: the offset arithmetic is done once per region, not once per row.
struct Rows {
    /// Offset of the current row.
    next: usize,
    /// Rows left in the current z-plane, z-planes left in the component, components left.
    left: [usize; 3],
    /// Rows per plane and planes per component of the region.
    counts: [usize; 2],
    /// Storage strides of y, z and the component.
    strides: [usize; 3],
    /// Offset of the region's first row in the current component and plane.
    component_start: usize,
    plane_start: usize,
}

impl Rows {
    fn of(grown: &IndexBox, ncomp: usize, region: &IndexBox) -> Self {
        debug_assert!(
            grown.contains_box(region),
            "region {region} outside the storage {grown}"
        );
        let s = grown.size();
        let (sx, sy, sz) = (s[0] as usize, s[1] as usize, s[2] as usize);
        let r = region.size();
        let start = ((region.lo[2] - grown.lo[2]) as usize * sy + (region.lo[1] - grown.lo[1]) as usize) * sx
            + (region.lo[0] - grown.lo[0]) as usize;
        let counts = [r[1] as usize, r[2] as usize];
        Rows {
            next: start,
            left: if region.is_empty() {
                [0; 3]
            } else {
                [counts[0], counts[1], ncomp]
            },
            counts,
            strides: [sx, sx * sy, sx * sy * sz],
            component_start: start,
            plane_start: start,
        }
    }
}

impl Iterator for Rows {
    type Item = usize;

    #[inline]
    fn next(&mut self) -> Option<usize> {
        if self.left[2] == 0 {
            return None;
        }
        let row = self.next;
        self.left[0] -= 1;
        if self.left[0] > 0 {
            self.next += self.strides[0];
            return Some(row);
        }
        self.left[0] = self.counts[0];
        self.left[1] -= 1;
        if self.left[1] > 0 {
            self.plane_start += self.strides[1];
        } else {
            self.left[1] = self.counts[1];
            self.left[2] -= 1;
            self.component_start += self.strides[2];
            self.plane_start = self.component_start;
        }
        self.next = self.plane_start;
        Some(row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_unpack_round_trip() {
        let valid = IndexBox::new([0, 0, 0], [3, 2, 0]);
        let mut a = Patch::new(valid, [1, 1, 0], 2);
        for (n, v) in a.data.iter_mut().enumerate() {
            *v = n as f64;
        }
        let region = IndexBox::new([-1, 0, 0], [2, 1, 0]);
        let mut buf = Vec::new();
        a.pack(&region, &mut buf);
        assert_eq!(buf.len(), 2 * 8);
        let mut b = Patch::new(valid, [1, 1, 0], 2);
        b.unpack(&region, &buf);
        for c in 0..2 {
            for p in region.cells() {
                assert_eq!(a.get(c, p), b.get(c, p));
            }
        }
    }
}
