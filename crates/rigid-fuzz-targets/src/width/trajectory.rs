// Trajectories: relative steps and running products, integration, slerp, pose
// interpolation, sampling and de-skewing (ops 25-29).

fn f64_pose(p: [Real; 7]) -> rigid_core::f64::Se3 {
    let a = p.map(|x| x as f64);
    let q = DQuat::from_xyzw(a[4], a[5], a[6], a[3]).normalize();
    rigid_core::f64::Se3::try_from_parts(DVec3::new(a[0], a[1], a[2]), q).expect("unit")
}

fn relative_accumulate(v: &[Real], par: Par) {
    let el: Vec<([Real; 7], bool)> = elements::<7>(v, |e| e)
        .into_iter()
        .map(pose_shape)
        .collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let n = pr.len();
    let mut rel = batch::Poses::zeros(n);
    batch::trajectory::relative(ps.as_ref(), rel.as_mut(), par).expect("lengths");
    let mut acc = batch::Poses::zeros(n);
    batch::trajectory::accumulate(ps.as_ref(), acc.as_mut(), par).expect("lengths");
    let mut acc_in = batch::Poses::from_view(ps.as_ref());
    batch::trajectory::accumulate_in_place(acc_in.as_mut(), par);
    for i in 0..n {
        assert_eq!(
            acc_in.row(i).expect("row").map(Real::to_bits),
            acc.row(i).expect("row").map(Real::to_bits),
            "accumulate_in_place differs from accumulate"
        );
    }
    // relative: element-wise against the scalar ⊖.
    for i in 0..n {
        if !(el[i].1 && (i == 0 || el[i - 1].1)) {
            continue;
        }
        let got = rel.row(i).expect("row");
        if i == 0 {
            check_pose(got, se3(pr[0]), tlen(&pr[0]) + f64::MIN_POSITIVE, "relative[0]");
        } else {
            let scale = tlen(&pr[i]) + tlen(&pr[i - 1]) + f64::MIN_POSITIVE;
            check_pose(got, se3(pr[i]).ominus(se3(pr[i - 1])), scale, "relative");
        }
    }
    // accumulate: against the sequential fold in f64, while every input so far is valid; the
    // bound grows with the number of products and the translations summed.
    let mut c = rigid_core::f64::Se3::default();
    let mut tsum = 0.0;
    for i in 0..n {
        if !el[i].1 {
            break;
        }
        c = c.compose(f64_pose(pr[i]));
        tsum += tlen(&pr[i]);
        let got = acc.row(i).expect("row");
        assert_finite(&got, "accumulate", &pr[i]);
        let gq = q64([got[3], got[4], got[5], got[6]]);
        assert_unit(gq, "accumulate");
        let k = (i + 1) as f64;
        let rtol = 4.0 * TOL * k;
        let e = qdist(gq, c.quaternion());
        assert!(
            close(e, rtol),
            "accumulate[{i}]: rotation {got:?} vs fold {c:?}: {e:e}"
        );
        let et = (v64([got[0], got[1], got[2]]) - c.translation()).length();
        assert!(
            close(et, 2.0 * rtol * tsum + k * lin_tol(tsum)),
            "accumulate[{i}]: translation {got:?} vs fold {c:?}: {et:e}"
        );
    }
}

