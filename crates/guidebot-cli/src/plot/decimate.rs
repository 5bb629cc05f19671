//! A series thinned as it grows, so a figure of a run of any length holds a bounded number of
//! points: every tick while there is room, then every second, fourth, ... tick.

/// The most points a figure's series keeps (a 120 s run at 10 ms keeps every tick).
pub const MAX_POINTS: usize = 16_384;

/// Every `stride`-th item pushed, at most `capacity` of them, and the last item pushed.
#[derive(Debug, Clone)]
pub struct Decimated<T> {
    kept: Vec<T>,
    last: Option<T>,
    pushed: usize,
    stride: usize,
    capacity: usize,
}

impl<T: Clone> Decimated<T> {
    /// An empty series keeping at most `capacity` (at least 2) items besides the last.
    pub fn new(capacity: usize) -> Self {
        Self { kept: Vec::new(), last: None, pushed: 0, stride: 1, capacity: capacity.max(2) }
    }

    /// Adds the next item: kept if its index is a multiple of the stride; when the series is
    /// full, every second item kept goes and the stride doubles.
    pub fn push(&mut self, item: T) {
        if self.pushed.is_multiple_of(self.stride) {
            if self.kept.len() == self.capacity {
                let mut index = 0;
                self.kept.retain(|_| {
                    index += 1;
                    index % 2 == 1
                });
                self.stride *= 2;
            }
            if self.pushed.is_multiple_of(self.stride) {
                self.kept.push(item.clone());
            }
        }
        self.last = Some(item);
        self.pushed += 1;
    }

    /// Items pushed so far, kept or not.
    pub fn pushed(&self) -> usize {
        self.pushed
    }

    /// The items kept, in order, ending with the last one pushed.
    pub fn into_vec(mut self) -> Vec<T> {
        let last_kept = self.pushed.checked_sub(1).is_some_and(|i| i.is_multiple_of(self.stride));
        if let (Some(last), false) = (self.last, last_kept) {
            self.kept.push(last);
        }
        self.kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kept(capacity: usize, n: usize) -> Vec<usize> {
        let mut series = Decimated::new(capacity);
        (0..n).for_each(|i| series.push(i));
        series.into_vec()
    }

    #[test]
    fn a_short_series_is_kept_whole() {
        assert_eq!(kept(8, 5), [0, 1, 2, 3, 4]);
        assert_eq!(kept(8, 8), [0, 1, 2, 3, 4, 5, 6, 7]);
        assert!(kept(8, 0).is_empty());
    }

    #[test]
    fn a_long_series_is_thinned_evenly_and_ends_at_its_last_item() {
        assert_eq!(kept(8, 9), [0, 2, 4, 6, 8]);
        assert_eq!(kept(8, 10), [0, 2, 4, 6, 8, 9]);
        let million = kept(MAX_POINTS, 1_000_000);
        assert!(million.len() <= MAX_POINTS + 1, "{}", million.len());
        assert!(million.len() > MAX_POINTS / 2, "{}", million.len());
        assert_eq!((million[0], million[million.len() - 1]), (0, 999_999));
        let steps: std::collections::BTreeSet<usize> =
            million.windows(2).take(million.len() - 2).map(|w| w[1] - w[0]).collect();
        assert_eq!(steps.len(), 1, "one stride: {steps:?}");
    }
}
