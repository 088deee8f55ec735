//! Plotfiles in the AMReX layout ("HyperCLaw-V1.1"), which yt, ParaView and VisIt read,
//! and a reader for the program's own post-processing (`amr info`, `amr lineout`).
//!
//! Layout: `DIR/Header` (names, time, domain, boxes per level), `DIR/Level_N/Cell_H`
//! (the VisMF header: boxes, data offsets, per-box minima and maxima) and
//! `DIR/Level_N/Cell_D_<rank>` (each box as a FAB, in the file of the rank that owns it:
//! a one-line text header, then the components one after another, 64-bit little-endian,
//! x fastest). Plotfiles have no
//! ghost cells. A plotfile is written under a temporary name and renamed, so a reader
//! never sees half of one.

use crate::comm::Comm;
use crate::geometry::{Geometry, IndexBox};
use ndarray::Array4;
use std::fs;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The real-number descriptor AMReX writes for IEEE 64-bit little-endian data: the
/// format (64 bits, 11 exponent, 52 mantissa bits...) and the byte order, which AMReX
/// (after BoxLib's FPC) spells "8 7 6 5 4 3 2 1" for little endian.
const FAB_REAL_DESCRIPTOR: &str = "((8, (64 11 52 0 1 12 0 1023)),(8, (8 7 6 5 4 3 2 1)))";
const LITTLE_ENDIAN_ORDER: &str = "(8 7 6 5 4 3 2 1)";

/// One level's data for a plotfile: valid-box-shaped arrays of all fields.
pub struct PlotLevel<'a> {
    pub geom: &'a Geometry,
    pub boxes: Vec<IndexBox>,
    /// One array per box, shape `(nfields, nz, ny, nx)`, for the boxes this rank owns
    /// (`None` for the others).
    pub data: Vec<Option<Array4<f64>>>,
    /// The rank that owns (and writes) each box.
    pub owners: Vec<usize>,
    pub step: u64,
}

/// What a plotfile says about the whole hierarchy.
pub struct PlotMeta<'a> {
    pub names: &'a [String],
    pub time: f64,
    /// Refinement ratio between level `l` and `l + 1`.
    pub ref_ratios: &'a [i64],
    /// Extra files to put beside `Header` (provenance: `job_info`, the resolved deck).
    pub extra_files: Vec<(String, String)>,
}

fn fmt_box(b: &IndexBox, dim: usize) -> String {
    let tuple = |v: &[i64]| {
        let parts: Vec<String> = v[..dim].iter().map(|x| x.to_string()).collect();
        format!("({})", parts.join(","))
    };
    format!("({} {} {})", tuple(&b.lo), tuple(&b.hi), tuple(&[0, 0, 0]))
}

/// Writes a plotfile into directory `dir` (replacing an existing one of that name),
/// all ranks of `comm` together: each rank writes the boxes it owns into its own data
/// file per level (`Cell_D_<rank>`), and rank 0, once it has every rank's offsets and
/// minima and maxima, the headers. One process writes `Cell_D_00000` alone.
pub fn write_plotfile(dir: &Path, meta: &PlotMeta, levels: &[PlotLevel], comm: &Comm) -> io::Result<()> {
    let tmp = tmp_name(dir);
    let root = comm.rank() == 0;
    let mut status = Ok(());
    if root {
        if tmp.exists() {
            status = fs::remove_dir_all(&tmp);
        }
        status = status.and_then(|_| fs::create_dir_all(&tmp));
    }
    // Every rank learns whether rank 0 made the directory, and waits for it.
    agree(comm, &status)?;
    let nfields = meta.names.len();
    let dim = levels[0].geom.dim;
    let mut indexes = Vec::with_capacity(levels.len());
    for (lev, l) in levels.iter().enumerate() {
        let (written, mine) = match write_rank_data(&tmp.join(format!("Level_{lev}")), l, nfields, dim, comm.rank()) {
            Ok(mine) => (Ok(()), mine),
            Err(e) => (Err(e), Vec::new()),
        };
        agree(comm, &written)?;
        indexes.push(gather_index(comm, l, mine, nfields));
    }
    if root {
        status = write_headers(dir, &tmp, meta, levels, &indexes);
    }
    agree(comm, &status)
}

/// The result of a step every rank took part in: an error anywhere is an error everywhere
/// (the others report that a rank failed). Also a barrier.
fn agree(comm: &Comm, mine: &io::Result<()>) -> io::Result<()> {
    let failed = comm.any(mine.is_err());
    match mine {
        Err(e) => Err(io::Error::new(e.kind(), e.to_string())),
        Ok(()) if failed => Err(io::Error::other(
            "another rank failed to write its part of the plotfile",
        )),
        Ok(()) => Ok(()),
    }
}

