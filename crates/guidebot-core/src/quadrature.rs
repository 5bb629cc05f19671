//! A quadrature encoder decoder small enough to run in an edge interrupt.
//!
//! Channels A and B form a 2-bit Gray code; each legal edge moves the count by one. Both bits
//! changing at once means an edge was missed: it is counted as an error, not guessed at.

/// What one sampled edge did to the count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadratureStep {
    /// One step forward (A leads B).
    Forward,
    /// One step backward (B leads A).
    Backward,
    /// No change in the channels (a spurious or duplicate interrupt).
    Unchanged,
    /// Both channels changed: an edge was missed and the direction is unknown.
    Illegal,
}

/// Decodes quadrature edges into a signed tick count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QuadratureDecoder {
    state: u8,
    count: i32,
    errors: u32,
}

/// Gray order 00 -> 01 -> 11 -> 10 -> 00 is forward; index is `(previous << 2) | current`.
const TABLE: [QuadratureStep; 16] = {
    use QuadratureStep::{Backward as B, Forward as F, Illegal as X, Unchanged as U};
    [
        U, F, B, X, // from 00
        B, U, X, F, // from 01
        F, X, U, B, // from 10
        X, B, F, U, // from 11
    ]
};

impl QuadratureDecoder {
    /// A decoder whose channels currently read `a` and `b`, at count zero.
    pub const fn new(a: bool, b: bool) -> Self {
        Self { state: ((a as u8) << 1) | b as u8, count: 0, errors: 0 }
    }

    /// Feeds the channel levels sampled at an edge and updates the count.
    pub fn edge(&mut self, a: bool, b: bool) -> QuadratureStep {
        let next = ((a as u8) << 1) | b as u8;
        let step = TABLE[usize::from((self.state << 2) | next)];
        match step {
            QuadratureStep::Forward => self.count = self.count.wrapping_add(1),
            QuadratureStep::Backward => self.count = self.count.wrapping_sub(1),
            QuadratureStep::Illegal => self.errors = self.errors.saturating_add(1),
            QuadratureStep::Unchanged => {}
        }
        self.state = next;
        step
    }

    /// The signed tick count (wraps like a hardware counter).
    pub const fn count(&self) -> i32 {
        self.count
    }

    /// Illegal transitions seen so far.
    pub const fn errors(&self) -> u32 {
        self.errors
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FORWARD: [(bool, bool); 4] = [(false, true), (true, true), (true, false), (false, false)];

    #[test]
    fn forward_and_back() {
        let mut q = QuadratureDecoder::new(false, false);
        for _ in 0..10 {
            for (a, b) in FORWARD {
                assert_eq!(q.edge(a, b), QuadratureStep::Forward);
            }
        }
        assert_eq!(q.count(), 40);
        for _ in 0..5 {
            for &(a, b) in FORWARD.iter().rev().skip(1).chain(core::iter::once(&(false, false))) {
                assert_eq!(q.edge(a, b), QuadratureStep::Backward);
            }
        }
        assert_eq!(q.count(), 20);
        assert_eq!(q.errors(), 0);
    }

    #[test]
    fn skipped_edge_is_counted_not_guessed() {
        let mut q = QuadratureDecoder::new(false, false);
        assert_eq!(q.edge(true, true), QuadratureStep::Illegal);
        assert_eq!(q.count(), 0);
        assert_eq!(q.errors(), 1);
        // Decoding resumes from the new state.
        assert_eq!(q.edge(true, false), QuadratureStep::Forward);
        assert_eq!(q.count(), 1);
    }

    #[test]
    fn duplicate_interrupt_is_unchanged() {
        let mut q = QuadratureDecoder::new(true, false);
        assert_eq!(q.edge(true, false), QuadratureStep::Unchanged);
        assert_eq!(q.count(), 0);
    }
}
