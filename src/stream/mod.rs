//! What combines FAP and BAP sequences: the encoder parameter file (`.epf`, which drives
//! both parts of an FBA stream) and the comparison of decoded sequences. It sits above `fap`
//! and `bap` and below `bitstream`, so neither parameter set reaches the other.

pub mod compare;
pub mod epf;