/// Where one box's FAB lies, and its per-field minima and maxima.
#[derive(Clone, Debug, Default)]
struct FabIndex {
    offset: u64,
    min: Vec<f64>,
    max: Vec<f64>,
}

/// Writes the boxes of `level` this rank owns as FABs into `dir/Cell_D_<rank>`, in box
/// order; returns their index entries (nothing for a rank without boxes).
fn write_rank_data(
    dir: &Path,
    level: &PlotLevel,
    nfields: usize,
    dim: usize,
    rank: usize,
) -> io::Result<Vec<(usize, FabIndex)>> {
    let mine: Vec<usize> = (0..level.boxes.len()).filter(|&i| level.owners[i] == rank).collect();
    fs::create_dir_all(dir)?;
    if mine.is_empty() {
        return Ok(Vec::new());
    }
    let mut out = BufWriter::new(fs::File::create(dir.join(data_file(rank)))?);
    let mut index = Vec::with_capacity(mine.len());
    let mut offset = 0u64;
    for i in mine {
        let b = &level.boxes[i];
        let a = level.data[i].as_ref().expect("a rank has the data of its boxes");
        let header = format!("FAB {FAB_REAL_DESCRIPTOR}{} {nfields}\n", fmt_box(b, dim));
        out.write_all(header.as_bytes())?;
        let values = a.as_slice().expect("plot data is contiguous");
        let mut bytes = Vec::with_capacity(values.len() * 8);
        for v in values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        out.write_all(&bytes)?;
        let ncell = b.num_cells() as usize;
        let fields = (0..nfields).map(|c| &values[c * ncell..(c + 1) * ncell]);
        index.push((
            i,
            FabIndex {
                offset,
                min: fields
                    .clone()
                    .map(|f| f.iter().copied().fold(f64::INFINITY, f64::min))
                    .collect(),
                max: fields
                    .map(|f| f.iter().copied().fold(f64::NEG_INFINITY, f64::max))
                    .collect(),
            },
        ));
        offset += (header.len() + bytes.len()) as u64;
    }
    out.flush()?;
    Ok(index)
}

fn data_file(rank: usize) -> String {
    format!("Cell_D_{rank:05}")
}

/// Every box's index entry, on rank 0 (empty elsewhere), from the ranks that wrote them.
fn gather_index(comm: &Comm, level: &PlotLevel, mine: Vec<(usize, FabIndex)>, nfields: usize) -> Vec<FabIndex> {
    if comm.size() == 1 {
        return mine.into_iter().map(|(_, f)| f).collect();
    }
    let offsets: Vec<u64> = mine.iter().map(|(_, f)| f.offset).collect();
    let extrema: Vec<f64> = mine
        .iter()
        .flat_map(|(_, f)| f.min.iter().chain(&f.max).copied())
        .collect();
    let all_offsets = comm.all_gather_u64(&offsets);
    let all_extrema = comm.all_gather(&extrema);
    if comm.rank() != 0 {
        return Vec::new();
    }
    let mut read = vec![0usize; comm.size()];
    level
        .owners
        .iter()
        .map(|&r| {
            let k = read[r];
            read[r] += 1;
            let e = &all_extrema[r][2 * nfields * k..2 * nfields * (k + 1)];
            FabIndex {
                offset: all_offsets[r][k],
                min: e[..nfields].to_vec(),
                max: e[nfields..].to_vec(),
            }
        })
        .collect()
}

