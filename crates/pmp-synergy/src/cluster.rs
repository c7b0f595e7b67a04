//! Bodies joined by couplings, solved together: the implicit stages of coupled bodies factor
//! one dense system over all their joints, the couplings' cross blocks included.
//!
//! Why not each body on its own: the W-method keeps its order with any W, but not its
//! stability. With block-diagonal W a coupling that stays active at a deadline (a spring
//! between two hands) sees its common mode over-damped and its differential mode
//! under-stiffened, and the large σ-steps of the deadline's last stretch let it drift.

use nalgebra::DMatrix;

use crate::Compliance;
use crate::scene::Scene;

/// One member of a cluster: a body and where its joints sit in y and in the cluster.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Member {
    pub body: usize,
    /// Offset of its joints in the simulation's state y.
    pub offset: usize,
    pub dof: usize,
    /// Offset of its joints in the cluster's matrix.
    pub at: usize,
}

/// A set of coupled bodies and its dense stage system (I + γh C·H over all their joints).
pub(crate) struct Cluster {
    pub members: Vec<Member>,
    pub n: usize,
    /// C·H over the cluster (column-major n×n), then the LU factors of I + γh C·H.
    pub ch: Vec<f64>,
    pub lu: Vec<f64>,
    pub piv: Vec<usize>,
    /// Gathered stage vectors.
    pub g: Vec<f64>,
    pub rhs: Vec<f64>,
    /// Per coupling of the cluster: its index in the scene and an n_a×n_b scratch block.
    pub cross: Vec<(usize, DMatrix<f64>)>,
    /// Scratch columns for C·H_ab (longest member).
    pub col_in: Vec<f64>,
    pub col_out: Vec<f64>,
}

impl Cluster {
    pub fn member(&self, body: usize) -> &Member {
        self.members.iter().find(|m| m.body == body).expect("a member of the cluster")
    }

    /// Adds `compliance` · `block` (rows of body `row`, columns of body `col`) into `ch`;
    /// `transposed` uses blockᵀ.
    pub fn add_block(
        &mut self,
        row: usize,
        col: usize,
        compliance: &Compliance,
        block: &DMatrix<f64>,
        transposed: bool,
    ) {
        let (r, c) = (*self.member(row), *self.member(col));
        let n = self.n;
        for j in 0..c.dof {
            for i in 0..r.dof {
                self.col_in[i] = if transposed { block[(j, i)] } else { block[(i, j)] };
            }
            compliance.apply(&self.col_in[..r.dof], &mut self.col_out[..r.dof]);
            for i in 0..r.dof {
                self.ch[(r.at + i) + (c.at + j) * n] += self.col_out[i];
            }
        }
    }
}

/// The clusters of `scene`: bodies joined by couplings (transitively), among those for which
/// `dense(body)` holds; `offsets` are the bodies' offsets in y.
pub(crate) fn clusters(scene: &Scene, offsets: &[usize], dense: impl Fn(usize) -> bool) -> Vec<Cluster> {
    let bodies = scene.bodies.len();
    let mut root: Vec<usize> = (0..bodies).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for c in scene.couplings.iter().filter(|c| dense(c.a) && dense(c.b)) {
        let (ra, rb) = (find(&mut root, c.a), find(&mut root, c.b));
        root[ra.max(rb)] = ra.min(rb);
    }
    let mut out = Vec::new();
    for r in 0..bodies {
        let members: Vec<usize> = (0..bodies).filter(|&b| find(&mut root, b) == r).collect();
        if members.len() < 2 {
            continue;
        }
        let mut at = 0;
        let members: Vec<Member> = members
            .into_iter()
            .map(|body| {
                let dof = scene.bodies[body].model.dof();
                let m = Member { body, offset: offsets[body], dof, at };
                at += dof;
                m
            })
            .collect();
        let n = at;
        let longest = members.iter().map(|m| m.dof).max().unwrap_or(0);
        let dof = |b: usize| scene.bodies[b].model.dof();
        let cross = scene
            .couplings
            .iter()
            .enumerate()
            .filter(|(_, c)| members.iter().any(|m| m.body == c.a))
            .map(|(i, c)| (i, DMatrix::zeros(dof(c.a), dof(c.b))))
            .collect();
        out.push(Cluster {
            members,
            n,
            ch: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            g: vec![0.0; n],
            rhs: vec![0.0; n],
            cross,
            col_in: vec![0.0; longest],
            col_out: vec![0.0; longest],
        });
    }
    out
}
