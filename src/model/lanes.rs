//! Four lanes of f64 — one per wheel — and the transcendental functions the tyre needs
//! on them, for the vectorised right-hand side; and their one-value forms ([`sin_cos1`],
//! [`atan1`], [`exp1`], [`ln`], [`pow`]) for everything else a run computes, so that no
//! glibc transcendental (whose variant, and last bits, depend on the CPU) is on its path.
//!
//! The functions are generic over [`Lanes`], implemented twice: by `wide::f64x4` ([`F4`],
//! two SSE2 registers on the portable baseline) and, on x86-64, by [`avx2::Avx4`] (one
//! 256-bit register), the kernel compiled for AVX2 and chosen at start-up where the CPU
//! has it ([`Path`]). `wide`'s own `atan`, `sin` and `exp` are documented
//! as non-deterministic (they may use FMA where a CPU has it), so the functions here are
//! written with nothing but IEEE-exact lane operations — `+ − × ÷`, comparisons, selects
//! and bit moves — in a fixed order, and no fused multiply–add. Every lane of every
//! path therefore gives the same bits on every x86-64 CPU, and the same as
//! [`atan`], [`sin`] and [`exp`] applied one lane at a time (`f64x4` of one value).
//!
//! The polynomials are Cephes' (S. L. Moshier, *Methods and Programs for Mathematical
//! Functions*, 1989): atan with its three-interval reduction, sin with a three-part
//! Cody–Waite reduction by π/2, exp with a Padé form after reduction by ln 2. Measured
//! against the platform's libm (tests below): within 2 ulp.
//!
//! For the tyre's chain of arctangents and sines, which sets the cost of an evaluation
//! by its latency more than by its count of operations, three forms save steps on that
//! chain: [`atan_ratio`] takes a quotient as numerator and denominator (one division
//! instead of three), [`exp_ratio`] hands back e^x as a quotient (no division), and
//! [`sin_folded`] covers |x| ≤ 3π/2 with one polynomial evaluated by Estrin's scheme.

// The coefficients are written as Cephes publishes them (more digits than an f64 holds).
#![allow(clippy::excessive_precision)]

use std::ops::{Add, BitAnd, Div, Mul, Neg, Sub};
use wide::{f64x4, u64x4};

/// Four f64 lanes on the portable baseline (`wide::f64x4`: two SSE2 registers).
pub type F4 = f64x4;

/// Which instructions the vector kernel runs on. Every path gives the same bits: the
/// same IEEE operations in the same order, no FMA.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Path {
    /// `wide::f64x4` compiled for the x86-64 baseline (two SSE2 registers per vector).
    #[default]
    Sse2,
    /// One 256-bit AVX register per vector ([`avx2::Avx4`]), where the CPU has AVX2.
    Avx2,
}

impl Path {
    /// The path's name (`sse2`, `avx2`), as `ROLLSWEEP_SIMD` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Path::Sse2 => "sse2",
            Path::Avx2 => "avx2",
        }
    }

    /// Whether this CPU can run the path.
    pub fn supported(self) -> bool {
        match self {
            Path::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Path::Avx2 => false,
        }
    }

    /// Every path this CPU can run, the baseline first.
    pub fn all_supported() -> Vec<Path> {
        [Path::Sse2, Path::Avx2].into_iter().filter(|p| p.supported()).collect()
    }

    /// The path a run uses: `ROLLSWEEP_SIMD` (`sse2` or `avx2`) where set and supported,
    /// else the widest this CPU has. Read once per process.
    pub fn chosen() -> Path {
        static CHOSEN: std::sync::OnceLock<Path> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let forced = std::env::var("ROLLSWEEP_SIMD").ok();
            match forced.as_deref() {
                Some("sse2") => Path::Sse2,
                Some("avx2") if Path::Avx2.supported() => Path::Avx2,
                _ if Path::Avx2.supported() => Path::Avx2,
                _ => Path::Sse2,
            }
        })
    }
}

/// What the vector kernel needs of four f64 lanes: IEEE arithmetic, comparisons giving
/// all-ones or all-zeros masks, selects and sign-bit moves. Implemented by [`F4`] and,
/// on x86-64, by [`avx2::Avx4`], with the same semantics lane for lane (NaN included).
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + BitAnd<Output = Self>
{
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// The lanes of `a`.
    fn from_array(a: [f64; 4]) -> Self;
    /// The lanes as an array.
    fn to_array(self) -> [f64; 4];
    /// |x| (the sign bit cleared).
    fn abs(self) -> Self;
    /// self > o (ordered: false with NaN).
    fn simd_gt(self, o: Self) -> Self;
    /// self < o (ordered).
    fn simd_lt(self, o: Self) -> Self;
    /// self ≠ o (unordered: true with NaN).
    fn simd_ne(self, o: Self) -> Self;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> Self;
    /// `self ? t : f`, self a mask.
    fn select(self, t: Self, f: Self) -> Self;
    /// max(self, o); `self` where `o` is NaN (wide's definition).
    fn max(self, o: Self) -> Self;
    /// min(self, o); `self` where `o` is NaN.
    fn min(self, o: Self) -> Self;
    /// Lanes of self with the sign bits of `sign`.
    fn with_sign_of(self, sign: Self) -> Self;
    /// Lanes of self with the sign flipped where `sign`'s sign bit is set.
    fn flip_sign_by(self, sign: Self) -> Self;
    /// 2^n, for lanes holding integers n in [−1022, 1023].
    fn pow2(n: Self) -> Self;
    /// √x, correctly rounded (IEEE 754), so the same bits on every path.
    fn sqrt(self) -> Self;
}

