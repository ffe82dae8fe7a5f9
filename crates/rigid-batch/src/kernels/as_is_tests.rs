//! Tests of the checked kernel bodies (`body!` with `as_is`): blocks of unit rows run without
//! the normalisation, any other block with it, and the result must not depend on which: a row
//! that needs normalising (scaled by 2) or is no rotation (zero quaternion), placed first, in the
//! middle, last or at a block edge, changes the output of its own row only (every other row bit
//! for bit as in the clean batch, `-0.0` translations included), the scaled row comes out as its
//! unit form does, the bad row as NaN.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)]

use super::super::soa::{Points, Poses, Quats, Twists};
use super::super::{Real, quat, se3, trajectory};
use super::*;
use crate::exec::AS_IS_BLOCK;
use crate::testutil::each_level;
use rand::{Rng, SeedableRng, rngs::StdRng};

type Row = [Real; 7];
type Rows = Vec<Vec<Real>>;

/// Unit poses with finite translations, every fifth with `tx = -0.0`.
fn unit_poses(n: usize, seed: u64) -> Vec<Row> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let q = super::super::GlamQuat::from_xyzw(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let tx = if i % 5 == 0 {
                -0.0
            } else {
                rng.random_range(-3.0..3.0)
            };
            [
                tx,
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                q.w,
                q.x,
                q.y,
                q.z,
            ]
        })
        .collect()
}

fn poses_of(rows: &[Row]) -> Poses {
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    Poses::from_vecs(col(0), col(1), col(2), col(3), col(4), col(5), col(6)).unwrap()
}

fn quats_of(rows: &[Row]) -> Quats {
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
    Quats::from_vecs(col(3), col(4), col(5), col(6)).unwrap()
}

fn fixed_points(n: usize) -> Points {
    let v = |s: Real| {
        (0..n)
            .map(|i| s * (i % 17) as Real - 1.0)
            .collect::<Vec<_>>()
    };
    Points::from_vecs(v(0.25), v(-0.5), v(0.125)).unwrap()
}

fn fixed_twists(n: usize) -> Twists {
    let v = |s: Real| {
        (0..n)
            .map(|i| s * (i % 13) as Real - 0.5)
            .collect::<Vec<_>>()
    };
    Twists::from_vecs(v(0.1), v(-0.2), v(0.3), v(0.05), v(-0.07), v(0.02)).unwrap()
}

macro_rules! rows_of {
    ($own:expr, $n:expr) => {{
        let o = $own;
        (0..$n)
            .map(|i| o.row(i).unwrap().to_vec())
            .collect::<Rows>()
    }};
}

/// One kernel under test: its output rows for inputs `a` (the rows that get spoiled) and `b`.
struct Kernel {
    name: &'static str,
    run: fn(&[Row], &[Row]) -> Rows,
    /// The output rows a change of input row k may touch (k alone, element-wise).
    reach: fn(usize, usize) -> Vec<usize>,
}

fn own(k: usize, _n: usize) -> Vec<usize> {
    vec![k]
}

fn own_and_next(k: usize, n: usize) -> Vec<usize> {
    (k..(k + 2).min(n)).collect()
}

fn suffix(k: usize, n: usize) -> Vec<usize> {
    (k..n).collect()
}

fn g0() -> super::super::core_width::Se3 {
    let r = unit_poses(1, 99)[0];
    Poses::from_vecs(
        vec![r[0]],
        vec![r[1]],
        vec![r[2]],
        vec![r[3]],
        vec![r[4]],
        vec![r[5]],
        vec![r[6]],
    )
    .unwrap()
    .get(0)
    .unwrap()
}

/// A [`Kernel`]: `check!(name, reach, |a, b| o = init; call)` runs `call` with `o` bound to the
/// output `init` and returns its rows.
macro_rules! check {
    ($name:literal, $reach:ident, |$a:ident, $b:tt| $o:ident = $init:expr; $($call:tt)*) => {
        Kernel {
            name: $name,
            run: |$a, $b| {
                let mut $o = $init;
                $($call)*
                rows_of!($o, $a.len())
            },
            reach: $reach,
        }
    };
}

