//! Branch-free compaction: a loop offers every candidate and says whether to keep it, and
//! only the kept advance. Where about a third to two thirds of the candidates are kept, in
//! no pattern a branch predictor learns (the neighbour list, the pairs, the wall points), a
//! store per candidate is cheaper than a mispredicted branch per candidate.

/// The values offered to one [`compact`] call, written at the next free slot.
pub(crate) struct Compaction<'a, T> {
    slots: &'a mut [T],
    kept: usize,
}

impl<T> Compaction<'_, T> {
    /// Writes `value` at the next free slot, and keeps it there if `keep`; a value not kept
    /// is overwritten by the next.
    #[inline(always)]
    pub(crate) fn offer(&mut self, value: T, keep: bool) {
        // Always there while no more values are offered than room was made for; the check
        // is never false, so it costs no misprediction.
        if let Some(slot) = self.slots.get_mut(self.kept) {
            *slot = value;
        }
        self.kept += usize::from(keep);
    }
}

/// Appends to `out` the values that `offer_all` offers and keeps, in order: room for
/// `offers` values is made first, the rest cut off after.
#[inline(always)]
pub(crate) fn compact<T: Copy + Default>(
    out: &mut Vec<T>,
    offers: usize,
    offer_all: impl FnOnce(&mut Compaction<'_, T>),
) {
    let start = out.len();
    out.resize(start + offers, T::default());
    let mut compaction = Compaction {
        slots: &mut out[start..],
        kept: 0,
    };
    offer_all(&mut compaction);
    let kept = compaction.kept;
    debug_assert!(kept <= offers, "more values kept than offered");
    out.truncate(start + kept);
}

#[cfg(test)]
mod tests {
    use super::compact;

    #[test]
    fn keeps_the_kept_in_order_after_what_was_there() {
        let mut out = vec![7u32];
        compact(&mut out, 6, |c| {
            for v in 0..6u32 {
                c.offer(v, v % 3 != 1);
            }
        });
        assert_eq!(out, [7, 0, 2, 3, 5]);
        compact(&mut out, 3, |c| (10..13).for_each(|v| c.offer(v, false)));
        assert_eq!(out, [7, 0, 2, 3, 5]);
        compact(&mut out, 2, |c| (20..22).for_each(|v| c.offer(v, true)));
        assert_eq!(out, [7, 0, 2, 3, 5, 20, 21]);
    }
}
