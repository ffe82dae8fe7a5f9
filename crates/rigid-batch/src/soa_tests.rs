//! Tests of the SoA containers (`soa.rs`), shared by both widths.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths

use super::*;

#[test]
fn lengths_are_checked_and_named() {
    let a = [1.0 as Real; 10];
    let b = [1.0 as Real; 9];
    let e = QuatsRef::new(&a, &a, &b, &a).unwrap_err();
    assert_eq!(e.to_string(), "slice `y` has 9 elements, expected 10");
    let e = PosesRef::new(&a, &a, &a, &a, &a, &b, &a).unwrap_err();
    assert_eq!(e.to_string(), "slice `qy` has 9 elements, expected 10");
    assert!(Points::from_vecs(vec![0.0; 3], vec![0.0; 3], vec![0.0; 4]).is_err());
    assert_eq!(PointsRef::new(&a, &a, &a).unwrap().len(), 10);
}

#[test]
fn owned_roundtrips_and_aligns() {
    let v: Vec<Vec3> = (0..100)
        .map(|i| Vec3::new(i as Real, 2.0, -(i as Real)))
        .collect();
    let p = Points::from_glam(&v);
    assert_eq!(p.to_glam(), v);
    assert_eq!(p.get(7), Some(v[7]));
    assert_eq!(p.get(100), None);
    assert_eq!(p.x().as_ptr() as usize % crate::aligned::ALIGN, 0);
    let m = Mat3::from_cols_array(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    let ms = Mats::from_glam(&[m]);
    assert_eq!(ms.r01()[0], m.y_axis.x);
    assert_eq!(ms.get(0), Some(m));
    let q = GlamQuat::from_xyzw(0.1, 0.2, 0.3, 0.9);
    assert_eq!(Quats::from_glam(&[q]).get(0), Some(q));
}
#[test]
fn from_vecs_adopts_without_copying() {
    let (x, y, z): (Vec<Real>, Vec<Real>, Vec<Real>) = (
        (0..50).map(|i| i as Real).collect(),
        vec![2.0; 50],
        vec![3.0; 50],
    );
    let ptrs = [x.as_ptr(), y.as_ptr(), z.as_ptr()];
    let p = Points::from_vecs(x, y, z).unwrap();
    assert_eq!(
        [p.x().as_ptr(), p.y().as_ptr(), p.z().as_ptr()],
        ptrs,
        "no copy"
    );
    assert_eq!(p.get(7), Some(Vec3::new(7.0, 2.0, 3.0)));
    let c = p.clone();
    assert_eq!(
        c.x().as_ptr() as usize % crate::aligned::ALIGN,
        0,
        "a clone is aligned"
    );
    assert_eq!(c.to_glam(), p.to_glam());
    let [x, y, z] = p.into_vecs();
    assert_eq!(
        [x.as_ptr(), y.as_ptr(), z.as_ptr()],
        ptrs,
        "given back without a copy"
    );
    let e = Quats::from_vecs(vec![1.0; 4], vec![0.0; 4], vec![0.0; 4], vec![0.0; 3]).unwrap_err();
    assert_eq!(e.to_string(), "slice `z` has 3 elements, expected 4");
    assert_eq!(Angles::zeros(3).into_vecs(), [vec![0.0; 3]]);
}

/// `x y z intensity` records and other layouts, the last record whole or cut after `z`.
#[test]
fn interleaved_roundtrips() {
    for n in [0usize, 1, 2, 7, 16, 17, 1023, 40_003] {
        for (stride, offset) in [(3, 0), (4, 0), (4, 1), (8, 5), (10, 3), (20, 1)] {
            for cut in [false, true] {
                let mut len = n * stride;
                if cut && n > 0 {
                    len -= stride - offset - 3;
                }
                let buf: Vec<Real> = (0..len).map(|i| i as Real * 0.5 - 7.0).collect();
                let p = Points::from_interleaved(&buf, stride, offset).unwrap();
                assert_eq!(p.len(), n);
                if n > 0 {
                    assert_eq!(p.x().as_ptr() as usize % crate::aligned::ALIGN, 0);
                }
                for i in 0..n {
                    let b = i * stride + offset;
                    assert_eq!(p.row(i), Some([buf[b], buf[b + 1], buf[b + 2]]));
                }
                // Back into a buffer of other values: only the points change.
                let mut back: Vec<Real> = vec![-1000.0; len];
                p.write_interleaved(&mut back, stride, offset).unwrap();
                for i in 0..len {
                    let k = i % stride;
                    let used = k >= offset && k < offset + 3;
                    assert_eq!(back[i], if used { buf[i] } else { -1000.0 }, "value {i}");
                }
                let full = p.to_interleaved(stride, offset).unwrap();
                assert_eq!(full.len(), n * stride);
                assert_eq!(
                    &full[..len],
                    &back
                        .iter()
                        .map(|v| if *v == -1000.0 { 0.0 } else { *v })
                        .collect::<Vec<_>>()[..]
                );
            }
        }
    }
    // Seven components (poses) at offset 1 of records of 9.
    let buf: Vec<Real> = (0..9 * 5).map(|i| i as Real).collect();
    let q = Poses::from_interleaved(&buf, 9, 1).unwrap();
    assert_eq!(q.row(2), Some([19.0, 20.0, 21.0, 22.0, 23.0, 24.0, 25.0]));
    assert_eq!(q.to_interleaved(9, 1).unwrap()[10..17], buf[10..17]);
}

#[test]
fn interleaved_layout_errors_name_the_offender() {
    let buf = vec![1.0 as Real; 10];
    let e = Points::from_interleaved(&buf, 2, 0).unwrap_err();
    assert_eq!(e.to_string(), "slice `stride` has 2 elements, expected 3");
    assert_eq!(
        Points::from_interleaved(&buf, 0, 0).unwrap_err().slice,
        "stride"
    );
    assert_eq!(
        Points::from_interleaved(&buf, 4, 2).unwrap_err().slice,
        "stride"
    );
    assert_eq!(
        Points::from_interleaved(&buf, 4, usize::MAX)
            .unwrap_err()
            .slice,
        "stride"
    );
    let e = Points::from_interleaved(&buf, 4, 0).unwrap_err();
    assert_eq!(e.to_string(), "slice `buf` has 10 elements, expected 11");
    let p = Points::zeros(3);
    let mut short = vec![5.0 as Real; 8];
    let e = p.write_interleaved(&mut short, 4, 0).unwrap_err();
    assert_eq!(e.to_string(), "slice `buf` has 8 elements, expected 12");
    let mut long = vec![5.0 as Real; 16];
    assert_eq!(
        p.write_interleaved(&mut long, 4, 0).unwrap_err().slice,
        "buf"
    );
    assert!(
        short.iter().chain(&long).all(|v| *v == 5.0),
        "nothing written"
    );
    assert_eq!(p.to_interleaved(3, 1).unwrap_err().slice, "stride");
    assert_eq!(
        p.to_interleaved(usize::MAX / 2, 0).unwrap_err().slice,
        "stride"
    );
    assert_eq!(p.as_ref().to_interleaved(3, 0).unwrap(), vec![0.0; 9]);
}

#[test]
fn from_glam_matches_the_elements() {
    for n in [0usize, 1, 5, 16, 17, 1000] {
        let v: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as Real, -(i as Real), 0.25 * i as Real))
            .collect();
        let p = Points::from_glam(&v);
        let r = RotVecs::from_glam(&v);
        let q: Vec<GlamQuat> = v
            .iter()
            .map(|a| GlamQuat::from_xyzw(a.x, a.y, a.z, 9.0))
            .collect();
        let qs = Quats::from_glam(&q);
        let m: Vec<Mat3> = v
            .iter()
            .map(|a| Mat3::from_cols(*a, *a * 2.0, *a * 3.0 + Vec3::X))
            .collect();
        let ms = Mats::from_glam(&m);
        let poses: Vec<Se3> = (0..n)
            .map(|i| {
                Se3::new(
                    v[i],
                    UnitQuat::from_wxyz_unchecked(0.5, -0.5, 0.5, i as Real),
                )
            })
            .collect();
        let ps = Poses::from_glam(&poses);
        assert_eq!(p.to_glam(), v);
        for i in 0..n {
            assert_eq!(p.row(i), Some([v[i].x, v[i].y, v[i].z]));
            assert_eq!(r.get(i), Some(v[i]));
            assert_eq!(qs.row(i), Some([9.0, v[i].x, v[i].y, v[i].z]));
            let c = m[i].to_cols_array_2d();
            assert_eq!(ms.row(i), Some(core::array::from_fn(|k| c[k % 3][k / 3])));
            assert_eq!(ms.get(i), Some(m[i]));
            let g = ps.get(i).unwrap();
            assert_eq!(g.translation(), poses[i].translation());
            assert_eq!(g.rotation().to_wxyz(), [0.5, -0.5, 0.5, i as Real]);
            assert_eq!(ps.row(i).unwrap()[3..], [0.5, -0.5, 0.5, i as Real]);
        }
        assert_eq!(ps.get(n).map(|g| g.translation()), None);
    }
}
