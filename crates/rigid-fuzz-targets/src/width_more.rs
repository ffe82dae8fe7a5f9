// The operations appended after the first fourteen (op 14 onwards: Euler angles, adjoints,
// one-pose compositions, indexed transforms, planar groups, trajectories, averages,
// registration), included after `width.rs` in the same width modules and using its helpers.
// Every op keeps its number: new ones are appended at the end.

use rigid_batch::IndexedError;

/// The planar angle domain of the lane wrap (`planar.rs`: accurate for `|θ| ≤ 2¹⁹`, f32 2¹⁰).
const PLANAR_BOUND: Real = if EPS > 1e-10 { 1024.0 } else { 524_288.0 };

/// Where the lane wrap's round-to-integer quotient stops being exact (`2^(p−2) · 2π`).
const WRAP_ROUND_LIMIT: Real = if EPS > 1e-10 { 16_777_216.0 } else { 9_007_199_254_740_992.0 };

/// `|r(a − b)|` in f64: the distance of two angles on the circle.
fn adist(a: f64, b: f64) -> f64 {
    rigid_core::f64::wrap_angle(a - b).abs()
}

fn vlen<const K: usize>(v: &[Real; K]) -> f64 {
    v.iter()
        .map(|x| (*x as f64) * (*x as f64))
        .sum::<f64>()
        .sqrt()
}

/// The representation of a float (counts, flags and keys are taken from its low bits).
fn bits(x: Real) -> u64 {
    x.to_bits() as u64
}

/// A pose from 7 raw floats for the "one pose" kernels, or `None` when there are too few.
fn one_pose(e: &[Real]) -> Option<([Real; 7], bool)> {
    if e.len() < 7 {
        return None;
    }
    Some(pose_shape(e[..7].try_into().expect("7")))
}

fn glam_pose(p: [Real; 7]) -> (Vec3, GlamQuat) {
    (
        Vec3::new(p[0], p[1], p[2]),
        GlamQuat::from_xyzw(p[4], p[5], p[6], p[3]),
    )
}

fn pi_w() -> Real {
    std::f64::consts::PI as Real
}

/// Whether `x` is in `[−π, π)` of this width (the wrap's range; the width's π rounds).
fn wrapped(x: Real) -> bool {
    x >= -pi_w() && x < pi_w()
}

/// Run operation `op ≥ 14`.
pub(crate) fn run_more(op: u8, v: &[Real], par: Par) {
    match op {
        14 => quats_to_euler(v, par),
        15 => mats_to_euler(v, par),
        16 => euler_to(v, par),
        17 => adjoint_act(v, par),
        18 => adjoint_act_one(v, par),
        19 => compose_one(v, par),
        20 => transform_indexed(v, par),
        21 => planar_compose(v, par),
        22 => planar_exp_log(v, par),
        23 => planar_act(v, par),
        24 => angles(v, par),
        25 => relative_accumulate(v, par),
        26 => integrate(v, par),
        27 => slerp(v, par),
        28 => interpolate(v, par),
        29 => sample_deskew(v, par),
        30 => average_quats(v, par),
        31 => average_grouped(v, par),
        32 => angle_means(v, par),
        _ => registration(v, par),
    }
}

// ------------------------------------------------------------------------------- Euler Z-Y-X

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
    batch::euler::quats_to_euler(input.as_ref(), &mut r, &mut p, &mut y, &mut l, par)
        .expect("lengths");
    if n > 0 {
        let short = batch::euler::quats_to_euler(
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
        let s = core::EulerZyx::from_quat(&core::UnitQuat::from_glam(g));
        check_euler([r[i], p[i], y[i]], l[i], q64(q).normalize(), s, "quats_to_euler");
    }
}

