// Points and poses: transforms, composition, inverse, exp and log (ops 8-13); adjoints,
// one-pose compositions and indexed transforms (ops 17-20).

fn lin_shape(p: [Real; 3]) -> [Real; 3] {
    p.map(|c| fold(c, LIN_BOUND))
}

fn transform_points(v: &[Real], par: Par) {
    if v.len() < 7 {
        return;
    }
    let t = lin_shape([v[0], v[1], v[2]]);
    let qraw = scale_quat([v[3], v[4], v[5], v[6]]);
    let pts = elements(&v[7..], lin_shape);
    let input = soa!(Points, pts, [0, 1, 2]);
    let tv = Vec3::new(t[0], t[1], t[2]);
    // A broadcast pose is a core value: a quaternion that is not a rotation cannot be one.
    let Some(q) = core::UnitQuat::try_from_wxyz(qraw[0], qraw[1], qraw[2], qraw[3]) else {
        assert!(unit(qraw).is_none(), "try_from_wxyz refused the rotation {qraw:?}");
        return;
    };
    let g = core::Se3::new(tv, q);
    let mut fwd = batch::Points::zeros(pts.len());
    let mut inv = batch::Points::zeros(pts.len());
    batch::se3::act_one(g, input.as_ref(), fwd.as_mut(), par).expect("lengths");
    batch::se3::inverse_act_one(g, input.as_ref(), inv.as_mut(), par).expect("lengths");
    let mut inplace = batch::Points::from_view(input.as_ref());
    batch::se3::act_one_in_place(g, inplace.as_mut(), par);
    let Some(u) = unit(qraw).filter(|_| finite(&t)) else {
        return;
    };
    let r = gq64(u);
    let t64 = v64(t);
    for i in 0..pts.len() {
        let p = pts[i];
        if !finite(&p) {
            continue;
        }
        let f = fwd.row(i).expect("row");
        let b = inv.row(i).expect("row");
        assert_finite(&f, "transform", &p);
        assert_finite(&b, "inverse_transform", &p);
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            f.map(Real::to_bits),
            "transform_in_place differs from transform"
        );
        let p64 = v64(p);
        let scale = p64.length() + t64.length() + f64::MIN_POSITIVE;
        let want = r * p64 + t64;
        let e = (v64(f) - want).length();
        assert!(close(e, lin_tol(scale)), "transform({u:?}, {t:?}, {p:?}) = {f:?}, want {want:?}");
        let want = r.conjugate() * (p64 - t64);
        let e = (v64(b) - want).length();
        assert!(
            close(e, lin_tol(scale)),
            "inverse_transform({u:?}, {t:?}, {p:?}) = {b:?}, want {want:?}"
        );
    }
}

/// Pose elements `[tx, ty, tz, qw, qx, qy, qz]` with the quaternion made unit by the harness
/// (the kernels take unit quaternions); `false` where that was impossible.
fn pose_shape(e: [Real; 7]) -> ([Real; 7], bool) {
    let t = lin_shape([e[0], e[1], e[2]]);
    match unit([e[3], e[4], e[5], e[6]]) {
        Some(u) if finite(&t) => ([t[0], t[1], t[2], u.w, u.x, u.y, u.z], true),
        _ => (e, false),
    }
}

fn se3(p: [Real; 7]) -> core::Se3 {
    core::Se3::try_from_array(p).expect("a valid pose")
}

/// Checks a pose `got` against the scalar `want`: translation within `32 ε · scale`, rotation
/// within the tolerance, unit quaternion.
fn check_pose(got: [Real; 7], want: core::Se3, scale: f64, what: &str) {
    assert_finite(&got, what, &[]);
    let gq = q64([got[3], got[4], got[5], got[6]]);
    assert_unit(gq, what);
    let e = qdist(gq, gq64(want.quaternion()));
    assert!(close(e, TOL), "{what}: rotation {got:?} vs scalar {want:?}: {e:e}");
    let et = (v64([got[0], got[1], got[2]]) - gv64(want.translation())).length();
    assert!(
        close(et, lin_tol(scale)),
        "{what}: translation {got:?} vs scalar {want:?}: {et:e} (scale {scale:e})"
    );
}

