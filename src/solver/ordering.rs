//! Fill-reducing orderings for the LDL^T factorisation of [`super::ldl`]:
//! faer's approximate minimum degree, and the chain-first order of the
//! friction operator's ring networks.

use super::pattern::{SymPattern, block_starts};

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

/// The unknowns in the order of `vertex_order`, an ordering of a block
/// pattern whose vertex v stands for `widths[v]` consecutive unknowns
/// ([`SymPattern::expand`]), each vertex's unknowns kept together. The
/// unknowns of one vertex are coupled to the same others, so minimum degree
/// on the unknowns would find them indistinguishable and eliminate them
/// together anyway.
pub fn expand_order(vertex_order: &[u32], widths: &[u32]) -> Vec<u32> {
    let first = block_starts(widths);
    vertex_order
        .iter()
        .flat_map(|&v| first[v as usize]..first[v as usize + 1])
        .collect()
}

/// Marks a vertex of an old pattern that has no counterpart in the new one.
pub const GONE: u32 = u32::MAX;

/// An ordering of `pattern` carried over from an ordering `old` of an earlier
/// pattern of nearly the same graph (a remesh event splits or collapses a few
/// segments of thousands): `moved[u]` is the new vertex of old vertex u, or
/// [`GONE`]. The old vertices keep their relative order. Where several
/// moved to one (a collapse merges two nodes), it takes the latest of their
/// places: eliminating it there couples what eliminating them did. Each new
/// vertex (one no old vertex moved to) goes just before the first-ordered of
/// its neighbours, so that eliminating it couples only what that
/// neighbourhood couples already (one next to new vertices only shares the
/// place of the first of them to get one, after it in index order). Costs a sort instead of a minimum-degree search; the
/// fill may drift from what minimum degree gives, so callers compare the
/// factor's work and start afresh when it grows.
pub fn carried_order(pattern: &SymPattern, old: &[u32], moved: &[u32]) -> Vec<u32> {
    let n = pattern.dim();
    // Sort key of each new vertex: twice its rank for the carried ones, one
    // less than its first neighbour's for the new ones (placed before it).
    const UNSET: u32 = u32::MAX;
    let mut key = vec![UNSET; n];
    let mut rank = 0u32;
    for &u in old {
        let v = moved[u as usize];
        if v != GONE {
            key[v as usize] = 2 * rank + 1;
            rank += 1;
        }
    }
    let mut fresh: Vec<u32> = (0..n as u32)
        .filter(|&v| key[v as usize] == UNSET)
        .collect();
    // New vertices next to other new ones take their place once those have one.
    while !fresh.is_empty() {
        let before = fresh.len();
        fresh.retain(|&v| {
            let column = &pattern.row_idx
                [pattern.col_ptr[v as usize] as usize..pattern.col_ptr[v as usize + 1] as usize];
            match column
                .iter()
                .map(|&w| key[w as usize])
                .filter(|&k| k != UNSET)
                .min()
            {
                Some(first) => {
                    key[v as usize] = first - first % 2;
                    false
                }
                None => true,
            }
        });
        if fresh.len() == before {
            // No neighbour has a place (a new component): it goes last.
            for &v in &fresh {
                key[v as usize] = 2 * rank + 2;
            }
            break;
        }
    }
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&v| (key[v as usize], v));
    order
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

/// Fewest unknowns [`amd_parts_order`] splits further: a smaller
/// part is ordered by minimum degree as a whole, and its factorisation is
/// one task.
const DISSECTION_LEAF: usize = 1024;

/// A fill-reducing ordering with the independent parts it makes, from
/// [`amd_parts_order`]: the new order (new index -> old index) and
/// the dissection tree in new indices, which [`super::ldl::Ldl::dissected`]
/// factorises and solves part by part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dissected {
    /// New index -> old index.
    pub perm: Vec<u32>,
    /// The parts, in new indices.
    pub tree: Dissection,
}

