//! Checkpoints in HDF5: everything a bit-identical continuation needs.
//!
//! One file per checkpoint. Root attributes: `format_version`, `program_version`, the
//! resolved deck (`deck`) and the driver's counters; per level a group `level_N` with
//! its times and step count, `boxes` (n x 6 cell indices) and `data` (every patch's
//! valid cells, patch after patch, in storage order). Every dataset carries an FNV-1a
//! checksum of its bytes, verified on read, and the attributes (deck text, counters,
//! times) one checksum together (`attributes_checksum`, from format version 2 on), so
//! that no value a restart reads goes unchecked. A file is written under a temporary name,
//! flushed to disk and renamed, so a crash mid-write never leaves a damaged checkpoint
//! under a checkpoint's name.

use crate::geometry::IndexBox;
use hdf5::types::VarLenUnicode;
use ndarray::Array4;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Version of the layout below. Version 1 had no `attributes_checksum`; its files are
/// still read (their datasets are verified, their attributes cannot be); a reader
/// refuses any other version.
pub const FORMAT_VERSION: u32 = 2;

/// The oldest format version this program reads.
const OLDEST_READABLE_VERSION: u32 = 1;

/// One level as stored.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelState {
    pub boxes: Vec<IndexBox>,
    /// Valid cells of each patch, shape `(ncomp, nz, ny, nx)`.
    pub data: Vec<Array4<f64>>,
    pub t_old: f64,
    pub t_new: f64,
    pub steps: u64,
}

/// The hierarchy's state between two level-0 steps.
#[derive(Clone, Debug, PartialEq)]
pub struct HierarchyState {
    pub levels: Vec<LevelState>,
    pub steps_per_level: Vec<u64>,
    pub cell_updates_per_level: Vec<u64>,
    pub last_regrid: Vec<Option<f64>>,
    pub regrids: u64,
    pub tag_counts: BTreeMap<String, Vec<u64>>,
}

/// A whole checkpoint: the hierarchy plus what the driver needs to go on.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    pub program_version: String,
    /// The resolved deck of the run that wrote it.
    pub deck: String,
    /// Level-0 steps taken.
    pub step: u64,
    /// Time of the next plotfile the deck asks for by time, if any.
    pub next_plot_time: Option<f64>,
    pub hierarchy: HierarchyState,
}

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
#[error("{}: {what}", path.display())]
pub struct CheckpointError {
    pub path: PathBuf,
    pub what: String,
}

/// FNV-1a, 64 bits, over the little-endian bytes of the values: cheap, and any flipped
/// or truncated byte changes it.
pub fn checksum(values: impl IntoIterator<Item = u64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Checksum of every value of a checkpoint stored as an attribute rather than in a
/// verified dataset: the texts (length, then bytes), the counters and the level times.
fn attributes_checksum(chk: &Checkpoint) -> u64 {
    fn text(s: &str) -> impl Iterator<Item = u64> + '_ {
        std::iter::once(s.len() as u64).chain(s.bytes().map(u64::from))
    }
    let h = &chk.hierarchy;
    let tag_names: Vec<&str> = h.tag_counts.keys().map(|k| k.as_str()).collect();
    let tag_names = tag_names.join("\n");
    let counters = [
        chk.step,
        chk.next_plot_time.unwrap_or(f64::NAN).to_bits(),
        h.regrids,
        h.levels.len() as u64,
    ];
    let levels = h.levels.iter().flat_map(|level| {
        let ncomp = level.data.first().map_or(0, |a| a.shape()[0]) as u64;
        [level.t_old.to_bits(), level.t_new.to_bits(), level.steps, ncomp]
    });
    checksum(
        text(&chk.program_version)
            .chain(text(&chk.deck))
            .chain(counters)
            .chain(text(&tag_names))
            .chain(levels),
    )
}

/// A value whose 64 bits the checksum reads.
trait Bits: hdf5::H5Type + Copy {
    fn bits(self) -> u64;
}

impl Bits for u64 {
    fn bits(self) -> u64 {
        self
    }
}

impl Bits for i64 {
    fn bits(self) -> u64 {
        self as u64
    }
}

impl Bits for f64 {
    fn bits(self) -> u64 {
        self.to_bits()
    }
}

/// Writes dataset `name` of `group` with its checksum attribute.
fn write_verified<T: Bits>(group: &hdf5::Group, name: &str, v: &[T]) -> hdf5::Result<hdf5::Dataset> {
    let ds = group.new_dataset_builder().with_data(v).create(name)?;
    ds.new_attr::<u64>()
        .create("checksum")?
        .write_scalar(&checksum(v.iter().map(|x| x.bits())))?;
    Ok(ds)
}

