//! Frequency models of the arithmetic coder (§2.2, §2.7).
//!
//! A model over n symbols has frequencies `freq[0..n]` and the **descending** cumulative
//! table `cum[k] = sum(freq[j], j >= k)`; symbol s owns `[cum[s+1], cum[s])` of
//! `[0, cum[0])`. Every model starts uniform (all frequencies 1). Adaptive models add 1 to
//! the coded symbol's frequency and halve all frequencies (rounding up) just before the update
//! that would start from a total of exactly [`MAX_FREQUENCY`].
//!
//! Two adaptive implementations give bit-identical results:
//! - [`LinearModel`] is the straightforward visage design: an explicit `cum` table, linear
//!   search and O(n) update. It is the reference the tests and the benchmark compare with.
//! - [`FenwickModel`] keeps the frequencies in a Fenwick (binary indexed) tree over ascending
//!   symbol order, so `cum[k] = total - prefix(k)`; search and update are O(log n). Alphabets
//!   reach 3,721 symbols (range code 31 at fap_quant 1), where this matters.
//!
//! [`Uniform`] is the one-shot intra model (a fresh uniform table used for one symbol), in
//! closed form.

/// The total at which an adaptive model is rescaled (§2.1 MAX_FREQUENCY).
pub const MAX_FREQUENCY: u32 = 16383;
/// Largest alphabet a model accepts: the total must stay below [`MAX_FREQUENCY`] at start.
pub const MAX_SYMBOLS: usize = MAX_FREQUENCY as usize - 1;

/// What the arithmetic coder needs from a model.
pub trait CumTable {
    /// Alphabet size n.
    fn symbols(&self) -> usize;
    /// `cum[0]`, the total frequency.
    fn total(&self) -> u32;
    /// `(cum[s + 1], cum[s])` for a symbol `s < n`.
    fn interval(&self, s: usize) -> (u32, u32);
    /// The symbol whose interval holds `target` (`target < total`): the smallest s with
    /// `cum[s + 1] <= target`, as the visage decoder's linear search finds it (§2.6 step 3).
    fn find(&self, target: u32) -> usize;
}

/// An adaptive model (one per parameter, persisting over P frames).
pub trait AdaptiveModel: CumTable + Clone + std::fmt::Debug {
    /// A fresh uniform model of `n` symbols (`1 <= n <= MAX_SYMBOLS`).
    fn uniform(n: usize) -> Self;
    /// Count one occurrence of `s` (rescaling first when the total is [`MAX_FREQUENCY`]).
    fn update(&mut self, s: usize);
}

/// A fresh uniform model used for exactly one symbol (intra coding, §2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Uniform {
    n: u32,
}

impl Uniform {
    /// `n` symbols, `1 <= n <= MAX_SYMBOLS` (callers check).
    pub fn new(n: usize) -> Self {
        Uniform { n: n as u32 }
    }
}

impl CumTable for Uniform {
    fn symbols(&self) -> usize {
        self.n as usize
    }
    fn total(&self) -> u32 {
        self.n
    }
    fn interval(&self, s: usize) -> (u32, u32) {
        let s = s as u32;
        (self.n - s - 1, self.n - s)
    }
    fn find(&self, target: u32) -> usize {
        (self.n - 1 - target) as usize
    }
}

/// The reference model: explicit frequency and descending cumulative tables (§2.2, §2.7).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LinearModel {
    freq: Vec<u32>,
    cum: Vec<u32>,
}

impl AdaptiveModel for LinearModel {
    fn uniform(n: usize) -> Self {
        LinearModel { freq: vec![1; n], cum: (0..=n).map(|j| (n - j) as u32).collect() }
    }

    fn update(&mut self, s: usize) {
        if self.cum.first() == Some(&MAX_FREQUENCY) {
            // cum has one entry more than freq: cum[j] pairs with freq[j], cum[n] is 0.
            let mut sum = 0;
            for (f, c) in self.freq.iter_mut().zip(self.cum.iter_mut()).rev() {
                *f = f.div_ceil(2);
                sum += *f;
                *c = sum;
            }
            if let Some(last) = self.cum.last_mut() {
                *last = 0;
            }
        }
        if let Some(f) = self.freq.get_mut(s) {
            *f += 1;
            for c in self.cum.iter_mut().take(s + 1) {
                *c += 1;
            }
        }
    }
}

impl CumTable for LinearModel {
    fn symbols(&self) -> usize {
        self.freq.len()
    }
    fn total(&self) -> u32 {
        self.cum.first().copied().unwrap_or(0)
    }
    fn interval(&self, s: usize) -> (u32, u32) {
        let cum = |j: usize| self.cum.get(j).copied().unwrap_or(0);
        (cum(s + 1), cum(s))
    }
    fn find(&self, target: u32) -> usize {
        let mut k = 1;
        while k < self.cum.len() - 1 && self.cum.get(k).is_some_and(|&c| c > target) {
            k += 1;
        }
        k - 1
    }
}

