//! Four lanes of f64 — one per wheel — and the transcendental functions the tyre needs
//! on them, for the vectorised right-hand side.
//!
//! The vectors are `wide::f64x4` (two SSE2 registers on the portable baseline, one AVX
//! register where the build enables it). Its own `atan`, `sin` and `exp` are documented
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

// The coefficients are written as Cephes publishes them (more digits than an f64 holds).
#![allow(clippy::excessive_precision)]

use wide::{f64x4, u64x4};

/// Four f64 lanes.
pub type F4 = f64x4;

const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: x + MAGIC − MAGIC rounds x to an integer

/// Rounds each lane to the nearest integer (ties to even), for |x| < 2^51.
#[inline(always)]
fn round(x: F4) -> F4 {
    let m = F4::splat(MAGIC);
    (x + m) - m
}

/// `mask ? t : f`, lane by lane (`mask` from a comparison: all ones or all zeros).
#[inline(always)]
fn select(mask: F4, t: F4, f: F4) -> F4 {
    mask.select(t, f)
}

/// Lanes of `x` with the signs of `sign`.
#[inline(always)]
pub fn with_sign_of(x: F4, sign: F4) -> F4 {
    let s = F4::splat(-0.0);
    F4::from_bits((x.to_bits() & !s.to_bits()) | (sign.to_bits() & s.to_bits()))
}

/// p[0] x^(n−1) + … + p[n−1] (Horner, highest power first).
#[inline(always)]
fn poly<const N: usize>(x: F4, p: [f64; N]) -> F4 {
    let mut y = F4::splat(p[0]);
    for c in &p[1..] {
        y = y * x + F4::splat(*c);
    }
    y
}

/// x^N + q[0] x^(N−1) + … + q[N−1] (the leading coefficient 1).
#[inline(always)]
fn poly1<const N: usize>(x: F4, q: [f64; N]) -> F4 {
    let mut y = x + F4::splat(q[0]);
    for c in &q[1..] {
        y = y * x + F4::splat(*c);
    }
    y
}

/// arctan, lane by lane, for every x (±∞ → ±π/2, NaN → NaN).
#[inline]
pub fn atan(a: F4) -> F4 {
    const P: [f64; 5] = [
        -8.750_608_600_031_904_122_785e-1,
        -1.615_753_718_733_365_076_637e1,
        -7.500_855_792_314_704_667_340e1,
        -1.228_866_684_490_136_173_410e2,
        -6.485_021_904_942_025_371_773e1,
    ];
    const Q: [f64; 5] = [
        2.485_846_490_142_306_297_962e1,
        1.650_270_098_316_988_542_046e2,
        4.328_810_604_912_902_668_951e2,
        4.853_903_996_359_136_964_868e2,
        1.945_506_571_482_613_964_425e2,
    ];
    const MOREBITS: f64 = 6.123_233_995_736_765_886_130e-17; // π/2 − fl(π/2)
    const T3P8: f64 = 2.414_213_562_373_095_048_80; // tan(3π/8)
    let x = a.abs();
    let big = x.simd_gt(F4::splat(T3P8));
    let mid = x.simd_gt(F4::splat(0.66));
    let one = F4::splat(1.0);
    let xr = select(big, -one / x, select(mid, (x - one) / (x + one), x));
    let base = select(
        big,
        F4::splat(std::f64::consts::FRAC_PI_2),
        select(mid, F4::splat(std::f64::consts::FRAC_PI_4), F4::splat(0.0)),
    );
    let tail = select(big, F4::splat(MOREBITS), select(mid, F4::splat(0.5 * MOREBITS), F4::splat(0.0)));
    let z = xr * xr;
    let r = xr * (z * poly(z, P) / poly1(z, Q)) + xr;
    with_sign_of(base + (r + tail), a)
}

/// sine, lane by lane, for |x| ≤ 2^20 (the tyre's arguments stay within ±4).
#[inline]
pub fn sin(a: F4) -> F4 {
    sin_cos(a).0
}

/// sine and cosine together, lane by lane, for |x| ≤ 2^20: one reduction, both
/// polynomials, each picked by the quadrant.
#[inline]
pub fn sin_cos(a: F4) -> (F4, F4) {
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
    let n = round(x * F4::splat(std::f64::consts::FRAC_2_PI));
    let r = ((x - n * F4::splat(DP1)) - n * F4::splat(DP2)) - n * F4::splat(DP3);
    let zz = r * r;
    let s = r + r * (zz * poly(zz, S));
    let c = (F4::splat(1.0) - F4::splat(0.5) * zz) + zz * zz * poly(zz, C);
    // The quadrant n mod 4: sin is s, c, −s, −c and cos is c, −s, −c, s for 0, 1, 2, 3.
    let q = n - F4::splat(4.0) * round((n - F4::splat(1.5)) * F4::splat(0.25));
    let odd = (q - F4::splat(2.0) * round((q - F4::splat(0.5)) * F4::splat(0.5))).simd_gt(F4::splat(0.5));
    let sin_negative = q.simd_gt(F4::splat(1.5));
    let cos_negative = q.simd_gt(F4::splat(0.5)) & q.simd_lt(F4::splat(2.5));
    let sine = select(odd, c, s);
    let sine = select(sin_negative, -sine, sine);
    let cosine = select(odd, s, c);
    let cosine = select(cos_negative, -cosine, cosine);
    // sin is odd: the sign of a, flipped where the quadrant made it negative; cos is even.
    let sine = F4::from_bits(sine.to_bits() ^ (a.to_bits() & F4::splat(-0.0).to_bits()));
    (sine, cosine)
}

/// e^x, lane by lane, for |x| ≤ 700 (beyond, the result is that of ±700).
#[inline]
pub fn exp(a: F4) -> F4 {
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
    let x = a.max(F4::splat(-700.0)).min(F4::splat(700.0));
    let n = round(x * F4::splat(std::f64::consts::LOG2_E));
    let r = (x - n * F4::splat(C1)) - n * F4::splat(C2);
    let rr = r * r;
    let px = r * poly(rr, P);
    let e = F4::splat(1.0) + F4::splat(2.0) * (px / (poly(rr, Q) - px));
    // 2^n from its bits: n sits in the low mantissa bits of n + MAGIC.
    let m = F4::splat(MAGIC);
    let k = (n + m).to_bits() - m.to_bits();
    let two_n = F4::from_bits((k + u64x4::splat(1023)) << 52);
    e * two_n
}

#[cfg(test)]
mod tests {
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
}
