//! VRML97 parser and writer: fixtures round-trip, syntax features, located errors, limits.

use std::path::{Path, PathBuf};

use fba::vrml::{self, ErrorKind, FieldValue, Node, ParseLimits, Scene, Statement, Untyped};

fn fixtures() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("real")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if matches!(p.extension().and_then(|e| e.to_str()), Some("wrl" | "bt")) {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(out.len() >= 6, "fixtures missing: {out:?}");
    out
}

fn parse_file(p: &Path) -> Scene {
    let bytes = std::fs::read(p).unwrap();
    vrml::parse(&bytes, &p.display().to_string()).unwrap_or_else(|e| panic!("{e}"))
}

fn err(text: &str) -> vrml::VrmlError {
    vrml::parse(text.as_bytes(), "t.wrl").expect_err("should fail")
}

#[test]
fn every_fixture_round_trips() {
    for p in fixtures() {
        let scene = parse_file(&p);
        let text = vrml::write(&scene);
        let again =
            vrml::parse(text.as_bytes(), "rewritten").unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.display()));
        assert_eq!(again, scene, "{}", p.display());
        // The canonical form is a fixed point.
        assert_eq!(vrml::write(&again), text, "{}", p.display());
    }
}

#[test]
fn header_variants() {
    assert_eq!(
        vrml::parse(b"#VRML V2.0 utf8 comment\nGroup {}", "a").unwrap().header.as_deref(),
        Some("#VRML V2.0 utf8 comment")
    );
    assert_eq!(vrml::parse(b"Group {}", "a").unwrap().header, None);
    assert!(vrml::parse(b"#X3D V3.0 utf8\nGroup {}", "a").is_ok());
    let e = err("#VRML V1.0 ascii\nSeparator {}");
    assert!(e.to_string().contains("VRML 1.0 is not supported"), "{e}");
}

#[test]
fn syntax_tour_values() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml/syntax_tour.wrl");
    let s = parse_file(&p);
    let table = s.find_def("TABLE").unwrap();
    assert_eq!(table.get("rotation"), Some(&FieldValue::SFRotation([0.0, 1.0, 0.0, 1.25])));
    let kids = table.get("children").unwrap().nodes();
    // DEF TOP is shared with the USE in the third child.
    let top = &kids[0];
    let reused = kids[3].get("children").unwrap().nodes()[0].clone();
    assert!(std::sync::Arc::ptr_eq(top, &reused));
    // SFImage with hex pixels.
    let app = match top.get("appearance") {
        Some(FieldValue::SFNode(Some(a))) => a.clone(),
        other => panic!("{other:?}"),
    };
    let Some(FieldValue::SFNode(Some(tex))) = app.get("texture") else { panic!() };
    let Some(FieldValue::SFImage(img)) = tex.get("image") else { panic!() };
    assert_eq!((img.width, img.height, img.components), (2, 2, 3));
    assert_eq!(img.pixels, vec![0xFF0000, 0x00FF00, 0x0000FF, 0xFFFFFF]);
    // PROTO instance expanded through IS.
    let leg = &kids[1];
    assert_eq!(leg.type_name, "Leg");
    let e = leg.expansion.as_ref().unwrap();
    assert_eq!(e.type_name, "Transform");
    assert_eq!(e.get("translation"), Some(&FieldValue::SFVec3f([0.9, -1.0, 0.9])));
    // Default taken from the interface when the instance omits the field; IS on MFNode.
    let leg2 = kids[2].expansion.as_ref().unwrap();
    let group = &leg2.get("children").unwrap().nodes()[1];
    assert_eq!(group.get("children").unwrap().nodes().len(), 1);
    // EXTERNPROTO instance kept generically, no expansion.
    assert_eq!(kids[4].type_name, "Lamp");
    assert!(kids[4].expansion.is_none());
    assert_eq!(kids[4].get("power"), Some(&FieldValue::SFFloat(60.0)));
    // Hex SFInt32, unknown node kept with inferred values.
    assert_eq!(kids[5].get("whichChoice"), Some(&FieldValue::SFInt32(0)));
    let unk = &kids[6];
    assert_eq!(
        unk.get("foo"),
        Some(&FieldValue::Untyped(Untyped::Numbers { bracketed: false, values: vec![1.0, 2.0, 3.0] }))
    );
    assert_eq!(unk.get("baz"), Some(&FieldValue::SFString("x".into())));
    assert_eq!(unk.get("empty"), Some(&FieldValue::Untyped(Untyped::EmptyList)));
    assert!(matches!(unk.get("node"), Some(FieldValue::SFNode(Some(_)))));
    // Script interface with a negative hex field and a node field.
    let script = s.find_def("SCRIPT").unwrap();
    assert_eq!(script.interface.len(), 4);
    assert_eq!(script.interface[2].value, Some(FieldValue::SFInt32(-16)));
    // String escapes and multi-line strings.
    let info = s.nodes().find(|n| n.type_name == "WorldInfo").unwrap();
    assert_eq!(info.get("title"), Some(&FieldValue::SFString("escapes: \"quoted\" and \\backslash\\".into())));
    assert_eq!(info.get("info"), Some(&FieldValue::MFString(vec!["multi\nline".into(), "ünïcödé".into()])));
    assert_eq!(s.routes().len(), 2);
    assert!(s.statements.iter().any(|st| matches!(st, Statement::ExternProto(_))));
}