impl Lanes for F4 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x4::splat(x)
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        f64x4::from(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        f64x4::to_array(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn simd_gt(self, o: Self) -> Self {
        f64x4::simd_gt(self, o)
    }
    #[inline(always)]
    fn simd_lt(self, o: Self) -> Self {
        f64x4::simd_lt(self, o)
    }
    #[inline(always)]
    fn simd_ne(self, o: Self) -> Self {
        f64x4::simd_ne(self, o)
    }
    #[inline(always)]
    fn is_finite(self) -> Self {
        f64x4::is_finite(self)
    }
    #[inline(always)]
    fn select(self, t: Self, f: Self) -> Self {
        f64x4::select(self, t, f)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64x4::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64x4::min(self, o)
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        let s = f64x4::splat(-0.0);
        f64x4::from_bits((self.to_bits() & !s.to_bits()) | (sign.to_bits() & s.to_bits()))
    }
    #[inline(always)]
    fn flip_sign_by(self, sign: Self) -> Self {
        f64x4::from_bits(self.to_bits() ^ (sign.to_bits() & f64x4::splat(-0.0).to_bits()))
    }
    #[inline(always)]
    fn pow2(n: Self) -> Self {
        // n sits in the low mantissa bits of n + MAGIC.
        let m = f64x4::splat(MAGIC);
        let k = (n + m).to_bits() - m.to_bits();
        f64x4::from_bits((k + u64x4::splat(1023)) << 52)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
}

const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: x + MAGIC − MAGIC rounds x to an integer

/// Rounds each lane to the nearest integer (ties to even), for |x| < 2^51.
#[inline(always)]
fn round<L: Lanes>(x: L) -> L {
    let m = L::splat(MAGIC);
    (x + m) - m
}

/// `mask ? t : f`, lane by lane (`mask` from a comparison: all ones or all zeros).
#[inline(always)]
fn select<L: Lanes>(mask: L, t: L, f: L) -> L {
    mask.select(t, f)
}

/// Lanes of `x` with the signs of `sign`.
#[inline(always)]
pub fn with_sign_of<L: Lanes>(x: L, sign: L) -> L {
    x.with_sign_of(sign)
}

/// p[0] x^(n−1) + … + p[n−1] (Horner, highest power first).
#[inline(always)]
fn poly<L: Lanes, const N: usize>(x: L, p: [f64; N]) -> L {
    let mut y = L::splat(p[0]);
    for c in &p[1..] {
        y = y * x + L::splat(*c);
    }
    y
}

/// x^N + q[0] x^(N−1) + … + q[N−1] (the leading coefficient 1).
#[inline(always)]
fn poly1<L: Lanes, const N: usize>(x: L, q: [f64; N]) -> L {
    let mut y = x + L::splat(q[0]);
    for c in &q[1..] {
        y = y * x + L::splat(*c);
    }
    y
}

/// Cephes' atan: P(z) and Q(z) of x_r (1 + z P(z)/Q(z)), z = x_r², highest power first.
const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904_122_785e-1,
    -1.615_753_718_733_365_076_637e1,
    -7.500_855_792_314_704_667_340e1,
    -1.228_866_684_490_136_173_410e2,
    -6.485_021_904_942_025_371_773e1,
];
/// Q(z) without its leading 1 (Q is monic).
const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306_297_962e1,
    1.650_270_098_316_988_542_046e2,
    4.328_810_604_912_902_668_951e2,
    4.853_903_996_359_136_964_868e2,
    1.945_506_571_482_613_964_425e2,
];

/// p[0] x⁷ + … + p[7] by Estrin's scheme: (p7 + p6 x) + (p5 + p4 x) x², and the same
/// for the upper four, joined with x⁴: three multiply–adds deep instead of Horner's
/// seven, for the sine at the end of the right-hand side's longest chain.
#[inline(always)]
fn estrin8<L: Lanes>(x: L, p: [f64; 8]) -> L {
    let k = L::splat;
    let x2 = x * x;
    let x4 = x2 * x2;
    let low = (k(p[7]) + k(p[6]) * x) + (k(p[5]) + k(p[4]) * x) * x2;
    let high = (k(p[3]) + k(p[2]) * x) + (k(p[1]) + k(p[0]) * x) * x2;
    low + high * x4
}

