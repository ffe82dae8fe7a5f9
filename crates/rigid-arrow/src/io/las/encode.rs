//! Columns into LAS point record bytes: each value checked to fit its field (no value is
//! clipped or wrapped), coordinates onto the header's i32 grid.

use arrow_array::cast::AsArray;
use arrow_array::types::{
    Float32Type, Float64Type, Int8Type, Int16Type, Int32Type, Int64Type, UInt8Type, UInt16Type,
    UInt32Type, UInt64Type,
};
use arrow_array::{Array, ArrowPrimitiveType};
use arrow_schema::DataType;

use super::layout::{Col, Kind, Prim};

/// Integer values of an integer or Boolean column (no nulls); `None` for another type.
fn ints(a: &dyn Array) -> Option<Vec<i128>> {
    fn p<T: ArrowPrimitiveType>(a: &dyn Array) -> Vec<i128>
    where
        T::Native: Into<i128>,
    {
        a.as_primitive::<T>()
            .values()
            .iter()
            .map(|&v| v.into())
            .collect()
    }
    Some(match a.data_type() {
        DataType::Boolean => a.as_boolean().values().iter().map(i128::from).collect(),
        DataType::UInt8 => p::<UInt8Type>(a),
        DataType::Int8 => p::<Int8Type>(a),
        DataType::UInt16 => p::<UInt16Type>(a),
        DataType::Int16 => p::<Int16Type>(a),
        DataType::UInt32 => p::<UInt32Type>(a),
        DataType::Int32 => p::<Int32Type>(a),
        DataType::UInt64 => p::<UInt64Type>(a),
        DataType::Int64 => p::<Int64Type>(a),
        _ => return None,
    })
}

/// Values of a float or integer column as f64 (no nulls); `None` for another type.
pub(super) fn floats(a: &dyn Array) -> Option<Vec<f64>> {
    Some(match a.data_type() {
        DataType::Float64 => a.as_primitive::<Float64Type>().values().to_vec(),
        DataType::Float32 => a
            .as_primitive::<Float32Type>()
            .values()
            .iter()
            .map(|&v| f64::from(v))
            .collect(),
        _ => ints(a)?.into_iter().map(|v| v as f64).collect(),
    })
}

/// The values of a coordinate column (Float64 borrowed, Float32 widened); `None` for another
/// type.
pub(super) fn coordinates(a: &dyn Array) -> Option<std::borrow::Cow<'_, [f64]>> {
    match a.data_type() {
        DataType::Float64 => Some(std::borrow::Cow::Borrowed(
            a.as_primitive::<Float64Type>().values(),
        )),
        _ => floats(a).map(std::borrow::Cow::Owned),
    }
}

/// Why a column cannot go into a field: the message of a [`crate::Error::Unrepresentable`].
pub(super) type Refusal = String;

/// The column types a field takes, in words.
fn wants(kind: &Kind) -> &'static str {
    match kind {
        Kind::Coord(_) => "a float column",
        Kind::Bits { .. } => "an integer or Boolean column",
        Kind::Num {
            prim: Prim::F32 | Prim::F64,
            ..
        } => "a float or integer column",
        Kind::Num { .. } => "an integer column",
        Kind::ScanAngle { .. } => "a float or integer column (degrees)",
        Kind::Bytes { .. } => "a FixedSizeBinary column of that width",
    }
}

fn type_refusal(col: &Col, a: &dyn Array) -> Refusal {
    format!(
        "column '{}' has type {}; its LAS field takes {}",
        col.name,
        a.data_type(),
        wants(&col.kind)
    )
}

fn out_of_range(col: &Col, row: u64, v: impl std::fmt::Display, range: &str) -> Refusal {
    format!(
        "column '{}' row {row}: {v} does not fit its LAS field ({range}) (CONVENTIONS.md, \"Files\")",
        col.name
    )
}

macro_rules! put {
    ($recs:expr, $len:expr, $o:expr, $vals:expr) => {
        for (r, v) in $recs.chunks_exact_mut($len).zip($vals) {
            let b = v.to_le_bytes();
            r[$o..$o + b.len()].copy_from_slice(&b);
        }
    };
}