/// A nested dissection of the unknowns `0..n` (in the factorisation's order):
/// a tree whose every part is a contiguous range; a split part's two
/// children come first and share no entry of the matrix, its separator
/// follows them. Eliminating one child never touches the other, so the two
/// factorise (and solve) independently, and the separator after both.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dissection {
    /// The parts; the root (all unknowns) first.
    parts: Vec<Part>,
}

/// One part of a [`Dissection`]: unknowns `lo..hi`, split or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Part {
    /// First unknown.
    pub lo: u32,
    /// One past the last unknown.
    pub hi: u32,
    /// The children and the separator, if the part is split.
    pub split: Option<Split>,
}

/// How a [`Part`] is split: children `lo..mid` and `mid..sep` (indices into
/// the tree's parts `first` and `second`), separator `sep..hi`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    /// End of the first child (start of the second).
    pub mid: u32,
    /// End of the second child (start of the separator).
    pub sep: u32,
    /// The first child's part.
    pub first: u32,
    /// The second child's part.
    pub second: u32,
}

impl Dissection {
    /// The tree of one part holding all `n` unknowns (no split): what an
    /// ordering without dissection gives.
    pub fn whole(n: usize) -> Self {
        Self {
            parts: vec![Part {
                lo: 0,
                hi: n as u32,
                split: None,
            }],
        }
    }

    /// The root part (all unknowns).
    pub fn root(&self) -> &Part {
        &self.parts[0]
    }

    /// Every part, the root first (a [`Split`] names parts by index here).
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// Part `i` (as a [`Split`] names it).
    pub fn part(&self, i: u32) -> &Part {
        &self.parts[i as usize]
    }

    /// The unknowns at which a part or a separator starts, ascending (0
    /// excluded): no run of columns the factorisation stores together may
    /// cross one.
    pub fn boundaries(&self) -> Vec<u32> {
        let mut at: Vec<u32> = self
            .parts
            .iter()
            .flat_map(|p| {
                let split = p.split.map(|s| [s.mid, s.sep]);
                [p.lo, p.hi].into_iter().chain(split.into_iter().flatten())
            })
            .filter(|&b| b > 0)
            .collect();
        at.sort_unstable();
        at.dedup();
        at
    }

    /// Number of parts that are not split.
    pub fn leaves(&self) -> usize {
        self.parts.iter().filter(|p| p.split.is_none()).count()
    }
}

/// A minimum-degree ordering laid out into independent parts: faer's
/// approximate minimum degree, then its elimination tree split top-down
/// into [`Dissection`] parts. From the root, the path down the tree is
/// followed while one subtree holds more than three quarters of what is
/// left; the subtrees below the path (and those hanging off it) are dealt
/// into two balanced groups, which share no entry of L, and the path
/// becomes their separator. Each group is split again the same way until
/// parts have at most `DISSECTION_LEAF` unknowns. Every part lists its
/// unknowns children first, so the order is a topological order of the
/// minimum-degree elimination tree: the factor has exactly the fill and
/// work of minimum degree, and the parts of every split factorise in
/// parallel. A function of the pattern only (the same pattern gives the
/// same order); patterns of up to `DISSECTION_LEAF` unknowns get the
/// minimum-degree order itself.
pub fn amd_parts_order(col_ptr: &[u32], row_idx: &[u32]) -> Dissected {
    let n = col_ptr.len() - 1;
    let amd = amd_order(col_ptr, row_idx);
    if n <= DISSECTION_LEAF {
        return Dissected {
            perm: amd,
            tree: Dissection::whole(n),
        };
    }
    let tree = EliminationTree::of(col_ptr, row_idx, &amd);
    let mut layout = Layout {
        tree: &tree,
        perm: Vec::with_capacity(n),
        parts: vec![Part {
            lo: 0,
            hi: 0,
            split: None,
        }],
    };
    layout.lay_out(tree.roots.clone(), 0);
    let perm = layout.perm.iter().map(|&k| amd[k as usize]).collect();
    Dissected {
        perm,
        tree: Dissection {
            parts: layout.parts,
        },
    }
}