fn kernels() -> Vec<Kernel> {
    vec![
        check!("se3::compose (a)", own, |a, b| o = Poses::zeros(a.len());
            se3::compose(poses_of(a).as_ref(), poses_of(b).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::compose (b)", own, |a, b| o = Poses::zeros(a.len());
            se3::compose(poses_of(b).as_ref(), poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::compose_in_place", own, |a, b| o = poses_of(b);
            se3::compose_in_place(o.as_mut(), poses_of(a).as_ref(), Par::Seq).unwrap();),
        check!("se3::compose_one_left", own, |a, _| o = Poses::zeros(a.len());
            se3::compose_one_left(g0(), poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::compose_one_right", own, |a, _| o = Poses::zeros(a.len());
            se3::compose_one_right(poses_of(a).as_ref(), g0(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::inverse", own, |a, _| o = Poses::zeros(a.len());
            se3::inverse(poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::inverse_in_place", own, |a, _| o = poses_of(a);
            se3::inverse_in_place(o.as_mut(), Par::Seq);),
        check!("se3::ominus", own, |a, b| o = Poses::zeros(a.len());
            se3::ominus(poses_of(b).as_ref(), poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::log", own, |a, _| o = Twists::zeros(a.len());
            se3::log(poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::adjoint_act", own, |a, _| o = Twists::zeros(a.len());
            let z = fixed_twists(a.len());
            se3::adjoint_act(poses_of(a).as_ref(), z.as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::act", own, |a, _| o = Points::zeros(a.len());
            let p = fixed_points(a.len());
            se3::act(poses_of(a).as_ref(), p.as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::inverse_act", own, |a, _| o = Points::zeros(a.len());
            let p = fixed_points(a.len());
            se3::inverse_act(poses_of(a).as_ref(), p.as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("se3::interpolate", own, |a, b| o = Poses::zeros(a.len());
            let t = (0..a.len()).map(|i| (i % 7) as Real / 6.0).collect::<Vec<_>>();
            se3::interpolate(poses_of(a).as_ref(), poses_of(b).as_ref(), &t, o.as_mut(), Par::Seq).unwrap();),
        check!("quat::compose", own, |a, b| o = Quats::zeros(a.len());
            quat::compose(quats_of(a).as_ref(), quats_of(b).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("quat::inverse", own, |a, _| o = Quats::zeros(a.len());
            quat::inverse(quats_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("quat::act", own, |a, _| o = Points::zeros(a.len());
            let p = fixed_points(a.len());
            quat::act(quats_of(a).as_ref(), p.as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("quat::slerp", own, |a, b| o = Quats::zeros(a.len());
            let t = (0..a.len()).map(|i| (i % 5) as Real / 4.0).collect::<Vec<_>>();
            quat::slerp(quats_of(a).as_ref(), quats_of(b).as_ref(), &t, o.as_mut(), Par::Seq).unwrap();),
        check!("trajectory::relative", own_and_next, |a, _| o = Poses::zeros(a.len());
            trajectory::relative(poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
        check!("trajectory::accumulate", suffix, |a, _| o = Poses::zeros(a.len());
            trajectory::accumulate(poses_of(a).as_ref(), o.as_mut(), Par::Seq).unwrap();),
    ]
}

fn close(got: &[Real], want: &[Real], tol: f64) -> bool {
    got.iter()
        .zip(want)
        .all(|(g, w)| ((*g as f64) - (*w as f64)).abs() <= tol * (1.0 + (*w as f64).abs()))
}

#[test]
fn checked_bodies_give_the_same_bits_whichever_lane_a_block_takes() {
    let tol = if Real::EPSILON > 1e-10 { 1e-4 } else { 1e-11 };
    each_level(|level| {
        for &n in &[1usize, 9, AS_IS_BLOCK + 5, 2 * AS_IS_BLOCK + 3] {
            let a = unit_poses(n, n as u64);
            let b = unit_poses(n, 7 + n as u64);
            let mut at = vec![0, n / 2, n - 1];
            at.extend(
                [AS_IS_BLOCK - 1, AS_IS_BLOCK]
                    .into_iter()
                    .filter(|&k| k < n),
            );
            for k in kernels() {
                let clean = (k.run)(&a, &b);
                for &row in &at {
                    let reach = (k.reach)(row, n);
                    for bad in [false, true] {
                        let mut spoiled = a.clone();
                        for c in 3..7 {
                            spoiled[row][c] = if bad { 0.0 } else { 2.0 * a[row][c] };
                        }
                        let got = (k.run)(&spoiled, &b);
                        for i in 0..n {
                            let what = format!(
                                "{level:?} {} n {n}, {} row {row}: output row {i}",
                                k.name,
                                if bad { "zero" } else { "scaled" }
                            );
                            if !reach.contains(&i) {
                                assert_eq!(
                                    got[i].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                                    clean[i].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                                    "{what}"
                                );
                            } else if bad {
                                assert!(got[i].iter().all(|v| v.is_nan()), "{what}: {:?}", got[i]);
                            } else {
                                // A quaternion and its negation are the same rotation: compare
                                // up to the sign where the row holds one.
                                let neg: Vec<Real> = got[i].iter().map(|v| -v).collect();
                                // A scan carries the rounding of the changed row down the chain.
                                let tol = if reach.len() > 2 { 100.0 * tol } else { tol };
                                let same = close(&got[i], &clean[i], tol)
                                    || (got[i].len() == 4 && close(&neg, &clean[i], tol));
                                assert!(same, "{what}: {:?} vs {:?}", got[i], clean[i]);
                            }
                        }
                    }
                }
            }
        }
    });
}
