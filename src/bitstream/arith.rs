//! The adaptive integer arithmetic coder (§2): a Witten–Neal–Cleary coder with 16-bit
//! registers and "opposite bits", zero-run stuffing after 22 coded zeros (§2.4), the
//! two-bit flush (§2.5), and the decoder's 16-bit look-ahead with its 14-bit rewind (§2.6).
//!
//! The encoder writes through a [`BitSink`]: a [`BitWriter`] emits, a [`BitCounter`] only
//! counts, so callers can price a choice exactly without emitting it (as rav1e's `ec.rs`).

use super::bits::{BitReader, BitWriter, EndOfData};
use super::model::CumTable;

/// Register top value (§2.1).
pub const TOP: i64 = 65535;
/// First quarter.
pub const Q1: i64 = 16384;
/// Half.
pub const HALF: i64 = 32768;
/// Third quarter.
pub const Q3: i64 = 49152;
/// After this many coded zeros a stuffing `1` is inserted (§2.4).
pub const ZERO_RUN_LIMIT: u32 = 22;
/// Bits the decoder reads at a segment start (§2.6).
pub const LOOKAHEAD_BITS: u32 = 16;
/// Raw bits the decoder moves back at a segment end (`adjust_bits`, §2.6).
pub const REWIND_BITS: u64 = 14;

/// Where encoder bits go.
pub trait BitSink {
    /// Append one bit.
    fn put(&mut self, bit: bool);
    /// Bits appended so far.
    fn position(&self) -> u64;
}

impl BitSink for BitWriter {
    fn put(&mut self, bit: bool) {
        self.put_bit(bit);
    }
    fn position(&self) -> u64 {
        self.len()
    }
}

/// A sink that counts bits and stores nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BitCounter {
    /// Bits counted.
    pub bits: u64,
}

impl BitSink for BitCounter {
    fn put(&mut self, _bit: bool) {
        self.bits += 1;
    }
    fn position(&self) -> u64 {
        self.bits
    }
}

/// The state at the end of an encoded segment, for the look-ahead check of §2.10 (VQ-14).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SegmentEnd {
    /// Bit position right after the segment's last bit.
    pub end: u64,
    /// Coded zeros at the end of the segment (the decoder's zero-run counter there).
    pub zerorun: u32,
}

/// Arithmetic encoder registers.
#[derive(Clone, Debug)]
pub struct ArithEncoder {
    low: i64,
    high: i64,
    pending: u64,
    zerorun: u32,
    /// Stuffing bits inserted so far.
    pub stuffed: u64,
}

impl Default for ArithEncoder {
    fn default() -> Self {
        ArithEncoder::new()
    }
}

impl ArithEncoder {
    /// Fresh registers (start of a segment).
    pub fn new() -> Self {
        ArithEncoder { low: 0, high: TOP, pending: 0, zerorun: 0, stuffed: 0 }
    }

    fn emit<S: BitSink>(&mut self, sink: &mut S, bit: bool) {
        if self.zerorun == ZERO_RUN_LIMIT {
            sink.put(true);
            self.stuffed += 1;
            self.zerorun = 0;
        }
        sink.put(bit);
        self.zerorun = if bit { 0 } else { self.zerorun + 1 };
    }

    fn bit_plus_opposite<S: BitSink>(&mut self, sink: &mut S, bit: bool) {
        self.emit(sink, bit);
        while self.pending > 0 {
            self.emit(sink, !bit);
            self.pending -= 1;
        }
    }

    /// Code symbol `s` (`s < table.symbols()`, callers check) with `table` (§2.3).
    pub fn encode<S: BitSink, T: CumTable + ?Sized>(&mut self, sink: &mut S, table: &T, s: usize) {
        let (lo, hi) = table.interval(s);
        let total = i64::from(table.total());
        let range = self.high - self.low + 1;
        self.high = self.low - 1 + range * i64::from(hi) / total;
        self.low += range * i64::from(lo) / total;
        loop {
            if self.high < HALF {
                self.bit_plus_opposite(sink, false);
            } else if self.low >= HALF {
                self.bit_plus_opposite(sink, true);
                self.low -= HALF;
                self.high -= HALF;
            } else if self.low >= Q1 && self.high < Q3 {
                self.pending += 1;
                self.low -= Q1;
                self.high -= Q1;
            } else {
                break;
            }
            self.low *= 2;
            self.high = 2 * self.high + 1;
        }
    }

    /// End the segment (§2.5) and reset the registers for the next one.
    pub fn flush<S: BitSink>(&mut self, sink: &mut S) -> SegmentEnd {
        self.pending += 1;
        let bit = self.low >= Q1;
        self.bit_plus_opposite(sink, bit);
        let end = SegmentEnd { end: sink.position(), zerorun: self.zerorun };
        self.low = 0;
        self.high = TOP;
        self.zerorun = 0;
        end
    }
}

