//! Limits (issue 10): hostile inputs of hundreds of megabytes are stopped early by a named,
//! configurable cap, and the error says which cap and how to raise it. Inputs are generated in
//! memory; every case stops after a bounded amount of work (depth or count caps), which keeps
//! the tests fast in both profiles.

use fba::vrml::{parse, parse_with_limits, ErrorKind, ParseLimits};

const MB: usize = 1 << 20;

fn vrml(body_prefix: &str, fill: &[u8], total: usize) -> Vec<u8> {
    let mut v = Vec::with_capacity(total);
    v.extend_from_slice(b"#VRML V2.0 utf8\n");
    v.extend_from_slice(body_prefix.as_bytes());
    v.extend_from_slice(&fill.repeat((total - v.len()) / fill.len()));
    v
}

#[test]
fn vrml_200_mb_of_open_brackets_fails_at_the_first() {
    let data = vrml("", b"[", 200 * MB);
    let e = parse(&data, "brackets.wrl").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Syntax { .. }), "{e}");
    assert_eq!((e.line, e.column), (2, 1), "{e}");
}

#[test]
fn vrml_200_mb_of_nested_groups_stops_at_the_depth_cap() {
    let data = vrml("", b"Group{children[", 200 * MB);
    let e = parse(&data, "deep.wrl").unwrap_err();
    match &e.kind {
        ErrorKind::Limit { what, limit, hint } => {
            assert_eq!((*what, *limit), ("nesting depth", ParseLimits::default().max_depth as u64));
            assert!(hint.contains("max_depth") && hint.contains("--max-vrml-depth"), "{hint}");
        }
        k => panic!("expected a limit error, got {k:?}"),
    }
    let s = e.to_string();
    assert!(s.contains("limit reached") && s.contains("raise with"), "{s}");
    // A configured cap moves the stop point.
    let e = parse_with_limits(&data, "deep.wrl", ParseLimits { max_depth: 10, ..ParseLimits::default() }).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Limit { limit: 10, .. }), "{e}");
}

#[test]
fn vrml_200_mb_of_values_stops_at_the_value_cap() {
    let data = vrml("Coordinate { point [ ", b"1 ", 200 * MB);
    let limits = ParseLimits { max_values: 1_000_000, ..ParseLimits::default() };
    let e = parse_with_limits(&data, "values.wrl", limits).unwrap_err();
    match &e.kind {
        ErrorKind::Limit { what, limit, hint } => {
            assert_eq!((*what, *limit), ("values in one field", 1_000_000));
            assert!(hint.contains("max_values"), "{hint}");
        }
        k => panic!("expected a limit error, got {k:?}"),
    }
}

#[test]
fn vrml_64_mb_number_is_a_located_value_error() {
    let data = vrml("Transform { translation ", b"9", 64 * MB);
    let e = parse(&data, "digits.wrl").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Value { .. }), "{e}");
    assert_eq!((e.line, e.column), (2, 25), "{e}");
}

#[test]
fn vrml_sfimage_of_absurd_size_is_refused_before_allocating() {
    let data = b"#VRML V2.0 utf8\nPixelTexture { image 2000000000 2000000000 4 0 }\n";
    let e = parse(data, "img.wrl").unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Limit { what: "values in one field", .. }), "{e}");
}

#[test]
fn vrml_proto_expansion_bomb_stops_at_the_node_cap() {
    // Each PROTO instantiates the previous one ten times: 10^8 nodes if expanded.
    let mut s = String::from("#VRML V2.0 utf8\nPROTO P0 [ ] { Group { } }\n");
    for i in 1..=8 {
        let prev = i - 1;
        let body: String = (0..10).map(|_| format!("P{prev} {{ }} ")).collect();
        s.push_str(&format!("PROTO P{i} [ ] {{ Group {{ children [ {body}] }} }}\n"));
    }
    s.push_str("P8 { }\n");
    let limits = ParseLimits { max_nodes: 100_000, ..ParseLimits::default() };
    let e = parse_with_limits(s.as_bytes(), "bomb.wrl", limits).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::Limit { what: "nodes", limit: 100_000, .. }), "{e}");
}

#[test]
fn points_json_200_mb_of_brackets_stops_at_serde_recursion_limit() {
    let s = format!("{{\"points\": {{\"2.1\": {}", "[".repeat(200 * MB));
    let e = fba::rig::parse_points(&s).unwrap_err();
    assert!(e.to_string().contains("recursion limit"), "{e}");
}

