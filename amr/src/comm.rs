//! The framework's one communication layer between processes (ranks).
//!
//! Every rank holds the whole box layout of every level (clustering is deterministic, so
//! all ranks build the same boxes from the same tags) and the data of the patches it
//! owns. Everything that crosses ranks goes through [`Communicator`]: the same-level
//! ghost exchange, coarse-fine sources, flux-register contributions, average-down, tag
//! gathering, time-step and diagnostic reductions, and the gathers of the I/O.
//!
//! One primitive carries almost all of it: [`Communicator::exchange`], in which every
//! rank sends one buffer to every rank (possibly empty) and receives one from each, all
//! ranks calling together (MPI's all-to-all with varying counts). Reductions are built
//! on gathers and folded in rank order on every rank, so their results do not depend on
//! the reduction tree of an MPI library and are the same bits on every rank count.
//!
//! [`SingleProcess`] is the in-process back-end (one rank, no copies beyond what a
//! caller asks); the `mpi` cargo feature adds [`mpi_backend::MpiCommunicator`].

use std::fmt;
use std::sync::Arc;

/// Processes working on one hierarchy; see the module documentation.
pub trait Communicator: Send + Sync {
    /// This process's rank, `0..size()`.
    fn rank(&self) -> usize;

    /// The number of ranks.
    fn size(&self) -> usize;

    /// All ranks call together: `outgoing[r]` goes to rank `r` (one entry per rank);
    /// returns what every rank sent here, `incoming[r]` from rank `r`.
    fn exchange(&self, outgoing: Vec<Vec<f64>>) -> Vec<Vec<f64>>;

    /// [`Communicator::exchange`] for integers (counts, indices, tagged cells).
    fn exchange_u64(&self, outgoing: Vec<Vec<u64>>) -> Vec<Vec<u64>>;

    /// All ranks call together: every rank's `mine`, in rank order.
    fn all_gather(&self, mine: &[f64]) -> Vec<Vec<f64>> {
        self.exchange(vec![mine.to_vec(); self.size()])
    }

    /// [`Communicator::all_gather`] for integers.
    fn all_gather_u64(&self, mine: &[u64]) -> Vec<Vec<u64>> {
        self.exchange_u64(vec![mine.to_vec(); self.size()])
    }

    /// The minimum of `x` over ranks (the same bits on every rank).
    fn min(&self, x: f64) -> f64 {
        self.all_gather(&[x]).iter().map(|v| v[0]).fold(f64::INFINITY, f64::min)
    }

    /// Wall time this rank has spent in exchanges with other ranks (waiting included).
    fn seconds_communicating(&self) -> f64 {
        0.0
    }

    /// Whether `flag` holds on any rank.
    fn any(&self, flag: bool) -> bool {
        self.all_gather_u64(&[flag as u64]).iter().any(|v| v[0] != 0)
    }
}

/// Moves blocks of values between ranks, all ranks calling together with the same
/// list: block `b` (of `0..n`) goes from rank `from(b)` to rank `to(b)` and has `len(b)`
/// values. This rank packs the blocks it sends (`pack(b, out)` appends their values) and
/// receives the blocks sent to it (`unpack(b, values)`), both in the order of the list,
/// which is how the sender's packing meets the receiver's unpacking without any other
/// message. Blocks whose both ends are this rank are packed and unpacked here.
pub fn route(
    comm: &Comm,
    n: usize,
    from: impl Fn(usize) -> usize,
    to: impl Fn(usize) -> usize,
    len: impl Fn(usize) -> usize,
    mut pack: impl FnMut(usize, &mut Vec<f64>),
    mut unpack: impl FnMut(usize, &[f64]),
) {
    let me = comm.rank();
    let mut outgoing = vec![Vec::new(); comm.size()];
    let mut here = Vec::new();
    for b in 0..n {
        if from(b) != me {
            continue;
        }
        if to(b) == me {
            here.clear();
            pack(b, &mut here);
            unpack(b, &here);
        } else {
            pack(b, &mut outgoing[to(b)]);
        }
    }
    if comm.size() == 1 {
        return;
    }
    let incoming = comm.exchange(outgoing);
    let mut read = vec![0usize; comm.size()];
    for b in 0..n {
        let src = from(b);
        if to(b) != me || src == me {
            continue;
        }
        let k = len(b);
        unpack(b, &incoming[src][read[src]..read[src] + k]);
        read[src] += k;
    }
}

/// A shared handle to the communicator, cheap to clone into every level.
#[derive(Clone)]
pub struct Comm(pub Arc<dyn Communicator>);

impl Comm {
    /// The in-process communicator: one rank.
    pub fn single() -> Self {
        Comm(Arc::new(SingleProcess))
    }
}