/// Why the arithmetic decoder stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArithError {
    /// The data ended at this bit.
    EndOfData(u64),
    /// A `0` where the stuffing `1` after 22 zeros must be ("marker bit stuffing error").
    Stuffing(u64),
    /// The code register left the interval (only possible on corrupt input).
    Desync(u64),
}

impl From<EndOfData> for ArithError {
    fn from(e: EndOfData) -> Self {
        ArithError::EndOfData(e.pos)
    }
}

/// How the decoder ends a segment (VQ-14).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Rewind {
    /// Exactly 14 raw bits back, stuffing violations in the look-ahead are errors: the
    /// visage decoder (default; never accepts a stream visage cannot read).
    #[default]
    Visage,
    /// Back to the end of the segment's coded bits, discounting stuffing decisions taken in
    /// the look-ahead beyond it (§2.10 analysis, *uncertain*; reads streams hit by VQ-14).
    Tolerant,
}

/// Arithmetic decoder registers plus the de-stuffing reader state.
#[derive(Clone, Debug)]
pub struct ArithDecoder {
    low: i64,
    high: i64,
    code: i64,
    zerorun: u32,
    mode: Rewind,
    /// De-stuffed bits read in this segment.
    read: u64,
    /// Raw position after each of the last 16 de-stuffed bits.
    ring: [u64; 16],
    /// Index of a tolerated stuffing violation (tolerant mode).
    violation: Option<(u64, u64)>,
}

impl ArithDecoder {
    /// Start a segment (`decoder_reset`): read the 16 look-ahead bits.
    pub fn start(reader: &mut BitReader<'_>, mode: Rewind) -> Result<Self, ArithError> {
        let mut d =
            ArithDecoder { low: 0, high: TOP, code: 0, zerorun: 0, mode, read: 0, ring: [0; 16], violation: None };
        for _ in 0..LOOKAHEAD_BITS {
            let b = d.next_bit(reader)?;
            d.code = 2 * d.code + b;
        }
        Ok(d)
    }

    fn next_bit(&mut self, reader: &mut BitReader<'_>) -> Result<i64, ArithError> {
        let at = reader.pos();
        let mut bit = reader.read_bit()?;
        if self.zerorun == ZERO_RUN_LIMIT {
            if !bit {
                match self.mode {
                    Rewind::Visage => return Err(ArithError::Stuffing(at)),
                    Rewind::Tolerant => {
                        // Take it as a coded bit; valid only if it lies in the look-ahead.
                        self.violation.get_or_insert((self.read, at));
                        self.zerorun = 0;
                    }
                }
            } else {
                bit = reader.read_bit()?;
                self.zerorun = u32::from(!bit);
            }
        } else {
            self.zerorun = if bit { 0 } else { self.zerorun + 1 };
        }
        // Always Some: the ring has 16 slots.
        if let Some(slot) = self.ring.get_mut((self.read % 16) as usize) {
            *slot = reader.pos();
        }
        self.read += 1;
        Ok(i64::from(bit))
    }

    /// Decode one symbol with `table` (§2.6).
    pub fn decode<T: CumTable + ?Sized>(&mut self, reader: &mut BitReader<'_>, table: &T) -> Result<usize, ArithError> {
        let total = i64::from(table.total());
        let range = self.high - self.low + 1;
        if self.code < self.low || self.code > self.high || total <= 0 {
            return Err(ArithError::Desync(reader.pos()));
        }
        let target = ((self.code - self.low + 1) * total - 1) / range;
        if !(0..total).contains(&target) {
            return Err(ArithError::Desync(reader.pos()));
        }
        let s = table.find(target as u32);
        let (lo, hi) = table.interval(s);
        self.high = self.low - 1 + range * i64::from(hi) / total;
        self.low += range * i64::from(lo) / total;
        loop {
            if self.high < HALF {
            } else if self.low >= HALF {
                self.code -= HALF;
                self.low -= HALF;
                self.high -= HALF;
            } else if self.low >= Q1 && self.high < Q3 {
                self.code -= Q1;
                self.low -= Q1;
                self.high -= Q1;
            } else {
                break;
            }
            self.low *= 2;
            self.high = 2 * self.high + 1;
            let b = self.next_bit(reader)?;
            self.code = 2 * self.code + b;
        }
        Ok(s)
    }