fn integrate(v: &[Real], par: Par) {
    // Header v[0]: bit 0 the frame (body), bit 1 an initial orientation follows (v[1..5]).
    let Some(h) = v.first() else { return };
    let body = bits(*h) & 1 == 1;
    let has_q0 = bits(*h) & 2 == 2 && v.len() >= 5;
    let q0 = if has_q0 {
        unit([v[1], v[2], v[3], v[4]])
    } else {
        None
    };
    let rest = if has_q0 { &v[5..] } else { &v[1..] };
    let el = elements::<4>(rest, |e| {
        let w = rotvec_shape([e[0], e[1], e[2]]);
        [w[0], w[1], w[2], fold(e[3], 1.0)]
    });
    let om: Vec<[Real; 3]> = el.iter().map(|e| [e[0], e[1], e[2]]).collect();
    let dt: Vec<Real> = el.iter().map(|e| e[3]).collect();
    let os = soa!(Points, om, [0, 1, 2]);
    let n = el.len();
    let frame = if body {
        batch::trajectory::Frame::Body
    } else {
        batch::trajectory::Frame::World
    };
    let mut out = batch::Quats::zeros(n);
    // A broadcast rotation is a core value (`unit` normalised it).
    let q0u = q0.map(core::UnitQuat::from_glam_unchecked);
    batch::trajectory::integrate_angular_velocity(os.as_ref(), &dt, frame, q0u, out.as_mut(), par)
        .expect("lengths");
    if n > 0 {
        let short = batch::trajectory::integrate_angular_velocity(
            os.as_ref(),
            &dt[1..],
            frame,
            q0u,
            out.as_mut(),
            par,
        );
        assert!(short.is_err(), "integrate_angular_velocity took a short dt");
    }
    if has_q0 && q0.is_none() {
        return;
    }
    let mut q = rigid_core::f64::UnitQuat::try_from_glam(q0.map_or(DQuat::IDENTITY, gq64)).unwrap();
    let mut bound = 0.0;
    for i in 0..n {
        let e = el[i];
        if !finite(&e) {
            break;
        }
        let w = DVec3::new(e[0] as f64, e[1] as f64, e[2] as f64);
        let d = e[3] as f64;
        // The step's rotation vector ω·dt is rounded in the width: ε·|ω dt| more.
        let step = (w * d).length();
        q = if body {
            q.integrate_body(w, d)
        } else {
            q.integrate_world(w, d)
        };
        bound += TOL * (1.0 + step) + 4.0 * EPS * step;
        let got = out.row(i).expect("row");
        assert_finite(&got, "integrate_angular_velocity", &e);
        assert_unit(q64(got), "integrate_angular_velocity");
        let err = qdist(q64(got), q.as_glam());
        assert!(
            close(err, 2.0 * bound),
            "integrate_angular_velocity[{i}] ({}) = {got:?}, fold {q:?}: {err:e} > {bound:e}",
            if body { "body" } else { "world" }
        );
    }
}

fn slerp(v: &[Real], par: Par) {
    let Some(h) = v.first() else { return };
    let t1 = fold(*h, 8.0);
    let el = elements::<9>(&v[1..], |e| e);
    let mk = |e: &[Real; 9], k: usize| unit([e[k], e[k + 1], e[k + 2], e[k + 3]]);
    let a: Vec<Option<GlamQuat>> = el.iter().map(|e| mk(e, 0)).collect();
    let b: Vec<Option<GlamQuat>> = el.iter().map(|e| mk(e, 4)).collect();
    let t: Vec<Real> = el.iter().map(|e| fold(e[8], 8.0)).collect();
    let arr = |q: &Option<GlamQuat>, e: &[Real; 9], k: usize| {
        q.map_or([e[k], e[k + 1], e[k + 2], e[k + 3]], quat_arr)
    };
    let ar: Vec<[Real; 4]> = a.iter().zip(&el).map(|(q, e)| arr(q, e, 0)).collect();
    let br: Vec<[Real; 4]> = b.iter().zip(&el).map(|(q, e)| arr(q, e, 4)).collect();
    let qa = soa!(Quats, ar, [0, 1, 2, 3]);
    let qb = soa!(Quats, br, [0, 1, 2, 3]);
    let n = el.len();
    let (mut o, mut o1) = (batch::Quats::zeros(n), batch::Quats::zeros(n));
    batch::quat::slerp(qa.as_ref(), qb.as_ref(), &t, o.as_mut(), par).expect("lengths");
    batch::quat::slerp_one(qa.as_ref(), qb.as_ref(), t1, o1.as_mut(), par)
        .expect("lengths");
    for i in 0..n {
        let (Some(x), Some(y)) = (a[i], b[i]) else {
            continue;
        };
        if !t[i].is_finite() || !t1.is_finite() {
            continue;
        }
        // Exactly opposite rotations have two shortest arcs; near them rounding picks one.
        let dot = gq64(x).dot(gq64(y)).abs();
        let (Some(ux), Some(uy)) = (
            core::UnitQuat::try_from_glam(x),
            core::UnitQuat::try_from_glam(y),
        ) else {
            continue;
        };
        let cases = [
            (t[i], o.row(i).expect("row"), "slerp"),
            (t1, o1.row(i).expect("row"), "slerp_one_t"),
        ];
        for (tt, got, what) in cases {
            assert_finite(&got, what, &[tt]);
            assert_unit(q64(got), what);
            if dot < 1e3 * EPS {
                continue;
            }
            let s = ux.slerp(uy, tt).as_glam();
            let e = qdist(q64(got), gq64(s));
            let tm = (tt as f64).abs();
            assert!(
                close(e, 4.0 * TOL * (1.0 + tm)),
                "{what}({x:?}, {y:?}, {tt}) = {got:?}, scalar {s:?}: {e:e}"
            );
        }
    }
}

