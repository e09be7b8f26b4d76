//! Tabulated contact geometry: where each minimum of the wheel–rail gap lies, over
//! the wheel's lateral position, tilt and yaw, so that a wheel on its rail skips the
//! search's scan.
//!
//! Why a table works. The gap along the contact locus of one wheel is
//! g(s) = Z + H(s; Y, T, X) (see [`super::geometry`]): with the wheel's taping-line
//! centre c_w = c + σ·d·a, Y = σ·c_w.y is its side-local lateral position, Z = c_w.z
//! its height, T = σ·a_z the side-local tilt of the axle and X = a_x its yaw, and
//!
//!   H(s) = T·s + u_z·r(s) − z_rail(Y + a_y·s + σu_y·r(s)),
//!
//! where u (the locus direction) depends only on r′(s), X, T and a_y = √(1 − X² − T²).
//! The height Z only shifts the gap, so the *places* of its minima and the fade-in
//! weights (differences of gap values) depend on (Y, T, X) alone, for both sides —
//! the property the commercial codes tabulate (contact point over lateral shift and
//! roll). One table therefore serves both wheels of a pair and every lift.
//!
//! What it stores. On a grid over (Y, T, X) (lateral ±12 mm in 0.2 mm steps, tilt
//! and yaw ±20 mrad in 2 mrad steps: 53 361 nodes, 3.9 MB), every minimum of H
//! that the search finds on the node's pose, lowered so that every minimum
//! penetrates (including minima of zero fade-in weight): its profile abscissa s and
//! its value H. Each cell (eight corners) is one of
//! - *full*: the corners have the same minima, all of full weight, none moving by
//!   more than [`MAX_CELL_SPREAD`]: minimum m is the same at every corner, and its
//!   place in the cell is the trilinear blend of the corners' places;
//! - *mixed*: the corners differ (a minimum appears, fades in, or moves fast across
//!   the cell, as at the jump of the contact point on a conformal tread): the
//!   corners' minima, sorted along the profile, are grouped into runs, and each
//!   run is one minimum to refine;
//! - *search*: a corner has a minimum at a profile end (a rim: the search's wall
//!   branch) or [`MAX_PATCHES`] minima (there may be more).
//!
//! At run time every minimum within [`OPEN_SKIP`] of contact is refined from its
//! blended place by the search's own safeguarded Newton iteration
//! (`geometry::refine_minimum`) to the search's tolerance (a refine that does not
//! converge within its iterations leaves the pose to the search); a penetrating one becomes a
//! patch exactly as in the search (`geometry::patch_of_minimum`), in a mixed cell with
//! the fade-in weight the search gives it (from the true saddles between the refined
//! minima). So the table returns the search's patches to the refine's tolerance
//! (0.5 µm in s) wherever it answers, and the hand-over to the search (outside the
//! grid, in *search* cells, and for wheels below the build depth) is the search's
//! own continuity: no blend is needed. What the table saves is the search's scan
//! and candidate detection, most of its cost.
//!
//! Limits: a minimum that exists at no corner of a cell is not found (the grid's
//! resolution); a full cell assumes full weight inside it. On the poses tested the
//! table also finds minima the production search misses (its 1–2 mm scan), where a
//! brute-force scan on every 0.1 mm node agrees with the table
//! (tests/contact_table.rs).

