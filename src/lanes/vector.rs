//! The lane type the kernels are written over: `N` i32 lanes and their masks, with the handful of
//! operations the sensing needs. Three implementations: [`Portable`] (plain arrays, any width: what
//! the tests run the kernels on at widths this machine has no instructions for), `x86::Avx2`
//! (8 lanes) and `x86::Avx512` (16 lanes). Every operation is exact integer arithmetic, wrapping
//! as the reference's release build does; the two float helpers are exact for the inputs the
//! kernels give them (src/lanes/sense.rs).

/// `N` lanes of i32. Masks are `Self::M`; `select(m, a, b)` takes `a` where `m` is set.
pub trait I32s: Copy {
    const N: usize;
    type M: Copy;
    /// The lane type of the wall walk ([`super::sense::march_blocks`]): two registers side by side
    /// where one alone would wait on its gathers (AVX-512), else this type.
    type Walk: I32s;
    fn splat(v: i32) -> Self;
    /// Lanes from `s[..N]`.
    fn load(s: &[i32]) -> Self;
    /// Lanes into `s[..N]`.
    fn store(self, s: &mut [i32]);
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    /// The low 32 bits of the product.
    fn mul(self, o: Self) -> Self;
    fn shl(self, k: u32) -> Self;
    /// Arithmetic shift right.
    fn shr(self, k: u32) -> Self;
    /// Logical shift right of each lane by its lane of `by` (0 <= by < 32).
    fn shr_logical(self, by: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn abs(self) -> Self;
    /// Bitwise and of two lanes' values.
    fn and_bits(a: Self, b: Self) -> Self;
    fn gt(self, o: Self) -> Self::M;
    fn eq(self, o: Self) -> Self::M;
    fn select(m: Self::M, a: Self, b: Self) -> Self;
    fn and(a: Self::M, b: Self::M) -> Self::M;
    fn or(a: Self::M, b: Self::M) -> Self::M;
    /// `a` and not `b`.
    fn and_not(a: Self::M, b: Self::M) -> Self::M;
    fn any(m: Self::M) -> bool;
    /// `table[i]` per lane; an `i` outside the table (which the kernels never give) reads its last
    /// entry.
    fn gather(table: &[i32], idx: Self) -> Self;
    /// `trunc(n / d)` through f64: exact for 0 <= n < 2^30 and 0 < d <= 2^14.
    fn div_f64(n: Self, d: Self) -> Self;
    /// `floor(sqrt(v))` through f64: exact for 0 <= v < 2^31.
    fn sqrt_f64(v: Self) -> Self;
    /// The lanes' wrapping sum.
    fn sum(self) -> i32;
}

/// Plain arrays of any width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Portable<const W: usize>(pub [i32; W]);

impl<const W: usize> Portable<W> {
    #[inline(always)]
    fn map(self, o: Self, f: impl Fn(i32, i32) -> i32) -> Self {
        Portable(std::array::from_fn(|l| f(self.0[l], o.0[l])))
    }
}

impl<const W: usize> I32s for Portable<W> {
    const N: usize = W;
    type Walk = Self;
    type M = [bool; W];
    fn splat(v: i32) -> Self {
        Portable([v; W])
    }
    fn load(s: &[i32]) -> Self {
        Portable(s[..W].try_into().expect("W lanes"))
    }
    fn store(self, s: &mut [i32]) {
        s[..W].copy_from_slice(&self.0)
    }
    fn add(self, o: Self) -> Self {
        self.map(o, i32::wrapping_add)
    }
    fn sub(self, o: Self) -> Self {
        self.map(o, i32::wrapping_sub)
    }
    fn mul(self, o: Self) -> Self {
        self.map(o, i32::wrapping_mul)
    }
    fn shl(self, k: u32) -> Self {
        Portable(self.0.map(|v| v.wrapping_shl(k)))
    }
    fn shr(self, k: u32) -> Self {
        Portable(self.0.map(|v| v >> k))
    }
    fn shr_logical(self, by: Self) -> Self {
        self.map(by, |v, b| ((v as u32) >> b) as i32)
    }
    fn min(self, o: Self) -> Self {
        self.map(o, i32::min)
    }
    fn max(self, o: Self) -> Self {
        self.map(o, i32::max)
    }
    fn abs(self) -> Self {
        Portable(self.0.map(i32::wrapping_abs))
    }
    fn and_bits(a: Self, b: Self) -> Self {
        a.map(b, |x, y| x & y)
    }
    fn gt(self, o: Self) -> [bool; W] {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    fn eq(self, o: Self) -> [bool; W] {
        std::array::from_fn(|l| self.0[l] == o.0[l])
    }
    fn select(m: [bool; W], a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
    }
    fn and(a: [bool; W], b: [bool; W]) -> [bool; W] {
        std::array::from_fn(|l| a[l] & b[l])
    }
    fn or(a: [bool; W], b: [bool; W]) -> [bool; W] {
        std::array::from_fn(|l| a[l] | b[l])
    }
    fn and_not(a: [bool; W], b: [bool; W]) -> [bool; W] {
        std::array::from_fn(|l| a[l] & !b[l])
    }
    fn any(m: [bool; W]) -> bool {
        m.iter().any(|&b| b)
    }
    fn gather(table: &[i32], idx: Self) -> Self {
        Portable(idx.0.map(|i| table[(i as u32).min(table.len() as u32 - 1) as usize]))
    }
    fn div_f64(n: Self, d: Self) -> Self {
        n.map(d, |n, d| (n as f64 / d as f64) as i32)
    }
    fn sqrt_f64(v: Self) -> Self {
        Portable(v.0.map(|v| (v as f64).sqrt() as i32))
    }
    #[inline(always)]
    fn sum(self) -> i32 {
        self.0.iter().fold(0i32, |s, &v| s.wrapping_add(v))
    }
}

/// Two lane values side by side: twice the width, two independent chains of instructions, so that
/// one's slow operations (gathers) overlap the other's.
#[derive(Clone, Copy)]
pub struct Pair<V>(pub V, pub V);

impl<V: I32s> I32s for Pair<V> {
    const N: usize = 2 * V::N;
    type Walk = Self;
    type M = (V::M, V::M);
    #[inline(always)]
    fn splat(v: i32) -> Self {
        Pair(V::splat(v), V::splat(v))
    }
    #[inline(always)]
    fn load(s: &[i32]) -> Self {
        Pair(V::load(s), V::load(&s[V::N..]))
    }
    #[inline(always)]
    fn store(self, s: &mut [i32]) {
        self.0.store(s);
        self.1.store(&mut s[V::N..]);
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Pair(self.0.add(o.0), self.1.add(o.1))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Pair(self.0.sub(o.0), self.1.sub(o.1))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Pair(self.0.mul(o.0), self.1.mul(o.1))
    }
    #[inline(always)]
    fn shl(self, k: u32) -> Self {
        Pair(self.0.shl(k), self.1.shl(k))
    }
    #[inline(always)]
    fn shr(self, k: u32) -> Self {
        Pair(self.0.shr(k), self.1.shr(k))
    }
    #[inline(always)]
    fn shr_logical(self, by: Self) -> Self {
        Pair(self.0.shr_logical(by.0), self.1.shr_logical(by.1))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pair(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pair(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pair(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn and_bits(a: Self, b: Self) -> Self {
        Pair(V::and_bits(a.0, b.0), V::and_bits(a.1, b.1))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::M {
        (self.0.gt(o.0), self.1.gt(o.1))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::M {
        (self.0.eq(o.0), self.1.eq(o.1))
    }
    #[inline(always)]
    fn select(m: Self::M, a: Self, b: Self) -> Self {
        Pair(V::select(m.0, a.0, b.0), V::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn and(a: Self::M, b: Self::M) -> Self::M {
        (V::and(a.0, b.0), V::and(a.1, b.1))
    }
    #[inline(always)]
    fn or(a: Self::M, b: Self::M) -> Self::M {
        (V::or(a.0, b.0), V::or(a.1, b.1))
    }
    #[inline(always)]
    fn and_not(a: Self::M, b: Self::M) -> Self::M {
        (V::and_not(a.0, b.0), V::and_not(a.1, b.1))
    }
    #[inline(always)]
    fn any(m: Self::M) -> bool {
        V::any(V::or(m.0, m.1))
    }
    #[inline(always)]
    fn gather(table: &[i32], idx: Self) -> Self {
        Pair(V::gather(table, idx.0), V::gather(table, idx.1))
    }
    #[inline(always)]
    fn div_f64(n: Self, d: Self) -> Self {
        Pair(V::div_f64(n.0, d.0), V::div_f64(n.1, d.1))
    }
    #[inline(always)]
    fn sqrt_f64(v: Self) -> Self {
        Pair(V::sqrt_f64(v.0), V::sqrt_f64(v.1))
    }
    #[inline(always)]
    fn sum(self) -> i32 {
        self.0.add(self.1).sum()
    }
}

#[cfg(target_arch = "x86_64")]
// crate-private: a value of these types made outside `dispatch`'s detected paths would run
// instructions the machine may lack (x86.rs)
#[allow(unsafe_code)]
pub(crate) mod x86;
