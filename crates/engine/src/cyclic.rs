//! Symmetric cyclic block-tridiagonal systems with 2×2 blocks, solved in O(n).
//!
//! The contour of a vehicle is a ring: node `i` is coupled to nodes `i-1` and `i+1` only (by its
//! rods), so the Hessian of the contour energy is block-tridiagonal with two corner blocks that
//! close the ring. The solve splits off the last node: the first `n-1` block rows form an ordinary
//! block-tridiagonal system (block Thomas elimination), the last node's unknown follows from a
//! 2×2 Schur complement. The Hessian is symmetric positive definite (every node has its own
//! springs), so elimination without pivoting is stable. This replaces the paper's dense
//! `(4n-2)`-unknown Newton–Raphson solves, which made it take minutes per impact.
//!
//! Most Newton steps move only part of the ring ([`Windowed`]): an open chain of nodes between two
//! slack rods, which is plain block-tridiagonal and is eliminated straight along the chain.

use nalgebra::{Matrix2, Vector2};

use crate::geometry::{ring_add, ring_next, ring_prev};

type M2 = Matrix2<f64>;
type V = Vector2<f64>;

/// The matrix: `diag[i]` = H(i,i); `upper[i]` = H(i, i+1 mod n); H(i+1, i) = upper[i]ᵀ.
#[derive(Clone, Debug, Default)]
pub struct BlockCyclic {
    pub diag: Vec<M2>,
    pub upper: Vec<M2>,
}

impl BlockCyclic {
    pub fn zeros(n: usize) -> BlockCyclic {
        BlockCyclic { diag: vec![M2::zeros(); n], upper: vec![M2::zeros(); n] }
    }

    pub fn len(&self) -> usize {
        self.diag.len()
    }

    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }

    pub fn fill_zero(&mut self) {
        self.diag.iter_mut().for_each(|m| *m = M2::zeros());
        self.upper.iter_mut().for_each(|m| *m = M2::zeros());
    }

    /// `y = H x`.
    pub fn mul(&self, x: &[V], y: &mut [V]) {
        let n = self.len();
        for i in 0..n {
            let prev = ring_prev(i, n);
            let next = ring_next(i, n);
            y[i] = self.diag[i] * x[i] + self.upper[i] * x[next] + self.upper[prev].transpose() * x[prev];
        }
    }

    /// Factorises the matrix; `None` if a pivot block is singular (the matrix is not definite).
    pub fn factor(&self) -> Option<CyclicFactor> {
        let mut f = CyclicFactor::default();
        factor_into(&self.diag, &self.upper, &mut f).then_some(f)
    }
}

/// Factorises the cyclic matrix given by `diag` and `upper` into `out`, reusing its storage;
/// `false` if a pivot block is singular.
fn factor_into(diag: &[M2], upper: &[M2], out: &mut CyclicFactor) -> bool {
    let n = diag.len();
    if n < 3 {
        return false;
    }
    let m = n - 1;
    let CyclicFactor { minv, c, q, sinv, upper: up } = out;
    minv.clear();
    minv.resize(m, M2::zeros());
    c.clear();
    c.resize(m, M2::zeros());
    for i in 0..m {
        let mut piv = diag[i];
        if i > 0 {
            piv -= upper[i - 1].transpose() * c[i - 1];
        }
        let Some(inv) = invert(&piv) else {
            return false;
        };
        minv[i] = inv;
        if i + 1 < m {
            c[i] = inv * upper[i];
        }
    }
    // Q = T⁻¹ E, where E couples rows 0 and m-1 of T to the last unknown (E is kept in `q`).
    q.clear();
    q.resize(m, M2::zeros());
    q[0] += upper[n - 1].transpose();
    q[m - 1] += upper[n - 2];
    for i in 0..m {
        let mut r = q[i];
        if i > 0 {
            r -= upper[i - 1].transpose() * q[i - 1];
        }
        q[i] = minv[i] * r;
    }
    for i in (0..m.saturating_sub(1)).rev() {
        let next = q[i + 1];
        q[i] -= c[i] * next;
    }
    let l_last = upper[n - 2].transpose();
    let u_last = upper[n - 1];
    let s = diag[n - 1] - l_last * q[m - 1] - u_last * q[0];
    let Some(si) = invert(&s) else {
        return false;
    };
    *sinv = si;
    up.clear();
    up.extend_from_slice(upper);
    true
}

