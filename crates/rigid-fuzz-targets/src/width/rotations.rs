// SO(3) representations: exp, log and conversions of rotation vectors, quaternions and
// matrices; normalisation and canonical sign (ops 0-7).

fn rotvec_shape(r: [Real; 3]) -> [Real; 3] {
    r.map(|c| fold(c, ROT_BOUND))
}

fn exp_to_quats(v: &[Real], par: Par) {
    let src = elements(v, rotvec_shape);
    let input = soa!(RotVecs, src, [0, 1, 2]);
    let mut out = batch::Quats::zeros(src.len());
    batch::quat::exp(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (r, q) in src.iter().zip(&got) {
        if !finite(r) {
            continue;
        }
        assert_finite(q, "exp_to_quats", r);
        let theta = v64(*r).length();
        assert_unit(q64(*q), "exp_to_quats");
        let s = core::rodrigues::exp_quat(Vec3::new(r[0], r[1], r[2]));
        let e = (q64(*q) - gq64(s)).length();
        assert!(
            close(e, TOL * (1.0 + theta)),
            "exp_to_quats({r:?}) = {q:?}, scalar {s:?}: |Δ| = {e:e}"
        );
    }
}

fn exp_to_mats(v: &[Real], par: Par) {
    let src = elements(v, rotvec_shape);
    let input = soa!(RotVecs, src, [0, 1, 2]);
    let mut out = batch::Mats::zeros(src.len());
    batch::so3::exp(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (r, m) in src.iter().zip(&got) {
        if !finite(r) {
            continue;
        }
        assert_finite(m, "exp_to_mats", r);
        let theta = v64(*r).length();
        assert_orthogonal(m64(*m), "exp_to_mats");
        let s = core::rodrigues::exp_matrix(Vec3::new(r[0], r[1], r[2]));
        let e = max_abs_diff(m64(*m), gm64(s));
        assert!(
            close(e, TOL * (1.0 + theta)),
            "exp_to_mats({r:?}) = {m:?}, scalar {s:?}: |Δ| = {e:e}"
        );
    }
}

/// Checks a rotation vector `w` from a log against the rotation it should be (`want`, unit,
/// f64) and the scalar reference `s`.
fn check_log(w: [Real; 3], want: DQuat, s: Vec3, what: &str, input: &[Real]) {
    assert_finite(&w, what, input);
    let w64 = v64(w);
    let theta = w64.length();
    assert!(
        theta <= std::f64::consts::PI * (1.0 + 4.0 * EPS),
        "{what}({input:?}): θ = {theta} > π"
    );
    let e = qdist(rot64(w64), want);
    assert!(close(e, TOL), "{what}({input:?}) = {w:?}: off the rotation by {e:e}");
    let s64 = gv64(s);
    let es = qdist(rot64(w64), rot64(s64));
    assert!(close(es, TOL), "{what}({input:?}) = {w:?}, scalar {s:?}: {es:e} apart");
    // Away from θ = π (where ±ω are both right) the vectors themselves agree.
    if s64.length() < 3.0 {
        let ev = (w64 - s64).length();
        assert!(close(ev, 2.0 * TOL), "{what}({input:?}) = {w:?}, scalar {s:?}: |Δ| = {ev:e}");
    }
}

fn log_from_quats(v: &[Real], par: Par) {
    let src = elements(v, scale_quat);
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::RotVecs::zeros(src.len());
    batch::quat::log(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (q, w) in src.iter().zip(&got) {
        if !finite(q) || q.iter().all(|c| *c == 0.0) {
            continue;
        }
        let want = q64(*q).normalize();
        let s = core::rodrigues::log_quat(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
        check_log(*w, want, s, "log_from_quats", q);
    }
}

/// Elements `[qw, qx, qy, qz, sel]` → near-rotation matrices (or the raw floats, padded, when
/// the quaternion is unusable: those run for "no panic" only).
fn near_rotations(v: &[Real]) -> (Vec<[Real; 9]>, Vec<bool>) {
    let el = elements::<5>(v, |e| e);
    let mut mats = Vec::new();
    let mut ok = Vec::new();
    for e in el {
        match near_rotation([e[0], e[1], e[2], e[3]], e[4]) {
            Some(m) => {
                mats.push(m);
                ok.push(true);
            }
            None => {
                mats.push([e[0], e[1], e[2], e[3], e[4], e[0], e[1], e[2], e[3]]);
                ok.push(false);
            }
        }
    }
    (mats, ok)
}

fn log_from_mats(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let mut out = batch::RotVecs::zeros(src.len());
    batch::so3::log(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for ((m, w), ok) in src.iter().zip(&got).zip(ok) {
        if !ok {
            continue;
        }
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(*m));
        let s = core::rodrigues::log_matrix(mat_from_rows(*m));
        check_log(*w, want, s, "log_from_mats", m);
    }
}

fn quats_to_mats(v: &[Real], par: Par) {
    let src: Vec<([Real; 4], bool)> = elements::<4>(v, |e| e)
        .into_iter()
        .map(|q| unit(q).map_or((q, false), |u| (quat_arr(u), true)))
        .collect();
    let qs: Vec<[Real; 4]> = src.iter().map(|e| e.0).collect();
    let input = soa!(Quats, qs, [0, 1, 2, 3]);
    let mut out = batch::Mats::zeros(qs.len());
    batch::so3::from_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(qs.len(), |i| out.row(i));
    for ((q, ok), m) in src.iter().zip(&got) {
        if !ok {
            continue;
        }
        assert_finite(m, "quats_to_mats", q);
        assert_orthogonal(m64(*m), "quats_to_mats");
        let s = core::rodrigues::quat_to_matrix(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
        let e = max_abs_diff(m64(*m), gm64(s));
        assert!(close(e, 8.0 * EPS), "quats_to_mats({q:?}) = {m:?}, scalar {s:?}: {e:e}");
    }
}

fn mats_to_quats(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let mut out = batch::Quats::zeros(src.len());
    batch::quat::from_mats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for ((m, q), ok) in src.iter().zip(&got).zip(ok) {
        if !ok {
            continue;
        }
        assert_finite(q, "mats_to_quats", m);
        assert_unit(q64(*q), "mats_to_quats");
        let g = GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]);
        assert_eq!(
            quat_arr(core::rodrigues::canonical_quat(g)).map(Real::to_bits),
            q.map(Real::to_bits),
            "mats_to_quats({m:?}) = {q:?} is not canonical"
        );
        let s = core::rodrigues::matrix_to_quat(mat_from_rows(*m));
        let e = qdist(q64(*q), gq64(s));
        assert!(close(e, TOL), "mats_to_quats({m:?}) = {q:?}, scalar {s:?}: {e:e}");
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(*m));
        let e = qdist(q64(*q), want);
        assert!(close(e, TOL), "mats_to_quats({m:?}) = {q:?}, f64 {want:?}: {e:e}");
    }
}

fn normalize_quats(v: &[Real], par: Par) {
    // Folded into the usual domain, and raw (any finite size normalises).
    normalize_quats_of(&elements(v, scale_quat), par);
    normalize_quats_of(&elements::<4>(v, |e| e), par);
}

fn normalize_quats_of(src: &[[Real; 4]], par: Par) {
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::Quats::zeros(src.len());
    batch::quat::normalize(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (q, n) in src.iter().zip(&got) {
        if !finite(q) || q.iter().all(|c| *c == 0.0) {
            continue;
        }
        assert_finite(n, "normalize_quats", q);
        assert_unit(q64(*n), "normalize_quats");
        // In f64, scaled by the largest component first (the row may be of any size).
        let m = q.iter().fold(0.0f64, |a, c| a.max((*c as f64).abs()));
        let want = DQuat::from_xyzw(
            q[1] as f64 / m,
            q[2] as f64 / m,
            q[3] as f64 / m,
            q[0] as f64 / m,
        )
        .normalize();
        let e = (q64(*n) - want).length();
        assert!(close(e, 8.0 * EPS), "normalize_quats({q:?}) = {n:?}, want {want:?}: {e:e}");
    }
}

fn canonicalize_quats(v: &[Real], par: Par) {
    // Every value as it comes (NaN, ±0, ±∞ included). A row that is a rotation gives the
    // canonical sign of the normalised row (a unit row, to rounding, bit for bit the scalar's);
    // a zero or non-finite row gives NaN (CONVENTIONS.md, "One policy for bad rotations").
    let src = elements::<4>(v, |e| e);
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::Quats::zeros(src.len());
    batch::quat::canonical(input.as_ref(), out.as_mut(), par).expect("lengths");
    let mut inplace = batch::Quats::from_view(input.as_ref());
    batch::quat::canonical_in_place(inplace.as_mut(), par);
    for i in 0..src.len() {
        let q = src[i];
        let got = out.row(i).expect("row");
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "in place ({q:?})"
        );
        let Some(u) = core::UnitQuat::try_from_wxyz(q[0], q[1], q[2], q[3]) else {
            assert!(got.iter().all(|c| c.is_nan()), "canonicalize_quats({q:?}) = {got:?}, want NaN");
            continue;
        };
        let n2 = q64(q).length_squared();
        if (n2 - 1.0).abs() <= 8.0 * EPS {
            let s = core::rodrigues::canonical_quat(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
            assert_eq!(got.map(Real::to_bits), quat_arr(s).map(Real::to_bits), "canonicalize_quats({q:?})");
            continue;
        }
        // The normalised row's rounding decides the sign only where w rounds to 0 (a w of
        // 1e-324 in one and 0 in the other): the output must be canonical itself and the same
        // rotation as the core's.
        let want = u.canonical().to_wxyz();
        let g = GlamQuat::from_xyzw(got[1], got[2], got[3], got[0]);
        assert_eq!(
            quat_arr(core::rodrigues::canonical_quat(g)).map(Real::to_bits),
            got.map(Real::to_bits),
            "canonicalize_quats({q:?}) = {got:?} is not canonical"
        );
        let e = (q64(got) - q64(want)).length().min((q64(got) + q64(want)).length());
        assert!(close(e, 8.0 * EPS), "canonicalize_quats({q:?}) = {got:?}, want {want:?}: {e:e}");
    }
}
