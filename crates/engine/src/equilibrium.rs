//! Equilibrium of one vehicle's contour under given node forces (the paper's eqs. 2–5).
//!
//! Instead of solving the `4n-2` equilibrium equations for positions and rod forces directly, the
//! engine minimises the contour's energy, which has the same stationary point:
//!
//! `E(u) = Σ springs w·[Φ(c) + ½·k_t·s²] + Σ rods ½·k_r·max(0, |P_{i+1}-P_i| - d_i)² - Σ f_i·u_i`
//!
//! where `u_i` is node `i`'s displacement from its anchor, `c = -n·u_i` and `s = t·u_i` the crush
//! and shear of a spring, `Φ` the spring's load–crush potential for this step ([`crate::law`]).
//! `E` is convex: the springs' force laws are non-decreasing, and a tension-only rod's penalty is
//! a convex function of the node positions. Rods are made inextensible by a stiff penalty
//! (`k_r` = [`crate::defaults::ROD_STIFFNESS_RATIO`] × the stiffest node spring), which keeps the
//! stretch far below the rod tolerance; the result reports the largest stretch found.
//!
//! Newton's method with an exact line search ([`line_root`]) minimises `E`. The Hessian couples each node
//! only to its two neighbours, so every Newton system is cyclic block-tridiagonal and solved in
//! O(n) by [`crate::cyclic`]. The gradient of `E` is the residual of the paper's equilibrium
//! equations; convergence is declared when it is negligible against the forces involved.
//!
//! The engine uses this solve to relax a loaded contour (no forces), from its last relaxed shape
//! (see `relaxed_current` in [`crate::sim`]). A spring that sits on its kink then leaves it
//! along its unloading line, so the tangent takes the unloading slope there
//! ([`crate::law::Branch::unloading_stiffness`]) and the Newton step lands close to the
//! spring-back instead of overshooting it `1/e²`-fold and searching back along the line.

use nalgebra::Matrix2;

use crate::cyclic::{BlockCyclic, Windowed};
use crate::geometry::{V2, ring_next, ring_prev};
use crate::law::SpringBranches;
use crate::model::{Spring, VehicleModel};

const MAX_NEWTON: usize = 60;
/// See [`Springs::gradient`].
const ROD_TAUT_BAND_M: f64 = 1e-10;
/// Round-off floor of a force residual: this many ulps of a rod force over the vehicle's size.
pub(crate) const ROUND_OFF_FACTOR: f64 = 1e2;

/// The residual `grad = internal - applied` of a Newton step, its window seeds (`|grad| > tol`)
/// and its right-hand side `-grad`, in one pass over the nodes; returns the largest norm of the
/// residual. That norm comes from the largest squared norm (comparisons, not `f64::max`, which
/// handles NaN in a loop every Newton iteration runs): the square root is monotone and correctly
/// rounded, so it is the largest of the norms to the bit. The relaxation and the force solve both
/// start their Newton steps with it.
pub(crate) fn residual_pass(
    internal: &[V2],
    applied: &[V2],
    tol: f64,
    grad: &mut [V2],
    seed: &mut [bool],
    rhs: &mut [V2],
) -> f64 {
    let mut g2max: f64 = 0.0;
    let rows = grad.iter_mut().zip(seed.iter_mut()).zip(rhs.iter_mut());
    for (((g, s), r), (gi, fa)) in rows.zip(internal.iter().zip(applied)) {
        *g = gi - fa;
        let g2 = g.norm_squared();
        if g2 > g2max {
            g2max = g2;
        }
        *s = g.norm() > tol;
        *r = -*g;
    }
    g2max.sqrt()
}

/// Per-step spring laws of one vehicle (history frozen at the start of the step).
pub struct Springs<'a> {
    pub model: &'a VehicleModel,
    pub branches: &'a [SpringBranches],
}

/// Energy of spring `sp` (of `model`) under the laws `br` at its node's displacement `ui`.
#[inline]
pub fn spring_potential(model: &VehicleModel, sp: &Spring, br: &SpringBranches, ui: V2) -> f64 {
    let c = -sp.normal.dot(&ui);
    let t = sp.tangent.dot(&ui);
    sp.width * (br.normal.potential(&model.laws[sp.law], c) + br.t_potential(&model.tangential_laws[sp.law], t))
}

/// How close to the root of the slope a line search stops, as a fraction of the slope at the
/// start: the curvature condition of the strong Wolfe conditions with `c₂ = 0.5` (Nocedal and
/// Wright suggest 0.9 for Newton's method). The next Newton direction corrects what the search
/// leaves, so a tighter search buys little: 0.1 took 786 Newton iterations and 1,135 slope
/// evaluations in the benchmark's run-out and 0.5 takes 758 and 932 (4.6 % fewer instructions;
/// the impact alone 0.6 % more, 2.3 % fewer over `examples/sweep`'s 54 cases). Around 0.5 the
/// counts go up and down by a few per cent from one value to the next (0.3 and 0.7 were worse).
pub const LINE_TOLERANCE: f64 = 0.5;

/// Step length along a Newton direction: where the slope `derivative(α)` of a convex, piecewise
/// quadratic function (springs change branch, rods tighten, links load) vanishes, to
/// [`LINE_TOLERANCE`] of `slope`, its (negative) value at `α = 0`. The slope is non-decreasing,
/// so its root is found by regula falsi (Illinois variant); a full step whose slope is already
/// within that fraction is taken as it is. A backtracking search would stop at whatever power of
/// two first decreased the function and waste Newton iterations on each kink of the spring laws.
pub fn line_root(slope: f64, mut derivative: impl FnMut(f64) -> f64) -> f64 {
    let tol = LINE_TOLERANCE * slope.abs();
    let mut d1 = derivative(1.0);
    if d1 <= tol {
        return 1.0;
    }
    let (mut a0, mut d0, mut a1) = (0.0, slope, 1.0);
    let mut alpha = 1.0;
    let mut side = 0;
    for _ in 0..12 {
        alpha = a0 - d0 * (a1 - a0) / (d1 - d0);
        let d = derivative(alpha);
        if d.abs() <= tol {
            break;
        }
        if d < 0.0 {
            a0 = alpha;
            d0 = d;
            if side == -1 {
                d1 *= 0.5;
            }
            side = -1;
        } else {
            a1 = alpha;
            d1 = d;
            if side == 1 {
                d0 *= 0.5;
            }
            side = 1;
        }
    }
    alpha
}

/// Outcome of one equilibrium solve.
#[derive(Clone, Copy, Debug, Default)]
pub struct SolveStats {
    pub iterations: usize,
    pub converged: bool,
}

