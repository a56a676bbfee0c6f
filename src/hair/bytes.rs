//! A bounds-checked little-endian reader over a byte slice, shared by the binary parsers.
//!
//! Every read checks the remaining length first, so a parser can never index past the end.
//! Array reads take a count, turn it into a byte size with checked 64-bit arithmetic and
//! compare that with what is left *before* allocating, so a hostile count cannot make us
//! reserve memory the file does not back.

use glam::Vec3;

/// Why a read failed; the parser turns this into a one-line `LoadError` message.
#[derive(Debug, Clone, PartialEq)]
pub enum ReadError {
    /// `what` needs `needed` bytes at `offset` but only `available` are left.
    Truncated {
        what: &'static str,
        offset: usize,
        needed: u64,
        available: usize,
    },
    /// `count × size` does not fit in 64 bits.
    Overflow {
        what: &'static str,
        count: u64,
        size: u64,
    },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Truncated {
                what,
                offset,
                needed,
                available,
            } => write!(
                f,
                "truncated: {what} needs {} bytes at offset {} but only {} remain",
                thousands(*needed),
                thousands(*offset as u64),
                thousands(*available as u64)
            ),
            ReadError::Overflow { what, count, size } => write!(
                f,
                "{what}: {} entries of {size} bytes overflow 64-bit arithmetic",
                thousands(*count)
            ),
        }
    }
}

/// `count * size` in u64, or an overflow error naming `what`.
pub fn array_bytes(what: &'static str, count: u64, size: u64) -> Result<u64, ReadError> {
    count
        .checked_mul(size)
        .ok_or(ReadError::Overflow { what, count, size })
}

/// A cursor over little-endian data.
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Reader { data, pos: 0 }
    }

    /// A reader starting at `offset` (which may be past the end: reads then fail cleanly).
    pub fn at(data: &'a [u8], offset: usize) -> Self {
        Reader { data, pos: offset }
    }

    pub fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    /// Takes the next `len` bytes (u64 so callers can pass unchecked products safely).
    pub fn take(&mut self, what: &'static str, len: u64) -> Result<&'a [u8], ReadError> {
        let available = self.remaining();
        let truncated = ReadError::Truncated {
            what,
            offset: self.pos,
            needed: len,
            available,
        };
        let len = usize::try_from(len).map_err(|_| truncated.clone())?;
        if len > available {
            return Err(truncated);
        }
        let start = self.pos;
        self.pos += len;
        Ok(&self.data[start..start + len])
    }

    /// Takes `count` records of `size` bytes each, checking the product first.
    pub fn take_array(
        &mut self,
        what: &'static str,
        count: u64,
        size: u64,
    ) -> Result<&'a [u8], ReadError> {
        let len = array_bytes(what, count, size)?;
        self.take(what, len)
    }

    fn array<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], ReadError> {
        let bytes = self.take(what, N as u64)?;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    pub fn u32(&mut self, what: &'static str) -> Result<u32, ReadError> {
        self.array::<4>(what).map(u32::from_le_bytes)
    }

    pub fn f32(&mut self, what: &'static str) -> Result<f32, ReadError> {
        self.array::<4>(what).map(f32::from_le_bytes)
    }

    /// `count` u16 values, widened to u32.
    pub fn u16_vec(&mut self, what: &'static str, count: u64) -> Result<Vec<u32>, ReadError> {
        let bytes = self.take_array(what, count, 2)?;
        Ok(bytes
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]) as u32)
            .collect())
    }

    pub fn f32_vec(&mut self, what: &'static str, count: u64) -> Result<Vec<f32>, ReadError> {
        let bytes = self.take_array(what, count, 4)?;
        Ok(pod_from_le(bytes, |c| {
            f32::from_le_bytes([c[0], c[1], c[2], c[3]])
        }))
    }

    /// `count` packed f32 triples.
    pub fn vec3_vec(&mut self, what: &'static str, count: u64) -> Result<Vec<Vec3>, ReadError> {
        let bytes = self.take_array(what, count, 12)?;
        Ok(pod_from_le(bytes, |c| vec3_at(c, 0)))
    }

    /// `count` f32 quadruples, keeping xyz and dropping w.
    pub fn vec4_xyz_vec(&mut self, what: &'static str, count: u64) -> Result<Vec<Vec3>, ReadError> {
        let bytes = self.take_array(what, count, 16)?;
        Ok(bytes.chunks_exact(16).map(|c| vec3_at(c, 0)).collect())
    }
}

/// Decodes packed little-endian records of `T` (f32 or `Vec3`, both plain f32 data).
///
/// On little-endian machines the file bytes already are the in-memory representation, so
/// one `memcpy` replaces per-value decoding (several times faster on large files);
/// elsewhere `decode` converts record by record.
fn pod_from_le<T: bytemuck::Pod>(bytes: &[u8], decode: impl Fn(&[u8]) -> T) -> Vec<T> {
    let size = std::mem::size_of::<T>();
    if cfg!(target_endian = "little") {
        let mut out = vec![T::zeroed(); bytes.len() / size];
        bytemuck::cast_slice_mut::<T, u8>(&mut out).copy_from_slice(bytes);
        out
    } else {
        bytes.chunks_exact(size).map(decode).collect()
    }
}

/// Reads three f32 at `at` in `b`; the caller guarantees `b.len() >= at + 12`.
fn vec3_at(b: &[u8], at: usize) -> Vec3 {
    let f = |i: usize| f32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    Vec3::new(f(at), f(at + 4), f(at + 8))
}

/// Little-endian writer helpers (the `.hair` writer uses them).
pub fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub fn put_f32(out: &mut Vec<u8>, v: f32) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub fn put_vec3(out: &mut Vec<u8>, v: Vec3) {
    put_f32(out, v.x);
    put_f32(out, v.y);
    put_f32(out, v.z);
}

/// `1234567` → `"1,234,567"`: error messages quote file sizes, which are easier to read grouped.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    // A comma goes before every digit whose distance from the end is a multiple of three.
    let lead = digits.len() % 3;
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && i % 3 == lead {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_little_endian_values() {
        let mut data = Vec::new();
        put_u32(&mut data, 0xDEADBEEF);
        put_f32(&mut data, 1.5);
        put_u16(&mut data, 7);
        let mut r = Reader::new(&data);
        assert_eq!(r.u32("a").unwrap(), 0xDEADBEEF);
        assert_eq!(r.f32("b").unwrap(), 1.5);
        assert_eq!(r.u16_vec("c", 1).unwrap(), vec![7]);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn refuses_reads_past_the_end() {
        let data = [0u8; 6];
        let mut r = Reader::new(&data);
        r.u32("a").unwrap();
        let err = r.u32("b").unwrap_err();
        assert!(matches!(
            err,
            ReadError::Truncated {
                needed: 4,
                available: 2,
                ..
            }
        ));
        // A failed read does not move the cursor.
        assert_eq!(r.remaining(), 2);
    }

    #[test]
    fn huge_counts_fail_before_allocating() {
        let data = [0u8; 16];
        let mut r = Reader::new(&data);
        assert!(matches!(
            r.vec3_vec("p", u64::MAX),
            Err(ReadError::Overflow { .. })
        ));
        assert!(matches!(
            r.f32_vec("p", u32::MAX as u64),
            Err(ReadError::Truncated { .. })
        ));
        let mut past = Reader::at(&data, 100);
        assert_eq!(past.remaining(), 0);
        assert!(past.u32("x").is_err());
    }

    #[test]
    fn groups_thousands() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(588_968), "588,968");
        assert_eq!(thousands(u64::MAX), "18,446,744,073,709,551,615");
    }
}
