//! `rigid average --group` on many groups: every output row against the scalar core's
//! `average::average` of that group, for integer, string and dictionary keys, both widths;
//! rows of a group scattered over several record batches.
#![allow(clippy::needless_range_loop)]

mod common;

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, BooleanArray, DictionaryArray, Int32Array, Int64Array, RecordBatch,
    StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::DataType;
use common::*;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rigid_core::f64::{So3Tangent, UnitQuat, Vec3};

/// A group key of the test data.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Key {
    I(i64),
    U(u32),
    S(String),
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum KeyType {
    Int64,
    UInt32,
    Utf8,
    /// dictionary<int32, utf8>; `shared`: one dictionary for every batch (IPC file), else a
    /// dictionary of its own per batch (IPC stream, replacement dictionaries).
    Dict {
        shared: bool,
    },
}

/// One input row: key, quaternion, weight.
struct Row {
    key: Key,
    q: [f64; 4],
    w: f64,
}

/// `groups` groups of 1–20 rows around random centres (some signs flipped, some zero weights,
/// never all zero in a group), rows shuffled.
fn data(kt: KeyType, groups: usize, seed: u64) -> Vec<Row> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut keys: Vec<Key> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    while keys.len() < groups {
        let k = match kt {
            KeyType::Int64 => Key::I(rng.random_range(-1_000_000_000_000i64..1_000_000_000_000)),
            KeyType::UInt32 => Key::U(rng.random()),
            KeyType::Utf8 | KeyType::Dict { .. } => {
                let len = rng.random_range(1..12);
                let s: String = (0..len)
                    .map(|_| {
                        let c = rng.random_range(0..40u8);
                        match c {
                            0..26 => char::from(b'a' + c),
                            26..36 => char::from(b'0' + c - 26),
                            36 => 'é',
                            37 => 'Z',
                            38 => '_',
                            _ => '€',
                        }
                    })
                    .collect();
                Key::S(s)
            }
        };
        if seen.insert(k.clone()) {
            keys.push(k);
        }
    }
    let mut rows = Vec::new();
    for k in keys {
        let c = loop {
            let v: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 0.1 {
                break UnitQuat::try_from_wxyz(v[0], v[1], v[2], v[3]).unwrap();
            }
        };
        let size = rng.random_range(1..=20usize);
        let spread = rng.random_range(0.01..0.4);
        let first = rows.len();
        for _ in 0..size {
            let e = Vec3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
            let mut q = c.compose(UnitQuat::exp(So3Tangent(e))).to_wxyz();
            if rng.random_bool(0.3) {
                q = q.map(|v| -v);
            }
            let w = if rng.random_bool(0.1) {
                0.0
            } else {
                rng.random_range(0.05..3.0)
            };
            rows.push(Row {
                key: k.clone(),
                q,
                w,
            });
        }
        if rows[first..].iter().all(|r| r.w == 0.0) {
            rows[first].w = 1.0;
        }
    }
    rows.shuffle(&mut rng);
    rows
}