/// Reusable buffers for the Newton iterations.
#[derive(Clone, Debug)]
pub struct Workspace {
    grad: Vec<V2>,
    /// `-grad`, the right-hand side of the Newton step.
    rhs: Vec<V2>,
    step: Vec<V2>,
    cache: GradientCache,
    window: Windowed,
    seed: Vec<bool>,
    rods: Vec<usize>,
    moved: Vec<usize>,
    line: LineTerms,
    /// The force solve's cache of this contour (loading tangent), kept between steps.
    pub force_cache: GradientCache,
    /// The force solve's buffers for this contour, kept between steps.
    pub force_scratch: crate::forces::ForceScratch,
    /// Spring energy and rod stretches of the contour's last loaded shape.
    pub shape: ShapeCache,
}

impl Workspace {
    pub fn new(n: usize) -> Workspace {
        Workspace {
            grad: vec![V2::zeros(); n],
            rhs: vec![V2::zeros(); n],
            step: vec![V2::zeros(); n],
            cache: GradientCache::with_tangent(n, true),
            window: Windowed::default(),
            seed: vec![false; n],
            rods: Vec::new(),
            moved: Vec::new(),
            line: LineTerms::default(),
            force_cache: GradientCache::new(n),
            force_scratch: Default::default(),
            shape: ShapeCache::default(),
        }
    }
}

/// The internal energy's gradient and tangent matrix, kept term by term (each spring's and each
/// rod's part) so that after a step that moved a few nodes only their springs and the rods next
/// to them are evaluated again. The force solve's Newton steps move only the chains a dent drags
/// (see [`crate::cyclic::Windowed`]), a fraction of the contour. Each node's sum is formed in the
/// order [`Springs::internal_gradient`] forms it, so the values are the same to the bit.
///
/// A cache kept across calls ([`GradientCache::sync`]) also remembers the displacement and the
/// spring laws each node was evaluated with, so the next call evaluates only the nodes that
/// changed since: between two steps that is the dent, not the contour.
///
/// The terms are stored node by node (`NodeTerms`) and the moved nodes are taken as runs of
/// consecutive nodes, the shape a Newton step's windows have: a run's springs, then the rods from
/// the node before it to its last node, then the sums of the nodes from the one before it to the
/// one after it. Kept as a vector per kind of term, with a dirty flag per node and per rod, the
/// bookkeeping cost about 300 instructions per node moved (callgrind, stop 31), as much as
/// evaluating the node's springs.
#[derive(Clone, Debug, Default)]
pub struct GradientCache {
    /// Which slope a spring on its kink contributes to the tangent (see `Springs::spring_tangent`).
    unloading: bool,
    /// Displacement of each node and key of each spring's laws when they were last evaluated.
    at: Vec<V2>,
    laws: Vec<[f64; 3]>,
    /// Whether every term has been evaluated once.
    valid: bool,
    terms: Vec<NodeTerms>,
    /// Gradient of the internal energy (no applied forces).
    pub grad: Vec<V2>,
    pub hess: BlockCyclic,
    /// The runs of the nodes being refreshed (first node, length), kept for their storage.
    runs: Vec<(usize, usize)>,
}

/// One node's terms: those of its two springs and of the rod from it to the next node.
#[derive(Clone, Copy, Debug, Default)]
struct NodeTerms {
    spring_g: [V2; 2],
    /// Magnitude of each spring's normal force.
    spring_f: [f64; 2],
    spring_h: [Matrix2<f64>; 2],
    /// The rod's force on the next node if it is stretched, and its tangent block if it is taut.
    rod_g: Option<V2>,
    rod_h: Option<Matrix2<f64>>,
}

impl GradientCache {
    /// A cache whose tangent takes the loading slope at a kink (what a force solve meets).
    pub fn new(n: usize) -> GradientCache {
        GradientCache::with_tangent(n, false)
    }

    /// A cache whose tangent takes the unloading slope at a kink if `unloading`.
    pub fn with_tangent(n: usize, unloading: bool) -> GradientCache {
        GradientCache {
            unloading,
            at: Vec::new(),
            laws: Vec::new(),
            valid: false,
            terms: vec![NodeTerms::default(); n],
            grad: vec![V2::zeros(); n],
            hess: BlockCyclic::zeros(n),
            runs: Vec::new(),
        }
    }

    /// Evaluates every term at `u`.
    pub fn compute_all(&mut self, sp: &Springs, u: &[V2]) {
        let n = u.len();
        if self.grad.len() != n {
            *self = GradientCache::with_tangent(n, self.unloading);
        }
        self.at.clear();
        self.at.resize(n, V2::zeros());
        self.laws.clear();
        self.laws.extend(sp.branches.iter().map(law_key));
        self.runs.clear();
        self.runs.push((0, n));
        self.refresh(sp, u);
        self.valid = true;
    }

    /// Brings every term up to date for `u` and the laws of `sp`, evaluating again only the
    /// nodes whose displacement or spring laws changed since the last evaluation (and the rods
    /// next to them). The values are those [`GradientCache::compute_all`] would give, to the bit.
    pub fn sync(&mut self, sp: &Springs, u: &[V2], moved: &mut Vec<usize>) {
        let n = u.len();
        if !self.valid || self.grad.len() != n || self.laws.len() != sp.branches.len() {
            self.compute_all(sp, u);
            return;
        }
        moved.clear();
        for i in 0..n {
            let keys = [law_key(&sp.branches[2 * i]), law_key(&sp.branches[2 * i + 1])];
            if self.at[i] != u[i] || self.laws[2 * i] != keys[0] || self.laws[2 * i + 1] != keys[1] {
                self.laws[2 * i] = keys[0];
                self.laws[2 * i + 1] = keys[1];
                moved.push(i);
            }
        }
        self.update(sp, u, moved);
    }

    /// Evaluates again the terms that depend on the nodes `moved` (the others must not have moved
    /// since the last evaluation).
    pub fn update(&mut self, sp: &Springs, u: &[V2], moved: &[usize]) {
        let n = u.len();
        self.runs.clear();
        if moved.windows(2).all(|w| w[0] < w[1]) {
            push_runs(&mut self.runs, moved.iter().copied(), n);
        } else {
            // Not the windows' ascending order (no caller hands over such a list today).
            let mut sorted = moved.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            push_runs(&mut self.runs, sorted.into_iter(), n);
        }
        self.refresh(sp, u);
    }

