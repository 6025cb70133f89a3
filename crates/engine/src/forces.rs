//! The force solve: pair forces `F_l >= 0` along the PDOF such that, once the contours have
//! deformed under them in equilibrium, every intrusion is closed (the paper's eqs. 6–9).
//!
//! The paper adjusts trial forces with `dF = b·(δ - u_A - u_B)` and re-solves the `4n-2`
//! equilibrium equations of both contours after every adjustment, by dense Newton–Raphson: the
//! part it reports as slow. Here the same conditions are the optimality (KKT) conditions of one
//! convex problem — minimise the contours' energy `Σ_v E_v(u_v)` subject to
//! `closure_l(u) >= δ_l` for every link `l` — and the link forces are its Lagrange multipliers.
//!
//! It is solved by the augmented Lagrangian method: for multipliers `λ`, minimise
//! `Σ_v E_v(u_v) + Σ_l [max(0, λ_l + κ(δ_l - closure_l))² - λ_l²] / 2κ`
//! over all contours at once, then set `λ_l ← max(0, λ_l + κ(δ_l - closure_l))`; each update
//! shrinks the closure error by about `k_link / κ`. The minimisation is Newton's method with an
//! exact line search ([`line_root`]) on that (convex, C¹) function, so it converges whatever the
//! spring laws do — stiff unloading lines that turn into soft loading curves, rods that tighten. Its
//! Hessian is block-diagonal over vehicles, each block the cyclic block-tridiagonal tangent of a
//! contour (O(n) factorisation, [`crate::cyclic`]), plus `κ·g_l·g_lᵀ` for each link that carries
//! force. Those low-rank terms are taken in by the Woodbury identity: one O(n) solve per link and
//! a dense system only as large as the number of loaded links — a few to a few dozen — never the
//! `4n-2` contour unknowns. Links that express the same contact twice (from either body) simply
//! share its force.
//!
//! **Looking ahead.** A link's penalty switches on where its closure falls short of its
//! intrusion, and the stiff penalty makes that a sharp kink: a Newton direction computed with
//! the link off runs into it, and the line search stops there, a few per cent along. So each
//! Newton step first computes the direction as the present state of the links says, then asks
//! which links the full step would switch on or off, and if any, computes it again from the model
//! in which they are switched, each at the force its quadratic gives at the start (negative for
//! one that is not yet loaded), as the first step of an update already does for the links that
//! carried force. That costs one `H⁻¹ g_l` per link added and a small dense solve (the windows'
//! factors are reused); the line search still follows the true function, and a direction that
//! does not descend it is replaced by the first one, and one that the line search cuts short ends
//! the looking ahead for the rest of the update (`AHEAD_MIN_STEP`). On the example impact this
//! cut the Newton iterations from 288 to 230 and the run's instructions by 13 % (2 % in its
//! run-out); a second round of looking ahead gained nothing, nor did looking ahead only at links
//! switching on (280 iterations) or only at links switching off (249), nor at rods going taut.
//!
//! **Springs on their kinks.** A solve starts from the last step's loaded shape, where every
//! spring that step loaded sits on its kink (at the largest crush it reached), and the tangent
//! there takes the loading slope ([`crate::law::Branch::stiffness`]): the next load most often
//! pushes further. Where the contact moves on, the first direction unloads some of them instead,
//! and with the loading slope it overshoots their spring-back by the ratio of the two slopes
//! (the unloading line is about `1/e²` times steeper), so the line search stops short. The
//! solve's first direction is therefore computed again, once, with those springs' unloading
//! slope ([`Springs::kink_unloading`]; both branches give the same force at the kink, so only
//! the tangent changes) from the same links' model, and kept if it descends. On the example
//! impact this took the Newton iterations from 231 to 221, the line-search evaluations from 437
//! to 330 and the instructions by 4.6 %; in its run-out the second factorisations cost what they
//! save (+0.05 %). Doing it at every Newton step cost more than it gained (the run-out +2.8 %:
//! after the first step the springs are off their kinks, and the test is a pass over the
//! windows), and so did the shear springs' kinks too (impact −1.2 %, run-out +2.1 %).

use nalgebra::{DMatrix, DVector};

use crate::cyclic::Windowed;
use crate::equilibrium::{GradientCache, LineTerms, Springs, line_root, residual_pass};
use crate::geometry::V2;
use crate::law::SpringBranches;
use crate::model::VehicleModel;

