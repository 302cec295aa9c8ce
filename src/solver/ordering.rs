//! Fill-reducing orderings for the LDL^T factorisation of [`super::ldl`]:
//! faer's approximate minimum degree, and the chain-first order of the
//! friction operator's ring networks.

/// A fill-reducing ordering of a symmetric pattern (full, sorted CSC) from
/// faer's approximate minimum degree.
pub fn amd_order(col_ptr: &[u32], row_idx: &[u32]) -> Vec<u32> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::SymbolicSparseColMatRef;
    use faer::sparse::linalg::amd;
    let n = col_ptr.len() - 1;
    let mut perm = vec![0u32; n];
    let mut perm_inv = vec![0u32; n];
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    let mut mem = MemBuffer::new(amd::order_scratch::<u32>(n, row_idx.len()));
    match amd::order(
        &mut perm,
        &mut perm_inv,
        pattern,
        Default::default(),
        MemStack::new(&mut mem),
    ) {
        Ok(_) => perm,
        Err(_) => (0..n as u32).collect(),
    }
}

/// Stretches of chain nodes [`chain_first_order`] interleaves.
const CHAIN_LANES: usize = 4;

/// A fill-reducing ordering that keeps memory access sequential on ring
/// networks: nodes coupled to at most two others (the interior nodes of the
/// chains between junctions, and whole rings of lone cells) come first in their
/// own order, then the rest in the relative order of [`amd_order`].
///
/// Eliminating such a node couples its two neighbours and never raises a
/// degree, so the fill is what minimum degree gives, while the chains, which
/// are contiguous in the packed node order, are factorised and solved in a
/// streaming pass instead of the scattered order AMD picks among equal degrees.
pub fn chain_first_order(col_ptr: &[u32], row_idx: &[u32]) -> Vec<u32> {
    let n = col_ptr.len() - 1;
    // Full pattern with the diagonal: a chain node has 3 entries in its column.
    let is_chain = |j: usize| col_ptr[j + 1] - col_ptr[j] <= 3;
    let chain: Vec<u32> = (0..n as u32).filter(|&j| is_chain(j as usize)).collect();
    // Interleave CHAIN_LANES far-apart stretches of the chain nodes, so that
    // consecutive rows rarely depend on each other (the pivot recurrence along
    // a chain is serial) while each stretch is still read sequentially.
    let lane_len = chain.len().div_ceil(CHAIN_LANES).max(1);
    let mut order: Vec<u32> = (0..lane_len)
        .flat_map(|i| chain.iter().skip(i).step_by(lane_len).copied())
        .collect();
    order.extend(
        amd_order(col_ptr, row_idx)
            .into_iter()
            .filter(|&j| !is_chain(j as usize)),
    );
    order
}
