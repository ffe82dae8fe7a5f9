//! `rigid._rigid._time_kernel`: the time of one batch kernel called from Rust on one thread,
//! the reference `bench/compare.py` holds the bindings' calls against (the call overhead of the
//! package is the binding's time over this one, on the same data and layout).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rigid_batch::Par;
use rigid_batch::f64 as rb;
use std::time::Instant;

/// `n` values of a fixed pseudo-random sequence in [−1, 1) (the same for every call).
fn values(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// `n` unit quaternions (w, x, y, z) from [`values`] (seeds `seed..seed + 4`), as four columns:
/// the rows the binding is timed on are unit quaternions too, which the kernels read as they
/// are (other rows are normalised first, a slower path).
fn unit_quats(n: usize, seed: u64) -> [Vec<f64>; 4] {
    let mut c: [Vec<f64>; 4] = std::array::from_fn(|j| values(n, seed + j as u64));
    for i in 0..n {
        let s = (c[0][i].powi(2) + c[1][i].powi(2) + c[2][i].powi(2) + c[3][i].powi(2)).sqrt();
        for col in &mut c {
            col[i] /= s;
        }
    }
    c
}

/// Columns as packed records.
fn packed(cols: &[&[f64]]) -> Vec<f64> {
    let n = cols.first().map_or(0, |c| c.len());
    (0..n)
        .flat_map(|i| cols.iter().map(move |c| c[i]))
        .collect()
}

/// The median of `reps` timings of `f` (after one warm-up), in seconds.
fn median(reps: usize, mut f: impl FnMut() -> Result<(), String>) -> Result<f64, String> {
    f()?;
    let mut ts = Vec::with_capacity(reps);
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        f()?;
        ts.push(t.elapsed().as_secs_f64());
    }
    ts.sort_by(f64::total_cmp);
    Ok(ts[ts.len() / 2])
}

/// The median time in seconds of the f64 kernel `op` over `n` SoA rows on one thread
/// (`Par::Seq`), outputs preallocated: "quat.log", "quat.exp", "quat.from_mats",
/// "quat.to_mats" (`so3::from_quats`), "quat.compose", "quat.act" (N rotations), "se3.act" (N
/// poses), "quat.act_one" (SoA points); or, with the suffix "_interleaved", the same kernel
/// over packed C-ordered records (`rigid_batch::f64::interleaved`; "quat.act_one_interleaved"
/// is `quat::act_one_interleaved` over an (n, 3) buffer). The quaternions of compose, act,
/// se3.act and to_mats are unit (as the binding is timed on); the other inputs are values in
/// [−1, 1).
#[pyfunction]
#[pyo3(signature = (op, n, reps=7))]
pub fn _time_kernel(py: Python<'_>, op: &str, n: usize, reps: usize) -> PyResult<f64> {
    let op = op.to_string();
    py.detach(move || {
        let c: Vec<Vec<f64>> = (0..9).map(|j| values(n, j + 1)).collect();
        let (u, u2) = (unit_quats(n, 21), unit_quats(n, 31));
        let mut o: Vec<Vec<f64>> = (0..9).map(|_| vec![0.0; n]).collect();
        let e = |e: rigid_batch::LengthMismatch| e.to_string();
        let g = rigid_core::f64::quat::UnitQuat::try_from_wxyz(0.9, 0.1, -0.3, 0.2)
            .ok_or("no rotation")?;
        let [o0, o1, o2, o3, ..] = o.as_mut_slice() else {
            return Err("scratch".to_string());
        };
        match op.as_str() {
            "quat.log" => median(reps, || {
                let q = rb::QuatsRef::new(&c[0], &c[1], &c[2], &c[3]).map_err(e)?;
                let r = rb::RotVecsMut::new(o0, o1, o2).map_err(e)?;
                rb::quat::log(q, r, Par::Seq).map_err(e)
            }),
            "quat.exp" => median(reps, || {
                let r = rb::RotVecsRef::new(&c[0], &c[1], &c[2]).map_err(e)?;
                let q = rb::QuatsMut::new(o0, o1, o2, o3).map_err(e)?;
                rb::quat::exp(r, q, Par::Seq).map_err(e)
            }),
            "quat.from_mats" => median(reps, || {
                let [a, b, cc, d, ee, f, gg, h, i] = [0, 1, 2, 3, 4, 5, 6, 7, 8].map(|j| &c[j][..]);
                let m = rb::MatsRef::new(a, b, cc, d, ee, f, gg, h, i).map_err(e)?;
                let q = rb::QuatsMut::new(o0, o1, o2, o3).map_err(e)?;
                rb::quat::from_mats(m, q, Par::Seq).map_err(e)
            }),
            "quat.act_one" => median(reps, || {
                let p = rb::PointsRef::new(&c[0], &c[1], &c[2]).map_err(e)?;
                let d = rb::PointsMut::new(o0, o1, o2).map_err(e)?;
                rb::quat::act_one(g, p, d, Par::Seq).map_err(e)
            }),
            "quat.to_mats" => {
                let mut m: [Vec<f64>; 9] = std::array::from_fn(|_| vec![0.0; n]);
                median(reps, || {
                    let q = rb::QuatsRef::new(&u[0], &u[1], &u[2], &u[3]).map_err(e)?;
                    let [a, b, cc, d, ee, f, gg, h, i] = m.each_mut().map(|c| &mut c[..]);
                    let m = rb::MatsMut::new(a, b, cc, d, ee, f, gg, h, i).map_err(e)?;
                    rb::so3::from_quats(q, m, Par::Seq).map_err(e)
                })
            }
            "quat.compose" => median(reps, || {
                let a = rb::QuatsRef::new(&u[0], &u[1], &u[2], &u[3]).map_err(e)?;
                let b = rb::QuatsRef::new(&u2[0], &u2[1], &u2[2], &u2[3]).map_err(e)?;
                let q = rb::QuatsMut::new(o0, o1, o2, o3).map_err(e)?;
                rb::quat::compose(a, b, q, Par::Seq).map_err(e)
            }),
            "quat.act" => median(reps, || {
                let q = rb::QuatsRef::new(&u[0], &u[1], &u[2], &u[3]).map_err(e)?;
                let p = rb::PointsRef::new(&c[4], &c[5], &c[6]).map_err(e)?;
                let d = rb::PointsMut::new(o0, o1, o2).map_err(e)?;
                rb::quat::act(q, p, d, Par::Seq).map_err(e)
            }),
            "se3.act" => median(reps, || {
                let [w, x, y, z] = [0, 1, 2, 3].map(|j| &u[j][..]);
                let g = rb::PosesRef::new(&c[0], &c[1], &c[2], w, x, y, z).map_err(e)?;
                let p = rb::PointsRef::new(&c[6], &c[7], &c[8]).map_err(e)?;
                let d = rb::PointsMut::new(o0, o1, o2).map_err(e)?;
                rb::se3::act(g, p, d, Par::Seq).map_err(e)
            }),
            op if op.ends_with("_interleaved") && op != "quat.act_one_interleaved" => {
                interleaved(&op[..op.len() - "_interleaved".len()], n, reps)
            }
            "quat.act_one_interleaved" => {
                let src = values(3 * n, 11);
                let mut dst = vec![0.0; 3 * n];
                median(reps, || {
                    rb::quat::act_one_interleaved(g, &src, 3, 0, &mut dst, 3, 0, Par::Seq)
                        .map_err(e)
                })
            }
            other => Err(format!("unknown op {other:?}")),
        }
    })
    .map_err(PyValueError::new_err)
}