use super::geometry::{
    fade_weight, gap_at, gap_max_from_values, merge_coinciding, patch_of_minimum,
    refine_minimum_converged, search_on_grid, select_deepest, Candidate, GeomPatch, PoseFrame,
    FULL_WEIGHT_PROMINENCE, MAX_NODES, MAX_PATCHES,
};
use super::track::{Side, TrackGeometry};
use arrayvec::ArrayVec;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Half-range of the table in lateral position about the centred wheel, m.
pub const Y_HALF_RANGE: f64 = 12e-3;
/// Lateral step, m.
pub const Y_STEP: f64 = 0.2e-3;
/// Half-range in tilt (side-local axle roll), rad.
pub const T_HALF_RANGE: f64 = 20e-3;
/// Tilt step, rad.
pub const T_STEP: f64 = 2e-3;
/// Half-range in yaw, rad.
pub const X_HALF_RANGE: f64 = 20e-3;
/// Yaw step, rad.
pub const X_STEP: f64 = 2e-3;
/// Largest move of one minimum's profile abscissa across a usable cell, m.
pub const MAX_CELL_SPREAD: f64 = 6e-3;
/// Largest distance between neighbouring corner minima (sorted along the
/// profile) that a mixed cell takes for one minimum, m.
pub const CLUSTER_GAP: f64 = 1.5e-3;
/// How far beyond its corners' places a mixed cell's refine may look for a
/// minimum, m. Near a jump of the contact point on a conformal tread a minimum
/// moves up to 4 mm inside a cell (S1002/60E1: from 5.7 mm at both corners at
/// −2 mrad tilt to 2.1 mm at −0.9 mrad, where it vanishes before 0 mrad).
pub const MIXED_REACH: f64 = 6e-3;
/// Blended gap above which a minimum is not refined, m (the search looks at
/// minima within 0.5 mm of contact; an open neighbour this far up gives a
/// penetrating minimum full weight either way).
pub const OPEN_SKIP: f64 = 1e-3;
/// How far below the nominal height the builder lowers each node's wheel, m: every
/// minimum of the gap within this of contact then penetrates, so the search reports
/// it. The table is used only for wheels at least [`BUILD_MARGIN`] higher.
const BUILD_DEPTH: f64 = 0.05;
/// Height margin above the build height below which the search runs instead, m.
const BUILD_MARGIN: f64 = 0.01;

/// The minima of one node, in profile order.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    /// Number of minima (≤ MAX_PATCHES − 1 when usable).
    n: u8,
    /// Not usable as a cell corner: a minimum at a rim, or MAX_PATCHES of them
    /// (there may be more).
    decline: bool,
    /// Some minimum fades in (weight below 1).
    partial: bool,
    /// Profile abscissa of each minimum, m.
    s: [f64; MAX_PATCHES],
    /// Gap value H of each minimum with the wheel centre at height 0, m.
    h: [f64; MAX_PATCHES],
}

/// A grid axis: first node, step, node count.
#[derive(Debug, Clone, Copy)]
struct Axis {
    x0: f64,
    inv_h: f64,
    h: f64,
    n: usize,
}

impl Axis {
    fn new(centre: f64, half: f64, step: f64) -> Axis {
        let n = (2.0 * half / step).round() as usize + 1;
        Axis {
            x0: centre - half,
            inv_h: 1.0 / step,
            h: step,
            n,
        }
    }
    fn at(&self, i: usize) -> f64 {
        self.x0 + self.h * i as f64
    }
    /// Cell index and fraction of `x`, or `None` outside the axis.
    #[inline]
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let t = (x - self.x0) * self.inv_h;
        if !(t >= 0.0) || t >= (self.n - 1) as f64 {
            return None;
        }
        let i = t as usize;
        Some((i, t - i as f64))
    }
}

/// How a cell is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cell {
    /// The search runs.
    Search,
    /// Every minimum at full weight at every corner.
    Full,
    /// The corners differ (a minimum appears, fades in or moves fast across the
    /// cell): every corner's minima are refined, merged, and weighted from their
    /// saddles as the search weights them.
    Mixed,
}

/// The tabulated geometry of one wheel/rail pair (see the module docs).
#[derive(Debug)]
pub struct GeometryTable {
    y: Axis,
    t: Axis,
    x: Axis,
    nodes: Vec<Node>,
    /// Per cell (indexed like the nodes by its lowest corner): how it is used.
    cells: Vec<Cell>,
    /// Lowest taping-line centre height the table covers, m.
    z_min: f64,
    /// Wall time the build took, s.
    pub build_seconds: f64,
}

/// One cache entry: the table of one wheel/rail pair, built by the first caller.
type Slot = Arc<OnceLock<Arc<GeometryTable>>>;

