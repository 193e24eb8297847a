// The lanes on AVX2: four doubles per register. Only this file's own functions are compiled for
// AVX2 (a target pragma after the common headers), so the shared inline code (Eigen, the scalar
// stepper) stays baseline x86-64 and the library runs on any x86-64 CPU; lanes.cpp picks this
// path at run time where the CPU has AVX2. No FMA: contracted multiply-adds would round
// differently from the scalar code.
// Every header the engine uses comes first, outside the AVX2 region: their inline functions
// must not be compiled for AVX2 in this file (the linker keeps one copy for the whole library).
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "spinflight/fast_pow.hpp"
#include "spinflight/flight.hpp"
#include "spinflight/integrators.hpp"
#include "spinflight/lanes.hpp"

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define SPINFLIGHT_LANES_AVX2 1
#include <immintrin.h>
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
// Internal functions only: the ABI of passing __m256d between them is ours to choose.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// GCC does not extend the target pragma to friend functions defined in a class.
#define SF_AVX2 __attribute__((target("avx2")))

// Included here, inside the pragma, so that the engine's templates are compiled for AVX2.
#include "spinflight/lane_engine.hpp"

namespace spinflight::lanes {

namespace {

struct Avx4 {
    static constexpr int width = 4;
    static constexpr bool inline_rhs = true;  // lane_engine.hpp
    __m256d v;

    struct Mask {
        __m256d m;
    };

    SF_AVX2 static Avx4 broadcast(double x) { return {_mm256_set1_pd(x)}; }
    SF_AVX2 static Avx4 load(const double* p) { return {_mm256_load_pd(p)}; }
    SF_AVX2 void store(double* p) const { _mm256_store_pd(p, v); }