fn interpolate(v: &[Real], par: Par) {
    let Some(h) = v.first() else { return };
    let t1 = fold(*h, 8.0);
    let el = elements::<15>(&v[1..], |e| e);
    let a: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[..7].try_into().expect("7")))
        .collect();
    let b: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[7..14].try_into().expect("7")))
        .collect();
    let t: Vec<Real> = el.iter().map(|e| fold(e[14], 8.0)).collect();
    let ar: Vec<[Real; 7]> = a.iter().map(|p| p.0).collect();
    let br: Vec<[Real; 7]> = b.iter().map(|p| p.0).collect();
    let pa = soa!(Poses, ar, [0, 1, 2, 3, 4, 5, 6]);
    let pb = soa!(Poses, br, [0, 1, 2, 3, 4, 5, 6]);
    let n = el.len();
    let (mut o, mut o1) = (batch::Poses::zeros(n), batch::Poses::zeros(n));
    batch::se3::interpolate(pa.as_ref(), pb.as_ref(), &t, o.as_mut(), par)
        .expect("lengths");
    batch::se3::interpolate_one(pa.as_ref(), pb.as_ref(), t1, o1.as_mut(), par)
        .expect("lengths");
    for i in 0..n {
        if !(a[i].1 && b[i].1 && t[i].is_finite() && t1.is_finite()) {
            continue;
        }
        let (x, y) = (se3(ar[i]), se3(br[i]));
        let dot = gq64(x.quaternion()).dot(gq64(y.quaternion())).abs();
        let cases = [
            (t[i], o.row(i).expect("row"), "interpolate"),
            (t1, o1.row(i).expect("row"), "interpolate_one_t"),
        ];
        for (tt, got, what) in cases {
            assert_finite(&got, what, &[tt]);
            let gq = q64([got[3], got[4], got[5], got[6]]);
            assert_unit(gq, what);
            if dot < 1e3 * EPS {
                continue;
            }
            let s = x.interpolate(y, tt);
            let tm = 1.0 + (tt as f64).abs();
            let e = qdist(gq, gq64(s.quaternion()));
            assert!(
                close(e, 4.0 * TOL * tm),
                "{what}({:?}, {:?}, {tt}) = {got:?}, scalar {s:?}: {e:e}",
                ar[i],
                br[i]
            );
            // The body twist's linear part is J⁻¹ of the relative translation (bounded by
            // ~π/2·√2 away from the ±π ambiguity the dot test skips); t scales it.
            let scale = (tlen(&ar[i]) + tlen(&br[i])) * tm * 4.0 + f64::MIN_POSITIVE;
            let et = (v64([got[0], got[1], got[2]]) - gv64(s.translation())).length();
            assert!(
                close(et, (1.0 + TOL / EPS) * lin_tol(scale)),
                "{what}({:?}, {:?}, {tt}) = {got:?}, scalar {s:?}: translation {et:e}",
                ar[i],
                br[i]
            );
        }
    }
}

