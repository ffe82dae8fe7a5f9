//! Cross-width checks of SO(3) and quaternions through the public paths: the f32 build must
//! agree with the f64 build to f32 accuracy.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rigid_core::{f32 as s, f64 as d};

#[test]
fn f32_agrees_with_f64() {
    let mut rng = StdRng::seed_from_u64(42);
    for _ in 0..500 {
        let qd = d::quat::UnitQuat::random(&mut rng);
        let [w, x, y, z] = qd.to_wxyz();
        let qs = s::quat::UnitQuat::try_from_wxyz(w as f32, x as f32, y as f32, z as f32).unwrap();
        // log agrees (rotation vectors; away from π the sign is unique).
        let ld = qd.log().0;
        let ls = qs.log().0;
        if ld.length() < 3.1 {
            let diff = (ld - glam::DVec3::new(ls.x as f64, ls.y as f64, ls.z as f64)).length();
            assert!(diff < 2e-6, "{diff}");
        }
        // Matrices agree entry-wise.
        let rd = d::so3::So3::exp(d::so3::So3Tangent(ld)).to_rows();
        let rs = s::so3::So3::exp(s::so3::So3Tangent(ls)).to_rows();
        for i in 0..3 {
            for j in 0..3 {
                assert!((rd[i][j] - rs[i][j] as f64).abs() < 2e-6);
            }
        }
        // Projection of the rounded-to-f32 matrix stays a rotation close to the original.
        let p =
            s::so3::So3::project_matrix(s::so3::So3::from_rows_unchecked(rs).to_matrix()).unwrap();
        assert!(p.is_valid(1e-5));
    }
}