/// The rows in uneven batches (one of them empty).
fn batches(rows: &[Row], kt: KeyType, f32: bool, seed: u64) -> Vec<RecordBatch> {
    let mut rng = StdRng::seed_from_u64(seed ^ 0x5eed);
    let n = rows.len();
    let mut cuts: Vec<usize> = (0..6).map(|_| rng.random_range(0..=n)).collect();
    cuts.extend([0, n, cuts[0]]);
    cuts.sort_unstable();
    // One dictionary for the file format: every key once, in a shuffled order, plus an
    // unused entry.
    let mut all: Vec<String> = rows
        .iter()
        .map(|r| match &r.key {
            Key::S(s) => s.clone(),
            _ => String::new(),
        })
        .collect::<std::collections::HashSet<_>>()
        .into_iter()
        .collect();
    all.sort();
    all.shuffle(&mut rng);
    all.push("never used".to_owned());
    let shared_values = Arc::new(StringArray::from(all.clone()));
    let shared_ids: HashMap<&str, i32> = all
        .iter()
        .enumerate()
        .map(|(i, s)| (s.as_str(), i as i32))
        .collect();
    cuts.windows(2)
        .map(|w| {
            let r = &rows[w[0]..w[1]];
            let key: ArrayRef = match kt {
                KeyType::Int64 => Arc::new(Int64Array::from_iter_values(r.iter().map(|x| {
                    let Key::I(k) = x.key else { unreachable!() };
                    k
                }))),
                KeyType::UInt32 => Arc::new(UInt32Array::from_iter_values(r.iter().map(|x| {
                    let Key::U(k) = x.key else { unreachable!() };
                    k
                }))),
                KeyType::Utf8 => Arc::new(StringArray::from_iter_values(r.iter().map(|x| {
                    let Key::S(k) = &x.key else { unreachable!() };
                    k.clone()
                }))),
                KeyType::Dict { shared: true } => {
                    let ids = Int32Array::from_iter_values(r.iter().map(|x| {
                        let Key::S(k) = &x.key else { unreachable!() };
                        shared_ids[k.as_str()]
                    }));
                    Arc::new(DictionaryArray::<Int32Type>::new(
                        ids,
                        shared_values.clone(),
                    ))
                }
                KeyType::Dict { shared: false } => {
                    // This batch's keys only, in reverse order of first appearance.
                    let mut local: Vec<&str> = Vec::new();
                    let mut id: HashMap<&str, i32> = HashMap::new();
                    for x in r {
                        let Key::S(k) = &x.key else { unreachable!() };
                        id.entry(k.as_str()).or_insert_with(|| {
                            local.push(k.as_str());
                            0
                        });
                    }
                    local.reverse();
                    for (i, s) in local.iter().enumerate() {
                        id.insert(s, i as i32);
                    }
                    let ids = Int32Array::from_iter_values(r.iter().map(|x| {
                        let Key::S(k) = &x.key else { unreachable!() };
                        id[k.as_str()]
                    }));
                    Arc::new(DictionaryArray::<Int32Type>::new(
                        ids,
                        Arc::new(StringArray::from(local)),
                    ))
                }
            };
            let c = |k: usize| -> ArrayRef {
                let v: Vec<f64> = r.iter().map(|x| x.q[k]).collect();
                if f32 {
                    f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
                } else {
                    f64s(&v)
                }
            };
            let w: Vec<f64> = r.iter().map(|x| x.w).collect();
            batch(vec![
                ("g", key),
                ("qw", c(0)),
                ("qx", c(1)),
                ("qy", c(2)),
                ("qz", c(3)),
                ("w", f64s(&w)),
            ])
        })
        .collect()
}

/// The reference of one group in the input's width, as (average in f64, iterations,
/// residual, converged, unique).
fn reference(
    members: &[&Row],
    f32: bool,
    weighted: bool,
    chordal: bool,
) -> ([f64; 4], usize, f64, bool, bool) {
    if f32 {
        use rigid_core::f32::average::{AverageMethod, AverageOptions, average};
        let q: Vec<rigid_core::f32::UnitQuat> = members
            .iter()
            .map(|r| {
                let v = r.q.map(|x| x as f32);
                rigid_core::f32::UnitQuat::try_from_wxyz(v[0], v[1], v[2], v[3]).unwrap()
            })
            .collect();
        let w: Vec<f32> = members.iter().map(|r| r.w as f32).collect();
        let opts = AverageOptions {
            method: if chordal {
                AverageMethod::Chordal
            } else {
                AverageMethod::Geodesic
            },
            ..AverageOptions::default()
        };
        let r = average(&q, weighted.then_some(w.as_slice()), &opts).unwrap();
        (
            r.average.to_wxyz().map(f64::from),
            r.iterations,
            f64::from(r.residual),
            r.converged,
            r.unique,
        )
    } else {
        use rigid_core::f64::average::{AverageMethod, AverageOptions, average};
        let q: Vec<UnitQuat> = members
            .iter()
            .map(|r| UnitQuat::try_from_wxyz(r.q[0], r.q[1], r.q[2], r.q[3]).unwrap())
            .collect();
        let w: Vec<f64> = members.iter().map(|r| r.w).collect();
        let opts = AverageOptions {
            method: if chordal {
                AverageMethod::Chordal
            } else {
                AverageMethod::Geodesic
            },
            ..AverageOptions::default()
        };
        let r = average(&q, weighted.then_some(w.as_slice()), &opts).unwrap();
        (
            r.average.to_wxyz(),
            r.iterations,
            r.residual,
            r.converged,
            r.unique,
        )
    }
}

