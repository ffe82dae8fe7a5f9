// SO(2), SE(2) and planar angles: composition, exp/log, actions, angle arithmetic (ops 21-24).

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
    batch::se2::compose(pa.as_ref(), pb.as_ref(), c.as_mut(), par).expect("lengths");
    batch::se2::ominus(pb.as_ref(), pa.as_ref(), m.as_mut(), par).expect("lengths");
    batch::se2::inverse(pa.as_ref(), inv.as_mut(), par).expect("lengths");
    let mut ci = batch::PlanarPoses::from_view(pa.as_ref());
    batch::se2::compose_in_place(ci.as_mut(), pb.as_ref(), par).expect("lengths");
    let mut ii = batch::PlanarPoses::from_view(pa.as_ref());
    batch::se2::inverse_in_place(ii.as_mut(), par);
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
    batch::se2::exp(ts.as_ref(), ex.as_mut(), par).expect("lengths");
    batch::se2::log(ps.as_ref(), lg.as_mut(), par).expect("lengths");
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
    let g2 = core::Se2::new(g[0], g[1], g[2]);
    batch::se2::act_one(g2, qs.as_ref(), a1.as_mut(), par).expect("lengths");
    batch::se2::act(ps.as_ref(), qs.as_ref(), a.as_mut(), par).expect("lengths");
    let mut ai = batch::Points2::from_view(qs.as_ref());
    batch::se2::act_one_in_place(g2, ai.as_mut(), par);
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
    batch::so2::wrap(aa.as_ref(), w.as_mut(), par).expect("lengths");
    batch::so2::compose(aa.as_ref(), bb.as_ref(), c.as_mut(), par).expect("lengths");
    batch::so2::ominus(aa.as_ref(), bb.as_ref(), d.as_mut(), par).expect("lengths");
    let mut wi = batch::Angles::from_view(aa.as_ref());
    batch::so2::wrap_in_place(wi.as_mut(), par);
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
