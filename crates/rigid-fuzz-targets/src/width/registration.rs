// Point-set registration: Kabsch / Umeyama against the f64 core (op 33).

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
        let q = quat_arr(x.pose.quaternion());
        assert_finite(&q, "register", &[]);
        assert_unit(q64(q), "register");
        assert!(x.pose.quaternion().w >= 0.0, "register: rotation not canonical {q:?}");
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
            let q = quat_arr(x.pose.quaternion());
            let e = qdist(q64(q), gq64(c.pose.quaternion()));
            let rt = 64.0 * TOL * (1.0 + cond) + 8.0 * floor / across;
            assert!(
                close(e, rt),
                "register: {x:?} vs core {c:?}: rotation {e:e} (cond {cond:e})"
            );
            let scale = a.iter().chain(&b).map(vlen).fold(0.0, f64::max) + f64::MIN_POSITIVE;
            let et = (gv64(x.pose.translation()) - gv64(c.pose.translation())).length();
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
