// The batch engine returns exactly what single flights return, for any thread count.
#include "check.hpp"
#include "spinflight/batch.hpp"
#include "spinflight/flight.hpp"

using namespace spinflight;

namespace {

struct Buffers {
    explicit Buffers(std::size_t n)
        : status(n), steps(n), in_range(n), d(16, std::vector<double>(n)) {}
    BatchOutput out() {
        return {status.data(), steps.data(), d[0].data(), d[1].data(), d[2].data(), d[3].data(),
                d[4].data(), d[5].data(), d[6].data(), d[7].data(), d[8].data(), d[9].data(),
                d[10].data(), d[11].data(), d[12].data(), d[13].data(), d[14].data(),
                d[15].data(), in_range.data()};
    }
    std::vector<std::int8_t> status;
    std::vector<std::int32_t> steps;
    std::vector<std::uint8_t> in_range;
    std::vector<std::vector<double>> d;
};

}  // namespace

TEST_CASE("batch rows equal single simulations, on 1 and 2 threads") {
    const std::size_t n = 300;
    std::vector<double> speed(n), angle(n), spin(n);
    for (std::size_t i = 0; i < n; ++i) {
        speed[i] = 12.0 + 18.0 * double(i) / n;
        angle[i] = -5.0 + 45.0 * double((i * 37) % n) / n;
        spin[i] = -3200.0 + 6400.0 * double((i * 11) % n) / n;
    }
    const std::vector<BatchColumn> cols = {
        {"speed", speed.data(), n}, {"angle", angle.data(), n}, {"spin", spin.data(), n}};
    for (Method m : {Method::rk4, Method::adaptive, Method::dopri5}) {
        Scenario base;
        base.method = m;
        Buffers one(n), two(n);
        run_batch(base, cols, one.out(), 1);
        const BatchReport rep = run_batch(base, cols, two.out(), 2);
        CHECK(rep.errors.empty());
        bool same = true;
        for (std::size_t k = 0; k < 16; ++k)
            for (std::size_t i = 0; i < n; ++i)
                same = same && (one.d[k][i] == two.d[k][i] ||
                                (std::isnan(one.d[k][i]) && std::isnan(two.d[k][i])));
        CHECK(same);
        for (std::size_t i = 0; i < n; i += 7) {
            Scenario s = base;
            s.speed = speed[i];
            s.angle = angle[i];
            s.spin = spin[i];
            const FlightResult r = simulate(s);
            CHECK(one.d[0][i] == r.landing.t);
            CHECK(one.d[1][i] == r.landing.y[0]);
            CHECK(one.steps[i] == r.steps);
            CHECK(one.status[i] == static_cast<std::int8_t>(Status::landed));
            if (r.net.found) CHECK(one.d[14][i] == r.net_clearance);
            else CHECK(std::isnan(one.d[14][i]));
            CHECK(one.d[3][i] == r.landing.y[2]);
        }
    }
}

TEST_CASE("invalid rows are reported and the others still run") {
    std::vector<double> mass = {0.0567, -1.0, 0.05};
    Buffers b(3);
    const BatchReport rep = run_batch(Scenario{}, {{"mass", mass.data(), 3}}, b.out(), 2);
    CHECK(rep.errors.size() == 1);
    CHECK(rep.errors[0].first == 1);
    CHECK(rep.errors[0].second.find("mass") != std::string::npos);
    CHECK(b.status[0] == static_cast<std::int8_t>(Status::landed));
    CHECK(b.status[1] == static_cast<std::int8_t>(Status::invalid_input));
    CHECK(b.status[2] == static_cast<std::int8_t>(Status::landed));
}

TEST_CASE("columns of different lengths are rejected") {
    std::vector<double> a(3, 20.0), b(4, 10.0);
    CHECK_THROWS(batch_rows({{"speed", a.data(), 3}, {"angle", b.data(), 4}}));
}

TEST_MAIN()
