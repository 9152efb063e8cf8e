//! The spatial index of the third-point search: an adaptive tree of uniform grids.
//!
//! Each node is a uniform grid over a box. A cell holding more than [`LEAF_MAX`] points (that
//! are not all identical) becomes a child node: a grid over the tight bounding box of its
//! points. The root grid has about `max(4√n, n / 512)` cells, so empty space is skipped at the coarse
//! levels and dense clusters are refined at fine ones; no "input shape" is detected, the tree
//! simply follows the points. Points are stored contiguously per cell, in cell order, so a
//! point's position in the working arrays is its id during growth.
//!
//! Closed points are *removed* from the index (the paper's key idea applied to the index):
//! every cell keeps a count of its live points and every node the count of its subtree, so
//! searches skip dead cells and dead subtrees without touching their points.
//!
//! Exactness: the index never decides geometry. Cell enumeration for a query box is exact by
//! monotonicity (the float cell-index function is non-decreasing in the coordinate, so the
//! cells of all points inside a box lie in the index range of the box's corners), and cell
//! boxes used for pruning are widened by a proven bound on the rounding of the cell
//! assignment (see [`Node::cell_box`]).
//!
//! Memory, once built: a cell costs a 16-bit start (an offset from its node's first point;
//! whole 32-bit positions, two slots, only in nodes of `2^16` points or more), a live-count
//! byte and a child bit (with a `u32` rank every 64 cells); a node 64 bytes plus its 4-byte
//! live count; the root a `u32` child table. About 3.4 bytes a point on even data (0.55
//! cells a point), and about as much on points along lines since leaves hold up to
//! [`LEAF_MAX`] = 16 points (with 6, scan lines took 9: 1.2 cells and a node every 13
//! points). The
//! build's own arrays (`u32` starts, parent cells) are reserved once, so they never grow by
//! doubling (the abandoned copies stayed resident), and freed when it ends.

use crate::geometry::Rect;
use crate::mesh::NONE;
use crate::predicates::{Point, U};

/// Target mean number of points in a leaf cell.
pub(crate) const RHO: f64 = 2.0;
/// A cell with more points than this becomes a child grid.
///
/// A child grid costs a 64-byte node, its cells, and in every search that reaches it a
/// lower bound per cell and a visit; scanning a leaf's points costs a disk rejection a point
/// (a few float operations, [`crate::growth`]'s `consider`). Measured with callgrind on the
/// CLI (100k points, one thread, `tingrow::pipeline::*`; BENCHMARKS.md, "Larger leaves"),
/// raising this from 6 to 16 cut the instructions on every family that has dense cells:
/// scan lines by 29%, cocircular rings by 11%, clustered points by 9%, contours by 6%
/// (uniform points, whose cells rarely hold more than 6, by 0.7%), while the points
/// evaluated a triangle rose (scan lines 26 → 38, contours 16.6 → 18.5, at 250k). On curve-like data
/// it also removes most nodes: scan lines had a node every 13 points.
pub(crate) const LEAF_MAX: u32 = 16;
/// A node's grid has at most `max(4√count, NODE_CELLS_MIN)` cells (so that empty space costs
/// little at the coarse levels)...
const NODE_CELLS_MIN: f64 = 256.0;
/// ...but at least `count / NODE_POINTS_PER_CELL_MAX`: a cell then holds about 512 points at
/// most, which its child grid (capped at `NODE_CELLS_MIN` = 256 cells) still spreads at
/// [`RHO`]. Without it, past about 4M points the root's cells hold more points than their
/// child grids can spread at `RHO`, the leaves fill up and the tree deepens, and the search
/// examines about 20% more points per triangle at 10M points. Binding only for nodes of more
/// than about 4.2M points.
const NODE_POINTS_PER_CELL_MAX: f64 = 512.0;

#[derive(Clone, Debug)]
pub(crate) struct Node {
    x0: f64,
    y0: f64,
    /// Cells per unit length.
    sx: f64,
    sy: f64,
    /// Cell size.
    cw: f64,
    ch: f64,
    /// Grid columns and rows (at most `u16::MAX` each).
    nx: u16,
    ny: u16,
    /// While the tree is built: the offset of the node's `nx·ny + 1` cell starts in
    /// [`GridIndex::starts`] (one `u32` each). Once built: the offset of its first 16-bit
    /// slot in [`GridIndex::slots`] (see [`GridIndex::cell_points`]); cell `c`'s live count
    /// and child bit are then `live[start_base + c]` and bit `start_base + c`.
    start_base: u32,
    /// Id of the first of this node's child grids, or [`NONE`]: the children of a node have
    /// consecutive ids in the order of their cells (see [`GridIndex::child`]).
    first_child: u32,
    /// Once built: the position of the node's first point, its cell starts being 16-bit
    /// offsets from it; or [`WIDE`]: a node of `2^16` points or more, whose cell starts are
    /// whole `u32` positions.
    first: u32,
}

/// [`Node::first`] of a node whose cell starts are whole positions.
const WIDE: u32 = u32::MAX;

/// The whole position held by the two 16-bit slots `k`, `k + 1` of a wide node's cell starts.
#[inline(always)]
fn wide_start(slots: &[u16], k: usize) -> u32 {
    slots[k] as u32 | (slots[k + 1] as u32) << 16
}

/// Bit `g` of a bitmap.
#[inline(always)]
fn bit(bits: &[u64], g: usize) -> bool {
    bits[g >> 6] >> (g & 63) & 1 != 0
}

/// The bits of a `u64` word of a bitmap below bit `g` of the bitmap.
#[inline(always)]
fn low_bits(g: usize) -> u64 {
    (1u64 << (g & 63)) - 1
}

impl Node {
    fn new(bbox: Rect, count: usize) -> Node {
        let w = bbox.width();
        let h = bbox.height();
        let cap = (4.0 * (count as f64).sqrt())
            .max(NODE_CELLS_MIN)
            .max(count as f64 / NODE_POINTS_PER_CELL_MAX);
        let target = (count as f64 / RHO).clamp(1.0, cap);
        let (nx, ny) = if w <= 0.0 && h <= 0.0 {
            (1.0, 1.0)
        } else if w <= 0.0 {
            (1.0, target.ceil())
        } else if h <= 0.0 {
            (target.ceil(), 1.0)
        } else {
            let nx = (target * w / h).sqrt().round().clamp(1.0, target.ceil());
            let ny = (target / nx).ceil().clamp(1.0, target.ceil());
            (nx, ny)
        };
        // Dimensions fit 16 bits; only a grid over a strip of more than 65,535 cells in one
        // direction is capped (its cells then hold more points, which its children spread).
        let nx = nx.min(u16::MAX as f64) as u32;
        let ny = ny.min(u16::MAX as f64) as u32;
        let sx = if w > 0.0 { nx as f64 / w } else { 0.0 };
        let sy = if h > 0.0 { ny as f64 / h } else { 0.0 };
        Node {
            x0: bbox.min[0],
            y0: bbox.min[1],
            sx,
            sy,
            cw: if nx > 0 { w / nx as f64 } else { 0.0 },
            ch: if ny > 0 { h / ny as f64 } else { 0.0 },
            nx: nx as u16,
            ny: ny as u16,
            start_base: 0,
            first_child: NONE,
            first: 0,
        }
    }

    #[inline(always)]
    pub fn nx(&self) -> u32 {
        self.nx as u32
    }

    #[inline(always)]
    pub fn ny(&self) -> u32 {
        self.ny as u32
    }

    /// Cells of the grid.
    #[inline(always)]
    fn cells(&self) -> usize {
        self.nx as usize * self.ny as usize
    }

    #[inline(always)]
    fn ix(&self, x: f64) -> u32 {
        let t = (x - self.x0) * self.sx;
        // `as` saturates: negatives (and -0) give 0.
        (t as u32).min(self.nx() - 1)
    }

    #[inline(always)]
    fn iy(&self, y: f64) -> u32 {
        let t = (y - self.y0) * self.sy;
        (t as u32).min(self.ny() - 1)
    }

    #[inline(always)]
    fn cell_of(&self, p: Point) -> u32 {
        self.iy(p[1]) * self.nx() + self.ix(p[0])
    }

    /// A box that surely contains every point assigned to cell `(i, j)`.
    ///
    /// Assignment computes `t = fl(fl(x − x0)·sx)` and takes `⌊t⌋`: three roundings, so a
    /// point of cell `i` has `x − x0 ∈ [i, i+1]·cw·(1 ± 4u)`, within `4u·W` of the nominal edge;
    /// the nominal edge `fl(x0 + fl(i·cw))` is itself within `u(|x0| + W) + 2uW` of
    /// `x0 + i·W/nx`: `u|x0| + 7uW` in all. The margin is `16u(|x0| + 4W')` with
    /// `W' = fl(cw·nx)`, computed in floating point (not stored: 16 bytes a node less);
    /// `W' ≥ W(1 − u)²` and the margin's own three roundings take off at most a relative
    /// `4u`, so it is at least `15u|x0| + 59uW`, far more than needed.
    #[inline(always)]
    fn cell_box(&self, i: u32, j: u32) -> Rect {
        let mx = 16.0 * U * (self.x0.abs() + 4.0 * (self.cw * self.nx() as f64));
        let my = 16.0 * U * (self.y0.abs() + 4.0 * (self.ch * self.ny() as f64));
        let x = self.x0 + i as f64 * self.cw;
        let y = self.y0 + j as f64 * self.ch;
        Rect::new([x - mx, y - my], [x + self.cw + mx, y + self.ch + my])
    }