/// The median time in seconds of the interleaved kernel of `op` (as [`_time_kernel`] names
/// them) over `n` packed f64 records, output preallocated.
fn interleaved(op: &str, n: usize, reps: usize) -> Result<f64, String> {
    use rb::interleaved as il;
    let e = |e: rigid_batch::LengthMismatch| e.to_string();
    let buf = |k: usize, seed: u64| values(k * n, seed);
    let uq = |seed: u64| {
        let u = unit_quats(n, seed);
        packed(&[&u[0], &u[1], &u[2], &u[3]])
    };
    match op {
        "quat.log" => {
            let (s, mut d) = (buf(4, 1), buf(3, 0));
            median(reps, || il::quat_log(&s, &mut d, Par::Seq).map_err(e))
        }
        "quat.exp" => {
            let (s, mut d) = (buf(3, 1), buf(4, 0));
            median(reps, || il::quat_exp(&s, &mut d, Par::Seq).map_err(e))
        }
        "quat.from_mats" => {
            let (s, mut d) = (buf(9, 1), buf(4, 0));
            median(reps, || il::quat_from_mats(&s, &mut d, Par::Seq).map_err(e))
        }
        "quat.to_mats" => {
            let (s, mut d) = (uq(21), buf(9, 0));
            median(reps, || il::quat_to_mats(&s, &mut d, Par::Seq).map_err(e))
        }
        "quat.compose" => {
            let (a, b, mut d) = (uq(21), uq(31), buf(4, 0));
            median(reps, || {
                il::quat_compose(&a, &b, &mut d, Par::Seq).map_err(e)
            })
        }
        "quat.act" => {
            let (q, p, mut d) = (uq(21), buf(3, 2), buf(3, 0));
            median(reps, || il::quat_act(&q, &p, &mut d, Par::Seq).map_err(e))
        }
        "se3.act" => {
            let t = [values(n, 1), values(n, 2), values(n, 3)];
            let u = unit_quats(n, 21);
            let g = packed(&[&t[0], &t[1], &t[2], &u[0], &u[1], &u[2], &u[3]]);
            let (p, mut d) = (buf(3, 2), buf(3, 0));
            median(reps, || il::se3_act(&g, &p, &mut d, Par::Seq).map_err(e))
        }
        other => Err(format!("unknown op {other:?}_interleaved")),
    }
}
