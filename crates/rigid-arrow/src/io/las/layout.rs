//! Where each column of a LAS point record lies: the fields of point formats 0–10 under PDAL's
//! dimension names, and the extra bytes the Extra Bytes VLR describes.

use arrow_schema::DataType;

/// A fixed-width number in a point record (little-endian).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Prim {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Prim {
    /// Bytes the number takes.
    pub(super) fn size(self) -> usize {
        match self {
            Prim::U8 | Prim::I8 => 1,
            Prim::U16 | Prim::I16 => 2,
            Prim::U32 | Prim::I32 | Prim::F32 => 4,
            Prim::U64 | Prim::I64 | Prim::F64 => 8,
        }
    }

    /// The Arrow type of its column.
    pub(super) fn data_type(self) -> DataType {
        match self {
            Prim::U8 => DataType::UInt8,
            Prim::I8 => DataType::Int8,
            Prim::U16 => DataType::UInt16,
            Prim::I16 => DataType::Int16,
            Prim::U32 => DataType::UInt32,
            Prim::I32 => DataType::Int32,
            Prim::U64 => DataType::UInt64,
            Prim::I64 => DataType::Int64,
            Prim::F32 => DataType::Float32,
            Prim::F64 => DataType::Float64,
        }
    }

    /// The Extra Bytes VLR's data type of this number (1–10).
    pub(super) fn extra_bytes_type(self) -> u8 {
        match self {
            Prim::U8 => 1,
            Prim::I8 => 2,
            Prim::U16 => 3,
            Prim::I16 => 4,
            Prim::U32 => 5,
            Prim::I32 => 6,
            Prim::U64 => 7,
            Prim::I64 => 8,
            Prim::F32 => 9,
            Prim::F64 => 10,
        }
    }

    /// The number of an Extra Bytes data type 1–10.
    pub(super) fn from_extra_bytes_type(t: u8) -> Option<Prim> {
        Some(match t {
            1 => Prim::U8,
            2 => Prim::I8,
            3 => Prim::U16,
            4 => Prim::I16,
            5 => Prim::U32,
            6 => Prim::I32,
            7 => Prim::U64,
            8 => Prim::I64,
            9 => Prim::F32,
            10 => Prim::F64,
            _ => return None,
        })
    }

    /// The number an Arrow column type holds, for a new extra-bytes dimension.
    pub(super) fn from_data_type(t: &DataType) -> Option<Prim> {
        Some(match t {
            DataType::UInt8 => Prim::U8,
            DataType::Int8 => Prim::I8,
            DataType::UInt16 => Prim::U16,
            DataType::Int16 => Prim::I16,
            DataType::UInt32 => Prim::U32,
            DataType::Int32 => Prim::I32,
            DataType::UInt64 => Prim::U64,
            DataType::Int64 => Prim::I64,
            DataType::Float32 => Prim::F32,
            DataType::Float64 => Prim::F64,
            _ => return None,
        })
    }
}

/// How a column is stored in the record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Kind {
    /// The i32 coordinate `axis` (0 = X) at byte `4·axis`: a Float64 column of `raw·scale +
    /// offset`.
    Coord(usize),
    /// `width` bits from bit `shift` of the byte at `offset`: a UInt8 column.
    Bits { offset: usize, shift: u8, width: u8 },
    /// A number at `offset`.
    Num { offset: usize, prim: Prim },
    /// The i16 scan angle of formats 6–10 at `offset`, in steps of 0.006°: a Float32 column of
    /// degrees.
    ScanAngle { offset: usize },
    /// `len` bytes at `offset`: a FixedSizeBinary column.
    Bytes { offset: usize, len: usize },
}

/// One column of the point records.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Col {
    /// Its column name (PDAL's dimension name, or the extra bytes' name).
    pub name: String,
    /// Where and how it is stored.
    pub kind: Kind,
}

impl Col {
    fn new(name: &str, kind: Kind) -> Self {
        Self {
            name: name.to_owned(),
            kind,
        }
    }