    /// A box that surely contains every point assigned to the cells of `range`: the cell
    /// boxes' corners are non-decreasing in the cell index (`x0 + fl(i·cw)` is monotone in
    /// `i`), so the first and last cells' boxes bound all the others.
    #[inline(always)]
    fn block_box(&self, (i0, i1, j0, j1): (u32, u32, u32, u32)) -> Rect {
        let lo = self.cell_box(i0, j0);
        let hi = self.cell_box(i1, j1);
        Rect::new(lo.min, hi.max)
    }

    /// Inclusive cell-index ranges covering the box `q`.
    #[inline(always)]
    fn range(&self, q: &Rect) -> (u32, u32, u32, u32) {
        (
            self.ix(q.min[0]),
            self.ix(q.max[0]),
            self.iy(q.min[1]),
            self.iy(q.max[1]),
        )
    }
}

/// What a search does with the index: prune boxes and examine points.
pub(crate) trait CellVisitor {
    /// False only if no point of interest can lie in the box.
    fn may_meet(&self, bx: &Rect) -> bool;
    /// Examine the points at working positions `start..end`.
    fn scan(&mut self, start: u32, end: u32);
}

/// What a best-first search does with the index: bound boxes and examine points.
///
/// The search pops cells in increasing order of [`BestFirstVisitor::lower_bound`] and stops
/// when the smallest bound left exceeds [`BestFirstVisitor::limit`]. It is exact as long as
/// `lower_bound(box)` is at most the key of every point of interest in `box` (a proven lower
/// bound, not an estimate) and the limit never grows while a search keeps its entries.
pub(crate) trait BestFirstVisitor {
    /// A lower bound of the key over the points of interest in the box; `+∞` if none can be
    /// in it.
    fn lower_bound(&self, bx: &Rect) -> f64;
    /// Cells whose lower bound exceeds this cannot matter (the best key found so far, `+∞`
    /// while there is none).
    fn limit(&self) -> f64;
    /// False only if no point of interest can lie in the box (a test that may be sharper
    /// than the lower bound against the limit; asked when a cell is popped, because the best
    /// candidate may have improved since the cell was queued).
    fn may_meet(&self, bx: &Rect) -> bool;
    /// Examine the points at working positions `start..end`.
    fn scan(&mut self, start: u32, end: u32);
}

/// A block of cells of one node's grid waiting in a best-first search, with a lower bound
/// of the key over the block's box. A block is either a rectangle of cells not looked at yet
/// (split or enumerated when popped) or one cell that passed enumeration ([`CELL`]).
#[derive(Clone, Copy, Debug)]
struct Entry {
    lb: f64,
    /// Node id, with the [`ENTERED`] and [`CELL`] flags.
    node: u32,
    range: Range,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.lb.total_cmp(&other.lb).is_eq()
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Reversed, so that [`std::collections::BinaryHeap`] pops the smallest bound first.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.lb.total_cmp(&self.lb)
    }
}

/// Inclusive cell ranges `(i0, i1, j0, j1)` of a node's grid.
type Range = (u32, u32, u32, u32);

/// Cell `(i, j)` lies in the range.
#[inline(always)]
fn inside((i0, i1, j0, j1): Range, i: u32, j: u32) -> bool {
    (i0..=i1).contains(&i) && (j0..=j1).contains(&j)
}

/// The state of one best-first search over the index: the cells waiting (a min-heap by lower
/// bound) and the nodes already opened with the cell range of the query box they were opened
/// with. Owned by the engine and reused from search to search (no allocation per search).
#[derive(Default, Debug)]
pub(crate) struct Frontier {
    heap: std::collections::BinaryHeap<Entry>,
    /// Node ids (with the [`ENTERED`] flag) and the cell range each was queued with.
    opened: Vec<(u32, Range)>,
    /// The query box of the visit that preceded the search, if any.
    scanned: Option<Rect>,
    /// Cells and blocks whose boxes were tested, summed over searches (taken by the engine's
    /// counters).
    pub bounded: u64,
}

/// Flag on a node id: the preceding visit entered the node, so its leaf cells in the range of
/// the visit's box were scanned (or pruned) then.
const ENTERED: u32 = 1 << 31;
/// Flag on [`Entry::node`]: the entry is one enumerated cell, not a block.
const CELL: u32 = 1 << 30;
/// A popped block of more than this many cells is split in four; a smaller one is
/// enumerated. Blocks let the search order a large query box by its parts, so that the cells
/// looked at follow the answer's circle rather than the box: a box far larger than the answer
/// costs the few blocks on the way down, not its every cell. (Contours, 250k points: 66 cells
/// enumerated per triangle with every cell queued, 12 with blocks.)
const BLOCK_CELLS: u64 = 16;
/// A block of at most this many cells is enumerated at once rather than queued: a heap entry
/// costs more than the few cells' bounds (a child grid along a scan line has about 7 cells).
const DIRECT_CELLS: u64 = 8;

/// A node of at least `2 · BAND_CELLS` cells scatters its points in two passes: first into
/// bands of `BAND_CELLS` consecutive cells, then from each band into its cells. One pass
/// would write every point to one of `ncells` places spread over the whole arrays (at 100M
/// points the root has 195k cells over 2 GB: a cache and TLB miss a point); a band's points
/// occupy one contiguous range, and `ncells / BAND_CELLS` bands are few enough places to
/// write to. Both passes are stable, so each cell receives its points in the same order as
/// with one pass.
const BAND_CELLS: usize = 256;

/// The scatter's record of a point: its coordinates' bits and its id, five words.
#[inline(always)]
fn record(p: Point, id: u32) -> [u32; 5] {
    let (x, y) = (p[0].to_bits(), p[1].to_bits());
    [x as u32, (x >> 32) as u32, y as u32, (y >> 32) as u32, id]
}

/// Writes scatter records (see [`record`]) to their cells of `node`, in order: a point of cell
/// `c` goes to position `fill[c − first]` of `coords` and `ids`, which then advances. Every
/// record's cell is at least `first` and within `fill`.
#[inline(always)]
fn scatter_records(
    node: &Node,
    records: &[u32],
    first: usize,
    fill: &mut [u32],
    coords: &mut [Point],
    ids: &mut [u32],
) {
    for w in records.chunks_exact(5) {
        let x = f64::from_bits(w[0] as u64 | (w[1] as u64) << 32);
        let y = f64::from_bits(w[2] as u64 | (w[3] as u64) << 32);
        let c = node.cell_of([x, y]) as usize - first;
        let dst = fill[c] as usize;
        fill[c] += 1;
        coords[dst] = [x, y];
        ids[dst] = w[4];
    }
}

impl Frontier {
    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.heap.capacity() * std::mem::size_of::<Entry>()
            + self.opened.capacity() * std::mem::size_of::<(u32, Range)>()
    }
}

/// The adaptive grid tree over the working points.
#[derive(Clone, Debug)]
pub(crate) struct GridIndex {
    /// Exact bounding box of the points.
    bbox: Rect,
    pub nodes: Vec<Node>,
    /// Live points in each node's subtree, by node id.
    node_live: Vec<u32>,
    /// While the tree is built: each node's cell starts, whole positions. Emptied by
    /// [`GridIndex::finish`], which packs them into `slots`.
    starts: Vec<u32>,
    /// The cell starts of the built tree, 16 bits a start (see [`GridIndex::cell_points`]).
    slots: Vec<u16>,
    /// Live points of each leaf cell (saturated at 255), or whether a cell's child grid has
    /// any (0 or 1); indexed like `starts`.
    live: Vec<u8>,
    /// One bit a cell (indexed like `starts`): the cell holds a child grid.
    has_child: Vec<u64>,
    /// For each word of `has_child`, the bits set in the words before it.
    child_rank: Vec<u32>,
    /// The root's child of each of its cells, or [`NONE`]: every search starts at the root,
    /// and most of its cells hold a child, so it keeps a table (4 bytes a root cell, about
    /// `max(4√n, n/512)` of them) rather than counting bits.
    root_children: Vec<u32>,
}

/// A tree under construction: the index without its child bitmap and live counts, and for
/// each node the global index of the cell it refines (the root: [`NONE`]).
struct Tree {
    index: GridIndex,
    parent_cell: Vec<u32>,
    duplicate_runs: Vec<(u32, u32)>,
}

/// Result of building the index: the index, and the positions of exact duplicates.
pub(crate) struct Built {
    pub index: GridIndex,
    /// Runs of identical points found, as position ranges `start..end` (each of length ≥ 2) in
    /// the reordered arrays, before duplicate removal.
    pub duplicate_runs: Vec<(u32, u32)>,
}

