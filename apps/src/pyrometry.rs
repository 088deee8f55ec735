//! `amr pyrometry`: the temperature an optical pyrometer would report for a plotfile, as
//! in sec. 2.3 of the flyer-impact paper (after Roy et al.): the temperature field cast
//! into an area-weighted histogram, the spectral radiance of each bin from Planck's law,
//! summed over the bins, and a grey body `eps B(lambda, T)` fitted to that spectrum.
//!
//! What is done, exactly:
//! - The plotfile is seen on the uniform grid of its finest level ([`Composite`]): every
//!   grid cell takes the `temperature` of the finest level covering it (a coarse cell is
//!   copied into the grid cells inside it), so every region of the domain counts once,
//!   with the data of its finest level, weighted by its area (2-D) or volume (3-D). All
//!   grid cells have the same size, so each weighs the same; plotfiles carry no
//!   coordinate system, so the weighting is Cartesian (no `r` factor for axisymmetry).
//! - Selection: all cells, unless `--material NAME` is given. A plotfile can be selected
//!   from only when it has a `material` field (per cell the index of its material in
//!   deck order, -1 for void, as a multi-material module would write it) *and* a file
//!   `material_names` beside its `Header` (one name a line, in deck order) mapping names
//!   to indices. Today's single-material plotfiles have neither (`amr/src/plotfile.rs`
//!   stores no material names), and `--material` is then refused with a message saying
//!   so, rather than silently using every cell.
//! - Histogram: `bins` equal bins over [min, max] of the selected temperatures (the last
//!   bin closed); each bin weighs the area fraction of the selected cells in it and
//!   radiates at the area-weighted mean temperature of its cells (not the bin centre:
//!   a field of a few distinct temperatures is then represented exactly, and the mean
//!   temperature is kept). Cells at T <= 0 radiate nothing.
//! - Spectrum: L(lambda) = sum over bins of f_b B(lambda, T_b), at 100 wavelengths
//!   evenly spaced over the band, endpoints included; a uniform field at T gives
//!   L = B(., T) exactly.
//! - Fit: minimise S(T, eps) = sum_i (L_i - eps B(lambda_i, T))^2. For a fixed T the best
//!   eps is sum L B / sum B^2, so S is a function of T alone; its minimum is found by a
//!   scan of 400 temperatures, logarithmically spaced over [Tmin / 4, 4 Tmax] of the
//!   selected cells, then Brent's root finder on dS/dT = 0 (with the analytic dB/dT)
//!   between the scan's neighbours of its best point, to 1e-13 relative; a root of dS/dT
//!   resolves T to rounding, where S itself, flat at its minimum, would resolve only
//!   its square root.
//! - Hot spots: the peak (maximum) temperature, the area-mean temperature and, per
//!   `--above` threshold, the area fraction of the selected cells hotter than it.

use crate::composite::Composite;
use crate::image::{draw_text, Image};
use amr::plotfile::Plotfile;
use std::path::Path;

/// Planck constant, J s (CODATA 2018, exact since the 2019 SI: E. Tiesinga et al., Rev.
/// Mod. Phys. 93, 025010 (2021)).
pub const H: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum, m/s (exact; CODATA 2018).
pub const C: f64 = 299_792_458.0;
/// Boltzmann constant, J/K (exact; CODATA 2018).
pub const K: f64 = 1.380_649e-23;
/// Wavelengths of the spectrum, evenly spaced over the band, endpoints included.
pub const WAVELENGTHS: usize = 100;

/// Planck's spectral radiance B(lambda, T) = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T))
/// - 1), W / (m^2 sr m); zero for T <= 0 and where the exponential overflows.
pub fn planck(lambda: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let x = H * C / (lambda * K * t);
    2.0 * H * C * C / lambda.powi(5) / x.exp_m1()
}

/// dB/dT = B x e^x / ((e^x - 1) T), x = h c / (lambda k T).
fn planck_dt(lambda: f64, t: f64) -> f64 {
    let x = H * C / (lambda * K * t);
    let b = planck(lambda, t);
    if b == 0.0 {
        return 0.0;
    }
    // x e^x / (e^x - 1) = x / (1 - e^-x).
    b * x / (-(-x).exp_m1()) / t
}

