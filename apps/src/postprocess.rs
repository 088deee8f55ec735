//! `amr info` and `amr lineout`: reading plotfiles back.

use amr::plotfile::Plotfile;
use std::fmt::Write;

/// A human-readable description: time, levels, boxes, and min/max of every field.
pub fn info(pf: &Plotfile) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "dimension {}  time {:.10e}  levels {}",
        pf.dim,
        pf.time,
        pf.levels.len()
    )
    .unwrap();
    let lo: Vec<String> = pf.prob_lo[..pf.dim].iter().map(|x| format!("{x}")).collect();
    let hi: Vec<String> = pf.prob_hi[..pf.dim].iter().map(|x| format!("{x}")).collect();
    writeln!(s, "domain [{}] to [{}]", lo.join(", "), hi.join(", ")).unwrap();
    for (l, level) in pf.levels.iter().enumerate() {
        let cells: u64 = level.boxes.iter().map(|b| b.num_cells()).sum();
        let dx: Vec<String> = level.dx[..pf.dim].iter().map(|x| format!("{x:.6e}")).collect();
        writeln!(
            s,
            "level {l}: step {}  domain {}  dx [{}]  {} boxes  {cells} cells",
            level.step,
            level.domain,
            dx.join(", "),
            level.boxes.len()
        )
        .unwrap();
        for b in &level.boxes {
            writeln!(s, "    {b}").unwrap();
        }
    }
    writeln!(s, "{:<24} {:>24} {:>24}", "field", "min", "max").unwrap();
    for (c, name) in pf.names.iter().enumerate() {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for level in &pf.levels {
            for a in &level.data {
                for v in a.index_axis(ndarray::Axis(0), c) {
                    lo = lo.min(*v);
                    hi = hi.max(*v);
                }
            }
        }
        writeln!(s, "{name:<24} {lo:>24.16e} {hi:>24.16e}").unwrap();
    }
    s
}

/// The finest data along the line parallel to `axis` through `through` (coordinates on
/// the other axes, in increasing axis order; the domain centre where absent), as
/// `(coordinate, value)` pairs in increasing coordinate. A cell of a coarse level is
/// left out where a finer level covers it.
pub fn lineout(pf: &Plotfile, field: &str, axis: usize, through: &[f64]) -> Result<Vec<(f64, f64)>, String> {
    Ok(lineout_cells(pf, field, axis, through)?
        .into_iter()
        .map(|(x, _, v)| (x, v))
        .collect())
}

/// [`lineout`] with each cell's width along the line: `(centre, width, value)`.
pub fn lineout_cells(pf: &Plotfile, field: &str, axis: usize, through: &[f64]) -> Result<Vec<(f64, f64, f64)>, String> {
    let c = pf
        .field_index(field)
        .ok_or_else(|| format!("no field `{field}`; the plotfile has: {}", pf.names.join(", ")))?;
    if axis >= pf.dim {
        return Err(format!("axis {axis} does not exist in a {}-D plotfile", pf.dim));
    }
    let others: Vec<usize> = (0..pf.dim).filter(|&d| d != axis).collect();
    if through.len() > others.len() {
        return Err(format!(
            "--through takes {} coordinates, got {}",
            others.len(),
            through.len()
        ));
    }
    let mut point = [0.0; 3];
    for (n, &d) in others.iter().enumerate() {
        point[d] = through.get(n).copied().unwrap_or(0.5 * (pf.prob_lo[d] + pf.prob_hi[d]));
        if !(point[d] >= pf.prob_lo[d] && point[d] <= pf.prob_hi[d]) {
            return Err(format!("--through coordinate {} lies outside the domain", point[d]));
        }
    }
    let mut out = Vec::new();
    for (l, level) in pf.levels.iter().enumerate() {
        let finer = pf.levels.get(l + 1);
        let ratio = pf.ref_ratios.get(l).copied().unwrap_or(1);
        // Index of the line's cell on each transverse axis (a point on a face takes the
        // cell above, the one at the domain's top the last cell).
        let mut index = [0i64; 3];
        for &d in &others {
            let i = ((point[d] - pf.prob_lo[d]) / level.dx[d]).floor() as i64;
            index[d] = i.clamp(level.domain.lo[d], level.domain.hi[d]);
        }
        for (b, a) in level.boxes.iter().zip(&level.data) {
            if others.iter().any(|&d| index[d] < b.lo[d] || index[d] > b.hi[d]) {
                continue;
            }
            for i in b.lo[axis]..=b.hi[axis] {
                let mut p = index;
                p[axis] = i;
                let covered = finer.is_some_and(|f| f.boxes.iter().any(|fb| fb.coarsen(ratio, pf.dim).contains(p)));
                if covered {
                    continue;
                }
                let x = pf.prob_lo[axis] + (i as f64 + 0.5) * level.dx[axis];
                let q = [p[0] - b.lo[0], p[1] - b.lo[1], p[2] - b.lo[2]];
                out.push((x, level.dx[axis], a[[c, q[2] as usize, q[1] as usize, q[0] as usize]]));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}
