//! `amr plot`: a PNG image of a plotfile's composite (finest available) data.
//!
//! The levels are painted coarse to fine onto a grid at the finest resolution, so every
//! pixel shows the finest data covering it. Optional: a log scale, the level boxes drawn
//! over the data, and numerical schlieren, exp(-k |grad f| / max |grad f|) with the
//! maximum over the whole domain (Quirk's visualisation of density gradients). A colour
//! bar with the range written under and over it stands at the right.

use amr::plotfile::Plotfile;
use std::path::Path;

/// What to draw.
#[derive(Clone, Debug)]
pub struct PlotOptions {
    pub field: String,
    pub log: bool,
    pub grids: bool,
    /// The schlieren constant k, when drawing numerical schlieren.
    pub schlieren: Option<f64>,
}

/// An RGB image, rows top to bottom.
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    pub(crate) fn new(width: usize, height: usize, fill: [u8; 3]) -> Self {
        Image {
            width,
            height,
            pixels: vec![fill; width * height],
        }
    }

    /// Sets a pixel; one outside the image is ignored.
    pub(crate) fn set(&mut self, x: usize, y: usize, c: [u8; 3]) {
        if x < self.width && y < self.height {
            self.pixels[y * self.width + x] = c;
        }
    }

    pub fn get(&self, x: usize, y: usize) -> [u8; 3] {
        self.pixels[y * self.width + x]
    }
}

/// Largest image side in pixels; finer data are sampled.
const MAX_SIDE: usize = 2048;

/// Viridis at nine evenly spaced points (van der Walt & Smith, matplotlib's default map).
const VIRIDIS: [[f64; 3]; 9] = [
    [68.0, 1.0, 84.0],
    [71.0, 44.0, 122.0],
    [59.0, 81.0, 139.0],
    [44.0, 113.0, 142.0],
    [33.0, 144.0, 141.0],
    [39.0, 173.0, 129.0],
    [92.0, 200.0, 99.0],
    [170.0, 220.0, 50.0],
    [253.0, 231.0, 37.0],
];

/// The colour of `s` in [0, 1].
pub fn colour(s: f64, grey: bool) -> [u8; 3] {
    let s = if s.is_finite() { s.clamp(0.0, 1.0) } else { 0.0 };
    if grey {
        let v = (255.0 * s).round() as u8;
        return [v, v, v];
    }
    let x = s * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let mut c = [0u8; 3];
    for k in 0..3 {
        c[k] = (VIRIDIS[i][k] + f * (VIRIDIS[i + 1][k] - VIRIDIS[i][k])).round() as u8;
    }
    c
}

/// The composite field on the finest grid of a 2-D plotfile (or the mid-plane of a 3-D
/// one), sampled by `stride` finest cells, as rows bottom to top.
fn composite(pf: &Plotfile, c: usize, stride: i64) -> (usize, usize, Vec<f64>) {
    let finest = pf.levels.len() - 1;
    let fine_domain = pf.levels[finest].domain;
    let (nx, ny) = (fine_domain.size()[0], fine_domain.size()[1]);
    let (w, h) = ((nx / stride) as usize, (ny / stride) as usize);
    let mut out = vec![f64::NAN; w * h];
    // Ratio from each level to the finest.
    let mut to_finest = vec![1i64; pf.levels.len()];
    for l in (0..finest).rev() {
        to_finest[l] = to_finest[l + 1] * pf.ref_ratios[l];
    }
    for (l, level) in pf.levels.iter().enumerate() {
        let r = to_finest[l];
        let k_mid = (level.domain.lo[2] + level.domain.hi[2]) / 2;
        for (b, a) in level.boxes.iter().zip(&level.data) {
            if pf.dim == 3 && (k_mid < b.lo[2] || k_mid > b.hi[2]) {
                continue;
            }
            let k = if pf.dim == 3 { (k_mid - b.lo[2]) as usize } else { 0 };
            // Pixels whose sample point (finest cell stride * p) lies in the box.
            let px0 = (b.lo[0] * r + stride - 1) / stride;
            let px1 = ((b.hi[0] + 1) * r - 1) / stride;
            let py0 = (b.lo[1] * r + stride - 1) / stride;
            let py1 = ((b.hi[1] + 1) * r - 1) / stride;
            for py in py0..=py1.min(h as i64 - 1) {
                let j = (py * stride / r - b.lo[1]) as usize;
                for px in px0..=px1.min(w as i64 - 1) {
                    let i = (px * stride / r - b.lo[0]) as usize;
                    out[py as usize * w + px as usize] = a[[c, k, j, i]];
                }
            }
        }
    }
    (w, h, out)
}