/// Reads dataset `label` (`name` within `group`) and checks it against its checksum.
fn read_verified<T: Bits>(
    group: &hdf5::Group,
    name: &str,
    label: &str,
    err: &dyn Fn(String) -> CheckpointError,
) -> Result<(Vec<T>, hdf5::Dataset), CheckpointError> {
    let ds = group
        .dataset(name)
        .map_err(|_| err(format!("missing dataset `{label}`")))?;
    let v: Vec<T> = ds.read_raw().map_err(|e| err(format!("reading `{label}`: {e}")))?;
    let stored = ds
        .attr("checksum")
        .and_then(|a| a.read_scalar::<u64>())
        .map_err(|_| err(format!("dataset `{label}` has no checksum")))?;
    if stored != checksum(v.iter().map(|x| x.bits())) {
        return Err(err(format!(
            "checksum mismatch in dataset `{label}`: the file is damaged"
        )));
    }
    Ok((v, ds))
}

/// Writes `chk` to `path` (through `path` + ".tmp", synced, then renamed).
pub fn write_checkpoint(path: &Path, chk: &Checkpoint) -> Result<(), CheckpointError> {
    let err = |what: String| CheckpointError {
        path: path.to_path_buf(),
        what,
    };
    let tmp = path.with_extension("h5.tmp");
    write_file(&tmp, chk).map_err(|e| err(format!("writing: {e}")))?;
    std::fs::File::open(&tmp)
        .and_then(|f| f.sync_all())
        .map_err(|e| err(format!("flushing: {e}")))?;
    std::fs::rename(&tmp, path).map_err(|e| err(format!("renaming the finished file: {e}")))?;
    if let Some(dir) = path.parent() {
        // Make the rename itself durable.
        let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
    }
    Ok(())
}

fn text(s: &str) -> VarLenUnicode {
    s.parse().expect("text without NUL bytes")
}

fn write_file(path: &Path, chk: &Checkpoint) -> hdf5::Result<()> {
    let f = hdf5::File::create(path)?;
    f.new_attr::<u32>()
        .create("format_version")?
        .write_scalar(&FORMAT_VERSION)?;
    f.new_attr::<VarLenUnicode>()
        .create("program_version")?
        .write_scalar(&text(&chk.program_version))?;
    f.new_attr::<VarLenUnicode>()
        .create("deck")?
        .write_scalar(&text(&chk.deck))?;
    f.new_attr::<u64>().create("step")?.write_scalar(&chk.step)?;
    f.new_attr::<f64>()
        .create("next_plot_time")?
        .write_scalar(&chk.next_plot_time.unwrap_or(f64::NAN))?;
    let h = &chk.hierarchy;
    f.new_attr::<u64>().create("regrids")?.write_scalar(&h.regrids)?;
    f.new_attr::<u64>()
        .create("finest_level")?
        .write_scalar(&(h.levels.len() as u64 - 1))?;
    write_verified(&f, "steps_per_level", &h.steps_per_level)?;
    write_verified(&f, "cell_updates_per_level", &h.cell_updates_per_level)?;
    let last: Vec<f64> = h.last_regrid.iter().map(|t| t.unwrap_or(f64::NAN)).collect();
    write_verified(&f, "last_regrid", &last)?;
    let names: Vec<&str> = h.tag_counts.keys().map(|k| k.as_str()).collect();
    f.new_attr::<VarLenUnicode>()
        .create("tag_names")?
        .write_scalar(&text(&names.join("\n")))?;
    let counts: Vec<u64> = h.tag_counts.values().flatten().copied().collect();
    write_verified(&f, "tag_counts", &counts)?;
    for (l, level) in h.levels.iter().enumerate() {
        let g = f.create_group(&format!("level_{l}"))?;
        g.new_attr::<f64>().create("t_old")?.write_scalar(&level.t_old)?;
        g.new_attr::<f64>().create("t_new")?.write_scalar(&level.t_new)?;
        g.new_attr::<u64>().create("steps")?.write_scalar(&level.steps)?;
        let boxes: Vec<i64> = level
            .boxes
            .iter()
            .flat_map(|b| b.lo.iter().chain(&b.hi).copied())
            .collect();
        write_verified(&g, "boxes", &boxes)?;
        let data: Vec<f64> = level.data.iter().flat_map(|a| a.iter().copied()).collect();
        let ds = write_verified(&g, "data", &data)?;
        let ncomp = level.data.first().map_or(0, |a| a.shape()[0]) as u64;
        ds.new_attr::<u64>().create("ncomp")?.write_scalar(&ncomp)?;
    }
    f.new_attr::<u64>()
        .create("attributes_checksum")?
        .write_scalar(&attributes_checksum(chk))?;
    f.flush()?;
    Ok(())
}