#[test]
fn bt_file_commands_and_def_routes() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml/bt_style.bt");
    let s = parse_file(&p);
    assert_eq!(s.header, None);
    let route = s.routes()[0];
    assert_eq!(route.def.as_deref(), Some("R1"));
    assert!(s
        .statements
        .iter()
        .any(|st| matches!(st, Statement::BtCommand(t) if t.starts_with("AT 1000") && t.contains("REPLACE"))));
}

#[test]
fn errors_have_location_expected_found() {
    let e = err("#VRML V2.0 utf8\nTransform {\n  translation 1 2 x\n}");
    assert_eq!((e.line, e.column), (3, 19));
    assert_eq!(e.source_name, "t.wrl");
    match &e.kind {
        ErrorKind::Syntax { expected, found } => {
            assert_eq!(expected, "a number");
            assert_eq!(found, "'x'");
        }
        k => panic!("{k:?}"),
    }
    assert!(e.to_string().starts_with("t.wrl:3:19: syntax error: expected a number, found 'x'"), "{e}");
}

#[test]
fn use_errors() {
    let e = err("Group { children USE NOPE }");
    assert_eq!(e.kind, ErrorKind::UndefinedUse { name: "NOPE".into() });
    let e = err("DEF A Group { children [ Group { children USE A } ] }");
    assert_eq!(e.kind, ErrorKind::Cycle { name: "A".into() });
    let e = err("Group { children IS x }");
    assert!(matches!(e.kind, ErrorKind::BadIs { .. }));
    let e = err("PROTO P [ field SFFloat a 1 ] { Transform { scale IS b } }");
    assert!(matches!(e.kind, ErrorKind::BadIs { .. }), "{e}");
    // DEF names in a PROTO body are local to it.
    let e = err("PROTO P [ ] { DEF IN Group { } } Group { children USE IN }");
    assert_eq!(e.kind, ErrorKind::UndefinedUse { name: "IN".into() });
}

