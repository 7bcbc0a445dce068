//! A minimal reader for the protobuf wire format.
//!
//! Why no protobuf crate: the npm package ships only the serialized
//! `.binarypb`, no `.proto` schema, and we need just two scalar arrays and two
//! enum fields of one nested message. Decoding the wire format by hand is ~150
//! lines, has no build step (no `protoc`, no codegen) and keeps the tool free
//! of dependencies.
//!
//! Wire format reference: every field is a varint key `(field_number << 3) |
//! wire_type` followed by a payload whose shape the wire type gives:
//! 0 varint, 1 fixed 8 bytes, 2 varint length + bytes, 5 fixed 4 bytes.
//! Wire types 3 and 4 (groups) are deprecated and rejected here, 6 and 7 are
//! invalid.

use std::fmt;

/// A decoding error with the byte offset (within the buffer being read) where
/// it was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PbError {
    pub offset: usize,
    pub reason: String,
}

impl fmt::Display for PbError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at byte {}: {}", self.offset, self.reason)
    }
}

impl std::error::Error for PbError {}

/// Wire type of a field as it was found in the bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WireType {
    Varint,
    Fixed64,
    LengthDelimited,
    Fixed32,
}

impl WireType {
    pub fn name(self) -> &'static str {
        match self {
            WireType::Varint => "varint (wire type 0)",
            WireType::Fixed64 => "fixed64 (wire type 1)",
            WireType::LengthDelimited => "length-delimited (wire type 2)",
            WireType::Fixed32 => "fixed32 (wire type 5)",
        }
    }
}

/// The payload of one field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Value<'a> {
    Varint(u64),
    Fixed64([u8; 8]),
    LengthDelimited(&'a [u8]),
    Fixed32([u8; 4]),
}

impl Value<'_> {
    pub fn wire_type(&self) -> WireType {
        match self {
            Value::Varint(_) => WireType::Varint,
            Value::Fixed64(_) => WireType::Fixed64,
            Value::LengthDelimited(_) => WireType::LengthDelimited,
            Value::Fixed32(_) => WireType::Fixed32,
        }
    }
}

/// One decoded field: its number, payload, and the offset of its key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field<'a> {
    pub number: u32,
    pub value: Value<'a>,
    pub offset: usize,
}

/// Sequential reader over one message's bytes.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Reader { buf, pos: 0 }
    }

    pub fn position(&self) -> usize {
        self.pos
    }

    pub fn is_at_end(&self) -> bool {
        self.pos >= self.buf.len()
    }

    fn err(&self, offset: usize, reason: impl Into<String>) -> PbError {
        PbError {
            offset,
            reason: reason.into(),
        }
    }

    /// Read a base-128 varint (at most 10 bytes, little-endian groups of 7).
    pub fn read_varint(&mut self) -> Result<u64, PbError> {
        let start = self.pos;
        let mut result: u64 = 0;
        for i in 0..10 {
            let Some(&byte) = self.buf.get(self.pos) else {
                return Err(self.err(start, "truncated varint"));
            };
            self.pos += 1;
            let bits = u64::from(byte & 0x7f);
            // The 10th byte may carry only the top bit of a u64.
            if i == 9 && bits > 1 {
                return Err(self.err(start, "varint overflows 64 bits"));
            }
            result |= bits << (7 * i);
            if byte & 0x80 == 0 {
                return Ok(result);
            }
        }
        Err(self.err(start, "varint longer than 10 bytes"))
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], PbError> {
        let start = self.pos;
        let end = start
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or_else(|| {
                self.err(
                    start,
                    format!(
                        "truncated {what}: needs {n} bytes, {} left",
                        self.buf.len() - start
                    ),
                )
            })?;
        self.pos = end;
        Ok(&self.buf[start..end])
    }

    /// Read the next field, or `None` at the end of the buffer.
    pub fn next_field(&mut self) -> Result<Option<Field<'a>>, PbError> {
        if self.is_at_end() {
            return Ok(None);
        }
        let offset = self.pos;
        let key = self.read_varint()?;
        let number = key >> 3;
        if number == 0 || number > u64::from(u32::MAX >> 3) {
            return Err(self.err(offset, format!("invalid field number {number}")));
        }
        let number = number as u32;
        let value = match key & 7 {
            0 => Value::Varint(self.read_varint()?),
            1 => {
                let b = self.take(8, "fixed64")?;
                Value::Fixed64(b.try_into().expect("took 8 bytes"))
            }
            2 => {
                let len_at = self.pos;
                let len = self.read_varint()?;
                let len = usize::try_from(len)
                    .map_err(|_| self.err(len_at, format!("length {len} too large")))?;
                Value::LengthDelimited(self.take(len, "length-delimited field")?)
            }
            5 => {
                let b = self.take(4, "fixed32")?;
                Value::Fixed32(b.try_into().expect("took 4 bytes"))
            }
            w @ (3 | 4) => {
                return Err(self.err(
                    offset,
                    format!("field {number}: group wire type {w} is not supported"),
                ))
            }
            w => return Err(self.err(offset, format!("field {number}: invalid wire type {w}"))),
        };
        Ok(Some(Field {
            number,
            value,
            offset,
        }))
    }
}

