//! The module's totals over time (`run_summary.json`'s `totals`): the mass of each
//! material and the total energy of the multi-material module, whose ghost-fluid
//! interfaces are not conservative, so that a run shows how far they drifted.
//!
//! Recorded after every level-0 step, kept at most [`MAX_ROWS`] rows: when the history
//! fills, every other row is dropped and only every second step is kept from then on
//! (the drift is still measured on every step).

use serde::Serialize;

/// Rows kept at most.
const MAX_ROWS: usize = 2048;

/// The totals of a run by step.
#[derive(Clone, Debug, Serialize)]
pub struct Totals {
    pub names: Vec<String>,
    pub steps: Vec<u64>,
    pub times: Vec<f64>,
    /// One row per kept step, one value per name.
    pub values: Vec<Vec<f64>>,
    /// Per name, the largest |value - first value| / |first value| over every step.
    pub relative_drift: Vec<f64>,
    /// Rows are kept every this many level-0 steps.
    #[serde(skip)]
    stride: u64,
    #[serde(skip)]
    first: Vec<f64>,
}

impl Totals {
    pub fn new(names: Vec<String>) -> Self {
        let n = names.len();
        Totals {
            names,
            steps: Vec::new(),
            times: Vec::new(),
            values: Vec::new(),
            relative_drift: vec![0.0; n],
            stride: 1,
            first: Vec::new(),
        }
    }

    /// The totals `values` after level-0 step `step` at time `time`; `last` keeps the
    /// row whatever the stride (the run's final step).
    pub fn record(&mut self, step: u64, time: f64, values: Vec<f64>, last: bool) {
        if self.first.is_empty() {
            self.first = values.clone();
        }
        for ((drift, v), v0) in self.relative_drift.iter_mut().zip(&values).zip(&self.first) {
            let d = (v - v0).abs() / v0.abs();
            *drift = if d.is_nan() { f64::INFINITY } else { drift.max(d) };
        }
        if step % self.stride != 0 && !last {
            return;
        }
        if self.steps.last() == Some(&step) {
            return;
        }
        self.steps.push(step);
        self.times.push(time);
        self.values.push(values);
        if self.steps.len() > MAX_ROWS {
            every_other(&mut self.steps);
            every_other(&mut self.times);
            every_other(&mut self.values);
            self.stride *= 2;
        }
    }
}

/// Keeps the first, third, fifth... entries.
fn every_other<T>(v: &mut Vec<T>) {
    let mut n = 0;
    v.retain(|_| {
        n += 1;
        n % 2 == 1
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_on_every_step_and_a_thinned_history() {
        let mut t = Totals::new(vec!["mass".into()]);
        for step in 0..5000u64 {
            let value = if step == 3001 { 1.5 } else { 1.0 };
            t.record(step, step as f64, vec![value], step == 4999);
        }
        assert!(t.steps.len() <= MAX_ROWS && t.steps.len() > MAX_ROWS / 2);
        assert_eq!(t.steps.last(), Some(&4999));
        assert_eq!(t.steps[0], 0);
        // Step 3001 fell between kept rows, but its drift counts.
        assert!(!t.steps.contains(&3001));
        assert_eq!(t.relative_drift, vec![0.5]);
    }
}