/// Distinct updated symbols a [`FenwickModel`] keeps as a sorted list before it builds its
/// tree. Inter models live for one group of pictures (a few dozen updates with short intra
/// periods), so most never need the O(n) tree over alphabets of up to 3,721 symbols.
const SPARSE_LIMIT: usize = 8;

/// The fast model. It starts as the uniform table plus a short sorted list of the symbols
/// coded so far with their extra counts (O(1) to create, O(k) per operation for k listed
/// symbols); past `SPARSE_LIMIT` symbols, or at the first rescale, it switches to a Fenwick
/// tree over the frequencies in ascending symbol order (O(log n) per operation).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FenwickModel {
    n: usize,
    total: u32,
    /// Largest power of two <= n (start of the binary descent).
    top: usize,
    /// Sparse form: (symbol, frequency - 1) for symbols above 1, ascending; unused once dense.
    extra: Vec<(u32, u32)>,
    /// Dense form (empty while sparse): frequencies and the 1-based Fenwick tree, `tree[i]`
    /// summing `freq[i - lowbit(i) .. i]`.
    freq: Vec<u32>,
    tree: Vec<u32>,
}

impl FenwickModel {
    fn is_dense(&self) -> bool {
        !self.freq.is_empty()
    }

    /// `freq[0] + ... + freq[m - 1]`.
    fn prefix(&self, mut m: usize) -> u32 {
        if !self.is_dense() {
            let extra: u32 = self.extra.iter().take_while(|&&(e, _)| (e as usize) < m).map(|&(_, x)| x).sum();
            return m as u32 + extra;
        }
        let mut sum = 0;
        while m > 0 {
            sum += self.tree.get(m).copied().unwrap_or(0);
            m &= m - 1;
        }
        sum
    }

    fn frequency(&self, s: usize) -> u32 {
        if self.is_dense() {
            return self.freq.get(s).copied().unwrap_or(0);
        }
        match self.extra.binary_search_by_key(&(s as u32), |&(e, _)| e) {
            Ok(k) => 1 + self.extra.get(k).map_or(0, |&(_, x)| x),
            Err(_) => 1,
        }
    }

    /// Switch to the dense form: the uniform tree (`tree[i] = lowbit(i)`, copied from a shared
    /// template) plus the listed extras added in O(k log n).
    fn densify(&mut self) {
        static TEMPLATE: std::sync::OnceLock<Vec<u32>> = std::sync::OnceLock::new();
        let n = self.n;
        let template = TEMPLATE.get_or_init(|| (0..=MAX_SYMBOLS).map(|i| (i & i.wrapping_neg()) as u32).collect());
        self.tree = match template.get(..=n) {
            Some(t) => t.to_vec(),
            None => (0..=n).map(|i| (i & i.wrapping_neg()) as u32).collect(),
        };
        self.freq = vec![1u32; n];
        for (e, x) in std::mem::take(&mut self.extra) {
            let e = e as usize;
            if let Some(f) = self.freq.get_mut(e) {
                *f += x;
            }
            let mut i = e + 1;
            while let Some(t) = self.tree.get_mut(i) {
                *t += x;
                i += i & i.wrapping_neg();
            }
        }
    }

    fn rebuild(&mut self) {
        let n = self.freq.len();
        if let Some(t) = self.tree.get_mut(1..) {
            t.copy_from_slice(&self.freq);
        }
        for i in 1..=n {
            let parent = i + (i & i.wrapping_neg());
            if parent <= n {
                let v = self.tree.get(i).copied().unwrap_or(0);
                if let Some(t) = self.tree.get_mut(parent) {
                    *t += v;
                }
            }
        }
        self.total = self.freq.iter().sum();
    }
}

impl AdaptiveModel for FenwickModel {
    fn uniform(n: usize) -> Self {
        let top = if n == 0 { 0 } else { 1 << (usize::BITS - 1 - n.leading_zeros()) };
        FenwickModel { n, total: n as u32, top, extra: Vec::new(), freq: Vec::new(), tree: Vec::new() }
    }

