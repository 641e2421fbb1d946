//! A min-heap entry for greedy removals: a value computed at some `stamp` (a removal count or a
//! version), ordered by value, then index, so that the least entry is the least value with the
//! lowest index (deterministic ties).

use std::cmp::Ordering;

/// A point's value computed at `stamp`; use in a `BinaryHeap<Reverse<Entry>>`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub value: f64,
    pub index: usize,
    pub stamp: usize,
}

impl Entry {
    pub fn new(value: f64, index: usize, stamp: usize) -> Self {
        Self {
            value,
            index,
            stamp,
        }
    }
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    /// Value (`total_cmp`), then index; the stamp does not take part.
    fn cmp(&self, other: &Self) -> Ordering {
        self.value
            .total_cmp(&other.value)
            .then(self.index.cmp(&other.index))
    }
}