    /// Evaluates the springs of the nodes in `self.runs`, the rods with an end among them, and
    /// the sums of every node those touch.
    fn refresh(&mut self, sp: &Springs, u: &[V2]) {
        let n = u.len();
        let unloading = self.unloading;
        for &(first, len) in &self.runs {
            let mut i = first;
            for _ in 0..len {
                let t = &mut self.terms[i];
                for (k, s) in [2 * i, 2 * i + 1].into_iter().enumerate() {
                    (t.spring_g[k], t.spring_f[k], t.spring_h[k]) = sp.spring_terms(s, u[i], unloading);
                }
                if let Some(a) = self.at.get_mut(i) {
                    *a = u[i];
                }
                i = ring_next(i, n);
            }
            // The rods from the node before the run to its last node (every rod of a whole ring).
            let mut k = ring_prev(first, n);
            for _ in 0..(len + 1).min(n) {
                let t = &mut self.terms[k];
                (t.rod_g, t.rod_h) = sp.rod_terms(k, u);
                self.hess.upper[k] = Matrix2::zeros();
                if let Some(kb) = t.rod_h {
                    self.hess.upper[k] -= kb;
                }
                k = ring_next(k, n);
            }
        }
        // Every node one of the new terms touches: springs of the node, then the rods in the
        // order the loop over rods meets them (rod i-1 before rod i, except at node 0). A node
        // between two runs is summed twice, to the same value.
        for &(first, len) in &self.runs {
            let mut i = ring_prev(first, n);
            for _ in 0..(len + 2).min(n) {
                let t = &self.terms[i];
                let mut g = -V2::zeros() + t.spring_g[0] + t.spring_g[1];
                let mut h = Matrix2::zeros() + t.spring_h[0] + t.spring_h[1];
                let prev = &self.terms[ring_prev(i, n)];
                let (first_rod, second_rod) = if i == 0 { (t, prev) } else { (prev, t) };
                for (r, is_own) in [(first_rod, i == 0), (second_rod, i != 0)] {
                    if let Some(f) = r.rod_g {
                        if is_own {
                            g -= f;
                        } else {
                            g += f;
                        }
                    }
                    if let Some(kb) = r.rod_h {
                        h += kb;
                    }
                }
                self.grad[i] = g;
                self.hess.diag[i] = h;
                i = ring_next(i, n);
            }
        }
    }

    /// The largest spring force (a force magnitude typical of the state).
    pub fn max_spring_force(&self) -> f64 {
        self.terms.iter().flat_map(|t| t.spring_f).fold(0.0, f64::max)
    }
}

/// Appends the runs of consecutive nodes of the ring of `n` that the ascending `nodes` make up
/// (first node, length); a run through node 0 is one run, starting at its first node before 0.
fn push_runs(runs: &mut Vec<(usize, usize)>, nodes: impl Iterator<Item = usize>, n: usize) {
    for i in nodes {
        match runs.last_mut() {
            Some((first, len)) if *first + *len == i => *len += 1,
            _ => runs.push((i, 1)),
        }
    }
    if runs.len() > 1 {
        let (last_first, last_len) = runs[runs.len() - 1];
        if runs[0].0 == 0 && last_first + last_len == n {
            runs.pop();
            runs[0] = (last_first, last_len + runs[0].1);
        }
    }
}

/// A contour's spring energy and largest rod stretch, kept spring by spring and rod by rod with
/// the displacement and laws each was evaluated at: a step in a long contact moves only the
/// chains of the dent, and summing every spring and rod anew each step took a tenth of such a
/// run. The sum runs in spring order and the maximum over all rods, so the values are those of
/// [`Springs::spring_energy`] and [`Springs::max_rod_stretch`], to the bit.
#[derive(Clone, Debug, Default)]
pub struct ShapeCache {
    at: Vec<V2>,
    laws: Vec<[f64; 3]>,
    potential: Vec<f64>,
    stretch: Vec<f64>,
    moved: Vec<bool>,
}

impl ShapeCache {
    /// Spring energy and largest rod stretch of displacement field `u` under the laws of `sp`.
    pub fn energy_and_stretch(&mut self, sp: &Springs, u: &[V2]) -> (f64, f64) {
        let m = sp.model;
        let n = u.len();
        if self.at.len() != n || self.potential.len() != m.springs.len() {
            // NaN equals nothing, so every term is evaluated on the first call.
            *self = ShapeCache {
                at: vec![V2::repeat(f64::NAN); n],
                laws: vec![[f64::NAN; 3]; m.springs.len()],
                potential: vec![0.0; m.springs.len()],
                stretch: vec![0.0; n],
                moved: vec![true; n],
            };
        }
        for i in 0..n {
            self.moved[i] = self.at[i] != u[i];
            self.at[i] = u[i];
        }
        for (s, spring) in m.springs.iter().enumerate() {
            let key = law_key(&sp.branches[s]);
            if self.moved[spring.node] || self.laws[s] != key {
                self.laws[s] = key;
                self.potential[s] = sp.spring_potential(s, u[spring.node]);
            }
        }
        for i in 0..n {
            let j = ring_next(i, n);
            if self.moved[i] || self.moved[j] {
                self.stretch[i] = ((m.anchors[j] + u[j]) - (m.anchors[i] + u[i])).norm() - m.rest_len[i];
            }
        }
        (self.potential.iter().sum(), self.stretch.iter().copied().fold(0.0, f64::max))
    }
}

/// The springs and rods a line search moves, with what it needs of each precomputed once per
/// Newton step: the search evaluates the energy's slope along the step a few times.
#[derive(Clone, Debug, Default)]
pub struct LineTerms {
    /// Spring, its crush and shear at the start of the line, and their rates along it.
    springs: Vec<(usize, f64, f64, f64, f64)>,
    /// Rod, the vector between its ends at the start of the line, and its rate along it.
    rods: Vec<(usize, V2, V2)>,
}

/// What a spring's laws for a step depend on besides its zone: the largest crush and shear it
/// reached and the direction of that shear ([`SpringBranches::new`]). Equal keys of the same
/// spring mean equal laws.
#[inline]
fn law_key(b: &SpringBranches) -> [f64; 3] {
    [b.normal.c_max, b.tangential.c_max, b.t_sign]
}