/// Newton iterations per multiplier update, and multiplier updates.
const MAX_NEWTON: usize = 50;
const MAX_UPDATES: usize = 30;
/// Largest force left unbalanced at any node when a Newton solve stops, relative to the largest
/// applied force: 1e-7 of 100 kN is 0.01 N, a displacement error of about 0.1 µm. (At 1e-9 the
/// last Newton step of many updates only took 1 N down to round-off: 3 % of the Newton iterations
/// over the 54 cases of `examples/sweep`, 5 % in the example impact. At 1e-6 the mirror image of the
/// example no longer agrees to 1e-9 of the impact speed, tests/balances.rs.)
const NEWTON_TOLERANCE: f64 = 1e-7;
/// Penalty stiffness relative to the stiffest node spring of the vehicles in contact, for the
/// first multiplier update and for the later ones. It sets the path, not the answer (every solve
/// ends within the closure tolerance): stiffer, and each update gains more, but links that sit at
/// zero force flip on and off between Newton steps; softer, and more updates are needed. The
/// first update of a solve with new intrusions meets them and the branch changes, where the soft
/// penalty is robust (on the example impact, against 1e4 throughout: 1e3 took 10 % fewer Newton
/// iterations, 1e2 about as many as 1e3 and a fifth fewer line-search evaluations, 3e1 more);
/// the later ones start next to the solution, where the stiff one shrinks the closure error
/// faster. A solve whose intruded links all carried force last step (a contact that goes
/// on, as in a long sliding contact) starts there too, and takes the stiff one from the first
/// update: most such solves then end after one update instead of two (13 % fewer Newton
/// iterations in the example's run-out). The stiff one is 1e5: against 1e4 it leaves a third
/// update to fewer solves, 10 % fewer Newton iterations over the 54 cases of `examples/sweep`
/// (6 % in the example impact, 15 % in its run-out); 1e6 gained no more, 1e7 lost.
const PENALTY_RATIO: [f64; 2] = [1e2, 1e5];
/// Newton iterations the soft first update of a solve with new intrusions may take. That update
/// only brings the multipliers near the contact forces for the stiff ones, which converge to the
/// tolerance whatever it leaves (the closure and balance checks are theirs). Run to convergence it
/// took 15–20 iterations per loading step of the example impact, most of them crossing spring and
/// rod kinks on the way to a balance that the next update moves again. Stopped after 6, the
/// example's impact took 288 Newton iterations instead of 324, its run-out 845 instead of 897,
/// the 54 cases of `examples/sweep` 60,797 instead of 64,132 (3 took 328, 4 to 9 took 281–299;
/// the stiff updates then do the soft one's work).
const SOFT_NEWTON: usize = 6;
/// A look-ahead direction whose line search stops short of this fraction of the step ends the
/// look-ahead for the rest of the update. Its model then switched links that the step does not
/// reach, and that can repeat: in one Monte Carlo sample of the example the same five links were
/// switched at every Newton step of every update, each step a hundred thousandth of the last, until
/// the solve gave up with its contours far from balance (delta-V 108 km/h instead of 42). 0.01,
/// 0.05 and 0.3 did about as well on the example; 0.1 took the fewest Newton iterations.
const AHEAD_MIN_STEP: f64 = 0.1;

/// One vehicle's share of a force solve.
pub struct VehicleSolve<'m> {
    pub model: &'m VehicleModel,
    pub branches: Vec<SpringBranches>,
    /// Relaxed displacements at the start of the step (the configuration contact was found in).
    pub u0: Vec<V2>,
    /// Current displacements (the solution on return).
    pub u: Vec<V2>,
    /// Applied node forces, vehicle frame (on return: those of the solution).
    pub f: Vec<V2>,
    /// The energy's terms at `u` from an earlier solve of this contour, if the caller keeps one
    /// ([`GradientCache::sync`] brings it up to date); on return, the terms at the solution.
    pub cache: GradientCache,
    /// Buffers of an earlier solve of this contour, if the caller keeps them: a run solves
    /// forces every contact step, and allocating them each time cost a tenth of the solve.
    pub scratch: ForceScratch,
}

impl<'m> VehicleSolve<'m> {
    pub fn springs(&self) -> Springs<'_> {
        Springs { model: self.model, branches: &self.branches }
    }
}

/// Where a unit link force acts on a vehicle: node and force vector (vehicle frame). The closure
/// of the link is `Σ g·(u - u0)` over its entries.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub link: usize,
    pub veh: usize,
    pub node: usize,
    pub g: V2,
}

/// A link and the (node, unit force) pairs where it acts on one vehicle.
type LinkOnVehicle = (usize, std::ops::Range<usize>);

/// Outcome of a force solve.
#[derive(Clone, Debug, Default)]
pub struct ForceSolution {
    pub forces: Vec<f64>,
    pub iterations: usize,
    pub converged: bool,
    /// Largest violation of the closure conditions, metres.
    pub residual_m: f64,
    /// Newton iterations over all multiplier updates, and energy evaluations of the line search.
    pub newton: usize,
    pub line_search: usize,
}

/// One vehicle's working storage for a force solve, kept across its Newton iterations (and,
/// through [`VehicleSolve::scratch`], across solves).
#[derive(Clone, Debug, Default)]
pub struct ForceScratch {
    /// The entries acting on this vehicle, grouped by link (in the order of `entries` within one).
    entries: Vec<Entry>,
    /// Its links, each with the range of `entries` where it acts (grouped by link).
    links: Vec<LinkOnVehicle>,
    cache: GradientCache,
    /// Whether `cache` has been brought up to date with the solve's start.
    synced: bool,
    /// Nodes moved since `cache` was last brought up to date.
    moved: Vec<usize>,
    /// Gradient of the augmented Lagrangian with respect to this vehicle's displacements.
    grad: Vec<V2>,
    seed: Vec<bool>,
    window: Windowed,
    rhs: Vec<V2>,
    /// The Newton direction (zero off the active chains).
    dir: Vec<V2>,
    /// `H⁻¹·(-grad)` on the active chains, before the links' part of the step.
    dir0: Vec<V2>,
    /// The plain Newton direction while a look-ahead one is tried.
    fallback: Vec<V2>,
    /// `H⁻¹ g_l` for each of its active links; the vectors are reused.
    z: Vec<LinkSolve>,
    spare: Vec<LinkSolve>,
    gm: Vec<V2>,
    /// The active chain holding each entry's node, for the current windows.
    entry_chain: Vec<Option<usize>>,
    /// Rods with an end on an active chain, ascending.
    rods: Vec<usize>,
    /// The springs and rods along the current Newton direction, for the line search.
    line: LineTerms,
    /// Tangent corrections of the springs on their kinks that the first direction unloads.
    kinks: Vec<(usize, nalgebra::Matrix2<f64>)>,
    /// The cached tangent's blocks at those nodes while the corrections are in.
    kink_blocks: Vec<nalgebra::Matrix2<f64>>,
}

