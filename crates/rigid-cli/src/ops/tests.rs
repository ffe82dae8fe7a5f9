//! The views the commands build from a role's slices, and the operations' failures: a wrong
//! component count or length is an error, never a panic; rejected rows come out NaN.

use rigid_batch::LengthMismatch;

use super::{Input, Invalid, OpError, Rot, f32, f64};

#[test]
fn views_refuse_a_wrong_component_count() {
    let a = [1.0, 2.0];
    let three: [&[f64]; 3] = [&a, &a, &a];
    let e = f64::quats(&three).err();
    assert_eq!(
        e,
        Some(LengthMismatch {
            slice: "components",
            len: 3,
            expected: 4
        })
    );
    assert!(f64::poses(&three).is_err());
    assert!(f64::mats(&three).is_err());
    assert!(f64::twists(&three).is_err());
    assert!(f64::RotIn::new(Rot::Quat, &three).is_err());
    assert!(f64::PoseOrQuat::new(true, &three).is_err());
    let b = [1.0f32];
    let four: [&[f32]; 4] = [&b, &b, &b, &b];
    assert!(f32::points(&four).is_err());
    assert!(f32::rotvecs(&four).is_err());
    assert!(f32::euler(&four).is_err());
    assert!(f32::Se3In::new(false, &four).is_err());
}

#[test]
fn views_refuse_components_of_different_lengths() {
    let (long, short) = ([0.0; 3], [0.0; 2]);
    let c: [&[f64]; 7] = [&long, &long, &long, &long, &long, &long, &short];
    assert_eq!(
        f64::poses(&c).err(),
        Some(LengthMismatch {
            slice: "qz",
            len: 2,
            expected: 3
        })
    );
    let e: [&[f32]; 3] = [&[0.0; 3], &[0.0; 3], &[0.0; 1]];
    assert_eq!(
        f32::euler(&e).err(),
        Some(LengthMismatch {
            slice: "yaw",
            len: 1,
            expected: 3
        })
    );
    assert!(f32::RotIn::new(Rot::Euler, &e).is_err());
}

#[test]
fn integrate_refuses_steps_of_another_length() {
    let w = [0.1, 0.2];
    let pts = f64::points(&[&w, &w, &w]).expect("equal lengths");
    let r = f64::integrate(pts, &[0.5], false, [1.0, 0.0, 0.0, 0.0], Invalid::Error);
    assert!(matches!(
        r,
        Err(OpError::Length(LengthMismatch { slice: "dt", .. }))
    ));
}

#[test]
fn integrate_names_the_input_of_a_bad_row() {
    let (w, nan) = ([0.1, 0.2], [0.1, f64::NAN]);
    let pts = f64::points(&[&w, &nan, &w]).expect("equal lengths");
    let r = f64::integrate(
        pts,
        &[0.5, 0.5],
        false,
        [1.0, 0.0, 0.0, 0.0],
        Invalid::Error,
    );
    assert!(matches!(r, Err(OpError::Row(Input::First, ref e)) if e.row == 1));
    let pts = f64::points(&[&w, &w, &w]).expect("equal lengths");
    let r = f64::integrate(
        pts,
        &[0.5, -1.0],
        false,
        [1.0, 0.0, 0.0, 0.0],
        Invalid::Error,
    );
    assert!(matches!(r, Err(OpError::Row(Input::Second, ref e)) if e.row == 1));
}

/// Matrices identity, non-finite, det −1, and far from orthogonal (projected).
fn matrices() -> [Vec<f64>; 9] {
    let rows: [[f64; 9]; 4] = [
        [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        [f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        [1.1, 0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0],
    ];
    core::array::from_fn(|k| rows.iter().map(|r| r[k]).collect())
}

#[test]
fn convert_matrices_rejects_bad_rows_or_makes_them_nan() {
    let m = matrices();
    let c: Vec<&[f64]> = m.iter().map(Vec::as_slice).collect();
    let from = f64::RotIn::new(Rot::Matrix, &c).expect("nine components");
    match f64::convert_rot(from, Rot::Quat, Invalid::Error) {
        Err(OpError::Row(Input::First, e)) => {
            assert_eq!(e.row, 1);
            assert_eq!(e.what, "non-finite rotation matrix");
        }
        other => panic!("expected the error of row 1, got {other:?}"),
    }
    let (q, lock) = f64::convert_rot(from, Rot::Quat, Invalid::Nan).expect("rows rejected");
    assert!(lock.is_none());
    let row = |i: usize| [q[0][i], q[1][i], q[2][i], q[3][i]];
    assert_eq!(row(0), [1.0, 0.0, 0.0, 0.0]);
    assert!(row(1).iter().all(|v| v.is_nan()), "{:?}", row(1));
    assert!(row(2).iter().all(|v| v.is_nan()), "{:?}", row(2));
    // diag(1.1, 0.9, 1) is projected to its nearest rotation, the identity.
    assert!((row(3)[0] - 1.0).abs() < 1e-12, "{:?}", row(3));
}

#[test]
fn convert_rotation_vectors_makes_non_finite_rows_nan_without_a_copy() {
    let x = [0.0f32, f32::INFINITY, 0.5];
    let z = [0.0f32; 3];
    let from = f32::RotIn::new(Rot::RotVec, &[&x, &z, &z]).expect("three components");
    let (q, _) = f32::convert_rot(from, Rot::Quat, Invalid::Nan).expect("row rejected");
    assert_eq!([q[0][0], q[1][0], q[2][0], q[3][0]], [1.0, 0.0, 0.0, 0.0]);
    assert!((0..4).all(|k| q[k][1].is_nan()));
    let h = 0.25f32;
    assert!((q[0][2] - h.cos()).abs() < 1e-6 && (q[1][2] - h.sin()).abs() < 1e-6);
    let (e, lock) = f32::convert_rot(from, Rot::Euler, Invalid::Nan).expect("row rejected");
    assert!((0..3).all(|k| e[k][1].is_nan()));
    assert_eq!(lock, Some(vec![false; 3]));
}

#[test]
fn compose_names_the_input_of_a_bad_row() {
    let one = [1.0];
    let zero = [0.0];
    let bad = [0.0];
    let a = f64::PoseOrQuat::new(false, &[&one, &zero, &zero, &zero]).expect("four");
    let b = f64::PoseOrQuat::new(false, &[&bad, &zero, &zero, &zero]).expect("four");
    match f64::compose(a, b, Invalid::Error) {
        Err(OpError::Row(Input::Second, e)) => assert_eq!(e.what, "quaternion of zero norm"),
        other => panic!("expected B's row 0, got {other:?}"),
    }
    let q = f64::compose(a, b, Invalid::Nan).expect("row rejected");
    assert_eq!(q.len(), 4);
    assert!(q.iter().all(|c| c[0].is_nan()));
}
