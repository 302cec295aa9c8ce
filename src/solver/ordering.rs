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

/// Fewest unknowns [`nested_dissection_order`] splits further: a smaller
/// part is ordered by minimum degree as a whole, and its factorisation is
/// one task.
const DISSECTION_LEAF: usize = 1024;

/// A fill-reducing ordering with the independent parts it makes, from
/// [`nested_dissection_order`]: the new order (new index -> old index) and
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

/// A nested-dissection ordering of a symmetric pattern (full, sorted CSC):
/// the graph is split recursively by a level of a breadth-first search from
/// a peripheral unknown (the level where half the unknowns are reached,
/// thinned to the unknowns that touch the next level) until parts have at
/// most [`DISSECTION_LEAF`] unknowns; disconnected pieces split without a
/// separator. Parts and separators are ordered by minimum degree. On the
/// planar node graphs of tissues a level is a cut across the tissue, so the
/// fill grows more slowly than under minimum degree alone, and the two
/// halves of every split factorise in parallel. A function of the pattern
/// only (the same pattern gives the same order).
pub fn nested_dissection_order(col_ptr: &[u32], row_idx: &[u32]) -> Dissected {
    let n = col_ptr.len() - 1;
    let mut dissector = Dissector {
        col_ptr,
        row_idx,
        mark: vec![u32::MAX; n],
        level: vec![0; n],
        stamp: 0,
        perm: Vec::with_capacity(n),
        parts: Vec::new(),
    };
    let all: Vec<u32> = (0..n as u32).collect();
    dissector.parts.push(Part {
        lo: 0,
        hi: 0,
        split: None,
    });
    dissector.dissect(all, 0);
    Dissected {
        perm: dissector.perm,
        tree: Dissection {
            parts: dissector.parts,
        },
    }
}

/// The state of [`nested_dissection_order`]: the graph, scratch marks, and
/// the order and parts found so far.
struct Dissector<'a> {
    col_ptr: &'a [u32],
    row_idx: &'a [u32],
    /// `stamp` marks the unknowns of the part being split.
    mark: Vec<u32>,
    /// Breadth-first level of each unknown of the part (valid where marked).
    level: Vec<u32>,
    stamp: u32,
    perm: Vec<u32>,
    parts: Vec<Part>,
}

impl Dissector<'_> {
    /// The neighbours of unknown `v` (the diagonal excluded).
    fn neighbours(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        let column = self.col_ptr[v as usize] as usize..self.col_ptr[v as usize + 1] as usize;
        self.row_idx[column]
            .iter()
            .copied()
            .filter(move |&u| u != v)
    }

    /// Orders `vertices` into `perm` as part `index` of the tree: split in
    /// two and a separator when large and separable, else by minimum degree.
    fn dissect(&mut self, vertices: Vec<u32>, index: usize) {
        let lo = self.perm.len() as u32;
        let split = if vertices.len() > DISSECTION_LEAF {
            self.bisect(&vertices)
        } else {
            None
        };
        let Some((first, second, separator)) = split else {
            self.order_by_degree(&vertices);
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
        self.dissect(first, first_part);
        let mid = self.perm.len() as u32;
        self.dissect(second, second_part);
        let sep = self.perm.len() as u32;
        self.order_by_degree(&separator);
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

    /// Marks `vertices` as the current part.
    fn mark(&mut self, vertices: &[u32]) {
        // A search marks what it reaches with stamp + 1.
        self.stamp += 2;
        for &v in vertices {
            self.mark[v as usize] = self.stamp;
        }
    }

    /// Breadth-first search from `start` within the marked part: the
    /// unknowns reached in order, each with its level in `self.level`.
    fn search(&mut self, start: u32) -> Vec<u32> {
        let stamp = self.stamp;
        let mut seen = vec![start];
        self.level[start as usize] = 0;
        // Reached unknowns get the next stamp, so a search runs once per mark.
        self.mark[start as usize] = stamp + 1;
        let mut head = 0;
        while head < seen.len() {
            let v = seen[head];
            head += 1;
            let next = self.level[v as usize] + 1;
            let column = self.col_ptr[v as usize] as usize..self.col_ptr[v as usize + 1] as usize;
            for &u in &self.row_idx[column] {
                if self.mark[u as usize] == stamp {
                    self.mark[u as usize] = stamp + 1;
                    self.level[u as usize] = next;
                    seen.push(u);
                }
            }
        }
        seen
    }

    /// Two independent halves and their separator, or None when no split
    /// leaves both halves non-empty.
    fn bisect(&mut self, vertices: &[u32]) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        self.mark(vertices);
        let reached = self.search(vertices[0]);
        if reached.len() < vertices.len() {
            return Some(self.split_pieces(vertices));
        }
        // A peripheral start: the last unknown reached, searched from twice.
        let mut start = *reached.last().expect("a search reaches its start");
        let mut order = reached;
        for _ in 0..2 {
            self.mark(vertices);
            order = self.search(start);
            start = *order.last().expect("a search reaches its start");
        }
        let half_level = self.level[order[order.len() / 2] as usize];
        let (mut first, mut second, mut separator) = (Vec::new(), Vec::new(), Vec::new());
        for &v in &order {
            let level = self.level[v as usize];
            if level < half_level {
                first.push(v);
            } else if level > half_level {
                second.push(v);
            } else if self
                .neighbours(v)
                .any(|u| self.mark[u as usize] == self.stamp + 1 && self.level[u as usize] > level)
            {
                separator.push(v);
            } else {
                first.push(v);
            }
        }
        (!first.is_empty() && !second.is_empty()).then_some((first, second, separator))
    }

    /// Splits a disconnected part into two groups of whole connected pieces,
    /// the first holding about half the unknowns, with no separator.
    fn split_pieces(&mut self, vertices: &[u32]) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
        self.mark(vertices);
        let stamp = self.stamp;
        let mut pieces = Vec::new();
        for &v in vertices {
            if self.mark[v as usize] == stamp {
                pieces.push(self.search(v));
            }
        }
        let mut first = Vec::new();
        let mut second = Vec::new();
        let last = pieces.pop().expect("a disconnected part has two pieces");
        for piece in pieces {
            if first.len() < vertices.len() / 2 {
                first.extend(piece);
            } else {
                second.extend(piece);
            }
        }
        second.extend(last);
        (first, second, Vec::new())
    }

    /// Appends `vertices` to the order by minimum degree on the pattern they
    /// induce.
    fn order_by_degree(&mut self, vertices: &[u32]) {
        if vertices.len() <= 2 {
            self.perm.extend_from_slice(vertices);
            return;
        }
        let mut local = Vec::new();
        // Local index of each vertex, through `level` (free at this point).
        self.mark(vertices);
        for (k, &v) in vertices.iter().enumerate() {
            self.level[v as usize] = k as u32;
        }
        let mut col_ptr = Vec::with_capacity(vertices.len() + 1);
        col_ptr.push(0u32);
        for &v in vertices {
            let column = self.col_ptr[v as usize] as usize..self.col_ptr[v as usize + 1] as usize;
            let start = local.len();
            for &u in &self.row_idx[column] {
                if self.mark[u as usize] == self.stamp {
                    local.push(self.level[u as usize]);
                }
            }
            local[start..].sort_unstable();
            col_ptr.push(local.len() as u32);
        }
        let order = amd_order(&col_ptr, &local);
        self.perm
            .extend(order.into_iter().map(|k| vertices[k as usize]));
    }
}
