// Brent's method (Brent 1973, "Algorithms for Minimization without Derivatives", ch. 4): a
// bracketing root finder that combines bisection with secant and inverse quadratic steps.
#pragma once

#include <cmath>
#include <limits>
#include <utility>

namespace spinflight {

// Root of g in [a, b], where g(a) and g(b) differ in sign (or one is zero). The result is within
// 2 eps |x| + xtol of a root. fa and fb are g(a) and g(b), already known to the caller.
template <class G>
double brent_root(const G& g, double a, double b, double fa, double fb, double xtol = 0.0,
                  int max_iterations = 200) {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    if (fa == 0.0) return a;
    if (fb == 0.0) return b;
    double c = a, fc = fa;
    double d = b - a, e = d;
    for (int i = 0; i < max_iterations; ++i) {
        if ((fb > 0.0) == (fc > 0.0)) {  // keep the root between b and c
            c = a;
            fc = fa;
            d = e = b - a;
        }
        if (std::abs(fc) < std::abs(fb)) {  // b is the best estimate so far
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        const double tol = 2.0 * eps * std::abs(b) + 0.5 * xtol;
        const double m = 0.5 * (c - b);
        if (std::abs(m) <= tol || fb == 0.0) return b;
        if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
            // Interpolate: secant when only two points differ, inverse quadratic otherwise.
            double p, q;
            const double s = fb / fa;
            if (a == c) {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                const double qa = fa / fc, r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if (p > 0.0) q = -q; else p = -p;
            // Accept the step only if it stays well inside the bracket and shrinks fast enough.
            if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
                e = d;
                d = p / q;
            } else {
                d = e = m;
            }
        } else {
            d = e = m;
        }
        a = b;
        fa = fb;
        b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
        fb = g(b);
    }
    return b;
}

// Minimum of a unimodal g on [a, b] by golden-section search, to a bracket of about
// 1e-8 (b - a): the value at a smooth minimum is then exact to rounding (it is flat there).
template <class G>
double golden_section_minimum(const G& g, double a, double b, int iterations = 60) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double c = b - r * (b - a), d = a + r * (b - a);
    double gc = g(c), gd = g(d);
    const double stop = 1e-8 * (b - a);
    for (int i = 0; i < iterations && (b - a) > stop; ++i) {
        if (gc < gd) {
            b = d;
            d = c;
            gd = gc;
            c = b - r * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + r * (b - a);
            gd = g(d);
        }
    }
    return gc < gd ? c : d;
}

}  // namespace spinflight
