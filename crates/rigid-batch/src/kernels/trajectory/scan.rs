//! The lane-parallel blocked prefix scan behind `accumulate`, `quat_product_scan_in_place` and
//! `integrate_angular_velocity` (the module docs of `trajectory` describe the phases).
//!
//! Inside a block of at most [`SCAN_BLOCK`] rows, [`SCAN_LANES`] chains each scan one contiguous
//! sub-block at once: a tile of [`RENORM_EVERY`] steps × the lanes is gathered into a
//! component-major scratch (`tile[step][component][lane]`, in L1), the lanes advance one step
//! together (a loop over the lanes that LLVM vectorizes: the chains are independent, so the
//! latency of one product is hidden by the others), and the tile is written back. The block is
//! first read once contiguously (the as-is test of its rows), which also brings it into cache
//! for the gathers.

// The lane loops index several component-major arrays (`acc[c][l]`, `tile[t][c][l]`) by the same
// lane and component: that indexed form is the one LLVM vectorizes over the lanes.
#![allow(clippy::needless_range_loop)]

use super::super::Real;
use super::super::lanemath::pose::{
    Pose, Q, compose_lane, join_pose, pose_reads_as_is, qmul, split_pose, unit_pose,
};
use super::super::lanemath::quat::{normalize_lane, quat_reads_as_is, read_unit_lane};
use super::super::soa::{PosesMut, PosesRef, QuatsMut};
use crate::exec::{Body, Par, RowsMut, RowsRef, Split, run_at, task_count};
use crate::simd::{Madd, Plain, SimdLevel};

/// The block length of the prefix scans (2 Ki rows: a block of poses is 56 KiB in f32 and
/// 112 KiB in f64, so a block's input and output stay in L2 together between its contiguous read
/// and its gathers; fixed, so serial and parallel runs cut the batch identically).
pub const SCAN_BLOCK: usize = 2 * 1024;

/// The number of chains inside a block: a block of `m` rows is cut into `SCAN_LANES` contiguous
/// sub-blocks of `⌈m / SCAN_LANES⌉` rows (the last ones shorter or empty), scanned at once.
pub const SCAN_LANES: usize = 16;

/// The lazy renormalisation period of the scans' running products (one first-order step every
/// this many products, at fixed positions of each chain).
pub const RENORM_EVERY: usize = 16;

/// The most components a scanned row has (a pose).
const KMAX: usize = 7;

/// One tile: `RENORM_EVERY` steps of every lane, component-major inside a step.
type Tile = [[[Real; SCAN_LANES]; KMAX]; RENORM_EVERY];

/// The running products of the lanes, component-major.
type Acc = [[Real; SCAN_LANES]; KMAX];

/// A row as an array of components.
pub(super) trait RowArr: Copy + Send + Sync {
    /// Number of components (at most [`KMAX`]).
    const K: usize;
    /// Component `c`.
    fn at(&self, c: usize) -> Real;
    /// The row whose component `c` is `f(c)`.
    fn build(f: impl FnMut(usize) -> Real) -> Self;
}

impl<const N: usize> RowArr for [Real; N] {
    const K: usize = N;
    #[inline(always)]
    fn at(&self, c: usize) -> Real {
        self[c]
    }
    #[inline(always)]
    fn build(f: impl FnMut(usize) -> Real) -> Self {
        core::array::from_fn(f)
    }
}

/// An associative product over rows, with the renormalisations of its quaternion part.
pub(super) trait Monoid: Copy + Send + Sync + 'static {
    /// One row.
    type Row: RowArr;
    /// The identity row.
    const ID: Self::Row;
    /// `a • b`.
    fn op<M: Madd>(self, a: Self::Row, b: Self::Row) -> Self::Row;
    /// One first-order renormalisation step `q ← q (3 − ‖q‖²)/2` of the quaternion part.
    fn renorm<M: Madd>(r: Self::Row) -> Self::Row;
    /// Exact renormalisation of the quaternion part.
    fn normalize<M: Madd>(r: Self::Row) -> Self::Row;
    /// An input row as the kernels read it (CONVENTIONS.md, "One policy for bad rotations"):
    /// a unit quaternion as it is, any other normalised, a row that is no rotation NaN.
    fn read<M: Madd>(r: Self::Row) -> Self::Row;
    /// Whether [`Monoid::read`] returns this row unchanged.
    fn reads_as_is<M: Madd>(r: Self::Row) -> bool;
}

