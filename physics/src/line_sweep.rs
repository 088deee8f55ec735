//! The geometry of one dimension-by-dimension sweep over a patch, shared by the
//! physics modules.
//!
//! A sweep along axis `d` treats the patch as lines of cells along `d`, one per cell of
//! the valid box's transverse face: each module gathers a line's cells (with the
//! stencil's ghost cells at both ends) in the rotated frame, computes the fluxes of its
//! faces, stores them in the axis's face-flux array and differences them into the rhs.
//! That work is each module's own hot kernel (its slots, components and sources
//! differ); what both must get right the same way is where a line lives in those three
//! arrays and which axes form its rotated frame, and that is here, once.

use amr::patch::Patch;

/// One number for each array a sweep touches: the grown patch data, the sweep axis's
/// face-flux array and the rhs over the valid box (all component-major, x fastest).
#[derive(Clone, Copy, Debug)]
pub struct Offsets {
    pub grown: usize,
    pub face: usize,
    pub cell: usize,
}

/// Sweeping a patch along one axis: the rotated frame and where the lines of cells
/// along the axis lie in the arrays the sweep reads and writes.
#[derive(Clone, Copy, Debug)]
pub struct LineSweep {
    /// The axes of the rotated frame: the sweep axis first, then the problem's other
    /// axes in order (so transverse vector components keep a fixed order).
    pub perm: [usize; 3],
    /// Valid cells on a line.
    pub len: usize,
    /// From one cell (face) of a line to the next.
    pub step: Offsets,
    /// From one component to the next.
    pub comp: Offsets,
    /// Where the line through the first transverse cell starts.
    first: Offsets,
    /// Strides along each axis.
    axes: [Offsets; 3],
    /// Lines along each axis (one along the sweep axis).
    lines: [usize; 3],
}

impl LineSweep {
    /// The sweep along `axis` of `state`, a patch of a `dim`-dimensional problem, for a
    /// stencil that reaches `stencil_ghost` cells beyond each end of a line.
    pub fn new(state: &Patch, dim: usize, axis: usize, stencil_ghost: usize) -> Self {
        let ghost = state.ghost.map(|g| g as usize);
        assert!(ghost[axis] >= stencil_ghost, "patch has too few ghost cells");
        let mut perm = [axis, 0, 0];
        for (p, a) in perm[1..].iter_mut().zip((0..dim).filter(|&a| a != axis)) {
            *p = a;
        }
        let valid = state.valid.size().map(|v| v as usize);
        let mut faces = valid;
        faces[axis] += 1;
        let grown = state.grown().size().map(|v| v as usize);
        // Strides of the three arrays along axis `n`; past the last axis (`n` = 3),
        // from one component to the next.
        let stride = |n: usize| Offsets {
            grown: grown[..n].iter().product(),
            face: faces[..n].iter().product(),
            cell: valid[..n].iter().product(),
        };
        let axes = [0, 1, 2].map(stride);
        // A line's first stencil cell lies the stencil's ghost cells before its first
        // valid cell; faces and rhs cells start at the first valid cell.
        let mut lead = ghost;
        lead[axis] -= stencil_ghost;
        let first = Offsets {
            grown: (0..3).map(|a| lead[a] * axes[a].grown).sum(),
            face: 0,
            cell: 0,
        };
        let mut lines = valid;
        lines[axis] = 1;
        LineSweep {
            perm,
            len: valid[axis],
            step: axes[axis],
            comp: stride(3),
            first,
            axes,
            lines,
        }
    }

    /// Calls `f` with the start of every line (in the grown data its first stencil
    /// cell, in the flux array the low face of its first valid cell, in the rhs that
    /// cell), x fastest over the transverse axes. Generic and inlined, so the caller's
    /// per-line kernel is compiled in place.
    #[inline]
    pub fn for_each_line(&self, mut f: impl FnMut(Offsets)) {
        for k in 0..self.lines[2] {
            for j in 0..self.lines[1] {
                for i in 0..self.lines[0] {
                    let mut start = self.first;
                    for (n, s) in [i, j, k].into_iter().zip(&self.axes) {
                        start.grown += n * s.grown;
                        start.face += n * s.face;
                        start.cell += n * s.cell;
                    }
                    f(start);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amr::IndexBox;

    /// Offset of index `q` in an array over a box of `size`, x fastest.
    fn offset(size: [usize; 3], q: [usize; 3]) -> usize {
        (q[2] * size[1] + q[1]) * size[0] + q[0]
    }

    /// On every axis of a 3-D patch with uneven sizes and ghost widths, the lines come
    /// x fastest and each start and step lands on the cell or face it names.
    #[test]
    fn lines_start_and_step_at_their_cells() {
        let ghost = [4, 3, 5];
        let state = Patch::new(IndexBox::new([2, -1, 4], [5, 3, 6]), ghost.map(|g| g as i64), 1);
        let valid = state.valid.size().map(|v| v as usize);
        let grown = state.grown().size().map(|v| v as usize);
        for axis in 0..3 {
            let lines = LineSweep::new(&state, 3, axis, 3);
            assert_eq!(lines.perm, [[0, 1, 2], [1, 0, 2], [2, 0, 1]][axis]);
            let mut faces = valid;
            faces[axis] += 1;
            let volume = |s: [usize; 3]| s.iter().product::<usize>();
            assert_eq!(
                [lines.comp.grown, lines.comp.face, lines.comp.cell],
                [volume(grown), volume(faces), volume(valid)]
            );
            let mut starts = Vec::new();
            lines.for_each_line(|start| starts.push(start));
            // The valid-box index of each line's first cell, x fastest.
            let firsts: Vec<_> = (0..volume(valid))
                .map(|n| [n % valid[0], n / valid[0] % valid[1], n / (valid[0] * valid[1])])
                .filter(|q| q[axis] == 0)
                .collect();
            assert_eq!(starts.len(), firsts.len());
            for (start, q) in starts.iter().zip(firsts) {
                let at = |m: usize| {
                    let mut p = q;
                    p[axis] = m;
                    p
                };
                for m in 0..lines.len + 6 {
                    let g = [0, 1, 2].map(|a| if a == axis { ghost[a] - 3 + m } else { q[a] + ghost[a] });
                    assert_eq!(start.grown + m * lines.step.grown, offset(grown, g));
                }
                for f in 0..=lines.len {
                    assert_eq!(start.face + f * lines.step.face, offset(faces, at(f)));
                }
                for m in 0..lines.len {
                    assert_eq!(start.cell + m * lines.step.cell, offset(valid, at(m)));
                }
            }
        }
    }
}