#[test]
fn hostile_inputs_give_errors() {
    // Deep nesting hits the explicit limit, not the stack.
    let deep = "Group { children ".repeat(100_000);
    let e = err(&deep);
    assert!(e.is_limit(), "{e}");
    assert!(e.to_string().contains("limit reached: nesting depth 200 (raise with"), "{e}");
    let limits = ParseLimits { max_depth: 5, ..ParseLimits::default() };
    let ok = "Group { children Group { children Group { } } }";
    assert!(vrml::parse_with_limits(ok.as_bytes(), "a", limits).is_ok());
    // Huge numbers.
    assert!(matches!(err("Transform { translation 1e999 0 0 }").kind, ErrorKind::Value { .. }));
    assert!(matches!(err("Switch { whichChoice 99999999999999999999 }").kind, ErrorKind::Value { .. }));
    assert!(matches!(err("Box { size 1111111111111111111111111111111111111111 0 0 }").kind, ErrorKind::Value { .. }));
    // Invalid UTF-8 in a string and in a name.
    let e = vrml::parse(b"WorldInfo { title \"\xff\xfe\" }", "a").unwrap_err();
    assert!(e.to_string().contains("UTF-8"), "{e}");
    let e = vrml::parse(b"Gr\xffoup { }", "a").unwrap_err();
    assert!(e.to_string().contains("UTF-8"), "{e}");
    // Truncations at every byte of a fixture never panic; most are errors.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/vrml/syntax_tour.wrl");
    let bytes = std::fs::read(p).unwrap();
    let mut errors = 0;
    for n in 0..bytes.len() {
        if vrml::parse(&bytes[..n], "cut").is_err() {
            errors += 1;
        }
    }
    assert!(errors > bytes.len() / 2);
    // Garbage.
    let garbage: Vec<u8> = (0..1_000_000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
    assert!(vrml::parse(&garbage, "garbage").is_err());
    // Exponential PROTO nesting is bounded by the node budget.
    let mut text = String::from("PROTO P0 [ ] { Group { } }\n");
    for k in 1..40 {
        text.push_str(&format!("PROTO P{k} [ ] {{ Group {{ children [ P{} {{ }} P{} {{ }} ] }} }}\n", k - 1, k - 1));
    }
    text.push_str("P39 { }");
    let e =
        vrml::parse_with_limits(text.as_bytes(), "bomb", ParseLimits { max_nodes: 100_000, ..ParseLimits::default() })
            .unwrap_err();
    assert!(e.is_limit(), "{e}");
}

/// 1 GB of garbage: an error, quickly, not a crash (run with `--ignored`).
#[test]
#[ignore]
fn one_gigabyte_of_garbage() {
    let mut big = vec![b'['; 1 << 30];
    big[0] = b'G';
    assert!(vrml::parse(&big, "big").is_err());
    let big: Vec<u8> = (0..1u64 << 30).map(|i| (i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 56) as u8).collect();
    assert!(vrml::parse(&big, "big").is_err());
}

#[test]
fn built_scene_writes_and_parses() {
    let coord =
        Node::new("Coordinate").def("C").with("point", FieldValue::MFVec3f(vec![[0.0, 0.0, 0.0], [1.0, 0.5, -0.25]]));
    let interp = Node::new("CoordinateInterpolator")
        .def("I")
        .with("key", FieldValue::MFFloat(vec![0.0, 1.0]))
        .with("keyValue", FieldValue::MFVec3f(vec![[0.0; 3]; 4]));
    let clock = Node::new("TimeSensor")
        .def("CLOCK")
        .with("cycleInterval", FieldValue::SFTime(2.0))
        .with("loop", FieldValue::SFBool(true));
    let scene = Scene::new()
        .with_node(Node::new("Shape").with(
            "geometry",
            FieldValue::SFNode(Some(
                Node::new("IndexedFaceSet").with("coord", FieldValue::SFNode(Some(coord.into_ref()))).into_ref(),
            )),
        ))
        .with_node(clock)
        .with_node(interp)
        .with_route("CLOCK", "fraction_changed", "I", "set_fraction")
        .with_route("I", "value_changed", "C", "set_point");
    let text = vrml::write(&scene);
    assert!(text.contains("ROUTE CLOCK.fraction_changed TO I.set_fraction"), "{text}");
    assert_eq!(vrml::parse(text.as_bytes(), "built").unwrap(), scene);
}

/// Fuzz findings of 2026-12-15 (`fuzz/corpus/vrml_parse/regressions/`): a field set before it
/// is declared in the same node is refused at the declaration; a one-string MFString in an
/// untyped field survives the round trip as an MFString.
#[test]
fn declared_after_use_is_refused_and_one_string_lists_round_trip() {
    let e = err("#VRML V2.0 utf8\nScript {\n  x 0.4\n  field MFTime x [ 1 ]\n}\n");
    assert!(matches!(e.kind, ErrorKind::Syntax { .. }), "{e}");
    assert_eq!((e.line, e.column), (4, 3), "{e}");
    assert!(e.to_string().contains("field 'x'"), "{e}");
    let text = b"#VRML V2.0 utf8\nScript { info [ \"only\" ] }\n";
    let scene = vrml::parse(text, "one.wrl").unwrap();
    let again = vrml::parse(vrml::write(&scene).as_bytes(), "again.wrl").unwrap();
    assert_eq!(again, scene);
}
