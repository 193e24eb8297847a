// Zeros of an event function inside one integration step, including those that the values at the
// two ends of the step do not show.
//
// A ball skimming the ground dips below the contact height and rises again within one step (a
// backspin drive launched just above the ground); comparing the signs of g = z - contact at the
// ends of the step misses that contact altogether. The derivative of every event function used
// here is known at both ends for free (the velocity for the ground, the net and planes, the
// acceleration for the apex), so each step is checked for turning points of g:
//   - g' changes sign between the ends: one turning point, located as the root of g' on the
//     step's interpolant;
//   - g' has the same sign at both ends but the cubic Hermite interpolant of (g, g') at the ends
//     has two turning points inside: g may go there and back; both are located on the interpolant
//     if g' really changes sign between them.
// The step is then cut into pieces on which g is monotone, and the crossings of zero are found
// piece by piece, in time order, so the first contact is the first root. Turning points that no
// cubic through the end data can show (three or more in one step) are not looked for: the
// integrator's error control keeps steps far shorter than that.
#pragma once

#include <cmath>
#include <limits>

#include "spinflight/root_finding.hpp"

namespace spinflight {

// An event function over one step [t0, t1]: its values and time derivatives at the two ends.
struct EventEnds {
    double t0, t1;
    double g0, g1;  // g(t0), g(t1)
    double d0, d1;  // g'(t0), g'(t1)
};

// Up to two turning points of g inside a step, and the pieces they cut it into.
struct MonotonePieces {
    int count = 1;       // number of pieces, 1..3
    double t[4];         // piece k runs from t[k] to t[k + 1]
    double g[4];         // g at those times
};

// Whether the end data admit turning points of g inside the step: g' changes sign, or the cubic
// Hermite interpolant through (g0, d0, g1, d1) has two critical points inside. Costs no
// evaluation; the caller only builds the interpolant when this (or a sign change of g) says so.
inline int hermite_turning_points(const EventEnds& e, double theta[2]) {
    const double h = e.t1 - e.t0;
    if (!(h > 0.0)) return 0;
    if (e.d0 * e.d1 < 0.0) return 1;  // located on the interpolant, not on the cubic
    // p(s) = g0 + m0 s + (3D - 2m0 - m1) s^2 + (m0 + m1 - 2D) s^3 on s in [0, 1]:
    // p'(s) = a s^2 + b s + c.
    const double m0 = h * e.d0, m1 = h * e.d1, D = e.g1 - e.g0;
    const double a = 3.0 * (m0 + m1 - 2.0 * D), b = 2.0 * (3.0 * D - 2.0 * m0 - m1), c = m0;
    if (a == 0.0) return 0;  // p' is linear with equal signs at both ends: no root inside
    const double disc = b * b - 4.0 * a * c;
    if (!(disc > 0.0)) return 0;
    // Roots without cancellation (Numerical Recipes, 5.6).
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    double r0 = q / a, r1 = q != 0.0 ? c / q : r0;
    if (r0 > r1) std::swap(r0, r1);
    if (!(r0 > 0.0 && r1 < 1.0)) return 0;
    theta[0] = r0;
    theta[1] = r1;
    return 2;
}

// Cut the step into pieces on which g is monotone. g(t) and dg(t) evaluate the event function and
// its derivative on the step's interpolant. A single turning point is only located where it can
// hide a crossing: a minimum while g is not below zero at either end, a maximum while it is not
// above (otherwise g changes sign at most once, and the whole step is one piece).
template <class G, class D>
MonotonePieces monotone_pieces(const EventEnds& e, const G& g, const D& dg) {
    MonotonePieces p;
    p.t[0] = e.t0;
    p.g[0] = e.g0;
    double theta[2];
    const int n = hermite_turning_points(e, theta);
    auto finish = [&]() {
        p.t[p.count] = e.t1;
        p.g[p.count] = e.g1;
        return p;
    };
    if (n == 0) return finish();
    const double h = e.t1 - e.t0;
    if (n == 1) {
        const bool minimum = e.d0 < 0.0;
        if (minimum ? (e.g0 < 0.0 || e.g1 < 0.0) : (e.g0 > 0.0 || e.g1 > 0.0)) return finish();
        const double tm = brent_root(dg, e.t0, e.t1, e.d0, e.d1);
        if (tm > e.t0 && tm < e.t1) {
            p.t[1] = tm;
            p.g[1] = g(tm);
            p.count = 2;
        }
        return finish();
    }
    // Two turning points on the cubic: confirm on the interpolant that g' changes sign between
    // the cubic's critical points, then locate each turning point in its own bracket.
    const double ta = e.t0 + theta[0] * h, tb = e.t0 + theta[1] * h;
    const double tmid = 0.5 * (ta + tb);
    const double dmid = dg(tmid);
    if (!(dmid * e.d0 < 0.0) || !(dmid * e.d1 < 0.0)) return finish();
    const double t1 = brent_root(dg, e.t0, tmid, e.d0, dmid);
    const double t2 = brent_root(dg, tmid, e.t1, dmid, e.d1);
    int k = 1;
    for (double tm : {t1, t2}) {
        if (tm > p.t[k - 1] && tm < e.t1) {
            p.t[k] = tm;
            p.g[k] = g(tm);
            ++k;
        }
    }
    p.count = k;
    return finish();
}

// Crossing rules: which passages of g through zero count as the event.
enum class Crossing {
    falling,  // from above zero to zero or below (ground contact, apex of vz)
    rising,   // from below zero to zero or above (the net plane, crossed downrange)
    either,   // every passage (user planes)
};

inline bool crosses(Crossing rule, double ga, double gb) {
    switch (rule) {
        case Crossing::falling: return (ga >= 0.0 && gb < 0.0) || (ga > 0.0 && gb == 0.0);
        case Crossing::rising: return ga < 0.0 && gb >= 0.0;
        case Crossing::either: return (ga < 0.0) != (gb < 0.0);
    }
    return false;
}

// Whether the ends of the step alone show a crossing, or the end data admit a hidden one; when
// neither, the step holds no event and nothing needs to be evaluated.
inline bool may_hold_event(Crossing rule, const EventEnds& e) {
    if (crosses(rule, e.g0, e.g1)) return true;
    double theta[2];
    return hermite_turning_points(e, theta) > 0;
}

// A located crossing: its time, and +1 where g goes from below zero to above, -1 the other way.
struct EventRoot {
    double t;
    int direction;
};

// The crossings inside the step under `rule`, in time order, written to out (at most three);
// returns their number. Each is a root of g on its monotone piece [a, b], located by
// root(a, b, g(a), g(b)).
template <class Root>
int crossings_in_with(const MonotonePieces& p, Crossing rule, const Root& root, EventRoot out[3]) {
    int n = 0;
    for (int k = 0; k < p.count; ++k) {
        const double ga = p.g[k], gb = p.g[k + 1];
        if (crosses(rule, ga, gb)) out[n++] = {root(p.t[k], p.t[k + 1], ga, gb), ga < 0.0 || gb > 0.0 ? 1 : -1};
    }
    return n;
}

// The same with each root located by Brent's method on g.
template <class G>
int crossings_in(const MonotonePieces& p, Crossing rule, const G& g, EventRoot out[3]) {
    return crossings_in_with(
        p, rule, [&](double a, double b, double ga, double gb) { return brent_root(g, a, b, ga, gb); }, out);
}

// Root of a polynomial P - level on [lo, hi] in its variable theta, where P(lo) - level = g_lo and
// P(hi) - level = g_hi differ in sign (neither zero). `at(theta, slope)` returns P(theta) and sets
// slope = P'(theta). Newton's method from the secant point, kept inside the shrinking bracket:
// a step a little past an end is mirrored back inside, and where a step would leave the bracket
// by more, the secant of the bracket is taken, or its midpoint when the secant came last. It
// stops when a step is no longer than `tol`, or when the next one would be (the convergence
// measured on the last two Newton steps): on a monotone piece the convergence is quadratic, so
// the root is then exact to about the tolerance; at a double root (a tangency at the end of a
// piece) it is linear, with the error below the last step.
template <class At>
double newton_bracketed(const At& at, double level, double lo, double hi, double g_lo, double g_hi,
                        double tol, int max_iterations = 100) {
    auto secant = [&]() { return lo + (hi - lo) * (g_lo / (g_lo - g_hi)); };
    double x = secant();
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const bool lo_negative = g_lo < 0.0;
    double last = std::numeric_limits<double>::infinity();
    bool fell_back = false;
    for (int i = 0; i < max_iterations; ++i) {
        double slope;
        const double g = at(x, slope) - level;
        if (g == 0.0) return x;
        if ((g < 0.0) == lo_negative) {
            lo = x;
            g_lo = g;
        } else {
            hi = x;
            g_hi = g;
        }
        const double d = g / slope;
        double next = x - d;
        if (std::abs(d) <= tol) return next > lo && next < hi ? next : x;  // converged
        // A Newton step past an end of the bracket by no more than the tolerance: that end.
        if (next >= hi && next - hi <= tol) return hi;
        if (next <= lo && lo - next <= tol) return lo;
        // A step past an end by less than half the bracket: the root is near that end (an end
        // value that differs from the polynomial by rounding, or a curve Newton overshoots from
        // one side); as far inside the end as the step went past it.
        bool mirrored = false;
        if (next >= hi && next - hi < 0.5 * (hi - lo)) {
            next = hi - (next - hi);
            mirrored = true;
        } else if (next <= lo && lo - next < 0.5 * (hi - lo)) {
            next = lo + (lo - next);
            mirrored = true;
        }
        const bool inside = next > lo && next < hi;  // false also for a zero or NaN slope
        if (!inside) {
            next = fell_back ? 0.5 * (lo + hi) : secant();
            if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
            fell_back = !fell_back;
        } else {
            fell_back = false;
        }
        const bool newton = inside && !mirrored;
        if (!newton) last = std::numeric_limits<double>::infinity();  // convergence measured anew
        const double step = std::abs(next - x);
        x = next;
        // Done: a step within the tolerance, a bracket that narrow, or tiny Newton steps that no
        // longer shrink (they have come down to the rounding of P).
        if (step <= tol || !(hi - lo > tol)) return x;
        if (newton) {
            if (step >= last && step < 1e-9) return x;
            // Quadratic convergence, its constant c measured by the last two Newton steps: the
            // error after this step is about c step^2; done when well below the tolerance. (Where
            // the convergence is only linear, the estimate is a quarter of the error, so the
            // margin of 16 also stops there only within the tolerance.)
            if (last < 1.0 && 16.0 * (step / (last * last)) * step * step <= tol) return x;
            last = step;
        }
    }
    return x;
}

}  // namespace spinflight