/// The elimination tree of a pattern under an ordering, in the ordering's
/// indices: children and subtree sizes.
struct EliminationTree {
    /// Children of each unknown, ascending.
    child_start: Vec<u32>,
    children: Vec<u32>,
    /// Unknowns in each one's subtree (itself included).
    size: Vec<u32>,
    /// Unknowns without a parent, ascending.
    roots: Vec<u32>,
}

impl EliminationTree {
    /// The tree of the pattern (full, sorted CSC) under `perm` (new -> old),
    /// by Liu's algorithm with path compression.
    fn of(col_ptr: &[u32], row_idx: &[u32], perm: &[u32]) -> Self {
        let n = perm.len();
        let mut pinv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            pinv[p as usize] = k as u32;
        }
        let mut parent = vec![NO_PARENT; n];
        let mut ancestor = vec![NO_PARENT; n];
        for (k, &old) in perm.iter().enumerate() {
            let old = old as usize;
            for &r in &row_idx[col_ptr[old] as usize..col_ptr[old + 1] as usize] {
                let mut i = pinv[r as usize] as usize;
                while i < k {
                    let next = ancestor[i];
                    ancestor[i] = k as u32;
                    if next == NO_PARENT {
                        parent[i] = k as u32;
                        break;
                    }
                    i = next as usize;
                }
            }
        }
        let mut child_start = vec![0u32; n + 1];
        for &p in parent.iter().filter(|&&p| p != NO_PARENT) {
            child_start[p as usize + 1] += 1;
        }
        for k in 0..n {
            child_start[k + 1] += child_start[k];
        }
        let mut next = child_start.clone();
        let mut children = vec![0u32; child_start[n] as usize];
        let mut roots = Vec::new();
        for (k, &p) in parent.iter().enumerate() {
            if p == NO_PARENT {
                roots.push(k as u32);
            } else {
                children[next[p as usize] as usize] = k as u32;
                next[p as usize] += 1;
            }
        }
        // Children come before their parent, so one ascending pass sums sizes.
        let mut size = vec![1u32; n];
        for k in 0..n {
            if parent[k] != NO_PARENT {
                size[parent[k] as usize] += size[k];
            }
        }
        Self {
            child_start,
            children,
            size,
            roots,
        }
    }

    fn children(&self, k: u32) -> &[u32] {
        &self.children
            [self.child_start[k as usize] as usize..self.child_start[k as usize + 1] as usize]
    }

    /// Appends the unknowns of `k`'s subtree to `out`, ascending (a
    /// topological order: the minimum-degree order within the subtree).
    fn subtree(&self, k: u32, out: &mut Vec<u32>) {
        let start = out.len();
        let mut stack = vec![k];
        while let Some(v) = stack.pop() {
            out.push(v);
            stack.extend_from_slice(self.children(v));
        }
        out[start..].sort_unstable();
    }
}

/// No parent in the elimination tree (a root), or no ancestor yet.
const NO_PARENT: u32 = u32::MAX;

/// The state of [`amd_parts_order`]'s layout: the tree, the order
/// so far (in minimum-degree indices) and the parts.
struct Layout<'a> {
    tree: &'a EliminationTree,
    perm: Vec<u32>,
    parts: Vec<Part>,
}

