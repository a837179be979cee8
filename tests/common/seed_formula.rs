//! The test oracle: the seed's eq. 8-10 (vrml-face-nodes.md §3.1) transcribed case by case,
//! in f64, for one vertex, with nothing shared with the library's implementation
//! (`fba::animate::deform::CompiledMesh`). Notation as in the text: borders I_1 < ... < I_n
//! (here `b[0..n]`), slopes D_1..D_{n-1} (here `d[0..n-1]`), k the interval holding 0, j the
//! interval holding F. F outside [I_1, I_n] extends the first / last interval (the library's
//! default) unless `clamp`.

use glam::DVec3;

/// Displacement (before the FAPU factor `u` is applied it is in model units per FAP unit;
/// the result is times `u`) of a vertex with slopes `d` on borders `b` at FAP value `f`.
/// `magnitude` selects the alternative sign of the negative branch. `None` when the table
/// is not one the seed's formula defines (fewer than 2 borders, not increasing, 0 outside).
// The sums run over i as the equations write them.
#[allow(clippy::needless_range_loop)]
pub fn displacement(b: &[i32], d: &[DVec3], f: f64, u: f64, magnitude: bool, clamp: bool) -> Option<DVec3> {
    let n = b.len();
    if n < 2 || d.len() != n - 1 {
        return None;
    }
    for w in b.windows(2) {
        if w[0] >= w[1] {
            return None;
        }
    }
    let border = |i: usize| f64::from(b[i]);
    if border(0) > 0.0 || border(n - 1) < 0.0 {
        return None;
    }
    let f = if clamp { f.clamp(border(0), border(n - 1)) } else { f };
    // The interval of x: j with I_j <= x <= I_{j+1}; below I_1 the first, above I_n the last.
    let interval_of = |x: f64| -> usize {
        let mut j = 0;
        while j + 1 < n - 1 && x >= border(j + 1) {
            j += 1;
        }
        j
    };
    let k = interval_of(0.0);
    let j = interval_of(f);
    let sum = if j == k {
        // eq. 10
        f * d[k]
    } else if j > k {
        // eq. 8: (I_{k+1} - 0) D_k + sum_{i=k+1}^{j-1} (I_{i+1} - I_i) D_i + (F - I_j) D_j
        let mut s = (border(k + 1) - 0.0) * d[k];
        for i in (k + 1)..j {
            s += (border(i + 1) - border(i)) * d[i];
        }
        s + (f - border(j)) * d[j]
    } else {
        // eq. 9: (F - I_{j+1}) D_j + sum_{i=j+1}^{k-1} (I_i - I_{i+1}) D_i + (I_k - 0) D_k
        let mut s = (f - border(j + 1)) * d[j];
        for i in (j + 1)..k {
            s += (border(i) - border(i + 1)) * d[i];
        }
        s + (border(k) - 0.0) * d[k]
    };
    let sum = if magnitude && f < 0.0 { -sum } else { sum };
    Some(u * sum)
}

#[test]
fn oracle_by_hand() {
    // The spec's example table.
    let b = [-1000, 0, 500, 1000];
    let d = [DVec3::X, DVec3::new(0.9, 0.0, 0.0), DVec3::new(1.5, 0.0, 4.0)];
    assert_eq!(displacement(&b, &d, 700.0, 1.0, false, false), Some(DVec3::new(750.0, 0.0, 800.0)));
    assert_eq!(displacement(&b, &d, -400.0, 1.0, false, false), Some(DVec3::new(-400.0, 0.0, 0.0)));
    // 0 inside [-100, 50]: 50 X + 50 Y at 100, not 150 X + 50 Y.
    let b = [-100, 50, 300];
    let d = [DVec3::X, DVec3::Y];
    assert_eq!(displacement(&b, &d, 100.0, 1.0, false, false), Some(DVec3::new(50.0, 50.0, 0.0)));
    assert_eq!(displacement(&[10, 20], &[DVec3::X], 15.0, 1.0, false, false), None);
}