/// The buffers the index build reuses from node to node: the caller's lent scatter buffer
/// (see [`GridIndex::split_node`]), the cell fill pointers and the duplicate runs found so far.
struct SplitBuffers<'a> {
    scratch: &'a mut Vec<u32>,
    fill: Vec<u32>,
    duplicate_runs: Vec<(u32, u32)>,
}

impl GridIndex {
    /// Builds the index over `coords` (and the parallel `ids`), reordering both into cell order
    /// and sorting each leaf cell lexicographically. Exact duplicates end up adjacent; their
    /// runs are reported so the caller can merge them (see [`GridIndex::remove_positions`]).
    pub fn build(
        coords: &mut [Point],
        ids: &mut [u32],
        bbox: Rect,
        scratch: &mut Vec<u32>,
    ) -> Built {
        Self::build_split(coords, ids, bbox, scratch, false)
    }

    /// [`GridIndex::build`]; with `parallel`, the subtrees below the root's cells are built on
    /// the current rayon pool (the same tree: each subtree depends only on its own points).
    pub fn build_split(
        coords: &mut [Point],
        ids: &mut [u32],
        bbox: Rect,
        scratch: &mut Vec<u32>,
        parallel: bool,
    ) -> Built {
        let mut tree = Self::grow_tree(coords, ids, bbox, scratch, parallel);
        tree.index.finish(&tree.parent_cell);
        Built {
            index: tree.index,
            duplicate_runs: tree.duplicate_runs,
        }
    }

    /// The tree of [`GridIndex::build_split`], before [`GridIndex::finish`].
    fn grow_tree(
        coords: &mut [Point],
        ids: &mut [u32],
        bbox: Rect,
        scratch: &mut Vec<u32>,
        parallel: bool,
    ) -> Tree {
        let n = coords.len();
        let mut index = GridIndex {
            bbox,
            nodes: Vec::new(),
            node_live: Vec::new(),
            starts: Vec::new(),
            slots: Vec::new(),
            live: Vec::new(),
            has_child: Vec::new(),
            child_rank: Vec::new(),
            root_children: Vec::new(),
        };
        let mut parent_cell = Vec::new();
        if n == 0 {
            let root = Node::new(Rect::new([0.0, 0.0], [0.0, 0.0]), 0);
            index.starts.extend([0, 0]);
            index.nodes.push(root);
            parent_cell.push(NONE);
            return Tree {
                index,
                parent_cell,
                duplicate_runs: Vec::new(),
            };
        }
        index.reserve_build(n, &mut parent_cell);
        let root = index.new_node(bbox, n, NONE, &mut parent_cell);
        let mut buffers = SplitBuffers {
            scratch,
            fill: Vec::new(),
            duplicate_runs: Vec::new(),
        };
        if !parallel {
            // Work list of (node, start, end); node boxes are set at creation.
            let mut work: Vec<(u32, u32, u32)> = vec![(root, 0, n as u32)];
            while let Some((node_id, s, e)) = work.pop() {
                let dense =
                    index.split_node(node_id, s as usize..e as usize, coords, ids, &mut buffers);
                work.extend(index.add_children(node_id, dense, &mut parent_cell));
            }
        } else {
            let root_cells =
                (index.nodes[root as usize].nx() * index.nodes[root as usize].ny()) as usize;
            let dense = if root_cells >= 2 * BAND_CELLS {
                index.split_root_parallel(coords, ids, &mut buffers)
            } else {
                index.split_node(root, 0..n, coords, ids, &mut buffers)
            };
            // Carve the points into the dense cells' disjoint slices, build their subtrees in
            // parallel, then append them in cell order.
            // (cell, child box, first position, its points, their ids)
            type Job<'p> = (u32, Rect, u32, &'p mut [Point], &'p mut [u32]);
            let mut jobs: Vec<Job<'_>> = Vec::with_capacity(dense.len());
            let (mut rest_c, mut rest_i, mut at) = (&mut coords[..], &mut ids[..], 0u32);
            let sb = index.nodes[root as usize].start_base as usize;
            for &(c, b) in &dense {
                let (cs, ce) = (
                    index.starts[sb + c as usize],
                    index.starts[sb + c as usize + 1],
                );
                let (_, tail_c) = std::mem::take(&mut rest_c).split_at_mut((cs - at) as usize);
                let (_, tail_i) = std::mem::take(&mut rest_i).split_at_mut((cs - at) as usize);
                let (mine_c, next_c) = tail_c.split_at_mut((ce - cs) as usize);
                let (mine_i, next_i) = tail_i.split_at_mut((ce - cs) as usize);
                jobs.push((c, b, cs, mine_c, mine_i));
                (rest_c, rest_i, at) = (next_c, next_i, ce);
            }
            use rayon::prelude::*;
            let subtrees: Vec<(u32, u32, Tree)> = jobs
                .into_par_iter()
                .map(|(c, b, cs, pc, pi)| {
                    let tree = GridIndex::grow_tree(pc, pi, b, &mut Vec::new(), false);
                    (c, cs, tree)
                })
                .collect();
            // The subtrees' roots become nodes 1, 2, ... (the root's children, consecutive in
            // cell order), their other nodes follow, subtree after subtree.
            if !subtrees.is_empty() {
                index.nodes[root as usize].first_child = index.nodes.len() as u32;
            }
            let roots = subtrees.len() as u32;
            let mut rest = index.nodes.len() as u32 + roots;
            let mut placed = Vec::with_capacity(subtrees.len());
            for (k, (_, _, sub)) in subtrees.iter().enumerate() {
                placed.push((index.nodes.len() as u32 + k as u32, rest));
                rest += sub.index.nodes.len() as u32 - 1;
            }
            let mut tails: Vec<Node> = Vec::new();
            let mut tail_parents: Vec<u32> = Vec::new();
            for ((c, cs, sub), (at, base)) in subtrees.into_iter().zip(placed) {
                let map = |j: u32| if j == 0 { at } else { base + j - 1 };
                let (starts_off, parent) = (index.starts.len() as u32, sb as u32 + c);
                let shifted = |mut node: Node| {
                    node.start_base += starts_off;
                    if node.first_child != NONE {
                        node.first_child = map(node.first_child);
                    }
                    node
                };
                let mut nodes = sub.index.nodes.into_iter();
                index
                    .nodes
                    .push(shifted(nodes.next().expect("a subtree has a root")));
                parent_cell.push(parent);
                tails.extend(nodes.map(shifted));
                tail_parents.extend(sub.parent_cell[1..].iter().map(|&g| g + starts_off));
                index
                    .starts
                    .extend(sub.index.starts.iter().map(|&s| s + cs));
                buffers
                    .duplicate_runs
                    .extend(sub.duplicate_runs.iter().map(|&(s, e)| (s + cs, e + cs)));
            }
            index.nodes.append(&mut tails);
            parent_cell.append(&mut tail_parents);
        }
        Tree {
            index,
            parent_cell,
            duplicate_runs: buffers.duplicate_runs,
        }
    }

    /// Reserves the build's arrays for `n` points.
    fn reserve_build(&mut self, n: usize, parent_cell: &mut Vec<u32>) {
        // The arrays are reserved once, generously, so that they do not grow by doubling:
        // allocators keep the abandoned smaller copies resident (they showed as 3–6 bytes a
        // point of peak RSS on curve-like data), while reserved pages never touched cost no
        // memory. Leaf cells number about n / RHO on even data and up to about 1.2 n on
        // points along lines (the child grids over a line's runs are mostly empty); nodes
        // about n / 13 there. Past these the vectors still grow as usual.
        // The build's starts are freed when it ends (the built index keeps 16-bit ones), so
        // they are reserved at 32 MiB at least: allocations that large get their own mapping
        // from the system allocator (glibc maps every request of 32 MiB or more, whatever its
        // adaptive threshold; other allocators map large requests too), and freeing one
        // unmaps it instead of leaving a touched hole in the heap (1 B/pt of peak RSS on the
        // cocircular rings, where later allocations did not fill it). Small builds (tiles,
        // windows, small inputs) skip that: their hole would be small, a mapping not free.
        let mut cells = n + n / 2 + 64;
        if n >= 1 << 16 {
            cells = cells.max((32 << 20) / 4);
        }
        let nodes = n / 8 + 64;
        self.starts.reserve(cells);
        self.nodes.reserve(nodes);
        parent_cell.reserve(nodes);
    }