#[inline(always)]
fn renorm_q<M: Madd>(q: Q) -> Q {
    let n2 = M::madd(
        q[0],
        q[0],
        M::madd(q[1], q[1], M::madd(q[2], q[2], q[3] * q[3])),
    );
    let k = 0.5 * (3.0 - n2);
    [q[0] * k, q[1] * k, q[2] * k, q[3] * k]
}

/// Exact renormalisation of a quaternion.
#[inline(always)]
pub(super) fn normalize_q<M: Madd>(q: Q) -> Q {
    normalize_lane::<M>(q[0], q[1], q[2], q[3])
}

/// Poses under composition, `a • b = a b`.
#[derive(Clone, Copy)]
pub(super) struct PoseCompose;

impl Monoid for PoseCompose {
    type Row = Pose;
    const ID: Pose = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    #[inline(always)]
    fn op<M: Madd>(self, a: Pose, b: Pose) -> Pose {
        compose_lane::<M>(a, b)
    }
    #[inline(always)]
    fn renorm<M: Madd>(r: Pose) -> Pose {
        let (t, q) = split_pose(r);
        join_pose(t, renorm_q::<M>(q))
    }
    #[inline(always)]
    fn normalize<M: Madd>(r: Pose) -> Pose {
        let (t, q) = split_pose(r);
        join_pose(t, normalize_q::<M>(q))
    }
    #[inline(always)]
    fn read<M: Madd>(r: Pose) -> Pose {
        unit_pose::<M>(r)
    }
    #[inline(always)]
    fn reads_as_is<M: Madd>(r: Pose) -> bool {
        pose_reads_as_is::<M>(r)
    }
}

/// Quaternions under the Hamilton product, in order (`a • b = a b`, body frame) or reversed
/// (`a • b = b a`, world frame).
#[derive(Clone, Copy)]
pub(super) struct QuatCompose {
    /// Whether the product is reversed.
    pub(super) reversed: bool,
}

impl Monoid for QuatCompose {
    type Row = Q;
    const ID: Q = [1.0, 0.0, 0.0, 0.0];
    #[inline(always)]
    fn op<M: Madd>(self, a: Q, b: Q) -> Q {
        if self.reversed {
            qmul::<M>(b, a)
        } else {
            qmul::<M>(a, b)
        }
    }
    #[inline(always)]
    fn renorm<M: Madd>(r: Q) -> Q {
        renorm_q::<M>(r)
    }
    #[inline(always)]
    fn normalize<M: Madd>(r: Q) -> Q {
        normalize_q::<M>(r)
    }
    #[inline(always)]
    fn read<M: Madd>(r: Q) -> Q {
        read_unit_lane::<M>(r[0], r[1], r[2], r[3])
    }
    #[inline(always)]
    fn reads_as_is<M: Madd>(r: Q) -> bool {
        quat_reads_as_is::<M>(r[0], r[1], r[2], r[3])
    }
}

/// The components of a SoA view as slices.
pub(super) trait Cols {
    /// Component `c`.
    fn col(&self, c: usize) -> &[Real];
}

/// The components of a mutable SoA view as mutable slices.
pub(super) trait ColsMut: Cols {
    /// Component `c`.
    fn col_mut(&mut self, c: usize) -> &mut [Real];
}

macro_rules! cols {
    ($T:ident, [$($i:literal $f:ident),+]) => {
        impl Cols for $T<'_> {
            #[inline(always)]
            fn col(&self, c: usize) -> &[Real] {
                match c {
                    $($i => &self.$f,)+
                    _ => &[],
                }
            }
        }
    };
    (mut $T:ident, [$($i:literal $f:ident),+]) => {
        cols!($T, [$($i $f),+]);
        impl ColsMut for $T<'_> {
            #[inline(always)]
            fn col_mut(&mut self, c: usize) -> &mut [Real] {
                match c {
                    $($i => &mut *self.$f,)+
                    _ => &mut [],
                }
            }
        }
    };
}
cols!(PosesRef, [0 tx, 1 ty, 2 tz, 3 qw, 4 qx, 5 qy, 6 qz]);
cols!(mut PosesMut, [0 tx, 1 ty, 2 tz, 3 qw, 4 qx, 5 qy, 6 qz]);
cols!(mut QuatsMut, [0 w, 1 x, 2 y, 3 z]);

/// Where a block of the scan reads its rows and writes its outputs.
pub(super) trait BlockIo: Send + Sync {
    /// One row.
    type Row: Copy;
    /// Number of rows.
    fn rows(&self) -> usize;
    /// Input row `i`.
    fn load(&self, i: usize) -> Self::Row;
    /// Input component `c`.
    fn src(&self, c: usize) -> &[Real];
    /// Output component `c`.
    fn dst(&mut self, c: usize) -> &mut [Real];
}

