//! Rotation and angle averaging at scale: the lecture's iterative weighted quaternion average
//! (Algorithm 1) and the chordal (Markley) average over one huge SoA set, the same for millions
//! of small groups, and the lecture's angle mean, all equal to the scalar `rigid_core` reference
//! (`average::average`, `angle::angle_mean`) to rounding.
//!
//! ## One big set
//! [`average`] makes one pass for the moment `M = Σ αᵢ qᵢqᵢᵀ` (which also validates every
//! row and gives the chordal start), then one pass per geodesic iteration for
//! `e = Σ αᵢ eᵢ`, `eᵢ = 2 log(q̃⁻¹ ∘ qᵢ)` with each angle wrapped to `[−π, π)`, and one more at
//! the returned average (the reported residual, and the largest angle for the uniqueness test).
//! Each pass is a reduction over fixed chunks of [`CHUNK`] rows: inside a chunk the element
//! math runs vectorized through the lane helpers of the rotation kernels, the terms go to
//! [`LANES`] accumulators **in f64 for both widths** (the f32 terms are widened before they are
//! added; this costs one conversion per term and keeps the sum of 10M f32 terms accurate to
//! about 1e-16 relative instead of 1e-4), and the chunk partials are added in chunk order.
//! Chunk cuts depend only on the length, so the result is bit-identical whatever the thread
//! count ([`Par`]); it differs between SIMD levels only by rounding (FMA).
//!
//! Input quaternions need not be unit: each row is normalised on the fly (the moment uses
//! `qqᵀ/|q|²`, and the log is scale-invariant). In the unweighted moment a block of 128 rows
//! that are all unit to rounding is taken as it is (`qqᵀ`, CONVENTIONS.md's policy for a unit
//! row), its terms added straight into the lane accumulators: no square root, no division. A row whose squared norm is zero, NaN or
//! infinite (e.g. a component of 1e20 in f32) is rejected with its 0-based row.
//!
//! ## Groups
//! [`GroupIndex`] orders the row indices once by (key, row) (deterministic; rows of a group need
//! not be contiguous) from integer keys ([`GroupIndex::from_u64`], [`GroupIndex::from_i64`],
//! [`GroupIndex::from_u32`]: a counting sort when the key range is at most a few times the row
//! count, else an LSD radix sort over the digits the range needs), strings
//! ([`GroupIndex::from_strs`]) or a dictionary column ([`GroupIndex::from_dictionary`]).
//!
//! [`average_grouped`] averages all groups in one call. The groups, in ascending key order,
//! are cut into units of whole groups of about 8 Ki rows (the cuts depend only on the index);
//! units run in parallel. A unit gathers its rows once into group-contiguous, normalised SoA
//! buffers, forms each group's moment `Σ αᵢqᵢqᵢᵀ` and its top eigenvector (power iteration when
//! `λ₂/λ₁ ≤ ¼` is certified, else the core's Jacobi solve), then runs the lecture's iteration for
//! all its groups together: one vectorized pass of the lane log over the rows of every active
//! group per iteration, the per-group sums in row order as the core adds them, the update with
//! the core's `exp_quat`, and groups that are done dropped from the active set. Stopping rule and
//! report per group are the core's `average::average`; the results equal it to rounding (not bit
//! for bit: the lane log and the chordal start differ from the core's in the last bits), and
//! do not depend on the thread count. [`angle_mean_grouped`] averages each group with the
//! scalar core, in parallel over groups.//!
//! ## Files
//! `average/reduce.rs` (the chunked f64 reductions and their bodies), `average/one_set.rs`
//! ([`average`]), `average/angle.rs` ([`angle_mean`]), `average/partial.rs` ([`partial`]: the
//! two as map-reduce passes over partitions, for distributed engines), `average/grouped.rs` ([`average_grouped`],
//! [`angle_mean_grouped`]); the group index and the error type are width-neutral
//! (`src/neutral.rs`, re-exported here).

#![allow(clippy::duplicate_mod)] // compiled once per width, like every shared kernel file

#[path = "average/angle.rs"]
mod angle;
#[path = "average/grouped.rs"]
mod grouped;
#[path = "average/one_set.rs"]
mod one_set;
#[path = "average/partial.rs"]
pub mod partial;
#[cfg(test)]
#[path = "average/partial_tests.rs"]
mod partial_tests;
#[path = "average/reduce.rs"]
mod reduce;
#[cfg(test)]
#[path = "average/tests.rs"]
mod tests;

/// The options and reports the calls of this module take and give (the core's).
pub use super::core_width::angle::{AngleMean, AngleMeanOptions, AngleMeanStart};
/// The options and reports the calls of this module take and give (the core's).
pub use super::core_width::average::{
    AverageMethod, AverageOptions, AverageStart, DEFAULT_TOLERANCE, QuatAverage, UNIQUENESS_GAP,
};
pub use crate::neutral::{BatchAverageError, GroupIndex, GroupKeys};
pub use angle::angle_mean;
pub use grouped::{GroupedAngleMeans, GroupedQuatAverages, angle_mean_grouped, average_grouped};
pub use one_set::average;
pub use reduce::LANES;

use super::core_width::UnitQuat;
use super::core_width::angle::{angle_mean as core_angle_mean, wrap_angle};
use super::core_width::average::{chordal_from_moment, rescaled_weights};
use super::lanemath::quat::{log_quat_lane, normalize_any_lane};
use super::lanemath::sin_cos_m;
use super::quat::normalize as normalize_quats;
use super::soa::{Quats, QuatsRef};
use super::{GlamQuat, Real, Vec3, coeffs, consts, rodrigues};
use crate::error::LengthMismatch;
use crate::exec::{Body, CHUNK, Par, run_at, task_count};
use crate::simd::{Madd, SimdLevel};
use rayon::prelude::*;
use reduce::*;