impl ForceScratch {
    /// Factorises the windows of the cached tangent from the seeds and solves `dir0 = H⁻¹·rhs`
    /// on them; `false` if a window is singular. The windows changed, so every `H⁻¹ g_l` is
    /// solved again when it is needed.
    fn factor_windows(&mut self) -> bool {
        if !self.window.refactor(&self.cache.hess, &self.seed) {
            return false;
        }
        self.dir0.iter_mut().for_each(|d| *d = V2::zeros());
        self.window.solve_into(&self.rhs, &mut self.dir0);
        self.spare.append(&mut self.z);
        self.window.rods_into(&mut self.rods);
        true
    }

    /// [`ForceScratch::factor_windows`] of the cached tangent with the corrections in `kinks`
    /// added; the cached tangent is then given back its blocks, to the bit.
    fn factor_windows_with_kinks(&mut self) -> bool {
        self.kink_blocks.clear();
        for &(i, dh) in &self.kinks {
            self.kink_blocks.push(self.cache.hess.diag[i]);
            self.cache.hess.diag[i] += dh;
        }
        let ok = self.factor_windows();
        for (&(i, _), &h) in self.kinks.iter().zip(&self.kink_blocks) {
            self.cache.hess.diag[i] = h;
        }
        ok
    }

    /// Ready for a solve of a contour starting from `u`, keeping the buffers' allocations.
    fn reset(&mut self, u: &[V2]) {
        let n = u.len();
        self.entries.clear();
        self.links.clear();
        self.synced = false;
        self.moved.clear();
        for v in [&mut self.grad, &mut self.rhs, &mut self.dir, &mut self.dir0, &mut self.gm] {
            v.clear();
            v.resize(n, V2::zeros());
        }
        self.seed.clear();
        self.seed.resize(n, false);
        self.spare.append(&mut self.z);
        self.spare.retain(|zs| zs.v.len() == n);
        self.rods.clear();
    }
}

/// `H⁻¹ g_l` for one link on one vehicle. It is non-zero only on the chains that hold the link's
/// nodes there (one, or two where an edge's nodes sit either side of a slack rod), so only those
/// are solved, and the direction's updates run over those chains' nodes instead of every covered
/// node.
#[derive(Clone, Debug, Default)]
struct LinkSolve {
    link: usize,
    chains: Vec<usize>,
    v: Vec<V2>,
}

/// The links' part of a Newton step, by the Woodbury identity, with its buffers: the system
/// `1/κ + G_Aᵀ H⁻¹ G_A` over the active links, its right-hand side, solution and factor.
#[derive(Default)]
struct Woodbury {
    /// Links in the solve.
    nl: usize,
    /// `g_lᵀ H⁻¹ g_m` for each link `m` whose column is solved for the current windows and every
    /// link `l > m` (row; `nl × nl`, column-major, the rows above the diagonal unset), so that a
    /// look-ahead direction solves only the columns of the links it adds.
    cols: Vec<f64>,
    have: Vec<bool>,
    /// Whether the entries' chains are to be found again (the windows changed).
    new_chains: bool,
    /// `1/κ + G_Aᵀ H⁻¹ G_A` over the active links (column-major), its factor, right-hand side and
    /// solution.
    s: Vec<f64>,
    factor: Vec<f64>,
    gy: Vec<f64>,
    t: Vec<f64>,
}

impl Woodbury {
    /// Forgets the columns: the windows' factors changed.
    fn new_windows(&mut self, nl: usize) {
        self.nl = nl;
        self.cols.clear();
        self.cols.resize(nl * nl, 0.0);
        self.have.clear();
        self.have.resize(nl, false);
        self.new_chains = true;
    }