/// The output key column as test keys.
fn out_keys(b: &[RecordBatch], kt: KeyType) -> Vec<Key> {
    let mut out = Vec::new();
    for b in b {
        let a = b.column_by_name("g").unwrap();
        match kt {
            KeyType::Int64 => {
                assert_eq!(a.data_type(), &DataType::Int64);
                let a = a.as_any().downcast_ref::<Int64Array>().unwrap();
                out.extend(a.values().iter().map(|&k| Key::I(k)));
            }
            KeyType::UInt32 => {
                assert_eq!(a.data_type(), &DataType::UInt32);
                let a = a.as_any().downcast_ref::<UInt32Array>().unwrap();
                out.extend(a.values().iter().map(|&k| Key::U(k)));
            }
            KeyType::Utf8 | KeyType::Dict { .. } => {
                assert_eq!(a.data_type(), &DataType::Utf8);
                let a = a.as_any().downcast_ref::<StringArray>().unwrap();
                out.extend(a.iter().map(|k| Key::S(k.unwrap().to_owned())));
            }
        }
    }
    out
}

fn bools(b: &[RecordBatch], name: &str) -> Vec<bool> {
    b.iter()
        .flat_map(|b| {
            let a = b.column_by_name(name).unwrap();
            let a = a.as_any().downcast_ref::<BooleanArray>().unwrap();
            a.iter().map(Option::unwrap).collect::<Vec<_>>()
        })
        .collect()
}

fn iterations(b: &[RecordBatch]) -> Vec<u64> {
    b.iter()
        .flat_map(|b| {
            let a = b.column_by_name("iterations").unwrap();
            let a = a.as_any().downcast_ref::<UInt64Array>().unwrap();
            a.values().to_vec()
        })
        .collect()
}

/// Runs `rigid average --group g` and checks every output row against the core.
fn check(kt: KeyType, f32: bool, weighted: bool, chordal: bool, seed: u64) {
    let t = Tmp::new();
    let rows = data(kt, 3000, seed);
    let bs = batches(&rows, kt, f32, seed);
    assert!(bs.len() >= 6 && bs.iter().any(|b| b.num_rows() == 0));
    let input = if kt == (KeyType::Dict { shared: false }) {
        let p = t.path("r.arrows");
        std::fs::write(&p, stream_bytes(&bs[0].schema(), &bs)).unwrap();
        p
    } else {
        let p = t.path("r.arrow");
        write_file(&p, &bs[0].schema(), &bs);
        p
    };
    let out = t.path("avg.arrow");
    let mut args = vec!["average", &input, &out, "--group", "g"];
    if weighted {
        args.extend(["--weight", "w"]);
    }
    if chordal {
        args.extend(["--method", "chordal"]);
    }
    ok(&rigid(&args));
    let (s, got) = read(&out);
    let float = if f32 {
        DataType::Float32
    } else {
        DataType::Float64
    };
    for name in ["qw", "qx", "qy", "qz", "residual"] {
        assert_eq!(s.field_with_name(name).unwrap().data_type(), &float);
    }
    let mut groups: BTreeMap<Key, Vec<&Row>> = BTreeMap::new();
    for r in &rows {
        groups.entry(r.key.clone()).or_default().push(r);
    }
    let keys = out_keys(&got, kt);
    let want_keys: Vec<Key> = groups.keys().cloned().collect();
    assert_eq!(keys, want_keys, "{kt:?}: keys ascending, one row per group");
    let q: Vec<Vec<f64>> = ["qw", "qx", "qy", "qz"]
        .iter()
        .map(|n| col(&got, n))
        .collect();
    let resid = col(&got, "residual");
    let iters = iterations(&got);
    let (conv, uniq) = (bools(&got, "converged"), bools(&got, "unique"));
    let tol = if f32 { 2e-6 } else { 1e-12 };
    let mut worst = 0.0f64;
    for (g, members) in groups.values().enumerate() {
        let (a, it, r, c, u) = reference(members, f32, weighted, chordal);
        let gq = UnitQuat::try_from_wxyz(q[0][g], q[1][g], q[2][g], q[3][g]).unwrap();
        let d = gq.angle_to(UnitQuat::try_from_wxyz(a[0], a[1], a[2], a[3]).unwrap());
        worst = worst.max(d);
        let ctx = format!("{kt:?} f32={f32} weighted={weighted} chordal={chordal} group {g}");
        assert!(d <= tol, "{ctx}: {d} rad from the core");
        assert!(q[0][g] >= 0.0, "{ctx}: canonical sign");
        assert!(
            (resid[g] - r).abs() <= tol,
            "{ctx}: residual {} vs {r}",
            resid[g]
        );
        assert!(
            iters[g].abs_diff(it as u64) <= 1,
            "{ctx}: {} vs {it}",
            iters[g]
        );
        assert_eq!((conv[g], uniq[g]), (c, u), "{ctx}");
    }
    eprintln!("{kt:?} f32={f32} weighted={weighted} chordal={chordal}: worst {worst:.3e} rad");
}