/// Side-local table coordinates of a pose: (Y, T, X, Z).
#[inline]
fn coordinates(g: &TrackGeometry, sigma: f64, f: &PoseFrame) -> (f64, f64, f64, f64) {
    let d = g.taping_half;
    let t = sigma * f.a.z;
    (sigma * f.c.y + d * f.a.y, t, f.a.x, f.c.z + d * t)
}

impl GeometryTable {
    /// Build the table for `g` (single-threaded; about 50 000 searches).
    pub fn build(g: &TrackGeometry) -> GeometryTable {
        let start = std::time::Instant::now();
        let y = Axis::new(g.taping_half, Y_HALF_RANGE, Y_STEP);
        let t = Axis::new(0.0, T_HALF_RANGE, T_STEP);
        let x = Axis::new(0.0, X_HALF_RANGE, X_STEP);
        let mut nodes = Vec::with_capacity(y.n * t.n * x.n);
        for ix in 0..x.n {
            for it in 0..t.n {
                for iy in 0..y.n {
                    nodes.push(node_minima(g, y.at(iy), t.at(it), x.at(ix)));
                }
            }
        }
        let idx = |iy: usize, it: usize, ix: usize| (ix * t.n + it) * y.n + iy;
        let mut cells = vec![Cell::Search; nodes.len()];
        for ix in 0..x.n - 1 {
            for it in 0..t.n - 1 {
                for iy in 0..y.n - 1 {
                    let c0 = &nodes[idx(iy, it, ix)];
                    let (mut decline, mut same) = (false, true);
                    for k in 0..8 {
                        let c = &nodes[idx(iy + (k & 1), it + ((k >> 1) & 1), ix + (k >> 2))];
                        decline |= c.decline;
                        same &= !c.partial && c.n == c0.n;
                        if same {
                            for m in 0..c.n as usize {
                                same &= (c.s[m] - c0.s[m]).abs() < MAX_CELL_SPREAD;
                            }
                        }
                    }
                    cells[idx(iy, it, ix)] = match (decline, same) {
                        (true, _) => Cell::Search,
                        (false, true) => Cell::Full,
                        (false, false) => Cell::Mixed,
                    };
                }
            }
        }
        GeometryTable {
            y,
            t,
            x,
            nodes,
            cells,
            z_min: g.r0 - BUILD_DEPTH + BUILD_MARGIN,
            build_seconds: start.elapsed().as_secs_f64(),
        }
    }

    /// The table of `g`, built on first use and shared (in memory) by every model
    /// with the same wheel and rail tables and set-up.
    pub fn shared(g: &TrackGeometry) -> Arc<GeometryTable> {
        static CACHE: OnceLock<Mutex<HashMap<u64, Slot>>> = OnceLock::new();
        let key = geometry_key(g);
        let slot = {
            let mut map = CACHE
                .get_or_init(Default::default)
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            map.entry(key).or_default().clone()
        };
        // Built outside the map's lock: other pairs are not held up meanwhile.
        slot.get_or_init(|| Arc::new(GeometryTable::build(g)))
            .clone()
    }

    /// The cell of a pose: its index (that of its lowest corner), the pose's
    /// fractions along the cell in (Y, T, X), and the wheel's height Z; `None`
    /// outside the grid or below the build depth.
    #[inline]
    fn locate(
        &self,
        g: &TrackGeometry,
        sigma: f64,
        f: &PoseFrame,
    ) -> Option<(usize, [f64; 3], f64)> {
        let (yv, tv, xv, z) = coordinates(g, sigma, f);
        let (iy, fy) = self.y.locate(yv)?;
        let (it, ft) = self.t.locate(tv)?;
        let (ix, fx) = self.x.locate(xv)?;
        if z < self.z_min {
            return None;
        }
        Some(((ix * self.t.n + it) * self.y.n + iy, [fy, ft, fx], z))
    }