fn one_fap_sequence(frames: u32) -> fba::fap::FapSequence {
    let mut seq = fba::fap::FapSequence::new("long", 25.0);
    for n in 0..frames {
        let mut f = fba::fap::FapFrame::new(n);
        f.set(3, (n % 50) as i32);
        seq.frames.push(f);
    }
    seq
}

#[test]
fn decoder_frame_cap_stops_a_long_stream() {
    let enc = fba::bitstream::encode(&one_fap_sequence(5000), &fba::bitstream::EncoderSettings::default()).unwrap();
    let opts = fba::bitstream::DecoderOptions { max_frames: 1000, ..Default::default() };
    let out = fba::bitstream::decode(&enc.bytes, &opts);
    let e = out.error.expect("frame cap not enforced");
    assert_eq!(e.kind(), fba::bitstream::ErrorKind::Limit);
    assert!(matches!(e, fba::bitstream::DecodeError::FrameLimit { limit: 1000, .. }), "{e}");
    assert_eq!(out.sequence.frames.len(), 1000);
    assert!(e.to_string().contains("1000"), "{e}");
}

/// The frame-limit message says how to raise the limit (`DecoderOptions::max_frames`,
/// `fba decode --max-frames`); formerly known failure KF-limit-2.
#[test]
fn decoder_frame_cap_message_says_how_to_raise_it() {
    let enc = fba::bitstream::encode(&one_fap_sequence(50), &fba::bitstream::EncoderSettings::default()).unwrap();
    let opts = fba::bitstream::DecoderOptions { max_frames: 10, ..Default::default() };
    let e = fba::bitstream::decode(&enc.bytes, &opts).error.unwrap().to_string();
    assert!(e.contains("max_frames") || e.contains("--max-frames"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Default limits against huge hostile inputs (KF-limit-1, KF-limit-3). The fast tests use
// 64 MB inputs generated in memory and check that the default cap stops the parser early
// (the error names the cap and says how to raise it); the `#[ignore]`d ones use 1 GB inputs
// (run with `cargo test --release --test reliab_limits -- --ignored`).

use fba::fap::text::{ParamFileError, ReadLimits, ReadOptions};

const GB: usize = 1 << 30;

/// `prefix` then whole copies of `fill` up to `total` bytes, built in place (peak memory is the
/// input itself, so a measured peak shows what the parser adds).
fn repeat_to(prefix: &[u8], fill: &[u8], total: usize) -> Vec<u8> {
    let mut v = Vec::with_capacity(total);
    v.extend_from_slice(prefix);
    let count = (total - prefix.len()) / fill.len();
    let chunk = fill.repeat(count.min((1 << 20) / fill.len() + 1));
    let mut left = count;
    while left > 0 {
        let n = left.min(chunk.len() / fill.len());
        v.extend_from_slice(&chunk[..n * fill.len()]);
        left -= n;
    }
    v
}

fn assert_vrml_limit(e: &fba::vrml::VrmlError, what: &str, limit: u64, hint: &str) {
    match &e.kind {
        ErrorKind::Limit { what: w, limit: l, hint: h } => {
            assert_eq!((*w, *l), (what, limit), "{e}");
            assert!(h.contains(hint), "{e}");
        }
        k => panic!("expected a limit error, got {k:?}: {e}"),
    }
    let s = e.to_string();
    assert!(s.contains("limit reached") && s.contains("raise with"), "{s}");
}

fn vrml_default_value_cap(total: usize) {
    let data = repeat_to(b"#VRML V2.0 utf8\nIndexedFaceSet { coordIndex [ ", b"1 ", total);
    let e = parse(&data, "values.wrl").unwrap_err();
    let cap = ParseLimits::default().max_values;
    assert_eq!(cap, 1 << 24);
    assert_vrml_limit(&e, "values in one field", cap, "max_values");
    // It stopped at the cap: the error points at value cap + 1, not at the end of the input.
    assert_eq!(e.line, 2);
    assert_eq!(e.column as u64, 31 + 2 * cap, "{e}");
}

#[test]
fn vrml_64_mb_field_stops_at_the_default_value_cap() {
    vrml_default_value_cap(64 * MB);
}

#[test]
#[ignore = "1 GB input: run in release"]
fn vrml_1_gb_field_stops_at_the_default_value_cap() {
    vrml_default_value_cap(GB);
}

/// Many fields, each below `max_values`, add up to more than `max_total_values`.
fn vrml_total_value_cap(total: usize, limits: ParseLimits, per_field: usize) {
    let field = format!("IndexedFaceSet {{ coordIndex [ {}] }}\n", "1 ".repeat(per_field));
    let data = repeat_to(b"#VRML V2.0 utf8\n", field.as_bytes(), total);
    let e = parse_with_limits(&data, "fields.wrl", limits).unwrap_err();
    assert_vrml_limit(&e, "values in all fields", limits.max_total_values, "max_total_values");
    // The field that crossed the total is the first one whose end passes it.
    let fields_ok = limits.max_total_values as usize / per_field;
    assert_eq!(e.line, 2 + fields_ok, "{e}");
}

#[test]
fn vrml_64_mb_of_fields_stops_at_the_total_value_cap() {
    let limits = ParseLimits { max_total_values: 1_000_000, ..ParseLimits::default() };
    vrml_total_value_cap(64 * MB, limits, 30_000);
}

#[test]
#[ignore = "1 GB input and 2^25 values: run in release"]
fn vrml_1_gb_of_fields_stops_at_the_default_total_value_cap() {
    assert_eq!(ParseLimits::default().max_total_values, 1 << 25);
    vrml_total_value_cap(GB, ParseLimits::default(), 1 << 22);
}

fn vrml_default_node_cap(total: usize) {
    let data = repeat_to(b"#VRML V2.0 utf8\n", b"Group{}\n", total);
    let e = parse(&data, "nodes.wrl").unwrap_err();
    let cap = ParseLimits::default().max_nodes;
    assert_vrml_limit(&e, "nodes", cap, "max_nodes");
    assert_eq!(e.line as u64, 2 + cap, "{e}");
}

#[test]
fn vrml_64_mb_of_nodes_stops_at_the_default_node_cap() {
    vrml_default_node_cap(64 * MB);
}

#[test]
#[ignore = "1 GB input: run in release"]
fn vrml_1_gb_of_nodes_stops_at_the_default_node_cap() {
    vrml_default_node_cap(GB);
}

fn param_limit(e: &ParamFileError, what: &str, limit: u64, hint: &str) -> usize {
    match e {
        ParamFileError::Limit { what: w, limit: l, hint: h, line, .. } => {
            assert_eq!((*w, *l), (what, limit), "{e}");
            assert!(h.contains(hint), "{e}");
            assert!(e.to_string().contains("limit reached") && e.to_string().contains("raise with"), "{e}");
            *line
        }
        other => panic!("expected a limit error, got {other:?}"),
    }
}

/// One line of `0 ` after a valid header: refused at the line cap, after 1 MiB.
fn fap_giant_line(total: usize) {
    let data = repeat_to(b"2.1 x 25 1\n", b"0 ", total);
    let cap = ReadLimits::BUILT_IN.max_line_bytes as u64;
    let e = fba::fap::parse_fap(&data, "line.fap").unwrap_err();
    assert_eq!(param_limit(&e, "line length in bytes", cap, "--max-param-line"), 2);
    let e = fba::bap::parse_bap(&data, "line.bap").unwrap_err();
    assert_eq!(param_limit(&e, "line length in bytes", cap, "--max-param-line"), 2);
    let e = fba::stream::epf::parse_epf(&data[11..], "line.epf").unwrap_err();
    assert_eq!(param_limit(&e, "line length in bytes", cap, "--max-param-line"), 1);
}

#[test]
fn fap_64_mb_line_stops_at_the_default_line_cap() {
    fap_giant_line(64 * MB);
}

#[test]
#[ignore = "1 GB input: run in release"]
fn fap_1_gb_line_stops_at_the_default_line_cap() {
    fap_giant_line(GB);
}

/// Valid frames without end: refused at the frame cap.
fn fap_endless_frames(total: usize, limits: ReadLimits) {
    let frame = format!("{}\n0\n", ["0"; 68].join(" "));
    let data = repeat_to(b"2.1 x 25 1\n", frame.as_bytes(), total);
    let opts = ReadOptions { limits, ..Default::default() };
    let e = fba::fap::file::parse_fap_with(&data, "frames.fap", &opts).unwrap_err();
    let line = param_limit(&e, "frames", limits.max_frames as u64, "--max-param-frames");
    assert_eq!(line, 2 + 2 * limits.max_frames, "{e}");
}

#[test]
fn fap_64_mb_of_frames_stops_at_a_frame_cap() {
    fap_endless_frames(64 * MB, ReadLimits { max_frames: 20_000, ..ReadLimits::BUILT_IN });
}

#[test]
#[ignore = "1 GB input, 10^6 frames: run in release"]
fn fap_1_gb_of_frames_stops_at_the_default_frame_cap() {
    assert_eq!(ReadLimits::BUILT_IN.max_frames, 1_000_000);
    fap_endless_frames(GB, ReadLimits::BUILT_IN);
}

fn bap_endless_frames(total: usize, limits: ReadLimits) {
    let frame = format!("{}\n0\n", ["0"; 296].join(" "));
    let data = repeat_to(b"3.2 x 25 1\n", frame.as_bytes(), total);
    let opts = ReadOptions { limits, ..Default::default() };
    let e = fba::bap::file::parse_bap_with(&data, "frames.bap", &opts).unwrap_err();
    let line = param_limit(&e, "frames", limits.max_frames as u64, "--max-param-frames");
    assert_eq!(line, 2 + 2 * limits.max_frames, "{e}");
}

#[test]
fn bap_64_mb_of_frames_stops_at_a_frame_cap() {
    bap_endless_frames(64 * MB, ReadLimits { max_frames: 5_000, ..ReadLimits::BUILT_IN });
}

#[test]
#[ignore = "1 GB input, 10^6 frames: run in release"]
fn bap_1_gb_of_frames_stops_at_the_default_frame_cap() {
    bap_endless_frames(GB, ReadLimits::BUILT_IN);
}

fn epf_endless_frames(total: usize, limits: ReadLimits) {
    let data = repeat_to(b"", b"FBM 1\n", total);
    let opts = fba::stream::epf::EpfOptions { limits, ..Default::default() };
    let e = fba::stream::epf::parse_epf_with(&data, "frames.epf", &opts).unwrap_err();
    let line = param_limit(&e, "frames", limits.max_frames as u64, "--max-param-frames");
    assert_eq!(line, 1 + limits.max_frames, "{e}");
}

#[test]
fn epf_64_mb_of_frames_stops_at_a_frame_cap() {
    epf_endless_frames(64 * MB, ReadLimits { max_frames: 20_000, ..ReadLimits::BUILT_IN });
}

#[test]
#[ignore = "1 GB input, 10^6 frames: run in release"]
fn epf_1_gb_of_frames_stops_at_the_default_frame_cap() {
    epf_endless_frames(GB, ReadLimits::BUILT_IN);
}

/// A 1 GB file on disk (sparse: no disk space used) is refused by its size before any read.
#[test]
fn fap_bap_epf_files_of_1_gb_are_refused_by_size() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["big.fap", "big.bap", "big.epf"] {
        let path = dir.path().join(name);
        let f = std::fs::File::create(&path).unwrap();
        f.set_len(GB as u64).unwrap();
        let e = match name {
            "big.fap" => fba::fap::read_fap_file(&path).unwrap_err(),
            "big.bap" => fba::bap::read_bap_file(&path).unwrap_err(),
            _ => fba::stream::epf::read_epf_file(&path).unwrap_err(),
        };
        assert!(e.is_limit(), "{e}");
        let s = e.to_string();
        assert!(s.contains("1073741824 bytes") && s.contains("--max-param-bytes"), "{s}");
    }
    // A raised cap is honoured (checked on a 4 MiB file: reading 1 GB of a sparse file into
    // memory would only cost the test time). The file is then refused by its content.
    let path = dir.path().join("four-mib.fap");
    std::fs::File::create(&path).unwrap().set_len(4 << 20).unwrap();
    let small =
        ReadOptions { limits: ReadLimits { max_file_bytes: 1 << 20, ..ReadLimits::BUILT_IN }, ..Default::default() };
    let e = fba::fap::file::read_fap_file_with(&path, &small).unwrap_err();
    assert!(matches!(e, ParamFileError::TooLarge { .. }), "{e}");
    let raised = ReadOptions {
        limits: ReadLimits { max_file_bytes: 8 << 20, max_line_bytes: 1 << 10, ..ReadLimits::BUILT_IN },
        ..Default::default()
    };
    let e = fba::fap::file::read_fap_file_with(&path, &raised).unwrap_err();
    assert!(!matches!(e, ParamFileError::TooLarge { .. }), "{e}");
}
