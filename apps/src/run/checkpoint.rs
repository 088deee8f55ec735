//! Checkpoints: when to write them, writing them (keeping the newest), and reading one
//! back for a restart.

use super::{io_error, RunError};
use crate::deck::Deck;
use amr::comm::Comm;
use amr::hierarchy::Hierarchy;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Reads a checkpoint and checks that the deck can continue it: the same geometry,
/// boundaries and physics (refinement and output settings may change).
pub(super) fn load_restart(path: &Path, deck: &Deck) -> Result<(amr::checkpoint::Checkpoint, Deck), RunError> {
    let chk = amr::checkpoint::read_checkpoint(path).map_err(Box::new)?;
    let (old, _) = crate::deck::parse_deck(&chk.deck, path, &[]).map_err(|e| RunError::Incompatible {
        path: path.to_path_buf(),
        what: format!("its deck does not parse: {e}"),
    })?;
    for (section, same) in [
        ("geometry", old.geometry == deck.geometry),
        ("boundaries", old.boundaries == deck.boundaries),
        ("physics", old.physics == deck.physics),
    ] {
        if !same {
            return Err(RunError::Incompatible {
                path: path.to_path_buf(),
                what: format!(
                    "the deck's `{section}` differs from the checkpointed run's, and a run cannot change it midway"
                ),
            });
        }
    }
    Ok((chk, old))
}

/// When to write checkpoints, and the newest ones kept.
pub(super) struct Checkpointer<'a> {
    every_steps: Option<u64>,
    every_time: Option<f64>,
    every_seconds: Option<f64>,
    keep: usize,
    dir: &'a Path,
    deck: &'a str,
    next_time: Option<f64>,
    last_wall: Instant,
    comm: Comm,
    /// Wall time spent writing checkpoints.
    pub time: Duration,
}

impl<'a> Checkpointer<'a> {
    pub fn new(deck: &Deck, dir: &'a Path, resolved: &'a str, time: f64, comm: Comm) -> Self {
        let o = &deck.output;
        Checkpointer {
            every_steps: o.checkpoint_every_steps,
            every_time: o.checkpoint_every_time,
            every_seconds: o.checkpoint_every_seconds,
            keep: o.checkpoint_keep,
            dir,
            deck: resolved,
            next_time: o
                .checkpoint_every_time
                .map(|every| ((time / every).floor() + 1.0) * every),
            last_wall: Instant::now(),
            comm,
            time: Duration::ZERO,
        }
    }

    /// Whether the step just taken is checkpointed (always the last one when the deck
    /// asks for checkpoints at all).
    pub fn due(&mut self, step: u64, time: f64, last_step: bool) -> bool {
        let any = self.every_steps.is_some() || self.every_time.is_some() || self.every_seconds.is_some();
        let by_steps = self.every_steps.is_some_and(|n| step % n == 0);
        let by_time = self.next_time.is_some_and(|t| time >= t);
        if by_time {
            let every = self.every_time.expect("by_time implies an interval");
            self.next_time = Some(((time / every).floor() + 1.0) * every);
        }
        // Wall clocks differ between ranks: all checkpoint when any one is due.
        let by_wall = self.every_seconds.is_some()
            && self.comm.any(
                self.every_seconds
                    .is_some_and(|s| self.last_wall.elapsed().as_secs_f64() >= s),
            );
        any && (by_steps || by_time || by_wall || last_step)
    }

    /// Writes `DIR/chkNNNNN.h5` and deletes all but the newest `keep` checkpoints.
    pub fn write(&mut self, h: &Hierarchy, step: u64, next_plot_time: Option<f64>) -> Result<PathBuf, RunError> {
        let t0 = Instant::now();
        let written = self.write_checkpoint(h, step, next_plot_time);
        self.time += t0.elapsed();
        written
    }

    fn write_checkpoint(&mut self, h: &Hierarchy, step: u64, next_plot_time: Option<f64>) -> Result<PathBuf, RunError> {
        let path = self.dir.join(format!("chk{step:05}.h5"));
        self.last_wall = Instant::now();
        // Gathered on rank 0, which writes the one file (serial HDF5: see ARCHITECTURE).
        let Some(hierarchy) = h.state() else {
            return Ok(path);
        };
        let chk = amr::checkpoint::Checkpoint {
            program_version: env!("CARGO_PKG_VERSION").to_string(),
            deck: self.deck.to_string(),
            step,
            next_plot_time,
            hierarchy,
        };
        amr::checkpoint::write_checkpoint(&path, &chk).map_err(Box::new)?;
        let mut existing: Vec<PathBuf> = std::fs::read_dir(self.dir)
            .map_err(io_error(self.dir))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                name.starts_with("chk") && name.ends_with(".h5")
            })
            .collect();
        existing.sort();
        let excess = existing.len().saturating_sub(self.keep);
        for old in &existing[..excess] {
            std::fs::remove_file(old).map_err(io_error(old))?;
        }
        Ok(path)
    }
}