fn invert(m: &M2) -> Option<M2> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let scale = m.abs().max().max(1e-300);
    if !(det.abs() > 1e-14 * scale * scale) || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    Some(M2::new(m[(1, 1)] * inv_det, -m[(0, 1)] * inv_det, -m[(1, 0)] * inv_det, m[(0, 0)] * inv_det))
}

/// A factorised [`BlockCyclic`]; each solve costs O(n).
#[derive(Clone, Debug, Default)]
pub struct CyclicFactor {
    minv: Vec<M2>,
    c: Vec<M2>,
    q: Vec<M2>,
    sinv: M2,
    upper: Vec<M2>,
}

impl CyclicFactor {
    /// Solves `H x = b`, writing `x` over `b`.
    pub fn solve_in_place(&self, b: &mut [V]) {
        let n = b.len();
        let m = n - 1;
        // Forward sweep on the first n-1 rows.
        for i in 0..m {
            let mut r = b[i];
            if i > 0 {
                r -= self.upper[i - 1].transpose() * b[i - 1];
            }
            b[i] = self.minv[i] * r;
        }
        for i in (0..m.saturating_sub(1)).rev() {
            let next = b[i + 1];
            b[i] -= self.c[i] * next;
        }
        // Last unknown from the Schur complement, then back-substitute it.
        let l_last = self.upper[n - 2].transpose();
        let u_last = self.upper[n - 1];
        let y = self.sinv * (b[m] - l_last * b[m - 1] - u_last * b[0]);
        for i in 0..m {
            b[i] -= self.q[i] * y;
        }
        b[m] = y;
    }
}

/// The parts of a contour that a Newton step has to move: maximal chains of nodes joined by
/// coupled blocks (rods that are taut or nearly so) that contain a node with a load or an
/// unbalanced force. Outside them the matrix is block-diagonal and the right-hand side is within
/// tolerance, so those nodes stay put. A dent in one corner then costs a solve over the few nodes
/// it drags, not over the whole contour.
///
/// The force solve refactorises it at every Newton iteration, so it keeps its storage between
/// factorisations ([`Windowed::refactor`]) instead of allocating per chain.
#[derive(Clone, Debug, Default)]
pub struct Windowed {
    n: usize,
    /// Active chains: first node and length (nodes `start, start+1, ...` modulo `n`).
    chains: Vec<(usize, usize, ChainFactor)>,
    /// Index into `chains` of the chain holding each node, `usize::MAX` outside them.
    chain_of: Vec<usize>,
    /// Nodes on the active chains, ascending.
    covered: Vec<usize>,
    /// Factorisations of long chains from earlier calls, kept for their storage.
    pool: Vec<CyclicFactor>,
    /// Open chains' factors, chain after chain, per node: pivot inverse, eliminated coupling to
    /// the next node, coupling to the previous node (`H(i, i-1)`).
    open: Vec<(M2, M2, M2)>,
    sub_rhs: Vec<V>,
    /// The chains' node ranges, kept for their storage.
    ranges: Vec<(usize, usize)>,
}

#[derive(Clone, Debug)]
enum ChainFactor {
    One(M2),
    /// The whole ring.
    Many(CyclicFactor),
    Two(nalgebra::Matrix4<f64>),
    /// An open chain of three or more nodes: block Thomas elimination; the pivots' inverses and
    /// the eliminated couplings `minv[p]·upper[p]` are kept in `Windowed::open` from `start`.
    Open(usize),
}

impl BlockCyclic {
    /// Factorises the chains holding a `seed` node; `None` if one of them is singular.
    pub fn factor_active(&self, seed: &[bool]) -> Option<Windowed> {
        let mut w = Windowed::default();
        w.refactor(self, seed).then_some(w)
    }
}