    /// The Arrow type of the column.
    pub(super) fn data_type(&self) -> DataType {
        match self.kind {
            Kind::Coord(_) => DataType::Float64,
            Kind::Bits { .. } => DataType::UInt8,
            Kind::Num { prim, .. } => prim.data_type(),
            Kind::ScanAngle { .. } => DataType::Float32,
            Kind::Bytes { len, .. } => DataType::FixedSizeBinary(len as i32),
        }
    }
}

/// Name of the column of the extra bytes no Extra Bytes VLR describes.
pub(super) const UNDESCRIBED: &str = "ExtraBytes";

/// The bytes of the base record of point format `id` (0–10), without extra bytes.
pub(super) fn base_len(id: u8) -> usize {
    [20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67][usize::from(id.min(10))]
}

fn bits(name: &str, offset: usize, shift: u8, width: u8) -> Col {
    Col::new(
        name,
        Kind::Bits {
            offset,
            shift,
            width,
        },
    )
}

fn num(name: &str, offset: usize, prim: Prim) -> Col {
    Col::new(name, Kind::Num { offset, prim })
}

/// The waveform packet fields at `o` (formats 4, 5, 9, 10).
fn waveform(cols: &mut Vec<Col>, o: usize) {
    cols.push(num("WavePacketDescriptorIndex", o, Prim::U8));
    cols.push(num("WaveformDataOffset", o + 1, Prim::U64));
    cols.push(num("WaveformPacketSize", o + 9, Prim::U32));
    cols.push(num("ReturnPointWaveformLocation", o + 13, Prim::F32));
    cols.push(num("WaveformXt", o + 17, Prim::F32));
    cols.push(num("WaveformYt", o + 21, Prim::F32));
    cols.push(num("WaveformZt", o + 25, Prim::F32));
}

/// The columns of point format `id` (0–10), in record order.
pub(super) fn base_columns(id: u8) -> Vec<Col> {
    let mut c = vec![
        Col::new("X", Kind::Coord(0)),
        Col::new("Y", Kind::Coord(1)),
        Col::new("Z", Kind::Coord(2)),
        num("Intensity", 12, Prim::U16),
    ];
    if id <= 5 {
        c.extend([
            bits("ReturnNumber", 14, 0, 3),
            bits("NumberOfReturns", 14, 3, 3),
            bits("ScanDirectionFlag", 14, 6, 1),
            bits("EdgeOfFlightLine", 14, 7, 1),
            bits("Classification", 15, 0, 5),
            bits("Synthetic", 15, 5, 1),
            bits("KeyPoint", 15, 6, 1),
            bits("Withheld", 15, 7, 1),
            num("ScanAngleRank", 16, Prim::I8),
            num("UserData", 17, Prim::U8),
            num("PointSourceId", 18, Prim::U16),
        ]);
        let time = matches!(id, 1 | 3 | 4 | 5);
        let color = matches!(id, 2 | 3 | 5);
        let mut o = 20;
        if time {
            c.push(num("GpsTime", o, Prim::F64));
            o += 8;
        }
        if color {
            c.extend([
                num("Red", o, Prim::U16),
                num("Green", o + 2, Prim::U16),
                num("Blue", o + 4, Prim::U16),
            ]);
            o += 6;
        }
        if matches!(id, 4 | 5) {
            waveform(&mut c, o);
        }
    } else {
        c.extend([
            bits("ReturnNumber", 14, 0, 4),
            bits("NumberOfReturns", 14, 4, 4),
            bits("Synthetic", 15, 0, 1),
            bits("KeyPoint", 15, 1, 1),
            bits("Withheld", 15, 2, 1),
            bits("Overlap", 15, 3, 1),
            bits("ScanChannel", 15, 4, 2),
            bits("ScanDirectionFlag", 15, 6, 1),
            bits("EdgeOfFlightLine", 15, 7, 1),
            num("Classification", 16, Prim::U8),
            num("UserData", 17, Prim::U8),
            Col::new("ScanAngleRank", Kind::ScanAngle { offset: 18 }),
            num("PointSourceId", 20, Prim::U16),
            num("GpsTime", 22, Prim::F64),
        ]);
        let mut o = 30;
        if matches!(id, 7 | 8 | 10) {
            c.extend([
                num("Red", o, Prim::U16),
                num("Green", o + 2, Prim::U16),
                num("Blue", o + 4, Prim::U16),
            ]);
            o += 6;
        }
        if matches!(id, 8 | 10) {
            c.push(num("Infrared", o, Prim::U16));
            o += 2;
        }
        if matches!(id, 9 | 10) {
            waveform(&mut c, o);
        }
    }
    c
}

