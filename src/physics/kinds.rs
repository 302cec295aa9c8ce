//! Differential adhesion: the inner-boundary tension of each pair of cell
//! kinds (docs/model.md section 14).
//!
//! Every cell has a kind index: 0 is the unnamed kind of cells the scene does
//! not assign, 1.. the scene's named kinds in order. A boundary between cells
//! of kinds `a` and `b` carries the pair's tension when the scene gives one,
//! else the inner-tension convention's.

/// The tension of a shared segment for each pair of cell kinds that has its
/// own value; empty when the scene gives none (every boundary then follows the
/// inner-tension convention).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KindTensions {
    /// Number of kinds, the unnamed one included.
    kinds: usize,
    /// Segment tension of kind pair `(a, b)` at `a * kinds + b` (symmetric);
    /// `None` where the pair follows the convention.
    tension: Vec<Option<f64>>,
    /// Whether some pair has its own tension.
    any: bool,
}

impl KindTensions {
    /// A table for `named` kinds (plus the unnamed one) in which every pair
    /// follows the convention.
    pub fn new(named: usize) -> Self {
        let kinds = named + 1;
        Self {
            kinds,
            tension: vec![None; kinds * kinds],
            any: false,
        }
    }

    /// Gives the boundaries between kinds `a` and `b` (either order) the
    /// segment tension `tension`.
    ///
    /// # Panics
    /// If `a` or `b` is not a kind of the table.
    pub fn set(&mut self, a: u16, b: u16, tension: f64) {
        let (a, b) = (a as usize, b as usize);
        assert!(a < self.kinds && b < self.kinds, "kind out of range");
        self.tension[a * self.kinds + b] = Some(tension);
        self.tension[b * self.kinds + a] = Some(tension);
        self.any = true;
    }

    /// Whether some pair has its own tension.
    pub fn is_empty(&self) -> bool {
        !self.any
    }

    /// The segment tension of a boundary between kinds `a` and `b`, if the
    /// pair has its own; kinds outside the table have none.
    pub fn get(&self, a: u16, b: u16) -> Option<f64> {
        let (a, b) = (a as usize, b as usize);
        if a >= self.kinds || b >= self.kinds {
            return None;
        }
        self.tension[a * self.kinds + b]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_tension_is_symmetric_and_other_pairs_follow_the_convention() {
        let mut t = KindTensions::new(2);
        assert!(t.is_empty());
        t.set(1, 2, 3.0);
        assert!(!t.is_empty());
        assert_eq!(t.get(1, 2), Some(3.0));
        assert_eq!(t.get(2, 1), Some(3.0));
        assert_eq!(t.get(1, 1), None);
        assert_eq!(t.get(0, 2), None);
        assert_eq!(t.get(7, 1), None);
    }
}