/// arctan, lane by lane, for every x (±∞ → ±π/2, NaN → NaN): [`atan_ratio`] of x/1,
/// whose every operation on d = 1 is exact, so that this is Cephes' atan as written.
#[inline(always)]
pub fn atan<L: Lanes>(a: L) -> L {
    atan_ratio(a, L::splat(1.0))
}

/// arctan(n/d), lane by lane, without first forming n/d: Cephes' three-interval
/// reduction (x_r = x, (x − 1)/(x + 1) or −1/x, with π/4 or π/2 added back) written over
/// the numerator and the denominator, so that a quotient costs one division fewer on
/// the right-hand side's longest chain (the tyre's slip angle w/u, B·x and B·κ). Then
/// Cephes' rational form x_r + x_r z P(z)/Q(z), z = x_r².
///
/// For finite n and d, and ±∞/1; 0/0 gives NaN, as arctan of 0/0 does. Within 2 ulp of
/// the exact arctan of the quotient (tested), for |n|, |d| < 2^1021.
#[inline(always)]
pub fn atan_ratio<L: Lanes>(n: L, d: L) -> L {
    const MOREBITS: f64 = 6.123_233_995_736_765_886_130e-17; // π/2 − fl(π/2)
    const T3P8: f64 = 2.414_213_562_373_095_048_80; // tan(3π/8)
    let (an, ad) = (n.abs(), d.abs());
    let big = an.simd_gt(L::splat(T3P8) * ad);
    let mid = an.simd_gt(L::splat(0.66) * ad);
    let xr = select(big, -ad, select(mid, an - ad, an)) / select(big, an, select(mid, an + ad, ad));
    let base = select(
        big,
        L::splat(std::f64::consts::FRAC_PI_2),
        select(mid, L::splat(std::f64::consts::FRAC_PI_4), L::splat(0.0)),
    );
    let tail = select(big, L::splat(MOREBITS), select(mid, L::splat(0.5 * MOREBITS), L::splat(0.0)));
    let z = xr * xr;
    let r = xr * (z * poly(z, ATAN_P) / poly1(z, ATAN_Q)) + xr;
    (base + (r + tail)).flip_sign_by(n).flip_sign_by(d)
}

/// sine, lane by lane, for |x| ≤ 2^20 (the tyre's arguments stay within ±4).
#[inline(always)]
pub fn sin<L: Lanes>(a: L) -> L {
    sin_cos(a).0
}

/// sine, lane by lane, for |x| ≤ 3π/2 only (the tyre's sin(C·arctan(·)) with C ≤ 2.4
/// stays within ±3.77): sin(π − |x|) = sin |x| folds the range onto [−π/2, π/2], where
/// one odd polynomial of degree 17 holds (fitted here to a relative error of 3e-19).
/// Half the operations of [`sin`], which reduces by π/2 and must pick between two
/// polynomials by the quadrant. Within 2 ulp of the exact sine (tested).
#[inline(always)]
pub fn sin_folded<L: Lanes>(a: L) -> L {
    const S: [f64; 8] = [
        2.721_175_879_748_93e-15,
        -7.642_991_582_462_092e-13,
        1.605_893_970_975_461e-10,
        -2.505_210_687_288_578_5e-8,
        2.755_731_921_113_828e-6,
        -1.984_126_984_120_922_6e-4,
        8.333_333_333_333_194e-3,
        -1.666_666_666_666_666_6e-1,
    ];
    const PI_LO: f64 = 1.224_646_799_147_353_2e-16; // π − fl(π)
    let x = a.abs();
    let beyond = x.simd_gt(L::splat(std::f64::consts::FRAC_PI_2));
    // fl(π) − x is exact for x in [π/2, 2π] (Sterbenz).
    let r = select(beyond, (L::splat(std::f64::consts::PI) - x) + L::splat(PI_LO), x);
    let zz = r * r;
    (r + r * (zz * estrin8(zz, S))).flip_sign_by(a)
}