/// The band `LO:HI` in metres (0 < LO < HI, both finite), or why not.
pub fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let bad = |why: &str| format!("--band `{s}`: {why} (expected LO:HI in metres, e.g. 400e-9:800e-9)");
    let (lo, hi) = s.split_once(':').ok_or_else(|| bad("no `:`"))?;
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("`{v}` is not a number")))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(bad("the wavelengths must be finite, positive and LO < HI"));
    }
    Ok((lo, hi))
}

/// The `WAVELENGTHS` wavelengths of `band`.
pub fn wavelengths((lo, hi): (f64, f64)) -> Vec<f64> {
    (0..WAVELENGTHS)
        .map(|i| lo + (hi - lo) * i as f64 / (WAVELENGTHS - 1) as f64)
        .collect()
}

/// Settings of the analysis.
pub struct Options {
    pub band: (f64, f64),
    /// Materials selected (none: every cell).
    pub materials: Vec<String>,
    pub bins: usize,
    /// Thresholds of the hot-spot area fractions, K.
    pub above: Vec<f64>,
}

/// The result for one plotfile.
#[derive(Clone, Debug)]
pub struct Row {
    pub time: f64,
    /// The grey-body fit.
    pub temperature: f64,
    pub emissivity: f64,
    pub peak_temperature: f64,
    pub mean_temperature: f64,
    /// Per `--above` threshold, the area fraction hotter than it.
    pub above: Vec<f64>,
}

/// The grey body (T, eps) minimising sum_i (L_i - eps B(lambda_i, T))^2, searched over
/// [t_lo, t_hi] (see the module's documentation). `None` when the spectrum is zero.
pub fn fit(lambdas: &[f64], l: &[f64], t_lo: f64, t_hi: f64) -> Option<(f64, f64)> {
    if l.iter().all(|&v| v == 0.0) || !(t_lo > 0.0 && t_hi >= t_lo) {
        return None;
    }
    // S(T) up to the constant sum L^2: -(sum L B)^2 / sum B^2.
    let sums = |t: f64| {
        let (mut lb, mut bb) = (0.0, 0.0);
        for (&lam, &li) in lambdas.iter().zip(l) {
            let b = planck(lam, t);
            lb += li * b;
            bb += b * b;
        }
        (lb, bb)
    };
    let s = |t: f64| {
        let (lb, bb) = sums(t);
        if bb > 0.0 {
            -lb * lb / bb
        } else {
            0.0
        }
    };
    // dS/dT has the sign of -(sum L B' sum B^2 - sum L B sum B B').
    let ds = |t: f64| {
        let (mut lb, mut bb, mut lbt, mut bbt) = (0.0, 0.0, 0.0, 0.0);
        for (&lam, &li) in lambdas.iter().zip(l) {
            let (b, bt) = (planck(lam, t), planck_dt(lam, t));
            lb += li * b;
            bb += b * b;
            lbt += li * bt;
            bbt += b * bt;
        }
        lb * bbt - lbt * bb
    };
    const SCAN: usize = 400;
    let ts: Vec<f64> = (0..SCAN)
        .map(|i| t_lo * (t_hi / t_lo).powf(i as f64 / (SCAN - 1) as f64))
        .collect();
    let best = (0..SCAN)
        .min_by(|&a, &b| s(ts[a]).total_cmp(&s(ts[b])))
        .expect("a scan");
    let (a, b) = (ts[best.saturating_sub(1)], ts[(best + 1).min(SCAN - 1)]);
    let t = match physics::materials::numerics::brent(ds, a, b, 1e-13 * b, 200) {
        Ok(t) => t,
        // No sign change (the best point at an end of the scan, or dS/dT zero there).
        Err(_) => ts[best],
    };
    let (lb, bb) = sums(t);
    (bb > 0.0).then(|| (t, lb / bb))
}