    /// Sets each vehicle's `dir` to `(H + κ·G_A·G_Aᵀ)⁻¹·(-grad + Σ Δf_l·g_l)` for the links
    /// `active` (ascending) and the changes `shift` (link, Δf; ascending) of the applied link
    /// forces in `grad`, from `dir0 = H⁻¹·(-grad)` and the windows' factors. `H⁻¹ g_l` is solved
    /// for each link that needs it and kept in `z` until the windows change. `false` if the
    /// system is singular.
    fn direction(&mut self, work: &mut [ForceScratch], active: &[usize], shift: &[(usize, f64)], kappa: f64) -> bool {
        let nl = self.nl;
        let shifted = |l: usize| shift.binary_search_by_key(&l, |x| x.0).ok().map(|k| shift[k].1);
        if std::mem::take(&mut self.new_chains) {
            for w in work.iter_mut() {
                w.entry_chain.clear();
                w.entry_chain.extend(w.entries.iter().map(|e| w.window.chain_of(e.node)));
            }
        }
        for m in active.iter().copied().chain(shift.iter().map(|x| x.0)) {
            if self.have[m] {
                continue;
            }
            self.have[m] = true;
            let col = &mut self.cols[m * nl..(m + 1) * nl];
            for w in work.iter_mut() {
                let Ok(k) = w.links.binary_search_by_key(&m, |x| x.0) else { continue };
                let range = w.links[k].1.clone();
                for e in &w.entries[range.clone()] {
                    w.gm[e.node] += e.g;
                }
                let n = w.gm.len();
                let mut zs =
                    w.spare.pop().unwrap_or_else(|| LinkSolve { v: vec![V2::zeros(); n], ..Default::default() });
                zs.link = m;
                zs.chains.clear();
                zs.v.iter_mut().for_each(|x| *x = V2::zeros());
                for &c in w.entry_chain[range.clone()].iter().flatten() {
                    if !zs.chains.contains(&c) {
                        w.window.solve_on_chain(c, &w.gm, &mut zs.v);
                        zs.chains.push(c);
                    }
                }
                for e in &w.entries[range.clone()] {
                    w.gm[e.node] = V2::zeros();
                }
                // Only the rows of the links from `m` on: the dense solve reads the lower
                // triangle of the system (rows after the column, in the links' ascending order),
                // and the entries come grouped by link in that order.
                for e in &w.entries[range.start..] {
                    col[e.link] += e.g.dot(&zs.v[e.node]);
                }
                w.z.push(zs);
            }
        }
        let na = active.len();
        self.s.clear();
        for &m in active {
            self.s.extend(active.iter().map(|&l| self.cols[m * nl + l]));
        }
        for q in 0..na {
            self.s[q * na + q] += 1.0 / kappa;
        }
        self.gy.clear();
        self.gy.resize(na, 0.0);
        for w in work.iter_mut() {
            w.dir.copy_from_slice(&w.dir0);
            for zs in &w.z {
                if let Some(df) = shifted(zs.link) {
                    zs.add_to(&w.window, &mut w.dir, df);
                }
            }
            for (l, r) in &w.links {
                if let Ok(p) = active.binary_search(l) {
                    for e in &w.entries[r.clone()] {
                        self.gy[p] += e.g.dot(&w.dir[e.node]);
                    }
                }
            }
        }
        self.factor.clone_from(&self.s);
        self.t.clone_from(&self.gy);
        if !cholesky_solve(&mut self.factor, na, &mut self.t) {
            // Round-off left the system short of definite: an LU solve of it, whole.
            for j in 0..na {
                for i in 0..j {
                    self.s[j * na + i] = self.s[i * na + j];
                }
            }
            let s = DMatrix::from_column_slice(na, na, &self.s);
            match s.lu().solve(&DVector::from_column_slice(&self.gy)) {
                Some(x) => self.t.copy_from_slice(x.as_slice()),
                None => return false,
            }
        }
        for w in work.iter_mut() {
            for zs in &w.z {
                if let Ok(p) = active.binary_search(&zs.link) {
                    zs.add_to(&w.window, &mut w.dir, -self.t[p]);
                }
            }
        }
        true
    }
}

impl LinkSolve {
    /// `dir += v·a` on the chains where `v` lives.
    fn add_to(&self, window: &Windowed, dir: &mut [V2], a: f64) {
        for &c in &self.chains {
            for r in window.chain_nodes(c) {
                for (d, z) in dir[r.clone()].iter_mut().zip(&self.v[r]) {
                    *d += z * a;
                }
            }
        }
    }
}

/// The Newton direction again, from the tangent with the corrections in each vehicle's `kinks`
/// (the cached tangent itself is left as it was) and the links' model of `active` and `shift`.
/// Its slope from `slope` if it descends; otherwise `None`, with the direction before it put back
/// (and the windows of the cached tangent, if a corrected one was singular).
fn unloading_direction(
    work: &mut [ForceScratch],
    wb: &mut Woodbury,
    active: &[usize],
    shift: &[(usize, f64)],
    kappa: f64,
    mut slope: impl FnMut(&[ForceScratch]) -> f64,
) -> Option<f64> {
    let mut factored = true;
    for w in work.iter_mut() {
        w.fallback.clone_from(&w.dir);
        factored = factored && w.factor_windows_with_kinks();
    }
    let ok = factored && {
        wb.new_windows(wb.nl);
        wb.direction(work, active, shift, kappa)
    };
    let s = if ok { slope(work) } else { f64::NAN };
    if s < 0.0 {
        return Some(s);
    }
    for w in work.iter_mut() {
        std::mem::swap(&mut w.dir, &mut w.fallback);
    }
    if !factored {
        // A singular window leaves its vehicle's windows empty, and the line search runs over
        // them: the cached tangent's again, which factorised a moment ago (the same numbers, so
        // they do again).
        for w in work.iter_mut() {
            let again = w.factor_windows();
            debug_assert!(again, "the windows of the cached tangent factorised before");
        }
        wb.new_windows(wb.nl);
    }
    None
}