/// sine and cosine together, lane by lane, for |x| ≤ 2^20: one reduction, both
/// polynomials, each picked by the quadrant.
#[inline(always)]
pub fn sin_cos<L: Lanes>(a: L) -> (L, L) {
    const S: [f64; 6] = [
        1.589_623_015_765_465_680_60e-10,
        -2.505_074_776_285_780_728_66e-8,
        2.755_731_362_138_572_452_13e-6,
        -1.984_126_982_958_953_859_96e-4,
        8.333_333_333_322_118_588_78e-3,
        -1.666_666_666_666_663_072_95e-1,
    ];
    const C: [f64; 6] = [
        -1.135_853_652_138_768_173_00e-11,
        2.087_570_084_197_473_167_78e-9,
        -2.755_731_417_929_673_881_12e-7,
        2.480_158_728_885_170_453_48e-5,
        -1.388_888_888_887_305_641_16e-3,
        4.166_666_666_666_659_292_18e-2,
    ];
    // π/2 in three parts, each with trailing zero bits, so that n·part is exact.
    const DP1: f64 = 1.570_796_251_296_997_070_312_5;
    const DP2: f64 = 7.549_789_415_861_596_353_36e-8;
    const DP3: f64 = 5.390_302_858_158_119_049_1e-15;
    let x = a.abs();
    let n = round(x * L::splat(std::f64::consts::FRAC_2_PI));
    let r = ((x - n * L::splat(DP1)) - n * L::splat(DP2)) - n * L::splat(DP3);
    let zz = r * r;
    let s = r + r * (zz * poly(zz, S));
    let c = (L::splat(1.0) - L::splat(0.5) * zz) + zz * zz * poly(zz, C);
    // The quadrant n mod 4: sin is s, c, −s, −c and cos is c, −s, −c, s for 0, 1, 2, 3.
    let q = n - L::splat(4.0) * round((n - L::splat(1.5)) * L::splat(0.25));
    let odd = (q - L::splat(2.0) * round((q - L::splat(0.5)) * L::splat(0.5))).simd_gt(L::splat(0.5));
    let sin_negative = q.simd_gt(L::splat(1.5));
    let cos_negative = q.simd_gt(L::splat(0.5)) & q.simd_lt(L::splat(2.5));
    let sine = select(odd, c, s);
    let sine = select(sin_negative, -sine, sine);
    let cosine = select(odd, s, c);
    let cosine = select(cos_negative, -cosine, cosine);
    // sin is odd: the sign of a, flipped where the quadrant made it negative; cos is even.
    let sine = sine.flip_sign_by(a);
    (sine, cosine)
}

/// e^x, lane by lane, for |x| ≤ 700 (beyond, the result is that of ±700).
#[inline(always)]
pub fn exp<L: Lanes>(a: L) -> L {
    let (px, q, scale) = exp_parts(a);
    let e = L::splat(1.0) + L::splat(2.0) * (px / (q - px));
    e * scale
}

/// e^x as a quotient (numerator, denominator), lane by lane, for |x| ≤ 700: [`exp`]'s
/// Padé form 2^n (Q + P)/(Q − P) without its division, for a caller that divides by the
/// result anyway (or hands it to [`atan_ratio`]). The denominator lies in [1.6, 2.4].
/// Within 2 ulp of e^x once divided (tested).
#[inline(always)]
pub fn exp_ratio<L: Lanes>(a: L) -> (L, L) {
    let (px, q, scale) = exp_parts(a);
    ((q + px) * scale, q - px)
}

/// Cephes' exp after its reduction x = n ln 2 + r: r P(r²), Q(r²) and 2^n, with
/// e^x = 2^n (1 + 2 r P / (Q − r P)).
#[inline(always)]
fn exp_parts<L: Lanes>(a: L) -> (L, L, L) {
    const P: [f64; 3] =
        [1.261_771_930_748_105_908_78e-4, 3.029_944_077_074_419_613_00e-2, 9.999_999_999_999_999_999_10e-1];
    const Q: [f64; 4] = [
        3.001_985_051_386_644_550_42e-6,
        2.524_483_403_496_841_041_92e-3,
        2.272_655_482_081_550_287_66e-1,
        2.000_000_000_000_000_000_09e0,
    ];
    const C1: f64 = 6.931_457_519_531_25e-1;
    const C2: f64 = 1.428_606_820_309_417_232_12e-6;
    let x = a.max(L::splat(-700.0)).min(L::splat(700.0));
    let n = round(x * L::splat(std::f64::consts::LOG2_E));
    let r = (x - n * L::splat(C1)) - n * L::splat(C2);
    let rr = r * r;
    (r * poly(rr, P), poly(rr, Q), L::pow2(n))
}