/// Inputs and outputs in one view (the scan in place).
pub(super) struct InPlace<V>(pub(super) V);

impl<V: RowsMut + ColsMut + Split + Sync> BlockIo for InPlace<V> {
    type Row = V::Row;
    #[inline(always)]
    fn rows(&self) -> usize {
        self.0.n()
    }
    #[inline(always)]
    fn load(&self, i: usize) -> V::Row {
        self.0.get(i)
    }
    #[inline(always)]
    fn src(&self, c: usize) -> &[Real] {
        self.0.col(c)
    }
    #[inline(always)]
    fn dst(&mut self, c: usize) -> &mut [Real] {
        self.0.col_mut(c)
    }
}

/// Inputs from one view, outputs into another of the same length.
pub(super) struct FromTo<R, V>(pub(super) R, pub(super) V);

impl<R, V> BlockIo for FromTo<R, V>
where
    R: RowsRef<Row = V::Row> + Cols + Sync + Send,
    V: RowsMut + ColsMut + Sync + Send,
{
    type Row = V::Row;
    #[inline(always)]
    fn rows(&self) -> usize {
        self.1.n()
    }
    #[inline(always)]
    fn load(&self, i: usize) -> V::Row {
        self.0.get(i)
    }
    #[inline(always)]
    fn src(&self, c: usize) -> &[Real] {
        self.0.col(c)
    }
    #[inline(always)]
    fn dst(&mut self, c: usize) -> &mut [Real] {
        self.1.col_mut(c)
    }
}

/// The lengths of one block's lanes: lane `l` covers rows `l·s .. l·s + len(l)`.
#[derive(Clone, Copy)]
struct Lanes {
    m: usize,
    s: usize,
}

impl Lanes {
    #[inline(always)]
    fn of(m: usize) -> Self {
        Lanes {
            m,
            s: m.div_ceil(SCAN_LANES),
        }
    }
    #[inline(always)]
    fn len(self, l: usize) -> usize {
        self.m.saturating_sub(l * self.s).min(self.s)
    }
    /// Whether steps `j0 .. j0 + len` are a whole tile present in every lane (the lengths do
    /// not increase with the lane).
    #[inline(always)]
    fn full(self, j0: usize, len: usize) -> bool {
        len == RENORM_EVERY && self.len(SCAN_LANES - 1) >= j0 + RENORM_EVERY
    }
}

/// Whether every row of the block reads as it is (one contiguous pass over the block).
#[inline(always)]
fn block_as_is<M: Madd, O: Monoid, X: BlockIo<Row = O::Row>>(x: &X) -> bool {
    let mut as_is = true;
    for i in 0..x.rows() {
        as_is &= O::reads_as_is::<M>(x.load(i));
    }
    as_is
}

/// Loads steps `j0 .. j0 + len` of every lane into `tile` (identity rows past a lane's end).
#[inline(always)]
fn gather<O: Monoid, X: BlockIo<Row = O::Row>>(
    x: &X,
    lanes: Lanes,
    j0: usize,
    len: usize,
    tile: &mut Tile,
) {
    if lanes.full(j0, len) {
        for c in 0..O::Row::K {
            let col = x.src(c);
            for l in 0..SCAN_LANES {
                let base = l * lanes.s + j0;
                let src: &[Real; RENORM_EVERY] = col[base..base + RENORM_EVERY]
                    .try_into()
                    .expect("a full tile");
                for (row, v) in tile.iter_mut().zip(src) {
                    row[c][l] = *v;
                }
            }
        }
        return;
    }
    let tile = &mut tile[..len.min(RENORM_EVERY)];
    for c in 0..O::Row::K {
        let col = x.src(c);
        let id = O::ID.at(c);
        for l in 0..SCAN_LANES {
            let have = lanes.len(l).saturating_sub(j0).min(tile.len());
            let base = l * lanes.s + j0;
            let (full, pad) = tile.split_at_mut(have);
            // A lane past the end of the block starts past the end of the column.
            let src = if have > 0 {
                &col[base..base + have]
            } else {
                &[]
            };
            for (row, v) in full.iter_mut().zip(src) {
                row[c][l] = *v;
            }
            for row in pad {
                row[c][l] = id;
            }
        }
    }
}

