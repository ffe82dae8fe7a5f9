//! The grid rounding against `f64::round`, and the null search.

use std::sync::Arc;

use arrow_array::{Array, Float64Array, UInt8Array};

use super::{first_null, grid};

/// The definition `grid` replaces.
fn by_round(v: f64, scale: f64, offset: f64) -> Option<i32> {
    let r = ((v - offset) / scale).round();
    (r >= f64::from(i32::MIN) && r <= f64::from(i32::MAX)).then_some(r as i32)
}

#[test]
fn grid_rounds_as_f64_round_everywhere() {
    let scale = 0.001;
    let mut values = vec![
        0.0,
        -0.0,
        0.0005,
        -0.0005,
        0.0015,
        -0.0025,
        1.0e-300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
    ];
    // Both ends of the grid, to the last half step.
    for edge in [f64::from(i32::MAX), f64::from(i32::MIN)] {
        for d in [-1.5, -1.0, -0.5, -0.49, 0.0, 0.49, 0.5, 0.51, 1.0, 1.5] {
            values.push((edge + d) * scale);
        }
    }
    // Halves and near-halves over the range, and a pseudo-random spread.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for k in -20_000i64..20_000 {
        values.push((k as f64 + 0.5) * scale);
        values.push(k as f64 * 12_345.678 * scale);
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        values.push(f64::from_bits(x));
        values.push(((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 5.0e6);
    }
    for offset in [0.0, 1234.5, -4.0e6] {
        for &v in &values {
            let v = v + offset;
            assert_eq!(
                grid(v, scale, offset),
                by_round(v, scale, offset),
                "{v:e} {offset}"
            );
        }
    }
}

#[test]
fn the_first_null_is_found_from_the_bitmap() {
    let a = Float64Array::from(vec![Some(1.0), Some(2.0), None, None]);
    assert_eq!(first_null(&a), Some(2));
    assert_eq!(first_null(&a.slice(3, 1)), Some(0));
    assert_eq!(first_null(&a.slice(0, 2)), None);
    let b: Arc<dyn Array> = Arc::new(UInt8Array::from(vec![1, 2, 3]));
    assert_eq!(first_null(b.as_ref()), None);
}
