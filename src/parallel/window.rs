//! A mutable view of a contiguous range of an array that is indexed as the
//! whole array is: the pieces of parallel work (the parts of a dissected
//! factorisation, runs of chain batches) each own a range of the arrays they
//! write, and their code indexes with the same global indices as the code
//! that runs on the whole.

use std::ops::{Index, IndexMut, Range};

/// Elements `start..start + data.len()` of an array, indexed by their index
/// in the whole array.
#[derive(Debug)]
pub struct Window<'a, T> {
    data: &'a mut [T],
    start: usize,
}

impl<'a, T> Window<'a, T> {
    /// The whole of `data`.
    pub fn whole(data: &'a mut [T]) -> Self {
        Self { data, start: 0 }
    }

    /// The elements before global index `at` and those from it on.
    pub fn split_at(&mut self, at: usize) -> (Window<'_, T>, Window<'_, T>) {
        let (before, after) = self.data.split_at_mut(at - self.start);
        (
            Window {
                data: before,
                start: self.start,
            },
            Window {
                data: after,
                start: at,
            },
        )
    }
}

impl<T> Index<usize> for Window<'_, T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, i: usize) -> &T {
        &self.data[i - self.start]
    }
}

impl<T> IndexMut<usize> for Window<'_, T> {
    #[inline(always)]
    fn index_mut(&mut self, i: usize) -> &mut T {
        &mut self.data[i - self.start]
    }
}

impl<T> Index<Range<usize>> for Window<'_, T> {
    type Output = [T];
    #[inline(always)]
    fn index(&self, r: Range<usize>) -> &[T] {
        &self.data[r.start - self.start..r.end - self.start]
    }
}

impl<T> IndexMut<Range<usize>> for Window<'_, T> {
    #[inline(always)]
    fn index_mut(&mut self, r: Range<usize>) -> &mut [T] {
        &mut self.data[r.start - self.start..r.end - self.start]
    }
}