/// Writes the integers `vals` as `prim` at `o`, each checked against its range.
fn put_ints(
    col: &Col,
    vals: &[i128],
    prim: Prim,
    recs: &mut [u8],
    len: usize,
    o: usize,
    first_row: u64,
) -> Result<(), Refusal> {
    macro_rules! each {
        ($t:ty) => {{
            let (lo, hi) = (i128::from(<$t>::MIN), i128::from(<$t>::MAX));
            for (i, (r, &v)) in recs.chunks_exact_mut(len).zip(vals).enumerate() {
                if v < lo || v > hi {
                    return Err(out_of_range(
                        col,
                        first_row + i as u64,
                        v,
                        &format!("{} to {}", lo, hi),
                    ));
                }
                let b = (v as $t).to_le_bytes();
                r[o..o + b.len()].copy_from_slice(&b);
            }
        }};
    }
    match prim {
        Prim::U8 => each!(u8),
        Prim::I8 => each!(i8),
        Prim::U16 => each!(u16),
        Prim::I16 => each!(i16),
        Prim::U32 => each!(u32),
        Prim::I32 => each!(i32),
        Prim::U64 => each!(u64),
        Prim::I64 => each!(i64),
        Prim::F32 | Prim::F64 => unreachable!("float fields are written from floats"),
    }
    Ok(())
}

/// Writes column `a` into field `col` of the records `recs` (`len` bytes each, zeroed where
/// bit fields go). `first_row` numbers the rows in messages. Coordinates are not written here.
pub(super) fn encode(
    col: &Col,
    a: &dyn Array,
    recs: &mut [u8],
    len: usize,
    first_row: u64,
) -> Result<(), Refusal> {
    if let Some(i) = first_null(a) {
        return Err(format!(
            "column '{}' is null at row {}; a LAS point has no nulls",
            col.name,
            first_row + i as u64
        ));
    }
    match col.kind {
        Kind::Coord(_) => unreachable!("coordinates are encoded with the header's transforms"),
        Kind::Bits {
            offset,
            shift,
            width,
        } => {
            let max = (1u8 << width) - 1;
            if let DataType::UInt8 = a.data_type() {
                let vals = a.as_primitive::<UInt8Type>().values();
                for (i, (r, &v)) in recs.chunks_exact_mut(len).zip(vals.iter()).enumerate() {
                    if v > max {
                        return Err(out_of_range(
                            col,
                            first_row + i as u64,
                            v,
                            &format!("0 to {max}"),
                        ));
                    }
                    r[offset] |= v << shift;
                }
            } else {
                let vals = ints(a).ok_or_else(|| type_refusal(col, a))?;
                for (i, (r, &v)) in recs.chunks_exact_mut(len).zip(&vals).enumerate() {
                    if !(0..=i128::from(max)).contains(&v) {
                        return Err(out_of_range(
                            col,
                            first_row + i as u64,
                            v,
                            &format!("0 to {max}"),
                        ));
                    }
                    r[offset] |= (v as u8) << shift;
                }
            }
        }
        Kind::ScanAngle { offset } => {
            let vals = floats(a).ok_or_else(|| type_refusal(col, a))?;
            for (i, (r, &deg)) in recs.chunks_exact_mut(len).zip(&vals).enumerate() {
                let steps = (deg / 0.006).round();
                if !(f64::from(i16::MIN)..=f64::from(i16::MAX)).contains(&steps) {
                    return Err(out_of_range(
                        col,
                        first_row + i as u64,
                        deg,
                        "-196.608 to 196.602 degrees in steps of 0.006",
                    ));
                }
                r[offset..offset + 2].copy_from_slice(&(steps as i16).to_le_bytes());
            }
        }
        Kind::Bytes { offset, len: n } => match a.data_type() {
            DataType::FixedSizeBinary(w) if *w as usize == n => {
                let b = a.as_fixed_size_binary();
                for (i, r) in recs.chunks_exact_mut(len).enumerate() {
                    r[offset..offset + n].copy_from_slice(b.value(i));
                }
            }
            _ => return Err(type_refusal(col, a)),
        },
        Kind::Num { offset: o, prim } => {
            let same = a.data_type() == &prim.data_type();
            match prim {
                Prim::F64 => {
                    let vals = floats(a).ok_or_else(|| type_refusal(col, a))?;
                    put!(recs, len, o, vals);
                }
                Prim::F32 => {
                    if same {
                        put!(
                            recs,
                            len,
                            o,
                            a.as_primitive::<Float32Type>().values().iter()
                        );
                    } else if a.data_type() == &DataType::Float64 {
                        // Float64 into a Float32 field: only values that survive the trip.
                        let v = a.as_primitive::<Float64Type>().values();
                        if let Some(i) = v
                            .iter()
                            .position(|&x| f64::from(x as f32) != x && !x.is_nan())
                        {
                            return Err(out_of_range(col, first_row + i as u64, v[i], "a Float32"));
                        }
                        put!(recs, len, o, v.iter().map(|&x| x as f32));
                    } else {
                        return Err(type_refusal(col, a));
                    }
                }
                Prim::U8 if same => {
                    put!(recs, len, o, a.as_primitive::<UInt8Type>().values().iter())
                }
                Prim::U16 if same => {
                    put!(recs, len, o, a.as_primitive::<UInt16Type>().values().iter())
                }
                Prim::U32 if same => {
                    put!(recs, len, o, a.as_primitive::<UInt32Type>().values().iter())
                }
                Prim::U64 if same => {
                    put!(recs, len, o, a.as_primitive::<UInt64Type>().values().iter())
                }
                Prim::I8 if same => {
                    put!(recs, len, o, a.as_primitive::<Int8Type>().values().iter())
                }
                Prim::I16 if same => {
                    put!(recs, len, o, a.as_primitive::<Int16Type>().values().iter())
                }
                Prim::I32 if same => {
                    put!(recs, len, o, a.as_primitive::<Int32Type>().values().iter())
                }
                Prim::I64 if same => {
                    put!(recs, len, o, a.as_primitive::<Int64Type>().values().iter())
                }
                _ => {
                    let vals = match ints(a) {
                        Some(v) => v,
                        None => {
                            // Whole-valued floats into an integer field.
                            let f = floats(a).ok_or_else(|| type_refusal(col, a))?;
                            if let Some(i) =
                                f.iter().position(|x| x.fract() != 0.0 || !x.is_finite())
                            {
                                return Err(out_of_range(
                                    col,
                                    first_row + i as u64,
                                    f[i],
                                    "an integer",
                                ));
                            }
                            f.into_iter().map(|x| x as i128).collect()
                        }
                    };
                    put_ints(col, &vals, prim, recs, len, o, first_row)?;
                }
            }
        }
    }
    Ok(())
}