impl Layout<'_> {
    /// Lays out the forest of `roots` (whole subtrees) as part `index`.
    fn lay_out(&mut self, roots: Vec<u32>, index: usize) {
        let lo = self.perm.len() as u32;
        let total: u32 = roots.iter().map(|&r| self.tree.size[r as usize]).sum();
        let split = if total as usize > DISSECTION_LEAF {
            self.split(roots.clone(), total)
        } else {
            None
        };
        let Some((first, second, path)) = split else {
            let mut unknowns = Vec::with_capacity(total as usize);
            for &r in &roots {
                self.tree.subtree(r, &mut unknowns);
            }
            unknowns.sort_unstable();
            self.perm.extend(unknowns);
            self.parts[index] = Part {
                lo,
                hi: self.perm.len() as u32,
                split: None,
            };
            return;
        };
        let (first_part, second_part) = (self.parts.len(), self.parts.len() + 1);
        let placeholder = self.parts[index];
        self.parts.extend([placeholder, placeholder]);
        self.lay_out(first, first_part);
        let mid = self.perm.len() as u32;
        self.lay_out(second, second_part);
        let sep = self.perm.len() as u32;
        // The path from its lowest unknown up: each after its descendants.
        self.perm.extend(path.iter().rev());
        self.parts[index] = Part {
            lo,
            hi: self.perm.len() as u32,
            split: Some(Split {
                mid,
                sep,
                first: first_part as u32,
                second: second_part as u32,
            }),
        };
    }

    /// Two groups of independent subtrees of the forest `roots` (of `total`
    /// unknowns) and the path above them (top first), or None when the
    /// forest is a chain to its last leaf.
    fn split(&self, mut forest: Vec<u32>, total: u32) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        let size = |k: u32| self.tree.size[k as usize];
        let mut path = Vec::new();
        // While one tree holds more than three quarters, its root joins the
        // path and its children join the forest.
        loop {
            let (at, &largest) = forest
                .iter()
                .enumerate()
                .max_by_key(|&(i, &r)| (size(r), std::cmp::Reverse(i)))?;
            if 4 * size(largest) <= 3 * (total - path.len() as u32) {
                break;
            }
            forest.swap_remove(at);
            path.push(largest);
            forest.extend_from_slice(self.tree.children(largest));
            if forest.is_empty() {
                return None;
            }
        }
        // Largest first, each to the lighter group.
        forest.sort_unstable_by_key(|&r| (std::cmp::Reverse(size(r)), r));
        let (mut first, mut second) = (Vec::new(), Vec::new());
        let (mut first_size, mut second_size) = (0, 0);
        for r in forest {
            if first_size <= second_size {
                first.push(r);
                first_size += size(r);
            } else {
                second.push(r);
                second_size += size(r);
            }
        }
        (!second.is_empty()).then_some((first, second, path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern of a path of `n` vertices.
    fn path(n: u32) -> SymPattern {
        SymPattern::from_pairs(n as usize, (1..n).map(|i| (i - 1, i)))
    }

    /// A collapse moves the merged vertex to the later of the two places (a
    /// separator collapsed into a neighbour still separates), a new vertex
    /// goes just before its first-ordered neighbour, and the result is a
    /// permutation of the new vertices.
    #[test]
    fn a_carried_order_keeps_the_places_of_merged_and_new_vertices() {
        // Path 0..=6 in nested-dissection order: halves first, 3 separates.
        let old = [0, 2, 1, 4, 6, 5, 3];
        // Collapse 3 into 2: old 4, 5, 6 become 3, 4, 5.
        let moved = [0, 1, 2, 2, 3, 4, 5];
        assert_eq!(carried_order(&path(6), &old, &moved), [0, 1, 3, 5, 4, 2]);
        // Split the segment 4-5 of the path 0..=6: new vertex 5, old 5, 6
        // become 6, 7. Its neighbours are 4 (old 4, fourth) and 6 (old 5).
        let moved = [0, 1, 2, 3, 4, 6, 7];
        assert_eq!(
            carried_order(&path(8), &old, &moved),
            [0, 2, 1, 5, 4, 7, 6, 3]
        );
        // A new vertex next to new ones only: two new vertices 7 and 8 at
        // the end of the path 0..=8 (old 0..=6 kept); 7 goes before 6, and
        // 8 shares its place.
        let moved = [0, 1, 2, 3, 4, 5, 6];
        let order = carried_order(&path(9), &old, &moved);
        assert_eq!(order, [0, 2, 1, 4, 7, 8, 6, 5, 3]);
    }
}