    /// Completes a built tree: packs the cell starts into `slots` (one 16-bit offset a start
    /// for a node of at most `2^16 − 1` points, two slots holding the whole position for a
    /// larger one), frees the build's starts, and makes the live counts, the child bitmap
    /// with its ranks and the root's child table.
    fn finish(&mut self, parent_cell: &[u32]) {
        let old_base: Vec<u32> = self.nodes.iter().map(|node| node.start_base).collect();
        let mut slot = 0usize;
        for node in &mut self.nodes {
            let (ob, ncells) = (node.start_base as usize, node.cells());
            let (first, last) = (self.starts[ob], self.starts[ob + ncells]);
            node.first = if last - first <= u16::MAX as u32 {
                first
            } else {
                WIDE
            };
            node.start_base = slot as u32;
            slot += (ncells + 1) * if node.first == WIDE { 2 } else { 1 };
        }
        assert!(slot < u32::MAX as usize, "the index has too many cells");
        let mut slots = Vec::with_capacity(slot);
        for (node, &ob) in self.nodes.iter().zip(&old_base) {
            let starts = &self.starts[ob as usize..ob as usize + node.cells() + 1];
            if node.first != WIDE {
                slots.extend(starts.iter().map(|&s| (s - node.first) as u16));
            } else {
                slots.extend(starts.iter().flat_map(|&s| [s as u16, (s >> 16) as u16]));
            }
        }
        debug_assert_eq!(slots.len(), slot);
        self.slots = slots;
        self.starts = Vec::new();
        self.live = vec![0u8; slot];
        // A child's parent cell, once packed: its parent's new first slot plus the cell (the
        // children of a node are consecutive, so they follow its `first_child`).
        self.has_child = vec![0u64; slot.div_ceil(64)];
        for (node, &ob) in self.nodes.iter().zip(&old_base) {
            if node.first_child == NONE {
                continue;
            }
            let ncells = node.cells() as u32;
            let mut child = node.first_child as usize;
            while child < parent_cell.len() && (ob..ob + ncells).contains(&parent_cell[child]) {
                let g = (node.start_base + parent_cell[child] - ob) as usize;
                self.has_child[g >> 6] |= 1u64 << (g & 63);
                child += 1;
            }
        }
        // The root's children, consecutive from its first child in the order of its cells.
        let root = &self.nodes[0];
        let mut next = root.first_child;
        self.root_children = (root.start_base as usize..root.start_base as usize + root.cells())
            .map(|g| {
                if !bit(&self.has_child, g) {
                    return NONE;
                }
                next += 1;
                next - 1
            })
            .collect();
        let mut before = 0u32;
        self.child_rank = self
            .has_child
            .iter()
            .map(|w| {
                let r = before;
                before += w.count_ones();
                r
            })
            .collect();
        self.node_live = vec![0; self.nodes.len()];
        self.recount();
        self.nodes.shrink_to_fit();
    }

    /// The positions `start..end` of the points of cell `c` of `node` (a built index).
    #[inline(always)]
    fn cell_points(&self, node: &Node, c: u32) -> (u32, u32) {
        if node.first != WIDE {
            let k = node.start_base as usize + c as usize;
            (
                node.first + self.slots[k] as u32,
                node.first + self.slots[k + 1] as u32,
            )
        } else {
            let k = node.start_base as usize + 2 * c as usize;
            (wide_start(&self.slots, k), wide_start(&self.slots, k + 2))
        }
    }

    /// Counting-sorts the points `s..e` of a node into its cells, sorts and dedupes its leaf
    /// cells, and returns the cells crowded enough to become child grids (with their tight
    /// boxes).
    ///
    /// The scatter copies the points into `scratch` (five u32 words a point: x and y bits, id)
    /// and writes them back in cell order. The caller lends a buffer it will use later anyway
    /// (the output triangles), so the build allocates nothing the size of the input:
    /// allocators keep freed temporaries resident, which would show in peak memory.
    fn split_node(
        &mut self,
        node_id: u32,
        range: std::ops::Range<usize>,
        coords: &mut [Point],
        ids: &mut [u32],
        buffers: &mut SplitBuffers<'_>,
    ) -> Vec<(u32, Rect)> {
        let (s, e) = (range.start, range.end);
        let SplitBuffers {
            scratch,
            fill,
            duplicate_runs,
        } = buffers;
        let node = self.nodes[node_id as usize].clone();
        let ncells = (node.nx() * node.ny()) as usize;
        let sb = node.start_base as usize;
        {
            let starts = &mut self.starts[sb..sb + ncells + 1];
            starts.fill(0);
            for p in &coords[s..e] {
                starts[node.cell_of(*p) as usize + 1] += 1;
            }
            starts[0] = s as u32;
            for c in 0..ncells {
                starts[c + 1] += starts[c];
            }
        }
        if ncells > 1 {
            scratch.clear();
            if ncells < 2 * BAND_CELLS {
                for k in s..e {
                    scratch.extend_from_slice(&record(coords[k], ids[k]));
                }
            } else {
                // Two passes (see `BAND_CELLS`): the records go to `scratch` grouped by band
                // of cells, each band in input order, then from there to their cells.
                let bands = ncells.div_ceil(BAND_CELLS);
                fill.clear();
                fill.extend((0..bands).map(|b| self.starts[sb + b * BAND_CELLS] - s as u32));
                scratch.resize(5 * (e - s), 0);
                for k in s..e {
                    let b = node.cell_of(coords[k]) as usize / BAND_CELLS;
                    let at = 5 * fill[b] as usize;
                    fill[b] += 1;
                    scratch[at..at + 5].copy_from_slice(&record(coords[k], ids[k]));
                }
            }
            fill.clear();
            fill.extend_from_slice(&self.starts[sb..sb + ncells]);
            scatter_records(&node, scratch, 0, fill, coords, ids);
        }
        let mut dense: Vec<(u32, Rect)> = Vec::new();
        inspect_cells(
            &self.starts[sb..sb + ncells + 1],
            0..ncells,
            0,
            coords,
            ids,
            &mut dense,
            duplicate_runs,
        );
        dense
    }

    /// [`GridIndex::split_node`] of the root (node 0) over all the points, on the current
    /// rayon pool, for a root of at least `2 · BAND_CELLS` cells: the same cell starts, the
    /// same order in every cell, the same dense cells and duplicate runs in the same order.
    /// Each thread counts and partitions one contiguous chunk of the input into the bands
    /// (chunk `k`'s points of a band follow chunk `k − 1`'s, so every band keeps input order);
    /// then each band is scattered into its cells and inspected on its own.
    fn split_root_parallel(
        &mut self,
        coords: &mut [Point],
        ids: &mut [u32],
        buffers: &mut SplitBuffers<'_>,
    ) -> Vec<(u32, Rect)> {
        use rayon::prelude::*;
        let node = self.nodes[0].clone();
        let n = coords.len();
        let ncells = (node.nx() * node.ny()) as usize;
        let sb = node.start_base as usize;
        let bands = ncells.div_ceil(BAND_CELLS);
        let band_cells = |b: usize| b * BAND_CELLS..((b + 1) * BAND_CELLS).min(ncells);
        let chunk = n.div_ceil(rayon::current_num_threads()).max(1);
        // Points per chunk and cell (a thread's counts: 4 bytes a cell).
        let counts: Vec<Vec<u32>> = coords
            .par_chunks(chunk)
            .map(|part| {
                let mut count = vec![0u32; ncells];
                for p in part {
                    count[node.cell_of(*p) as usize] += 1;
                }
                count
            })
            .collect();
        let starts = &mut self.starts[sb..sb + ncells + 1];
        starts[0] = 0;
        for c in 0..ncells {
            starts[c + 1] = starts[c] + counts.iter().map(|count| count[c]).sum::<u32>();
        }
        let starts = &self.starts[sb..sb + ncells + 1];
        // The scratch cut into one piece per band and chunk, band by band.
        let scratch = &mut *buffers.scratch;
        scratch.clear();
        scratch.resize(5 * n, 0);
        let mut pieces: Vec<Vec<&mut [u32]>> = counts.iter().map(|_| Vec::new()).collect();
        let mut rest: &mut [u32] = &mut scratch[..];
        for b in 0..bands {
            for (k, count) in counts.iter().enumerate() {
                let len = 5 * count[band_cells(b)].iter().sum::<u32>() as usize;
                let (piece, tail) = std::mem::take(&mut rest).split_at_mut(len);
                pieces[k].push(piece);
                rest = tail;
            }
        }
        drop(counts);
        coords
            .par_chunks(chunk)
            .zip(ids.par_chunks(chunk))
            .zip(pieces.into_par_iter())
            .for_each(|((part, part_ids), mut mine)| {
                let mut at = vec![0usize; bands];
                for (p, &id) in part.iter().zip(part_ids) {
                    let b = node.cell_of(*p) as usize / BAND_CELLS;
                    let a = at[b];
                    mine[b][a..a + 5].copy_from_slice(&record(*p, id));
                    at[b] = a + 5;
                }
            });
        // Each band: its records into its cells, then its cells inspected.
        let mut jobs = Vec::with_capacity(bands);
        let (mut rest_c, mut rest_i, mut rest_s) = (&mut coords[..], &mut ids[..], &scratch[..]);
        for b in 0..bands {
            let cells = band_cells(b);
            let len = (starts[cells.end] - starts[cells.start]) as usize;
            let (band_c, tail_c) = std::mem::take(&mut rest_c).split_at_mut(len);
            let (band_i, tail_i) = std::mem::take(&mut rest_i).split_at_mut(len);
            let (band_s, tail_s) = rest_s.split_at(5 * len);
            jobs.push((cells, band_c, band_i, band_s));
            (rest_c, rest_i, rest_s) = (tail_c, tail_i, tail_s);
        }
        let found: Vec<_> = jobs
            .into_par_iter()
            .map(|(cells, band_c, band_i, band_s)| {
                let base = starts[cells.start];
                let mut fill: Vec<u32> = starts[cells.clone()].iter().map(|&x| x - base).collect();
                scatter_records(&node, band_s, cells.start, &mut fill, band_c, band_i);
                let (mut dense, mut runs) = (Vec::new(), Vec::new());
                inspect_cells(starts, cells, base, band_c, band_i, &mut dense, &mut runs);
                (dense, runs)
            })
            .collect();
        let mut dense = Vec::new();
        for (band_dense, runs) in found {
            dense.extend(band_dense);
            buffers.duplicate_runs.extend(runs);
        }
        dense
    }