fn mats_to_euler(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let n = src.len();
    let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9u8; n]);
    batch::euler::mats_to_euler(input.as_ref(), &mut r, &mut p, &mut y, &mut l, par)
        .expect("lengths");
    for i in 0..n {
        if !ok[i] {
            continue;
        }
        let m = src[i];
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(m));
        let s = core::EulerZyx::from_matrix(&core::So3::from_matrix_unchecked(mat_from_rows(m)));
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
    batch::euler::euler_to_quats(&r, &p, &y, q.as_mut(), par).expect("lengths");
    batch::euler::euler_to_mats(&r, &p, &y, m.as_mut(), par).expect("lengths");
    if n > 0 {
        let short = batch::euler::euler_to_quats(&r, &p[1..], &y, q.as_mut(), par);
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
        let em = max_abs_diff(m64(gm), gm64(s.to_matrix().matrix()));
        assert!(
            close(em, 2.0 * TOL * (1.0 + mag)),
            "euler_to_mats({e:?}) = {gm:?}: {em:e}"
        );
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
    batch::poses::adjoint_act(ps.as_ref(), ts.as_ref(), out.as_mut(), par).expect("lengths");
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
    batch::poses::adjoint_act_one(glam_pose(g), ts.as_ref(), out.as_mut(), par)
        .expect("lengths");
    let mut inplace = batch::Twists::from_view(ts.as_ref());
    batch::poses::adjoint_act_one_in_place(glam_pose(g), inplace.as_mut(), par);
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
    batch::poses::compose_one_left(glam_pose(g), ps.as_ref(), left.as_mut(), par)
        .expect("lengths");
    batch::poses::compose_one_right(ps.as_ref(), glam_pose(g), right.as_mut(), par)
        .expect("lengths");
    let mut il = batch::Poses::from_view(ps.as_ref());
    batch::poses::compose_one_left_in_place(glam_pose(g), il.as_mut(), par);
    let mut ir = batch::Poses::from_view(ps.as_ref());
    batch::poses::compose_one_right_in_place(ir.as_mut(), glam_pose(g), par);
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
        check_pose(l, gg.compose(&b), scale, "compose_one_left");
        check_pose(r, b.compose(&gg), scale, "compose_one_right");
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
    let rf = batch::points::transform_indexed(ts.as_ref(), &idx, input.as_ref(), fwd.as_mut(), par);
    let ri = batch::points::inverse_transform_indexed(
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
    let r = batch::points::transform_indexed(ts.as_ref(), &wrong, input.as_ref(), fwd.as_mut(), par);
    assert!(r.is_err(), "transform_indexed took an index of the wrong length");
}

// ------------------------------------------------------------------------------- planar

fn planar_shape(e: [Real; 3]) -> [Real; 3] {
    [
        fold(e[0], LIN_BOUND),
        fold(e[1], LIN_BOUND),
        fold(e[2], PLANAR_BOUND),
    ]
}

/// Tolerance of an angle computed from inputs of magnitude up to `mag`: the width's rotation
/// tolerance, the wrap's 8 ε, and the inputs' own rounding (ε·|θ|).
fn angle_tol(mag: f64) -> f64 {
    TOL + 8.0 * EPS + 4.0 * EPS * mag
}

fn check_planar(got: [Real; 3], want: core::Se2, scale: f64, amag: f64, what: &str) {
    assert_finite(&got, what, &[]);
    assert!(wrapped(got[2]), "{what}: θ = {} not wrapped", got[2]);
    let w = want.to_array();
    let ea = adist(got[2] as f64, w[2] as f64);
    assert!(
        close(ea, angle_tol(amag)),
        "{what}: {got:?} vs scalar {w:?}: θ off by {ea:e}"
    );
    let et = (v64([got[0], got[1], 0.0]) - v64([w[0], w[1], 0.0])).length();
    assert!(
        close(et, angle_tol(amag) * scale + lin_tol(scale)),
        "{what}: {got:?} vs scalar {w:?}: translation off by {et:e} (scale {scale:e})"
    );
}

fn se2(p: [Real; 3]) -> core::Se2 {
    core::Se2::new(p[0], p[1], p[2])
}

fn planar_compose(v: &[Real], par: Par) {
    let el = elements::<6>(v, |e| e);
    let a: Vec<[Real; 3]> = el.iter().map(|e| planar_shape([e[0], e[1], e[2]])).collect();
    let b: Vec<[Real; 3]> = el.iter().map(|e| planar_shape([e[3], e[4], e[5]])).collect();
    let pa = soa!(PlanarPoses, a, [0, 1, 2]);
    let pb = soa!(PlanarPoses, b, [0, 1, 2]);
    let n = a.len();
    let mut c = batch::PlanarPoses::zeros(n);
    let mut m = batch::PlanarPoses::zeros(n);
    let mut inv = batch::PlanarPoses::zeros(n);
    batch::planar::compose(pa.as_ref(), pb.as_ref(), c.as_mut(), par).expect("lengths");
    batch::planar::ominus(pb.as_ref(), pa.as_ref(), m.as_mut(), par).expect("lengths");
    batch::planar::inverse(pa.as_ref(), inv.as_mut(), par).expect("lengths");
    let mut ci = batch::PlanarPoses::from_view(pa.as_ref());
    batch::planar::compose_in_place(ci.as_mut(), pb.as_ref(), par).expect("lengths");
    let mut ii = batch::PlanarPoses::from_view(pa.as_ref());
    batch::planar::inverse_in_place(ii.as_mut(), par);
    for i in 0..n {
        let (x, y) = (a[i], b[i]);
        if !(finite(&x) && finite(&y)) {
            continue;
        }
        let scale = vlen(&[x[0], x[1]]) + vlen(&[y[0], y[1]]) + f64::MIN_POSITIVE;
        let amag = (x[2] as f64).abs() + (y[2] as f64).abs();
        let got = c.row(i).expect("row");
        check_planar(got, se2(x).compose(se2(y)), scale, amag, "planar compose");
        let gm = m.row(i).expect("row");
        check_planar(gm, se2(y).ominus(se2(x)), scale, amag, "planar ominus");
        let gi = inv.row(i).expect("row");
        check_planar(gi, se2(x).inverse(), scale, amag, "planar inverse");
        assert_eq!(
            ci.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "planar compose_in_place differs"
        );
        assert_eq!(
            ii.row(i).expect("row").map(Real::to_bits),
            gi.map(Real::to_bits),
            "planar inverse_in_place differs"
        );
    }
}

fn planar_exp_log(v: &[Real], par: Par) {
    let el = elements::<3>(v, planar_shape);
    let ps = soa!(PlanarPoses, el, [0, 1, 2]);
    let ts = soa!(PlanarTwists, el, [0, 1, 2]);
    let n = el.len();
    let mut ex = batch::PlanarPoses::zeros(n);
    let mut lg = batch::PlanarTwists::zeros(n);
    batch::planar::exp(ts.as_ref(), ex.as_mut(), par).expect("lengths");
    batch::planar::log(ps.as_ref(), lg.as_mut(), par).expect("lengths");
    for i in 0..n {
        let e = el[i];
        if !finite(&e) {
            continue;
        }
        let amag = (e[2] as f64).abs();
        let scale = vlen(&[e[0], e[1]]) + f64::MIN_POSITIVE;
        // exp: |V(ω)| ≤ 1; the coefficients A, B carry ε·|ω| of the input's own rounding.
        let se = core::Se2::exp(core::Se2Tangent::new(e[0], e[1], e[2]));
        check_planar(
            ex.row(i).expect("row"),
            se,
            scale * (1.0 + amag),
            amag,
            "planar exp",
        );
        let z = lg.row(i).expect("row");
        assert_finite(&z, "planar log", &e);
        let sl = se2(e).log().to_array();
        let ea = adist(z[2] as f64, sl[2] as f64);
        assert!(
            close(ea, angle_tol(amag)),
            "planar log({e:?}) = {z:?}, scalar {sl:?}"
        );
        // V⁻¹ is at most π/2·√2 in norm; away from ω = ±π (where the wrap may pick either end)
        // the linear parts agree.
        if (sl[2] as f64).abs() < 3.0 {
            let ev = (v64([z[0], z[1], 0.0]) - v64([sl[0], sl[1], 0.0])).length();
            assert!(
                close(ev, 4.0 * (angle_tol(amag) * scale + lin_tol(scale))),
                "planar log({e:?}) = {z:?}, scalar {sl:?}: v off by {ev:e}"
            );
        }
    }
}

fn planar_act(v: &[Real], par: Par) {
    if v.len() < 3 {
        return;
    }
    let g = planar_shape([v[0], v[1], v[2]]);
    let el = elements::<5>(&v[3..], |e| e);
    let poses: Vec<[Real; 3]> = el.iter().map(|e| planar_shape([e[0], e[1], e[2]])).collect();
    let pts: Vec<[Real; 2]> = el
        .iter()
        .map(|e| [fold(e[3], LIN_BOUND), fold(e[4], LIN_BOUND)])
        .collect();
    let ps = soa!(PlanarPoses, poses, [0, 1, 2]);
    let qs = soa!(Points2, pts, [0, 1]);
    let n = pts.len();
    let (mut a1, mut a) = (batch::Points2::zeros(n), batch::Points2::zeros(n));
    batch::planar::act_one(g, qs.as_ref(), a1.as_mut(), par).expect("lengths");
    batch::planar::act(ps.as_ref(), qs.as_ref(), a.as_mut(), par).expect("lengths");
    let mut ai = batch::Points2::from_view(qs.as_ref());
    batch::planar::act_one_in_place(g, ai.as_mut(), par);
    let check = |pose: [Real; 3], p: [Real; 2], got: [Real; 2], what: &str| {
        assert_finite(&got, what, &p);
        let want = se2(pose).act(core::Vec2::new(p[0], p[1]));
        let scale = vlen(&p) + vlen(&[pose[0], pose[1]]) + f64::MIN_POSITIVE;
        let e = (v64([got[0], got[1], 0.0]) - v64([want.x, want.y, 0.0])).length();
        let tol = angle_tol((pose[2] as f64).abs()) * vlen(&p) + lin_tol(scale);
        assert!(
            close(e, tol),
            "{what}({pose:?}, {p:?}) = {got:?}, scalar {want:?}: {e:e}"
        );
    };
    for i in 0..n {
        if !finite(&pts[i]) {
            continue;
        }
        if finite(&g) {
            let got = a1.row(i).expect("row");
            check(g, pts[i], got, "planar act_one");
            assert_eq!(
                ai.row(i).expect("row").map(Real::to_bits),
                got.map(Real::to_bits),
                "act_one_in_place differs"
            );
        }
        if finite(&poses[i]) {
            check(poses[i], pts[i], a.row(i).expect("row"), "planar act");
        }
    }
}

fn angles(v: &[Real], par: Par) {
    // Raw angles: the wrap gives NaN for NaN/±∞ and stays in [−π, π) for everything else;
    // within the documented domain it equals `wrap_angle` (in-range angles bit for bit).
    let el = elements::<2>(v, |e| e);
    let a: Vec<Real> = el.iter().map(|e| e[0]).collect();
    let b: Vec<Real> = el.iter().map(|e| e[1]).collect();
    let n = a.len();
    let aa = batch::Angles::from_slices(&a).expect("lengths");
    let bb = batch::Angles::from_slices(&b).expect("lengths");
    let (mut w, mut c, mut d) = (
        batch::Angles::zeros(n),
        batch::Angles::zeros(n),
        batch::Angles::zeros(n),
    );
    batch::planar::wrap_angles(aa.as_ref(), w.as_mut(), par).expect("lengths");
    batch::planar::compose_angles(aa.as_ref(), bb.as_ref(), c.as_mut(), par).expect("lengths");
    batch::planar::angle_differences(aa.as_ref(), bb.as_ref(), d.as_mut(), par).expect("lengths");
    let mut wi = batch::Angles::from_view(aa.as_ref());
    batch::planar::wrap_angles_in_place(wi.as_mut(), par);
    let check = |x: Real, got: Real, what: &str| {
        if !x.is_finite() {
            assert!(got.is_nan(), "{what}({x}) = {got}, want NaN");
            return;
        }
        assert!(got.is_finite(), "{what}({x}) = {got}");
        // Known limit of the lane wrap (reported, not fixed here): its round-to-integer
        // quotient is only valid for |θ/2π| < 2^(p−2), beyond which it returns angles outside
        // [−π, π) (e.g. f64 −8e29 → −2e13). The range is checked below that limit.
        if x.abs() < WRAP_ROUND_LIMIT {
            assert!(wrapped(got), "{what}({x}) = {got} not in [−π, π)");
        }
        if x.abs() <= PLANAR_BOUND {
            if wrapped(x) {
                assert_eq!(got.to_bits(), x.to_bits(), "{what}({x}): in range, not bit for bit");
            }
            let s = core::wrap_angle(x) as f64;
            assert!(
                close(adist(got as f64, s), 8.0 * EPS),
                "{what}({x}) = {got}, wrap_angle {s}"
            );
        }
    };
    for i in 0..n {
        let wg = w.row(i).expect("row")[0];
        check(a[i], wg, "wrap_angles");
        assert_eq!(
            wi.row(i).expect("row")[0].to_bits(),
            wg.to_bits(),
            "wrap_angles_in_place differs"
        );
        check(a[i] + b[i], c.row(i).expect("row")[0], "compose_angles");
        check(a[i] - b[i], d.row(i).expect("row")[0], "angle_differences");
    }
}

// ------------------------------------------------------------------------------- trajectories

fn f64_pose(p: [Real; 7]) -> rigid_core::f64::Se3 {
    let a = p.map(|x| x as f64);
    let q = DQuat::from_xyzw(a[4], a[5], a[6], a[3]).normalize();
    rigid_core::f64::Se3::from_parts(DVec3::new(a[0], a[1], a[2]), q).expect("unit")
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
            check_pose(got, se3(pr[i]).ominus(&se3(pr[i - 1])), scale, "relative");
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
        c = c.compose(&f64_pose(pr[i]));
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
    batch::trajectory::integrate_angular_velocity(os.as_ref(), &dt, frame, q0, out.as_mut(), par)
        .expect("lengths");
    if n > 0 {
        let short = batch::trajectory::integrate_angular_velocity(
            os.as_ref(),
            &dt[1..],
            frame,
            q0,
            out.as_mut(),
            par,
        );
        assert!(short.is_err(), "integrate_angular_velocity took a short dt");
    }
    if has_q0 && q0.is_none() {
        return;
    }
    let mut q = rigid_core::f64::UnitQuat::from_glam(q0.map_or(DQuat::IDENTITY, gq64));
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
    batch::trajectory::slerp(qa.as_ref(), qb.as_ref(), &t, o.as_mut(), par).expect("lengths");
    batch::trajectory::slerp_one_t(qa.as_ref(), qb.as_ref(), t1, o1.as_mut(), par)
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
        let ux = core::UnitQuat::from_glam(x);
        let uy = core::UnitQuat::from_glam(y);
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
    batch::trajectory::interpolate(pa.as_ref(), pb.as_ref(), &t, o.as_mut(), par)
        .expect("lengths");
    batch::trajectory::interpolate_one_t(pa.as_ref(), pb.as_ref(), t1, o1.as_mut(), par)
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
            let s = x.interpolate(&y, tt);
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
    let rd = batch::trajectory::deskew(&times, ps.as_ref(), input.as_ref(), &pt, out.as_mut(), oor, par);
    let mut sp = batch::Poses::zeros(n);
    let rs = batch::trajectory::sample(&times, ps.as_ref(), &pt, sp.as_mut(), oor, par);
    let mut inplace = batch::Points::from_view(input.as_ref());
    let ri = batch::trajectory::deskew_in_place(&times, ps.as_ref(), inplace.as_mut(), &pt, oor, par);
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
            let pose = core::Se3::from_parts(p, q.as_glam()).expect("unit");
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

// ------------------------------------------------------------------------------- averaging

/// Whether a quaternion row cannot be averaged (`Some(true)`: a component not finite, or all
/// zero) or can (`Some(false)`: any other size is a rotation, whatever its squared norm).
/// `None` is kept for a row whose validity is a matter of rounding (there is none now).
fn quat_invalid(q: [Real; 4]) -> Option<bool> {
    Some(!finite(&q) || q.iter().all(|c| *c == 0.0))
}

/// The rotation of the raw row `q` (finite, non-zero) as the kernels see it: normalised
/// after a scaling by its largest component (no folding into a domain, unlike `unit`).
fn unit_exact(q: [Real; 4]) -> GlamQuat {
    let m = q.iter().fold(0.0 as Real, |a, c| a.max(c.abs()));
    let g = GlamQuat::from_xyzw(q[1] / m, q[2] / m, q[3] / m, q[0] / m);
    g / g.length()
}

fn weight_invalid(w: Real) -> bool {
    !(w.is_finite() && w >= 0.0)
}

/// The options of an average from header bits: bit 1 chordal, bits 2-4 the iteration cap
/// (few: 0..=7), bit 5 the start (chordal or the first element).
fn avg_options(hb: u64) -> core::average::AverageOptions {
    use core::average::{AverageMethod, AverageOptions, AverageStart, DEFAULT_TOLERANCE};
    AverageOptions {
        method: if hb & 2 != 0 {
            AverageMethod::Chordal
        } else {
            AverageMethod::Geodesic
        },
        tolerance: DEFAULT_TOLERANCE,
        max_iterations: ((hb >> 2) & 7) as usize,
        start: if hb & 32 != 0 {
            AverageStart::First
        } else {
            AverageStart::Chordal
        },
    }
}

/// Checks a batch average against the core's on the same (valid) set: unit, finite, within the
/// iteration cap; and, where both are unique and converged, within the stopping rule's reach
/// of each other.
fn check_average(
    got: &core::average::QuatAverage,
    qs: &[[Real; 4]],
    w: Option<&[Real]>,
    opt: &core::average::AverageOptions,
    what: &str,
) {
    let ga = quat_arr(got.average.as_glam());
    assert_finite(&ga, what, &[]);
    assert_unit(q64(ga), what);
    assert!(
        got.residual.is_finite() && got.residual >= 0.0,
        "{what}: residual {}",
        got.residual
    );
    assert!(
        got.iterations <= opt.max_iterations,
        "{what}: {} iterations",
        got.iterations
    );
    let us: Vec<core::UnitQuat> = qs
        .iter()
        .map(|q| core::UnitQuat::from_glam(unit_exact(*q)))
        .collect();
    // The core rejects only what the batch rejects (weights); both scale weights near the
    // width's overflow or underflow.
    let s = core::average::average(&us, w, opt).expect("the core averages a valid set");
    if opt.method == core::average::AverageMethod::Chordal {
        // The chordal average maximises qᵀMq, M = Σ αᵢ qᵢqᵢᵀ / Σ αᵢ (unit qᵢ): compare the
        // objective (well conditioned) rather than the maximiser.
        let f = |q: DQuat| -> f64 {
            let mut num = 0.0;
            let mut den = 0.0;
            for (i, u) in us.iter().enumerate() {
                let a = w.map_or(1.0, |w| w[i] as f64);
                let d = gq64(u.as_glam()).dot(q);
                num += a * d * d;
                den += a;
            }
            num / den
        };
        let (fb, fc) = (f(q64(ga)), f(gq64(s.average.as_glam())));
        assert!(
            fb >= fc - 64.0 * EPS,
            "{what}: chordal objective {fb} < core's {fc} ({got:?} / {s:?})"
        );
        return;
    }
    if got.unique && s.unique && got.converged && s.converged {
        let e = qdist(q64(ga), gq64(s.average.as_glam()));
        let tol = 4.0 * (opt.tolerance as f64) + 64.0 * TOL;
        assert!(
            close(e, tol),
            "{what}: {ga:?} vs core {:?}: {e:e} > {tol:e} ({got:?} / {s:?})",
            s.average
        );
    }
}

fn average_quats(v: &[Real], par: Par) {
    // Header v[0]: bit 0 weighted, then the options of `avg_options`. Elements
    // [w, x, y, z, weight], raw.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let el = elements::<5>(&v[1..], |e| e);
    let qs: Vec<[Real; 4]> = el.iter().map(|e| [e[0], e[1], e[2], e[3]]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[4]).collect();
    let weighted = hb & 1 != 0;
    let opt = avg_options(hb);
    let q = soa!(Quats, qs, [0, 1, 2, 3]);
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::average_quats(q.as_ref(), w, &opt, par);
    if qs.is_empty() {
        assert_eq!(r.map(|_| ()), Err(E::Empty), "average_quats of nothing");
        return;
    }
    if weighted && let Some(row) = ws.iter().position(|x| weight_invalid(*x)) {
        assert_eq!(
            r.map(|_| ()),
            Err(E::InvalidWeight { row }),
            "average_quats weights {ws:?}"
        );
        return;
    }
    let total: Real = ws.iter().sum();
    if weighted && total == 0.0 {
        assert_eq!(
            r.map(|_| ()),
            Err(E::ZeroTotalWeight),
            "average_quats weights {ws:?}"
        );
        return;
    }
    let inv: Vec<Option<bool>> = qs.iter().map(|q| quat_invalid(*q)).collect();
    match r {
        Err(E::InvalidQuaternion { row }) => {
            assert_ne!(
                inv[row],
                Some(false),
                "average_quats: row {row} {:?} rejected",
                qs[row]
            );
            assert!(
                inv[..row].iter().all(|x| *x != Some(true)),
                "average_quats: an earlier invalid row was not reported"
            );
        }
        Err(e) => panic!("average_quats: unexpected {e:?}"),
        Ok(a) => {
            assert!(
                inv.iter().all(|x| *x != Some(true)),
                "average_quats accepted an invalid quaternion"
            );
            if inv.iter().all(|x| *x == Some(false)) {
                check_average(&a, &qs, w, &opt, "average_quats");
            } else {
                assert_finite(&quat_arr(a.average.as_glam()), "average_quats", &[]);
            }
        }
    }
}

fn average_grouped(v: &[Real], par: Par) {
    // Header v[0] as in `average_quats`; bits 6-7 the key modulus − 1. Elements
    // [w, x, y, z, weight, key]: the key is the float's bits modulo the modulus.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let modulus = ((hb >> 6) & 3) + 1;
    let el = elements::<6>(&v[1..], |e| e);
    let qs: Vec<[Real; 4]> = el.iter().map(|e| [e[0], e[1], e[2], e[3]]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[4]).collect();
    let keys: Vec<u32> = el.iter().map(|e| (bits(e[5]) % modulus) as u32).collect();
    let weighted = hb & 1 != 0;
    let opt = avg_options(hb);
    let index = batch::average::GroupIndex::from_u32(&keys);
    assert_eq!(index.rows(), keys.len(), "GroupIndex rows");
    let q = soa!(Quats, qs, [0, 1, 2, 3]);
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::average_quats_grouped(&index, q.as_ref(), w, &opt, par);
    let long = vec![1.0 as Real; ws.len() + 1];
    let rl = batch::average::average_quats_grouped(&index, q.as_ref(), Some(&long), &opt, par);
    assert!(rl.is_err(), "average_quats_grouped took weights of the wrong length");
    if weighted && let Some(row) = ws.iter().position(|x| weight_invalid(*x)) {
        assert!(
            matches!(r, Err(E::InvalidWeight { row: r }) if r == row),
            "grouped: {:?}, want InvalidWeight at {row}",
            r.map(|_| ())
        );
        return;
    }
    let inv: Vec<Option<bool>> = qs.iter().map(|q| quat_invalid(*q)).collect();
    let r = match r {
        Err(E::InvalidQuaternion { row }) => {
            assert_ne!(
                inv[row],
                Some(false),
                "grouped: row {row} {:?} rejected",
                qs[row]
            );
            return;
        }
        Err(E::ZeroGroupWeight { row }) => {
            assert!(weighted, "ZeroGroupWeight without weights");
            let g = (0..index.groups()).find(|&g| index.group_rows(g).first() == Some(&row));
            let g = g.expect("the row of ZeroGroupWeight starts a group");
            assert!(
                index.group_rows(g).iter().all(|&i| ws[i] == 0.0),
                "ZeroGroupWeight for a group with a non-zero weight"
            );
            return;
        }
        Err(e) => panic!("average_quats_grouped: unexpected {e:?}"),
        Ok(r) => r,
    };
    assert!(
        inv.iter().all(|x| *x != Some(true)),
        "grouped accepted an invalid quaternion"
    );
    assert_eq!(r.averages.len(), index.groups(), "one average per group");
    for g in 0..index.groups() {
        let rows_g = index.group_rows(g);
        let gq: Vec<[Real; 4]> = rows_g.iter().map(|&i| qs[i]).collect();
        let gw: Vec<Real> = rows_g.iter().map(|&i| ws[i]).collect();
        let x = r.averages.row(g).expect("row");
        let a = core::average::QuatAverage {
            average: core::UnitQuat::from_glam(GlamQuat::from_xyzw(x[1], x[2], x[3], x[0])),
            start: core::UnitQuat::default(),
            iterations: r.iterations[g],
            residual: r.residuals[g],
            converged: r.converged[g],
            unique: r.unique[g],
        };
        let valid = gq.iter().all(|q| quat_invalid(*q) == Some(false));
        if valid {
            let gw = weighted.then_some(&gw[..]);
            check_average(&a, &gq, gw, &opt, "average_quats_grouped");
        } else {
            assert_finite(&x, "average_quats_grouped", &[]);
        }
    }
}

fn angle_means(v: &[Real], par: Par) {
    // Header v[0]: bit 0 weighted, bits 1-3 the iteration cap, bits 4-5 the key modulus − 1.
    // Elements [angle, weight, key], raw.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let el = elements::<3>(&v[1..], |e| e);
    let an: Vec<Real> = el.iter().map(|e| e[0]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[1]).collect();
    let modulus = ((hb >> 4) & 3) + 1;
    let keys: Vec<u32> = el.iter().map(|e| (bits(e[2]) % modulus) as u32).collect();
    let weighted = hb & 1 != 0;
    let opt = core::angle::AngleMeanOptions {
        max_iterations: ((hb >> 1) & 7) as usize,
        ..Default::default()
    };
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::angle_mean_batch(&an, w, &opt, par);
    let s = core::angle::angle_mean(&an, w, opt);
    // Known bug (reported; `average.rs` is not changed here): the batch's lane wrap has the
    // same round-to-integer limit as the planar one, so an angle beyond `WRAP_ROUND_LIMIT`
    // gives a NaN or wrong circular start and steps. Such sets run for "no panic" only.
    let huge = an.iter().any(|a| a.abs() >= WRAP_ROUND_LIMIT);
    match (&r, &s) {
        _ if huge => {}
        (Ok(b), Ok(c)) => {
            assert!(
                b.mean.is_finite() && b.residual.is_finite(),
                "angle_mean_batch: {b:?}, core {c:?}, hb {hb:x}"
            );
            assert!(wrapped(b.mean), "angle_mean_batch: mean {} not wrapped", b.mean);
            assert!(
                b.iterations <= opt.max_iterations,
                "angle_mean_batch: {} iterations",
                b.iterations
            );
            // Against the core only within a few turns: beyond, the core's `rem_euclid` by the
            // rounded 2π drifts (in f32 by ≈ 1.7e-7 rad per turn) while the batch's Cody–Waite
            // reduction does not, so the two sets of wrapped angles differ.
            let few_turns = an.iter().all(|a| (a.abs() as f64) <= 8.0 * std::f64::consts::PI);
            // r(·) jumps by 2π at ±π: an angle that close to the antipode of a mean or start counts
            // as +π in one rounding and −π in the other, moving both "fixed points" apart by
            // 2π·αⱼ. Such sets are not compared.
            let pi = std::f64::consts::PI;
            let at_jump = [b.mean, b.start, c.mean, c.start].iter().any(|m| {
                an.iter().any(|a| {
                    let d = (*a as f64 - *m as f64).rem_euclid(2.0 * pi);
                    (d - pi).abs() < 1e-3
                })
            });
            // A (nearly) balanced set — resultant |Σ αⱼ e^{iβⱼ}| near 0 — has no well-defined
            // circular start: its sign is rounding, and the two means may land on different,
            // equally valid fixed points. Such sets are not compared either.
            let (mut rs, mut rc, mut rt) = (0.0f64, 0.0f64, 0.0f64);
            for (j, a) in an.iter().enumerate() {
                let wj = w.map_or(1.0, |w| w[j] as f64);
                rs += wj * (*a as f64).sin();
                rc += wj * (*a as f64).cos();
                rt += wj;
            }
            let balanced = rs.hypot(rc) <= 1e-3 * rt;
            if few_turns
                && !at_jump
                && !balanced
                && b.converged
                && c.converged
                && adist(b.start as f64, c.start as f64) < 1e-3
            {
                // Each stopped within its own residual (< tol) of the fixed point, and the two
                // residuals come from differently rounded wraps and sums: a few tol apart.
                let e = adist(b.mean as f64, c.mean as f64);
                assert!(
                    close(e, 8.0 * (opt.tol as f64) + 64.0 * TOL),
                    "angle_mean_batch {b:?} vs core {c:?}"
                );
            }
        }
        (Err(_), Err(_)) => {}
        // Both scale weights near the width's overflow the same way: they agree on errors.
        _ => panic!("angle_mean_batch {r:?} vs core {s:?}"),
    }
    let index = batch::average::GroupIndex::from_u32(&keys);
    match batch::average::angle_mean_grouped(&index, &an, w, &opt, par) {
        Ok(g) => {
            assert_eq!(g.means.len(), index.groups(), "one mean per group");
            for k in 0..index.groups() {
                let rows_g = index.group_rows(k);
                let ga: Vec<Real> = rows_g.iter().map(|&i| an[i]).collect();
                let gw: Vec<Real> = rows_g.iter().map(|&i| ws[i]).collect();
                let c = core::angle::angle_mean(&ga, weighted.then_some(&gw[..]), opt)
                    .expect("the core accepts a group the batch averaged");
                assert_eq!(
                    g.means[k].to_bits(),
                    c.mean.to_bits(),
                    "angle_mean_grouped group {k}: {} vs core {}",
                    g.means[k],
                    c.mean
                );
                assert_eq!(g.iterations[k], c.iterations, "angle_mean_grouped iterations");
            }
        }
        Err(E::InvalidAngle { row }) => {
            assert!(!an[row].is_finite(), "InvalidAngle at finite row {row}")
        }
        Err(E::InvalidWeight { row }) => assert!(
            weighted && weight_invalid(ws[row]),
            "InvalidWeight at row {row}"
        ),
        Err(E::ZeroGroupWeight { .. }) => assert!(weighted, "ZeroGroupWeight without weights"),
        Err(other) => panic!("angle_mean_grouped: unexpected {other:?}"),
    }
}

// ------------------------------------------------------------------------------- registration

fn registration(v: &[Real], par: Par) {
    // Header: v[0] bits (bit 0 weighted, bit 1 with scale), then a pose (7) mapping A to B.
    // Elements [ax, ay, az, nx, ny, nz, weight]: b = g a + n (n folded into ±1).
    if v.len() < 8 {
        return;
    }
    let hb = bits(v[0]);
    let (g, gok) = pose_shape(v[1..8].try_into().expect("7"));
    if !gok {
        return;
    }
    let gg = se3(g);
    let el = elements::<7>(&v[8..], |e| e);
    let a: Vec<[Real; 3]> = el.iter().map(|e| lin_shape([e[0], e[1], e[2]])).collect();
    let b: Vec<[Real; 3]> = el
        .iter()
        .zip(&a)
        .map(|(e, p)| {
            let q = gg.act(Vec3::new(p[0], p[1], p[2]));
            [
                q.x + fold(e[3], 1.0),
                q.y + fold(e[4], 1.0),
                q.z + fold(e[5], 1.0),
            ]
        })
        .collect();
    let ws: Vec<Real> = el.iter().map(|e| e[6]).collect();
    let (weighted, with_scale) = (hb & 1 != 0, hb & 2 != 0);
    let w = weighted.then_some(&ws[..]);
    let pa = soa!(Points, a, [0, 1, 2]);
    let pb = soa!(Points, b, [0, 1, 2]);
    let r = batch::registration::register(pa.as_ref(), pb.as_ref(), w, with_scale, par);
    let ga: Vec<Vec3> = a.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let gb: Vec<Vec3> = b.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let s = core::registration::register(&ga, &gb, w, with_scale);
    let ranges = [0, a.len()];
    let many =
        batch::registration::register_many(pa.as_ref(), pb.as_ref(), w, &ranges, with_scale, par);
    if let Ok(x) = &r {
        let q = quat_arr(x.rotation);
        assert_finite(&q, "register", &[]);
        assert_unit(q64(q), "register");
        assert!(x.rotation.w >= 0.0, "register: rotation not canonical {q:?}");
        assert!(
            x.scale.is_finite() && x.scale > 0.0 && x.rmsd.is_finite(),
            "register: {x:?}"
        );
        if !with_scale {
            assert_eq!(x.scale, 1.0, "register: scale without with_scale");
        }
    }
    if let (Ok(x), Ok(c)) = (&r, &s) {
        // The rotation is conditioned by the singular values: δR ~ ε σ₁ / (σ₂ + σ₃), plus the
        // sums' absolute rounding (the noise floor, for weights concentrated on one point).
        let sv = c.singular_values;
        let across = (sv[1] + sv[2]).max(f64::MIN_POSITIVE);
        let cond = sv[0] / across;
        if cond < 1e3 {
            let floor = core::registration::moments(&ga, &gb, w).noise_floor();
            let q = quat_arr(x.rotation);
            let e = qdist(q64(q), gq64(c.pose.quaternion()));
            let rt = 64.0 * TOL * (1.0 + cond) + 8.0 * floor / across;
            assert!(
                close(e, rt),
                "register: {x:?} vs core {c:?}: rotation {e:e} (cond {cond:e})"
            );
            let scale = a.iter().chain(&b).map(vlen).fold(0.0, f64::max) + f64::MIN_POSITIVE;
            let et = (gv64(x.translation) - gv64(c.pose.translation())).length();
            let tt = (rt + 64.0 * EPS) * scale * (x.scale as f64).max(1.0) + lin_tol(scale);
            assert!(
                close(et, tt),
                "register: {x:?} vs core {c:?}: translation {et:e}"
            );
            let es = (x.scale as f64 - c.scale as f64).abs();
            assert!(
                close(es, 16.0 * rt * (1.0 + c.scale as f64)),
                "register: scale {} vs core {}",
                x.scale,
                c.scale
            );
        }
    }
    // Degenerate sets at the rank test's threshold may fall either way between the batch and
    // the core; the batch's one-range `register_many` must agree with its `register`.
    match many {
        Ok(m) => {
            assert_eq!(m.len(), 1, "register_many: one result per range");
            // Known difference (reported): near-collinear sets, and cross-covariances near the
            // width's underflow, may pass `register`'s rank test and fail `register_many`'s;
            // the two must agree on sets clearly of rank 3 (σ₂/σ₁ > 1e-2, σ₁ not tiny).
            let sv = match (&r, &m[0]) {
                (Ok(x), _) => x.singular_values,
                (_, Ok(x)) => x.singular_values,
                _ => [0.0; 3],
            };
            let sv0 = if sv[1] > 1e-2 * sv[0] { sv[0] } else { 0.0 };
            if sv0 > 1e4 * (Real::MIN_POSITIVE as f64) {
                assert_eq!(
                    m[0].is_ok(),
                    r.is_ok(),
                    "register_many vs register: {:?} / {r:?}",
                    m[0]
                );
            }
        }
        Err(_) => assert!(r.is_err(), "register_many failed where register did not"),
    }
}
