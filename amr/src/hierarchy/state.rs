//! The state a checkpoint stores (`state`), and a hierarchy continuing from it
//! (`from_state`, which a restart and the rollback of a failed step both use).

use super::{Boundaries, Comm, Geometry, Hierarchy, HierarchyError, PhysicsModule, RefinementParams};

impl<'a> Hierarchy<'a> {
    /// The state a checkpoint stores (valid cells only; ghost cells are refilled).
    /// Collective: the data are gathered on rank 0; the other ranks get `None`.
    pub fn state(&self) -> Option<crate::checkpoint::HierarchyState> {
        let ncomp = self.comps.len();
        let mut levels = Vec::new();
        for lev in &self.levels {
            let local = (0..lev.level.patches.len())
                .map(|i| {
                    lev.level
                        .is_local(i)
                        .then(|| lev.level.patches[i].valid_view().to_owned())
                })
                .collect();
            let data = lev.level.gather_to_root(local, ncomp);
            levels.push(data.map(|data| crate::checkpoint::LevelState {
                boxes: lev.level.boxes(),
                data,
                t_old: lev.t_old,
                t_new: lev.t_new,
                steps: lev.steps,
            }));
        }
        let levels = levels.into_iter().collect::<Option<Vec<_>>>()?;
        Some(crate::checkpoint::HierarchyState {
            levels,
            steps_per_level: self.steps_per_level.clone(),
            cell_updates_per_level: self.cell_updates_per_level.clone(),
            last_regrid: self.last_regrid.clone(),
            regrids: self.regrids,
            tag_counts: self.tag_counts.clone(),
        })
    }

    /// A hierarchy continuing from a checkpointed state. `params` may differ from the
    /// run that wrote it (more or fewer levels, other criteria); levels above the new
    /// `max_level` are dropped, and the caller regrids when the refinement changed.
    pub fn from_state(
        geom0: Geometry,
        params: RefinementParams,
        physics: &'a dyn PhysicsModule,
        bcs: Boundaries,
        comm: Comm,
        state: crate::checkpoint::HierarchyState,
    ) -> Result<Self, HierarchyError> {
        let mut h = Self::empty(geom0, params, physics, bcs, comm)?;
        let keep = state.levels.len().min(h.params.max_level + 1);
        for (l, ls) in state.levels.into_iter().take(keep).enumerate() {
            let mut level = h.new_level(l, &ls.boxes);
            let me = h.comm.rank();
            for ((p, a), _) in level
                .patches
                .iter_mut()
                .zip(&ls.data)
                .zip(&level.owners)
                .filter(|(_, &o)| o == me)
            {
                p.valid_view_mut().assign(a);
            }
            let mut wrapped = h.wrap_level(level, ls.t_new);
            (wrapped.t_old, wrapped.steps) = (ls.t_old, ls.steps);
            h.levels.push(wrapped);
            if l > 0 {
                h.rebuild_links(l)?;
            }
        }
        let n = h.params.max_level + 1;
        let fit = |mut v: Vec<u64>| {
            v.resize(n.max(v.len()), 0);
            v
        };
        h.steps_per_level = fit(state.steps_per_level);
        h.cell_updates_per_level = fit(state.cell_updates_per_level);
        h.last_regrid = state.last_regrid;
        h.last_regrid.resize(n.max(h.last_regrid.len()), None);
        h.regrids = state.regrids;
        for (name, counts) in state.tag_counts {
            if let Some(c) = h.tag_counts.get_mut(&name) {
                for (a, b) in c.iter_mut().zip(counts) {
                    *a = b;
                }
            }
        }
        Ok(h)
    }
}