/// The material indices selected by `names` in `pf` (read from `path`), or why they
/// cannot be selected; `None` for every cell.
fn material_indices(pf: &Plotfile, path: &Path, names: &[String]) -> Result<Option<Vec<f64>>, String> {
    if names.is_empty() {
        return Ok(None);
    }
    if pf.field_index("material").is_none() {
        return Err(format!(
            "{}: --material: the plotfile has no `material` field (a single-material plotfile), so its cells cannot be selected by material; leave out --material to use every cell",
            path.display()
        ));
    }
    let list = path.join("material_names");
    let text = std::fs::read_to_string(&list).map_err(|e| {
        format!(
            "{}: --material: the plotfile has a `material` field but no material names ({}: {e}), so `{}` cannot be mapped to material indices",
            path.display(),
            list.display(),
            names.join(", ")
        )
    })?;
    let known: Vec<&str> = text.lines().map(str::trim).filter(|n| !n.is_empty()).collect();
    names
        .iter()
        .map(|n| {
            known.iter().position(|k| k == n).map(|i| i as f64).ok_or_else(|| {
                format!(
                    "{}: --material `{n}`: no such material (the plotfile's materials: {})",
                    path.display(),
                    known.join(", ")
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// The analysis of plotfile `pf`, read from `path` (named in messages).
pub fn analyse(pf: &Plotfile, path: &Path, opts: &Options) -> Result<Row, String> {
    let c = pf.field_index("temperature").ok_or_else(|| {
        format!(
            "{}: no `temperature` field (the plotfile has: {})",
            path.display(),
            pf.names.join(", ")
        )
    })?;
    let selected = material_indices(pf, path, &opts.materials)?;
    let grid = Composite::new(pf, path, Composite::finest_cells(pf))?;
    let temperature = grid.field(c);
    let material = pf.field_index("material").map(|m| grid.field(m));
    let temps: Vec<f64> = match (&selected, &material) {
        (Some(ids), Some(mat)) => temperature
            .iter()
            .zip(mat)
            .filter(|(_, m)| ids.contains(&m.round()))
            .map(|(&t, _)| t)
            .collect(),
        _ => temperature,
    };
    if temps.is_empty() {
        return Err(format!(
            "{}: no cells of the materials {}",
            path.display(),
            opts.materials.join(", ")
        ));
    }
    if let Some(bad) = temps.iter().find(|t| !t.is_finite()) {
        return Err(format!("{}: a cell has temperature {bad}", path.display()));
    }
    let n = temps.len() as f64;
    let (t_min, t_max) = temps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
    // Per bin: the number of cells and the sum of their temperatures.
    let mut bins = vec![(0usize, 0.0f64); opts.bins];
    let width = (t_max - t_min) / opts.bins as f64;
    for &t in &temps {
        let b = if width > 0.0 {
            (((t - t_min) / width) as usize).min(opts.bins - 1)
        } else {
            0
        };
        bins[b].0 += 1;
        bins[b].1 += t;
    }
    let lambdas = wavelengths(opts.band);
    let mut spectrum = vec![0.0; WAVELENGTHS];
    for &(count, sum) in bins.iter().filter(|b| b.0 > 0) {
        let (f, t) = (count as f64 / n, sum / count as f64);
        for (l, &lam) in spectrum.iter_mut().zip(&lambdas) {
            *l += f * planck(lam, t);
        }
    }
    let (temperature, emissivity) =
        fit(&lambdas, &spectrum, t_min.max(1.0) / 4.0, t_max.max(1.0) * 4.0).ok_or_else(|| {
            format!(
                "{}: the selected cells (at most {t_max} K) radiate nothing in the band",
                path.display()
            )
        })?;
    Ok(Row {
        time: pf.time,
        temperature,
        emissivity,
        peak_temperature: t_max,
        mean_temperature: temps.iter().sum::<f64>() / n,
        above: opts
            .above
            .iter()
            .map(|&a| temps.iter().filter(|&&t| t > a).count() as f64 / n)
            .collect(),
    })
}

/// The CSV: `time,temperature,emissivity,peak_temperature,mean_temperature`, then
/// `above_<T>` per threshold; one line per row.
pub fn csv(rows: &[Row], above: &[f64]) -> String {
    let mut out = String::from("time,temperature,emissivity,peak_temperature,mean_temperature");
    for a in above {
        out += &format!(",above_{a}");
    }
    out.push('\n');
    for r in rows {
        out += &format!(
            "{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}",
            r.time, r.temperature, r.emissivity, r.peak_temperature, r.mean_temperature
        );
        for f in &r.above {
            out += &format!(",{f:.17e}");
        }
        out.push('\n');
    }
    out
}

/// Image size of [`chart`], pixels.
pub const WIDTH: usize = 640;
pub const HEIGHT: usize = 480;

/// The fitted temperature (blue) and the peak temperature (red) against time, linear
/// axes from 0 K, drawn by hand with the bitmap font of `amr plot`.
pub fn chart(rows: &[Row]) -> Image {
    const BLUE: [u8; 3] = [31, 119, 180];
    const RED: [u8; 3] = [214, 39, 40];
    let (left, right, top, bottom) = (100usize, 610usize, 40usize, 420usize);
    let (mut t0, mut t1) = rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
        (a.min(r.time), b.max(r.time))
    });
    if t1 <= t0 {
        (t0, t1) = (t0 - 0.5 * t0.abs().max(1e-300), t1 + 0.5 * t1.abs().max(1e-300));
    }
    let y1 = rows
        .iter()
        .map(|r| r.peak_temperature.max(r.temperature))
        .fold(0.0f64, f64::max)
        .max(1.0)
        * 1.05;
    let px = |t: f64| left as f64 + (t - t0) / (t1 - t0) * (right - left) as f64;
    let py = |v: f64| bottom as f64 - v / y1 * (bottom - top) as f64;
    let mut img = Image::new(WIDTH, HEIGHT, [255, 255, 255]);
    let frame = (left, right, top, bottom);
    crate::curves::linear_axes(&mut img, frame, (t0, t1), (0.0, y1), &|v| format!("{v:.0}"));
    for (peak, colour) in [(true, RED), (false, BLUE)] {
        let value = |r: &Row| if peak { r.peak_temperature } else { r.temperature };
        let points: Vec<(f64, f64)> = rows.iter().map(|r| (px(r.time), py(value(r)))).collect();
        crate::curves::polyline(&mut img, &points, colour, 1);
        for &(x, y) in &points {
            let (x, y) = (x.round() as usize, y.round() as usize);
            for dy in 0..5 {
                for dx in 0..5 {
                    img.set((x + dx).saturating_sub(2), (y + dy).saturating_sub(2), colour);
                }
            }
        }
    }
    draw_text(&mut img, left, 12, "PYROMETRY TEMPERATURE (K) AGAINST TIME (S)");
    draw_text(&mut img, left + 12, top + 8, "GREY-BODY FIT");
    draw_text(&mut img, left + 12, top + 22, "PEAK");
    for (row, colour) in [(top + 10, BLUE), (top + 24, RED)] {
        for dx in 0..6 {
            for dy in 0..3 {
                img.set(left + 2 + dx, row + dy, colour);
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Planck's law peaks at Wien's lambda T = 2.897771955e-3 m K (CODATA 2018).
    /// Measured: 3.0e-9 relative at 5000 K (bound 1e-8; what a golden-section search of
    /// a flat maximum resolves).
    #[test]
    fn planck_peaks_at_wiens_wavelength() {
        let t = 5000.0;
        let (mut a, mut b) = (300e-9, 1000e-9);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        while b - a > 1e-16 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if planck(c, t) > planck(d, t) {
                b = d;
            } else {
                a = c;
            }
        }
        let peak = 0.5 * (a + b) * t;
        eprintln!("wien rel {:e}", (peak - 2.897771955e-3).abs() / 2.897771955e-3);
        assert!((peak - 2.897771955e-3).abs() < 1e-8 * 2.897771955e-3, "{peak}");
    }

    /// dB/dT against a central difference (relative step 1e-6). Measured: 4e-11 to
    /// 1.6e-10 relative (bound 1e-7).
    #[test]
    fn planck_derivative_matches_a_difference() {
        for (lam, t) in [(400e-9, 1000.0), (600e-9, 3000.0), (800e-9, 8000.0)] {
            let h = t * 1e-6;
            let fd = (planck(lam, t + h) - planck(lam, t - h)) / (2.0 * h);
            let d = planck_dt(lam, t);
            eprintln!("dB/dT rel {:e}", (d - fd).abs() / d.abs());
            assert!((d - fd).abs() < 1e-7 * d.abs(), "{lam} {t}: {d} against {fd}");
        }
    }

    #[test]
    fn bands_are_checked() {
        assert_eq!(parse_band("400e-9:800e-9"), Ok((400e-9, 800e-9)));
        for bad in ["800e-9:400e-9", "0:1e-6", "a:1", "400e-9", "inf:1", "NaN:1e-6"] {
            assert!(parse_band(bad).unwrap_err().contains(bad), "{bad}");
        }
    }
}