    /// How the table treats the wheel on `side` at pose `f`: `Some("full")` or
    /// `Some("mixed")` for the two kinds of cell it answers in, `None` where the
    /// search runs (for reports and tests).
    pub fn cell_kind(&self, g: &TrackGeometry, side: Side, f: &PoseFrame) -> Option<&'static str> {
        let (base, ..) = self.locate(g, side.sign(), f)?;
        match self.cells[base] {
            Cell::Full => Some("full"),
            Cell::Mixed => Some("mixed"),
            Cell::Search => None,
        }
    }

    /// Number of grid nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Share of cells the table answers in: (same minima at full weight at every
    /// corner, corners that differ).
    pub fn usable_fraction(&self) -> (f64, f64) {
        let cells = ((self.y.n - 1) * (self.t.n - 1) * (self.x.n - 1)) as f64;
        let count = |k: Cell| self.cells.iter().filter(|&&c| c == k).count() as f64 / cells;
        (count(Cell::Full), count(Cell::Mixed))
    }

    /// Memory held by the table, bytes.
    pub fn size_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>() + self.cells.len()
    }

    /// The patches of the wheel on `side` from the table, as [`super::geometry::search_wheel`] would
    /// give them (same arguments, same output), or `None` when the pose lies outside
    /// the table or in an unusable cell (then the caller runs the search).
    /// Allocation-free.
    pub fn patches(
        &self,
        g: &TrackGeometry,
        side: Side,
        f: &PoseFrame,
        max_pen: f64,
        out: &mut [GeomPatch; MAX_PATCHES],
    ) -> Option<usize> {
        let sigma = side.sign();
        let (base, [fy, ft, fx], z) = self.locate(g, sigma, f)?;
        let cell = self.cells[base];
        if cell == Cell::Search {
            return None;
        }
        let (sy, st) = (1, self.y.n);
        let sx = self.y.n * self.t.n;
        let corners = [
            (base, (1.0 - fy) * (1.0 - ft) * (1.0 - fx)),
            (base + sy, fy * (1.0 - ft) * (1.0 - fx)),
            (base + st, (1.0 - fy) * ft * (1.0 - fx)),
            (base + sy + st, fy * ft * (1.0 - fx)),
            (base + sx, (1.0 - fy) * (1.0 - ft) * fx),
            (base + sy + sx, fy * (1.0 - ft) * fx),
            (base + st + sx, (1.0 - fy) * ft * fx),
            (base + sy + st + sx, fy * ft * fx),
        ];
        if cell == Cell::Mixed {
            return self.mixed(g, f, sigma, z, &corners, max_pen, out);
        }
        // Full: minimum m is the same one at every corner.
        let n = self.nodes[base].n as usize;
        let mut count = 0;
        for m in 0..n {
            let (mut s, mut h) = (0.0, 0.0);
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &(i, w) in &corners {
                let c = &self.nodes[i];
                s += w * c.s[m];
                h += w * c.h[m];
                lo = lo.min(c.s[m]);
                hi = hi.max(c.s[m]);
            }
            if z + h > OPEN_SKIP {
                continue;
            }
            let half = 0.5 * MAX_CELL_SPREAD;
            // A refine that did not converge leaves the pose to the search.
            let min = refine_minimum_converged(g, f, sigma, s, lo - half, hi + half)?;
            let gap = min.gap;
            if !(gap < 0.0) || -gap > max_pen {
                continue;
            }
            // Made as in the search, wall bound included (on the rail it never binds).
            out[count] = patch_of_minimum(g, f, sigma, &min, -gap);
            count += 1;
        }
        Some(count)
    }

    /// A mixed cell: the corners' minima, sorted along the profile, are grouped
    /// into runs no more than [`CLUSTER_GAP`] apart (one minimum seen from several
    /// corners); each run is refined from its blended place, the refined minima are
    /// merged where they coincide, weighted by [`Self::weight`] and kept as the
    /// search keeps them (the [`MAX_PATCHES`] deepest, in profile order). `None`
    /// when a run holds two minima of one corner (the corners do not tell them
    /// apart; the search decides).
    #[allow(clippy::too_many_arguments)]
    fn mixed(
        &self,
        g: &TrackGeometry,
        f: &PoseFrame,
        sigma: f64,
        z: f64,
        corners: &[(usize, f64); 8],
        max_pen: f64,
        out: &mut [GeomPatch; MAX_PATCHES],
    ) -> Option<usize> {
        const MAX_VALS: usize = 8 * MAX_PATCHES;
        // (s, h, corner, corner weight), sorted by s. Stack lists that are not
        // filled first: zeroing an array of 32 candidates (2.8 kB) on every
        // mixed-cell query was 5 % of a collision run's instructions.
        let mut vals = ArrayVec::<(f64, f64, u8, f64), MAX_VALS>::new();
        for (ci, &(i, w)) in corners.iter().enumerate() {
            let c = &self.nodes[i];
            for m in 0..c.n as usize {
                vals.push((c.s[m], c.h[m], ci as u8, w));
            }
        }
        let nv = vals.len();
        vals.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut mins = ArrayVec::<Candidate, MAX_VALS>::new();
        let mut k = 0;
        while k < nv {
            // One run: [k, e).
            let mut e = k + 1;
            while e < nv && vals[e].0 - vals[e - 1].0 <= CLUSTER_GAP {
                e += 1;
            }
            let (mut mask, mut ws, mut wsum, mut hmin) = (0u8, 0.0, 0.0, f64::INFINITY);
            for &(s, h, ci, w) in &vals[k..e] {
                if mask & (1 << ci) != 0 {
                    return None;
                }
                mask |= 1 << ci;
                ws += w * s;
                wsum += w;
                hmin = hmin.min(h);
            }
            let (lo, hi) = (vals[k].0, vals[e - 1].0);
            k = e;
            if z + hmin > OPEN_SKIP {
                continue;
            }
            let start = if wsum > 1e-12 {
                ws / wsum
            } else {
                0.5 * (lo + hi)
            };
            // A refine that did not converge (a minimum far from its corners'
            // places, in a flat basin) leaves the pose to the search.
            let min =
                refine_minimum_converged(g, f, sigma, start, lo - MIXED_REACH, hi + MIXED_REACH)?;
            if min.gap.is_finite() {
                mins.push(min);
            }
        }
        // Profile order, coinciding minima merged (keeping the deeper evaluation),
        // as in the search.
        let mins = &mut mins[..];
        mins.sort_unstable_by(|a, b| a.s.total_cmp(&b.s));
        let kept = merge_coinciding(mins);
        let mins = &mins[..kept];
        let mut depth = [0.0f64; MAX_VALS];
        for (i, m) in mins.iter().enumerate() {
            if m.gap < 0.0 && -m.gap <= max_pen {
                depth[i] = -m.gap * self.weight(g, f, sigma, mins, i);
            }
        }
        // The MAX_PATCHES deepest, in profile order.
        let mut used = [false; MAX_VALS];
        select_deepest(&depth[..kept], |i| depth[i] > 0.0, &mut used[..kept]);
        let mut count = 0;
        for i in 0..kept {
            if used[i] {
                out[count] = patch_of_minimum(g, f, sigma, &mins[i], depth[i]);
                count += 1;
            }
        }
        Some(count)
    }

    /// The fade-in weight of minimum `m` of `mins` (refined, in profile order) as
    /// the search forms it: the smaller over its neighbours of [`fade_weight`] with
    /// the true maximum of the gap between them as the saddle. (The search takes
    /// the highest scan node instead where that already gives full weight; the
    /// true maximum is higher, so it gives full weight too. A neighbour open by
    /// more than [`OPEN_SKIP`] is not refined: its saddle would be higher still.)
    fn weight(
        &self,
        g: &TrackGeometry,
        f: &PoseFrame,
        sigma: f64,
        mins: &[Candidate],
        m: usize,
    ) -> f64 {
        let (gi, si) = (mins[m].gap, mins[m].s);
        let nodes = &g.wheel_scan.s;
        let mut w = 1.0f64;
        for (j, side) in [(m.wrapping_sub(1), -1.0), (m + 1, 1.0)] {
            let Some(nb) = mins.get(j) else {
                continue;
            };
            // The saddle is at least as high as either minimum, and as any point
            // between them: full weight from this side as soon as one of them is
            // 2·P1 above this minimum (the weight's own test), else the true maximum.
            if nb.gap - gi >= FULL_WEIGHT_PROMINENCE {
                continue;
            }
            let (sa, sb) = if side < 0.0 { (nb.s, si) } else { (si, nb.s) };
            let j0 = nodes.partition_point(|&s| s <= sa);
            let j1 = nodes.partition_point(|&s| s < sb).max(j0);
            let between = &nodes[j0..j1];
            let nb = between.len();
            let mid = nb / 2;
            // The node values, kept for the true maximum below (from the middle
            // out, so a high node usually ends the test early).
            let mut hv = [f64::NEG_INFINITY; MAX_NODES];
            let mut high = false;
            for k in 0..nb {
                let i = (mid + k) % nb;
                let v = gap_at(g, f, sigma, between[i]).0;
                if v - gi >= FULL_WEIGHT_PROMINENCE {
                    high = true;
                    break;
                }
                if i < MAX_NODES {
                    hv[i] = v;
                }
            }
            if high {
                continue;
            }
            let n = nb.min(MAX_NODES);
            let enough = gi + FULL_WEIGHT_PROMINENCE;
            let (v, sp) = gap_max_from_values(g, f, sigma, &between[..n], &hv[..n], sa, sb, enough)
                .unwrap_or((f64::NEG_INFINITY, 0.5 * (sa + sb)));
            w = w.min(fade_weight(v - gi, (sp - si) * side));
        }
        w
    }
}