#[test]
fn grouped_int64_keys_match_the_core() {
    for f32 in [false, true] {
        check(KeyType::Int64, f32, true, false, 11);
    }
    check(KeyType::Int64, false, false, true, 12);
}

#[test]
fn grouped_uint32_keys_match_the_core() {
    for f32 in [false, true] {
        check(KeyType::UInt32, f32, true, false, 21);
    }
}

#[test]
fn grouped_string_keys_match_the_core() {
    for f32 in [false, true] {
        check(KeyType::Utf8, f32, true, false, 31);
    }
    check(KeyType::Utf8, true, false, false, 32);
}

#[test]
fn grouped_dictionary_keys_match_the_core() {
    for shared in [true, false] {
        for f32 in [false, true] {
            check(KeyType::Dict { shared }, f32, true, false, 41);
        }
    }
}

/// Serial and parallel runs write the same file.
#[test]
fn thread_count_does_not_change_the_result() {
    let t = Tmp::new();
    let rows = data(KeyType::Int64, 3000, 5);
    let bs = batches(&rows, KeyType::Int64, false, 5);
    let input = t.path("r.arrow");
    write_file(&input, &bs[0].schema(), &bs);
    let (a, b) = (t.path("a.arrow"), t.path("b.arrow"));
    ok(&rigid(&[
        "--threads",
        "1",
        "average",
        &input,
        &a,
        "--group",
        "g",
        "--weight",
        "w",
    ]));
    ok(&rigid(&[
        "average", &input, &b, "--group", "g", "--weight", "w",
    ]));
    assert_eq!(read(&a).1, read(&b).1);
}

