//! The batch crate's width-neutral types, compiled once and re-exported by the width modules
//! whose calls take them (`rigid_batch::{f32,f64}::{average, trajectory}`): the group index of
//! the grouped averages, the errors of the averages and of trajectory sampling (which hold no
//! value of the width: rows, lengths and `f64` times), the frame of an angular velocity and the
//! out-of-range policy of sampling. See CONVENTIONS.md, "The library API".

use crate::error::LengthMismatch;
use crate::exec::Par;
use core::fmt;
use rayon::prelude::*;
use std::collections::HashMap;

// ---------------------------------------------------------------------------------------------
// Errors of the averages
// ---------------------------------------------------------------------------------------------

/// Why a batch average could not be computed, the same type for both widths. Rows are 0-based
/// positions in the input (the original order, also for grouped averages). The variants the
/// core's averages share are named as the core names them (`Empty`, `Length`,
/// `InvalidWeight { row }`, `ZeroTotalWeight`, `InvalidQuaternion { row }`); the others are
/// the batch's own (angles, groups, dictionary keys, a total that overflows).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchAverageError {
    /// The set is empty.
    Empty,
    /// A column (`weights`, `groups`) differs in length from the quaternions or angles.
    Length(LengthMismatch),
    /// The weight of this row is negative, NaN or infinite.
    InvalidWeight {
        /// 0-based row.
        row: usize,
    },
    /// All weights are zero.
    ZeroTotalWeight,
    /// The weights are finite but their sum overflows even once they are scaled to a largest
    /// weight in `[1, 2)` (which needs more than about 2¹²⁷ rows in f32).
    TotalWeightOverflow,
    /// Every weight of the group that contains this row (its first row) is zero.
    ZeroGroupWeight {
        /// 0-based first row of the group.
        row: usize,
    },
    /// The quaternion of this row has a NaN or infinite component, or is zero.
    InvalidQuaternion {
        /// 0-based row.
        row: usize,
    },
    /// The angle of this row is NaN or infinite.
    InvalidAngle {
        /// 0-based row.
        row: usize,
    },
    /// A dictionary index points past the end of the dictionary.
    KeyOutOfRange {
        /// 0-based row.
        row: usize,
        /// Its index.
        index: u32,
        /// The dictionary length.
        dictionary_len: usize,
    },
}

impl fmt::Display for BatchAverageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty => write!(f, "cannot average an empty set"),
            Self::Length(e) => e.fmt(f),
            Self::InvalidWeight { row } => {
                write!(f, "weight at row {row} is negative, NaN or infinite")
            }
            Self::ZeroTotalWeight => write!(f, "all weights are zero"),
            Self::TotalWeightOverflow => write!(f, "the sum of the weights overflows"),
            Self::ZeroGroupWeight { row } => {
                write!(f, "every weight of the group starting at row {row} is zero")
            }
            Self::InvalidQuaternion { row } => {
                write!(f, "quaternion at row {row} is non-finite or has zero norm")
            }
            Self::InvalidAngle { row } => write!(f, "angle at row {row} is NaN or infinite"),
            Self::KeyOutOfRange {
                row,
                index,
                dictionary_len,
            } => write!(
                f,
                "row {row}: dictionary index {index} is out of range for {dictionary_len} entries"
            ),
        }
    }
}

impl std::error::Error for BatchAverageError {}

impl From<LengthMismatch> for BatchAverageError {
    fn from(e: LengthMismatch) -> Self {
        Self::Length(e)
    }
}

// ---------------------------------------------------------------------------------------------
// Grouping
// ---------------------------------------------------------------------------------------------

/// The distinct keys of a [`GroupIndex`], ascending (one per group, in group order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GroupKeys {
    /// Unsigned integer keys.
    U64(Vec<u64>),
    /// Signed integer keys.
    I64(Vec<i64>),
    /// Dense ids or other `u32` keys.
    U32(Vec<u32>),
    /// String keys (ascending byte-wise, as `str`'s `Ord`).
    Str(Vec<String>),
}

impl GroupKeys {
    /// Number of groups.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::U64(k) => k.len(),
            Self::I64(k) => k.len(),
            Self::U32(k) => k.len(),
            Self::Str(k) => k.len(),
        }
    }

    /// Whether there are no groups.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Rows grouped by key, built once and reused by every grouped average: the row indices sorted
