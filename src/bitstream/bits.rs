//! Bit I/O for the FBA stream: an MSB-first bit writer and a position-based bit reader,
//! both on `bitvec`. No syntax lives here: the header code ([`super::syntax`]) and the
//! arithmetic coder ([`super::arith`]) are built on these two types.
//!
//! Positions are in bits from the start of the stream. The reader can be moved back (the
//! arithmetic decoder's 14-bit rewind, §2.6) and can peek 32 bits at any position (the
//! byte-aligned start-code peeks of §1.2) without moving.

use bitvec::prelude::*;

/// Bits needed to reach the next byte boundary as the visage decoder counts them for its
/// start-code peeks (§1.2, \[VB\] `nextbits_bytealigned`): from an aligned position the peek
/// skips one whole byte.
pub fn peek_position(pos: u64) -> u64 {
    (pos / 8 + 1) * 8
}

/// Appends bits MSB-first.
///
/// Bits are OR-ed into a byte vector directly (the encoder's hot path: one call per coded
/// bit); reads of what was written go through a `bitvec` view of it.
#[derive(Clone, Debug, Default)]
pub struct BitWriter {
    bytes: Vec<u8>,
    len: u64,
}

impl BitWriter {
    /// An empty writer.
    pub fn new() -> Self {
        BitWriter::default()
    }

    /// Bits written so far.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Append one bit.
    pub fn put_bit(&mut self, bit: bool) {
        let offset = (self.len % 8) as u32;
        if offset == 0 {
            self.bytes.push(0);
        }
        if bit {
            if let Some(last) = self.bytes.last_mut() {
                *last |= 0x80 >> offset;
            }
        }
        self.len += 1;
    }

    /// Append the `n` low bits of `value`, most significant first (`n <= 32`).
    pub fn put_bits(&mut self, value: u32, n: u32) {
        debug_assert!(n <= 32);
        for i in (0..n).rev() {
            self.put_bit((value >> i) & 1 == 1);
        }
    }

    fn view(&self) -> &BitSlice<u8, Msb0> {
        let bits = self.bytes.view_bits::<Msb0>();
        bits.get(..usize::try_from(self.len).unwrap_or(usize::MAX)).unwrap_or(bits)
    }

    /// The bit at a position already written.
    pub fn bit(&self, pos: u64) -> Option<bool> {
        usize::try_from(pos).ok().and_then(|p| self.view().get(p).map(|b| *b))
    }

    /// 32 bits starting at `pos`, if that many were written.
    pub fn peek32(&self, pos: u64) -> Option<u32> {
        peek_bits(self.view(), pos, 32)
    }

    /// Whether the writer sits on a byte boundary.
    pub fn is_aligned(&self) -> bool {
        self.len.is_multiple_of(8)
    }

    /// The bytes (the last byte padded with zeros if the length is not a multiple of 8).
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

fn peek_bits(bits: &BitSlice<u8, Msb0>, pos: u64, n: u32) -> Option<u32> {
    let start = usize::try_from(pos).ok()?;
    let end = start.checked_add(n as usize)?;
    let slice = bits.get(start..end)?;
    Some(slice.iter().fold(0u32, |acc, b| (acc << 1) | u32::from(*b)))
}

/// Reads bits MSB-first from a byte slice; reading past the end is an error, never a panic.
///
/// Single bits (the arithmetic decoder's hot path) are read from the bytes directly; fields
/// and peeks go through the `bitvec` view.
#[derive(Clone, Debug)]
pub struct BitReader<'a> {
    bytes: &'a [u8],
    bits: &'a BitSlice<u8, Msb0>,
    pos: u64,
}

/// The reader ran out of data at this bit position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EndOfData {
    /// Position of the first missing bit.
    pub pos: u64,
}

impl<'a> BitReader<'a> {
    /// A reader at bit 0 of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        BitReader { bytes, bits: bytes.view_bits::<Msb0>(), pos: 0 }
    }

    /// Current position in bits.
    pub fn pos(&self) -> u64 {
        self.pos
    }

    /// Total length in bits.
    pub fn len(&self) -> u64 {
        self.bits.len() as u64
    }

    /// Whether the input is empty.
    pub fn is_empty(&self) -> bool {
        self.bits.is_empty()
    }

    /// Move to an absolute position (may lie past the end; the next read then fails).
    pub fn seek(&mut self, pos: u64) {
        self.pos = pos;
    }

    /// Read one bit.
    #[inline]
    pub fn read_bit(&mut self) -> Result<bool, EndOfData> {
        let byte = usize::try_from(self.pos >> 3).ok().and_then(|i| self.bytes.get(i));
        match byte {
            Some(&b) => {
                let bit = (b >> (7 - (self.pos & 7))) & 1 == 1;
                self.pos += 1;
                Ok(bit)
            }
            None => Err(EndOfData { pos: self.pos }),
        }
    }

    /// Read `n <= 32` bits as an unsigned number, MSB first.
    pub fn read_bits(&mut self, n: u32) -> Result<u32, EndOfData> {
        match peek_bits(self.bits, self.pos, n) {
            Some(v) => {
                self.pos += u64::from(n);
                Ok(v)
            }
            None => Err(EndOfData { pos: self.len().max(self.pos) }),
        }
    }

    /// 32 bits at `pos` without moving, if available.
    pub fn peek32(&self, pos: u64) -> Option<u32> {
        peek_bits(self.bits, pos, 32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_read_fields() {
        let mut w = BitWriter::new();
        w.put_bit(true);
        w.put_bits(0b01, 2);
        w.put_bits(25, 8);
        w.put_bits(0xDEAD_BEEF, 32);
        assert_eq!(w.len(), 43);
        assert!(!w.is_aligned());
        assert_eq!(w.peek32(11), Some(0xDEAD_BEEF));
        let bytes = w.into_bytes();
        assert_eq!(bytes.len(), 6);
        let mut r = BitReader::new(&bytes);
        assert_eq!(r.read_bit(), Ok(true));
        assert_eq!(r.read_bits(2), Ok(1));
        assert_eq!(r.read_bits(8), Ok(25));
        assert_eq!(r.read_bits(32), Ok(0xDEAD_BEEF));
        assert_eq!(r.pos(), 43);
        // 5 padding bits remain, then the end.
        assert_eq!(r.read_bits(5), Ok(0));
        assert_eq!(r.read_bit(), Err(EndOfData { pos: 48 }));
        assert!(r.read_bits(3).is_err());
        r.seek(11);
        assert_eq!(r.read_bits(32), Ok(0xDEAD_BEEF));
    }

    #[test]
    fn peek_position_skips_a_byte_when_aligned() {
        assert_eq!(peek_position(32), 40);
        assert_eq!(peek_position(33), 40);
        assert_eq!(peek_position(39), 40);
        assert_eq!(peek_position(0), 8);
    }
}
