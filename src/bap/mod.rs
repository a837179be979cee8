//! Body Animation Parameters: the BAP tables, BAP frames and sequences, and the ASCII `.bap`
//! file (`shared/spec/bitstream.md` §1.6, §8.3).

pub mod file;
pub mod frame;
pub mod tables;

pub use file::{parse_bap, read_bap_file, write_bap, write_bap_file, BapFile, BapFileError};
pub use frame::{BapFrame, BapSequence};
pub use tables::{BapInfo, BapUnit, BqpTable, BAPS, BAP_GROUPS, BAP_PRED_SCALE, NUM_BAPS, NUM_BAP_GROUPS};
