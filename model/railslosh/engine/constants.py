"""Constants of the engine's power function x^n (a leaf module: the compiled kernels read
them at compile time, and numba's cache keys on this file's own source, so a changed
constant here is seen by every kernel that uses it; after changing one, run the tests)."""

# log(1 + f) = f + f^2 P(f) on the mantissa range f in [sqrt(1/2) - 1, sqrt(2) - 1):
# P of degree 19, Chebyshev interpolant of (log(1 + f) - f) / f^2; abs error of f^2 P < 1.3e-17
LOG_P = (
    -0.5,
    0.3333333333333326,
    -0.2499999999999291,
    0.2000000000003205,
    -0.16666666668630412,
    0.14285714282688752,
    -0.12499999789486285,
    0.11111111107524813,
    -0.10000011280317325,
    0.09090921336075898,
    -0.08332999074985971,
    0.0769165442697351,
    -0.07148421167710582,
    0.06682379295389204,
    -0.06202557711928262,
    0.05686559370081662,
    -0.05669624697286732,
    0.06444493111807655,
    -0.05943904168220899,
    0.02626049267426449,
)
# exp(r) on |r| <= 0.3467: degree-11 Chebyshev interpolant, max relative error 1.6e-17
EXP_C = (
    1.0,
    1.0,
    0.5000000000000019,
    0.1666666666666668,
    0.04166666666648757,
    0.008333333333319561,
    0.001388888895245379,
    0.00019841269890154013,
    2.4801485333574577e-05,
    2.7557240804190355e-06,
    2.763269466207279e-07,
    2.5110079917407737e-08,
)
LN2_D = 0.6931471805599453  # ln 2 rounded to double
LN2_TAIL = 2.3190468138462996e-17  # ln 2 - LN2_D
LN2_HI = 6.93147180369123816490e-01  # 33 significant bits: k * LN2_HI is exact for |k| < 2^20
LN2_LO = 1.90821492927058770002e-10  # ln 2 - LN2_HI
INVLN2 = 1.4426950408889634
MAGIC = 6755399441055744.0  # 1.5 * 2^52: fl(v + MAGIC) - MAGIC rounds v to an integer k ...
K_BIAS = (
    0x4338000000000000 - 1023
)  # ... and bits(v + MAGIC) - K_BIAS = k + 1023, the biased exponent
SQRT_HALF_BITS = 0x3FE6A09E667F3BCD  # bits of sqrt(1/2): x = 2^e m with m in [sqrt(1/2), sqrt(2))
TOP12 = -(1 << 52)  # int64 with the top 12 bits set (0xFFF0000000000000)
SPLIT = 134217729.0  # 2^27 + 1 (Veltkamp split into 26 + 27 bits)
SPLIT42 = 2049.0  # 2^11 + 1 (high part with 42 bits)
# The binary exponent e of x = 2^e m without an int64 -> float64 conversion (AVX2 has no packed
# one): bits(x) - (SQRT_HALF_BITS - E_OFFSET) has e + 1024 in its top 12 bits (>= 0 for every
# x >= 0 up to inf, so a logical shift gives it), and with the bits of 2^52 or-ed in, as a float
# it is 2^52 + e + 1024 exactly: minus E_SHIFT, e.
E_OFFSET = 1024 << 52
TWO52_BITS = 0x4330000000000000  # bits of 2^52
E_SHIFT = 4503599627371520.0  # 2^52 + 1024
LOW52 = (1 << 52) - 1