/// Append the float(s) of one occurrence of a `repeated float` field, which
/// may be encoded unpacked (one fixed32 per occurrence) or packed (one
/// length-delimited run of little-endian fixed32 values).
pub fn push_floats(field: &Field<'_>, out: &mut Vec<f32>) -> Result<(), PbError> {
    match field.value {
        Value::Fixed32(b) => out.push(f32::from_le_bytes(b)),
        Value::LengthDelimited(bytes) => {
            if bytes.len() % 4 != 0 {
                return Err(PbError {
                    offset: field.offset,
                    reason: format!(
                        "field {}: packed float run of {} bytes is not a multiple of 4",
                        field.number,
                        bytes.len()
                    ),
                });
            }
            out.extend(
                bytes
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
        }
        other => {
            return Err(PbError {
                offset: field.offset,
                reason: format!(
                    "field {}: expected float (fixed32 or packed), found {}",
                    field.number,
                    other.wire_type().name()
                ),
            })
        }
    }
    Ok(())
}

/// Append the value(s) of one occurrence of a `repeated uint32` field, which
/// may be encoded unpacked (one varint per occurrence) or packed (one
/// length-delimited run of varints).
pub fn push_u32s(field: &Field<'_>, out: &mut Vec<u32>) -> Result<(), PbError> {
    let to_u32 = |v: u64, offset: usize| {
        u32::try_from(v).map_err(|_| PbError {
            offset,
            reason: format!("field {}: value {v} does not fit uint32", field.number),
        })
    };
    match field.value {
        Value::Varint(v) => out.push(to_u32(v, field.offset)?),
        Value::LengthDelimited(bytes) => {
            let mut r = Reader::new(bytes);
            while !r.is_at_end() {
                let at = r.position();
                let v = r.read_varint().map_err(|e| PbError {
                    offset: field.offset,
                    reason: format!(
                        "field {}: packed varint run, {} within the run",
                        field.number, e
                    ),
                })?;
                out.push(to_u32(v, field.offset + at)?);
            }
        }
        other => {
            return Err(PbError {
                offset: field.offset,
                reason: format!(
                    "field {}: expected uint32 (varint or packed), found {}",
                    field.number,
                    other.wire_type().name()
                ),
            })
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Encode a varint the textbook way, to build test inputs.
    fn enc_varint(mut v: u64, out: &mut Vec<u8>) {
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                break;
            }
            out.push(b | 0x80);
        }
    }

    #[test]
    fn multi_byte_varints() {
        // 300 = 0b1_0010_1100 -> 0xAC 0x02 (the protobuf docs' example).
        let mut r = Reader::new(&[0xac, 0x02]);
        assert_eq!(r.read_varint().unwrap(), 300);
        assert!(r.is_at_end());

        // 3 bytes: 16384 = 1 << 14.
        let mut r = Reader::new(&[0x80, 0x80, 0x01]);
        assert_eq!(r.read_varint().unwrap(), 16384);

        // u64::MAX takes the full 10 bytes.
        let mut bytes = Vec::new();
        enc_varint(u64::MAX, &mut bytes);
        assert_eq!(bytes.len(), 10);
        assert_eq!(Reader::new(&bytes).read_varint().unwrap(), u64::MAX);

        for v in [0u64, 1, 127, 128, 467, 16383, 1 << 35, (1 << 63) + 5] {
            let mut b = Vec::new();
            enc_varint(v, &mut b);
            assert_eq!(Reader::new(&b).read_varint().unwrap(), v, "{v}");
        }
    }

    #[test]
    fn bad_varints_are_errors_not_panics() {
        // Continuation bit set on the last byte.
        let e = Reader::new(&[0xff, 0xff]).read_varint().unwrap_err();
        assert!(e.reason.contains("truncated"), "{e}");
        // 11 bytes.
        let e = Reader::new(&[0xff; 11]).read_varint().unwrap_err();
        assert!(
            e.reason.contains("64 bits") || e.reason.contains("10 bytes"),
            "{e}"
        );
        // 10th byte carries more than the top bit.
        let mut b = vec![0xff; 9];
        b.push(0x02);
        let e = Reader::new(&b).read_varint().unwrap_err();
        assert!(e.reason.contains("overflows"), "{e}");
    }

    #[test]
    fn packed_float_field() {
        // Field 3, wire type 2: key 0x1a, length 12, floats 1.0, -2.5, 0.125.
        let mut bytes = vec![0x1a, 12];
        for f in [1.0f32, -2.5, 0.125] {
            bytes.extend_from_slice(&f.to_le_bytes());
        }
        let mut r = Reader::new(&bytes);
        let f = r.next_field().unwrap().unwrap();
        assert_eq!(f.number, 3);
        assert_eq!(f.value.wire_type(), WireType::LengthDelimited);
        let mut out = Vec::new();
        push_floats(&f, &mut out).unwrap();
        assert_eq!(out, vec![1.0, -2.5, 0.125]);
        assert!(r.next_field().unwrap().is_none());
    }

    #[test]
    fn unpacked_float_field() {
        // Field 3, wire type 5 (key 0x1d), twice.
        let mut bytes = vec![0x1d];
        bytes.extend_from_slice(&0.5f32.to_le_bytes());
        bytes.push(0x1d);
        bytes.extend_from_slice(&(-7.0f32).to_le_bytes());
        let mut r = Reader::new(&bytes);
        let mut out = Vec::new();
        while let Some(f) = r.next_field().unwrap() {
            assert_eq!(f.value.wire_type(), WireType::Fixed32);
            push_floats(&f, &mut out).unwrap();
        }
        assert_eq!(out, vec![0.5, -7.0]);
    }

    #[test]
    fn packed_and_unpacked_uint32() {
        // Field 4 packed: key 0x22, len 4, varints 1, 300, 5.
        let bytes = [0x22, 4, 0x01, 0xac, 0x02, 0x05, 0x20, 0xd3, 0x03];
        // ... followed by field 4 unpacked (key 0x20) = 467 (0xd3 0x03).
        let mut r = Reader::new(&bytes);
        let mut out = Vec::new();
        while let Some(f) = r.next_field().unwrap() {
            push_u32s(&f, &mut out).unwrap();
        }
        assert_eq!(out, vec![1, 300, 5, 467]);

        // A varint above u32::MAX is an error.
        let mut b = vec![0x20];
        enc_varint(1 << 32, &mut b);
        let f = Reader::new(&b).next_field().unwrap().unwrap();
        assert!(push_u32s(&f, &mut Vec::new()).is_err());
    }

    #[test]
    fn nested_message() {
        // Outer: field 1 (len-delimited) containing {field 2 varint 0, field 4 varint 9},
        // then outer field 3 varint 1.
        let inner = [0x10, 0x00, 0x20, 0x09];
        let mut bytes = vec![0x0a, inner.len() as u8];
        bytes.extend_from_slice(&inner);
        bytes.extend_from_slice(&[0x18, 0x01]);

        let mut r = Reader::new(&bytes);
        let f1 = r.next_field().unwrap().unwrap();
        assert_eq!(f1.number, 1);
        let Value::LengthDelimited(sub) = f1.value else {
            panic!("expected length-delimited, got {:?}", f1.value)
        };
        let mut ir = Reader::new(sub);
        let a = ir.next_field().unwrap().unwrap();
        assert_eq!((a.number, a.value), (2, Value::Varint(0)));
        let b = ir.next_field().unwrap().unwrap();
        assert_eq!((b.number, b.value), (4, Value::Varint(9)));
        assert!(ir.next_field().unwrap().is_none());

        let f3 = r.next_field().unwrap().unwrap();
        assert_eq!((f3.number, f3.value), (3, Value::Varint(1)));
        assert!(r.next_field().unwrap().is_none());
    }

    #[test]
    fn truncated_and_invalid_fields() {
        // Length says 5, only 2 bytes follow.
        let e = Reader::new(&[0x0a, 5, 1, 2]).next_field().unwrap_err();
        assert!(e.reason.contains("truncated"), "{e}");
        // fixed32 cut short.
        assert!(Reader::new(&[0x1d, 1, 2]).next_field().is_err());
        // Field number 0.
        assert!(Reader::new(&[0x00, 0x00]).next_field().is_err());
        // Group and invalid wire types.
        assert!(Reader::new(&[0x0b]).next_field().is_err());
        assert!(Reader::new(&[0x0e]).next_field().is_err());
        // Packed float run not a multiple of 4.
        let f = Reader::new(&[0x1a, 3, 0, 0, 0])
            .next_field()
            .unwrap()
            .unwrap();
        assert!(push_floats(&f, &mut Vec::new()).is_err());
        // Float expected, varint found.
        let f = Reader::new(&[0x18, 1]).next_field().unwrap().unwrap();
        assert!(push_floats(&f, &mut Vec::new()).is_err());
    }
}
