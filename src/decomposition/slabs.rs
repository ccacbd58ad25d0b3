//! The split of the domain into slabs along one axis, on the cell grid's boundaries: each
//! rank owns the particles whose cell column lies in its range of columns, and the ranges
//! are chosen so that every rank owns about as many particles.

/// Slabs along `axis`: rank `r` owns the columns `cuts[r]..cuts[r + 1]` of width `column`
/// from `origin`.
#[derive(Clone, Debug, PartialEq)]
pub struct Slabs {
    pub axis: usize,
    pub origin: f64,
    pub column: f64,
    pub cuts: Vec<usize>,
}

impl Slabs {
    /// Columns along `axis` from `origin`, `columns` of them, not yet cut.
    pub fn new(axis: usize, origin: f64, column: f64, columns: usize) -> Self {
        Slabs {
            axis,
            origin,
            column,
            cuts: vec![0, columns],
        }
    }

    pub fn columns(&self) -> usize {
        *self.cuts.last().unwrap_or(&0)
    }

    pub fn ranks(&self) -> usize {
        self.cuts.len() - 1
    }

    /// The column of coordinate `x` along the axis, clamped to the grid.
    pub fn column_of(&self, x: f64) -> usize {
        (((x - self.origin) / self.column).max(0.0) as usize).min(self.columns() - 1)
    }

    /// The rank owning coordinate `x`.
    pub fn owner(&self, x: f64) -> usize {
        let c = self.column_of(x);
        // The last cut at or below c; empty slabs are skipped by taking the last.
        self.cuts[1..].partition_point(|&cut| cut <= c)
    }

    /// `[lo, hi)` of rank `r`'s slab along the axis (the outer slabs reach to infinity, so
    /// that clamped particles beyond the grid are owned too).
    pub fn bounds(&self, r: usize) -> (f64, f64) {
        let at = |c: usize| self.origin + c as f64 * self.column;
        let lo = if r == 0 {
            f64::NEG_INFINITY
        } else {
            at(self.cuts[r])
        };
        let hi = if r + 1 == self.ranks() {
            f64::INFINITY
        } else {
            at(self.cuts[r + 1])
        };
        (lo, hi)
    }

    /// Cuts `ranks` slabs from the particle count of each column: rank `r`'s slab ends at
    /// the first column where the running count reaches `(r + 1) / ranks` of the total.
    pub fn balance(&mut self, counts: &[f64], ranks: usize) {
        let columns = counts.len();
        let total: f64 = counts.iter().sum();
        let mut cuts = Vec::with_capacity(ranks + 1);
        cuts.push(0);
        let mut running = 0.0;
        let mut c = 0;
        for r in 1..ranks {
            let target = total * r as f64 / ranks as f64;
            while c < columns && running + counts[c] <= target {
                running += counts[c];
                c += 1;
            }
            // Every slab keeps at least one column where there are enough.
            let floor = cuts[r - 1] + usize::from(columns >= ranks);
            let ceiling = columns.saturating_sub(ranks - r);
            c = c.max(floor).min(ceiling.max(floor));
            cuts.push(c);
        }
        cuts.push(columns);
        self.cuts = cuts;
    }

    /// The largest rank's particles over the mean: 1 is a perfect balance.
    pub fn imbalance(&self, counts: &[f64]) -> f64 {
        let total: f64 = counts.iter().sum();
        if total == 0.0 {
            return 1.0;
        }
        let largest = (0..self.ranks())
            .map(|r| counts[self.cuts[r]..self.cuts[r + 1]].iter().sum::<f64>())
            .fold(0.0, f64::max);
        largest * self.ranks() as f64 / total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_cuts_split_the_count_evenly() {
        let mut slabs = Slabs::new(0, 0.0, 1.0, 8);
        slabs.balance(&[1.0; 8], 4);
        assert_eq!(slabs.cuts, vec![0, 2, 4, 6, 8]);
        assert_eq!(slabs.imbalance(&[1.0; 8]), 1.0);
        // All particles in the first columns: the cuts follow them.
        let counts = [4.0, 4.0, 4.0, 4.0, 0.0, 0.0, 0.0, 0.0];
        slabs.balance(&counts, 2);
        assert_eq!(slabs.cuts, vec![0, 2, 8]);
        assert_eq!(slabs.owner(1.5), 0);
        assert_eq!(slabs.owner(2.0), 1);
        assert_eq!(slabs.owner(-5.0), 0);
        assert_eq!(slabs.owner(50.0), 1);
    }

    #[test]
    fn every_slab_keeps_a_column() {
        let mut slabs = Slabs::new(0, 0.0, 1.0, 3);
        slabs.balance(&[9.0, 0.0, 0.0], 3);
        assert_eq!(slabs.cuts, vec![0, 1, 2, 3]);
        for r in 0..3 {
            let (lo, hi) = slabs.bounds(r);
            assert!(lo < hi);
        }
    }
}