/// by (key, row) and the offsets of each group, groups in ascending key order. Rows of a group
/// need not be contiguous in the input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupIndex {
    pub(crate) keys: GroupKeys,
    /// The rows sorted by (key, row).
    pub(crate) order: Vec<usize>,
    /// Group `g` is `order[offsets[g]..offsets[g + 1]]`.
    pub(crate) offsets: Vec<usize>,
}

/// An integer key mapped to `u64` preserving its order (for the radix sort of [`group_sorted`]).
trait RadixKey: Copy + Send + Sync {
    /// The order-preserving image.
    fn bits(self) -> u64;
    /// The inverse of [`RadixKey::bits`].
    fn from_bits(b: u64) -> Self;
}

impl RadixKey for u64 {
    #[inline(always)]
    fn bits(self) -> u64 {
        self
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        b
    }
}

impl RadixKey for i64 {
    #[inline(always)]
    fn bits(self) -> u64 {
        (self as u64) ^ (1 << 63)
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        (b ^ (1 << 63)) as i64
    }
}

impl RadixKey for u32 {
    #[inline(always)]
    fn bits(self) -> u64 {
        u64::from(self)
    }
    #[inline(always)]
    #[allow(clippy::cast_possible_truncation)] // only images of u32 come back
    fn from_bits(b: u64) -> Self {
        b as u32
    }
}

/// Digit width of the LSD radix sort of [`group_sorted`].
const RADIX_BITS: u32 = 11;

/// Sorts the rows by `(key, row)` (a total order, so the result is deterministic and rows of a
/// group stay in input order) and cuts the runs of equal keys. Keys are offset by their minimum;
/// when the range is at most a few times the row count a counting sort places every row in one
/// pass, otherwise a stable LSD radix sort runs over the digits the range needs (`RADIX_BITS`
/// bits each). Returns the distinct keys ascending, the row order and the group offsets.
fn group_sorted<K: RadixKey>(keys: &[K]) -> (Vec<K>, Vec<usize>, Vec<usize>) {
    let n = keys.len();
    if n == 0 {
        return (Vec::new(), Vec::new(), vec![0]);
    }
    let (lo, hi) = keys.iter().fold((u64::MAX, 0u64), |(l, h), k| {
        let b = k.bits();
        (l.min(b), h.max(b))
    });
    let range = hi - lo;
    let mut distinct = Vec::new();
    let mut offsets = vec![0];
    if range < (n as u64).saturating_mul(4).max(1 << 16) {
        // Counting sort over the buckets lo..=hi.
        let m = range as usize + 1;
        let mut next = vec![0usize; m];
        for k in keys {
            next[(k.bits() - lo) as usize] += 1;
        }
        let mut at = 0;
        for (b, c) in next.iter_mut().enumerate() {
            if *c > 0 {
                distinct.push(K::from_bits(lo + b as u64));
                at += *c;
                offsets.push(at);
            }
            *c = at - *c;
        }
        let mut order = vec![0usize; n];
        for (row, k) in keys.iter().enumerate() {
            let b = (k.bits() - lo) as usize;
            order[next[b]] = row;
            next[b] += 1;
        }
        return (distinct, order, offsets);
    }
    let passes = (64 - range.leading_zeros()).div_ceil(RADIX_BITS);
    let mask = (1u64 << RADIX_BITS) - 1;
    let mut cur: Vec<(u64, usize)> = keys.iter().map(|k| k.bits() - lo).zip(0..).collect();
    let mut tmp: Vec<(u64, usize)> = vec![(0, 0); n];
    for pass in 0..passes {
        let shift = pass * RADIX_BITS;
        let mut next = vec![0usize; 1 << RADIX_BITS];
        for &(d, _) in &cur {
            next[((d >> shift) & mask) as usize] += 1;
        }
        let mut at = 0;
        for c in &mut next {
            let k = *c;
            *c = at;
            at += k;
        }
        for &p in &cur {
            let b = ((p.0 >> shift) & mask) as usize;
            tmp[next[b]] = p;
            next[b] += 1;
        }
        core::mem::swap(&mut cur, &mut tmp);
    }
    for p in 0..n {
        if p > 0 && cur[p].0 != cur[p - 1].0 {
            offsets.push(p);
        }
        if p == 0 || cur[p].0 != cur[p - 1].0 {
            distinct.push(K::from_bits(cur[p].0 + lo));
        }
    }
    offsets.push(n);
    let order = cur.into_iter().map(|(_, r)| r).collect();
    (distinct, order, offsets)
}

