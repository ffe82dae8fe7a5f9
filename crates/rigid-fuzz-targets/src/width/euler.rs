// Euler Z-Y-X angles from quaternions and matrices, and back (ops 14-16).

fn gimbal(l: core::GimbalLock) -> u8 {
    match l {
        core::GimbalLock::None => batch::euler::GIMBAL_NONE,
        core::GimbalLock::PitchUp => batch::euler::GIMBAL_PITCH_UP,
        core::GimbalLock::PitchDown => batch::euler::GIMBAL_PITCH_DOWN,
    }
}

/// Checks extracted angles and flag against the rotation `want` (f64, unit) and the scalar
/// extraction `s` of the same width.
fn check_euler(
    a: [Real; 3],
    flag: u8,
    want: DQuat,
    s: (core::EulerZyx, core::GimbalLock),
    what: &str,
) {
    assert_finite(&a, what, &[]);
    let pi = std::f64::consts::PI * (1.0 + 4.0 * EPS);
    let [r, p, y] = a.map(|x| x as f64);
    assert!(
        r.abs() <= pi && y.abs() <= pi && p.abs() <= pi / 2.0,
        "{what}: angles {a:?} out of range"
    );
    assert!(flag <= 2, "{what}: flag {flag}");
    if flag != 0 {
        assert_eq!(r, 0.0, "{what}: roll at gimbal lock");
    }
    let back = rigid_core::f64::EulerZyx::new(r, p, y).to_quat().as_glam();
    let e = qdist(back, want);
    assert!(
        close(e, 4.0 * TOL),
        "{what}: angles {a:?} give {back:?}, want {want:?}: {e:e}"
    );
    // The flag is the scalar's unless cos θ lies within rounding of the threshold.
    let m = rigid_core::f64::rodrigues::quat_to_matrix(want);
    let cp = m.x_axis.x.hypot(m.x_axis.y);
    let sflag = gimbal(s.1);
    if (cp - 16.0 * EPS).abs() > 8.0 * EPS {
        assert_eq!(flag, sflag, "{what}: flag {flag} vs scalar {sflag} (cos θ = {cp:e})");
    }
    let sp = s.0.pitch as f64;
    assert!(
        close((p - sp).abs(), 4.0 * TOL),
        "{what}: pitch {p} vs scalar {sp}"
    );
    // Away from gimbal lock the angles are well conditioned: they agree with the scalar's.
    if cp > 1e-2 && flag == 0 && sflag == 0 {
        let (sr, sy) = (s.0.roll as f64, s.0.yaw as f64);
        let tol = 4.0 * TOL / cp;
        assert!(
            close(adist(r, sr), tol) && close(adist(y, sy), tol),
            "{what}: {a:?} vs scalar {:?}",
            s.0
        );
    }
}

fn quats_to_euler(v: &[Real], par: Par) {
    let src: Vec<([Real; 4], bool)> = elements::<4>(v, |e| e)
        .into_iter()
        .map(|q| unit(q).map_or((q, false), |u| (quat_arr(u), true)))
        .collect();
    let qs: Vec<[Real; 4]> = src.iter().map(|e| e.0).collect();
    let input = soa!(Quats, qs, [0, 1, 2, 3]);
    let n = qs.len();
    let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9u8; n]);
    batch::euler::from_quats(input.as_ref(), &mut r, &mut p, &mut y, &mut l, par)
        .expect("lengths");
    if n > 0 {
        let short = batch::euler::from_quats(
            input.as_ref(),
            &mut r,
            &mut p[1..],
            &mut y,
            &mut l,
            par,
        );
        assert!(short.is_err(), "quats_to_euler took a short pitch slice");
    }
    for i in 0..n {
        let (q, ok) = src[i];
        if !ok {
            continue;
        }
        let g = GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]);
        let s = core::EulerZyx::from_quat(core::UnitQuat::try_from_glam(g).unwrap());
        check_euler([r[i], p[i], y[i]], l[i], q64(q).normalize(), s, "quats_to_euler");
    }
}

fn mats_to_euler(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let n = src.len();
    let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9u8; n]);
    batch::euler::from_mats(input.as_ref(), &mut r, &mut p, &mut y, &mut l, par)
        .expect("lengths");
    for i in 0..n {
        if !ok[i] {
            continue;
        }
        let m = src[i];
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(m));
        let s = core::EulerZyx::from_matrix(core::So3::from_matrix_unchecked(mat_from_rows(m)));
        check_euler([r[i], p[i], y[i]], l[i], want, s, "mats_to_euler");
    }
}

fn euler_to(v: &[Real], par: Par) {
    let src = elements::<3>(v, rotvec_shape);
    let n = src.len();
    let col = |k: usize| src.iter().map(|e| e[k]).collect::<Vec<Real>>();
    let (r, p, y) = (col(0), col(1), col(2));
    let mut q = batch::Quats::zeros(n);
    let mut m = batch::Mats::zeros(n);
    batch::euler::to_quats(&r, &p, &y, q.as_mut(), par).expect("lengths");
    batch::euler::to_mats(&r, &p, &y, m.as_mut(), par).expect("lengths");
    if n > 0 {
        let short = batch::euler::to_quats(&r, &p[1..], &y, q.as_mut(), par);
        assert!(short.is_err(), "euler_to_quats took a short pitch slice");
    }
    for i in 0..n {
        let e = src[i];
        if !finite(&e) {
            continue;
        }
        let gq = q.row(i).expect("row");
        let gm = m.row(i).expect("row");
        assert_finite(&gq, "euler_to_quats", &e);
        assert_finite(&gm, "euler_to_mats", &e);
        assert_unit(q64(gq), "euler_to_quats");
        assert_orthogonal(m64(gm), "euler_to_mats");
        let s = core::EulerZyx::new(e[0], e[1], e[2]);
        let mag = e.iter().map(|x| (*x as f64).abs()).sum::<f64>();
        let eq = qdist(q64(gq), gq64(s.to_quat().as_glam()));
        assert!(
            close(eq, TOL * (1.0 + mag)),
            "euler_to_quats({e:?}) = {gq:?}: {eq:e}"
        );
        let em = max_abs_diff(m64(gm), gm64(s.to_matrix().to_matrix()));
        assert!(
            close(em, 2.0 * TOL * (1.0 + mag)),
            "euler_to_mats({e:?}) = {gm:?}: {em:e}"
        );
    }
}