/// The minima of H at one node (Y, T, X): the search on the node's pose (left
/// wheel, taping-line centre [`BUILD_DEPTH`] below its nominal height r0, so every
/// minimum within that of contact penetrates), with their exact gap values.
fn node_minima(g: &TrackGeometry, yv: f64, tv: f64, xv: f64) -> Node {
    let ay = (1.0 - xv * xv - tv * tv).sqrt();
    let a = Vector3::new(xv, ay, tv);
    // A wheelset rotation with axle `a` (its y column); the x and z columns only
    // complete a right-handed frame (the search reads the axle alone).
    let ex = (Vector3::x() - a * a.x).normalize();
    let rot = Matrix3::from_columns(&[ex, a, ex.cross(&a)]);
    let sigma = Side::Left.sign();
    let d = g.taping_half;
    let zw = g.r0 - BUILD_DEPTH;
    let f = PoseFrame::new(Vector3::new(0.0, sigma * yv, zw) - a * (sigma * d), &rot);
    let mut node = Node::default();
    let mut out = [GeomPatch::default(); MAX_PATCHES];
    let n = search_on_grid::<MAX_NODES>(
        g,
        &g.wheel_scan,
        Side::Left,
        &f,
        f64::INFINITY,
        true,
        &mut out,
    );
    let (s_first, s_last) = (g.wheel_scan.s[0], g.wheel_scan.s[g.wheel_scan.s.len() - 1]);
    node.n = n as u8;
    node.decline = n >= MAX_PATCHES;
    for (k, p) in out.iter().take(n).enumerate() {
        node.s[k] = p.s_wheel;
        // Exact gap at the minimum (the patch stores the faded depth along the
        // normal, and on its wall branch a rail point on the wall).
        let gap = gap_at(g, &f, sigma, p.s_wheel).0;
        node.h[k] = gap - zw;
        let rim = (p.s_wheel - s_first).abs() < 1e-8 || (p.s_wheel - s_last).abs() < 1e-6;
        node.decline |= rim;
        node.partial |= p.weight < 1.0;
    }
    node
}

/// A hash of everything the table depends on: the wheel and rail tables, the
/// scan nodes and the set-up (FNV-1a over the values' bits).
fn geometry_key(g: &TrackGeometry) -> u64 {
    let mut bytes = Vec::new();
    let mut put = |v: f64| bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    for t in [&g.wheel, &g.rail] {
        put(t.u0);
        put(t.h);
        for n in &t.nodes {
            n.iter().for_each(|&v| put(v));
        }
    }
    g.wheel_scan.s.iter().for_each(|&v| put(v));
    for v in [g.r0, g.r_max, g.taping_half] {
        put(v);
    }
    crate::util::input_files::fnv1a64(&bytes)
}
