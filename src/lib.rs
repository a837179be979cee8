//! `fba`: an MPEG-4 Face and Body Animation toolchain (ISO/IEC 14496-1/-2).
//!
//! Data flow (see `DESIGN.md`):
//! photos -> [`estimate`] -> [`fap::FapSequence`] -> [`bitstream`] encode/decode ->
//! `.fba`; avatar `.wrl` -> [`vrml`] -> [`face::Avatar`] -> [`animate`] -> [`face::Pose`] ->
//! [`render`] / [`export`].

#![forbid(unsafe_code)]
#![warn(missing_docs)]
// No panics on any input: no unwrap/expect, and no indexing or slicing that can go out of
// bounds (each exception is an `allow` with its bound written beside it).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing))]
// `!(x >= 0.0)` is how this code rejects NaN along with the out-of-range values; the lint's
// `partial_cmp` spelling says the same less plainly.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod animate;
pub mod autorig;
pub mod bap;
pub mod bitstream;
pub mod body;
pub mod cli;
pub mod conformance;
pub mod demo;
pub mod estimate;
pub mod export;
pub mod face;
pub mod fap;
pub mod io;
pub mod render;
pub mod rig;
pub mod stream;
pub mod synthesis_eval;
pub mod video;
pub mod vrml;
