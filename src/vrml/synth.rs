//! Synthetic IndexedFaceSet-heavy VRML97 text for throughput and memory measurements
//! (`benches/vrml_parse.rs`, `examples/vrml_parse_file.rs`): grid meshes of 100 x 100 vertices
//! with 6-digit coordinates, texture coordinates and quads, the way mesh exporters write them.

use std::fmt::Write as _;

/// Text of at least `min_bytes` bytes (at least one mesh).
pub fn ifs_heavy(min_bytes: usize) -> Vec<u8> {
    const N: usize = 100;
    let mut out = String::with_capacity(min_bytes + (1 << 20));
    out.push_str("#VRML V2.0 utf8\n# synthetic IndexedFaceSet-heavy scene\n");
    let mut k = 0usize;
    while k == 0 || out.len() < min_bytes {
        let _ = write!(
            out,
            "DEF MESH{k} Transform {{\n  translation {} 0 0\n  children [\n    Shape {{\n      appearance Appearance {{ material Material {{ diffuseColor 0.8 0.7 0.6 }} }}\n      geometry IndexedFaceSet {{\n        creaseAngle 0.5\n        coord DEF MESH{k}-COORD Coordinate {{ point [\n",
            k as f32 * 2.5
        );
        for j in 0..N {
            for i in 0..N {
                let x = i as f32 / N as f32 - 0.5;
                let y = j as f32 / N as f32 - 0.5;
                let z = (x * 7.3 + k as f32).sin() * (y * 5.1).cos() * 0.123_456;
                let _ = writeln!(out, "          {x:.6} {y:.6} {z:.6},");
            }
        }
        out.push_str("        ] }\n        texCoord TextureCoordinate { point [\n");
        for j in 0..N {
            for i in 0..N {
                let _ = writeln!(out, "          {:.5} {:.5},", i as f32 / N as f32, j as f32 / N as f32);
            }
        }
        out.push_str("        ] }\n        coordIndex [\n");
        for j in 0..N - 1 {
            for i in 0..N - 1 {
                let a = j * N + i;
                let _ = writeln!(out, "          {}, {}, {}, {}, -1,", a, a + 1, a + N + 1, a + N);
            }
        }
        out.push_str("        ]\n      }\n    }\n  ]\n}\n");
        k += 1;
    }
    out.into_bytes()
}
