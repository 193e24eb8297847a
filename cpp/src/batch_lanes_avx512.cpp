// The lanes on AVX-512F: eight doubles per register, twice the AVX2 pack's flights per
// instruction. As in batch_lanes_avx2.cpp, only this file's own functions are compiled for the
// wider instruction set (a target pragma after the common headers), lanes.cpp picks this path at
// run time where the CPU has AVX-512F, and there is no FMA: each lane rounds as the scalar code.
// Only AVX-512F instructions are used (no DQ or VL extensions).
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

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f")
#endif
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#if !defined(__clang__)
// GCC 12's AVX-512 headers start gathers and shifts from an "undefined" register, which its
// own -Wuninitialized then reports at every inlined use.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#define SF_AVX512 __attribute__((target("avx512f")))

#include "spinflight/lane_engine.hpp"

namespace spinflight::lanes {

namespace {

// Eight lanes: the half of Avx16 below (not a pack of its own, so it has no width).
struct Avx8 {
    __m512d v;

    struct Mask {
        __mmask8 m;
    };

    SF_AVX512 static Avx8 broadcast(double x) { return {_mm512_set1_pd(x)}; }
    SF_AVX512 static Avx8 load(const double* p) { return {_mm512_load_pd(p)}; }
    SF_AVX512 void store(double* p) const { _mm512_store_pd(p, v); }

