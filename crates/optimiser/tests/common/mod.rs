//! Helpers shared by the integration tests.

use kinematics::Chain;

/// Uniform random configurations inside a chain's joint limits, from a linear congruential
/// generator of the tests' own (Knuth's MMIX constants): independent of the library's Halton
/// starts, the same sequence for the same state.
pub(crate) struct RandomStarts {
    state: u64,
}

impl RandomStarts {
    /// The generator at `state`.
    pub(crate) fn new(state: u64) -> Self {
        Self { state }
    }

    /// A number uniform in [0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        self.state = self
            .state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A configuration uniform inside `chain`'s limits (every joint must have limits).
    pub(crate) fn next(&mut self, chain: &Chain) -> Vec<f64> {
        chain
            .joints()
            .iter()
            .map(|j| {
                let l = j.limits.expect("a joint with limits");
                l.lower + self.uniform() * (l.upper - l.lower)
            })
            .collect()
    }
}
