//! Structural validation of the link/joint graph and topological ordering.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use crate::UrdfError;

/// A validated tree: one root, every other link the child of exactly one joint, no cycle.
#[derive(Debug)]
pub(crate) struct Tree {
    /// Index of the root link.
    pub root: usize,
    /// Joint indices, parents first; among joints available at once, document order.
    pub order: Vec<usize>,
}

/// Joint indices reachable from `root` through `edges[j] = (parent link, child link)`, parents
/// first; among the joints available at each step, the one with the smallest `key` comes first.
pub(crate) fn topological<K: Ord>(root: usize, edges: &[(usize, usize)], key: impl Fn(usize) -> K) -> Vec<usize> {
    let mut children: HashMap<usize, Vec<usize>> = HashMap::new();
    for (j, &(parent, _)) in edges.iter().enumerate() {
        children.entry(parent).or_default().push(j);
    }
    let mut heap = BinaryHeap::new();
    let push_children = |heap: &mut BinaryHeap<_>, link: usize| {
        for &j in children.get(&link).into_iter().flatten() {
            heap.push(Reverse((key(j), j)));
        }
    };
    push_children(&mut heap, root);
    let mut order = Vec::with_capacity(edges.len());
    while let Some(Reverse((_, j))) = heap.pop() {
        order.push(j);
        push_children(&mut heap, edges[j].1);
    }
    order
}

/// Validates the graph of `links` (names, document order) and `joints` (name, parent, child).
pub(crate) fn validate(links: &[&str], joints: &[(&str, &str, &str)]) -> Result<Tree, UrdfError> {
    if links.is_empty() {
        return Err(UrdfError::NoLinks);
    }
    let mut link_index = HashMap::new();
    for (i, &name) in links.iter().enumerate() {
        if name.is_empty() {
            return Err(UrdfError::EmptyName("link"));
        }
        if link_index.insert(name, i).is_some() {
            return Err(UrdfError::DuplicateLink(name.to_owned()));
        }
    }
    let mut joint_names = HashMap::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    let mut edges = Vec::with_capacity(joints.len());
    for (j, &(name, parent, child)) in joints.iter().enumerate() {
        if name.is_empty() {
            return Err(UrdfError::EmptyName("joint"));
        }
        if joint_names.insert(name, j).is_some() {
            return Err(UrdfError::DuplicateJoint(name.to_owned()));
        }
        let find = |role, link: &str| {
            link_index.get(link).copied().ok_or_else(|| UrdfError::DanglingJoint {
                joint: name.to_owned(),
                role,
                link: link.to_owned(),
            })
        };
        let (p, c) = (find("parent", parent)?, find("child", child)?);
        if let Some(first) = parent_of[c] {
            return Err(UrdfError::SeveralParents {
                link: child.to_owned(),
                first: joints[first].0.to_owned(),
                second: name.to_owned(),
            });
        }
        parent_of[c] = Some(j);
        edges.push((p, c));
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&l| parent_of[l].is_none()).collect();
    if roots.len() > 1 {
        return Err(UrdfError::SeveralRoots(roots.iter().map(|&l| links[l].to_owned()).collect()));
    }
    let order = roots.first().map(|&root| topological(root, &edges, |j| j)).unwrap_or_default();
    if let (Some(&root), true) = (roots.first(), order.len() == joints.len()) {
        return Ok(Tree { root, order });
    }
    // Some links are unreachable from the root (or there is no root): they hang off a cycle.
    let mut reached = vec![false; links.len()];
    if let Some(&root) = roots.first() {
        reached[root] = true;
    }
    for &j in &order {
        reached[edges[j].1] = true;
    }
    let start = reached.iter().position(|r| !r).unwrap_or(0);
    // Walk up the parent pointers until a link repeats: the repeated stretch is the cycle.
    let mut walk = vec![start];
    let mut link = start;
    while let Some(j) = parent_of[link] {
        link = edges[j].0;
        if let Some(at) = walk.iter().position(|&l| l == link) {
            walk.drain(..at);
            break;
        }
        walk.push(link);
    }
    walk.reverse();
    Err(UrdfError::Cycle(walk.iter().map(|&l| links[l].to_owned()).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_are_sorted_parents_first_keeping_document_order() {
        // j0 (b→c) is listed before its parent j1 (a→b). j1 and j2 start available; j1 wins on
        // document order, which makes j0 available, and j0 then wins over j2.
        let t = validate(&["a", "b", "c", "d"], &[("j0", "b", "c"), ("j1", "a", "b"), ("j2", "a", "d")]).unwrap();
        assert_eq!(t.root, 0);
        assert_eq!(t.order, vec![1, 0, 2]);
    }

    #[test]
    fn a_cycle_is_named() {
        let e = validate(&["a", "b", "c"], &[("j0", "a", "b"), ("j1", "c", "c")]).unwrap_err();
        assert!(matches!(&e, UrdfError::Cycle(l) if l == &["c"]), "{e}");
        let e = validate(&["a", "b"], &[("j0", "a", "b"), ("j1", "b", "a")]).unwrap_err();
        assert!(matches!(&e, UrdfError::Cycle(l) if l.len() == 2), "{e}");
    }
}
