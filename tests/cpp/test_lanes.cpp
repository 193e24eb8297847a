// The batch lanes against the scalar stepper: a flight's whole final stepper state (times, states,
// the last step's start, f, step sizes, step and evaluation counts, events, validity) must be the
// scalar stepper's bits, in every instruction set, whatever the flight's neighbours in the lanes.
// The lanes keep quiet steps (no event, no validity crossing possible, decided in the stepper's
// own arithmetic) out of the stepper's searches; the flights here are built to sit on the edges
// of that decision: winds, low launches that graze the ground, nets near the launch, steps cut
// at max_time, tight tolerances, spins and speeds across the fitted range, three methods.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "check.hpp"
#include "spinflight/flight.hpp"
#include "spinflight/lanes.hpp"
#include "spinflight/parameters.hpp"

using namespace spinflight;

namespace {

void put(std::string& b, const void* p, std::size_t n) { b.append(static_cast<const char*>(p), n); }
void put(std::string& b, double x) { put(b, &x, sizeof x); }
void put(std::string& b, const State& y) { put(b, y.data(), 6 * sizeof(double)); }

// Every value of the final state, as bytes (NaNs and signed zeros compare by their bits).
std::string fingerprint(const FlightStepper& fs) {
    std::string b;
    const StepperState& s = fs.state();
    put(b, s.t_start);
    put(b, s.t_prev);
    put(b, s.t);
    put(b, s.y_prev);
    put(b, s.y);
    put(b, s.f);
    put(b, s.h_last);
    put(b, s.h_next);
    put(b, &s.steps, sizeof s.steps);
    const std::int64_t evaluations = fs.rhs_evaluations();
    put(b, &evaluations, sizeof evaluations);
    put(b, &s.status, sizeof s.status);
    for (const EventPoint* e : {&s.landing, &s.apex, &s.net}) {
        put(b, &e->found, sizeof e->found);
        put(b, e->t);
        put(b, e->y);
    }
    const Validity& v = s.validity;
    put(b, &v.spin_in_range, sizeof v.spin_in_range);
    for (double x : {v.speed_min, v.speed_max, v.time_outside, v.first_exit}) put(b, x);
    if (fs.scenario().method == Method::dopri5)
        for (const State& d : s.dense.dense) put(b, d);
    return b;
}

std::vector<Scenario> edge_flights(Method method, AeroModel aero, std::size_t n) {
    std::mt19937_64 rng(41 + static_cast<int>(method) * 7 + static_cast<int>(aero));
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<Scenario> out;
    while (out.size() < n) {
        Scenario s;
        s.method = method;
        if (method == Method::rk4) s.step = 5e-3;
        s.aero = aero;
        if (aero == AeroModel::constant) {
            s.cd = 0.55;
            s.cl = 0.2;
        }
        s.speed = 1.0 + 69.0 * U(rng);
        s.angle = -20.0 + 100.0 * U(rng);
        s.spin = -8000.0 + 16000.0 * U(rng);
        if (U(rng) < 0.5) s.wind_x = -5.0 + 10.0 * U(rng);
        if (U(rng) < 0.3) s.wind_z = -2.0 + 4.0 * U(rng);
        if (U(rng) < 0.2) s.wind_y = -3.0 + 6.0 * U(rng);
        if (U(rng) < 0.2) s.azimuth = -30.0 + 60.0 * U(rng);
        s.height = U(rng) < 0.15 ? 0.0315 + 0.01 * U(rng) : 0.2 + 2.5 * U(rng);
        if (U(rng) < 0.05) s.angle = 0.0;
        if (U(rng) < 0.05) s.spin = 0.0;
        if (U(rng) < 0.08) s.max_time = 0.05 + 0.5 * U(rng);  // ends on a step cut at max_time
        if (U(rng) < 0.05) {
            s.rtol = 1e-6;
            s.atol = 1e-8;
        }
        if (U(rng) < 0.05) s.net_x = 0.3 + 5.0 * U(rng);
        try {
            validate(s);
            FlightStepper probe(s);  // and the work bounds
        } catch (const InvalidParameter&) {
            continue;
        }
        out.push_back(s);
    }
    return out;
}

std::vector<std::string> lanes_of(const std::vector<Scenario>& flights, const std::vector<std::size_t>& order,
                                  Method method) {
    std::vector<std::string> got(flights.size());
    for (lanes::Shape shape : {lanes::Shape::planar, lanes::Shape::spatial}) {
        std::vector<std::size_t> rows;
        for (std::size_t i : order)
            if (lanes::lane_shape(flights[i]) == shape) rows.push_back(i);
        std::size_t next = 0;
        const lanes::Source source = [&](std::optional<FlightStepper>& slot, std::size_t& row) {
            while (next < rows.size()) {
                row = rows[next++];
                slot.emplace(flights[row]);
                if (!slot->finished()) return true;
                got[row] = fingerprint(*slot);
            }
            return false;
        };
        const lanes::Sink sink = [&](std::size_t row, const FlightStepper& fs) { got[row] = fingerprint(fs); };
        lanes::run(shape, method, source, sink);
    }
    return got;
}

}  // namespace