impl std::ops::Deref for Comm {
    type Target = dyn Communicator;

    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl Default for Comm {
    fn default() -> Self {
        Comm::single()
    }
}

impl fmt::Debug for Comm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Comm(rank {} of {})", self.rank(), self.size())
    }
}

/// One process: every exchange returns what it was given.
#[derive(Clone, Copy, Debug, Default)]
pub struct SingleProcess;

impl Communicator for SingleProcess {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn exchange(&self, outgoing: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        assert_eq!(outgoing.len(), 1, "one buffer per rank");
        outgoing
    }

    fn exchange_u64(&self, outgoing: Vec<Vec<u64>>) -> Vec<Vec<u64>> {
        assert_eq!(outgoing.len(), 1, "one buffer per rank");
        outgoing
    }
}

#[cfg(feature = "mpi")]
pub mod mpi_backend {
    //! The MPI back-end (rsmpi). MPI is initialised with `MPI_THREAD_SERIALIZED`: the
    //! driver runs on a rayon worker thread, not always the main one, but only one
    //! thread calls MPI at a time (never from inside a parallel loop).

    use super::Communicator;
    use mpi::datatype::{Partition, PartitionMut};
    use mpi::topology::Communicator as _;
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::{CommunicatorCollectives, Equivalence};
    use mpi::Count;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::time::Instant;

    /// The world communicator of an MPI run; dropping the universe finalises MPI.
    pub struct MpiCommunicator {
        world: SimpleCommunicator,
        _universe: mpi::environment::Universe,
        /// Nanoseconds spent in all-to-all exchanges.
        busy: AtomicU64,
    }

    // SAFETY: MPI is initialised with MPI_THREAD_SERIALIZED, which allows calls from
    // any thread as long as they do not overlap; the framework makes every call from the
    // one driver thread at a time (see the module documentation).
    unsafe impl Send for MpiCommunicator {}
    unsafe impl Sync for MpiCommunicator {}

    impl MpiCommunicator {
        /// Initialises MPI; `None` if it was initialised already or the library cannot
        /// give serialised threading.
        pub fn init() -> Option<Self> {
            let (universe, threading) = mpi::initialize_with_threading(mpi::Threading::Serialized)?;
            if threading < mpi::Threading::Serialized {
                return None;
            }
            Some(MpiCommunicator {
                world: universe.world(),
                _universe: universe,
                busy: AtomicU64::new(0),
            })
        }

        fn all_to_all<T: Equivalence + Copy + Default>(&self, outgoing: Vec<Vec<T>>) -> Vec<Vec<T>> {
            let start = Instant::now();
            let n = self.world.size() as usize;
            assert_eq!(outgoing.len(), n, "one buffer per rank");
            let send_counts: Vec<Count> = outgoing.iter().map(|v| v.len() as Count).collect();
            let mut recv_counts = vec![0 as Count; n];
            self.world.all_to_all_into(&send_counts[..], &mut recv_counts[..]);
            let displacements = |counts: &[Count]| -> Vec<Count> {
                counts
                    .iter()
                    .scan(0, |acc, &c| {
                        let d = *acc;
                        *acc += c;
                        Some(d)
                    })
                    .collect()
            };
            let send: Vec<T> = outgoing.into_iter().flatten().collect();
            let mut recv = vec![T::default(); recv_counts.iter().map(|&c| c as usize).sum()];
            {
                let send_displs = displacements(&send_counts);
                let send_part = Partition::new(&send[..], &send_counts[..], &send_displs[..]);
                let recv_displs = displacements(&recv_counts);
                let mut recv_part = PartitionMut::new(&mut recv[..], &recv_counts[..], &recv_displs[..]);
                self.world.all_to_all_varcount_into(&send_part, &mut recv_part);
            }
            let mut out = Vec::with_capacity(n);
            let mut rest = &recv[..];
            for &c in &recv_counts {
                let (mine, after) = rest.split_at(c as usize);
                out.push(mine.to_vec());
                rest = after;
            }
            self.busy
                .fetch_add(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
            out
        }
    }

    impl Communicator for MpiCommunicator {
        fn rank(&self) -> usize {
            self.world.rank() as usize
        }

        fn size(&self) -> usize {
            self.world.size() as usize
        }

        fn exchange(&self, outgoing: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
            self.all_to_all(outgoing)
        }

        fn exchange_u64(&self, outgoing: Vec<Vec<u64>>) -> Vec<Vec<u64>> {
            self.all_to_all(outgoing)
        }

        fn seconds_communicating(&self) -> f64 {
            self.busy.load(Ordering::Relaxed) as f64 * 1e-9
        }
    }
}
