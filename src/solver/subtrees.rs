//! Splitting an elimination into two independent halves for two cores: rows
//! in disjoint subtrees of the elimination tree never read each other, so two
//! groups of whole subtrees can be factorised (and solved) at the same time,
//! and the rows above them afterwards. Each row's arithmetic is unchanged, so
//! the factors are the same bits as a one-thread run in the same order.

const NONE: u32 = u32::MAX;

/// Factorisation work (multiply-adds) below which a split is not worth the
/// cost of handing half of it to another thread (a few microseconds).
const MIN_WORK: f64 = 5e4;

/// Largest share of the work the larger group may take.
const MAX_IMBALANCE: f64 = 0.55;

/// Largest share of the work left to the rows above the two groups.
const MAX_TOP: f64 = 0.25;

/// A reordering of an elimination into two groups of whole subtrees and the
/// rows above them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Split {
    /// New position -> old position: the first group, the second group, then
    /// the remaining rows, each in its old relative order (so still a
    /// topological order of the tree, with the same fill).
    pub order: Vec<u32>,
    /// Rows `0..first_end` are the first group.
    pub first_end: usize,
    /// Rows `first_end..second_end` are the second group.
    pub second_end: usize,
}

/// A balanced split of the elimination with tree `parent` (NONE at roots) and
/// column counts of L `counts`, if the work is large enough to be worth one
/// and the rows above the groups are a small share of it.
pub fn two_way_split(parent: &[u32], counts: &[u32]) -> Option<Split> {
    let n = parent.len();
    let work: Vec<f64> = counts.iter().map(|&c| f64::from(c).powi(2) + 1.0).collect();
    let total: f64 = work.iter().sum();
    if total < MIN_WORK {
        return None;
    }
    // Subtree work and children, with rows numbered in elimination order
    // (children before their parent).
    let mut subtree = work.clone();
    let mut children = vec![Vec::new(); n];
    let mut frontier = Vec::new();
    for k in 0..n {
        match parent[k] {
            NONE => frontier.push(k),
            p => {
                subtree[p as usize] += subtree[k];
                children[p as usize].push(k);
            }
        }
    }
    // Open up the heaviest subtree until its pieces can be shared out evenly.
    let mut top = vec![false; n];
    let mut top_work = 0.0;
    let groups = loop {
        frontier.sort_by(|&a, &b| subtree[b].total_cmp(&subtree[a]).then(a.cmp(&b)));
        let groups = share_out(&frontier, &subtree);
        let (w0, w1) = (groups.0.1, groups.1.1);
        if w0.max(w1) <= MAX_IMBALANCE * (w0 + w1) {
            break groups;
        }
        let heaviest = frontier.remove(0);
        top[heaviest] = true;
        top_work += work[heaviest];
        if top_work > MAX_TOP * total {
            return None;
        }
        frontier.extend_from_slice(&children[heaviest]);
    };
    // Mark each row with its group through its subtree root.
    let mut group = vec![2u8; n];
    for (g, roots) in [&groups.0.0, &groups.1.0].into_iter().enumerate() {
        for &r in roots {
            group[r] = g as u8;
        }
    }
    for k in (0..n).rev() {
        if !top[k] && group[k] == 2 {
            group[k] = group[parent[k] as usize];
        }
    }
    let mut order = Vec::with_capacity(n);
    for g in 0..3 {
        order.extend((0..n as u32).filter(|&k| group[k as usize] == g));
    }
    let first_end = group.iter().filter(|&&g| g == 0).count();
    let second_end = first_end + group.iter().filter(|&&g| g == 1).count();
    if first_end == 0 || second_end == first_end {
        return None;
    }
    Some(Split {
        order,
        first_end,
        second_end,
    })
}

/// Subtree roots (heaviest first) shared out into two groups by the
/// largest-first rule, with each group's work.
type Groups = ((Vec<usize>, f64), (Vec<usize>, f64));

fn share_out(roots: &[usize], subtree: &[f64]) -> Groups {
    let mut groups: Groups = ((Vec::new(), 0.0), (Vec::new(), 0.0));
    for &r in roots {
        let g = if groups.0.1 <= groups.1.1 {
            &mut groups.0
        } else {
            &mut groups.1
        };
        g.0.push(r);
        g.1 += subtree[r];
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_heavy_subtrees_under_a_root_go_to_different_groups() {
        // Two chains of 200 rows (0..200 and 200..400), each with a column
        // count of 20, joined under the root 400.
        let n = 401;
        let mut parent: Vec<u32> = (1..=n as u32).collect();
        parent[199] = 400;
        parent[399] = 400;
        parent[400] = NONE;
        let counts = vec![20u32; n];
        let split = two_way_split(&parent, &counts).expect("large enough to split");
        assert_eq!((split.first_end, split.second_end), (200, 400));
        assert_eq!(split.order[400], 400);
        // Each group is one whole chain, in its old order.
        let first: Vec<u32> = split.order[..200].to_vec();
        assert!(first == (0..200).collect::<Vec<_>>() || first == (200..400).collect::<Vec<_>>());
    }

    #[test]
    fn a_small_or_single_chain_elimination_is_not_split() {
        let parent: Vec<u32> = (1..=10u32)
            .map(|p| if p == 10 { NONE } else { p })
            .collect();
        assert_eq!(two_way_split(&parent, &[2; 10]), None);
        // A long chain has no independent subtrees: opening it up only moves
        // work to the top.
        let n = 1000;
        let parent: Vec<u32> = (1..=n as u32)
            .map(|p| if p == n as u32 { NONE } else { p })
            .collect();
        assert_eq!(two_way_split(&parent, &vec![20; n]), None);
    }
}