/// Stores steps `j0 .. j0 + len` of every lane from `tile` (not past a lane's end).
#[inline(always)]
fn scatter<O: Monoid, X: BlockIo<Row = O::Row>>(
    x: &mut X,
    lanes: Lanes,
    j0: usize,
    len: usize,
    tile: &Tile,
) {
    if lanes.full(j0, len) {
        for c in 0..O::Row::K {
            let col = x.dst(c);
            for l in 0..SCAN_LANES {
                let base = l * lanes.s + j0;
                let dst: &mut [Real; RENORM_EVERY] = (&mut col[base..base + RENORM_EVERY])
                    .try_into()
                    .expect("a full tile");
                for (v, row) in dst.iter_mut().zip(tile) {
                    *v = row[c][l];
                }
            }
        }
        return;
    }
    let tile = &tile[..len.min(RENORM_EVERY)];
    for c in 0..O::Row::K {
        let col = x.dst(c);
        for l in 0..SCAN_LANES {
            let have = lanes.len(l).saturating_sub(j0).min(tile.len());
            let base = l * lanes.s + j0;
            if have == 0 {
                continue;
            }
            for (v, row) in col[base..base + have].iter_mut().zip(tile) {
                *v = row[c][l];
            }
        }
    }
}

/// Advances every lane by the `len` steps of `tile`: `acc ← acc • read(row)`; with `OUT`, each
/// step's exactly renormalised product replaces the row in `tile`. After a full tile (the
/// positions `RENORM_EVERY − 1`, `2 RENORM_EVERY − 1`, … of each lane), one first-order
/// renormalisation step of every lane.
#[inline(always)]
fn steps<M: Madd, O: Monoid, const AS_IS: bool, const OUT: bool>(
    op: O,
    acc: &mut Acc,
    tile: &mut Tile,
    len: usize,
) {
    let len = len.min(RENORM_EVERY);
    for row in tile.iter_mut().take(len) {
        for l in 0..SCAN_LANES {
            let a = O::Row::build(|c| acc[c][l]);
            let r = O::Row::build(|c| row[c][l]);
            let r = if AS_IS { r } else { O::read::<M>(r) };
            let p = op.op::<M>(a, r);
            for c in 0..O::Row::K {
                acc[c][l] = p.at(c);
            }
            if OUT {
                let o = O::normalize::<M>(p);
                for c in 0..O::Row::K {
                    row[c][l] = o.at(c);
                }
            }
        }
    }
    if len == RENORM_EVERY {
        for l in 0..SCAN_LANES {
            let p = O::renorm::<M>(O::Row::build(|c| acc[c][l]));
            for c in 0..O::Row::K {
                acc[c][l] = p.at(c);
            }
        }
    }
}

/// Runs every lane of one block from `acc`; with `OUT`, writes the outputs.
#[inline(always)]
fn run_block<M: Madd, O: Monoid, X: BlockIo<Row = O::Row>, const AS_IS: bool, const OUT: bool>(
    op: O,
    x: &mut X,
    acc: &mut Acc,
) {
    let lanes = Lanes::of(x.rows());
    let mut tile: Tile = [[[0.0; SCAN_LANES]; KMAX]; RENORM_EVERY];
    let mut j0 = 0;
    while j0 < lanes.s {
        let len = (lanes.s - j0).min(RENORM_EVERY);
        gather::<O, X>(x, lanes, j0, len, &mut tile);
        steps::<M, O, AS_IS, OUT>(op, acc, &mut tile, len);
        if OUT {
            scatter::<O, X>(x, lanes, j0, len, &tile);
        }
        j0 += len;
    }
}

/// Phase 1: the product of each lane of one block, exactly renormalised.
#[derive(Clone, Copy)]
struct LaneTotals<O>(O);

impl<'b, O: Monoid, X: BlockIo<Row = O::Row>> Body<(&'b mut X, &'b mut [O::Row; SCAN_LANES])>
    for LaneTotals<O>
{
    #[inline(always)]
    fn run<M: Madd>(self, (x, totals): (&'b mut X, &'b mut [O::Row; SCAN_LANES])) {
        let mut acc: Acc = [[0.0; SCAN_LANES]; KMAX];
        for (c, a) in acc.iter_mut().enumerate().take(O::Row::K) {
            *a = [O::ID.at(c); SCAN_LANES];
        }
        if block_as_is::<M, O, X>(x) {
            run_block::<M, O, X, true, false>(self.0, x, &mut acc);
        } else {
            run_block::<M, O, X, false, false>(self.0, x, &mut acc);
        }
        for (l, t) in totals.iter_mut().enumerate() {
            *t = O::normalize::<M>(O::Row::build(|c| acc[c][l]));
        }
    }
}