/// Rank 0's part: `Header`, every level's `Cell_H`, the extra files, and the rename.
fn write_headers(
    dir: &Path,
    tmp: &Path,
    meta: &PlotMeta,
    levels: &[PlotLevel],
    indexes: &[Vec<FabIndex>],
) -> io::Result<()> {
    let geom0 = levels[0].geom;
    let dim = geom0.dim;
    let nlev = levels.len();
    let join = |v: &[f64]| {
        v[..dim]
            .iter()
            .map(|x| format!("{x:.17e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };

    let mut h = String::new();
    h.push_str("HyperCLaw-V1.1\n");
    h.push_str(&format!("{}\n", meta.names.len()));
    for n in meta.names {
        h.push_str(n);
        h.push('\n');
    }
    h.push_str(&format!("{dim}\n{:.17e}\n{}\n", meta.time, nlev - 1));
    h.push_str(&format!("{}\n{}\n", join(&geom0.prob_lo), join(&geom0.prob_hi)));
    let ratios: Vec<String> = meta.ref_ratios[..nlev - 1].iter().map(|r| r.to_string()).collect();
    h.push_str(&format!("{}\n", ratios.join(" ")));
    let domains: Vec<String> = levels.iter().map(|l| fmt_box(&l.geom.domain, dim)).collect();
    h.push_str(&format!("{}\n", domains.join(" ")));
    let steps: Vec<String> = levels.iter().map(|l| l.step.to_string()).collect();
    h.push_str(&format!("{}\n", steps.join(" ")));
    for l in levels {
        h.push_str(&format!("{}\n", join(&l.geom.dx())));
    }
    h.push_str("0\n0\n");
    for (lev, l) in levels.iter().enumerate() {
        h.push_str(&format!("{lev} {} {:.17e}\n{}\n", l.boxes.len(), meta.time, l.step));
        let dx = l.geom.dx();
        for b in &l.boxes {
            for (d, step) in dx.iter().enumerate().take(dim) {
                let lo = l.geom.prob_lo[d] + b.lo[d] as f64 * step;
                let hi = l.geom.prob_lo[d] + (b.hi[d] + 1) as f64 * step;
                h.push_str(&format!("{lo:.17e} {hi:.17e}\n"));
            }
        }
        h.push_str(&format!("Level_{lev}/Cell\n"));
        write_cell_header(
            &tmp.join(format!("Level_{lev}")),
            l,
            &indexes[lev],
            meta.names.len(),
            dim,
        )?;
    }
    fs::write(tmp.join("Header"), h)?;
    for (name, text) in &meta.extra_files {
        fs::write(tmp.join(name), text)?;
    }
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    fs::rename(tmp, dir)
}

fn tmp_name(dir: &Path) -> PathBuf {
    let mut name = dir.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    dir.with_file_name(name)
}

/// A level's VisMF header `Cell_H`: its boxes, where each box's FAB lies (file of its
/// owner, offset), and the per-box minima and maxima.
fn write_cell_header(dir: &Path, level: &PlotLevel, index: &[FabIndex], nfields: usize, dim: usize) -> io::Result<()> {
    let n = level.boxes.len();
    let mut h = format!("1\n1\n{nfields}\n0\n({n} 0\n");
    for b in &level.boxes {
        h.push_str(&fmt_box(b, dim));
        h.push('\n');
    }
    h.push_str(&format!(")\n{n}\n"));
    for (fab, &owner) in index.iter().zip(&level.owners) {
        h.push_str(&format!("FabOnDisk: {} {}\n", data_file(owner), fab.offset));
    }
    let mins: Vec<&Vec<f64>> = index.iter().map(|f| &f.min).collect();
    let maxs: Vec<&Vec<f64>> = index.iter().map(|f| &f.max).collect();
    for table in [mins, maxs] {
        h.push_str(&format!("\n{n},{nfields}\n"));
        for row in table {
            for v in row {
                h.push_str(&format!("{v:.17e},"));
            }
            h.push('\n');
        }
    }
    fs::write(dir.join("Cell_H"), h)
}

/// A plotfile read back: every level's boxes and field data.
#[derive(Clone, Debug)]
pub struct Plotfile {
    pub dim: usize,
    pub names: Vec<String>,
    pub time: f64,
    pub prob_lo: [f64; 3],
    pub prob_hi: [f64; 3],
    pub ref_ratios: Vec<i64>,
    pub levels: Vec<PlotfileLevel>,
}

/// One level of a plotfile read back.
#[derive(Clone, Debug)]
pub struct PlotfileLevel {
    pub domain: IndexBox,
    pub dx: [f64; 3],
    pub step: u64,
    pub boxes: Vec<IndexBox>,
    /// One array per box, shape `(nfields, nz, ny, nx)`.
    pub data: Vec<Array4<f64>>,
}

/// Why a plotfile could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PlotfileError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("{path}: {what}")]
    Format { path: PathBuf, what: String },
}

impl Plotfile {
    pub fn field_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Reads the plotfile in directory `dir`.
pub fn read_plotfile(dir: &Path) -> Result<Plotfile, PlotfileError> {
    let header_path = dir.join("Header");
    let text = read_text(&header_path)?;
    let bad = |what: String| PlotfileError::Format {
        path: header_path.clone(),
        what,
    };
    let mut lines = text.lines();
    let mut next = |what: &str| lines.next().ok_or_else(|| bad(format!("ends before {what}")));
    let version = next("the version")?;
    if version != "HyperCLaw-V1.1" {
        return Err(bad(format!("unknown plotfile version `{version}`")));
    }
    let parse_usize = |s: &str, what: &str| s.trim().parse::<usize>().map_err(|_| bad(format!("bad {what}: `{s}`")));
    let nfields = parse_usize(next("the field count")?, "field count")?;
    let mut names = Vec::with_capacity(nfields);
    for _ in 0..nfields {
        names.push(next("the field names")?.trim().to_string());
    }
    let dim = parse_usize(next("the dimension")?, "dimension")?;
    let floats = |s: &str, what: &str| -> Result<Vec<f64>, PlotfileError> {
        s.split_whitespace()
            .map(|x| x.parse::<f64>().map_err(|_| bad(format!("bad {what}: `{s}`"))))
            .collect()
    };
    let time = floats(next("the time")?, "time")?[0];
    let finest = parse_usize(next("the finest level")?, "finest level")?;
    let to3 = |v: Vec<f64>, fill: f64| {
        let mut a = [fill; 3];
        a[..v.len().min(3)].copy_from_slice(&v[..v.len().min(3)]);
        a
    };
    let prob_lo = to3(floats(next("prob_lo")?, "prob_lo")?, 0.0);
    let prob_hi = to3(floats(next("prob_hi")?, "prob_hi")?, 1.0);
    let ref_ratios: Vec<i64> = next("the refinement ratios")?
        .split_whitespace()
        .map(|x| x.parse().map_err(|_| bad(format!("bad refinement ratio `{x}`"))))
        .collect::<Result<_, _>>()?;
    let domains = parse_boxes(next("the level domains")?).map_err(bad)?;
    let steps: Vec<u64> = next("the level steps")?
        .split_whitespace()
        .map(|x| x.parse().map_err(|_| bad(format!("bad level step `{x}`"))))
        .collect::<Result<_, _>>()?;
    let mut dxs = Vec::new();
    for _ in 0..=finest {
        dxs.push(to3(floats(next("the cell sizes")?, "cell size")?, 1.0));
    }
    if domains.len() != finest + 1 || steps.len() != finest + 1 {
        return Err(bad("level count does not match the domains or steps".into()));
    }
    let mut levels = Vec::with_capacity(finest + 1);
    for lev in 0..=finest {
        let level_dir = dir.join(format!("Level_{lev}"));
        let (boxes, data) = read_level(&level_dir, nfields)?;
        levels.push(PlotfileLevel {
            domain: domains[lev],
            dx: dxs[lev],
            step: steps[lev],
            boxes,
            data,
        });
    }
    Ok(Plotfile {
        dim,
        names,
        time,
        prob_lo,
        prob_hi,
        ref_ratios,
        levels,
    })
}

fn read_text(path: &Path) -> Result<String, PlotfileError> {
    fs::read_to_string(path).map_err(|source| PlotfileError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses every `((lo) (hi) (type))` box on a line.
fn parse_boxes(line: &str) -> Result<Vec<IndexBox>, String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(start) = rest.find("((") {
        let end = rest[start..]
            .find("))")
            .ok_or_else(|| format!("unterminated box in `{line}`"))?
            + start;
        let inner = &rest[start + 1..end + 1];
        let tuples: Vec<Vec<i64>> = inner
            .split(')')
            .filter(|t| t.contains('('))
            .map(|t| {
                t.trim()
                    .trim_start_matches('(')
                    .split(',')
                    .map(|x| x.trim().parse::<i64>().map_err(|_| format!("bad box `{inner}`")))
                    .collect()
            })
            .collect::<Result<_, _>>()?;
        if tuples.len() < 2 {
            return Err(format!("bad box `{inner}`"));
        }
        let mut b = IndexBox::new([0; 3], [0; 3]);
        for (d, (lo, hi)) in tuples[0].iter().zip(&tuples[1]).take(3).enumerate() {
            b.lo[d] = *lo;
            b.hi[d] = *hi;
        }
        out.push(b);
        rest = &rest[end + 2..];
    }
    Ok(out)
}

type LevelContents = (Vec<IndexBox>, Vec<Array4<f64>>);

fn read_level(dir: &Path, nfields: usize) -> Result<LevelContents, PlotfileError> {
    let header_path = dir.join("Cell_H");
    let text = read_text(&header_path)?;
    let bad = |what: String| PlotfileError::Format {
        path: header_path.clone(),
        what,
    };
    let mut boxes = Vec::new();
    let mut fabs = Vec::new();
    for line in text.lines() {
        if line.starts_with("((") {
            boxes.extend(parse_boxes(line).map_err(bad)?);
        } else if let Some(rest) = line.strip_prefix("FabOnDisk: ") {
            let mut parts = rest.split_whitespace();
            let file = parts.next().ok_or_else(|| bad(format!("bad line `{line}`")))?;
            let offset: u64 = parts
                .next()
                .and_then(|o| o.parse().ok())
                .ok_or_else(|| bad(format!("bad line `{line}`")))?;
            fabs.push((file.to_string(), offset));
        }
    }
    if boxes.len() != fabs.len() {
        return Err(bad(format!("{} boxes but {} data entries", boxes.len(), fabs.len())));
    }
    let mut data = Vec::with_capacity(boxes.len());
    // The data files (one per writing rank), each read once.
    let mut files: std::collections::HashMap<String, Vec<u8>> = std::collections::HashMap::new();
    for (b, (file, offset)) in boxes.iter().zip(&fabs) {
        if !files.contains_key(file) {
            let path = dir.join(file);
            let mut bytes = Vec::new();
            fs::File::open(&path)
                .and_then(|mut f| f.read_to_end(&mut bytes))
                .map_err(|source| PlotfileError::Io { path, source })?;
            files.insert(file.clone(), bytes);
        }
        let bytes = &files[file];
        let data_path = dir.join(file);
        let fab_bad = |what: String| PlotfileError::Format {
            path: data_path.clone(),
            what,
        };
        let start = *offset as usize;
        let newline = bytes
            .get(start..)
            .and_then(|s| s.iter().position(|&c| c == b'\n'))
            .ok_or_else(|| fab_bad(format!("no FAB header at offset {start}")))?;
        let fab_header = String::from_utf8_lossy(&bytes[start..start + newline]).to_string();
        if !fab_header.starts_with("FAB ") || !fab_header.contains(LITTLE_ENDIAN_ORDER) {
            return Err(fab_bad(format!("unsupported FAB header `{fab_header}`")));
        }
        let ncell = b.num_cells() as usize;
        let begin = start + newline + 1;
        let end = begin + ncell * nfields * 8;
        let raw = bytes
            .get(begin..end)
            .ok_or_else(|| fab_bad(format!("truncated data for box {b}")))?;
        let values: Vec<f64> = raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("chunks of eight bytes")))
            .collect();
        let s = b.size();
        let arr = Array4::from_shape_vec((nfields, s[2] as usize, s[1] as usize, s[0] as usize), values)
            .expect("shape matches the value count");
        data.push(arr);
    }
    Ok((boxes, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_read_round_trips_every_value() {
        let geom = Geometry::new(2, [8, 4, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
        let boxes = vec![IndexBox::new([0, 0, 0], [3, 3, 0]), IndexBox::new([4, 0, 0], [7, 3, 0])];
        let data: Vec<Array4<f64>> = boxes
            .iter()
            .enumerate()
            .map(|(n, _)| {
                Array4::from_shape_fn((2, 1, 4, 4), |(c, _, j, i)| {
                    (n * 100 + c * 10 + j * 4 + i) as f64 + 0.25
                })
            })
            .collect();
        let names = vec!["density".to_string(), "pressure".to_string()];
        let dir = std::env::temp_dir().join(format!("amr_plot_test_{}", std::process::id()));
        let plt = dir.join("plt00000");
        write_plotfile(
            &plt,
            &PlotMeta {
                names: &names,
                time: 0.125,
                ref_ratios: &[],
                extra_files: vec![],
            },
            &[PlotLevel {
                geom: &geom,
                boxes: boxes.clone(),
                data: data.iter().cloned().map(Some).collect(),
                owners: vec![0; boxes.len()],
                step: 7,
            }],
            &Comm::single(),
        )
        .unwrap();
        // AMReX's spelling of little-endian doubles (yt reads the byte order from it).
        let raw = fs::read(plt.join("Level_0/Cell_D_00000")).unwrap();
        let header_end = raw.iter().position(|&c| c == b'\n').unwrap();
        let header = String::from_utf8_lossy(&raw[..header_end]).to_string();
        assert!(header.contains("(8 7 6 5 4 3 2 1)"), "{header}");
        assert_eq!(&raw[header_end + 1..header_end + 9], &0.25f64.to_le_bytes());
        let back = read_plotfile(&plt).unwrap();
        assert_eq!(back.dim, 2);
        assert_eq!(back.names, names);
        assert_eq!(back.time, 0.125);
        assert_eq!(back.levels[0].boxes, boxes);
        assert_eq!(back.levels[0].step, 7);
        assert_eq!(back.levels[0].dx[0], 0.25);
        assert_eq!(back.levels[0].data, data);
        fs::remove_dir_all(&dir).unwrap();
    }
}