fn tlen(p: &[Real; 7]) -> f64 {
    v64([p[0], p[1], p[2]]).length()
}

fn transform_by_poses(v: &[Real], par: Par) {
    let el = elements::<10>(v, |e| e);
    let poses: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape([e[0], e[1], e[2], e[3], e[4], e[5], e[6]]))
        .collect();
    let pts: Vec<[Real; 3]> = el.iter().map(|e| lin_shape([e[7], e[8], e[9]])).collect();
    let pr: Vec<[Real; 7]> = poses.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let input = soa!(Points, pts, [0, 1, 2]);
    let mut fwd = batch::Points::zeros(pts.len());
    let mut inv = batch::Points::zeros(pts.len());
    batch::se3::act(ps.as_ref(), input.as_ref(), fwd.as_mut(), par)
        .expect("lengths");
    batch::se3::inverse_act(ps.as_ref(), input.as_ref(), inv.as_mut(), par)
        .expect("lengths");
    for i in 0..pts.len() {
        let ((pose, ok), p) = (poses[i], pts[i]);
        if !ok || !finite(&p) {
            continue;
        }
        let g = se3(pose);
        let f = fwd.row(i).expect("row");
        let b = inv.row(i).expect("row");
        assert_finite(&f, "transform_by_poses", &p);
        assert_finite(&b, "inverse_transform_by_poses", &p);
        let scale = v64(p).length() + tlen(&pose) + f64::MIN_POSITIVE;
        let want = gv64(g.act(Vec3::new(p[0], p[1], p[2])));
        let e = (v64(f) - want).length();
        assert!(close(e, lin_tol(scale)), "transform_by_poses({pose:?}, {p:?}) = {f:?}, scalar {want:?}");
        let want = gv64(g.inverse().act(Vec3::new(p[0], p[1], p[2])));
        let e = (v64(b) - want).length();
        assert!(
            close(e, lin_tol(scale)),
            "inverse_transform_by_poses({pose:?}, {p:?}) = {b:?}, scalar {want:?}"
        );
    }
}

fn compose_poses(v: &[Real], par: Par) {
    let el = elements::<14>(v, |e| e);
    let a: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[..7].try_into().expect("7")))
        .collect();
    let b: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[7..].try_into().expect("7")))
        .collect();
    let ar: Vec<[Real; 7]> = a.iter().map(|p| p.0).collect();
    let br: Vec<[Real; 7]> = b.iter().map(|p| p.0).collect();
    let pa = soa!(Poses, ar, [0, 1, 2, 3, 4, 5, 6]);
    let pb = soa!(Poses, br, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Poses::zeros(ar.len());
    batch::se3::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), par).expect("lengths");
    let mut minus = batch::Poses::zeros(ar.len());
    batch::se3::ominus(pb.as_ref(), pa.as_ref(), minus.as_mut(), par).expect("lengths");
    for i in 0..ar.len() {
        if !(a[i].1 && b[i].1) {
            continue;
        }
        let (ga, gb) = (se3(ar[i]), se3(br[i]));
        let scale = tlen(&ar[i]) + tlen(&br[i]) + f64::MIN_POSITIVE;
        check_pose(out.row(i).expect("row"), ga.compose(gb), scale, "compose");
        check_pose(minus.row(i).expect("row"), gb.ominus(ga), scale, "ominus");
    }
}

fn inverse_poses(v: &[Real], par: Par) {
    let el: Vec<([Real; 7], bool)> = elements::<7>(v, |e| e).into_iter().map(pose_shape).collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Poses::zeros(pr.len());
    batch::se3::inverse(ps.as_ref(), out.as_mut(), par).expect("lengths");
    let mut inplace = batch::Poses::from_view(ps.as_ref());
    batch::se3::inverse_in_place(inplace.as_mut(), par);
    for i in 0..pr.len() {
        if !el[i].1 {
            continue;
        }
        let got = out.row(i).expect("row");
        let scale = tlen(&pr[i]) + f64::MIN_POSITIVE;
        check_pose(got, se3(pr[i]).inverse(), scale, "inverse");
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "inverse_in_place differs from inverse"
        );
    }
}