    /// Makes child grids for the dense cells of a node (in the order of their cells, so
    /// with consecutive ids); returns their work items.
    fn add_children(
        &mut self,
        node_id: u32,
        dense: Vec<(u32, Rect)>,
        parent_cell: &mut Vec<u32>,
    ) -> Vec<(u32, u32, u32)> {
        if dense.is_empty() {
            return Vec::new();
        }
        let sb = self.nodes[node_id as usize].start_base;
        self.nodes[node_id as usize].first_child = self.nodes.len() as u32;
        let mut work = Vec::with_capacity(dense.len());
        for (c, b) in dense {
            let (cs, ce) = (
                self.starts[(sb + c) as usize],
                self.starts[(sb + c) as usize + 1],
            );
            let child = self.new_node(b, (ce - cs) as usize, sb + c, parent_cell);
            work.push((child, cs, ce));
        }
        work
    }

    /// Appends a node over `count` points refining the cell `parent` (a global cell index,
    /// [`NONE`] for the root); its cells start zeroed.
    fn new_node(
        &mut self,
        bbox: Rect,
        count: usize,
        parent: u32,
        parent_cell: &mut Vec<u32>,
    ) -> u32 {
        let mut node = Node::new(bbox, count);
        let ncells = (node.nx() * node.ny()) as usize;
        node.start_base = self.starts.len() as u32;
        self.starts.resize(self.starts.len() + ncells + 1, 0);
        self.nodes.push(node);
        parent_cell.push(parent);
        // Node ids leave the two flag bits free: every node but the root holds more than
        // `LEAF_MAX` points, so there are fewer than 2³²/17 < 2³⁰ of them.
        debug_assert!(self.nodes.len() < CELL as usize);
        (self.nodes.len() - 1) as u32
    }

    /// The child grid of cell `c` of `node` (a built index), or [`NONE`]: the node's first
    /// child plus the number of its cells before `c` that hold one (bits of `has_child`
    /// from the node's first cell to `c`).
    #[inline(always)]
    fn child(&self, node: &Node, c: u32) -> u32 {
        if node.first_child == NONE {
            return NONE;
        }
        if node.start_base == 0 {
            // The root: its slots come first (no other node's start at 0).
            return self.root_children[c as usize];
        }
        let g = (node.start_base + c) as usize;
        if !bit(&self.has_child, g) {
            return NONE;
        }
        let rank = |k: usize| {
            self.child_rank[k >> 6] + (self.has_child[k >> 6] & low_bits(k)).count_ones()
        };
        node.first_child + rank(g) - rank(node.start_base as usize)
    }

    /// Recomputes every live count from the cell starts (all points live).
    fn recount(&mut self) {
        self.recount_live(|_| true);
    }

    /// Recomputes every live count, with `live(position)` telling which points are live.
    pub fn recount_live(&mut self, live: impl Fn(u32) -> bool) {
        // Children are created after their parents, so a reverse pass sees children first.
        for id in (0..self.nodes.len()).rev() {
            let node = self.nodes[id].clone();
            let ncells = node.nx() * node.ny();
            let sb = node.start_base as usize;
            let mut total = 0u32;
            for c in 0..ncells {
                let (cs, ce) = self.cell_points(&node, c);
                let child = self.child(&node, c);
                let v = if child != NONE {
                    let sub = self.node_live[child as usize];
                    total += sub;
                    u32::from(sub > 0)
                } else {
                    let cnt = (cs..ce).filter(|&i| live(i)).count() as u32;
                    total += cnt;
                    cnt.min(255)
                };
                self.live[sb + c as usize] = v as u8;
            }
            self.node_live[id] = total;
        }
    }

    /// Removes the points at the given sorted positions from the arrays and the index
    /// (used to merge duplicates). `coords` and `ids` are compacted in place.
    pub fn remove_positions(
        &mut self,
        removed: &[u32],
        coords: &mut Vec<Point>,
        ids: &mut Vec<u32>,
    ) {
        if removed.is_empty() {
            return;
        }
        let shift = |s: u32| s - removed.partition_point(|&r| r < s) as u32;
        for id in 0..self.nodes.len() {
            let node = self.nodes[id].clone();
            let (sb, ncells) = (node.start_base as usize, node.cells());
            if node.first == WIDE {
                for k in (sb..sb + 2 * (ncells + 1)).step_by(2) {
                    let s = shift(wide_start(&self.slots, k));
                    (self.slots[k], self.slots[k + 1]) = (s as u16, (s >> 16) as u16);
                }
                continue;
            }
            // Offsets only shrink, so they still fit their 16 bits.
            let first = shift(node.first);
            for k in sb..sb + ncells + 1 {
                self.slots[k] = (shift(node.first + self.slots[k] as u32) - first) as u16;
            }
            self.nodes[id].first = first;
        }
        let mut w = 0usize;
        let mut r = 0usize;
        for i in 0..coords.len() {
            if r < removed.len() && removed[r] as usize == i {
                r += 1;
                continue;
            }
            coords[w] = coords[i];
            ids[w] = ids[i];
            w += 1;
        }
        coords.truncate(w);
        ids.truncate(w);
        self.recount();
    }

    /// Marks the point `p` (at some position, with coordinates `pt`) dead.
    pub fn remove(&mut self, pt: Point) {
        self.node_live[0] -= 1;
        let mut node = &self.nodes[0];
        loop {
            let c = node.cell_of(pt);
            let cell = (node.start_base + c) as usize;
            let child = self.child(node, c);
            if child == NONE {
                self.live[cell] -= 1;
                return;
            }
            let left = &mut self.node_live[child as usize];
            *left -= 1;
            if *left == 0 {
                self.live[cell] = 0;
            }
            node = &self.nodes[child as usize];
        }
    }

    /// Marks a point that [`GridIndex::remove`] removed live again.
    pub fn restore(&mut self, pt: Point) {
        self.node_live[0] += 1;
        let mut node = &self.nodes[0];
        loop {
            let c = node.cell_of(pt);
            let cell = (node.start_base + c) as usize;
            let child = self.child(node, c);
            if child == NONE {
                self.live[cell] += 1;
                return;
            }
            self.node_live[child as usize] += 1;
            self.live[cell] = 1;
            node = &self.nodes[child as usize];
        }
    }

    /// Live points in the whole index.
    #[cfg(test)]
    pub fn live_points(&self) -> u32 {
        self.node_live[0]
    }

    /// The exact bounding box of the points the index was built on.
    pub fn root_box(&self) -> Rect {
        self.bbox
    }

    /// Visits every live cell whose index range meets `query`, pruning cells that hold a child
    /// grid with `visitor.may_meet` (leaf cells hold a few points and are scanned directly).
    /// Returns the number of leaf cells scanned.
    pub fn visit<V: CellVisitor>(&self, query: &Rect, visitor: &mut V) -> u64 {
        let mut scanned = 0;
        // Most queries fall in one root cell: go straight to its grid.
        let root = &self.nodes[0];
        let (i0, i1, j0, j1) = root.range(query);
        if i0 == i1 && j0 == j1 {
            let c = j0 * root.nx() + i0;
            if self.live[(root.start_base + c) as usize] == 0 {
                return 0;
            }
            let child = self.child(root, c);
            if child != NONE {
                self.visit_plain(child, query, visitor, &mut scanned);
                return scanned;
            }
        }
        self.visit_plain(0, query, visitor, &mut scanned);
        scanned
    }

    fn visit_plain<V: CellVisitor>(
        &self,
        node_id: u32,
        query: &Rect,
        visitor: &mut V,
        scanned: &mut u64,
    ) {
        if self.node_live[node_id as usize] == 0 {
            return;
        }
        let node = &self.nodes[node_id as usize];
        let (i0, i1, j0, j1) = node.range(query);
        let sb = node.start_base as usize;
        // A small query's few leaf cells are cheaper to scan than to test; a large one (a
        // sliver's huge circle) prunes its leaf cells with the visitor's box test too.
        let large = (i1 - i0 + 1) * (j1 - j0 + 1) > 16;
        let mut j = j0;
        while j <= j1 {
            let row = j * node.nx();
            let mut i = i0;
            while i <= i1 {
                let c = row + i;
                i += 1;
                if self.live[sb + c as usize] == 0 {
                    continue;
                }
                let child = self.child(node, c);
                if child == NONE {
                    if large && !visitor.may_meet(&node.cell_box(i - 1, j)) {
                        continue;
                    }
                    *scanned += 1;
                    let (cs, ce) = self.cell_points(node, c);
                    visitor.scan(cs, ce);
                } else if visitor.may_meet(&node.cell_box(i - 1, j)) {
                    self.visit_plain(child, query, visitor, scanned);
                }
            }
            j += 1;
        }
    }

