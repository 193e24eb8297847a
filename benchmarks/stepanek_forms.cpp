// Side-by-side cost of two exact forms of the Štěpánek drag fit (issue: cheap coefficients):
//   generic:  0.508 + pow(K + 4.196 pow(v/w, 2.5), -0.4)
//   core:     0.508 + pow(K + 4.196 r r sqrt(r), -0.4)   (r = v/w; what spinflight uses)
// and of the core's full right-hand side, on a dependent chain (each input depends on the last
// output, as in integration) and on independent inputs. Prints ns per evaluation and ratios.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "spinflight/aerodynamics.hpp"
#include "spinflight/dynamics.hpp"

namespace {

template <class F>
double ns_per_call(F f, int n) {
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (int i = 0; i < n; ++i) sink += f(i);
    const auto t1 = std::chrono::steady_clock::now();
    if (!std::isfinite(sink)) std::printf("(non-finite)\n");
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
}

}  // namespace

int main() {
    const int n = 20000000;
    const double w = 10.5, k = 22.503;
    volatile double base = 14.0;  // keeps the compiler from folding the loops away
    const double b = base;
    const double generic = ns_per_call(
        [&](int i) {
            const double r = (b + 1e-6 * i) / w;
            return 0.508 + std::pow(k + 4.196 * std::pow(r, 2.5), -0.4);
        },
        n);
    const double core = ns_per_call(
        [&](int i) { return spinflight::stepanek(b + 1e-6 * i, w, k).drag; }, n);
    double max_rel = 0.0;
    for (int i = 0; i < 1000000; i += 7) {
        const double v = 5.0 + 3e-5 * i;
        const double a = 0.508 + std::pow(k + 4.196 * std::pow(v / w, 2.5), -0.4);
        max_rel = std::fmax(max_rel, std::abs(a - spinflight::stepanek(v, w, k).drag) / a);
    }

    spinflight::Scenario s;
    const spinflight::Dynamics f(s);
    spinflight::State y = spinflight::initial_state(s);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n / 4; ++i) y += 1e-7 * f(0.0, y);
    const auto t1 = std::chrono::steady_clock::now();
    const double chain = std::chrono::duration<double, std::nano>(t1 - t0).count() / (n / 4);
    spinflight::State acc = spinflight::State::Zero();
    spinflight::State y0 = spinflight::initial_state(s);
    const double independent = ns_per_call(
        [&](int i) {
            y0[3] = 20.0 + 1e-7 * i;
            acc += f(0.0, y0);
            return acc[5];
        },
        n / 4);

    std::printf("Stepanek C_D, generic pow(r, 2.5):   %6.2f ns\n", generic);
    std::printf("Stepanek C_D, r*r*sqrt(r):           %6.2f ns   (%.2fx faster; max rel. diff %.1e)\n",
                core, generic / core, max_rel);
    std::printf("right-hand side, dependent chain:    %6.2f ns\n", chain);
    std::printf("right-hand side, independent inputs: %6.2f ns   (y[0] = %.3g)\n", independent, y[0]);
    return 0;
}