/// The natural logarithm of one value, from IEEE-exact operations only (Cephes' `log`:
/// x = m·2^e with m in [√½, √2), log(1 + z) by its rational form): the same bits on
/// every CPU, unlike glibc's `log` and `pow`, whose variants differ between CPUs with and
/// without FMA. Within 1 ulp of libm for normal x (tested); ln 0 = −∞, ln ∞ = ∞, NaN
/// for x < 0 or NaN.
pub fn ln(x: f64) -> f64 {
    const P: [f64; 6] = [
        1.018_756_638_045_809_317_96e-4,
        4.974_949_949_767_470_014_25e-1,
        4.705_791_198_788_817_258_54e0,
        1.449_892_253_416_109_308_46e1,
        1.793_686_785_078_198_163_13e1,
        7.708_387_337_558_853_916_66e0,
    ];
    const Q: [f64; 5] = [
        1.128_735_871_891_674_505_90e1,
        4.522_791_458_375_322_211_05e1,
        8.298_752_669_127_766_032_11e1,
        7.115_447_506_185_638_944_66e1,
        2.312_516_201_267_653_405_83e1,
    ];
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    if x.is_infinite() {
        return x;
    }
    // Subnormals: scale into the normal range first (2^54 is exact).
    let (x, bias) = if x < f64::MIN_POSITIVE { (x * 18_014_398_509_481_984.0, -54.0) } else { (x, 0.0) };
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as f64 - 1022.0 + bias;
    let mut m = f64::from_bits((bits & !(0x7ff << 52)) | (1022 << 52)); // in [0.5, 1)
    if m < std::f64::consts::FRAC_1_SQRT_2 {
        e -= 1.0;
        m = m + m;
    }
    let z = m - 1.0;
    let zz = z * z;
    let lane = F4::splat(z);
    let ratio = (poly(lane, P) / poly1(lane, Q)).to_array()[0];
    let y = z * (zz * ratio) - e * 2.121_944_400_546_905_827_679e-4 - 0.5 * zz;
    (z + y) + e * 0.693_359_375
}

/// eˣ of one value, from [`exp`] on one lane: the same bits on every CPU.
pub fn exp1(x: f64) -> f64 {
    exp(F4::splat(x)).to_array()[0]
}

/// xᵉ for x ≥ 0 as e^(e · ln x), deterministic (see [`ln`]); within a few ulp of libm.
pub fn pow(x: f64, e: f64) -> f64 {
    if x == 0.0 {
        return if e > 0.0 { 0.0 } else { f64::INFINITY };
    }
    exp1(e * ln(x))
}

/// (sin x, cos x) of one value, from [`sin_cos`] on one lane: the same bits on every
/// CPU. For |x| ≤ 2^20.
pub fn sin_cos1(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos(F4::splat(x));
    (s.to_array()[0], c.to_array()[0])
}

/// arctan of one value, from [`atan`] on one lane: the same bits on every CPU.
pub fn atan1(x: f64) -> f64 {
    atan(F4::splat(x)).to_array()[0]
}