    SF_AVX2 friend Avx4 operator+(Avx4 a, Avx4 b) { return {_mm256_add_pd(a.v, b.v)}; }
    SF_AVX2 friend Avx4 operator-(Avx4 a, Avx4 b) { return {_mm256_sub_pd(a.v, b.v)}; }
    SF_AVX2 friend Avx4 operator*(Avx4 a, Avx4 b) { return {_mm256_mul_pd(a.v, b.v)}; }
    SF_AVX2 friend Avx4 operator/(Avx4 a, Avx4 b) { return {_mm256_div_pd(a.v, b.v)}; }
    SF_AVX2 friend Avx4 sqrt(Avx4 a) { return {_mm256_sqrt_pd(a.v)}; }
    SF_AVX2 friend Avx4 abs(Avx4 a) {
        return {_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v)};
    }
    // std::max(a, b) = a < b ? b : a.
    SF_AVX2 friend Avx4 max(Avx4 a, Avx4 b) {
        return {_mm256_blendv_pd(a.v, b.v, _mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ))};
    }
    SF_AVX2 friend Mask operator>(Avx4 a, Avx4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
    SF_AVX2 friend Mask operator!=(Avx4 a, Avx4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_NEQ_UQ)}; }
    SF_AVX2 friend Mask operator&(Mask a, Mask b) { return {_mm256_and_pd(a.m, b.m)}; }
    SF_AVX2 friend Mask operator<(Avx4 a, Avx4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
    SF_AVX2 friend Mask operator<=(Avx4 a, Avx4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
    SF_AVX2 friend Mask operator>=(Avx4 a, Avx4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
    SF_AVX2 friend Mask operator|(Mask a, Mask b) { return {_mm256_or_pd(a.m, b.m)}; }
    SF_AVX2 friend Mask operator^(Mask a, Mask b) { return {_mm256_xor_pd(a.m, b.m)}; }
    SF_AVX2 friend int bits(Mask a) { return _mm256_movemask_pd(a.m); }
    SF_AVX2 friend Avx4 select(Mask m, Avx4 a, Avx4 b) { return {_mm256_blendv_pd(b.v, a.v, m.m)}; }

    // fast_pow.hpp's method on four lanes, operation for operation.
    SF_AVX2 friend Avx4 pow_minus_two_fifths(Avx4 a) {
        using namespace fast_pow_detail;
        const __m256d x = a.v;
        const __m256d in_domain =
            _mm256_and_pd(_mm256_cmp_pd(x, _mm256_set1_pd(2.2250738585072014e-308), _CMP_GE_OQ),
                          _mm256_cmp_pd(x, _mm256_set1_pd(1.7976931348623157e308), _CMP_LE_OQ));
        const __m256i b = _mm256_castpd_si256(x);
        const __m256i n = _mm256_add_epi64(_mm256_srli_epi64(b, 52), _mm256_set1_epi64x(2));
        const __m256i q = _mm256_srli_epi64(_mm256_mul_epu32(n, _mm256_set1_epi64x(52429)), 18);
        const __m256i r = _mm256_sub_epi64(n, _mm256_add_epi64(_mm256_slli_epi64(q, 2), q));
        const __m256i j = _mm256_and_si256(_mm256_srli_epi64(b, 46), _mm256_set1_epi64x(63));
        const __m256d m = _mm256_castsi256_pd(
            _mm256_or_si256(_mm256_and_si256(b, _mm256_set1_epi64x(static_cast<long long>(mantissa_mask))),
                            _mm256_set1_epi64x(static_cast<long long>(one_bits))));
        const __m256d m_hi = _mm256_and_pd(
            m, _mm256_castsi256_pd(_mm256_set1_epi64x(static_cast<long long>(high_mask))));
        const __m256d m_lo = _mm256_sub_pd(m, m_hi);
        const __m256d c = _mm256_i64gather_pd(reciprocal, j, 8);
        const __m256d t = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(m_hi, c), _mm256_set1_pd(1.0)),
                                        _mm256_mul_pd(m_lo, c));
        const __m256i i = _mm256_slli_epi64(_mm256_add_epi64(_mm256_slli_epi64(r, 6), j), 1);
        const __m256d hi = _mm256_i64gather_pd(scale, i, 8);
        const __m256d lo = _mm256_i64gather_pd(scale + 1, i, 8);
        // polynomial(t), Estrin's scheme.
        auto pair = [&](double a, double b) {
            return _mm256_add_pd(_mm256_set1_pd(a), _mm256_mul_pd(_mm256_set1_pd(b), t));
        };
        const __m256d t2 = _mm256_mul_pd(t, t);
        const __m256d t4 = _mm256_mul_pd(t2, t2);
        const __m256d low = _mm256_add_pd(pair(c1, c2), _mm256_mul_pd(t2, pair(c3, c4)));
        const __m256d high = _mm256_add_pd(pair(c5, c6), _mm256_mul_pd(t2, pair(c7, c8)));
        const __m256d p = _mm256_mul_pd(t, _mm256_add_pd(low, _mm256_mul_pd(t4, high)));
        const __m256d y = _mm256_add_pd(hi, _mm256_add_pd(_mm256_mul_pd(hi, p), lo));
        const __m256i e = _mm256_slli_epi64(
            _mm256_sub_epi64(_mm256_set1_epi64x(1433), _mm256_slli_epi64(q, 1)), 52);
        Avx4 out{_mm256_mul_pd(y, _mm256_castsi256_pd(e))};
        if (_mm256_movemask_pd(in_domain) != 0xF) {
            // Rare: zero, negative, subnormal, infinite or NaN arguments take std::pow per lane.
            alignas(32) double xs[4], ys[4];
            _mm256_store_pd(xs, x);
            out.store(ys);
            for (int l = 0; l < 4; ++l)
                if (!pow_minus_two_fifths_fast_domain(xs[l])) ys[l] = std::pow(xs[l], -0.4);
            out = load(ys);
        }
        return out;
    }
};

}  // namespace

void detail::run_avx2(Shape shape, Method method, const Source& source, const Sink& sink,
                      const std::atomic<bool>* cancel) {
    run_engine<Avx4>(shape, method, source, sink, cancel);
}

double detail::time_rhs_avx2(Shape shape, const Source& source, std::size_t evaluations) {
    return engine_time_rhs<Avx4>(shape, source, evaluations);
}

}  // namespace spinflight::lanes

#undef SF_AVX2
#pragma GCC diagnostic pop
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

// Outside the AVX2 region: called before anyone knows whether the CPU has AVX2.
bool spinflight::lanes::detail::avx2_compiled() { return true; }

#else  // not x86 with GCC or Clang: no AVX2 lanes

namespace spinflight::lanes {
void detail::run_avx2(Shape shape, Method method, const Source& source, const Sink& sink,
                      const std::atomic<bool>* cancel) {
    detail::run_generic(shape, method, source, sink, cancel);
}
double detail::time_rhs_avx2(Shape shape, const Source& source, std::size_t evaluations) {
    return detail::time_rhs_generic(shape, source, evaluations);
}
bool detail::avx2_compiled() { return false; }
}  // namespace spinflight::lanes

#endif