/// Renders the plot the options ask for.
pub fn render(pf: &Plotfile, opts: &PlotOptions) -> Result<Image, String> {
    if pf.dim < 2 {
        return Err("`amr plot` draws 2-D and 3-D plotfiles; use `amr lineout` in 1-D".into());
    }
    let c = pf
        .field_index(&opts.field)
        .ok_or_else(|| format!("no field `{}`; the plotfile has: {}", opts.field, pf.names.join(", ")))?;
    let finest = &pf.levels[pf.levels.len() - 1];
    let side = finest.domain.size()[0].max(finest.domain.size()[1]) as usize;
    let stride = side.div_ceil(MAX_SIDE).max(1) as i64;
    let (w, h, mut values) = composite(pf, c, stride);
    if opts.log {
        if let Some(v) = values.iter().find(|v| **v <= 0.0) {
            return Err(format!("--log needs positive values; `{}` reaches {v:e}", opts.field));
        }
        values.iter_mut().for_each(|v| *v = v.log10());
    }
    if let Some(k) = opts.schlieren {
        values = schlieren(
            &values,
            w,
            h,
            [finest.dx[0] * stride as f64, finest.dx[1] * stride as f64],
            k,
        );
    }
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (lo, hi) = if opts.schlieren.is_some() { (0.0, 1.0) } else { (lo, hi) };
    let span = if hi > lo { hi - lo } else { 1.0 };
    let grey = opts.schlieren.is_some();
    let bar = 90;
    let mut img = Image::new(w + bar, h.max(80), [255, 255, 255]);
    for y in 0..h {
        for x in 0..w {
            // Rows are stored bottom to top; images go top to bottom.
            let v = values[(h - 1 - y) * w + x];
            img.set(x, y, colour((v - lo) / span, grey));
        }
    }
    if opts.grids {
        draw_grids(pf, &mut img, w, h, stride);
    }
    colour_bar(&mut img, w + 10, h, lo, hi, grey, opts.log);
    Ok(img)
}

/// exp(-k |grad f| / max |grad f|) by central differences (one-sided at the edges).
fn schlieren(f: &[f64], w: usize, h: usize, dx: [f64; 2], k: f64) -> Vec<f64> {
    let at = |x: usize, y: usize| f[y * w + x];
    let mut g = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
            let gx = (at(x1, y) - at(x0, y)) / ((x1 - x0).max(1) as f64 * dx[0]);
            let gy = (at(x, y1) - at(x, y0)) / ((y1 - y0).max(1) as f64 * dx[1]);
            g[y * w + x] = (gx * gx + gy * gy).sqrt();
        }
    }
    let max = g.iter().copied().fold(0.0, f64::max);
    g.iter()
        .map(|v| if max > 0.0 { (-k * v / max).exp() } else { 1.0 })
        .collect()
}

/// Box outlines, a colour per level.
fn draw_grids(pf: &Plotfile, img: &mut Image, w: usize, h: usize, stride: i64) {
    const COLOURS: [[u8; 3]; 4] = [[255, 255, 255], [255, 60, 60], [255, 160, 0], [0, 200, 255]];
    let finest = pf.levels.len() - 1;
    let mut to_finest = vec![1i64; pf.levels.len()];
    for l in (0..finest).rev() {
        to_finest[l] = to_finest[l + 1] * pf.ref_ratios[l];
    }
    for (l, level) in pf.levels.iter().enumerate().skip(1) {
        let col = COLOURS[l % COLOURS.len()];
        let r = to_finest[l];
        for b in &level.boxes {
            let x0 = (b.lo[0] * r / stride) as usize;
            let x1 = (((b.hi[0] + 1) * r / stride) as usize).min(w) - 1;
            let y0 = (b.lo[1] * r / stride) as usize;
            let y1 = (((b.hi[1] + 1) * r / stride) as usize).min(h) - 1;
            for x in x0..=x1 {
                img.set(x, h - 1 - y0, col);
                img.set(x, h - 1 - y1, col);
            }
            for y in y0..=y1 {
                img.set(x0, h - 1 - y, col);
                img.set(x1, h - 1 - y, col);
            }
        }
    }
}