/// Reads and verifies the checkpoint at `path`.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let err = |what: String| CheckpointError {
        path: path.to_path_buf(),
        what,
    };
    if !path.is_file() {
        return Err(err("no such checkpoint file".into()));
    }
    // The library's own error stack print would duplicate our message.
    hdf5::silence_errors(true);
    let file =
        hdf5::File::open(path).map_err(|e| err(format!("not a readable HDF5 file (truncated or damaged?): {e}")))?;
    let attr_u64 = |name: &str| -> Result<u64, CheckpointError> {
        file.attr(name)
            .and_then(|a| a.read_scalar::<u64>())
            .map_err(|_| err(format!("missing or unreadable attribute `{name}`")))
    };
    let version = file
        .attr("format_version")
        .and_then(|a| a.read_scalar::<u32>())
        .map_err(|_| err("missing attribute `format_version`: not a checkpoint of this program".into()))?;
    if !(OLDEST_READABLE_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(err(format!(
            "checkpoint format version {version}; this program reads versions \
             {OLDEST_READABLE_VERSION} to {FORMAT_VERSION}"
        )));
    }
    let attr_text = |name: &str| -> Result<String, CheckpointError> {
        file.attr(name)
            .and_then(|a| a.read_scalar::<VarLenUnicode>())
            .map(|s| s.as_str().to_string())
            .map_err(|_| err(format!("missing or unreadable attribute `{name}`")))
    };
    let program_version = attr_text("program_version")?;
    let deck = attr_text("deck")?;
    let step = attr_u64("step")?;
    let next_plot_time = file
        .attr("next_plot_time")
        .and_then(|a| a.read_scalar::<f64>())
        .map_err(|_| err("missing attribute `next_plot_time`".into()))?;
    let regrids = attr_u64("regrids")?;
    let finest = attr_u64("finest_level")? as usize;
    let steps_per_level = read_verified::<u64>(&file, "steps_per_level", "steps_per_level", &err)?.0;
    let cell_updates_per_level =
        read_verified::<u64>(&file, "cell_updates_per_level", "cell_updates_per_level", &err)?.0;
    let last_regrid = read_verified::<f64>(&file, "last_regrid", "last_regrid", &err)?
        .0
        .into_iter()
        .map(|t| (!t.is_nan()).then_some(t))
        .collect();
    let names = attr_text("tag_names")?;
    let counts = read_verified::<u64>(&file, "tag_counts", "tag_counts", &err)?.0;
    let names: Vec<&str> = if names.is_empty() {
        Vec::new()
    } else {
        names.split('\n').collect()
    };
    let per = if names.is_empty() {
        0
    } else {
        counts.len() / names.len()
    };
    let tag_counts = names
        .iter()
        .enumerate()
        .map(|(n, name)| (name.to_string(), counts[n * per..(n + 1) * per].to_vec()))
        .collect();
    let mut levels = Vec::with_capacity(finest + 1);
    for l in 0..=finest {
        let gname = format!("level_{l}");
        let g = file
            .group(&gname)
            .map_err(|_| err(format!("missing group `{gname}`")))?;
        let attr_f64 = |name: &str| {
            g.attr(name)
                .and_then(|a| a.read_scalar::<f64>())
                .map_err(|_| err(format!("missing attribute `{gname}/{name}`")))
        };
        let (t_old, t_new) = (attr_f64("t_old")?, attr_f64("t_new")?);
        let steps = g
            .attr("steps")
            .and_then(|a| a.read_scalar::<u64>())
            .map_err(|_| err(format!("missing attribute `{gname}/steps`")))?;
        let (raw, _) = read_verified::<i64>(&g, "boxes", &format!("{gname}/boxes"), &err)?;
        let boxes: Vec<IndexBox> = raw
            .chunks_exact(6)
            .map(|c| IndexBox::new([c[0], c[1], c[2]], [c[3], c[4], c[5]]))
            .collect();
        let (values, data_ds) = read_verified::<f64>(&g, "data", &format!("{gname}/data"), &err)?;
        let ncomp = data_ds
            .attr("ncomp")
            .and_then(|a| a.read_scalar::<u64>())
            .map_err(|_| err(format!("missing attribute `{gname}/data/ncomp`")))? as usize;
        let expected: usize = boxes.iter().map(|b| b.num_cells() as usize * ncomp).sum();
        if expected != values.len() {
            return Err(err(format!(
                "`{gname}/data` has {} values, its boxes need {expected}",
                values.len()
            )));
        }
        let mut data = Vec::with_capacity(boxes.len());
        let mut at = 0;
        for b in &boxes {
            let s = b.size();
            let n = b.num_cells() as usize * ncomp;
            let arr = Array4::from_shape_vec(
                (ncomp, s[2] as usize, s[1] as usize, s[0] as usize),
                values[at..at + n].to_vec(),
            )
            .expect("size checked above");
            data.push(arr);
            at += n;
        }
        levels.push(LevelState {
            boxes,
            data,
            t_old,
            t_new,
            steps,
        });
    }
    let chk = Checkpoint {
        program_version,
        deck,
        step,
        next_plot_time: (!next_plot_time.is_nan()).then_some(next_plot_time),
        hierarchy: HierarchyState {
            levels,
            steps_per_level,
            cell_updates_per_level,
            last_regrid,
            regrids,
            tag_counts,
        },
    };
    if version >= 2 {
        let stored = attr_u64("attributes_checksum")?;
        if stored != attributes_checksum(&chk) {
            return Err(err(
                "checksum mismatch in the attributes (deck, counters or level times): the file is damaged".into(),
            ));
        }
    }
    Ok(chk)
}