TEST_CASE("lanes: every flight's whole stepper state is the scalar stepper's, in every instruction set and placement") {
    for (Method method : {Method::adaptive, Method::dopri5, Method::rk4}) {
        for (AeroModel aero : {AeroModel::stepanek, AeroModel::constant}) {
            const std::vector<Scenario> flights = edge_flights(method, aero, method == Method::rk4 ? 60 : 400);
            std::vector<std::string> scalar;
            std::size_t cut = 0, landed = 0, spatial = 0;
            for (const Scenario& s : flights) {
                FlightStepper fs(s);
                fs.run();
                scalar.push_back(fingerprint(fs));
                cut += fs.state().status == Status::max_time_reached;
                landed += fs.state().status == Status::landed;
                spatial += lanes::lane_shape(s) == lanes::Shape::spatial;
                CHECK(lanes::lane_shape(s) != lanes::Shape::none);
            }
            CHECK(cut > 0 && landed > flights.size() / 2 && spatial > 0);  // the cases are there
            std::vector<std::size_t> order(flights.size());
            for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
            std::vector<std::size_t> reversed(order.rbegin(), order.rend()), shuffled = order;
            std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937_64(5));
            for (const char* set : {"generic", "avx2", "avx512"}) {
                if (!lanes::set_instruction_set(set)) continue;  // not on this CPU
                for (const auto* placement : {&order, &reversed, &shuffled}) {
                    const std::vector<std::string> got = lanes_of(flights, *placement, method);
                    std::size_t differ = 0;
                    for (std::size_t i = 0; i < flights.size(); ++i) differ += got[i] != scalar[i];
                    CHECK(differ == 0);
                    if (differ != 0)
                        std::printf("  %s, method %d, aero %d: %zu of %zu flights differ\n", set,
                                    static_cast<int>(method), static_cast<int>(aero), differ, flights.size());
                }
            }
            lanes::set_instruction_set("auto");
        }
    }
}

TEST_CASE("simulate()'s one-wide lane: samples, counts and validity of the scalar stepper") {
    for (Method method : {Method::adaptive, Method::dopri5, Method::rk4}) {
        const std::vector<Scenario> flights = edge_flights(method, AeroModel::stepanek, 40);
        for (const Scenario& s : flights) {
            lanes::set_instruction_set("scalar");
            const FlightResult a = simulate(s);
            lanes::set_instruction_set("auto");
            const FlightResult b = simulate(s);
            bool same = a.t.size() == b.t.size() && a.steps == b.steps &&
                        a.rhs_evaluations == b.rhs_evaluations && a.status == b.status;
            for (std::size_t k = 0; same && k < a.t.size(); ++k)
                same = std::memcmp(&a.t[k], &b.t[k], sizeof(double)) == 0 &&
                       std::memcmp(a.y[k].data(), b.y[k].data(), 6 * sizeof(double)) == 0;
            for (double x : {a.validity.speed_min - b.validity.speed_min, a.validity.speed_max - b.validity.speed_max,
                             a.validity.time_outside - b.validity.time_outside})
                same = same && x == 0.0;
            same = same && std::isnan(a.validity.first_exit) == std::isnan(b.validity.first_exit) &&
                   (std::isnan(a.validity.first_exit) || a.validity.first_exit == b.validity.first_exit);
            CHECK(same);
        }
    }
}

TEST_CASE("DOP853 step control: error^(-1/8) from square roots within 2 ulp of long-double powl") {
    // Errors over the range the step control meets (the shortcut below 2.5e-7 never needs it;
    // rejected trials reach a few thousand).
    double worst = 0.0;
    for (int k = 0; k <= 4000; ++k) {
        const double err = std::pow(10.0, -7.0 + 11.0 * k / 4000.0) * (1.0 + 0.37 * (k % 7) / 7.0);
        const double got = FlightStepper::dop853_error_power(err);
        const long double exact = std::pow(static_cast<long double>(err), -0.125L);
        const double ulp = std::nextafter(static_cast<double>(exact), 1e300) - static_cast<double>(exact);
        worst = std::max(worst, static_cast<double>(std::abs(static_cast<long double>(got) - exact) / ulp));
    }
    std::printf("    dop853_error_power: worst %.2f ulp\n", worst);
    CHECK(worst <= 2.0);
    // The power handed in by a caller (the lanes) settles a trial exactly as the stepper's own.
    Scenario s;
    s.speed = 22.0;
    s.angle = 8.0;
    s.spin = 1800.0;
    for (double err : {0.0, 1e-9, 3e-7, 0.004, 0.5, 0.99, 1.7, 250.0}) {
        FlightStepper a(s), b(s);
        FlightStepper::Trial ta = a.start_trial(), tb = b.start_trial();
        double t1a = 0.0, t1b = 0.0;
        const bool ra = a.settle_trial(ta, err, t1a);
        const bool rb = b.settle_trial(tb, err, FlightStepper::dop853_error_power(err), t1b);
        CHECK(ra == rb);
        CHECK(ta.h == tb.h && ta.rejected == tb.rejected);
        CHECK(a.state().h_next == b.state().h_next && t1a == t1b);
    }
}

TEST_MAIN()