/// `--invalid nan`: a group with a rejected row is NaN (also when its other weights are all
/// zero), the others are averaged; without it, the rejected row is an error naming its file
/// row. A group whose weights are all zero is an error naming the group.
#[test]
fn invalid_rows_and_zero_weight_groups() {
    let t = Tmp::new();
    let b = |g: &[i64], q: &[[f64; 4]], w: &[f64]| {
        batch(vec![
            ("g", Arc::new(Int64Array::from(g.to_vec())) as ArrayRef),
            ("qw", f64s(&q.iter().map(|x| x[0]).collect::<Vec<_>>())),
            ("qx", f64s(&q.iter().map(|x| x[1]).collect::<Vec<_>>())),
            ("qy", f64s(&q.iter().map(|x| x[2]).collect::<Vec<_>>())),
            ("qz", f64s(&q.iter().map(|x| x[3]).collect::<Vec<_>>())),
            ("w", f64s(w)),
        ])
    };
    let id = [1.0, 0.0, 0.0, 0.0];
    let x = [0.9, 0.1, 0.0, 0.0];
    // Group 7: a zero quaternion at file row 4 and zero weights otherwise; group -3: NaN at
    // file row 1; group 5: fine.
    let b1 = b(
        &[5, -3, 5],
        &[id, [f64::NAN, 0.0, 0.0, 0.0], x],
        &[1.0, 1.0, 2.0],
    );
    let b2 = b(&[7, 7, -3, 5], &[x, [0.0; 4], id, x], &[0.0, 0.0, 1.0, 1.0]);
    let input = t.path("bad.arrow");
    write_file(&input, &b1.schema(), &[b1, b2]);
    let out = t.path("o.arrow");
    let o = rigid(&["average", &input, &out, "--group", "g", "--weight", "w"]);
    fails(&o, 1, &["bad.arrow", "qw..qz", "row 1", "non-finite"]);
    assert!(!exists(&out));
    ok(&rigid(&[
        "average",
        &input,
        &out,
        "--group",
        "g",
        "--weight",
        "w",
        "--invalid",
        "nan",
    ]));
    let (_, got) = read(&out);
    let keys = out_keys(&got, KeyType::Int64);
    assert_eq!(keys, [Key::I(-3), Key::I(5), Key::I(7)]);
    let qw = col(&got, "qw");
    let resid = col(&got, "residual");
    assert!(qw[0].is_nan() && qw[2].is_nan() && resid[0].is_nan() && resid[2].is_nan());
    assert_eq!(iterations(&got)[0], 0);
    assert_eq!(bools(&got, "converged"), [false, true, false]);
    assert_eq!(bools(&got, "unique"), [false, true, false]);
    let members = [
        Row {
            key: Key::I(5),
            q: id,
            w: 1.0,
        },
        Row {
            key: Key::I(5),
            q: x,
            w: 2.0,
        },
        Row {
            key: Key::I(5),
            q: x,
            w: 1.0,
        },
    ];
    let refs: Vec<&Row> = members.iter().collect();
    let (a, ..) = reference(&refs, false, true, false);
    let g5 = UnitQuat::try_from_wxyz(
        qw[1],
        col(&got, "qx")[1],
        col(&got, "qy")[1],
        col(&got, "qz")[1],
    )
    .unwrap();
    assert!(g5.angle_to(UnitQuat::try_from_wxyz(a[0], a[1], a[2], a[3]).unwrap()) < 1e-12);

    // All-zero weights in group 7 (no rejected row there now): an error naming the group.
    let out = t.path("o2.arrow");
    let b1 = b(&[5, 7, 5], &[id, x, x], &[1.0, 0.0, 2.0]);
    let b2 = b(&[7], &[id], &[0.0]);
    let input = t.path("zero.arrow");
    write_file(&input, &b1.schema(), &[b1, b2]);
    let o = rigid(&["average", &input, &out, "--group", "g", "--weight", "w"]);
    fails(
        &o,
        1,
        &[
            "zero.arrow",
            "cannot average (group g = 7)",
            "all weights are zero",
        ],
    );
    assert!(!exists(&out));
    // The same with string keys names the key quoted.
    let bs = |g: &[&str], q: &[[f64; 4]], w: &[f64]| {
        batch(vec![
            ("g", Arc::new(StringArray::from(g.to_vec())) as ArrayRef),
            ("qw", f64s(&q.iter().map(|x| x[0]).collect::<Vec<_>>())),
            ("qx", f64s(&q.iter().map(|x| x[1]).collect::<Vec<_>>())),
            ("qy", f64s(&q.iter().map(|x| x[2]).collect::<Vec<_>>())),
            ("qz", f64s(&q.iter().map(|x| x[3]).collect::<Vec<_>>())),
            ("w", f64s(w)),
        ])
    };
    let b1 = bs(&["b", "a"], &[id, x], &[1.0, 0.0]);
    write1(&input, &b1);
    let o = rigid(&["average", &input, &out, "--group", "g", "--weight", "w"]);
    fails(
        &o,
        1,
        &["cannot average (group g = \"a\")", "all weights are zero"],
    );
    // Without --group: the whole set.
    let o = rigid(&["average", &input, &out, "--weight", "w"]);
    ok(&o);
    let b1 = bs(&["b", "a"], &[id, x], &[0.0, 0.0]);
    write1(&input, &b1);
    let o = rigid(&["average", &input, &out, "--weight", "w"]);
    fails(&o, 1, &["cannot average: all weights are zero"]);
    // A null key names its file row.
    let g: ArrayRef = Arc::new(Int64Array::from(vec![Some(1), None]));
    let nb = batch(vec![
        ("g", g),
        ("qw", f64s(&[1.0, 1.0])),
        ("qx", f64s(&[0.0, 0.0])),
        ("qy", f64s(&[0.0, 0.0])),
        ("qz", f64s(&[0.0, 0.0])),
    ]);
    write1(&input, &nb);
    let o = rigid(&["average", &input, &out, "--group", "g"]);
    fails(&o, 1, &["'g'", "row 1", "null group key"]);
}
