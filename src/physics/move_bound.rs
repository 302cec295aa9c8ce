//! A running bound on how far the nodes moved, so that work that depends on
//! positions only through a distance (the contact list, remeshing's near
//! segments) can skip re-checking every node while the bound stays small.

/// A running bound on how far any node moved: the sum of each step's largest
/// node displacement, restarted (a new epoch) whenever a step or an edit
/// moved the nodes by an unknown amount.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MoveBound {
    epoch: u64,
    total: f64,
}

impl MoveBound {
    /// Counts a move of the nodes by at most `largest`, or by an unknown amount.
    pub fn add(&mut self, largest: Option<f64>) {
        match largest {
            Some(d) => self.total += d,
            None => (self.epoch, self.total) = (self.epoch + 1, 0.0),
        }
    }

    /// An upper bound on any node's displacement since the bound was `mark`
    /// (a copy kept from then); infinite when a move of unknown size came in
    /// between.
    pub fn since(&self, mark: MoveBound) -> f64 {
        if mark.epoch == self.epoch {
            self.total - mark.total
        } else {
            f64::INFINITY
        }
    }

    /// [`MoveBound::since`] if it is at most `budget`.
    #[inline]
    pub fn within(&self, mark: MoveBound, budget: f64) -> Option<f64> {
        let since = self.total - mark.total;
        (mark.epoch == self.epoch && since <= budget).then_some(since)
    }
}