/// A vertical gradient from `lo` (bottom) to `hi` (top), labelled at both ends.
fn colour_bar(img: &mut Image, x0: usize, h: usize, lo: f64, hi: f64, grey: bool, log: bool) {
    let top = 14;
    let bottom = h.max(80) - 14;
    for y in top..bottom {
        let s = (bottom - 1 - y) as f64 / (bottom - 1 - top) as f64;
        for x in x0..x0 + 16 {
            img.set(x, y, colour(s, grey));
        }
    }
    let label = |v: f64| if log { format!("1e{v:.2}") } else { format!("{v:.3e}") };
    draw_text(img, x0, 2, &label(hi));
    draw_text(img, x0, bottom + 3, &label(lo));
}

/// A 3 x 5 pixel font: the characters numbers need (`e` for exponents), capitals and
/// some punctuation for labels.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        'e' => [0b000, 0b111, 0b111, 0b100, 0b111],
        'A' => [0b010, 0b101, 0b111, 0b101, 0b101],
        'B' => [0b110, 0b101, 0b110, 0b101, 0b110],
        'C' => [0b011, 0b100, 0b100, 0b100, 0b011],
        'D' => [0b110, 0b101, 0b101, 0b101, 0b110],
        'E' => [0b111, 0b100, 0b110, 0b100, 0b111],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        'G' => [0b011, 0b100, 0b101, 0b101, 0b011],
        'H' => [0b101, 0b101, 0b111, 0b101, 0b101],
        'I' => [0b111, 0b010, 0b010, 0b010, 0b111],
        'J' => [0b001, 0b001, 0b001, 0b101, 0b010],
        'K' => [0b101, 0b101, 0b110, 0b101, 0b101],
        'L' => [0b100, 0b100, 0b100, 0b100, 0b111],
        'M' => [0b101, 0b111, 0b111, 0b101, 0b101],
        'N' => [0b110, 0b101, 0b101, 0b101, 0b101],
        'O' => [0b010, 0b101, 0b101, 0b101, 0b010],
        'P' => [0b110, 0b101, 0b110, 0b100, 0b100],
        'Q' => [0b010, 0b101, 0b101, 0b110, 0b011],
        'R' => [0b110, 0b101, 0b110, 0b101, 0b101],
        'S' => [0b011, 0b100, 0b010, 0b001, 0b110],
        'T' => [0b111, 0b010, 0b010, 0b010, 0b010],
        'U' => [0b101, 0b101, 0b101, 0b101, 0b111],
        'V' => [0b101, 0b101, 0b101, 0b101, 0b010],
        'W' => [0b101, 0b101, 0b111, 0b111, 0b101],
        'X' => [0b101, 0b101, 0b010, 0b101, 0b101],
        'Y' => [0b101, 0b101, 0b010, 0b010, 0b010],
        'Z' => [0b111, 0b001, 0b010, 0b100, 0b111],
        '_' => [0b000, 0b000, 0b000, 0b000, 0b111],
        '=' => [0b000, 0b111, 0b000, 0b111, 0b000],
        '(' => [0b001, 0b010, 0b010, 0b010, 0b001],
        ')' => [0b100, 0b010, 0b010, 0b010, 0b100],
        ',' => [0b000, 0b000, 0b000, 0b010, 0b100],
        ':' => [0b000, 0b010, 0b000, 0b010, 0b000],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        _ => [0; 5],
    }
}

/// Writes `text` in black from (x0, y0), its top left: 8 pixels a character, 10 high.
pub(crate) fn draw_text(img: &mut Image, x0: usize, y0: usize, text: &str) {
    for (n, c) in text.chars().enumerate() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    // Each font pixel is 2 x 2 image pixels.
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        img.set(x0 + n * 8 + col * 2 + dx, y0 + row * 2 + dy, [0, 0, 0]);
                    }
                }
            }
        }
    }
}

/// Writes `img` as an 8-bit RGB PNG.
pub fn write_png(path: &Path, img: &Image) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), img.width as u32, img.height as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| format!("{}: {e}", path.display()))?;
    let bytes: Vec<u8> = img.pixels.iter().flatten().copied().collect();
    writer
        .write_image_data(&bytes)
        .map_err(|e| format!("{}: {e}", path.display()))
}