    SF_AVX512 friend Avx8 operator+(Avx8 a, Avx8 b) { return {_mm512_add_pd(a.v, b.v)}; }
    SF_AVX512 friend Avx8 operator-(Avx8 a, Avx8 b) { return {_mm512_sub_pd(a.v, b.v)}; }
    SF_AVX512 friend Avx8 operator*(Avx8 a, Avx8 b) { return {_mm512_mul_pd(a.v, b.v)}; }
    SF_AVX512 friend Avx8 operator/(Avx8 a, Avx8 b) { return {_mm512_div_pd(a.v, b.v)}; }
    SF_AVX512 friend Avx8 sqrt(Avx8 a) { return {_mm512_sqrt_pd(a.v)}; }
    SF_AVX512 friend Avx8 abs(Avx8 a) { return {_mm512_abs_pd(a.v)}; }
    // std::max(a, b) = a < b ? b : a.
    SF_AVX512 friend Avx8 max(Avx8 a, Avx8 b) {
        return {_mm512_mask_blend_pd(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ), a.v, b.v)};
    }
    SF_AVX512 friend Mask operator>(Avx8 a, Avx8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
    SF_AVX512 friend Mask operator<(Avx8 a, Avx8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)}; }
    SF_AVX512 friend Mask operator<=(Avx8 a, Avx8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)}; }
    SF_AVX512 friend Mask operator>=(Avx8 a, Avx8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
    SF_AVX512 friend Mask operator!=(Avx8 a, Avx8 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ)}; }
    SF_AVX512 friend Mask operator&(Mask a, Mask b) { return {static_cast<__mmask8>(a.m & b.m)}; }
    SF_AVX512 friend Mask operator|(Mask a, Mask b) { return {static_cast<__mmask8>(a.m | b.m)}; }
    SF_AVX512 friend Mask operator^(Mask a, Mask b) { return {static_cast<__mmask8>(a.m ^ b.m)}; }
    SF_AVX512 friend int bits(Mask a) { return a.m; }
    // m ? a : b per lane.
    SF_AVX512 friend Avx8 select(Mask m, Avx8 a, Avx8 b) { return {_mm512_mask_blend_pd(m.m, b.v, a.v)}; }

    // fast_pow.hpp's method on eight lanes, operation for operation.
    SF_AVX512 friend Avx8 pow_minus_two_fifths(Avx8 a) {
        using namespace fast_pow_detail;
        const __m512d x = a.v;
        const __mmask8 in_domain =
            _mm512_cmp_pd_mask(x, _mm512_set1_pd(2.2250738585072014e-308), _CMP_GE_OQ) &
            _mm512_cmp_pd_mask(x, _mm512_set1_pd(1.7976931348623157e308), _CMP_LE_OQ);
        const __m512i b = _mm512_castpd_si512(x);
        const __m512i n = _mm512_add_epi64(_mm512_srli_epi64(b, 52), _mm512_set1_epi64(2));
        const __m512i q = _mm512_srli_epi64(_mm512_mul_epu32(n, _mm512_set1_epi64(52429)), 18);
        const __m512i r = _mm512_sub_epi64(n, _mm512_add_epi64(_mm512_slli_epi64(q, 2), q));
        const __m512i j = _mm512_and_si512(_mm512_srli_epi64(b, 46), _mm512_set1_epi64(63));
        const __m512i m_bits =
            _mm512_or_si512(_mm512_and_si512(b, _mm512_set1_epi64(static_cast<long long>(mantissa_mask))),
                            _mm512_set1_epi64(static_cast<long long>(one_bits)));
        const __m512d m = _mm512_castsi512_pd(m_bits);
        const __m512d m_hi = _mm512_castsi512_pd(
            _mm512_and_si512(m_bits, _mm512_set1_epi64(static_cast<long long>(high_mask))));
        const __m512d m_lo = _mm512_sub_pd(m, m_hi);
        const __m512d c = _mm512_i64gather_pd(j, reciprocal, 8);
        const __m512d t = _mm512_add_pd(_mm512_sub_pd(_mm512_mul_pd(m_hi, c), _mm512_set1_pd(1.0)),
                                        _mm512_mul_pd(m_lo, c));
        const __m512i i = _mm512_slli_epi64(_mm512_add_epi64(_mm512_slli_epi64(r, 6), j), 1);
        const __m512d hi = _mm512_i64gather_pd(i, scale, 8);
        const __m512d lo = _mm512_i64gather_pd(i, scale + 1, 8);
        // polynomial(t), Estrin's scheme.
        auto pair = [&](double a, double b) {
            return _mm512_add_pd(_mm512_set1_pd(a), _mm512_mul_pd(_mm512_set1_pd(b), t));
        };
        const __m512d t2 = _mm512_mul_pd(t, t);
        const __m512d t4 = _mm512_mul_pd(t2, t2);
        const __m512d low = _mm512_add_pd(pair(c1, c2), _mm512_mul_pd(t2, pair(c3, c4)));
        const __m512d high = _mm512_add_pd(pair(c5, c6), _mm512_mul_pd(t2, pair(c7, c8)));
        const __m512d p = _mm512_mul_pd(t, _mm512_add_pd(low, _mm512_mul_pd(t4, high)));
        const __m512d y = _mm512_add_pd(hi, _mm512_add_pd(_mm512_mul_pd(hi, p), lo));
        const __m512i e = _mm512_slli_epi64(
            _mm512_sub_epi64(_mm512_set1_epi64(1433), _mm512_slli_epi64(q, 1)), 52);
        Avx8 out{_mm512_mul_pd(y, _mm512_castsi512_pd(e))};
        if (in_domain != 0xFF) {
            // Rare: zero, negative, subnormal, infinite or NaN arguments take std::pow per lane.
            alignas(64) double xs[8], ys[8];
            _mm512_store_pd(xs, x);
            out.store(ys);
            for (int l = 0; l < 8; ++l)
                if (!pow_minus_two_fifths_fast_domain(xs[l])) ys[l] = std::pow(xs[l], -0.4);
            out = load(ys);
        }
        return out;
    }
};

// Two packs of eight side by side: sixteen flights per engine. Each of the right-hand side's
// long dependent chains (two square roots, the power, the divisions) then runs beside an
// independent one, where a single pack leaves the core waiting on each result. Every lane still
// rounds as the scalar code: the same operations on each half.
struct Avx16 {
    static constexpr int width = 16;
    static constexpr bool inline_rhs = true;  // lane_engine.hpp
    Avx8 a, b;

    struct Mask {
        Avx8::Mask a, b;
    };