    /// Starts a best-first search whose points of interest all lie in the box `query`: opens
    /// the root (its cells in the query's range are queued as one block).
    ///
    /// `scanned` is the query box of a [`GridIndex::visit`] made with the same visitor just
    /// before: the leaf cells that visit scanned are not queued again. (A cell in the range of
    /// `scanned` of a node the visit entered was either scanned or pruned by `may_meet`; the
    /// visitor's tests only get stricter, so a pruned cell stays irrelevant.)
    pub fn best_first_begin<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        query: &Rect,
        scanned: Option<&Rect>,
        visitor: &V,
    ) {
        frontier.heap.clear();
        frontier.opened.clear();
        frontier.scanned = scanned.copied();
        let entered = if scanned.is_some() { ENTERED } else { 0 };
        // Most queries fall in one root cell: open its grid straight away (as `visit` does).
        let root = &self.nodes[0];
        let (i0, i1, j0, j1) = root.range(query);
        if i0 == i1 && j0 == j1 {
            let c = j0 * root.nx() + i0;
            let child = self.child(root, c);
            if child != NONE {
                // The root cell is fully in range of any query it holds; the child's own
                // range is recorded when it is opened, so a later widening covers both (the
                // root's added cells, the child's added cells).
                frontier.opened.push((entered, (i0, i1, j0, j1)));
                if self.live[(root.start_base + c) as usize] != 0 {
                    self.open(frontier, child | entered, query, visitor);
                }
                return;
            }
        }
        self.open(frontier, entered, query, visitor);
    }

    /// Widens the query box of a running search to `query` (which must contain the earlier
    /// one): queues, as blocks, the cells the new box adds in every opened node (the new
    /// range minus the old is at most four rectangles: below, above, left and right).
    pub fn best_first_widen<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        query: &Rect,
        visitor: &V,
    ) {
        for k in 0..frontier.opened.len() {
            let (tag, (a0, a1, b0, b1)) = frontier.opened[k];
            let node = &self.nodes[(tag & !ENTERED) as usize];
            let (i0, i1, j0, j1) = node.range(query);
            if b0 > j0 {
                self.push_block(frontier, tag, (i0, i1, j0, b0 - 1), visitor);
            }
            if j1 > b1 {
                self.push_block(frontier, tag, (i0, i1, b1 + 1, j1), visitor);
            }
            if a0 > i0 {
                self.push_block(frontier, tag, (i0, a0 - 1, b0, b1), visitor);
            }
            if i1 > a1 {
                self.push_block(frontier, tag, (a1 + 1, i1, b0, b1), visitor);
            }
            frontier.opened[k].1 = (i0, i1, j0, j1);
        }
    }

    /// Pops blocks and cells in increasing order of their lower bounds while the bound is at
    /// most the visitor's limit: a large block is split in four, a small one enumerated,
    /// a leaf cell scanned, a cell holding a child grid opened with `query`. Returns the
    /// number of leaf cells scanned.
    pub fn best_first_run<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        query: &Rect,
        visitor: &mut V,
    ) -> u64 {
        let mut scanned = 0;
        while let Some(&top) = frontier.heap.peek() {
            if top.lb > visitor.limit() {
                break;
            }
            frontier.heap.pop();
            let tag = top.node & !CELL;
            let node = &self.nodes[(tag & !ENTERED) as usize];
            if !visitor.may_meet(&node.block_box(top.range)) {
                continue;
            }
            let (i0, i1, j0, j1) = top.range;
            if top.node & CELL == 0 {
                let cells = (i1 - i0 + 1) as u64 * (j1 - j0 + 1) as u64;
                if cells <= BLOCK_CELLS {
                    self.queue_cells(frontier, tag, top.range, visitor);
                } else {
                    // Halve each side longer than one cell.
                    let (im, jm) = ((i0 + i1) / 2, (j0 + j1) / 2);
                    let xs: &[(u32, u32)] = if i1 > i0 {
                        &[(i0, im), (im + 1, i1)]
                    } else {
                        &[(i0, i1)]
                    };
                    let ys: &[(u32, u32)] = if j1 > j0 {
                        &[(j0, jm), (jm + 1, j1)]
                    } else {
                        &[(j0, j1)]
                    };
                    for &(y0, y1) in ys {
                        for &(x0, x1) in xs {
                            self.push_block(frontier, tag, (x0, x1, y0, y1), visitor);
                        }
                    }
                }
                continue;
            }
            let c = j0 * node.nx() + i0;
            let child = self.child(node, c);
            if child == NONE {
                scanned += 1;
                let (cs, ce) = self.cell_points(node, c);
                visitor.scan(cs, ce);
            } else {
                // The visit entered the child if it entered this node with the cell in range.
                let entered = tag & ENTERED != 0
                    && frontier
                        .scanned
                        .is_some_and(|q| inside(node.range(&q), i0, j0));
                let flag = if entered { ENTERED } else { 0 };
                self.open(frontier, child | flag, query, visitor);
            }
        }
        scanned
    }

    /// Opens a node (`tag`: its id with the [`ENTERED`] flag): queues its cells in the
    /// query's range as one block.
    fn open<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        tag: u32,
        query: &Rect,
        visitor: &V,
    ) {
        let id = (tag & !ENTERED) as usize;
        if self.node_live[id] == 0 {
            return;
        }
        let node = &self.nodes[id];
        let range = node.range(query);
        self.push_block(frontier, tag, range, visitor);
        frontier.opened.push((tag, range));
    }

    /// Queues a block of a node's cells if it may hold a point of interest and its lower
    /// bound is within the visitor's limit (the limit never grows and `may_meet` only gets
    /// stricter, so a block rejected now never matters); a block of at most [`DIRECT_CELLS`]
    /// cells is enumerated at once.
    #[inline]
    fn push_block<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        tag: u32,
        range: Range,
        visitor: &V,
    ) {
        let node = &self.nodes[(tag & !ENTERED) as usize];
        let (i0, i1, j0, j1) = range;
        if (i1 - i0 + 1) as u64 * (j1 - j0 + 1) as u64 <= DIRECT_CELLS {
            self.queue_cells(frontier, tag, range, visitor);
            return;
        }
        let bx = node.block_box(range);
        frontier.bounded += 1;
        if !visitor.may_meet(&bx) {
            return;
        }
        let lb = visitor.lower_bound(&bx);
        if lb <= visitor.limit() && lb < f64::INFINITY {
            frontier.heap.push(Entry {
                lb,
                node: tag,
                range,
            });
        }
    }

    /// Enumerates a small block: queues its live cells that may hold a point of interest and
    /// whose lower bound is within the visitor's limit, each as a [`CELL`] entry. In a node
    /// the visit entered, leaf cells in the range of the visit's box are skipped (scanned
    /// before).
    fn queue_cells<V: BestFirstVisitor>(
        &self,
        frontier: &mut Frontier,
        tag: u32,
        (i0, i1, j0, j1): Range,
        visitor: &V,
    ) {
        let node = &self.nodes[(tag & !ENTERED) as usize];
        let done = match frontier.scanned {
            Some(q) if tag & ENTERED != 0 => Some(node.range(&q)),
            _ => None,
        };
        let cb = node.start_base as usize;
        let limit = visitor.limit();
        for j in j0..=j1 {
            let row = j * node.nx();
            for i in i0..=i1 {
                let c = row + i;
                if self.live[cb + c as usize] == 0
                    || done.is_some_and(|d| inside(d, i, j)) && self.child(node, c) == NONE
                {
                    continue;
                }
                let bx = node.cell_box(i, j);
                frontier.bounded += 1;
                if !visitor.may_meet(&bx) {
                    continue;
                }
                let lb = visitor.lower_bound(&bx);
                if lb <= limit && lb < f64::INFINITY {
                    frontier.heap.push(Entry {
                        lb,
                        node: tag | CELL,
                        range: (i, i, j, j),
                    });
                }
            }
        }
    }

    /// Calls `f(start, end, box)` for every leaf cell, and lets `prune(box)` skip whole cells
    /// and subtrees (used by the hull filter).
    pub fn for_each_leaf(
        &self,
        prune: &mut impl FnMut(&Rect) -> bool,
        f: &mut impl FnMut(u32, u32),
    ) {
        self.leaf_walk(0, prune, f);
    }

    fn leaf_walk(
        &self,
        node_id: u32,
        prune: &mut impl FnMut(&Rect) -> bool,
        f: &mut impl FnMut(u32, u32),
    ) {
        let node = &self.nodes[node_id as usize];
        for j in 0..node.ny() {
            for i in 0..node.nx() {
                let c = j * node.nx() + i;
                let (s, e) = self.cell_points(node, c);
                if s == e || prune(&node.cell_box(i, j)) {
                    continue;
                }
                let child = self.child(node, c);
                if child == NONE {
                    f(s, e);
                } else {
                    self.leaf_walk(child, prune, f);
                }
            }
        }
    }

    /// Bytes held by the index.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.node_live.capacity() * 4
            + self.starts.capacity() * 4
            + self.slots.capacity() * 2
            + self.live.capacity()
            + self.has_child.capacity() * 8
            + self.child_rank.capacity() * 4
            + self.root_children.capacity() * 4
    }
}

