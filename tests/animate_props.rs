//! Property tests: blending FAP states is linear. (The FaceDefMesh formula's properties are in
//! `tests/animate_formula.rs`.)

use fba::animate::FapState;
use proptest::prelude::*;

proptest! {
    #[test]
    fn blend_is_linear(a in -1000.0f64..1000.0, b in -1000.0f64..1000.0, w in 0.0f64..1.0) {
        let mut x = FapState::default();
        x.set(3, a);
        let mut y = FapState::default();
        y.set(3, b);
        let m = FapState::blend(&x, &y, w);
        prop_assert!((m.value(3) - (a + (b - a) * w)).abs() < 1e-9);
    }
}