fn exp_poses(v: &[Real], par: Par) {
    let tw: Vec<[Real; 6]> = elements::<6>(v, |e| {
        let l = lin_shape([e[0], e[1], e[2]]);
        let r = rotvec_shape([e[3], e[4], e[5]]);
        [l[0], l[1], l[2], r[0], r[1], r[2]]
    });
    let ts = soa!(Twists, tw, [0, 1, 2, 3, 4, 5]);
    let mut out = batch::Poses::zeros(tw.len());
    batch::se3::exp(ts.as_ref(), out.as_mut(), par).expect("lengths");
    for (i, z) in tw.iter().enumerate() {
        if !finite(z) {
            continue;
        }
        let got = out.row(i).expect("row");
        let want = core::Se3::exp(core::Twist::from_array(*z));
        let theta = v64([z[3], z[4], z[5]]).length();
        let vlen = v64([z[0], z[1], z[2]]).length();
        // The rotation error of the inputs themselves (θ·ε) moves the translation by θ·ε·|v|.
        assert_finite(&got, "exp", z);
        let gq = q64([got[3], got[4], got[5], got[6]]);
        assert_unit(gq, "exp");
        let e = (gq - gq64(want.quaternion())).length();
        assert!(close(e, TOL * (1.0 + theta)), "exp({z:?}) = {got:?}, scalar {want:?}: {e:e}");
        let et = (v64([got[0], got[1], got[2]]) - gv64(want.translation())).length();
        assert!(
            close(et, lin_tol((1.0 + TOL / EPS) * (1.0 + theta) * vlen)),
            "exp({z:?}) = {got:?}, scalar {want:?}: translation {et:e}"
        );
    }
}

fn log_poses(v: &[Real], par: Par) {
    let el: Vec<([Real; 7], bool)> = elements::<7>(v, |e| e).into_iter().map(pose_shape).collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Twists::zeros(pr.len());
    batch::se3::log(ps.as_ref(), out.as_mut(), par).expect("lengths");
    for i in 0..pr.len() {
        if !el[i].1 {
            continue;
        }
        let z = out.row(i).expect("row");
        let p = pr[i];
        assert_finite(&z, "log", &p);
        let g = se3(p);
        let s = g.log();
        let w = Vec3::new(z[3], z[4], z[5]);
        check_log([z[3], z[4], z[5]], gq64(g.quaternion()), s.w, "log (rotation)", &p);
        let scale = tlen(&p) + f64::MIN_POSITIVE;
        // exp(log g) = g (this holds at θ = π too, whichever of ±ω came back).
        let back = core::Se3::exp(core::Twist::new(Vec3::new(z[0], z[1], z[2]), w));
        check_pose(
            [
                back.translation().x,
                back.translation().y,
                back.translation().z,
                back.quaternion().w,
                back.quaternion().x,
                back.quaternion().y,
                back.quaternion().z,
            ],
            g,
            scale,
            "exp(log)",
        );
        if gv64(s.w).length() < 3.0 {
            let ev = (v64([z[0], z[1], z[2]]) - gv64(s.v)).length();
            assert!(
                close(ev, lin_tol(4.0 * (1.0 + TOL / EPS) * scale)),
                "log({p:?}) = {z:?}, scalar {s:?}: v off by {ev:e}"
            );
        }
    }
}

// ------------------------------------------------------------------------------- adjoints

fn twist_shape(e: [Real; 6]) -> [Real; 6] {
    e.map(|c| fold(c, LIN_BOUND))
}