/// Counting sort of dense ids `< m` (stable: rows of a group stay in input order); groups with
/// no row are dropped. Returns the ids present, the order and the offsets.
fn group_dense(ids: &[u32], m: usize) -> (Vec<u32>, Vec<usize>, Vec<usize>) {
    let mut count = vec![0usize; m + 1];
    for &i in ids {
        count[i as usize + 1] += 1;
    }
    for k in 0..m {
        count[k + 1] += count[k];
    }
    let mut next = count.clone();
    let mut order = vec![0usize; ids.len()];
    for (row, &i) in ids.iter().enumerate() {
        order[next[i as usize]] = row;
        next[i as usize] += 1;
    }
    let mut present = Vec::new();
    let mut offsets = vec![0];
    for k in 0..m {
        if count[k + 1] > count[k] {
            present.push(k as u32);
            offsets.push(count[k + 1]);
        }
    }
    if ids.is_empty() {
        offsets.clear();
        offsets.push(0);
    }
    (present, order, offsets)
}

impl GroupIndex {
    /// Groups rows by an unsigned integer key column.
    #[inline]
    #[must_use]
    pub fn from_u64(keys: &[u64]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::U64(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a signed integer key column (groups in ascending signed order).
    #[inline]
    #[must_use]
    pub fn from_i64(keys: &[i64]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::I64(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a `u32` key column (e.g. dense ids).
    #[inline]
    #[must_use]
    pub fn from_u32(keys: &[u32]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::U32(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a string key column: the distinct strings are mapped to dense ids in
    /// ascending order of the string (through a hash map, then a sort of the distinct keys),
    /// and the rows are grouped by a counting sort of the ids.
    #[inline]
    #[must_use]
    pub fn from_strs(keys: &[&str]) -> Self {
        let mut first: HashMap<&str, u32> = HashMap::new();
        let mut names: Vec<&str> = Vec::new();
        let raw: Vec<u32> = keys
            .iter()
            .map(|&k| {
                *first.entry(k).or_insert_with(|| {
                    names.push(k);
                    (names.len() - 1) as u32
                })
            })
            .collect();
        Self::from_names_and_ids(&names, &raw)
    }

    /// Groups rows by a dictionary column: `indices[row]` points into `dictionary`. Equal
    /// dictionary entries form one group; groups in ascending order of the string.
    ///
    /// # Errors
    /// [`BatchAverageError::KeyOutOfRange`] naming the first row whose index is past the end.
    #[inline]
    pub fn from_dictionary(
        dictionary: &[&str],
        indices: &[u32],
    ) -> Result<Self, BatchAverageError> {
        if let Some(row) = indices.iter().position(|&i| i as usize >= dictionary.len()) {
            return Err(BatchAverageError::KeyOutOfRange {
                row,
                index: indices[row],
                dictionary_len: dictionary.len(),
            });
        }
        Ok(Self::from_names_and_ids(dictionary, indices))
    }

    /// `names[raw[row]]` is the key of `row`; names may repeat.
    fn from_names_and_ids(names: &[&str], raw: &[u32]) -> Self {
        let mut sorted: Vec<u32> = (0..names.len() as u32).collect();
        sorted.sort_by(|&a, &b| names[a as usize].cmp(names[b as usize]));
        // rank[name id] = dense id of its string, ascending.
        let mut rank = vec![0u32; names.len()];
        let mut distinct: Vec<String> = Vec::new();
        for (p, &id) in sorted.iter().enumerate() {
            if p == 0 || names[id as usize] != names[sorted[p - 1] as usize] {
                distinct.push(names[id as usize].to_owned());
            }
            rank[id as usize] = (distinct.len() - 1) as u32;
        }
        let dense: Vec<u32> = raw.iter().map(|&i| rank[i as usize]).collect();
        let (present, order, offsets) = group_dense(&dense, distinct.len());
        let keys = present
            .iter()
            .map(|&k| std::mem::take(&mut distinct[k as usize]))
            .collect();
        Self {
            keys: GroupKeys::Str(keys),
            order,
            offsets,
        }
    }

    /// Number of groups.
    #[inline]
    #[must_use]
    pub fn groups(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of rows grouped.
    #[inline]
    #[must_use]
    pub fn rows(&self) -> usize {
        self.order.len()
    }

    /// The keys, one per group, ascending.
    #[inline]
    #[must_use]
    pub fn keys(&self) -> &GroupKeys {
        &self.keys
    }

    /// The rows (0-based, ascending) of group `g`.
    ///
    /// # Panics
    /// If `g >= self.groups()`.
    #[inline]
    #[must_use]
    pub fn group_rows(&self, g: usize) -> &[usize] {
        &self.order[self.offsets[g]..self.offsets[g + 1]]
    }

    /// Runs `f(g, rows)` for every group, in parallel unless `par` is [`Par::Seq`], and collects
    /// the results in group order; the first error in group order wins.
    pub(crate) fn map_groups<T: Send, S: Default + Send>(
        &self,
        par: Par,
        f: impl Fn(&mut S, &[usize]) -> Result<T, BatchAverageError> + Sync + Send,
    ) -> Result<Vec<T>, BatchAverageError> {
        let g = self.groups();
        if par == Par::Seq || self.rows() < crate::PARALLEL_THRESHOLD {
            let mut s = S::default();
            (0..g).map(|k| f(&mut s, self.group_rows(k))).collect()
        } else {
            (0..g)
                .into_par_iter()
                .with_min_len(64)
                .map_init(S::default, |s, k| f(s, self.group_rows(k)))
                .collect()
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Trajectories
// ---------------------------------------------------------------------------------------------

/// The frame an angular velocity is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Frame {
    /// World (spatial) frame: `q_k = exp([0, ω_k dt_k/2]) ∘ q_(k−1)`.
    World,
    /// Body frame (a gyroscope): `q_k = q_(k−1) ∘ exp([0, ω_k dt_k/2])`.
    Body,
}

/// What to do with a sample time outside the trajectory's `[t_first, t_last]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OutOfRange {
    /// Fail with [`SampleError::OutOfRange`] naming the first such row (the default).
    #[default]
    Error,
    /// Use the first or last pose (no extrapolation). A NaN time gives NaN.
    Clamp,
}

/// The errors of trajectory sampling and de-skewing, the same type for both widths (times are
/// f64 seconds in both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SampleError {
    /// A slice differs in length from the one it must match.
    Length(LengthMismatch),
    /// The trajectory has no pose.
    EmptyTrajectory,
    /// The trajectory's timestamps are not finite and strictly ascending at `row` (0-based:
    /// `times[row]` is not greater than `times[row − 1]`, or not finite).
    NotAscending {
        /// The offending trajectory row.
        row: usize,
    },
    /// The sample time of `row` lies outside the trajectory's time range (or is NaN) and
    /// [`OutOfRange::Error`] was asked.
    OutOfRange {
        /// The (0-based) row of the point or sample.
        row: usize,
        /// Its time (seconds).
        time: f64,
        /// The trajectory's first time (seconds).
        start: f64,
        /// The trajectory's last time (seconds).
        end: f64,
    },
}

impl From<LengthMismatch> for SampleError {
    fn from(e: LengthMismatch) -> Self {
        SampleError::Length(e)
    }
}

impl fmt::Display for SampleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleError::Length(e) => e.fmt(f),
            SampleError::EmptyTrajectory => write!(f, "the trajectory has no pose"),
            SampleError::NotAscending { row } => {
                write!(
                    f,
                    "trajectory row {row}: timestamps must be finite and strictly ascending"
                )
            }
            SampleError::OutOfRange {
                row,
                time,
                start,
                end,
            } => {
                write!(
                    f,
                    "row {row}: time {time} is outside the trajectory's range [{start}, {end}]"
                )
            }
        }
    }
}

impl std::error::Error for SampleError {}