impl Windowed {
    /// Factorises the chains of `h` holding a `seed` node, reusing this value's storage; `false`
    /// if one of them is singular.
    pub fn refactor(&mut self, h: &BlockCyclic, seed: &[bool]) -> bool {
        let n = h.len();
        for (_, _, f) in self.chains.drain(..) {
            if let ChainFactor::Many(fac) = f {
                self.pool.push(fac);
            }
        }
        if self.n == n && self.chain_of.len() == n {
            for &i in &self.covered {
                self.chain_of[i] = usize::MAX;
            }
        } else {
            self.chain_of.clear();
            self.chain_of.resize(n, usize::MAX);
        }
        self.n = n;
        self.covered.clear();
        self.open.clear();
        // Each chain is found by walking from a seed to the slack rods on either side of it, so
        // the work follows the chains, not the ring: a long contact's windows cover a fifth of it.
        // (Entry by entry: nalgebra's matrix equality compares through iterators.)
        let coupled = |i: usize| h.upper[i].as_slice().iter().any(|x| *x != 0.0);
        for s in 0..n {
            if !seed[s] || self.chain_of[s] != usize::MAX {
                continue;
            }
            let mut first = s;
            let mut len = 1;
            while len < n && coupled(ring_prev(first, n)) {
                first = ring_prev(first, n);
                len += 1;
            }
            let chain = if len == n && coupled(ring_prev(first, n)) {
                // Every rod couples: the whole ring, closed.
                let mut fac = self.pool.pop().unwrap_or_default();
                if !factor_into(&h.diag, &h.upper, &mut fac) {
                    self.pool.push(fac);
                    return self.refuse();
                }
                (0, n, ChainFactor::Many(fac))
            } else {
                let mut last = s;
                while len < n && coupled(last) {
                    last = ring_next(last, n);
                    len += 1;
                }
                let Some(f) = self.chain_factor(h, first, len) else {
                    return self.refuse();
                };
                (first, len, f)
            };
            let c = self.chains.len();
            for p in 0..chain.1 {
                self.chain_of[ring_add(chain.0, p, n)] = c;
            }
            self.chains.push(chain);
        }
        // The chains' nodes in ascending order, from their ranges (a chain through node 0 gives
        // two): a pass over the whole ring cost as much as factorising a long contact's chains.
        let mut ranges = std::mem::take(&mut self.ranges);
        ranges.clear();
        for c in 0..self.chains.len() {
            ranges.extend(self.chain_nodes(c).into_iter().filter(|r| !r.is_empty()).map(|r| (r.start, r.end)));
        }
        ranges.sort_unstable();
        for &(a, b) in &ranges {
            self.covered.extend(a..b);
        }
        self.ranges = ranges;
        true
    }

    /// Leaves no windows after a singular chain: the chains found before it are dropped, and so is
    /// the node-to-chain map, which the next `refactor` would otherwise reset only over the nodes
    /// covered (none), keeping the dropped chains' numbers for their nodes.
    fn refuse(&mut self) -> bool {
        for (_, _, f) in self.chains.drain(..) {
            if let ChainFactor::Many(fac) = f {
                self.pool.push(fac);
            }
        }
        self.chain_of.clear();
        false
    }

    fn chain_factor(&mut self, h: &BlockCyclic, first: usize, len: usize) -> Option<ChainFactor> {
        let n = self.n;
        Some(match len {
            1 => ChainFactor::One(h.diag[first].try_inverse()?),
            2 => {
                let (a, b) = (first, ring_next(first, n));
                let u = h.upper[a];
                let mut m = nalgebra::Matrix4::zeros();
                m.fixed_view_mut::<2, 2>(0, 0).copy_from(&h.diag[a]);
                m.fixed_view_mut::<2, 2>(2, 2).copy_from(&h.diag[b]);
                m.fixed_view_mut::<2, 2>(0, 2).copy_from(&u);
                m.fixed_view_mut::<2, 2>(2, 0).copy_from(&u.transpose());
                ChainFactor::Two(m.try_inverse()?)
            }
            len => {
                // Block Thomas elimination along the chain (it is not closed into a ring).
                let start = self.open.len();
                let mut prev = M2::zeros();
                for p in 0..len {
                    let i = ring_add(first, p, n);
                    let mut piv = h.diag[i];
                    let lower = if p > 0 { h.upper[ring_add(first, p - 1, n)].transpose() } else { M2::zeros() };
                    if p > 0 {
                        piv -= lower * prev;
                    }
                    let inv = invert(&piv)?;
                    prev = if p + 1 < len { inv * h.upper[i] } else { M2::zeros() };
                    self.open.push((inv, prev, lower));
                }
                ChainFactor::Open(start)
            }
        })
    }