impl Springs<'_> {
    /// Crush of spring `s` for node displacement `u`.
    #[inline]
    pub fn crush(&self, s: usize, u: V2) -> f64 {
        -self.model.springs[s].normal.dot(&u)
    }

    /// Internal energy (springs and rods) of displacement field `u`.
    pub fn internal_energy(&self, u: &[V2]) -> f64 {
        let m = self.model;
        let mut e = 0.0;
        for (s, sp) in m.springs.iter().enumerate() {
            e += self.spring_potential(s, u[sp.node]);
        }
        let n = u.len();
        for i in 0..n {
            let j = ring_next(i, n);
            let d = (m.anchors[j] + u[j]) - (m.anchors[i] + u[i]);
            let stretch = d.norm() - m.rod_limit[i];
            if stretch > 0.0 {
                e += 0.5 * m.rod_stiffness * stretch * stretch;
            }
        }
        e
    }

    /// Energy of the spring part only (what Ed accounts), excluding the rods' penalty.
    pub fn spring_energy(&self, u: &[V2]) -> f64 {
        let m = self.model;
        m.springs.iter().enumerate().map(|(s, sp)| self.spring_potential(s, u[sp.node])).sum()
    }

    /// Energy of spring `s` at node displacement `ui`.
    #[inline]
    fn spring_potential(&self, s: usize, ui: V2) -> f64 {
        spring_potential(self.model, &self.model.springs[s], &self.branches[s], ui)
    }

    /// Gradient of the total energy and, optionally, its Hessian.
    fn gradient(&self, u: &[V2], f: &[V2], g: &mut [V2], hess: Option<&mut BlockCyclic>, unloading: bool) {
        let m = self.model;
        let n = u.len();
        for i in 0..n {
            g[i] = -f[i];
        }
        let mut h = hess;
        if let Some(h) = h.as_deref_mut() {
            h.fill_zero();
        }
        for (s, sp) in m.springs.iter().enumerate() {
            g[sp.node] += self.spring_gradient(s, u[sp.node]).0;
            if let Some(h) = h.as_deref_mut() {
                h.diag[sp.node] += self.spring_tangent(s, u[sp.node], unloading);
            }
        }
        for i in 0..n {
            let j = ring_next(i, n);
            let (fr, kb) = self.rod_terms(i, u);
            if let Some(fr) = fr {
                g[j] += fr;
                g[i] -= fr;
            }
            if let (Some(kb), Some(h)) = (kb, h.as_deref_mut()) {
                h.diag[i] += kb;
                h.diag[j] += kb;
                h.upper[i] -= kb;
            }
        }
    }

    /// Spring `s`'s part of the energy gradient at its node's displacement `ui`, and the
    /// magnitude of its normal force.
    #[inline]
    fn spring_gradient(&self, s: usize, ui: V2) -> (V2, f64) {
        let m = self.model;
        let sp = &m.springs[s];
        let c = -sp.normal.dot(&ui);
        let t = sp.tangent.dot(&ui);
        let br = &self.branches[s];
        let fc = br.normal.force(&m.laws[sp.law], c);
        let g = sp.width * (-fc * sp.normal + br.t_force(&m.tangential_laws[sp.law], t) * sp.tangent);
        (g, (sp.width * fc).abs())
    }

    /// [`Springs::spring_gradient`] and [`Springs::spring_tangent`] at once (crush and shear are
    /// computed once; the values are the same).
    #[inline]
    fn spring_terms(&self, s: usize, ui: V2, unloading: bool) -> (V2, f64, Matrix2<f64>) {
        let m = self.model;
        let sp = &m.springs[s];
        let c = -sp.normal.dot(&ui);
        let t = sp.tangent.dot(&ui);
        let br = &self.branches[s];
        let (law, tlaw) = (&m.laws[sp.law], &m.tangential_laws[sp.law]);
        let (fc, kn) = br.normal.force_stiffness(law, c, unloading);
        let (ft, kt) = br.t_force_stiffness(tlaw, t, unloading);
        let g = sp.width * (-fc * sp.normal + ft * sp.tangent);
        let h = sp.width * (kn * sp.normal * sp.normal.transpose() + kt * sp.tangent * sp.tangent.transpose());
        (g, (sp.width * fc).abs(), h)
    }

    /// Spring `s`'s part of the tangent matrix (its node's diagonal block). A spring sitting on
    /// its kink (at the largest crush it reached) has two slopes; `unloading` takes the unloading
    /// one, the slope a contour meets when it relaxes (see [`Springs::solve`]), and otherwise the
    /// loading one, what a force solve pushing further meets.
    #[inline]
    fn spring_tangent(&self, s: usize, ui: V2, unloading: bool) -> Matrix2<f64> {
        let m = self.model;
        let sp = &m.springs[s];
        let c = -sp.normal.dot(&ui);
        let t = sp.tangent.dot(&ui);
        let br = &self.branches[s];
        let (law, tlaw) = (&m.laws[sp.law], &m.tangential_laws[sp.law]);
        let (kn, kt) = if unloading {
            (br.normal.unloading_stiffness(law, c), br.t_unloading_stiffness(tlaw, t))
        } else {
            (br.normal.stiffness(law, c), br.t_stiffness(tlaw, t))
        };
        sp.width * (kn * sp.normal * sp.normal.transpose() + kt * sp.tangent * sp.tangent.transpose())
    }

    /// Rod `i`'s (node `i` to `i+1`) force on node `i+1` if it is stretched, and its tangent block
    /// if it is taut or nearly so.
    #[inline]
    fn rod_terms(&self, i: usize, u: &[V2]) -> (Option<V2>, Option<Matrix2<f64>>) {
        let m = self.model;
        let j = ring_next(i, u.len());
        let d = (m.anchors[j] + u[j]) - (m.anchors[i] + u[i]);
        let r = d.norm();
        let stretch = r - m.rod_limit[i];
        let fr = (stretch > 0.0).then(|| m.rod_stiffness * stretch * (d / r));
        // A rod that is taut, or within ROD_TAUT_BAND_M of it, enters the tangent matrix: the
        // rods of an undisturbed stretch of contour sit exactly at their rest length, and a
        // tangent that ignored them would let a pull travel along the chain one node per
        // Newton iteration. The band is far below anything a result shows.
        let kb = (stretch > -ROD_TAUT_BAND_M).then(|| {
            let e = d / r;
            let k = m.rod_stiffness;
            let ee = e * e.transpose();
            k * (ee + (stretch.max(0.0) / r) * (Matrix2::identity() - ee))
        });
        (fr, kb)
    }

    /// Minimises the energy under node forces `f` (vehicle frame), starting from `u`. The tangent
    /// takes a kinked spring's unloading slope (see the module docs): the engine relaxes loaded
    /// contours with this; for other uses it costs at most an extra Newton step.
    ///
    /// As in the force solve, a Newton step moves only the chains of nodes (joined by taut rods)
    /// that hold an unbalanced node ([`crate::cyclic::Windowed`]); the gradient is kept term by
    /// term ([`GradientCache`]) and the line search ([`line_root`]) follows the slope of the moved
    /// springs and rods only, so relaxing a dent costs in proportion to the dent, not to the contour.
    pub fn solve(&self, f: &[V2], u: &mut [V2], ws: &mut Workspace) -> SolveStats {
        let fmax = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut stats = SolveStats::default();
        let mut recent: Vec<f64> = Vec::with_capacity(3);
        // Round-off floor: a rod's force is its stiffness times a difference of coordinates.
        let floor = ROUND_OFF_FACTOR * self.model.rod_stiffness * self.model.radius_m.max(1.0) * f64::EPSILON;
        ws.cache.sync(self, u, &mut ws.moved);
        for it in 0..MAX_NEWTON {
            stats.iterations = it + 1;
            let scale = 1.0 + fmax + ws.cache.max_spring_force();
            let tol = (1e-9 * scale).max(floor);
            // Nodes within tolerance outside the chains of the unbalanced ones stay put.
            let gmax = residual_pass(&ws.cache.grad, f, tol, &mut ws.grad, &mut ws.seed, &mut ws.rhs);
            // Converged, or stalled at round-off (no 10 % gain in three iterations, already tiny).
            let stalled = recent.len() == 3 && gmax > 0.9 * recent[0] && gmax < 1e-6 * scale;
            if gmax <= tol || stalled {
                stats.converged = true;
                break;
            }
            if recent.len() == 3 {
                recent.remove(0);
            }
            recent.push(gmax);
            if !ws.window.refactor(&ws.cache.hess, &ws.seed) {
                break;
            }
            ws.step.iter_mut().for_each(|x| *x = V2::zeros());
            ws.window.solve_into(&ws.rhs, &mut ws.step);
            let nodes = ws.window.covered();
            ws.window.rods_into(&mut ws.rods);
            let slope: f64 = nodes.iter().map(|&i| ws.grad[i].dot(&ws.step[i])).sum();
            if !(slope < 0.0) {
                // No descent is left at machine precision: u is the minimiser.
                stats.converged = true;
                break;
            }
            self.prepare_line(u, &ws.step, nodes, &ws.rods, &mut ws.line);
            let load: f64 = nodes.iter().map(|&i| f[i].dot(&ws.step[i])).sum();
            let alpha = line_root(slope, |a| self.line_derivative(&ws.line, a) - load);
            let mut s2max: f64 = 0.0;
            for &i in nodes {
                let d = ws.step[i];
                u[i] += alpha * d;
                let s2 = d.norm_squared();
                if s2 > s2max {
                    s2max = s2;
                }
            }
            let smax = s2max.sqrt() * alpha;
            ws.cache.update(self, u, nodes);
            if smax < 1e-13 {
                stats.converged = true;
                break;
            }
        }
        stats
    }

    /// The tangent corrections for the springs that sit on their kink at `u` (at the largest crush
    /// they reached) and that the direction `d` unloads: node, and the unloading slope less the
    /// loading one (what [`crate::law::Branch::stiffness`] took there) as that node's diagonal
    /// block. Only the normal springs: see [`crate::forces`] for why.
    pub fn kink_unloading(&self, u: &[V2], d: &[V2], nodes: &[usize], out: &mut Vec<(usize, Matrix2<f64>)>) {
        let m = self.model;
        out.clear();
        for &i in nodes {
            let mut dh = Matrix2::zeros();
            for s in [2 * i, 2 * i + 1] {
                let sp = &m.springs[s];
                let br = &self.branches[s].normal;
                let c = -sp.normal.dot(&u[i]);
                if br.c_max > 0.0 && br.on_kink(c) && sp.normal.dot(&d[i]) > 0.0 {
                    dh += sp.width * (br.ku - m.laws[sp.law].slope(c)) * sp.normal * sp.normal.transpose();
                }
            }
            if dh != Matrix2::zeros() {
                out.push((i, dh));
            }
        }
    }

    /// Prepares [`Springs::line_derivative`] for the line `u + α·d`, where `d` vanishes off
    /// `nodes`; `rods` must hold every rod with an end in `nodes`.
    pub fn prepare_line(&self, u: &[V2], d: &[V2], nodes: &[usize], rods: &[usize], out: &mut LineTerms) {
        let m = self.model;
        let n = u.len();
        out.springs.clear();
        out.rods.clear();
        for &i in nodes {
            let di = d[i];
            if di == V2::zeros() {
                continue;
            }
            for k in [2 * i, 2 * i + 1] {
                let sp = &m.springs[k];
                out.springs.push((
                    k,
                    -sp.normal.dot(&u[i]),
                    -sp.normal.dot(&di),
                    sp.tangent.dot(&u[i]),
                    sp.tangent.dot(&di),
                ));
            }
        }
        for &i in rods {
            let j = ring_next(i, n);
            if d[i] == V2::zeros() && d[j] == V2::zeros() {
                continue;
            }
            out.rods.push((i, (m.anchors[j] + u[j]) - (m.anchors[i] + u[i]), d[j] - d[i]));
        }
    }

    /// Derivative of the internal energy at `u + α·d` in the direction `d`, for the line that
    /// [`Springs::prepare_line`] prepared, `∇E(u + α·d)·d`, without building the gradient.
    pub fn line_derivative(&self, lt: &LineTerms, alpha: f64) -> f64 {
        let m = self.model;
        let mut s = 0.0;
        for &(k, c0, dc, t0, dt) in &lt.springs {
            let sp = &m.springs[k];
            let br = &self.branches[k];
            let fc = br.normal.force(&m.laws[sp.law], c0 + alpha * dc);
            let ft = br.t_force(&m.tangential_laws[sp.law], t0 + alpha * dt);
            s += sp.width * (fc * dc + ft * dt);
        }
        for &(i, e0, de) in &lt.rods {
            let dd = e0 + de * alpha;
            let r = dd.norm();
            let stretch = r - m.rod_limit[i];
            if stretch > 0.0 {
                s += m.rod_stiffness * stretch * (dd / r).dot(&de);
            }
        }
        s
    }

    /// Gradient of the internal energy (spring and rod forces on the nodes, with the sign of a
    /// residual: zero in equilibrium without load) and its tangent matrix at `u`.
    pub fn internal_gradient(&self, u: &[V2], g: &mut [V2], h: &mut BlockCyclic, zero: &[V2]) {
        self.gradient(u, zero, g, Some(h), false);
    }

    /// Largest stretch of any rod beyond its rest length.
    pub fn max_rod_stretch(&self, u: &[V2]) -> f64 {
        let m = self.model;
        let n = u.len();
        (0..n)
            .map(|i| {
                let j = ring_next(i, n);
                ((m.anchors[j] + u[j]) - (m.anchors[i] + u[i])).norm() - m.rest_len[i]
            })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::ModelSettings;
    use crate::scenario::{StiffnessSet, VehicleDef, ZoneStiffness};
    use approx::assert_relative_eq;
    use std::collections::BTreeMap;

    pub(crate) fn box_vehicle(b: f64, ratio: f64) -> VehicleDef {
        let z = ZoneStiffness {
            a_n_per_m: Some(0.0),
            b_n_per_m2: Some(b),
            restitution: Some(0.2),
            tangential_ratio: Some(ratio),
            ..Default::default()
        };
        VehicleDef {
            format: None,
            id: "box".into(),
            make: "Test".into(),
            model: "Box".into(),
            years: "-".into(),
            class: "test body".into(),
            mass_kg: 1000.0,
            yaw_inertia_kgm2: Some(1500.0),
            length_m: 4.0,
            width_m: 1.6,
            wheelbase_m: 2.5,
            track_front_m: 1.4,
            track_rear_m: 1.4,
            front_overhang_m: 0.75,
            cg_to_front_axle_m: 1.25,
            contour_m: Some(vec![[2.0, -0.8], [2.0, 0.8], [-2.0, 0.8], [-2.0, -0.8]]),
            contour_dxf: None,
            stiffness: StiffnessSet { front: z.clone(), rear: z.clone(), side: z, wheel: None, corner: None },
            sources: BTreeMap::new(),
        }
    }

    fn fresh(model: &VehicleModel) -> Vec<SpringBranches> {
        let h = crate::law::SpringHistory::default();
        model
            .springs
            .iter()
            .map(|s| SpringBranches::new(&model.laws[s.law], &model.tangential_laws[s.law], &h))
            .collect()
    }

    /// The box body with tangential springs (half the normal stiffness), `nodes` nodes.
    fn sheared_box(nodes: usize) -> VehicleModel {
        VehicleModel::build(
            &box_vehicle(1.0e6, 0.5),
            &ModelSettings { nodes, corner_angle_deg: 30.0, rod_slack_m: 5e-4 },
            "v",
        )
        .expect("model")
    }

    #[test]
    fn shape_cache_gives_the_full_sums_after_moves_and_law_changes() {
        let model = sheared_box(40);
        let n = model.node_count();
        let mut branches = fresh(&model);
        let mut u: Vec<V2> =
            (0..n).map(|i| V2::new(-0.01 * (i as f64 * 0.7).sin().abs(), 0.004 * (i as f64).cos())).collect();
        let mut cache = ShapeCache::default();
        let check = |cache: &mut ShapeCache, u: &[V2], branches: &[SpringBranches]| {
            let sp = Springs { model: &model, branches };
            let (e, s) = cache.energy_and_stretch(&sp, u);
            // To the bit: the step's spring work is a difference of two such energies.
            assert_eq!(e.to_bits(), sp.spring_energy(u).to_bits());
            assert_eq!(s.to_bits(), sp.max_rod_stretch(u).to_bits());
            e
        };
        let e0 = check(&mut cache, &u, &branches);
        // Move three nodes: both their springs and the rods on either side change.
        for i in [0, 7, n - 1] {
            u[i] += V2::new(-0.02, 0.01);
        }
        let e1 = check(&mut cache, &u, &branches);
        assert!(e1 > e0, "pushing nodes in stores energy: {e0} -> {e1}");
        // A spring reaches a new largest crush: its law changes though no node moves.
        let s = 14;
        let h = crate::law::SpringHistory { c_max: 0.05, t_peak: 0.0 };
        branches[s] =
            SpringBranches::new(&model.laws[model.springs[s].law], &model.tangential_laws[model.springs[s].law], &h);
        let e2 = check(&mut cache, &u, &branches);
        assert_ne!(e1.to_bits(), e2.to_bits(), "the new law must be seen");
    }

    /// A spring on its kink that a direction unloads gets the unloading slope in place of the
    /// loading one: the loading tangent plus the correction is the unloading tangent there.
    #[test]
    fn kink_unloading_turns_the_loading_tangent_into_the_unloading_one() {
        let model = sheared_box(40);
        let n = model.node_count();
        let mut branches = fresh(&model);
        // A node in the middle of the front, both its springs with the normal +x.
        let i = (0..n).find(|&i| model.anchors[i].x > 1.99 && model.anchors[i].y.abs() < 0.2).expect("front node");
        let normal = model.springs[2 * i].normal;
        assert!((model.springs[2 * i + 1].normal - normal).norm() < 1e-12);
        let c_max = 0.05;
        let h = crate::law::SpringHistory { c_max, t_peak: 0.0 };
        for s in [2 * i, 2 * i + 1] {
            let law = model.springs[s].law;
            branches[s] = SpringBranches::new(&model.laws[law], &model.tangential_laws[law], &h);
        }
        let sp = Springs { model: &model, branches: &branches };
        let mut u = vec![V2::zeros(); n];
        u[i] = -c_max * normal;
        let nodes: Vec<usize> = (0..n).collect();
        let mut out = Vec::new();
        let mut d = vec![V2::zeros(); n];
        // Pushed further in: the loading slope stays.
        d[i] = -1e-3 * normal;
        sp.kink_unloading(&u, &d, &nodes, &mut out);
        assert!(out.is_empty(), "{out:?}");
        // Let out: the unloading slope.
        d[i] = 1e-3 * normal;
        sp.kink_unloading(&u, &d, &nodes, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].0, i);
        let mut loading = GradientCache::new(n);
        loading.compute_all(&sp, &u);
        let mut unloading = GradientCache::with_tangent(n, true);
        unloading.compute_all(&sp, &u);
        let (kl, ku) = (loading.hess.diag[i], unloading.hess.diag[i]);
        assert!((ku - kl).norm() > 1.0, "the slopes differ: {kl} {ku}");
        assert!((kl + out[0].1 - ku).norm() <= 1e-9 * ku.norm(), "{} vs {ku}", kl + out[0].1);
        // Off its kink (on the unloading line): nothing to correct.
        u[i] = -0.8 * c_max * normal;
        sp.kink_unloading(&u, &d, &nodes, &mut out);
        assert!(out.is_empty(), "{out:?}");
    }

    #[test]
    fn uniform_push_on_the_front_gives_b_times_width() {
        let model = VehicleModel::build(
            &box_vehicle(1.0e6, 0.0),
            &ModelSettings { nodes: 40, corner_angle_deg: 30.0, rod_slack_m: 5e-4 },
            "v",
        )
        .expect("model");
        let branches = fresh(&model);
        let sp = Springs { model: &model, branches: &branches };
        // Push every front node (x = 2) back with a force proportional to its width.
        let n = model.node_count();
        let mut f = vec![V2::zeros(); n];
        let total = 80_000.0;
        for i in 0..n {
            if (model.anchors[i].x - 2.0).abs() < 1e-9 {
                let w: f64 = model.springs[2 * i..2 * i + 2].iter().filter(|s| s.normal.x > 0.5).map(|s| s.width).sum();
                f[i] = V2::new(-total * w / 1.6, 0.0);
            }
        }
        let mut u = vec![V2::zeros(); n];
        let mut ws = Workspace::new(n);
        let st = sp.solve(&f, &mut u, &mut ws);
        assert!(st.converged, "{st:?}");
        // Crush = F / (B * W) everywhere on the front.
        for i in 0..n {
            if (model.anchors[i].x - 2.0).abs() < 1e-9 {
                // 2e-3: the corner nodes' side springs keep the documented shear floor (1e-3 of B).
                assert_relative_eq!(-u[i].x, total / (1.0e6 * 1.6), max_relative = 2e-3);
            }
        }
    }

    /// A cache brought up to date by `sync` after some nodes moved and some springs took new
    /// laws holds exactly what a fresh evaluation gives.
    #[test]
    fn a_synced_cache_equals_a_fresh_one_bitwise() {
        let model = sheared_box(30);
        let n = model.node_count();
        let mut branches = fresh(&model);
        let mut u: Vec<V2> =
            (0..n).map(|i| V2::new(-0.02 * (i as f64 * 0.7).sin().abs(), 0.01 * (i as f64).cos())).collect();
        let mut kept = GradientCache::new(n);
        let mut moved = Vec::new();
        kept.sync(&Springs { model: &model, branches: &branches }, &u, &mut moved);
        // Move a few nodes, give a few springs a loaded history, and sync.
        for i in [0, 3, 4, n - 1] {
            u[i] += V2::new(-0.01, 0.003);
        }
        let h = crate::law::SpringHistory { c_max: 0.05, t_peak: -0.01 };
        for s in [7, 8, 20] {
            let sp = &model.springs[s];
            branches[s] = SpringBranches::new(&model.laws[sp.law], &model.tangential_laws[sp.law], &h);
        }
        let sp = Springs { model: &model, branches: &branches };
        kept.sync(&sp, &u, &mut moved);
        assert_eq!(moved, vec![0, 3, 4, 10, n - 1], "the moved nodes and those of the changed springs");
        let mut fresh_cache = GradientCache::new(n);
        fresh_cache.compute_all(&sp, &u);
        assert_eq!(kept.grad, fresh_cache.grad);
        assert_eq!(kept.hess.diag, fresh_cache.hess.diag);
        assert_eq!(kept.hess.upper, fresh_cache.hess.upper);
        assert_eq!(kept.max_spring_force().to_bits(), fresh_cache.max_spring_force().to_bits());
    }

    /// Runs of moved nodes: across node 0, all but one node, the whole ring, and a list out of
    /// order with repeats each give what a fresh evaluation gives.
    #[test]
    fn updates_over_any_runs_equal_a_fresh_cache_bitwise() {
        let model = sheared_box(30);
        let n = model.node_count();
        let branches = fresh(&model);
        let sp = Springs { model: &model, branches: &branches };
        let mut u: Vec<V2> =
            (0..n).map(|i| V2::new(-0.02 * (i as f64 * 0.7).sin().abs(), 0.01 * (i as f64).cos())).collect();
        let mut kept = GradientCache::new(n);
        kept.compute_all(&sp, &u);
        let all_but_one: Vec<usize> = (0..n).filter(|&i| i != 5).collect();
        let whole: Vec<usize> = (0..n).collect();
        for moved in [vec![n - 2, n - 1, 0, 1], vec![0, 1, 2, n - 1], all_but_one, whole, vec![9, 2, 9, 3, 20]] {
            for &i in &moved {
                u[i] += V2::new(-0.004, 0.001 * i as f64);
            }
            kept.update(&sp, &u, &moved);
            let mut fresh_cache = GradientCache::new(n);
            fresh_cache.compute_all(&sp, &u);
            assert_eq!(kept.grad, fresh_cache.grad, "moved {moved:?}");
            assert_eq!(kept.hess.diag, fresh_cache.hess.diag, "moved {moved:?}");
            assert_eq!(kept.hess.upper, fresh_cache.hess.upper, "moved {moved:?}");
        }
        // And a fresh cache is the plain sum over springs and rods.
        let (mut g, mut h) = (vec![V2::zeros(); n], BlockCyclic::zeros(n));
        sp.internal_gradient(&u, &mut g, &mut h, &vec![V2::zeros(); n]);
        assert_eq!(kept.grad, g);
        assert_eq!(kept.hess.diag, h.diag);
        assert_eq!(kept.hess.upper, h.upper);
        let mut runs = Vec::new();
        push_runs(&mut runs, [0, 1, 4, n - 2, n - 1].into_iter(), n);
        assert_eq!(runs, vec![(n - 2, 4), (4, 1)], "the run through node 0 is one run");
    }

    /// The line search's slope is the derivative of the energy along the line (central
    /// differences, across taut and slack rods and loaded and unloading springs).
    #[test]
    fn line_derivative_is_the_slope_of_the_energy() {
        let model = VehicleModel::build(
            &box_vehicle(1.0e6, 0.5),
            &ModelSettings { nodes: 24, corner_angle_deg: 30.0, rod_slack_m: 5e-4 },
            "v",
        )
        .expect("model");
        let n = model.node_count();
        let mut branches = fresh(&model);
        let h = crate::law::SpringHistory { c_max: 0.03, t_peak: 0.004 };
        for s in 0..12 {
            let sp = &model.springs[s];
            branches[s] = SpringBranches::new(&model.laws[sp.law], &model.tangential_laws[sp.law], &h);
        }
        let sp = Springs { model: &model, branches: &branches };
        let u: Vec<V2> = (0..n).map(|i| V2::new(-0.03 * (i as f64 * 0.9).sin(), 0.01 * (i as f64).cos())).collect();
        let d: Vec<V2> =
            (0..n).map(|i| if i % 5 == 3 { V2::zeros() } else { V2::new(0.02 * (i as f64).cos(), -0.01) }).collect();
        let nodes: Vec<usize> = (0..n).collect();
        let mut lt = LineTerms::default();
        sp.prepare_line(&u, &d, &nodes, &nodes, &mut lt);
        let energy = |a: f64| {
            let x: Vec<V2> = u.iter().zip(&d).map(|(u, d)| u + d * a).collect();
            sp.internal_energy(&x)
        };
        for alpha in [0.1, 0.37, 0.8] {
            let h = 1e-6;
            let numeric = (energy(alpha + h) - energy(alpha - h)) / (2.0 * h);
            let exact = sp.line_derivative(&lt, alpha);
            assert_relative_eq!(exact, numeric, max_relative = 1e-5);
        }
    }

    #[test]
    fn a_point_load_drags_neighbours_through_the_rods() {
        let model = VehicleModel::build(
            &box_vehicle(1.0e6, 0.5),
            &ModelSettings { nodes: 60, corner_angle_deg: 30.0, rod_slack_m: 5e-4 },
            "v",
        )
        .expect("model");
        let branches = fresh(&model);
        let sp = Springs { model: &model, branches: &branches };
        let n = model.node_count();
        let i0 = (0..n)
            .find(|&i| (model.anchors[i].x - 2.0).abs() < 1e-9 && model.anchors[i].y.abs() < 1e-9)
            .expect("front centre");
        let mut f = vec![V2::zeros(); n];
        f[i0] = V2::new(-60_000.0, 0.0);
        let mut u = vec![V2::zeros(); n];
        let mut ws = Workspace::new(n);
        let st = sp.solve(&f, &mut u, &mut ws);
        assert!(st.converged);
        assert!(u[i0].x < -0.05);
        // The neighbours are pulled back too, less than the loaded node.
        let nb = ring_next(i0, n);
        assert!(u[nb].x < -1e-3 && u[nb].x > u[i0].x);
        // Rods are free within their slack (5e-4 m here) and stiff beyond it.
        assert!(sp.max_rod_stretch(&u) < 5e-4 + 1e-4);
        // Equilibrium: the spring forces carry the whole applied load.
        let mut g = vec![V2::zeros(); n];
        sp.gradient(&u, &f, &mut g, None, false);
        let gmax = g.iter().map(|v| v.norm()).fold(0.0, f64::max);
        // Against a 60 kN load: the solver stops at round-off of the stiff rods (about 1e-2 N).
        assert!(gmax < 2e-2, "residual {gmax}");
    }
}
#[cfg(test)]
mod regression {
    use super::*;
    use crate::law::SpringHistory;
    use crate::model::ModelSettings;