/// Phase 3: every lane of one block from its carry, writing the outputs.
#[derive(Clone, Copy)]
struct LaneOutputs<O>(O);

impl<'b, O: Monoid, X: BlockIo<Row = O::Row>> Body<(X, &'b [O::Row; SCAN_LANES])>
    for LaneOutputs<O>
{
    #[inline(always)]
    fn run<M: Madd>(self, (mut x, carries): (X, &'b [O::Row; SCAN_LANES])) {
        let mut acc: Acc = [[0.0; SCAN_LANES]; KMAX];
        for (l, r) in carries.iter().enumerate() {
            for (c, a) in acc.iter_mut().enumerate().take(O::Row::K) {
                a[l] = r.at(c);
            }
        }
        if block_as_is::<M, O, X>(&x) {
            run_block::<M, O, X, true, true>(self.0, &mut x, &mut acc);
        } else {
            run_block::<M, O, X, false, true>(self.0, &mut x, &mut acc);
        }
    }
}

/// Cuts `v` into blocks of [`SCAN_BLOCK`] rows (the last one shorter).
pub(super) fn blocks_of<A: Split>(v: A) -> Vec<A> {
    let mut blocks = Vec::with_capacity(Split::len(&v).div_ceil(SCAN_BLOCK));
    let mut rest = v;
    while Split::len(&rest) > SCAN_BLOCK {
        let (head, tail) = rest.split_at(SCAN_BLOCK);
        blocks.push(head);
        rest = tail;
    }
    blocks.push(rest);
    blocks
}

/// The blocked scan over `blocks` (cut by [`blocks_of`] from `n` rows) with `init` as the
/// product before row 0.
pub(super) fn scan<O: Monoid, X: BlockIo<Row = O::Row>>(
    op: O,
    init: O::Row,
    mut blocks: Vec<X>,
    n: usize,
    par: Par,
) {
    use rayon::prelude::*;
    if n == 0 {
        return;
    }
    let level = SimdLevel::current();
    let nb = blocks.len();
    let tasks = task_count(par, n).min(nb);
    let per_task = nb.div_ceil(tasks.max(1));
    let mut totals = vec![[O::ID; SCAN_LANES]; nb];
    // Phase 1: the lane totals.
    if tasks <= 1 {
        for (b, t) in blocks.iter_mut().zip(totals.iter_mut()) {
            run_at(level, LaneTotals(op), (b, t));
        }
    } else {
        blocks
            .par_iter_mut()
            .zip(totals.par_iter_mut())
            .with_min_len(per_task)
            .for_each(|(b, t)| run_at(level, LaneTotals(op), (b, t)));
    }
    // Phase 2: the carry of every lane, serial (baseline arithmetic: the same at every `par`).
    let mut carry = O::normalize::<Plain>(init);
    for lanes in totals.iter_mut() {
        for t in lanes.iter_mut() {
            let next = O::normalize::<Plain>(op.op::<Plain>(carry, *t));
            *t = carry;
            carry = next;
        }
    }
    // Phase 3: the outputs.
    if tasks <= 1 {
        for (b, c) in blocks.into_iter().zip(&totals) {
            run_at(level, LaneOutputs(op), (b, c));
        }
    } else {
        blocks
            .into_par_iter()
            .zip(totals.par_iter())
            .with_min_len(per_task)
            .for_each(|(b, c)| run_at(level, LaneOutputs(op), (b, c)));
    }
}

/// The scan of poses in place.
pub(super) fn scan_poses_in_place(v: PosesMut<'_>, par: Par) {
    let n = v.len();
    let blocks = blocks_of(v).into_iter().map(InPlace).collect();
    scan(PoseCompose, PoseCompose::ID, blocks, n, par);
}

/// The scan of the poses `r` into `out` (same length, checked by the caller).
pub(super) fn scan_poses_into(r: PosesRef<'_>, out: PosesMut<'_>, par: Par) {
    let n = r.len();
    let blocks = blocks_of((r, out))
        .into_iter()
        .map(|(r, o)| FromTo(r, o))
        .collect();
    scan(PoseCompose, PoseCompose::ID, blocks, n, par);
}

/// The scan of quaternions in place with `init` before row 0.
pub(super) fn scan_quats_in_place(v: QuatsMut<'_>, op: QuatCompose, init: Q, par: Par) {
    let n = v.len();
    let blocks = blocks_of(v).into_iter().map(InPlace).collect();
    scan(op, init, blocks, n, par);
}