    SF_AVX512 static Avx16 broadcast(double x) {
        const Avx8 v = Avx8::broadcast(x);
        return {v, v};
    }
    SF_AVX512 static Avx16 load(const double* p) { return {Avx8::load(p), Avx8::load(p + 8)}; }
    SF_AVX512 void store(double* p) const {
        a.store(p);
        b.store(p + 8);
    }

    SF_AVX512 friend Avx16 operator+(Avx16 x, Avx16 y) { return {x.a + y.a, x.b + y.b}; }
    SF_AVX512 friend Avx16 operator-(Avx16 x, Avx16 y) { return {x.a - y.a, x.b - y.b}; }
    SF_AVX512 friend Avx16 operator*(Avx16 x, Avx16 y) { return {x.a * y.a, x.b * y.b}; }
    SF_AVX512 friend Avx16 operator/(Avx16 x, Avx16 y) { return {x.a / y.a, x.b / y.b}; }
    SF_AVX512 friend Avx16 sqrt(Avx16 x) { return {sqrt(x.a), sqrt(x.b)}; }
    SF_AVX512 friend Avx16 abs(Avx16 x) { return {abs(x.a), abs(x.b)}; }
    SF_AVX512 friend Avx16 max(Avx16 x, Avx16 y) { return {max(x.a, y.a), max(x.b, y.b)}; }
    SF_AVX512 friend Mask operator>(Avx16 x, Avx16 y) { return {x.a > y.a, x.b > y.b}; }
    SF_AVX512 friend Mask operator<(Avx16 x, Avx16 y) { return {x.a < y.a, x.b < y.b}; }
    SF_AVX512 friend Mask operator<=(Avx16 x, Avx16 y) { return {x.a <= y.a, x.b <= y.b}; }
    SF_AVX512 friend Mask operator>=(Avx16 x, Avx16 y) { return {x.a >= y.a, x.b >= y.b}; }
    SF_AVX512 friend Mask operator!=(Avx16 x, Avx16 y) { return {x.a != y.a, x.b != y.b}; }
    SF_AVX512 friend Mask operator&(Mask x, Mask y) { return {x.a & y.a, x.b & y.b}; }
    SF_AVX512 friend Mask operator|(Mask x, Mask y) { return {x.a | y.a, x.b | y.b}; }
    SF_AVX512 friend Mask operator^(Mask x, Mask y) { return {x.a ^ y.a, x.b ^ y.b}; }
    SF_AVX512 friend int bits(Mask m) { return bits(m.a) | (bits(m.b) << 8); }
    SF_AVX512 friend Avx16 select(Mask m, Avx16 x, Avx16 y) { return {select(m.a, x.a, y.a), select(m.b, x.b, y.b)}; }
    SF_AVX512 friend Avx16 pow_minus_two_fifths(Avx16 x) {
        return {pow_minus_two_fifths(x.a), pow_minus_two_fifths(x.b)};
    }
};

}  // namespace

void detail::run_avx512(Shape shape, Method method, const Source& source, const Sink& sink,
                        const std::atomic<bool>* cancel) {
    run_engine<Avx16>(shape, method, source, sink, cancel);
}

double detail::time_rhs_avx512(Shape shape, const Source& source, std::size_t evaluations) {
    return engine_time_rhs<Avx16>(shape, source, evaluations);
}

}  // namespace spinflight::lanes

#undef SF_AVX512
#pragma GCC diagnostic pop
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

bool spinflight::lanes::detail::avx512_compiled() { return true; }

#else  // not x86-64 with GCC or Clang: no AVX-512 lanes

namespace spinflight::lanes {
void detail::run_avx512(Shape shape, Method method, const Source& source, const Sink& sink,
                        const std::atomic<bool>* cancel) {
    detail::run_generic(shape, method, source, sink, cancel);
}
double detail::time_rhs_avx512(Shape shape, const Source& source, std::size_t evaluations) {
    return detail::time_rhs_generic(shape, source, evaluations);
}
bool detail::avx512_compiled() { return false; }
}  // namespace spinflight::lanes

#endif