/// Checks `Ad_g ζ` against the scalar.
fn check_adjoint(got: [Real; 6], pose: [Real; 7], z: [Real; 6], what: &str) {
    assert_finite(&got, what, &z);
    let s = se3(pose).adjoint_act(core::Twist::from_array(z)).to_array();
    let wl = vlen(&[z[3], z[4], z[5]]);
    let scale = vlen(&[z[0], z[1], z[2]]) + tlen(&pose) * wl + f64::MIN_POSITIVE;
    let el = v64([got[0], got[1], got[2]]) - v64([s[0], s[1], s[2]]);
    let ea = v64([got[3], got[4], got[5]]) - v64([s[3], s[4], s[5]]);
    assert!(
        close(ea.length(), (TOL + 32.0 * EPS) * wl + ABS_FLOOR),
        "{what}({pose:?}, {z:?}) = {got:?}, scalar {s:?}"
    );
    // R ω at subnormal magnitudes carries an absolute error of a few of the smallest
    // subnormals, which p × R ω multiplies by |p|.
    assert!(
        close(el.length(), TOL * scale + lin_tol(scale) + tlen(&pose) * ABS_FLOOR),
        "{what}({pose:?}, {z:?}) = {got:?}, scalar {s:?}: {:e}",
        el.length()
    );
}

fn adjoint_act(v: &[Real], par: Par) {
    let el = elements::<13>(v, |e| e);
    let poses: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[..7].try_into().expect("7")))
        .collect();
    let tw: Vec<[Real; 6]> = el
        .iter()
        .map(|e| twist_shape(e[7..].try_into().expect("6")))
        .collect();
    let pr: Vec<[Real; 7]> = poses.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let ts = soa!(Twists, tw, [0, 1, 2, 3, 4, 5]);
    let mut out = batch::Twists::zeros(tw.len());
    batch::se3::adjoint_act(ps.as_ref(), ts.as_ref(), out.as_mut(), par).expect("lengths");
    for i in 0..tw.len() {
        if poses[i].1 && finite(&tw[i]) {
            check_adjoint(out.row(i).expect("row"), pr[i], tw[i], "adjoint_act");
        }
    }
}

fn adjoint_act_one(v: &[Real], par: Par) {
    let Some((g, ok)) = one_pose(v) else { return };
    let tw: Vec<[Real; 6]> = elements::<6>(&v[7..], twist_shape);
    let ts = soa!(Twists, tw, [0, 1, 2, 3, 4, 5]);
    let mut out = batch::Twists::zeros(tw.len());
    batch::se3::adjoint_act_one(glam_pose(g), ts.as_ref(), out.as_mut(), par)
        .expect("lengths");
    let mut inplace = batch::Twists::from_view(ts.as_ref());
    batch::se3::adjoint_act_one_in_place(glam_pose(g), inplace.as_mut(), par);
    if !ok {
        return;
    }
    for i in 0..tw.len() {
        if !finite(&tw[i]) {
            continue;
        }
        let got = out.row(i).expect("row");
        check_adjoint(got, g, tw[i], "adjoint_act_one");
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "adjoint_act_one_in_place differs from adjoint_act_one"
        );
    }
}

fn compose_one(v: &[Real], par: Par) {
    let Some((g, ok)) = one_pose(v) else { return };
    let el: Vec<([Real; 7], bool)> = elements::<7>(&v[7..], |e| e)
        .into_iter()
        .map(pose_shape)
        .collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let n = pr.len();
    let (mut left, mut right) = (batch::Poses::zeros(n), batch::Poses::zeros(n));
    batch::se3::compose_one_left(glam_pose(g), ps.as_ref(), left.as_mut(), par)
        .expect("lengths");
    batch::se3::compose_one_right(ps.as_ref(), glam_pose(g), right.as_mut(), par)
        .expect("lengths");
    let mut il = batch::Poses::from_view(ps.as_ref());
    batch::se3::compose_one_left_in_place(glam_pose(g), il.as_mut(), par);
    let mut ir = batch::Poses::from_view(ps.as_ref());
    batch::se3::compose_one_right_in_place(ir.as_mut(), glam_pose(g), par);
    if !ok {
        return;
    }
    let gg = se3(g);
    for i in 0..n {
        if !el[i].1 {
            continue;
        }
        let b = se3(pr[i]);
        let scale = tlen(&g) + tlen(&pr[i]) + f64::MIN_POSITIVE;
        let l = left.row(i).expect("row");
        let r = right.row(i).expect("row");
        check_pose(l, gg.compose(b), scale, "compose_one_left");
        check_pose(r, b.compose(gg), scale, "compose_one_right");
        assert_eq!(
            il.row(i).expect("row").map(Real::to_bits),
            l.map(Real::to_bits),
            "compose_one_left_in_place differs"
        );
        assert_eq!(
            ir.row(i).expect("row").map(Real::to_bits),
            r.map(Real::to_bits),
            "compose_one_right_in_place differs"
        );
    }
}