/// Factorises the symmetric positive definite `a` (`n × n`, column-major; its lower triangle is
/// read and overwritten by the Cholesky factor) and solves `a·x = b` in place of `b`; `false` if
/// a pivot is not positive. This is the small dense system of the Woodbury identity, one row per
/// loaded link. It does what nalgebra's `Cholesky::new` and `solve_mut` do on a `DMatrix`, in the
/// same order, so the numbers are the same to the bit, without their generic-size code and the
/// copies in and out of it (0.7 % of the example impact's instructions, stop 32).
fn cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    for j in 0..n {
        // Column j from row j down, less the columns before it.
        let (done, rest) = a.split_at_mut(j * n);
        let col_j = &mut rest[j..n];
        for k in 0..j {
            let col_k = &done[k * n + j..(k + 1) * n];
            let factor = -col_k[0];
            for (x, l) in col_j.iter_mut().zip(col_k) {
                *x += factor * l;
            }
        }
        let diag = col_j[0];
        if diag == 0.0 || !(diag >= 0.0) {
            return false;
        }
        let denom = diag.sqrt();
        col_j[0] = denom;
        for x in &mut col_j[1..] {
            *x /= denom;
        }
    }
    // L y = b, then Lᵀ x = y.
    for i in 0..n {
        let col = &a[i * n + i..(i + 1) * n];
        let coeff = b[i] / col[0];
        b[i] = coeff;
        for (x, l) in b[i + 1..n].iter_mut().zip(&col[1..]) {
            *x += -coeff * l;
        }
    }
    for i in (0..n).rev() {
        let col = &a[i * n + i..(i + 1) * n];
        let dot = unrolled_dot(&col[1..], &b[i + 1..n]);
        b[i] = (b[i] - dot) / col[0];
    }
    true
}

/// The dot product as nalgebra's `dotc` sums a dynamically sized one: eight running sums over
/// blocks of eight, paired, then the rest in order (see [`cholesky_solve`]).
fn unrolled_dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (xs, ys) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xs.remainder(), ys.remainder());
    for (xb, yb) in xs.zip(ys) {
        for k in 0..8 {
            acc[k] += xb[k] * yb[k];
        }
    }
    let mut res = 0.0;
    for k in 0..4 {
        res += acc[k] + acc[k + 4];
    }
    for (a, b) in xr.iter().zip(yr) {
        res += a * b;
    }
    res
}