    /// Solves on the active chains; every other entry of the result is zero.
    pub fn solve(&self, rhs: &[V]) -> Vec<V> {
        let mut out = vec![V::zeros(); self.n];
        let mut scratch = Vec::new();
        for c in 0..self.chains.len() {
            self.solve_chain(c, rhs, &mut out, &mut scratch);
        }
        out
    }

    /// Like [`Windowed::solve`], into `out` (which must be zero off the active chains).
    pub fn solve_into(&mut self, rhs: &[V], out: &mut [V]) {
        let mut scratch = std::mem::take(&mut self.sub_rhs);
        for c in 0..self.chains.len() {
            self.solve_chain(c, rhs, out, &mut scratch);
        }
        self.sub_rhs = scratch;
    }

    /// Solves on active chain `c` only, into `out`, writing every node of the chain and no other:
    /// for a right-hand side that vanishes off the chain, the rest of the solution is zero. The
    /// force solve's per-link columns have one or two non-zero entries, on one or two chains.
    pub fn solve_on_chain(&mut self, c: usize, rhs: &[V], out: &mut [V]) {
        let mut scratch = std::mem::take(&mut self.sub_rhs);
        self.solve_chain(c, rhs, out, &mut scratch);
        self.sub_rhs = scratch;
    }

    /// The active chain holding node `i`, if any (an index for [`Windowed::solve_on_chain`] and
    /// [`Windowed::chain_nodes`]).
    pub fn chain_of(&self, i: usize) -> Option<usize> {
        self.chain_of.get(i).copied().filter(|c| *c != usize::MAX)
    }

    /// The nodes of active chain `c`, as two ranges of node indices (the second is empty unless
    /// the chain runs through node 0): loops over one chain's nodes run over slices.
    pub fn chain_nodes(&self, c: usize) -> [std::ops::Range<usize>; 2] {
        let (first, len) = (self.chains[c].0, self.chains[c].1);
        let end = first + len;
        if end <= self.n { [first..end, 0..0] } else { [first..self.n, 0..end - self.n] }
    }

    fn solve_chain(&self, c: usize, rhs: &[V], out: &mut [V], scratch: &mut Vec<V>) {
        let n = self.n;
        let (first, len, f) = (self.chains[c].0, self.chains[c].1, &self.chains[c].2);
        match f {
            ChainFactor::One(inv) => out[first] = inv * rhs[first],
            ChainFactor::Two(inv) => {
                let (a, b) = (first, ring_next(first, n));
                let x = inv * nalgebra::Vector4::new(rhs[a].x, rhs[a].y, rhs[b].x, rhs[b].y);
                out[a] = V::new(x[0], x[1]);
                out[b] = V::new(x[2], x[3]);
            }
            ChainFactor::Open(start) => {
                let f = &self.open[*start..*start + len];
                // Forward sweep into `out`, then back substitution in place. The sweep is zero up
                // to the first non-zero right-hand side: the force solve's per-link columns have
                // one or two, somewhere along the chain.
                let [head, tail] = self.chain_nodes(c);
                let zeros = |r: &[V]| r.iter().take_while(|x| **x == V::zeros()).count();
                let mut lead = zeros(&rhs[head.clone()]);
                if lead == head.len() {
                    lead += zeros(&rhs[tail]);
                }
                let mut prev = V::zeros();
                let mut i = first;
                for _ in 0..lead {
                    out[i] = V::zeros();
                    i = ring_next(i, n);
                }
                for (inv, _, lower) in &f[lead..] {
                    prev = inv * (rhs[i] - lower * prev);
                    out[i] = prev;
                    i = ring_next(i, n);
                }
                let mut i = ring_add(first, len - 1, n);
                let mut next = out[i];
                for (_, c, _) in f[..len - 1].iter().rev() {
                    i = ring_prev(i, n);
                    next = out[i] - c * next;
                    out[i] = next;
                }
            }
            ChainFactor::Many(fac) => {
                scratch.clear();
                scratch.extend((0..len).map(|p| rhs[ring_add(first, p, n)]));
                fac.solve_in_place(scratch);
                for (p, x) in scratch.iter().enumerate() {
                    out[ring_add(first, p, n)] = *x;
                }
            }
        }
    }

    /// Whether node `i` lies on an active chain.
    pub fn covers(&self, i: usize) -> bool {
        self.chain_of.get(i).is_some_and(|c| *c != usize::MAX)
    }

