//! How a run ends when something goes wrong that the physics does not report as an
//! unphysical state: a panic inside a step (a broken invariant of the framework, a
//! worker thread's panic) or an error writing output. It ends the way an unphysical
//! state does: a message naming the step, the level and what failed, the last good
//! state written as a plotfile and a checkpoint, and an exit code of its own.

use amr::component::ComponentInfo;
use amr::patch::Patch;
use amr::physics::{BadCell, FaceFluxes, PatchGeometry, PhysicsModule};
use ndarray::Array4;
use std::any::Any;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// Exit codes of the program: one per way `amr run` can end early, `amr compare`'s
/// for a difference above the tolerance and `amr study`'s for a failed variant.
pub mod exit_code {
    /// Bad input: a deck, a material file, a checkpoint to restart from.
    pub const INPUT: u8 = 1;
    /// A step produced an unphysical state (NaN, negative density...).
    pub const UNPHYSICAL: u8 = 3;
    /// A step failed inside the program (a panic).
    pub const INTERNAL: u8 = 4;
    /// A plotfile or checkpoint could not be written.
    pub const OUTPUT: u8 = 5;
    /// `amr compare`: a field's difference exceeds the tolerance (distinct from bad
    /// input, so that a CI job tells a changed result from a missing file).
    pub const ABOVE_TOLERANCE: u8 = 6;
    /// `amr study`: the table was written, but a variant failed or was not measured.
    pub const STUDY_INCOMPLETE: u8 = 7;
    /// Stopped by SIGINT or SIGTERM after writing a checkpoint (the shell's code for a
    /// SIGINT).
    pub const INTERRUPTED: u8 = 130;
}

/// The message and location of the last panic, kept by [`capture_panics`]'s hook.
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Installs a panic hook that keeps each panic's message and location for the run's
/// error message, instead of printing a thread's report in the middle of the run. With
/// `RUST_BACKTRACE` set the default report (with its backtrace) is printed as well.
pub fn capture_panics() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let location = info
            .location()
            .map_or(String::new(), |l| format!(" (at {}:{})", l.file(), l.line()));
        let text = format!("{}{location}", payload_text(info.payload()));
        *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(text);
        if std::env::var_os("RUST_BACKTRACE").is_some() {
            default(info);
        }
    }));
}

/// What a caught panic said: the hook's message with its location when
/// [`capture_panics`] is installed, else the payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    LAST_PANIC
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .take()
        .unwrap_or_else(|| payload_text(payload))
}

fn payload_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// The environment variable of the test hook [`PanicInjector`].
pub const PANIC_AT_STEP: &str = "AMR_TEST_PANIC_AT_STEP";

/// A test hook: with `AMR_TEST_PANIC_AT_STEP=N` (or `N:K`) set, the physics module
/// panics in its spatial operator, on a worker thread in the middle of an RK pass, at
/// the first (or the K-th) patch it is called on during level-0 step N, so tests can
/// check how a run ends when a step fails in a way no physics reports, also after some
/// levels have already been updated. Every other call goes to the module unchanged.
pub struct PanicInjector<'a> {
    inner: &'a dyn PhysicsModule,
    at_step: u64,
    at_call: u64,
    armed: AtomicBool,
    calls: AtomicU64,
}

impl<'a> PanicInjector<'a> {
    /// The hook around `inner`, if the environment asks for it.
    pub fn from_env(inner: &'a dyn PhysicsModule) -> Option<Self> {
        let value = std::env::var(PANIC_AT_STEP).ok()?;
        let (step, call) = value.split_once(':').unwrap_or((&value, "1"));
        Some(PanicInjector {
            inner,
            at_step: step.parse().ok()?,
            at_call: call.parse().ok()?,
            armed: AtomicBool::new(false),
            calls: AtomicU64::new(0),
        })
    }

    /// Tells the hook which level-0 step is about to be taken.
    pub fn set_step(&self, step: u64) {
        self.armed.store(step == self.at_step, Ordering::SeqCst);
        self.calls.store(0, Ordering::SeqCst);
    }
}

impl PhysicsModule for PanicInjector<'_> {
    fn components(&self) -> &[ComponentInfo] {
        self.inner.components()
    }

    fn ghost_width(&self) -> i64 {
        self.inner.ghost_width()
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        if self.armed.load(Ordering::SeqCst) && self.calls.fetch_add(1, Ordering::SeqCst) + 1 == self.at_call {
            panic!("injected failure ({PANIC_AT_STEP}={}:{})", self.at_step, self.at_call);
        }
        self.inner.rhs(state, geom, t, rhs, fluxes);
    }

    fn face_slots(&self) -> usize {
        self.inner.face_slots()
    }

    fn split_step(&self, state: &mut Patch, geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        self.inner.split_step(state, geom, t, dt)
    }

    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        self.inner.max_dt(state, geom)
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        self.inner.check_state(state)
    }

    fn plot_fields(&self) -> Vec<String> {
        self.inner.plot_fields()
    }

    fn derive_plot_fields(&self, state: &Patch, region: &amr::IndexBox, out: &mut Array4<f64>) {
        self.inner.derive_plot_fields(state, region, out);
    }

    fn correct_state(&self, state: &mut Patch, geom: &PatchGeometry, dt: f64) {
        self.inner.correct_state(state, geom, dt);
    }

    fn criteria(&self) -> Vec<&'static str> {
        self.inner.criteria()
    }

    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        self.inner.tag(name, threshold, state, geom)
    }
}
