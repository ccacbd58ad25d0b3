//! What the ranks of a distributed run say to each other: a few collectives over bytes and
//! f64s, so that everything above them (migration, halos, the distributed solve) is written
//! once and a run of one process needs no MPI at all.

/// The collectives of a set of ranks. Every rank calls each one in the same order.
pub trait Transport: Send {
    fn rank(&self) -> usize;
    fn size(&self) -> usize;
    /// Element-wise sum over the ranks, added in rank order (so the same on every rank and
    /// in every run with as many ranks).
    fn sum(&self, values: &mut [f64]);
    /// The largest `value` of any rank.
    fn max(&self, value: f64) -> f64;
    /// Sends `outgoing[q]` to rank `q` (empty: nothing) and returns what each rank sent here.
    fn exchange(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>>;
    /// [`Transport::exchange`] with `work` run while the messages travel (no collective
    /// inside it). By default the exchange completes first.
    fn exchange_around(&self, outgoing: Vec<Vec<u8>>, work: &mut dyn FnMut()) -> Vec<Vec<u8>> {
        let incoming = self.exchange(outgoing);
        work();
        incoming
    }
    /// Every rank's `bytes`, on rank 0 (in rank order); `None` on the others.
    fn gather(&self, bytes: Vec<u8>) -> Option<Vec<Vec<u8>>>;
    /// Non-empty messages and their bytes sent by this rank so far (for the scaling model).
    fn traffic(&self) -> Traffic;
}

/// What a rank has sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Traffic {
    /// Point-to-point messages with at least one byte.
    pub messages: u64,
    pub bytes: u64,
    /// Global reductions (sums and maxima).
    pub reductions: u64,
}

/// `true` on every rank if it is `true` on any.
pub fn any(transport: &dyn Transport, local: bool) -> bool {
    transport.max(if local { 1.0 } else { 0.0 }) > 0.0
}

/// `local` summed over the ranks.
pub fn sum(transport: &dyn Transport, local: f64) -> f64 {
    let mut v = [local];
    transport.sum(&mut v);
    v[0]
}
