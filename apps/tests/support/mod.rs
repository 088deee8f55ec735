//! What the program's tests share: scratch folders, running the `amr` binary, and
//! hand-made plotfiles and PNG reading. Each test file uses a part of it.
#![allow(dead_code)]

use amr::comm::Comm;
use amr::geometry::{Geometry, IndexBox};
use amr::plotfile::{write_plotfile, PlotLevel, PlotMeta};
use ndarray::Array4;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A test's scratch folder: removed when the test passes, kept when it fails.
pub struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

/// An empty scratch folder `name` under the system temp folder.
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("amr-apps-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// Runs the `amr` program with `args`.
pub fn amr<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amr"))
        .args(args)
        .output()
        .expect("amr runs")
}

/// The program's standard error, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

/// A level of a hand-made plotfile: its geometry, its boxes and the value of each field
/// at a cell (i, j) of the level.
pub type Level<'a> = (Geometry, Vec<IndexBox>, &'a dyn Fn(usize, i64, i64) -> f64);

/// Writes a 2-D plotfile with fields `names` (ratio 2 between levels).
pub fn write(dir: &Path, time: f64, names: &[&str], levels: &[Level], extra: Vec<(String, String)>) {
    let plot_levels: Vec<PlotLevel> = levels
        .iter()
        .map(|(geom, boxes, value)| PlotLevel {
            geom,
            boxes: boxes.clone(),
            data: boxes
                .iter()
                .map(|b| {
                    let s = b.size();
                    Some(Array4::from_shape_fn(
                        (names.len(), 1, s[1] as usize, s[0] as usize),
                        |(c, _, j, i)| value(c, b.lo[0] + i as i64, b.lo[1] + j as i64),
                    ))
                })
                .collect(),
            owners: vec![0; boxes.len()],
            step: 0,
        })
        .collect();
    let names: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    let meta = PlotMeta {
        names: &names,
        time,
        ref_ratios: &vec![2; levels.len().saturating_sub(1)],
        extra_files: extra,
    };
    write_plotfile(dir, &meta, &plot_levels, &Comm::single()).unwrap();
}

/// Width, height and RGB bytes of a PNG file.
pub fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height, buf)
}
