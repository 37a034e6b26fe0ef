//! The Wilson score interval of a failure rate.

/// z of a two-sided 95 % interval: Φ⁻¹(0.975) = 1.95996398454005423552… rounded to the nearest
/// f64 (Newton's method on Φ(x) = (1 + erf(x/√2))/2 in 50-digit decimals; the brief's 1.959964
/// is this rounded to 7 digits; Python's `statistics.NormalDist().inv_cdf(0.975)` is 2 ulps low).
pub const Z_95: f64 = 1.959_963_984_540_054_3;

/// The Wilson score interval (Wilson 1927, eq. in Agresti & Coull 1998 "Approximate is better
/// than exact", Am. Stat. 52(2)) for k failures in n trials at 95 % (z = 1.959964):
/// returns (p̂, lo, hi). n = 0 → (NaN, 0, 1).
///
/// With p̂ = k/n: centre = (p̂ + z²/2n) / (1 + z²/n), half-width =
/// z / (1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²); lo and hi are clamped to [0, 1] (they reach 0 at
/// k = 0 and 1 at k = n only up to rounding). k > n is no count of failures: (NaN, NaN, NaN).
pub fn wilson_95(k: usize, n: usize) -> (f64, f64, f64) {
    if n == 0 {
        return (f64::NAN, 0.0, 1.0);
    }
    if k > n {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z_95 * Z_95;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = Z_95 / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (p, lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values, by an independent method (not the closed form above): the roots in p of
    /// the score test (p̂ − p)² = z² p(1 − p)/n, by bisection in exact rationals, 60 halvings
    /// (width ≤ 2⁻⁶⁰ ≈ 8.7e-19), z to 50 digits. Python 3 (printed with repr):
    ///
    /// ```python
    /// from fractions import Fraction as F
    /// z = F('1.9599639845400542355245944305205515279555500778699')
    /// def f(p, ph, n): return (ph - p) ** 2 - z * z * p * (1 - p) / n
    /// def root(a, b, ph, n, pos_left):
    ///     for _ in range(60):
    ///         m = (a + b) / 2
    ///         if (f(m, ph, n) > 0) == pos_left: a = m
    ///         else: b = m
    ///     return (a + b) / 2
    /// for k, n in [(0, 10), (5, 100), (1, 1), (3, 7), (250, 1000)]:
    ///     ph = F(k, n)
    ///     lo = F(0) if k == 0 else root(F(0), ph, ph, n, True)
    ///     hi = F(1) if k == n else root(ph, F(1), ph, n, False)
    ///     print(k, n, repr(float(lo)), repr(float(hi)))
    /// ```
    const REFERENCE: [(usize, usize, f64, f64); 5] = [
        (0, 10, 0.0, 0.277_532_799_862_889_26),
        (5, 100, 0.021_543_679_154_367_97, 0.111_750_469_231_919_14),
        (1, 1, 0.206_549_314_377_237_4, 1.0),
        (3, 7, 0.158_219_855_251_469_7, 0.749_541_635_472_342_8),
        (250, 1000, 0.224_153_098_983_691_4, 0.277_760_280_259_086_17),
    ];

    #[test]
    fn matches_the_score_test_roots() {
        for (k, n, lo_ref, hi_ref) in REFERENCE {
            let (p, lo, hi) = wilson_95(k, n);
            assert_eq!(p, k as f64 / n as f64);
            // Measured largest difference over these cases 5.6e-17 (≤ 1 ulp); 1e-15 (~5 ulps of
            // 1.0) still fails for z = 1.959964 (the 7-digit z moves hi by ~1e-9).
            assert!(
                (lo - lo_ref).abs() < 1e-15,
                "k={k} n={n}: lo {lo} vs {lo_ref}"
            );
            assert!(
                (hi - hi_ref).abs() < 1e-15,
                "k={k} n={n}: hi {hi} vs {hi_ref}"
            );
        }
    }

    #[test]
    fn the_briefs_rounded_values() {
        let (_, lo, hi) = wilson_95(0, 10);
        assert_eq!((lo, (hi * 1e4).round() / 1e4), (0.0, 0.2775));
        let (p, lo, hi) = wilson_95(5, 100);
        let round4 = |x: f64| (x * 1e4).round() / 1e4;
        assert_eq!((p, round4(lo), round4(hi)), (0.05, 0.0215, 0.1118));
    }

    #[test]
    fn degenerate_counts() {
        let (p, lo, hi) = wilson_95(0, 0);
        assert!(p.is_nan());
        assert_eq!((lo, hi), (0.0, 1.0));
        assert!(wilson_95(3, 2).1.is_nan());
        let (_, lo, hi) = wilson_95(1_000_000, 1_000_000);
        assert!(lo > 0.999_99 && hi == 1.0, "{lo} {hi}");
    }
}