/// The last step of a node's split over its cells `cells`: each cell of more than
/// [`LEAF_MAX`] points that are not all identical is returned in `dense` with the tight box
/// of its points (it becomes a child grid); every other cell is sorted, its runs of equal
/// points appended to `runs`. `starts` are the node's cell starts (positions); `coords` and
/// `ids` hold the positions from `base` on.
fn inspect_cells(
    starts: &[u32],
    cells: std::ops::Range<usize>,
    base: u32,
    coords: &mut [Point],
    ids: &mut [u32],
    dense: &mut Vec<(u32, Rect)>,
    runs: &mut Vec<(u32, u32)>,
) {
    for c in cells {
        let (cs, ce) = (starts[c], starts[c + 1]);
        let (ls, le) = ((cs - base) as usize, (ce - base) as usize);
        let cnt = le - ls;
        if cnt as u32 > LEAF_MAX {
            let b = Rect::of_points(&coords[ls..le]);
            if b.min[0] < b.max[0] || b.min[1] < b.max[1] {
                dense.push((c as u32, b));
                continue;
            }
        }
        if cnt >= 2 {
            sort_and_find_duplicates(&mut coords[ls..le], &mut ids[ls..le], cs, runs);
        }
    }
}

/// Sorts a leaf cell lexicographically by (x, y) and records runs of identical points.
fn sort_and_find_duplicates(
    coords: &mut [Point],
    ids: &mut [u32],
    base: u32,
    runs: &mut Vec<(u32, u32)>,
) {
    let n = coords.len();
    let key_less = |p: &Point, q: &Point| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])).is_lt();
    if n <= 16 {
        // Stable insertion sort: ids arrive ascending (the scatter is stable), and stay so
        // among equal points.
        for i in 1..n {
            let (p, id) = (coords[i], ids[i]);
            let mut j = i;
            while j > 0 && key_less(&p, &coords[j - 1]) {
                coords[j] = coords[j - 1];
                ids[j] = ids[j - 1];
                j -= 1;
            }
            coords[j] = p;
            ids[j] = id;
        }
    } else {
        let mut order: Vec<(Point, u32)> =
            coords.iter().copied().zip(ids.iter().copied()).collect();
        order.sort_unstable_by(|a, b| {
            a.0[0]
                .total_cmp(&b.0[0])
                .then(a.0[1].total_cmp(&b.0[1]))
                .then(a.1.cmp(&b.1))
        });
        for (k, (p, id)) in order.iter().enumerate() {
            coords[k] = *p;
            ids[k] = *id;
        }
    }
    let mut k = 0;
    while k < n {
        let mut m = k + 1;
        while m < n && coords[m] == coords[k] {
            m += 1;
        }
        if m - k >= 2 {
            runs.push((base + k as u32, base + m as u32));
        }
        k = m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Collect<'a> {
        pts: &'a [Point],
        q: Rect,
        found: Vec<u32>,
    }
    impl CellVisitor for Collect<'_> {
        fn may_meet(&self, bx: &Rect) -> bool {
            bx.meets(&self.q)
        }
        fn scan(&mut self, s: u32, e: u32) {
            for i in s..e {
                if self.q.contains(self.pts[i as usize]) {
                    self.found.push(i);
                }
            }
        }
    }

    /// A deterministic xorshift generator of floats in [0, 1) (no RNG dependency).
    fn xorshift(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn clustered(n: usize) -> Vec<Point> {
        // Deterministic multi-scale clusters.
        let mut next = xorshift(0x9E3779B97F4A7C15);
        (0..n)
            .map(|i| {
                let scale = [1.0, 1e-3, 1e-6][i % 3];
                let cx = (i % 7) as f64;
                [cx + scale * next(), 0.5 + scale * next()]
            })
            .collect()
    }

    #[test]
    fn box_queries_find_exactly_the_points_inside() {
        let mut pts = clustered(5000);
        let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
        let bbox = crate::geometry::Rect::of_points(&pts);
        let built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        assert!(built.index.nodes.len() > 1, "clusters must be refined");
        let queries = [
            [0.0, 0.0, 7.0, 1.0],
            [2.0, 0.5, 2.001, 0.501],
            [3.0, 0.5, 3.000001, 0.5000001],
            [0.5, 0.2, 4.5, 0.6],
        ];
        for [x0, y0, x1, y1] in queries {
            let q = Rect::new([x0, y0], [x1, y1]);
            let mut v = Collect {
                pts: &pts,
                q,
                found: Vec::new(),
            };
            built.index.visit(&q, &mut v);
            let mut expect: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| {
                    let p = pts[i as usize];
                    p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1
                })
                .collect();
            v.found.sort_unstable();
            expect.sort_unstable();
            assert_eq!(v.found, expect, "query {q:?}");
            assert!(!expect.is_empty());
        }
    }

    #[test]
    fn a_node_of_many_cells_scatters_in_bands_stably() {
        // 40,000 points, a third of them exact copies of earlier points: the root has more
        // than `2 · BAND_CELLS` cells, so its scatter takes the two passes.
        let mut next = xorshift(0x2545F4914F6CDD1D);
        let mut input: Vec<Point> = Vec::new();
        for i in 0..40_000usize {
            let p = if i % 3 == 2 {
                input[(next() * i as f64) as usize]
            } else {
                [next() * 1000.0, next() * 10.0]
            };
            input.push(p);
        }
        let mut pts = input.clone();
        let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
        let bbox = Rect::of_points(&pts);
        let built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        let index = &built.index;
        let root = &index.nodes[0];
        assert!((root.nx() * root.ny()) as usize >= 2 * BAND_CELLS);
        // The same points, each in the cell its coordinates map to.
        for (k, &id) in ids.iter().enumerate() {
            assert_eq!(pts[k], input[id as usize]);
        }
        let mut seen = ids.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(k, &id)| id == k as u32));
        for c in 0..root.nx() * root.ny() {
            let (cs, ce) = index.cell_points(root, c);
            for k in cs..ce {
                assert_eq!(root.cell_of(pts[k as usize]), c);
            }
        }
        // Each leaf sorted, and equal points in input order: in a leaf of at most 16 points
        // (a stable insertion sort) that holds only if both scatter passes kept it.
        let mut leaves = 0;
        index.for_each_leaf(&mut |_| false, &mut |cs, ce| {
            leaves += 1;
            for k in cs as usize + 1..ce as usize {
                let (p, q) = (pts[k - 1], pts[k]);
                assert!(p[0] < q[0] || (p[0] == q[0] && p[1] <= q[1]));
                if p == q {
                    assert!(ids[k - 1] < ids[k]);
                }
            }
        });
        assert!(leaves > 2 * BAND_CELLS);
        assert!(built.duplicate_runs.len() > 1000);
    }

    #[test]
    fn the_parallel_root_split_gives_the_serial_order() {
        let mut next = xorshift(0x9E3779B97F4A7C15);
        let mut input: Vec<Point> = Vec::new();
        for i in 0..60_000usize {
            let p = match i % 4 {
                3 => input[(next() * i as f64) as usize],
                2 => [(next() * 300.0).floor(), (next() * 40.0).floor()],
                _ => [next() * 300.0, next() * 40.0],
            };
            input.push(p);
        }
        let bbox = Rect::of_points(&input);
        let (mut serial, mut serial_ids) =
            (input.clone(), (0..input.len() as u32).collect::<Vec<_>>());
        let one =
            GridIndex::build_split(&mut serial, &mut serial_ids, bbox, &mut Vec::new(), false);
        let root = &one.index.nodes[0];
        assert!((root.nx() * root.ny()) as usize >= 2 * BAND_CELLS);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (mut pts, mut ids) = (input.clone(), (0..input.len() as u32).collect::<Vec<_>>());
            let par = pool.install(|| {
                GridIndex::build_split(&mut pts, &mut ids, bbox, &mut Vec::new(), true)
            });
            let first = ids.iter().zip(&serial_ids).position(|(a, b)| a != b);
            assert_eq!(
                first, None,
                "{threads} threads: the first position out of order"
            );
            assert!(pts == serial);
            let mut runs = par.duplicate_runs.clone();
            let mut expect = one.duplicate_runs.clone();
            runs.sort_unstable();
            expect.sort_unstable();
            assert_eq!(runs, expect);
            assert_eq!(par.index.live_points(), one.index.live_points());
            assert_eq!(par.index.slots.len(), one.index.slots.len());
            // The same tree: the same leaves in the same order (a walk in cell order that
            // follows `child`, whatever the nodes' ids).
            let leaves = |index: &GridIndex| {
                let mut out = Vec::new();
                index.for_each_leaf(&mut |_| false, &mut |s, e| out.push((s, e)));
                out
            };
            assert_eq!(leaves(&par.index), leaves(&one.index));
            assert_eq!(par.index.nodes.len(), one.index.nodes.len());
        }
    }

    #[test]
    fn wide_nodes_hold_whole_positions_through_queries_and_merges() {
        // 70,500 points: 66,000 in one tiny cluster, so that the root and the cluster's node
        // both hold 2^16 points or more (their starts are whole positions), 4,000 spread, and
        // 500 exact copies of earlier points, merged by `remove_positions`.
        let mut next = xorshift(0xD1B54A32D192ED03);
        let mut input: Vec<Point> = (0..70_000usize)
            .map(|i| {
                if i % 35 < 2 {
                    [next(), next()]
                } else {
                    [0.5 + 1e-6 * next(), 0.5 + 1e-6 * next()]
                }
            })
            .collect();
        for k in 0..500 {
            input.push(input[k * 97]);
        }
        let mut pts = input.clone();
        let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
        let bbox = Rect::of_points(&pts);
        let mut built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        let wide = built.index.nodes.iter().filter(|n| n.first == WIDE).count();
        assert!(
            wide >= 2,
            "the root and the cluster's node are wide ({wide})"
        );
        let check = |index: &GridIndex, pts: &[Point]| {
            let queries = [
                [0.0, 0.0, 1.0, 1.0],
                [0.5, 0.5, 0.5 + 5e-7, 0.5 + 3e-7],
                [0.2, 0.1, 0.7, 0.9],
            ];
            for [x0, y0, x1, y1] in queries {
                let q = Rect::new([x0, y0], [x1, y1]);
                let mut v = Collect {
                    pts,
                    q,
                    found: Vec::new(),
                };
                index.visit(&q, &mut v);
                let mut expect: Vec<u32> = (0..pts.len() as u32)
                    .filter(|&i| q.contains(pts[i as usize]))
                    .collect();
                v.found.sort_unstable();
                expect.sort_unstable();
                assert_eq!(v.found, expect, "query {q:?}");
                assert!(!expect.is_empty());
            }
            // The leaves tile the positions in order.
            let mut at = 0;
            index.for_each_leaf(&mut |_| false, &mut |s, e| {
                assert_eq!(s, at);
                at = e;
            });
            assert_eq!(at as usize, pts.len());
        };
        check(&built.index, &pts);
        let mut removed: Vec<u32> = built
            .duplicate_runs
            .iter()
            .flat_map(|&(s, e)| s + 1..e)
            .collect();
        removed.sort_unstable();
        assert_eq!(removed.len(), 500);
        built.index.remove_positions(&removed, &mut pts, &mut ids);
        assert_eq!(pts.len(), 70_000);
        assert_eq!(built.index.live_points(), 70_000);
        check(&built.index, &pts);
    }

    #[test]
    fn removal_hides_points_and_duplicates_are_found() {
        let mut pts: Vec<Point> = (0..400)
            .map(|i| [(i % 20) as f64, (i / 20) as f64])
            .collect();
        pts.push([3.0, 4.0]);
        pts.push([3.0, 4.0]);
        let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
        let bbox = crate::geometry::Rect::of_points(&pts);
        let mut built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        assert_eq!(built.duplicate_runs.len(), 1);
        let (s, e) = built.duplicate_runs[0];
        assert_eq!(e - s, 3);
        let removed: Vec<u32> = (s + 1..e).collect();
        built.index.remove_positions(&removed, &mut pts, &mut ids);
        assert_eq!(pts.len(), 400);
        assert_eq!(built.index.live_points(), 400);
        for p in pts.clone() {
            built.index.remove(p);
        }
        assert_eq!(built.index.live_points(), 0);
        let q = Rect::new([-1.0, -1.0], [30.0, 30.0]);
        let mut v = Collect {
            pts: &pts,
            q,
            found: Vec::new(),
        };
        built.index.visit(&q, &mut v);
        assert!(v.found.is_empty());
    }

    /// Nearest live point to `q` by squared distance, as a best-first visitor (the pattern of
    /// the third-point search with a simpler key). Float box distances are lower bounds of the
    /// points' distances by monotonicity of rounding.
    struct Nearest<'a> {
        pts: &'a [Point],
        dead: &'a [bool],
        q: Point,
        best: f64,
        evaluated: u64,
    }
    impl Nearest<'_> {
        fn box_d2(&self, bx: &Rect) -> f64 {
            let dx = (bx.min[0] - self.q[0]).max(self.q[0] - bx.max[0]).max(0.0);
            let dy = (bx.min[1] - self.q[1]).max(self.q[1] - bx.max[1]).max(0.0);
            dx * dx + dy * dy
        }
    }
    impl BestFirstVisitor for Nearest<'_> {
        fn lower_bound(&self, bx: &Rect) -> f64 {
            self.box_d2(bx)
        }
        fn limit(&self) -> f64 {
            self.best
        }
        fn may_meet(&self, bx: &Rect) -> bool {
            self.box_d2(bx) <= self.best
        }
        fn scan(&mut self, s: u32, e: u32) {
            for i in s..e {
                if self.dead[i as usize] {
                    continue;
                }
                self.evaluated += 1;
                let p = self.pts[i as usize];
                let d = (p[0] - self.q[0]).powi(2) + (p[1] - self.q[1]).powi(2);
                self.best = self.best.min(d);
            }
        }
    }
    impl CellVisitor for Nearest<'_> {
        fn may_meet(&self, bx: &Rect) -> bool {
            BestFirstVisitor::may_meet(self, bx)
        }
        fn scan(&mut self, s: u32, e: u32) {
            BestFirstVisitor::scan(self, s, e)
        }
    }

    /// The search of `find_third` in miniature: a direct visit of a small box, then best
    /// first over blocks of cells, the box widened 4× while the answer may lie outside it.
    fn nearest(index: &GridIndex, frontier: &mut Frontier, v: &mut Nearest<'_>, r0: f64) -> f64 {
        let q = v.q;
        let around = |r: f64| Rect::new([q[0] - r, q[1] - r], [q[0] + r, q[1] + r]);
        let mut r = r0;
        let first = around(r);
        index.visit(&first, v);
        let mut begun = false;
        while v.best > r * r && !around(r).contains_rect(&index.root_box()) {
            r *= 4.0;
            let query = around(r);
            if begun {
                index.best_first_widen(frontier, &query, v);
            } else {
                index.best_first_begin(frontier, &query, Some(&first), v);
                begun = true;
            }
            index.best_first_run(frontier, &query, v);
        }
        v.best
    }

    #[test]
    fn best_first_over_blocks_finds_the_nearest_live_point() {
        // Clusters at three scales, a uniform square and thin rotated lines (cells of child
        // grids mostly empty), each with a third of the points removed (closed).
        let lines: Vec<Point> = (0..20_000)
            .map(|i| {
                let (l, k) = ((i / 500) as f64, (i % 500) as f64);
                let (u, v) = (k * 0.01, l + 1e-3 * ((i * 7919 % 13) as f64 - 6.0));
                [u * 0.98 - v * 0.2, u * 0.2 + v * 0.98]
            })
            .collect();
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let uniform: Vec<Point> = (0..20_000).map(|_| [rnd(), rnd()]).collect();
        for set in [clustered(6000), uniform, lines] {
            let mut pts = set;
            let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
            let bbox = crate::geometry::Rect::of_points(&pts);
            let mut index = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new()).index;
            let dead: Vec<bool> = ids.iter().map(|&id| id % 3 == 0).collect();
            for (k, &p) in pts.iter().enumerate() {
                if dead[k] {
                    index.remove(p);
                }
            }
            let (w, h) = (bbox.width(), bbox.height());
            let mut frontier = Frontier::default();
            let mut bounded_total = 0;
            for t in 0..300 {
                // Queries inside and around the box, some on points (live or dead).
                let q = if t % 3 == 0 {
                    pts[(t * 7919) % pts.len()]
                } else {
                    [
                        bbox.min[0] + (1.4 * rnd() - 0.2) * w,
                        bbox.min[1] + (1.4 * rnd() - 0.2) * h,
                    ]
                };
                let mut v = Nearest {
                    pts: &pts,
                    dead: &dead,
                    q,
                    best: f64::INFINITY,
                    evaluated: 0,
                };
                let r0 = [1e-6, 1e-3, 1e-2][t % 3] * w.max(h);
                let got = nearest(&index, &mut frontier, &mut v, r0);
                bounded_total += std::mem::take(&mut frontier.bounded);
                let want = pts
                    .iter()
                    .zip(&dead)
                    .filter(|(_, &d)| !d)
                    .map(|(p, _)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(got, want, "query {q:?}, start radius {r0}");
                // The search's cost follows the answer: a few cells' points, not the set.
                assert!(
                    v.evaluated < pts.len() as u64 / 20,
                    "{} evaluated",
                    v.evaluated
                );
            }
            assert!(bounded_total > 0, "the best-first phase ran");
        }
    }
}