/// Solves for the link forces and the deformed contours. `delta[l]` is link `l`'s intrusion;
/// `entries` say where a unit force of each link acts on the deformable bodies (a link with a
/// rigid obstacle has entries on one vehicle only); `guess` are starting multipliers (a good guess
/// — the forces of the last step — saves most of the work; the result does not depend on it
/// beyond the tolerance). The displacements start from `veh[..].u`.
pub fn solve(delta: &[f64], entries: &[Entry], veh: &mut [VehicleSolve], tol: f64, guess: &[f64]) -> ForceSolution {
    let nl = delta.len();
    let nv = veh.len();
    let mut out = ForceSolution {
        forces: vec![0.0; nl],
        iterations: 0,
        converged: nl == 0,
        residual_m: 0.0,
        newton: 0,
        line_search: 0,
    };
    if nl == 0 {
        return out;
    }
    let mut work: Vec<Option<ForceScratch>> = (0..nv).map(|_| None).collect();
    for e in entries {
        let w = work[e.veh].get_or_insert_with(|| {
            let vs = &mut veh[e.veh];
            let mut w = std::mem::take(&mut vs.scratch);
            w.reset(&vs.u);
            w.cache = std::mem::take(&mut vs.cache);
            w
        });
        w.entries.push(*e);
    }
    let involved: Vec<usize> = (0..nv).filter(|&v| work[v].is_some()).collect();
    // Index into `work` of each involved vehicle.
    let mut slot = vec![usize::MAX; nv];
    for (k, &v) in involved.iter().enumerate() {
        slot[v] = k;
    }
    let mut work: Vec<ForceScratch> = work.into_iter().flatten().collect();
    for w in &mut work {
        // Grouped by link in ascending order, keeping each link's entries in their order (the
        // engine hands them over so already); each link then owns a range of them.
        w.entries.sort_by_key(|e| e.link);
        let mut start = 0;
        for k in 1..=w.entries.len() {
            if k == w.entries.len() || w.entries[k].link != w.entries[start].link {
                w.links.push((w.entries[start].link, start..k));
                start = k;
            }
        }
    }
    let k_node = involved.iter().map(|&v| veh[v].model.k_node_max).fold(0.0, f64::max).max(1.0);
    let mut kappa;
    let mut lambda: Vec<f64> = (0..nl).map(|l| guess.get(l).copied().unwrap_or(0.0).max(0.0)).collect();
    let closure = |veh: &[VehicleSolve], c: &mut Vec<f64>| {
        c.clear();
        c.resize(nl, 0.0);
        for e in entries {
            c[e.link] += e.g.dot(&(veh[e.veh].u[e.node] - veh[e.veh].u0[e.node]));
        }
    };
    let mut clo = vec![0.0; nl];
    // Rate of each link's closure along the Newton direction.
    let closure_rate = |work: &[ForceScratch], c1: &mut [f64]| {
        c1.iter_mut().for_each(|x| *x = 0.0);
        for e in entries {
            c1[e.link] += e.g.dot(&work[slot[e.veh]].dir[e.node]);
        }
    };
    let mut force = vec![0.0; nl];
    let mut c1 = vec![0.0; nl];
    let mut active: Vec<usize> = Vec::with_capacity(nl);
    let mut shift: Vec<(usize, f64)> = Vec::new();
    let mut wb = Woodbury::default();
    // The first Newton step of each update predicts that the links which carried force before it
    // still do (see below): at a new update the multipliers and the penalty change, and a link
    // that the previous update left a few nanometres over-closed would otherwise switch off.
    let mut predict;
    // A link that starts intruded without a force from the last step is a new intrusion: only
    // then is the soft penalty needed (see PENALTY_RATIO).
    closure(veh, &mut clo);
    let fresh = (0..nl).any(|l| lambda[l] == 0.0 && delta[l] > clo[l]);
    let first = if fresh { 0 } else { 1 };
    for update in 0..MAX_UPDATES {
        out.iterations = update + 1;
        kappa = PENALTY_RATIO[(update + first).min(1)] * k_node;
        predict = true;
        let soft = update + first == 0;
        let mut balanced = false;
        // Whether this update still looks ahead (see AHEAD_MIN_STEP).
        let mut look_ahead = true;
        for _ in 0..if soft { SOFT_NEWTON } else { MAX_NEWTON } {
            out.newton += 1;
            closure(veh, &mut clo);
            for l in 0..nl {
                force[l] = (lambda[l] + kappa * (delta[l] - clo[l])).max(0.0);
            }
            let mut scale: f64 = 1.0;
            for (w, &v) in work.iter_mut().zip(&involved) {
                let vs = &mut veh[v];
                vs.f.iter_mut().for_each(|x| *x = V2::zeros());
                for e in &w.entries {
                    vs.f[e.node] += e.g * force[e.link];
                }
                let springs = Springs { model: vs.model, branches: &vs.branches };
                if w.synced {
                    w.cache.update(&springs, &vs.u, &w.moved);
                } else {
                    w.cache.sync(&springs, &vs.u, &mut w.moved);
                    w.synced = true;
                }
                w.moved.clear();
                // Largest norms from the largest squared norms: the square root is monotone and
                // correctly rounded, so the number is the same as the largest of the norms.
                // (Comparisons, not `f64::max`: the same for numbers, and without its NaN
                // handling in loops every Newton iteration runs.) The applied forces act at the
                // entries' nodes only.
                let mut f2: f64 = 0.0;
                for e in &w.entries {
                    let fa2 = vs.f[e.node].norm_squared();
                    if fa2 > f2 {
                        f2 = fa2;
                    }
                }
                scale = scale.max(f2.sqrt());
                let floor = crate::equilibrium::ROUND_OFF_FACTOR
                    * vs.model.rod_stiffness
                    * vs.model.radius_m.max(1.0)
                    * f64::EPSILON;
                scale = scale.max(floor / NEWTON_TOLERANCE);
            }
            // The gradient, its largest norm, and for the Newton step below the seeds of its
            // windows (only the chains that carry a link or an unbalanced force move, see
            // `Windowed`) and its right-hand side, in one pass over the nodes.
            let tol = NEWTON_TOLERANCE * scale;
            let mut gmax: f64 = 0.0;
            for (w, &v) in work.iter_mut().zip(&involved) {
                let g = residual_pass(&w.cache.grad, &veh[v].f, tol, &mut w.grad, &mut w.seed, &mut w.rhs);
                gmax = gmax.max(g);
            }
            if gmax <= tol {
                balanced = true;
                break;
            }
            // The solve starts from the last step's loaded shape, and a few nanometres of
            // over-closure there (times the penalty κ) switch off a link that carried kilonewtons:
            // its Newton step would then relax the contour away from the contact and the line
            // search cut it to a few per cent. So the first step keeps the links that the guess
            // loads in the model, at the (negative) penalty force their quadratic gives there:
            // that step lands on the contact. The line search still follows the true function.
            let mut predicted = false;
            if std::mem::take(&mut predict) {
                for l in 0..nl {
                    if force[l] == 0.0 && lambda[l] > 0.0 {
                        force[l] = lambda[l] + kappa * (delta[l] - clo[l]);
                        predicted = true;
                    }
                }
                if predicted {
                    for (w, &v) in work.iter_mut().zip(&involved) {
                        let vs = &mut veh[v];
                        for e in &w.entries {
                            vs.f[e.node] = V2::zeros();
                        }
                        for e in &w.entries {
                            vs.f[e.node] += e.g * force[e.link];
                        }
                        // The applied forces changed at the entries' nodes only (seeded anyway).
                        for e in &w.entries {
                            let g = w.cache.grad[e.node] - vs.f[e.node];
                            w.grad[e.node] = g;
                            w.rhs[e.node] = -g;
                        }
                    }
                }
            }
            // Newton step (H + κ G_A G_Aᵀ) Δu = -grad by the Woodbury identity: first `H⁻¹·(-grad)`
            // on the windows, then the links' low-rank part.
            let mut ok = true;
            for w in work.iter_mut() {
                for e in &w.entries {
                    w.seed[e.node] = true;
                }
                if !w.factor_windows() {
                    ok = false;
                    break;
                }
            }
            if !ok {
                break;
            }
            wb.new_windows(nl);
            active.clear();
            active.extend((0..nl).filter(|&l| force[l] != 0.0));
            if !wb.direction(&mut work, &active, &[], kappa) {
                break;
            }
            // Look ahead (see the module docs): the links that the full step would switch on or off
            // are taken switched in the model the direction comes from.
            let mut ahead = false;
            closure_rate(&work, &mut c1);
            shift.clear();
            for l in 0..nl {
                let pen = lambda[l] + kappa * (delta[l] - clo[l]);
                let loads = pen - kappa * c1[l] > 0.0;
                if loads != (force[l] != 0.0) {
                    shift.push((l, if loads { pen } else { -force[l] }));
                }
            }
            if look_ahead && !shift.is_empty() {
                for w in work.iter_mut() {
                    w.fallback.clone_from(&w.dir);
                }
                active.retain(|l| shift.binary_search_by_key(l, |x| x.0).is_err());
                active.extend(shift.iter().filter(|x| force[x.0] == 0.0).map(|x| x.0));
                active.sort_unstable();
                ahead = wb.direction(&mut work, &active, &shift, kappa);
                if !ahead {
                    for w in work.iter_mut() {
                        std::mem::swap(&mut w.dir, &mut w.fallback);
                    }
                }
            }
            // Exact line search ([`line_root`]): the augmented Lagrangian along the Newton
            // direction is convex and piecewise quadratic.
            if ahead {
                closure_rate(&work, &mut c1);
            }
            // The slope along the direction: the gradient's, less the predicted links' model
            // forces (they carry none yet).
            let slope_of = |work: &[ForceScratch], c1: &[f64]| -> f64 {
                let s: f64 = work
                    .iter()
                    .map(|w| w.window.covered().iter().map(|&i| w.grad[i].dot(&w.dir[i])).sum::<f64>())
                    .sum();
                s + (0..nl).filter(|&l| force[l] < 0.0).map(|l| force[l] * c1[l]).sum::<f64>()
            };
            let mut slope = slope_of(&work, &c1);
            // Whether the direction is the look-ahead model's (`ahead` says it was tried).
            let mut from_ahead = ahead;
            if ahead && !(slope < 0.0) {
                // The model's direction does not descend: the plain Newton direction instead.
                for w in work.iter_mut() {
                    std::mem::swap(&mut w.dir, &mut w.fallback);
                }
                closure_rate(&work, &mut c1);
                slope = slope_of(&work, &c1);
                from_ahead = false;
            }
            // The solve's first step starts where the last one ended, with the springs it loaded
            // on their kinks: those this direction unloads take the unloading slope, and the
            // direction is computed again from the same links' model (see the module docs).
            if out.newton == 1 && slope < 0.0 {
                let mut any = false;
                for (w, &v) in work.iter_mut().zip(&involved) {
                    veh[v].springs().kink_unloading(&veh[v].u, &w.dir, w.window.covered(), &mut w.kinks);
                    any |= !w.kinks.is_empty();
                }
                if any {
                    if !from_ahead {
                        active.clear();
                        active.extend((0..nl).filter(|&l| force[l] != 0.0));
                        shift.clear();
                    }
                    if let Some(s) = unloading_direction(&mut work, &mut wb, &active, &shift, kappa, |work| {
                        closure_rate(work, &mut c1);
                        slope_of(work, &c1)
                    }) {
                        slope = s;
                    } else {
                        closure_rate(&work, &mut c1);
                    }
                }
            }
            if predicted && !(slope < 0.0) {
                // Not a descent direction after all: take the plain Newton step instead.
                continue;
            }
            if !(slope < 0.0) {
                break;
            }
            for (w, &v) in work.iter_mut().zip(&involved) {
                veh[v].springs().prepare_line(&veh[v].u, &w.dir, w.window.covered(), &w.rods, &mut w.line);
            }
            let mut derivative = |alpha: f64, work: &mut [ForceScratch], veh: &[VehicleSolve]| -> f64 {
                let mut s = 0.0;
                for (w, &v) in work.iter_mut().zip(&involved) {
                    s += veh[v].springs().line_derivative(&w.line, alpha);
                }
                for l in 0..nl {
                    let f = (lambda[l] + kappa * (delta[l] - clo[l] - alpha * c1[l])).max(0.0);
                    s -= f * c1[l];
                }
                out.line_search += 1;
                s
            };
            let alpha = line_root(slope, |a| derivative(a, &mut work, veh));
            if ahead && alpha < AHEAD_MIN_STEP {
                look_ahead = false;
            }
            let mut d2max: f64 = 0.0;
            for (w, &v) in work.iter_mut().zip(&involved) {
                let u = &mut veh[v].u;
                for &i in w.window.covered() {
                    let d = w.dir[i];
                    u[i] += d * alpha;
                    let d2 = d.norm_squared();
                    if d2 > d2max {
                        d2max = d2;
                    }
                    w.moved.push(i);
                }
            }
            let step = d2max.sqrt() * alpha;
            if step < 1e-14 {
                break;
            }
        }
        closure(veh, &mut clo);
        for l in 0..nl {
            force[l] = (lambda[l] + kappa * (delta[l] - clo[l])).max(0.0);
        }
        let viol = (0..nl)
            .map(|l| if force[l] > 0.0 { (clo[l] - delta[l]).abs() } else { (delta[l] - clo[l]).max(0.0) })
            .fold(0.0, f64::max);
        out.residual_m = viol;
        out.forces.copy_from_slice(&force);
        lambda.copy_from_slice(&force);
        // Closed links are not enough: an update that stopped on a vanishing step or slope, or a
        // soft one cut short, may leave the contours out of balance, and the next update goes on.
        if viol <= tol && balanced {
            out.converged = true;
            break;
        }
    }
    // The applied forces that the final contours balance.
    for (mut w, &v) in work.into_iter().zip(&involved) {
        let vs = &mut veh[v];
        // Hand the cache back; the next solve's `sync` brings the nodes the last step moved up
        // to date.
        vs.cache = std::mem::take(&mut w.cache);
        vs.f.iter_mut().for_each(|x| *x = V2::zeros());
        for e in &w.entries {
            vs.f[e.node] += e.g * out.forces[e.link];
        }
        vs.scratch = w;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equilibrium::tests::box_vehicle;
    use crate::law::SpringHistory;
    use crate::model::ModelSettings;
    use nalgebra::Cholesky;

    /// The Woodbury identity's small dense solve gives what nalgebra's Cholesky gives, to the bit,
    /// for systems smaller and larger than the eight-term blocks of its dot product.
    #[test]
    fn the_dense_solve_is_nalgebras_cholesky_to_the_bit() {
        for n in [1usize, 2, 7, 8, 9, 16, 23] {
            // A symmetric positive definite matrix with entries of mixed magnitude.
            let b = DMatrix::<f64>::from_fn(n, n, |i, j| {
                ((i * 7 + j * 3) as f64 * 0.37).sin() * 10f64.powi((i % 3) as i32)
            });
            let a = &b * b.transpose() + DMatrix::<f64>::identity(n, n) * 0.5;
            let rhs = DVector::<f64>::from_fn(n, |i, _| (i as f64 * 1.3).cos());
            let expected = Cholesky::new(a.clone()).expect("definite").solve(&rhs);
            let mut f = a.as_slice().to_vec();
            let mut x = rhs.as_slice().to_vec();
            assert!(cholesky_solve(&mut f, n, &mut x));
            for i in 0..n {
                assert_eq!(x[i].to_bits(), expected[i].to_bits(), "n = {n}, row {i}");
            }
        }
        // Not definite: refused, as nalgebra refuses it.
        let mut f = vec![1.0, 2.0, 2.0, 1.0];
        let mut x = vec![1.0, 1.0];
        assert!(!cholesky_solve(&mut f, 2, &mut x));
        assert!(Cholesky::new(DMatrix::from_column_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])).is_none());
    }

    /// A look-ahead direction is the Newton direction of the model in which the shifted links are
    /// switched: the Woodbury identity on the windows' factors gives what a dense solve of that
    /// model's system gives.
    #[test]
    fn a_shifted_direction_solves_the_switched_model() {
        let settings = ModelSettings { nodes: 16, corner_angle_deg: 30.0, rod_slack_m: 5e-4 };
        let model = VehicleModel::build(&box_vehicle(1.0e6, 0.5), &settings, "v").expect("model");
        let n = model.node_count();
        let h = SpringHistory::default();
        let branches: Vec<SpringBranches> = model
            .springs
            .iter()
            .map(|s| SpringBranches::new(&model.laws[s.law], &model.tangential_laws[s.law], &h))
            .collect();
        let sp = Springs { model: &model, branches: &branches };
        // A dent: some rods stretched (coupled blocks), others slack.
        let u: Vec<V2> =
            (0..n).map(|i| V2::new(-0.03 * (i as f64 * 0.8).sin().abs(), 0.004 * (i as f64).cos())).collect();
        let mut cache = GradientCache::new(n);
        cache.compute_all(&sp, &u);
        assert!(cache.hess.upper.iter().any(|b| *b != nalgebra::Matrix2::zeros()), "some rods couple nodes");
        let entries = [
            Entry { link: 0, veh: 0, node: 1, g: V2::new(-1.0, 0.0) },
            Entry { link: 1, veh: 0, node: 2, g: V2::new(-0.6, 0.8) },
            Entry { link: 1, veh: 0, node: 3, g: V2::new(0.3, -0.2) },
            Entry { link: 2, veh: 0, node: 9, g: V2::new(0.0, 1.0) },
        ];
        let mut w = ForceScratch::default();
        w.reset(&u);
        w.entries.extend_from_slice(&entries);
        w.links = vec![(0, 0..1), (1, 1..3), (2, 3..4)];
        let grad: Vec<V2> = (0..n).map(|i| cache.grad[i] - V2::new(100.0 * i as f64, -50.0)).collect();
        w.seed.iter_mut().for_each(|s| *s = true);
        assert!(w.window.refactor(&cache.hess, &w.seed));
        let rhs: Vec<V2> = grad.iter().map(|g| -g).collect();
        w.window.solve_into(&rhs, &mut w.dir0);
        let kappa = 1e8;
        let active = [0, 1];
        let shift = [(1, -2000.0), (2, 700.0)];
        let mut wb = Woodbury::default();
        wb.new_windows(3);
        let mut work = vec![w];
        assert!(wb.direction(&mut work, &active, &shift, kappa));
        // The same model, dense: H + κ Σ_active g gᵀ, and the applied forces shifted by Δf g.
        let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            let j = (i + 1) % n;
            let (d, up) = (cache.hess.diag[i], cache.hess.upper[i]);
            for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                m[(2 * i + a, 2 * i + b)] += d[(a, b)];
                m[(2 * i + a, 2 * j + b)] += up[(a, b)];
                m[(2 * j + b, 2 * i + a)] += up[(a, b)];
            }
        }
        let g_of = |l: usize| {
            let mut g = DVector::<f64>::zeros(2 * n);
            for e in entries.iter().filter(|e| e.link == l) {
                g[2 * e.node] += e.g.x;
                g[2 * e.node + 1] += e.g.y;
            }
            g
        };
        for &l in &active {
            let g = g_of(l);
            m += &g * g.transpose() * kappa;
        }
        let mut r = DVector::<f64>::from_iterator(2 * n, rhs.iter().flat_map(|v| [v.x, v.y]));
        for &(l, df) in &shift {
            r += g_of(l) * df;
        }
        let dense = m.lu().solve(&r).expect("regular");
        let scale = dense.amax();
        assert!(scale > 0.0);
        for i in 0..n {
            let d = work[0].dir[i];
            let gap = (d.x - dense[2 * i]).abs().max((d.y - dense[2 * i + 1]).abs());
            assert!(gap <= 1e-9 * scale, "node {i}: {d:?} against {}, {}", dense[2 * i], dense[2 * i + 1]);
        }
    }
}