    fn update(&mut self, s: usize) {
        let n = self.n;
        if s >= n {
            return;
        }
        if self.total == MAX_FREQUENCY {
            if !self.is_dense() {
                self.densify();
            }
            for f in &mut self.freq {
                *f = f.div_ceil(2);
            }
            self.rebuild();
        }
        self.total += 1;
        if !self.is_dense() {
            match self.extra.binary_search_by_key(&(s as u32), |&(e, _)| e) {
                Ok(k) => {
                    if let Some(entry) = self.extra.get_mut(k) {
                        entry.1 += 1;
                    }
                }
                Err(k) => self.extra.insert(k, (s as u32, 1)),
            }
            if self.extra.len() > SPARSE_LIMIT {
                self.densify();
            }
            return;
        }
        if let Some(f) = self.freq.get_mut(s) {
            *f += 1;
        }
        // The tree has n + 1 entries: get_mut(i) is Some exactly while i <= n.
        let mut i = s + 1;
        while let Some(t) = self.tree.get_mut(i) {
            *t += 1;
            i += i & i.wrapping_neg();
        }
    }
}

impl CumTable for FenwickModel {
    fn symbols(&self) -> usize {
        self.n
    }
    fn total(&self) -> u32 {
        self.total
    }
    fn interval(&self, s: usize) -> (u32, u32) {
        let hi = self.total - self.prefix(s);
        (hi - self.frequency(s), hi)
    }
    fn find(&self, target: u32) -> usize {
        // Largest m with prefix(m) < total - target; that m is the symbol.
        let n = self.n;
        let mut rem = self.total - target;
        if !self.is_dense() {
            // prefix(m) = m + (extras of listed symbols below m): linear between entries.
            let mut acc = 0u32;
            for &(e, x) in &self.extra {
                if e + 1 + acc + x < rem {
                    acc += x;
                    continue;
                }
                return ((rem - 1 - acc) as usize).min(e as usize);
            }
            return ((rem - 1 - acc) as usize).min(n.saturating_sub(1));
        }
        let mut pos = 0;
        let mut step = self.top;
        while step > 0 {
            let next = pos + step;
            match self.tree.get(next) {
                Some(&t) if next <= n && t < rem => {
                    pos = next;
                    rem -= t;
                }
                _ => {}
            }
            step >>= 1;
        }
        pos.min(n.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn check_same(a: &LinearModel, b: &FenwickModel) {
        assert_eq!(a.total(), b.total());
        for s in 0..a.symbols() {
            assert_eq!(a.interval(s), b.interval(s), "symbol {s}");
        }
        for t in 0..a.total() {
            assert_eq!(a.find(t), b.find(t), "target {t}");
        }
    }

    #[test]
    fn uniform_tables_match_the_spec() {
        let m = LinearModel::uniform(5);
        assert_eq!(m.cum, vec![5, 4, 3, 2, 1, 0]);
        let u = Uniform::new(5);
        for s in 0..5 {
            assert_eq!(u.interval(s), m.interval(s));
        }
        for t in 0..5 {
            assert_eq!(u.find(t), m.find(t));
        }
        check_same(&m, &FenwickModel::uniform(5));
        check_same(&LinearModel::uniform(1), &FenwickModel::uniform(1));
    }

    #[test]
    fn rescale_happens_at_exactly_max_frequency() {
        let mut m = LinearModel::uniform(3);
        let mut f = FenwickModel::uniform(3);
        for _ in 0..(MAX_FREQUENCY - 3) {
            m.update(0);
            f.update(0);
        }
        assert_eq!(m.total(), MAX_FREQUENCY);
        m.update(2);
        f.update(2);
        // freq was [16381, 1, 1] -> [8191, 1, 1], then symbol 2 is counted.
        assert_eq!(m.freq, vec![8191, 1, 2]);
        assert_eq!(m.total(), 8194);
        check_same(&m, &f);
    }

    #[test]
    fn sparse_and_dense_forms_agree_with_linear_across_the_switch() {
        for n in [1usize, 2, 7, 100, 3721] {
            let mut a = LinearModel::uniform(n);
            let mut b = FenwickModel::uniform(n);
            for k in 0..(SPARSE_LIMIT * 3) {
                let s = (k * 7919) % n;
                a.update(s);
                b.update(s);
                if n <= 100 || k % 8 == 0 {
                    check_same(&a, &b);
                }
                assert_eq!(b.is_dense(), b.extra.is_empty() && n > 0 && k >= SPARSE_LIMIT.min(n));
            }
        }
    }

    proptest! {
        #[test]
        fn fenwick_equals_linear(n in 1usize..300, updates in proptest::collection::vec(any::<u16>(), 0..3000)) {
            let mut a = LinearModel::uniform(n);
            let mut b = FenwickModel::uniform(n);
            for (i, u) in updates.iter().enumerate() {
                let s = usize::from(*u) % n;
                a.update(s);
                b.update(s);
                if i % 97 == 0 {
                    let t = u32::from(*u) % a.total();
                    prop_assert_eq!(a.find(t), b.find(t));
                    prop_assert_eq!(a.interval(s), b.interval(s));
                }
            }
            check_same(&a, &b);
        }
    }
}
