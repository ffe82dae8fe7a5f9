//! The LAS header carried in the schema metadata under [`HEADER_KEY`]: JSON, binary VLR data
//! in base64.

use ::las::Vlr;
use serde_json::{Value, json};

/// The schema metadata key of the carried LAS header.
pub(crate) const HEADER_KEY: &str = "rigid:las_header";

/// What a LAS writer needs to write the same kind of file again.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Carried {
    /// Version major, minor.
    pub version: (u8, u8),
    /// Point format 0–10.
    pub point_format: u8,
    /// Bytes of a point record (base format plus extra bytes).
    pub record_len: u16,
    /// Whether the points were LASzip-compressed.
    pub compressed: bool,
    /// Scale of X, Y, Z.
    pub scale: [f64; 3],
    /// Offset of X, Y, Z.
    pub offset: [f64; 3],
    /// The global encoding bits.
    pub global_encoding: u16,
    /// File source ID.
    pub file_source_id: u16,
    /// Project GUID, its 16 bytes as stored.
    pub guid: [u8; 16],
    /// System identifier.
    pub system_identifier: String,
    /// Generating software.
    pub generating_software: String,
    /// File creation day of year.
    pub creation_day: u16,
    /// File creation year.
    pub creation_year: u16,
    /// The VLRs, in file order (the LASzip VLR included).
    pub vlrs: Vec<Vlr>,
    /// The EVLRs, in file order.
    pub evlrs: Vec<Vlr>,
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding.
pub(super) fn b64_encode(data: &[u8]) -> String {
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= c.len() {
                s.push(char::from(B64[(n >> shift) as usize & 63]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Decodes standard base64 (padding optional).
pub(super) fn b64_decode(s: &str) -> Option<Vec<u8>> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for b in s.bytes() {
        let v = B64.iter().position(|&c| c == b)? as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

fn vlr_json(v: &Vlr) -> Value {
    json!({
        "user_id": v.user_id,
        "record_id": v.record_id,
        "description": v.description,
        "data": b64_encode(&v.data),
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

impl Carried {
    /// The JSON text stored under [`HEADER_KEY`].
    pub(super) fn to_json(&self) -> String {
        let v = json!({
            "version": format!("{}.{}", self.version.0, self.version.1),
            "point_format": self.point_format,
            "point_record_length": self.record_len,
            "compressed": self.compressed,
            "scale": self.scale,
            "offset": self.offset,
            "global_encoding": self.global_encoding,
            "file_source_id": self.file_source_id,
            "guid": hex(&self.guid),
            "system_identifier": self.system_identifier,
            "generating_software": self.generating_software,
            "creation_day_of_year": self.creation_day,
            "creation_year": self.creation_year,
            "vlrs": self.vlrs.iter().map(vlr_json).collect::<Vec<_>>(),
            "evlrs": self.evlrs.iter().map(vlr_json).collect::<Vec<_>>(),
        });
        v.to_string()
    }

    /// Reads the JSON of [`Carried::to_json`]; the message says what is wrong.
    pub(super) fn from_json(text: &str) -> Result<Self, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let get = |k: &str| v.get(k).ok_or_else(|| format!("no \"{k}\""));
        let uint = |k: &str, max: u64| -> Result<u64, String> {
            get(k)?
                .as_u64()
                .filter(|&n| n <= max)
                .ok_or_else(|| format!("\"{k}\" is not an integer in 0..={max}"))
        };
        let text = |k: &str| -> Result<String, String> {
            get(k)?
                .as_str()
                .map(str::to_owned)
                .ok_or_else(|| format!("\"{k}\" is not a string"))
        };
        let triple = |k: &str| -> Result<[f64; 3], String> {
            let a = get(k)?
                .as_array()
                .filter(|a| a.len() == 3)
                .ok_or_else(|| format!("\"{k}\" is not 3 numbers"))?;
            let mut t = [0.0; 3];
            for (o, x) in t.iter_mut().zip(a) {
                *o = x
                    .as_f64()
                    .filter(|f| f.is_finite())
                    .ok_or_else(|| format!("\"{k}\" is not 3 finite numbers"))?;
            }
            Ok(t)
        };
        let vlrs = |k: &str| -> Result<Vec<Vlr>, String> {
            let a = get(k)?
                .as_array()
                .ok_or_else(|| format!("\"{k}\" is not a list"))?;
            a.iter()
                .map(|r| {
                    let s = |f: &str| {
                        r.get(f)
                            .and_then(Value::as_str)
                            .ok_or_else(|| format!("a record of \"{k}\" has no string \"{f}\""))
                    };
                    Ok(Vlr {
                        user_id: s("user_id")?.to_owned(),
                        record_id: r
                            .get("record_id")
                            .and_then(Value::as_u64)
                            .and_then(|n| u16::try_from(n).ok())
                            .ok_or_else(|| format!("a record of \"{k}\" has no record_id"))?,
                        description: s("description")?.to_owned(),
                        data: b64_decode(s("data")?)
                            .ok_or_else(|| format!("a record of \"{k}\" has data not base64"))?,
                    })
                })
                .collect()
        };
        let version = text("version")?;
        let (major, minor) = version
            .split_once('.')
            .and_then(|(a, b)| Some((a.parse::<u8>().ok()?, b.parse::<u8>().ok()?)))
            .filter(|&(a, b)| a == 1 && b <= 4)
            .ok_or_else(|| format!("\"version\" {version:?} is not 1.0 to 1.4"))?;
        let guid_hex = text("guid")?;
        let mut guid = [0u8; 16];
        if guid_hex.len() != 32 || !guid_hex.is_ascii() {
            return Err("\"guid\" is not 32 hex digits".to_owned());
        }
        for (i, g) in guid.iter_mut().enumerate() {
            *g = u8::from_str_radix(&guid_hex[2 * i..2 * i + 2], 16)
                .map_err(|_| "\"guid\" is not 32 hex digits".to_owned())?;
        }
        let scale = triple("scale")?;
        if scale.iter().any(|&s| s <= 0.0) {
            return Err("\"scale\" is not positive".to_owned());
        }
        Ok(Self {
            version: (major, minor),
            point_format: uint("point_format", 10)? as u8,
            record_len: uint("point_record_length", u64::from(u16::MAX))? as u16,
            compressed: get("compressed")?
                .as_bool()
                .ok_or("\"compressed\" is not true or false")?,
            scale,
            offset: triple("offset")?,
            global_encoding: uint("global_encoding", u64::from(u16::MAX))? as u16,
            file_source_id: uint("file_source_id", u64::from(u16::MAX))? as u16,
            guid,
            system_identifier: text("system_identifier")?,
            generating_software: text("generating_software")?,
            creation_day: uint("creation_day_of_year", u64::from(u16::MAX))? as u16,
            creation_year: uint("creation_year", u64::from(u16::MAX))? as u16,
            vlrs: vlrs("vlrs")?,
            evlrs: vlrs("evlrs")?,
        })
    }
}

/// Whether `v` is the Extra Bytes VLR (LASF_Spec, record 4).
pub(super) fn is_extra_bytes(v: &Vlr) -> bool {
    v.user_id == "LASF_Spec" && v.record_id == 4
}

/// Whether `v` is a COPC record (the info VLR or the hierarchy EVLR).
pub(super) fn is_copc(v: &Vlr) -> bool {
    v.user_id == "copc" && matches!(v.record_id, 1 | 1000)
}

/// Whether `v` is the LASzip VLR.
pub(super) fn is_laszip(v: &Vlr) -> bool {
    ::las::laz::is_laszip_vlr(v)
}