// ------------------------------------------------------------------------------- indexed points

fn transform_indexed(v: &[Real], par: Par) {
    // Header: the table size (1..=8) from the bits of v[0]; then the table; then elements of
    // [x, y, z, index-float] whose index is the float's bits modulo (size + 1), so some are out
    // of range.
    let Some(h) = v.first() else { return };
    let m = (bits(*h) % 8) as usize + 1;
    if v.len() < 1 + 7 * m {
        return;
    }
    let table: Vec<([Real; 7], bool)> = elements::<7>(&v[1..1 + 7 * m], |e| e)
        .into_iter()
        .map(pose_shape)
        .collect();
    let tr: Vec<[Real; 7]> = table.iter().map(|p| p.0).collect();
    let ts = soa!(Poses, tr, [0, 1, 2, 3, 4, 5, 6]);
    let el = elements::<4>(&v[1 + 7 * m..], |e| e);
    let pts: Vec<[Real; 3]> = el.iter().map(|e| lin_shape([e[0], e[1], e[2]])).collect();
    let idx: Vec<u32> = el
        .iter()
        .map(|e| (bits(e[3]) % (m as u64 + 1)) as u32)
        .collect();
    let input = soa!(Points, pts, [0, 1, 2]);
    let n = pts.len();
    let sentinel = 7.0 as Real;
    let fill = vec![sentinel; n];
    let mut fwd = batch::Points::from_slices(&fill, &fill, &fill).expect("lengths");
    let mut inv = batch::Points::zeros(n);
    let rf = batch::se3::act_indexed(ts.as_ref(), &idx, input.as_ref(), fwd.as_mut(), par);
    let ri = batch::se3::inverse_act_indexed(
        ts.as_ref(),
        &idx,
        input.as_ref(),
        inv.as_mut(),
        par,
    );
    match idx.iter().position(|&k| k as usize >= m) {
        Some(row) => {
            let want = IndexedError::IndexOutOfRange {
                row,
                index: idx[row] as usize,
                table_len: m,
            };
            assert_eq!(rf, Err(want), "transform_indexed error");
            assert_eq!(ri, Err(want), "inverse_transform_indexed error");
            for i in 0..n {
                assert_eq!(
                    fwd.row(i).expect("row"),
                    [sentinel; 3],
                    "transform_indexed wrote on error"
                );
            }
        }
        None => {
            assert_eq!(rf, Ok(()), "transform_indexed");
            assert_eq!(ri, Ok(()), "inverse_transform_indexed");
            for i in 0..n {
                let (pose, ok) = table[idx[i] as usize];
                let p = pts[i];
                if !ok || !finite(&p) {
                    continue;
                }
                let g = se3(pose);
                let scale = vlen(&p) + tlen(&pose) + f64::MIN_POSITIVE;
                let f = fwd.row(i).expect("row");
                let b = inv.row(i).expect("row");
                assert_finite(&f, "transform_indexed", &p);
                assert_finite(&b, "inverse_transform_indexed", &p);
                let want = gv64(g.act(Vec3::new(p[0], p[1], p[2])));
                assert!(
                    close((v64(f) - want).length(), lin_tol(scale)),
                    "transform_indexed({pose:?}, {p:?}) = {f:?}, scalar {want:?}"
                );
                let want = gv64(g.inverse().act(Vec3::new(p[0], p[1], p[2])));
                assert!(
                    close((v64(b) - want).length(), lin_tol(scale)),
                    "inverse_transform_indexed({pose:?}, {p:?}) = {b:?}, scalar {want:?}"
                );
            }
        }
    }
    let wrong = vec![0u32; n + 1];
    let r = batch::se3::act_indexed(ts.as_ref(), &wrong, input.as_ref(), fwd.as_mut(), par);
    assert!(r.is_err(), "transform_indexed took an index of the wrong length");
}