/// [`check_pose`] with the rotation tolerance of an interpolated pose (a few of the width's).
fn check_pose_loose(got: [Real; 7], want: &core::Se3, scale: f64, what: &str) {
    assert_finite(&got, what, &[]);
    let gq = q64([got[3], got[4], got[5], got[6]]);
    assert_unit(gq, what);
    let e = qdist(gq, gq64(want.quaternion()));
    assert!(
        close(e, 8.0 * TOL),
        "{what}: rotation {got:?} vs reference {want:?}: {e:e}"
    );
    let et = (v64([got[0], got[1], got[2]]) - gv64(want.translation())).length();
    assert!(
        close(et, 8.0 * TOL * scale + lin_tol(scale)),
        "{what}: translation {got:?} vs reference {want:?}: {et:e}"
    );
}

fn sample_deskew(v: &[Real], par: Par) {
    // Header v[0]: bits 0-2 the trajectory length − 1; bit 3 raw times (else positive
    // increments summed); bit 4 clamp; bit 5 point times mapped into the trajectory's range.
    // Then the trajectory [t, pose], then points [x, y, z, t].
    use batch::trajectory::{OutOfRange, SampleError};
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let m = (hb & 7) as usize + 1;
    if v.len() < 1 + 8 * m {
        return;
    }
    let tr = elements::<8>(&v[1..1 + 8 * m], |e| e);
    let mut times = Vec::with_capacity(m);
    let mut acc: Real = 0.0;
    for e in &tr {
        if hb & 8 != 0 {
            times.push(e[0]);
        } else {
            acc += fold(e[0].abs(), 100.0);
            times.push(acc);
        }
    }
    let poses: Vec<([Real; 7], bool)> = tr
        .iter()
        .map(|e| pose_shape(e[1..].try_into().expect("7")))
        .collect();
    let pr: Vec<[Real; 7]> = poses.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let clamp = hb & 16 != 0;
    let oor = if clamp {
        OutOfRange::Clamp
    } else {
        OutOfRange::Error
    };
    let el = elements::<4>(&v[1 + 8 * m..], |e| e);
    let (t0, t1) = (times[0], times[m - 1]);
    let pts: Vec<[Real; 3]> = el.iter().map(|e| lin_shape([e[0], e[1], e[2]])).collect();
    let pt: Vec<Real> = el
        .iter()
        .map(|e| {
            let u = fold(e[3].abs(), 1.0);
            let mapped = t0 + u * (t1 - t0);
            if hb & 32 != 0 && e[3].is_finite() && mapped >= t0 && mapped <= t1 {
                mapped
            } else {
                e[3]
            }
        })
        .collect();
    let input = soa!(Points, pts, [0, 1, 2]);
    let n = pts.len();
    let mut out = batch::Points::zeros(n);
    // Time stamps are f64 in every width.
    let (times64, pt64): (Vec<f64>, Vec<f64>) = (
        times.iter().map(|&t| t as f64).collect(),
        pt.iter().map(|&t| t as f64).collect(),
    );
    let rd = batch::trajectory::deskew(&times64, ps.as_ref(), input.as_ref(), &pt64, out.as_mut(), oor, par);
    let mut sp = batch::Poses::zeros(n);
    let rs = batch::trajectory::sample(&times64, ps.as_ref(), &pt64, sp.as_mut(), oor, par);
    let mut inplace = batch::Points::from_view(input.as_ref());
    let ri = batch::trajectory::deskew_in_place(&times64, ps.as_ref(), inplace.as_mut(), &pt64, oor, par);
    // Debug text, not `==`: an error may carry a NaN time.
    assert_eq!(
        format!("{rd:?}"),
        format!("{ri:?}"),
        "deskew_in_place's result differs from deskew's"
    );
    let bad_time = (0..m).find(|&k| !times[k].is_finite() || (k > 0 && times[k] <= times[k - 1]));
    if let Some(row) = bad_time {
        let want = Err(SampleError::NotAscending { row });
        assert_eq!(rd, want, "deskew with times {times:?}");
        assert_eq!(rs, want, "sample with times {times:?}");
        for i in 0..n {
            assert_eq!(
                inplace.row(i).expect("row").map(Real::to_bits),
                pts[i].map(Real::to_bits),
                "deskew_in_place wrote on error"
            );
        }
        return;
    }
    let out_row = (0..n).find(|&i| !(pt[i] >= t0 && pt[i] <= t1));
    if !clamp && let Some(row) = out_row {
        let ok = matches!(rd, Err(SampleError::OutOfRange { row: r, .. }) if r == row);
        assert!(ok, "deskew: {rd:?}, want OutOfRange at row {row}");
        assert_eq!(format!("{rs:?}"), format!("{rd:?}"), "sample and deskew disagree");
        return;
    }
    assert_eq!(rd, Ok(()), "deskew");
    assert_eq!(rs, Ok(()), "sample");
    if !poses.iter().all(|p| p.1) {
        return;
    }
    for i in 0..n {
        let got = out.row(i).expect("row");
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "deskew_in_place differs from deskew"
        );
        let tt = pt[i];
        if tt.is_nan() || !finite(&pts[i]) {
            continue;
        }
        // The reference: the bracketing segment, slerp + linear, in the width.
        let k = (0..m.saturating_sub(1))
            .rev()
            .find(|&k| times[k] <= tt)
            .unwrap_or(0);
        let (pose, s_scale) = if m == 1 || tt <= t0 || tt >= t1 {
            // An end pose, reached through its segment (p_k + u (p_(k+1) − p_k) at u = 0 or 1:
            // rounding relative to both ends).
            let (e, o) = if tt >= t1 { (m - 1, m.saturating_sub(2)) } else { (0, 1.min(m - 1)) };
            (se3(pr[e]), tlen(&pr[e]) + tlen(&pr[o]))
        } else {
            // Near opposite neighbours the slerp arc is ambiguous.
            let dq = gq64(se3(pr[k]).quaternion()).dot(gq64(se3(pr[k + 1]).quaternion()));
            if dq.abs() < 1e3 * EPS {
                continue;
            }
            let u = ((tt - times[k]) / (times[k + 1] - times[k])).clamp(0.0, 1.0);
            let (a, b) = (se3(pr[k]), se3(pr[k + 1]));
            let q = a.rotation().slerp(b.rotation(), u);
            let p = a.translation() + (b.translation() - a.translation()) * u;
            let pose = core::Se3::new(p, q);
            (pose, tlen(&pr[k]) + tlen(&pr[k + 1]))
        };
        let sg = sp.row(i).expect("row");
        let what = format!("sample(t = {tt}, segment {k} of {times:?}, poses {pr:?})");
        check_pose_loose(sg, &pose, s_scale + f64::MIN_POSITIVE, &what);
        let want = gv64(pose.act(Vec3::new(pts[i][0], pts[i][1], pts[i][2])));
        let scale = vlen(&pts[i]) + s_scale + f64::MIN_POSITIVE;
        let e = (v64(got) - want).length();
        assert!(
            close(e, 8.0 * TOL * scale + lin_tol(scale)),
            "deskew(point {i} {:?} at {tt}) = {got:?}, reference {want:?}: {e:e}",
            pts[i]
        );
    }
}