/// The row of the first null of `a`, if it has one (read from its validity bitmap, not row
/// by row).
pub(super) fn first_null(a: &dyn Array) -> Option<usize> {
    if a.null_count() == 0 {
        return None;
    }
    a.logical_nulls()?.iter().position(|valid| !valid)
}

/// Beyond this many steps either side of the offset a coordinate is off the i32 grid whatever
/// its rounding (`2³¹ + 1`).
const OFF_GRID: f64 = 2_147_483_649.0;

/// The i32 grid value of coordinate `v` at `scale` and `offset`, or `None` when it is not
/// finite or falls off the grid: `(v − offset) / scale` rounded half away from zero (as
/// `f64::round`), without a call into libm's `round`.
#[inline]
pub(super) fn grid(v: f64, scale: f64, offset: f64) -> Option<i32> {
    let r = (v - offset) / scale;
    // NaN and the infinities are off the grid too.
    if r.is_nan() || r.abs() >= OFF_GRID {
        return None;
    }
    // |r| < 2³² : the truncation is exact as an f64, and so is the fraction left.
    let t = r as i64;
    let frac = r - t as f64;
    let rounded = if frac >= 0.5 {
        t + 1
    } else if frac <= -0.5 {
        t - 1
    } else {
        t
    };
    i32::try_from(rounded).ok()
}

#[cfg(test)]
#[path = "encode/tests.rs"]
mod tests;
