//! A fixed amount of work for one pose kernel, for instruction counts that do not depend on
//! the load of the machine: `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! target/release/examples/kernel_instructions OP WIDTH REPS` with OP one of compose, inverse,
//! exp, log, act, relative, accumulate, WIDTH f32 or f64; 8192 random unit poses, REPS serial
//! calls. The instructions per row are the difference of the totals at REPS = 20 and 0, over
//! 20 · 8192 (BENCHMARKS.md, "Instructions per row").
#![allow(missing_docs)]
use std::hint::black_box;
macro_rules! width {
    ($name:ident, $w:ident, $R:ty) => {
        fn $name(op: &str, n: usize, reps: usize) {
            use rigid_batch::Par;
            use rigid_batch::$w::{Points, Poses, Twists, se3, trajectory};
            type R = $R;
            let mut s: u64 = 0x9E3779B97F4A7C15;
            let mut rnd = || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) as R
            };
            let mut cols: Vec<Vec<R>> = vec![Vec::with_capacity(n); 7];
            for _ in 0..n {
                let (w, x, y, z) = (rnd(), rnd(), rnd(), rnd());
                let m = ((w as f64) * (w as f64)
                    + (x as f64) * (x as f64)
                    + (y as f64) * (y as f64)
                    + (z as f64) * (z as f64))
                    .sqrt();
                let q = [w as f64 / m, x as f64 / m, y as f64 / m, z as f64 / m];
                let t = [rnd(), rnd(), rnd()];
                for k in 0..3 {
                    cols[k].push(t[k]);
                }
                for k in 0..4 {
                    cols[3 + k].push(q[k] as R);
                }
            }
            let c = |k: usize| cols[k].clone();
            let a = Poses::from_vecs(c(0), c(1), c(2), c(3), c(4), c(5), c(6)).unwrap();
            let b = Poses::from_vecs(c(2), c(0), c(1), c(4), c(5), c(6), c(3)).unwrap();
            let p = Points::from_vecs(c(0), c(1), c(2)).unwrap();
            let z = Twists::from_vecs(c(0), c(1), c(2), c(4), c(5), c(6)).unwrap();
            let mut po = Poses::zeros(n);
            let mut pt = Points::zeros(n);
            let mut tw = Twists::zeros(n);
            let par = Par::Seq;
            for _ in 0..reps {
                match op {
                    "compose" => se3::compose(a.as_ref(), b.as_ref(), po.as_mut(), par).unwrap(),
                    "inverse" => se3::inverse(a.as_ref(), po.as_mut(), par).unwrap(),
                    "exp" => se3::exp(z.as_ref(), po.as_mut(), par).unwrap(),
                    "log" => se3::log(a.as_ref(), tw.as_mut(), par).unwrap(),
                    "act" => se3::act(a.as_ref(), p.as_ref(), pt.as_mut(), par).unwrap(),
                    "relative" => trajectory::relative(a.as_ref(), po.as_mut(), par).unwrap(),
                    "accumulate" => trajectory::accumulate(a.as_ref(), po.as_mut(), par).unwrap(),
                    _ => panic!("op"),
                }
                black_box((&po, &pt, &tw));
            }
        }
    };
}
width!(run32, f32, f32);
width!(run64, f64, f64);
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let reps: usize = a[3].parse().unwrap();
    if a[2] == "f32" {
        run32(&a[1], 8192, reps)
    } else {
        run64(&a[1], 8192, reps)
    }
}