/// Four f64 lanes in one 256-bit AVX register, for the [`Path::Avx2`] kernel.
#[cfg(target_arch = "x86_64")]
pub mod avx2 {
    // SAFETY (every `unsafe` block of this module): the intrinsics need AVX or AVX2. An
    // `Avx4` is only ever made inside functions compiled with `#[target_feature(enable =
    // "avx2")]`, which are entered only after `Path::Avx2.supported()` said the CPU has it
    // (see `Vehicle::derivatives_avx2`); these methods are `#[inline(always)]`, so they are
    // compiled into those functions.
    use super::{Lanes, MAGIC};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, Div, Mul, Neg, Sub};

    /// Four f64 lanes, one `__m256d`.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx4(__m256d);

    macro_rules! binary {
        ($tr:ident, $f:ident, $op:ident) => {
            impl $tr for Avx4 {
                type Output = Avx4;
                #[inline(always)]
                fn $f(self, o: Avx4) -> Avx4 {
                    unsafe { Avx4($op(self.0, o.0)) }
                }
            }
        };
    }
    binary!(Add, add, _mm256_add_pd);
    binary!(Sub, sub, _mm256_sub_pd);
    binary!(Mul, mul, _mm256_mul_pd);
    binary!(Div, div, _mm256_div_pd);
    binary!(BitAnd, bitand, _mm256_and_pd);

    impl Neg for Avx4 {
        type Output = Avx4;
        /// The sign bit flipped (as `wide` negates).
        #[inline(always)]
        fn neg(self) -> Avx4 {
            unsafe { Avx4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Lanes for Avx4 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx4(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        fn from_array(a: [f64; 4]) -> Self {
            unsafe { Avx4(_mm256_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn simd_gt(self, o: Self) -> Self {
            unsafe { Avx4(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn simd_lt(self, o: Self) -> Self {
            unsafe { Avx4(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn simd_ne(self, o: Self) -> Self {
            unsafe { Avx4(_mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn is_finite(self) -> Self {
            // The exponent bits not all ones, as wide tests it: (bits << 1) & mask ≠ mask.
            unsafe {
                let mask = _mm256_set1_epi64x(0xFFE0_0000_0000_0000u64 as i64);
                let shifted = _mm256_slli_epi64::<1>(_mm256_castpd_si256(self.0));
                let all_ones = _mm256_cmpeq_epi64(_mm256_and_si256(shifted, mask), mask);
                Avx4(_mm256_castsi256_pd(_mm256_xor_si256(all_ones, _mm256_set1_epi64x(-1))))
            }
        }
        #[inline(always)]
        fn select(self, t: Self, f: Self) -> Self {
            unsafe { Avx4(_mm256_blendv_pd(f.0, t.0, self.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            let nan = unsafe { Avx4(_mm256_cmp_pd::<_CMP_UNORD_Q>(o.0, o.0)) };
            nan.select(self, unsafe { Avx4(_mm256_max_pd(self.0, o.0)) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            let nan = unsafe { Avx4(_mm256_cmp_pd::<_CMP_UNORD_Q>(o.0, o.0)) };
            nan.select(self, unsafe { Avx4(_mm256_min_pd(self.0, o.0)) })
        }
        #[inline(always)]
        fn with_sign_of(self, sign: Self) -> Self {
            unsafe {
                let s = _mm256_set1_pd(-0.0);
                Avx4(_mm256_or_pd(_mm256_andnot_pd(s, self.0), _mm256_and_pd(sign.0, s)))
            }
        }
        #[inline(always)]
        fn flip_sign_by(self, sign: Self) -> Self {
            unsafe { Avx4(_mm256_xor_pd(self.0, _mm256_and_pd(sign.0, _mm256_set1_pd(-0.0)))) }
        }
        #[inline(always)]
        fn pow2(n: Self) -> Self {
            unsafe {
                let m = _mm256_set1_pd(MAGIC);
                let k = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(n.0, m)), _mm256_castpd_si256(m));
                let e = _mm256_slli_epi64::<52>(_mm256_add_epi64(k, _mm256_set1_epi64x(1023)));
                Avx4(_mm256_castsi256_pd(e))
            }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { Avx4(_mm256_sqrt_pd(self.0)) }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn scalar_ln_pow_sin_cos_atan_match_libm() {
        // Distance in units in the last place: the count of doubles between the two.
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        let mut worst = (0u64, 0.0f64);
        let mut check = |v: f64| {
            let d = if v.ln() == 0.0 { u64::from(super::ln(v) != 0.0) } else { ulps(super::ln(v), v.ln()) };
            if d > worst.0 {
                worst = (d, v);
            }
        };
        let mut x = 1e-300;
        while x < 1e300 {
            for v in [x, x * 1.37, x * 0.77] {
                check(v);
            }
            x *= 3.1;
        }
        // Near 1, where ln x is small and its ulp tiny: the step control's ratios live here.
        for k in 1..=20_000 {
            let dx = k as f64 * 2f64.powi(-24) * 1.000_37;
            check(1.0 + dx);
            check(1.0 - dx);
            check(1.0 + dx * 1e-6);
            check(1.0 - dx * 1e-6);
        }
        assert!(worst.0 <= 1, "ln: {} ulp at {:e}", worst.0, worst.1);
        assert_eq!(super::ln(1.0), 0.0);
        assert_eq!(super::ln(0.0), f64::NEG_INFINITY);
        assert!(super::ln(-1.0).is_nan());
        assert!((super::ln(5e-320) - 5e-320f64.ln()).abs() < 1e-12);
        for (b, e) in [(0.3, 0.17), (1e-4, 0.04), (0.9999, 0.17), (123.0, 0.2), (1e-12, 0.2)] {
            let p = super::pow(b, e);
            assert!((p / b.powf(e) - 1.0).abs() < 1e-14, "pow({b}, {e}) = {p}");
        }
        assert_eq!(super::pow(0.0, 0.17), 0.0);
        for x in [-3.0, -0.4, 0.0, 1e-9, 0.7, 2.5, 40.0, 1000.0] {
            let (s, c) = super::sin_cos1(x);
            assert!((s - x.sin()).abs() < 4e-16 && (c - x.cos()).abs() < 4e-16, "{x}");
            assert!((super::atan1(x) - x.atan()).abs() <= 2.0 * f64::EPSILON * x.atan().abs().max(1e-300));
        }
    }

    use super::*;

    /// The largest distance in ulp between `f` on lanes and `reference` over `xs`.
    fn max_ulp(xs: impl Iterator<Item = f64>, f: fn(F4) -> F4, reference: fn(f64) -> f64) -> (u64, f64) {
        let mut worst = (0u64, 0.0);
        let xs: Vec<f64> = xs.collect();
        for chunk in xs.chunks(4) {
            let mut lanes = [0.0; 4];
            lanes[..chunk.len()].copy_from_slice(chunk);
            let got = f(F4::from_array(lanes)).to_array();
            for (i, x) in chunk.iter().enumerate() {
                let want = reference(*x);
                let ulp = if got[i] == want {
                    0
                } else {
                    (got[i].to_bits() as i64 - want.to_bits() as i64).unsigned_abs()
                };
                if ulp > worst.0 {
                    worst = (ulp, *x);
                }
            }
        }
        worst
    }

    fn spread(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| lo + (hi - lo) * i as f64 / n as f64)
    }

    #[test]
    fn atan_is_within_two_ulp_of_libm_everywhere() {
        let wide_range = (-300..=300).map(|e| 1.37_f64.powi(e)).flat_map(|v| [v, -v]);
        for (name, worst) in [
            ("near zero", max_ulp(spread(-3.0, 3.0, 200_001), atan, f64::atan)),
            ("all magnitudes", max_ulp(wide_range, atan, f64::atan)),
            ("tyre slips", max_ulp(spread(-60.0, 60.0, 100_001), atan, f64::atan)),
        ] {
            assert!(worst.0 <= 2, "atan, {name}: {} ulp at {}", worst.0, worst.1);
        }
        let special = atan(F4::from_array([f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0])).to_array();
        assert_eq!(special, [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, 0.0, -0.0]);
        assert!(atan(F4::splat(f64::NAN)).to_array()[0].is_nan());
    }

    /// atan_ratio against libm's atan2 (within 1 ulp of the exact arctan of n/d, for
    /// d > 0; for d < 0 the quotient is that of −n/−d). Quotients are not rounded first.
    #[test]
    fn atan_ratio_is_within_two_ulp_of_the_quotients_arctan() {
        let reference = |n: f64, d: f64| if d < 0.0 { (-n).atan2(-d) } else { n.atan2(d) };
        let mut worst = (0u64, 0.0, 0.0);
        let mut offer = |n: [f64; 4], d: [f64; 4]| {
            let got = atan_ratio(F4::from_array(n), F4::from_array(d)).to_array();
            for i in 0..4 {
                let ulp = (got[i].to_bits() as i64 - reference(n[i], d[i]).to_bits() as i64).unsigned_abs();
                if ulp > worst.0 {
                    worst = (ulp, n[i], d[i]);
                }
            }
        };
        // Slips w/u at 5–60 m/s, and B·x over C·D across magnitudes, both signs of each.
        for (i, x) in spread(-6.0, 6.0, 40_001).enumerate() {
            let d = [25.0, -7.5, 1.3e4, 3.0e-3][i % 4];
            offer([x * d, -x * d, x, 1.0 / (x + 0.37)], [d, d, d * 0.7, -d]);
        }
        for e in -250..=250 {
            let v = 1.37_f64.powi(e);
            offer([v, -v, 1.0, 3.0], [1.0, 2.5, v, -v]);
        }
        assert!(worst.0 <= 2, "atan_ratio: {} ulp at {}/{}", worst.0, worst.1, worst.2);
        let special =
            atan_ratio(F4::from_array([0.0, -0.0, 5.0, 1.0]), F4::from_array([3.0, 3.0, 0.0, -0.0]));
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert_eq!(special.to_array(), [0.0, -0.0, half_pi, -half_pi]);
        assert!(atan_ratio(F4::splat(0.0), F4::splat(0.0)).to_array()[0].is_nan());
    }

    #[test]
    fn atan_of_x_is_atan_ratio_of_x_over_one() {
        let xs: Vec<f64> = spread(-40.0, 40.0, 80_001).chain([f64::INFINITY, 1e300, -1e-300]).collect();
        for chunk in xs.chunks(4) {
            let mut x = [0.5; 4];
            x[..chunk.len()].copy_from_slice(chunk);
            let (a, r) = (atan(F4::from_array(x)), atan_ratio(F4::from_array(x), F4::splat(1.0)));
            assert_eq!(a.to_array().map(f64::to_bits), r.to_array().map(f64::to_bits));
        }
    }

    #[test]
    fn sin_folded_is_within_two_ulp_of_libm_up_to_three_halves_pi() {
        let edge = 1.5 * std::f64::consts::PI;
        let worst = max_ulp(spread(-edge, edge, 400_001), sin_folded, f64::sin);
        assert!(worst.0 <= 2, "sin_folded: {} ulp at {}", worst.0, worst.1);
        let near_pi = (1..=300).map(|i| std::f64::consts::PI - 1.13_f64.powi(-i)).flat_map(|v| [v, -v]);
        let worst = max_ulp(near_pi, sin_folded, f64::sin);
        assert!(worst.0 <= 2, "sin_folded near π: {} ulp at {}", worst.0, worst.1);
        let tiny = (1..=300).map(|i| 1.13_f64.powi(-i)).flat_map(|v| [v, -v]);
        assert_eq!(max_ulp(tiny, sin_folded, f64::sin).0, 0);
        assert_eq!(sin_folded(F4::from_array([0.0, -0.0, 0.0, 0.0])).to_array()[..2], [0.0, -0.0]);
    }

    #[test]
    fn exp_ratio_divided_is_within_two_ulp_of_libm() {
        let quotient = |x: F4| {
            let (n, d) = exp_ratio(x);
            n / d
        };
        let worst = max_ulp(spread(-50.0, 50.0, 400_001), quotient, f64::exp);
        assert!(worst.0 <= 2, "exp_ratio: {} ulp at {}", worst.0, worst.1);
        let worst = max_ulp(spread(-700.0, 700.0, 100_001), quotient, f64::exp);
        assert!(worst.0 <= 2, "exp_ratio, ±700: {} ulp at {}", worst.0, worst.1);
    }

    #[test]
    fn sin_is_within_two_ulp_of_libm_over_the_tyres_range_and_beyond() {
        let worst = max_ulp(spread(-8.0, 8.0, 400_001), sin, f64::sin);
        assert!(worst.0 <= 2, "sin: {} ulp at {}", worst.0, worst.1);
        let worst = max_ulp(spread(-1000.0, 1000.0, 100_001), sin, f64::sin);
        assert!(worst.0 <= 2, "sin, ±1000: {} ulp at {}", worst.0, worst.1);
        assert_eq!(sin(F4::from_array([0.0, -0.0, 0.0, 0.0])).to_array()[..2], [0.0, -0.0]);
    }

    #[test]
    fn cos_is_within_two_ulp_of_libm() {
        let worst = max_ulp(spread(-8.0, 8.0, 400_001), |x| sin_cos(x).1, f64::cos);
        assert!(worst.0 <= 2, "cos: {} ulp at {}", worst.0, worst.1);
        let worst = max_ulp(spread(-1000.0, 1000.0, 100_001), |x| sin_cos(x).1, f64::cos);
        assert!(worst.0 <= 2, "cos, ±1000: {} ulp at {}", worst.0, worst.1);
    }

    #[test]
    fn exp_is_within_two_ulp_of_libm() {
        let worst = max_ulp(spread(-50.0, 50.0, 400_001), exp, f64::exp);
        assert!(worst.0 <= 2, "exp: {} ulp at {}", worst.0, worst.1);
        let worst = max_ulp(spread(-700.0, 700.0, 100_001), exp, f64::exp);
        assert!(worst.0 <= 2, "exp, ±700: {} ulp at {}", worst.0, worst.1);
    }

    /// Each lane is computed alone: a value gives the same bits whatever its neighbours.
    #[test]
    fn lanes_do_not_interact() {
        let xs = [0.3, -2.7, 41.0, 1e-9];
        for f in [atan, sin, exp] {
            let all = f(F4::from_array(xs)).to_array();
            for (i, x) in xs.iter().enumerate() {
                assert_eq!(f(F4::splat(*x)).to_array()[0].to_bits(), all[i].to_bits());
            }
        }
    }

    /// Every vector function of this module, and the lane operations, on `v`.
    #[inline(always)]
    fn every_function<L: Lanes>(v: L) -> [[f64; 4]; 9] {
        let (s, c) = sin_cos(v);
        let clamp = v.max(L::splat(-1.0)).min(L::splat(1.0));
        let (en, ed) = exp_ratio(clamp * L::splat(30.0));
        [
            atan(v).to_array(),
            atan_ratio(v, v * L::splat(0.3) - L::splat(2.0)).to_array(),
            s.to_array(),
            c.to_array(),
            sin_folded(clamp * L::splat(4.7)).to_array(),
            exp(clamp * L::splat(30.0)).to_array(),
            en.to_array(),
            ed.to_array(),
            (v.is_finite() & v.simd_ne(L::splat(0.5))).select(v.abs(), -v).to_array(),
        ]
    }

    #[test]
    #[cfg_attr(not(cpu_avx2), ignore = "SKIPPED: this CPU has no AVX2 path to compare with SSE2")]
    fn the_avx2_lanes_give_the_sse2_bits_on_every_input() {
        #[cfg(target_arch = "x86_64")]
        {
            assert!(Path::Avx2.supported(), "built for a CPU with AVX2, run on one without");
            #[target_feature(enable = "avx2")]
            fn on_avx2(x: [f64; 4]) -> [[f64; 4]; 9] {
                every_function(avx2::Avx4::from_array(x))
            }
            fn on_sse2(x: [f64; 4]) -> [[f64; 4]; 9] {
                every_function(F4::from_array(x))
            }
            let mut xs: Vec<f64> = spread(-40.0, 40.0, 4001).collect();
            xs.extend([
                0.0,
                -0.0,
                0.5,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                1e-300,
                -1e300,
                2.414213562373095,
                0.66,
            ]);
            for chunk in xs.chunks(4) {
                let mut x = [0.25; 4];
                x[..chunk.len()].copy_from_slice(chunk);
                // SAFETY: AVX2 was detected above.
                let (a, b) = (unsafe { on_avx2(x) }, on_sse2(x));
                let bits = |r: [[f64; 4]; 9]| r.map(|l| l.map(f64::to_bits));
                assert_eq!(bits(a), bits(b), "inputs {x:?}");
            }
        }
    }
}
