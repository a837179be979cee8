//! FIT: FAP Interpolation Table (vrml-face-nodes.md §1.6, §3.3), and visage's left/right
//! copy (bitstream.md §1.8) as the fallback.
//!
//! The FAP sets of `FAPs` (separated by -1) are the nodes of the FAP Interpolation Graph;
//! `Graph` lists (parent set, child set) links, and the listing order is each child's parent
//! priority: an unsent child FAP is computed from the first of its parents whose FAPs all
//! have a value. Computed FAPs count as available, so chains (A -> B -> C) resolve; the
//! evaluation makes at most one pass per link, so it always ends.
//!
//! Each child FAP f of a link with parent FAPs F_1..F_n is the rational polynomial
//! `f = Σ_i c_i δ_i Π_j F_j^{l_ij} / Σ_i b_i Π_j F_j^{m_ij}` (no denominator terms: the
//! denominator is 1). A zero, or non-finite, result for the denominator makes that link
//! unusable for this frame (the next parent is tried).
//!
//! Decisions where §1.6 / §3.3 are uncertain (document-and-switch rule; confirm with a real
//! FIT):
//! * MF flattening order: links in `Graph` order, child FAPs in set order, terms in order,
//!   exponents one per parent FAP in set order.
//! * `numeratorImpulse`, one value per numerator term: 0 = no impulse (δ = 1); v >= 1 = an
//!   impulse at select value a = v - 1 on the first high-level FAP (1 or 2) of the parent
//!   set: δ = 1 when viseme / expression a is selected with a non-zero amplitude (by select1
//!   or select2), else 0. A term without a high-level parent ignores its impulse.
//! * Value of FAP 1 / 2 as a polynomial variable: with an impulse at a, the amplitude of
//!   viseme / expression a (0..=63, see [`super::highlevel`]); without one, the sum of all
//!   amplitudes.

use crate::fap::tables::{group_of, LEFT_RIGHT_PAIRS, NUM_FAPS};

use super::state::{FapState, Origin};
use crate::face::FitTable;

/// Largest exponent (`numeratorExp` / `denominatorExp` bounds [0, 15]).
pub const MAX_EXPONENT: i32 = 15;
/// Largest term count per polynomial (`numeratorTerms` bounds [0, 10]).
pub const MAX_TERMS: i32 = 10;
/// Largest `numeratorImpulse` value (bounds [0, 1023]).
pub const MAX_IMPULSE: i32 = 1023;

/// A malformed FIT node: the field and the rule broken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("FIT {field}: {rule}")]
pub struct FitError {
    /// FIT field name as in the node (§1.6).
    pub field: &'static str,
    /// The rule broken.
    pub rule: String,
}

fn err(field: &'static str, rule: impl Into<String>) -> FitError {
    FitError { field, rule: rule.into() }
}

#[derive(Clone, Debug, PartialEq)]
struct Term {
    coef: f64,
    exps: Vec<u8>,
    impulse: Option<usize>,
}

#[derive(Clone, Debug, PartialEq)]
struct Func {
    fap: u8,
    num: Vec<Term>,
    den: Vec<Term>,
}

#[derive(Clone, Debug, PartialEq)]
struct Link {
    parent: usize,
    child: usize,
    funcs: Vec<Func>,
}

/// A validated FIT, ready to complete frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    sets: Vec<Vec<u8>>,
    links: Vec<Link>,
}

/// Reads the flattened MF fields in order, naming the field when one runs short.
struct Cursor<'a, T> {
    field: &'static str,
    data: &'a [T],
    pos: usize,
}

impl<'a, T: Copy> Cursor<'a, T> {
    fn new(field: &'static str, data: &'a [T]) -> Self {
        Cursor { field, data, pos: 0 }
    }
    fn next(&mut self) -> Result<T, FitError> {
        let v = self.data.get(self.pos).copied().ok_or_else(|| {
            err(self.field, format!("has {} values, more are needed by Graph and the term counts", self.data.len()))
        })?;
        self.pos += 1;
        Ok(v)
    }
    fn finish(&self) -> Result<(), FitError> {
        if self.pos == self.data.len() {
            Ok(())
        } else {
            Err(err(self.field, format!("has {} values, Graph and the term counts use {}", self.data.len(), self.pos)))
        }
    }
}

