//! A reference that starts late.

use super::{Reference, ReferenceSample};

/// `inner` started `start` seconds late: `sample(t) = inner.sample(max(t − start, 0))`, so it
/// holds `inner`'s first sample until then.
#[derive(Clone, Debug, PartialEq)]
pub struct Delayed<R> {
    inner: R,
    start: f64,
}

impl<R: Reference> Delayed<R> {
    /// `inner` started at `start` \[s\].
    pub fn new(inner: R, start: f64) -> Self {
        Self { inner, start }
    }
}

impl<R: Reference> Reference for Delayed<R> {
    fn sample(&self, t: f64) -> ReferenceSample {
        self.inner.sample((t - self.start).max(0.0))
    }
}