/// One dimension of the Extra Bytes VLR (LASF_Spec record 4): its 192-byte descriptor, kept
/// as it was, and where its bytes lie.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ExtraDim {
    /// The descriptor, 192 bytes.
    pub descriptor: Vec<u8>,
    /// The column.
    pub col: Col,
    /// Bytes it takes in the record.
    pub size: usize,
}

/// Bytes of one Extra Bytes descriptor.
pub(super) const DESCRIPTOR_LEN: usize = 192;

/// The size and column kind of an extra-bytes descriptor's data at `offset`.
fn extra_kind(data_type: u8, options: u8, offset: usize) -> Result<(usize, Kind), String> {
    if data_type == 0 {
        let len = usize::from(options);
        if len == 0 {
            return Err("an undocumented extra-bytes dimension of 0 bytes".to_owned());
        }
        return Ok((len, Kind::Bytes { offset, len }));
    }
    if let Some(prim) = Prim::from_extra_bytes_type(data_type) {
        return Ok((prim.size(), Kind::Num { offset, prim }));
    }
    if (11..=30).contains(&data_type) {
        // Deprecated arrays of 2 or 3 numbers: kept as their bytes.
        let base = Prim::from_extra_bytes_type((data_type - 11) % 10 + 1).expect("1..=10");
        let len = base.size() * usize::from((data_type - 11) / 10 + 2);
        return Ok((len, Kind::Bytes { offset, len }));
    }
    Err(format!("extra-bytes data type {data_type} is not defined"))
}

/// The name in a fixed-size, NUL-padded field.
fn field_name(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).trim().to_owned()
}

/// The dimensions an Extra Bytes VLR's `data` describes, from byte `start` of the record, for
/// records with `extra` extra bytes.
pub(super) fn parse_extra_bytes(
    data: &[u8],
    start: usize,
    extra: usize,
) -> Result<Vec<ExtraDim>, String> {
    if !data.len().is_multiple_of(DESCRIPTOR_LEN) {
        return Err(format!(
            "the Extra Bytes VLR holds {} bytes, not a multiple of {DESCRIPTOR_LEN}",
            data.len()
        ));
    }
    let mut dims = Vec::new();
    let mut used = 0usize;
    for d in data.chunks_exact(DESCRIPTOR_LEN) {
        let (size, kind) = extra_kind(d[2], d[3], start + used)?;
        let name = field_name(&d[4..36]);
        if name.is_empty() {
            return Err("an extra-bytes dimension has no name".to_owned());
        }
        used += size;
        if used > extra {
            return Err(format!(
                "the Extra Bytes VLR describes {used} or more bytes but each point record has \
                 {extra} extra bytes"
            ));
        }
        dims.push(ExtraDim {
            descriptor: d.to_vec(),
            col: Col { name, kind },
            size,
        });
    }
    Ok(dims)
}

/// A new descriptor for the extra-bytes number `prim` named `name` (at most 32 bytes).
pub(super) fn descriptor(name: &str, data_type: u8, options: u8) -> Vec<u8> {
    let mut d = vec![0u8; DESCRIPTOR_LEN];
    d[2] = data_type;
    d[3] = options;
    d[4..4 + name.len()].copy_from_slice(name.as_bytes());
    let what = b"written by rigid";
    d[160..160 + what.len()].copy_from_slice(what);
    d
}
