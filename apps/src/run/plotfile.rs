//! Plotfiles of the run's state: every level, the plot fields and optionally the tags.

use super::{io_error, RunError};
use crate::deck::Deck;
use amr::hierarchy::Hierarchy;
use amr::physics::PhysicsModule;
use amr::plotfile::{write_plotfile, PlotLevel, PlotMeta};
use ndarray::Array4;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Writes plotfiles of the current state, with provenance beside the data, and keeps
/// the list of those written and the time spent writing them.
pub(super) struct PlotWriter<'a> {
    dir: &'a Path,
    resolved: &'a str,
    title: &'a str,
    plot_tags: bool,
    /// The names of the `material` field's indices, one a line, for a module that has
    /// that field (written as `material_names` beside the `Header`).
    material_names: Option<String>,
    /// Every plotfile written, in order.
    pub written: Vec<PathBuf>,
    /// Wall time spent writing them.
    pub time: Duration,
}

impl<'a> PlotWriter<'a> {
    pub fn new(dir: &'a Path, resolved: &'a str, deck: &'a Deck) -> Self {
        PlotWriter {
            dir,
            resolved,
            title: &deck.title,
            plot_tags: deck.amr.plot_tags,
            material_names: crate::modules::of(&deck.physics)
                .material_names()
                .map(|names| names.join("\n") + "\n"),
            written: Vec::new(),
            time: Duration::ZERO,
        }
    }

    /// Writes `DIR/pltNNNNN` (the level-0 step) of the current state.
    pub fn write(&mut self, h: &mut Hierarchy, physics: &dyn PhysicsModule) -> Result<PathBuf, RunError> {
        let t0 = Instant::now();
        let path = self.write_plotfile(h, physics)?;
        self.time += t0.elapsed();
        self.written.push(path.clone());
        Ok(path)
    }

    fn write_plotfile(&self, h: &mut Hierarchy, physics: &dyn PhysicsModule) -> Result<PathBuf, RunError> {
        let mut names = physics.plot_fields();
        let nphys = names.len();
        let time = h.time();
        let tag_names: Vec<String> = if self.plot_tags {
            h.params.criteria.iter().map(|c| c.name.clone()).collect()
        } else {
            Vec::new()
        };
        names.extend(tag_names.iter().map(|n| format!("tag_{n}")));
        let mut tags_per_level = Vec::new();
        for l in 0..h.levels.len() {
            tags_per_level.push(if tag_names.is_empty() {
                Vec::new()
            } else {
                h.fill_ghosts(l, time);
                h.evaluate_criteria(l, time).map_err(|e| RunError::Setup(Box::new(e)))?
            });
        }
        let mut levels = Vec::new();
        for (l, tags) in tags_per_level.iter().enumerate() {
            let level = &h.levels[l].level;
            let local: Vec<Option<Array4<f64>>> = level
                .patches
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    if !level.is_local(i) {
                        return None;
                    }
                    let s = p.valid.size();
                    let mut out = Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
                    physics.derive_plot_fields(p, &p.valid, &mut out);
                    for (n, name) in tag_names.iter().enumerate() {
                        if let Some(flags) = tags.iter().find(|c| c.name == *name).map(|c| &c.per_patch) {
                            let slot = out.index_axis_mut(ndarray::Axis(0), nphys + n);
                            for (v, f) in slot.into_iter().zip(&flags[i]) {
                                *v = if *f { 1.0 } else { 0.0 };
                            }
                        }
                    }
                    Some(out)
                })
                .collect();
            levels.push(PlotLevel {
                geom: &h.geoms[l],
                boxes: level.boxes(),
                data: local,
                owners: level.owners.clone(),
                step: h.steps_per_level[l],
            });
        }
        let step = h.steps_per_level[0];
        let path = self.dir.join(format!("plt{step:05}"));
        let job_info = format!(
            "==== AMReX-layout plotfile written by amr {} ====\ntitle = {}\nstep = {step}\ntime = {time:.17e}\nthreads = {}\n",
            env!("CARGO_PKG_VERSION"),
            self.title,
            rayon::current_num_threads()
        );
        let meta = PlotMeta {
            names: &names,
            time,
            ref_ratios: &h.params.ref_ratios,
            extra_files: [
                ("job_info".to_string(), job_info),
                ("inputs.ron".into(), self.resolved.to_string()),
            ]
            .into_iter()
            .chain(
                self.material_names
                    .clone()
                    .map(|names| ("material_names".into(), names)),
            )
            .collect(),
        };
        // Every rank writes its patches; rank 0 also the headers.
        write_plotfile(&path, &meta, &levels, &h.comm).map_err(io_error(&path))?;
        Ok(path)
    }
}