    /// The nodes on the active chains, ascending: the only ones a solve can move.
    pub fn covered(&self) -> &[usize] {
        &self.covered
    }

    /// The rods with an end on the covered nodes (rod `k` joins nodes `k` and `k+1`), ascending,
    /// into `out`: each covered node's own rod, and the one before a chain's first node. The
    /// covered nodes come ascending, so only the rod before node 0 (the last one) is out of
    /// place; it goes last, once. (Sorting them took 1 % of a run-out.)
    pub fn rods_into(&self, out: &mut Vec<usize>) {
        let n = self.n;
        out.clear();
        let mut last_rod = false;
        for &i in &self.covered {
            if i == 0 {
                last_rod = true;
            } else if !self.covers(i - 1) {
                out.push(i - 1);
            }
            out.push(i);
        }
        if last_rod && out.last() != Some(&(n - 1)) {
            out.push(n - 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A deterministic SPD test matrix: springs to ground on every node, rods between neighbours.
    fn sample(n: usize) -> BlockCyclic {
        let mut h = BlockCyclic::zeros(n);
        for i in 0..n {
            let a = i as f64 * 0.7;
            let dir = V::new(a.cos(), a.sin());
            let k_rod = if i % 3 == 0 { 0.0 } else { 50.0 + i as f64 };
            let r = k_rod * dir * dir.transpose() + 0.1 * k_rod * M2::identity();
            let next = ring_next(i, n);
            h.diag[i] += r + M2::new(3.0 + i as f64 * 0.1, 0.2, 0.2, 2.0);
            h.diag[next] += r;
            h.upper[i] -= r;
        }
        h
    }

    fn dense(h: &BlockCyclic) -> DMatrix<f64> {
        let n = h.len();
        let mut d = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            let next = ring_next(i, n);
            for r in 0..2 {
                for c in 0..2 {
                    d[(2 * i + r, 2 * i + c)] += h.diag[i][(r, c)];
                    d[(2 * i + r, 2 * next + c)] += h.upper[i][(r, c)];
                    d[(2 * next + c, 2 * i + r)] += h.upper[i][(r, c)];
                }
            }
        }
        d
    }

    #[test]
    fn solve_matches_dense_lu() {
        for &n in &[3usize, 4, 7, 50, 121] {
            let h = sample(n);
            let f = h.factor().expect("definite");
            let b: Vec<V> = (0..n).map(|i| V::new((i as f64).sin(), (i as f64 * 0.3).cos())).collect();
            let mut x = b.clone();
            f.solve_in_place(&mut x);
            let d = dense(&h);
            let bd = nalgebra::DVector::from_iterator(2 * n, b.iter().flat_map(|v| [v.x, v.y]));
            let xd = d.lu().solve(&bd).expect("regular");
            for i in 0..n {
                assert!((x[i].x - xd[2 * i]).abs() < 1e-10, "n={n} i={i}");
                assert!((x[i].y - xd[2 * i + 1]).abs() < 1e-10, "n={n} i={i}");
            }
            // And the residual of the product form.
            let mut y = vec![V::zeros(); n];
            h.mul(&x, &mut y);
            for i in 0..n {
                assert!((y[i] - b[i]).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn windowed_solve_matches_the_full_solve_on_decoupled_chains() {
        for n in [7usize, 20, 51] {
            let mut h = sample(n);
            // Cut the ring in three places.
            for k in [1usize, n / 2, n - 2] {
                let r = h.upper[k];
                h.upper[k] = M2::zeros();
                h.diag[k] -= -r * 0.0;
            }
            let full = h.factor().expect("definite");
            let seed: Vec<bool> = (0..n).map(|i| i == 0 || i == n / 2 + 1).collect();
            let win = h.factor_active(&seed).expect("definite");
            // A right-hand side that lives on the seeded chains only.
            let mut b: Vec<V> = (0..n).map(|i| V::new((i as f64).sin(), (i as f64).cos())).collect();
            for i in 0..n {
                if !win.covers(i) {
                    b[i] = V::zeros();
                }
            }
            let mut x = b.clone();
            full.solve_in_place(&mut x);
            let y = win.solve(&b);
            for i in 0..n {
                assert!((x[i] - y[i]).norm() < 1e-10, "n={n} i={i}");
            }
        }
    }

    /// The windows are the chains of coupled rods that hold a seed, found from the seeds: the
    /// whole ring when every rod couples, an open chain round the ring when one rod is slack, a
    /// chain through node 0, single nodes and pairs; each solve matches the full one.
    #[test]
    fn windows_follow_the_coupled_rods_from_the_seeds() {
        let n = 12;
        let ring = |cuts: &[usize]| {
            let mut h = BlockCyclic::zeros(n);
            for i in 0..n {
                let a = i as f64 * 0.7;
                let dir = V::new(a.cos(), a.sin());
                let r = (40.0 + i as f64) * dir * dir.transpose() + 4.0 * M2::identity();
                h.diag[i] += r + M2::new(3.0, 0.2, 0.2, 2.0);
                h.diag[ring_next(i, n)] += r;
                if !cuts.contains(&i) {
                    h.upper[i] -= r;
                }
            }
            h
        };
        let cases: [(&[usize], &[usize]); 7] = [
            (&[], &[5]),
            (&[n - 1], &[3]),
            (&[3], &[0, 7]),
            (&[n - 1, 0], &[0]),
            (&[2, 3, 9], &[3, 4, 10]),
            (&[1, 5, 6], &[6, 11]),
            (&[4, 8], &[]),
        ];
        for (cuts, seeds) in cases {
            let h = ring(cuts);
            let seed: Vec<bool> = (0..n).map(|i| seeds.contains(&i)).collect();
            let win = h.factor_active(&seed).expect("definite");
            // Covered: the nodes joined to a seed by coupled rods, walking either way.
            let mut expected = vec![false; n];
            for &s0 in seeds {
                expected[s0] = true;
                let (mut i, mut j) = (s0, s0);
                for _ in 0..n {
                    if !cuts.contains(&i) {
                        i = ring_next(i, n);
                        expected[i] = true;
                    }
                    if !cuts.contains(&ring_prev(j, n)) {
                        j = ring_prev(j, n);
                        expected[j] = true;
                    }
                }
            }
            let covered: Vec<usize> = (0..n).filter(|&i| expected[i]).collect();
            assert_eq!(win.covered(), &covered[..], "cuts {cuts:?}, seeds {seeds:?}");
            // On the covered chains the windowed solve is the full one.
            let b: Vec<V> = (0..n)
                .map(|i| if expected[i] { V::new((i as f64).sin(), (i as f64).cos() + 0.5) } else { V::zeros() })
                .collect();
            let mut x = b.clone();
            h.factor().expect("definite").solve_in_place(&mut x);
            let y = win.solve(&b);
            for i in 0..n {
                assert!((x[i] - y[i]).norm() < 1e-10, "cuts {cuts:?}, seeds {seeds:?}, node {i}");
            }
        }
    }

    /// A refused factorisation leaves no windows, and the next one of a regular matrix is whole:
    /// the chains found before the singular one must not keep their nodes.
    #[test]
    fn a_window_after_a_singular_one_is_whole() {
        let n = 20;
        let mut h = sample(n);
        // Two chains, cut at rods 4 and 12; the second (nodes 5..=12) singular at node 9.
        for k in [4usize, 12] {
            h.upper[k] = M2::zeros();
        }
        let good = h.clone();
        h.diag[9] = M2::zeros();
        h.upper[8] = M2::zeros();
        h.upper[9] = M2::zeros();
        let seed: Vec<bool> = (0..n).map(|i| i == 0 || i == 6 || i == 9).collect();
        let mut win = Windowed::default();
        assert!(!win.refactor(&h, &seed), "node 9 alone is singular");
        assert!(win.covered().is_empty());
        assert!((0..n).all(|i| win.chain_of(i).is_none() && !win.covers(i)));
        assert!(win.refactor(&good, &seed));
        let expected = good.factor_active(&seed).expect("definite");
        assert_eq!(win.covered(), expected.covered());
        let b: Vec<V> = (0..n).map(|i| V::new((i as f64).sin(), 1.0)).collect();
        let (x, y) = (win.solve(&b), expected.solve(&b));
        for i in 0..n {
            assert_eq!(x[i], y[i], "node {i}");
        }
    }

    #[test]
    fn singular_matrix_is_refused() {
        let h = BlockCyclic::zeros(5);
        assert!(h.factor().is_none());
    }
}
