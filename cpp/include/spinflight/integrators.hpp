// One-step methods: classic RK4 (the paper's method) and Dormand–Prince 5(4) with dense output.
#pragma once

#include <algorithm>
#include <cmath>

#include "spinflight/dynamics.hpp"

namespace spinflight {

// Classic fourth-order Runge–Kutta step of size h (the paper's RKM4; autonomous system).
template <class F>
State rk4_step(const F& f, const State& y, double h) {
    const State k1 = f(y);
    const State k2 = f(y + (0.5 * h) * k1);
    const State k3 = f(y + (0.5 * h) * k2);
    const State k4 = f(y + h * k3);
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Dormand & Prince (1980) RK5(4)7M with the continuous extension of Hairer, Nørsett & Wanner
// ("Solving ODEs I", section II.6). First-same-as-last: the last stage is f at the new point.
struct DormandPrinceStep {
    State y1;        // fifth-order solution
    State f1;        // f(y1), the first stage of the next step
    double error;    // scaled RMS error estimate (accept when <= 1)
    State dense[5];  // coefficients of the dense-output polynomial

    // State at t0 + theta h, 0 <= theta <= 1 (fourth-order accurate, continuous).
    State at(double theta) const {
        const double s = 1.0 - theta;
        return dense[0] +
               theta * (dense[1] + s * (dense[2] + theta * (dense[3] + s * dense[4])));
    }
};

template <class F>
DormandPrinceStep dormand_prince_step(const F& f, const State& y0, const State& f0, double h,
                                      double rtol, double atol) {
    constexpr double a21 = 1.0 / 5.0;
    constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                     a54 = -212.0 / 729.0;
    constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                     a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
    constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                     b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
    // Difference between the fifth- and fourth-order weights.
    constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                     e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    // Dense output weights.
    constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                     d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                     d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

    const State& k1 = f0;
    const State k2 = f(y0 + h * (a21 * k1));
    const State k3 = f(y0 + h * (a31 * k1 + a32 * k2));
    const State k4 = f(y0 + h * (a41 * k1 + a42 * k2 + a43 * k3));
    const State k5 = f(y0 + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4));
    const State k6 = f(y0 + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5));
    DormandPrinceStep out;
    out.y1 = y0 + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    out.f1 = f(out.y1);
    const State& k7 = out.f1;

    const State err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double sum = 0.0;
    for (int i = 0; i < 6; ++i) {
        const double scale = atol + rtol * std::max(std::abs(y0[i]), std::abs(out.y1[i]));
        const double r = err[i] / scale;
        sum += r * r;
    }
    out.error = std::sqrt(sum / 6.0);

    out.dense[0] = y0;
    out.dense[1] = out.y1 - y0;
    out.dense[2] = h * k1 - out.dense[1];
    out.dense[3] = out.dense[1] - h * k7 - out.dense[2];
    out.dense[4] = h * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * k7);
    return out;
}

}  // namespace spinflight