    /// After a uniform push the front springs back by the elastic part of its crush, stays
    /// symmetric, and pushing it back against a flat wall reloads it along the unloading line.
    #[test]
    fn relax_then_reload_against_a_wall() {
        let mut def = super::tests::box_vehicle(1.0e6, 0.0);
        for z in [&mut def.stiffness.front, &mut def.stiffness.rear, &mut def.stiffness.side] {
            z.restitution = Some(0.5);
        }
        let model =
            VehicleModel::build(&def, &ModelSettings { nodes: 24, corner_angle_deg: 30.0, rod_slack_m: 5e-4 }, "v")
                .expect("model");
        let n = model.node_count();
        let mut hist = vec![SpringHistory::default(); model.springs.len()];
        let mk = |h: &[SpringHistory]| -> Vec<SpringBranches> {
            model
                .springs
                .iter()
                .zip(h)
                .map(|(s, h)| SpringBranches::new(&model.laws[s.law], &model.tangential_laws[s.law], h))
                .collect()
        };
        let br = mk(&hist);
        let sp = Springs { model: &model, branches: &br };
        let total = 6.0e5;
        let mut f = vec![V2::zeros(); n];
        let front: Vec<usize> = (0..n).filter(|&i| (model.anchors[i].x - 2.0).abs() < 1e-9).collect();
        for &i in &front {
            let w: f64 = model.springs[2 * i..2 * i + 2].iter().filter(|s| s.normal.x > 0.5).map(|s| s.width).sum();
            f[i] = V2::new(-total * w / 1.6, 0.0);
        }
        let mut u = vec![V2::zeros(); n];
        let mut ws = Workspace::new(n);
        assert!(sp.solve(&f, &mut u, &mut ws).converged);
        let c_max = total / (1.0e6 * 1.6);
        for (h, s) in hist.iter_mut().zip(&model.springs) {
            h.update(-s.normal.dot(&u[s.node]), s.tangent.dot(&u[s.node]));
        }
        let br2 = mk(&hist);
        let sp2 = Springs { model: &model, branches: &br2 };
        let zero = vec![V2::zeros(); n];
        let loaded = u.clone();
        assert!(sp2.solve(&zero, &mut u, &mut ws).converged);
        // The relaxed shape depends on the spring laws only, not on the shape the relaxation
        // starts from (the engine reuses it while no spring reaches a new largest crush or
        // shear): from the undeformed contour and from one pushed in twice as far, it is the same.
        for scale in [0.0, 2.0] {
            let mut other: Vec<V2> = loaded.iter().map(|x| x * scale).collect();
            assert!(sp2.solve(&zero, &mut other, &mut ws).converged);
            let gap = other.iter().zip(&u).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            assert!(gap < 1e-8, "relaxed from {scale} x the loaded shape: {gap} m away");
        }
        // e = 0.5: the permanent set is c_max (1 - e²) on the straight part of the front.
        for &i in &front {
            if model.anchors[i].y.abs() < 0.7 {
                approx::assert_relative_eq!(-u[i].x, c_max * 0.75, max_relative = 1e-6);
            }
            assert!(u[i].y.abs() < 1e-6, "node {i} moved sideways by {}", u[i].y);
        }
        // Reload against a wall 0.06 m behind the relaxed front.
        let u0 = u.clone();
        let mut entries = Vec::new();
        let mut delta = Vec::new();
        let wall = 2.0 - 0.75 * c_max - 0.06;
        for i in 0..n {
            let x = model.anchors[i].x + u0[i].x;
            if x > wall {
                entries.push(crate::forces::Entry { link: delta.len(), veh: 0, node: i, g: V2::new(-1.0, 0.0) });
                delta.push(x - wall);
            }
        }
        let mut vs = vec![crate::forces::VehicleSolve {
            model: &model,
            branches: br2.clone(),
            u0: u0.clone(),
            u: u0.clone(),
            f: vec![V2::zeros(); n],
            cache: GradientCache::default(),
            scratch: Default::default(),
        }];
        let sol = crate::forces::solve(&delta, &entries, &mut vs, 1e-9, &[]);
        assert!(sol.converged, "{sol:?}");
        // Unloading slope k/e² = 4 B per metre: 0.06 m back needs 4 · B · W · 0.06 (up to c_max).
        let f_total: f64 = sol.forces.iter().sum();
        // 3e-3: the shear floor of the corner nodes' side springs adds to the front's stiffness.
        approx::assert_relative_eq!(f_total, 4.0 * 1.0e6 * 1.6 * 0.06, max_relative = 3e-3);
        for i in 0..n {
            assert!(vs[0].u[i].y.abs() < 1e-6);
        }
    }
}