    /// End the segment (`adjust_bits`): put the reader on the first bit after it.
    pub fn finish(self, reader: &mut BitReader<'_>) -> Result<(), ArithError> {
        match self.mode {
            Rewind::Visage => {
                reader.seek(reader.pos().saturating_sub(REWIND_BITS));
            }
            Rewind::Tolerant => {
                let beyond = u64::from(LOOKAHEAD_BITS) - 2;
                if let Some((index, at)) = self.violation {
                    if index + beyond < self.read {
                        return Err(ArithError::Stuffing(at));
                    }
                }
                // Position after the last de-stuffed bit that belongs to the segment.
                let last_own = self.read - beyond - 1;
                // Always Some: the ring has 16 slots.
                if let Some(&at) = self.ring.get((last_own % 16) as usize) {
                    reader.seek(at);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::model::{AdaptiveModel, FenwickModel, Uniform};

    fn roundtrip(symbols: &[(usize, usize)], trailing: &[bool]) {
        let mut w = BitWriter::new();
        let mut enc = ArithEncoder::new();
        let mut models: Vec<FenwickModel> = symbols.iter().map(|&(n, _)| FenwickModel::uniform(n)).collect();
        for (i, &(_, s)) in symbols.iter().enumerate() {
            enc.encode(&mut w, &models[i], s);
            models[i].update(s);
        }
        let seg = enc.flush(&mut w);
        let end = w.len();
        assert_eq!(seg.end, end);
        for &b in trailing {
            w.put_bit(b);
        }
        let bytes = w.into_bytes();
        let mut r = BitReader::new(&bytes);
        let mut dec = ArithDecoder::start(&mut r, Rewind::Visage).unwrap();
        let mut models: Vec<FenwickModel> = symbols.iter().map(|&(n, _)| FenwickModel::uniform(n)).collect();
        for (i, &(_, s)) in symbols.iter().enumerate() {
            let got = dec.decode(&mut r, &models[i]).unwrap();
            assert_eq!(got, s);
            models[i].update(s);
        }
        dec.finish(&mut r).unwrap();
        assert_eq!(r.pos(), end);
    }

    #[test]
    fn empty_segment_is_two_bits() {
        let mut w = BitWriter::new();
        let mut enc = ArithEncoder::new();
        enc.flush(&mut w);
        assert_eq!(w.len(), 2);
        assert_eq!(w.bit(0), Some(false));
        assert_eq!(w.bit(1), Some(true));
        roundtrip(&[], &[true; 16]);
    }

    #[test]
    fn symbols_round_trip_and_rewind_lands_on_segment_end() {
        let syms: Vec<(usize, usize)> = (0..200).map(|i| (3721, (i * 37) % 3721)).collect();
        roundtrip(&syms, &[true; 16]);
        roundtrip(
            &[(1, 0), (2, 1), (15, 14), (127, 0)],
            &[true, false, true, true, true, true, true, true, true, true, true, true, true, true, true, true],
        );
    }

    #[test]
    fn stuffing_after_22_zeros() {
        // Symbol 3720 of a uniform 3721 model sits at the bottom of the interval: many zeros.
        let mut w = BitWriter::new();
        let mut enc = ArithEncoder::new();
        for _ in 0..10 {
            enc.encode(&mut w, &Uniform::new(3721), 3720);
        }
        enc.flush(&mut w);
        assert!(enc.stuffed > 0);
        let mut run = 0;
        for i in 0..w.len() {
            if w.bit(i) == Some(false) {
                run += 1;
                assert!(run <= 22);
            } else {
                run = 0;
            }
        }
        let syms: Vec<(usize, usize)> = (0..10).map(|_| (3721, 3720)).collect();
        roundtrip(&syms, &[true; 16]);
    }

    #[test]
    fn stuffing_violation_is_reported() {
        let bytes = [0u8; 8];
        let mut r = BitReader::new(&bytes);
        let mut dec = ArithDecoder::start(&mut r, Rewind::Visage).unwrap();
        let mut err = None;
        for _ in 0..10 {
            if let Err(e) = dec.decode(&mut r, &Uniform::new(3721)) {
                err = Some(e);
                break;
            }
        }
        assert_eq!(err, Some(ArithError::Stuffing(22)));
    }

    #[test]
    fn counter_counts_what_the_writer_writes() {
        let mut w = BitWriter::new();
        let mut c = BitCounter::default();
        let mut e1 = ArithEncoder::new();
        let mut e2 = ArithEncoder::new();
        for s in [5usize, 3000, 3720, 0, 1860] {
            e1.encode(&mut w, &Uniform::new(3721), s);
            e2.encode(&mut c, &Uniform::new(3721), s);
        }
        e1.flush(&mut w);
        e2.flush(&mut c);
        assert_eq!(w.len(), c.bits);
    }
}