impl Fit {
    /// Validate and compile a FIT node.
    pub fn new(t: &FitTable) -> Result<Fit, FitError> {
        let mut sets: Vec<Vec<u8>> = Vec::new();
        let mut cur = Vec::new();
        for (i, &f) in t.faps.iter().enumerate() {
            match f {
                -1 => {
                    if cur.is_empty() {
                        return Err(err("FAPs", format!("empty FAP set ending at index {i}")));
                    }
                    sets.push(std::mem::take(&mut cur));
                }
                1..=68 => cur.push(f as u8),
                _ => {
                    return Err(err(
                        "FAPs",
                        format!("value {f} at index {i} is neither a FAP 1..68 nor the separator -1"),
                    ))
                }
            }
        }
        if !cur.is_empty() {
            sets.push(cur);
        }
        if !t.graph.len().is_multiple_of(2) {
            return Err(err("Graph", format!("has {} values, must be (parent, child) pairs", t.graph.len())));
        }
        let mut num_terms = Cursor::new("numeratorTerms", &t.numerator_terms);
        let mut den_terms = Cursor::new("denominatorTerms", &t.denominator_terms);
        let mut num_exp = Cursor::new("numeratorExp", &t.numerator_exp);
        let mut den_exp = Cursor::new("denominatorExp", &t.denominator_exp);
        let mut impulses = Cursor::new("numeratorImpulse", &t.numerator_impulse);
        let mut num_coefs = Cursor::new("numeratorCoefs", &t.numerator_coefs);
        let mut den_coefs = Cursor::new("denominatorCoefs", &t.denominator_coefs);
        let mut links = Vec::with_capacity(t.graph.len() / 2);
        // The length is even (checked above), so the pairs cover the whole graph.
        for (li, pair) in t.graph.chunks_exact(2).enumerate() {
            let &[from, to] = pair else { continue };
            let set = |v: i32| usize::try_from(v).ok().and_then(|v| Some((v, sets.get(v)?)));
            let (Some((parent, parent_set)), Some((child, child_set))) = (set(from), set(to)) else {
                return Err(err("Graph", format!("link {li} ({from} -> {to}) names a set outside 0..{}", sets.len())));
            };
            if parent == child {
                return Err(err("Graph", format!("link {li} joins set {parent} to itself")));
            }
            let n = parent_set.len();
            let mut funcs = Vec::with_capacity(child_set.len());
            for &fap in child_set {
                let k = num_terms.next()?;
                let p = den_terms.next()?;
                for (field, c) in [("numeratorTerms", k), ("denominatorTerms", p)] {
                    if !(0..=MAX_TERMS).contains(&c) {
                        return Err(err(
                            field,
                            format!("{c} terms for FAP {fap} of link {li}, allowed 0..={MAX_TERMS}"),
                        ));
                    }
                }
                let term = |exp: &mut Cursor<i32>, field: &'static str, coef: f64, impulse: Option<usize>| {
                    let mut exps = Vec::with_capacity(n);
                    for _ in 0..n {
                        let e = exp.next()?;
                        if !(0..=MAX_EXPONENT).contains(&e) {
                            return Err(err(
                                field,
                                format!("exponent {e} for FAP {fap} of link {li}, allowed 0..={MAX_EXPONENT}"),
                            ));
                        }
                        exps.push(e as u8);
                    }
                    Ok(Term { coef, exps, impulse })
                };
                let mut num = Vec::new();
                for _ in 0..k {
                    let imp = impulses.next()?;
                    if !(0..=MAX_IMPULSE).contains(&imp) {
                        return Err(err("numeratorImpulse", format!("{imp} outside 0..={MAX_IMPULSE}")));
                    }
                    let coef = f64::from(num_coefs.next()?);
                    let impulse = usize::try_from(imp - 1).ok();
                    num.push(term(&mut num_exp, "numeratorExp", coef, impulse)?);
                }
                let mut den = Vec::new();
                for _ in 0..p {
                    let coef = f64::from(den_coefs.next()?);
                    den.push(term(&mut den_exp, "denominatorExp", coef, None)?);
                }
                if num.iter().chain(den.iter()).any(|t| !t.coef.is_finite()) {
                    return Err(err(
                        "numeratorCoefs",
                        format!("a coefficient for FAP {fap} of link {li} is not finite"),
                    ));
                }
                funcs.push(Func { fap, num, den });
            }
            links.push(Link { parent, child, funcs });
        }
        for c in [&num_terms, &den_terms] {
            c.finish()?;
        }
        for c in [&num_exp, &den_exp, &impulses] {
            c.finish()?;
        }
        for c in [&num_coefs, &den_coefs] {
            c.finish()?;
        }
        Ok(Fit { sets, links })
    }

    /// The FAP sets (graph nodes).
    pub fn sets(&self) -> &[Vec<u8>] {
        &self.sets
    }

    /// Compute every FAP `wants` accepts that has no value yet and that some link can
    /// derive. Returns the number of FAPs computed.
    pub fn complete(&self, state: &mut FapState, wants: impl Fn(u8) -> bool) -> usize {
        let mut computed = 0;
        for _pass in 0..=self.links.len() {
            let mut changed = false;
            for link in &self.links {
                let Some(parents) = self.sets.get(link.parent) else { continue };
                if !parents.iter().all(|&f| available(state, f)) {
                    continue;
                }
                for func in &link.funcs {
                    if available(state, func.fap) || func.fap < 3 || !wants(func.fap) {
                        continue;
                    }
                    // Priority: an earlier link to the same child set that is usable wins;
                    // since links are visited in order within a pass, an earlier usable link
                    // has already set the FAP. An earlier link that is not yet usable may
                    // become usable in a later pass; it then loses to this one, which is the
                    // "first parent whose FAPs are all available" at this point.
                    if let Some(v) = evaluate(func, parents, state) {
                        if state.set_with(func.fap, v, Origin::Fit) {
                            computed += 1;
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        computed
    }
}

fn available(state: &FapState, fap: u8) -> bool {
    match fap {
        1 => state.viseme_sent,
        2 => state.expression_sent,
        _ => state.get(fap).is_some(),
    }
}

/// Value of a parent FAP as a polynomial variable, and the term's impulse factor.
fn variable(state: &FapState, fap: u8, impulse: Option<usize>) -> f64 {
    let amps: &[f64] = match fap {
        1 => &state.visemes,
        2 => &state.expressions,
        _ => return state.value(fap),
    };
    match impulse {
        Some(a) => amps.get(a).copied().unwrap_or(0.0),
        None => amps.iter().sum(),
    }
}

fn term_value(t: &Term, parents: &[u8], state: &FapState) -> f64 {
    let high = parents.iter().copied().find(|&f| f == 1 || f == 2);
    let delta = match (t.impulse, high) {
        (Some(a), Some(h)) => {
            if variable(state, h, Some(a)) > 0.0 {
                1.0
            } else {
                0.0
            }
        }
        _ => 1.0,
    };
    if delta == 0.0 {
        return 0.0;
    }
    let mut v = t.coef;
    for (&f, &e) in parents.iter().zip(t.exps.iter()) {
        if e > 0 {
            let imp = if Some(f) == high { t.impulse } else { None };
            v *= variable(state, f, imp).powi(i32::from(e));
        }
    }
    v
}

fn evaluate(func: &Func, parents: &[u8], state: &FapState) -> Option<f64> {
    let num: f64 = func.num.iter().map(|t| term_value(t, parents, state)).sum();
    let den: f64 = if func.den.is_empty() { 1.0 } else { func.den.iter().map(|t| term_value(t, parents, state)).sum() };
    let v = num / den;
    (den != 0.0 && v.is_finite()).then_some(v)
}

/// visage's `FAPs::interpolateLR` (bitstream.md §1.8, VQ-11): for each left/right pair, if
/// one side has a value and the other has none, copy it, when `wants` accepts the unset
/// side. Returns the number of FAPs copied.
pub fn copy_left_right(state: &mut FapState, wants: impl Fn(u8) -> bool) -> usize {
    let mut copied = 0;
    for &(l, r) in LEFT_RIGHT_PAIRS.iter() {
        for (from, to) in [(l, r), (r, l)] {
            if let (Some(v), None) = (state.get(from), state.get(to)) {
                if wants(to) && state.set_with(to, v, Origin::LrCopy) {
                    copied += 1;
                }
            }
        }
    }
    copied
}

/// Whether FAP n's group has fap_mask_type 2 in the state's frame.
pub fn in_mask_type_2_group(state: &FapState, fap: u8) -> bool {
    fap as usize <= NUM_FAPS && group_of(fap).is_some_and(|g| state.group_interpolates(g))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two nodes: {3 (open_jaw)} -> {4 5}: f4 = 0.5 F3, f5 = (F3^2) / (2 F3 + 100).
    fn small() -> FitTable {
        FitTable {
            faps: vec![3, -1, 4, 5, -1],
            graph: vec![0, 1],
            numerator_terms: vec![1, 1],
            denominator_terms: vec![0, 2],
            numerator_exp: vec![1, 2],
            denominator_exp: vec![1, 0],
            numerator_impulse: vec![0, 0],
            numerator_coefs: vec![0.5, 1.0],
            denominator_coefs: vec![2.0, 100.0],
        }
    }

    #[test]
    fn rational_polynomial_on_a_known_table() {
        let fit = Fit::new(&small()).unwrap();
        assert_eq!(fit.sets(), &[vec![3], vec![4, 5]]);
        let mut s = FapState::default();
        s.set(3, 200.0);
        assert_eq!(fit.complete(&mut s, |_| true), 2);
        assert_eq!(s.get(4), Some(100.0));
        assert_eq!(s.get(5), Some(40000.0 / 500.0));
        assert_eq!(s.origin(5), Origin::Fit);
        // A sent child is never overwritten, and nothing without the parent.
        let mut s = FapState::default();
        s.set(3, 200.0);
        s.set(4, -7.0);
        fit.complete(&mut s, |_| true);
        assert_eq!(s.get(4), Some(-7.0));
        let mut s = FapState::default();
        assert_eq!(fit.complete(&mut s, |_| true), 0);
        // Zero denominator: F3 = -50 -> 2(-50) + 100 = 0, f5 not computed.
        let mut s = FapState::default();
        s.set(3, -50.0);
        fit.complete(&mut s, |_| true);
        assert_eq!(s.get(5), None);
        assert_eq!(s.get(4), Some(-25.0));
    }

    #[test]
    fn parent_priority_and_chains() {
        // Sets: 0 {6}, 1 {7}, 2 {12}, 3 {13}. Links: 0 -> 1 (f7 = F6), 2 -> 1 (f7 = 3 F12),
        // 1 -> 3 (f13 = F7 + 1 via a constant term).
        let t = FitTable {
            faps: vec![6, -1, 7, -1, 12, -1, 13],
            graph: vec![0, 1, 2, 1, 1, 3],
            numerator_terms: vec![1, 1, 2],
            denominator_terms: vec![0, 0, 0],
            numerator_exp: vec![1, 1, 1, 0],
            denominator_exp: vec![],
            numerator_impulse: vec![0, 0, 0, 0],
            numerator_coefs: vec![1.0, 3.0, 1.0, 1.0],
            denominator_coefs: vec![],
        };
        let fit = Fit::new(&t).unwrap();
        let mut both = FapState::default();
        both.set(6, 10.0);
        both.set(12, 10.0);
        fit.complete(&mut both, |_| true);
        assert_eq!(both.get(7), Some(10.0), "first parent wins");
        assert_eq!(both.get(13), Some(11.0), "chain through a computed FAP");
        let mut second = FapState::default();
        second.set(12, 10.0);
        fit.complete(&mut second, |_| true);
        assert_eq!(second.get(7), Some(30.0), "second parent when the first is missing");
        let mut filtered = FapState::default();
        filtered.set(6, 1.0);
        fit.complete(&mut filtered, |f| f != 13);
        assert_eq!(filtered.get(13), None);
    }

    #[test]
    fn impulse_on_viseme_select() {
        // {1} -> {3}: open_jaw = 4 * amplitude(viseme 10 "aa") + 0 for others.
        let t = FitTable {
            faps: vec![1, -1, 3],
            graph: vec![0, 1],
            numerator_terms: vec![1],
            denominator_terms: vec![0],
            numerator_exp: vec![1],
            denominator_exp: vec![],
            numerator_impulse: vec![11],
            numerator_coefs: vec![4.0],
            denominator_coefs: vec![],
        };
        let fit = Fit::new(&t).unwrap();
        let mut s = FapState { viseme_sent: true, ..FapState::default() };
        s.visemes[10] = 42.0;
        s.visemes[1] = 21.0;
        fit.complete(&mut s, |_| true);
        assert_eq!(s.get(3), Some(168.0));
        let mut other = FapState { viseme_sent: true, ..FapState::default() };
        other.visemes[1] = 63.0;
        fit.complete(&mut other, |_| true);
        assert_eq!(other.get(3), Some(0.0));
    }

    #[test]
    fn malformed_tables_name_the_field() {
        let mut t = small();
        t.numerator_coefs.push(1.0);
        assert_eq!(Fit::new(&t).unwrap_err().field, "numeratorCoefs");
        let mut t = small();
        t.graph = vec![0, 5];
        assert_eq!(Fit::new(&t).unwrap_err().field, "Graph");
        let mut t = small();
        t.faps = vec![3, -1, -1, 4];
        assert_eq!(Fit::new(&t).unwrap_err().field, "FAPs");
        let mut t = small();
        t.numerator_exp = vec![1, 16];
        assert_eq!(Fit::new(&t).unwrap_err().field, "numeratorExp");
        let mut t = small();
        t.denominator_exp.clear();
        assert_eq!(Fit::new(&t).unwrap_err().field, "denominatorExp");
        let mut t = small();
        t.numerator_terms = vec![1, 11];
        assert_eq!(Fit::new(&t).unwrap_err().field, "numeratorTerms");
    }

    #[test]
    fn left_right_copy() {
        let mut s = FapState::default();
        s.set(6, 120.0);
        s.set(13, -5.0);
        s.set(21, 1.0);
        s.set(22, 2.0);
        assert_eq!(copy_left_right(&mut s, |_| true), 2);
        assert_eq!(s.get(7), Some(120.0));
        assert_eq!(s.origin(7), Origin::LrCopy);
        assert_eq!(s.get(12), Some(-5.0));
        assert_eq!(s.get(22), Some(2.0));
        let mut s = FapState::default();
        s.set(6, 1.0);
        assert_eq!(copy_left_right(&mut s, |_| false), 0);
    }
}
