// Event location inside the step, against closed forms and a much finer integration.
#include <cstring>

#include "check.hpp"
#include "spinflight/events.hpp"
#include "spinflight/flight.hpp"

using namespace spinflight;

namespace {
constexpr double pi = 3.14159265358979323846;

Scenario vacuum_shot(Method m) {
    Scenario s;
    s.density = 0.0;
    s.speed = 20.0;
    s.angle = 30.0;
    s.height = 1.2;
    s.method = m;
    return s;
}
}  // namespace

TEST_CASE("vacuum parabola: landing, apex and net against the closed form") {
    for (Method m : {Method::rk4, Method::adaptive, Method::dopri5}) {
        const Scenario s = vacuum_shot(m);
        const FlightResult r = simulate(s);
        const double vx = s.speed * std::cos(s.angle * pi / 180);
        const double vz = s.speed * std::sin(s.angle * pi / 180);
        const double g = s.gravity, zc = radius(s);
        const double t_land = (vz + std::sqrt(vz * vz + 2 * g * (s.height - zc))) / g;
        CHECK(r.status == Status::landed);
        CHECK_CLOSE(r.landing.t, t_land, 1e-12);
        CHECK_CLOSE(r.landing.y[0], vx * t_land, 1e-11);
        CHECK_CLOSE(r.landing.y[2], zc, 0.0);
        CHECK_CLOSE(r.apex.t, vz / g, 1e-12);
        CHECK_CLOSE(r.apex.y[2], s.height + vz * vz / (2 * g), 1e-11);
        const double t_net = s.net_x / vx;
        CHECK_CLOSE(r.net.t, t_net, 1e-12);
        CHECK_CLOSE(r.net.y[2], s.height + vz * t_net - 0.5 * g * t_net * t_net, 1e-11);
        CHECK_CLOSE(r.net_clearance, r.net.y[2] - s.net_height - zc, 1e-15);
        // The last sample is the located contact, not the first sample below ground.
        CHECK_CLOSE(r.y.back()[2], zc, 0.0);
        CHECK_CLOSE(r.t.back(), r.landing.t, 0.0);
    }
}

TEST_CASE("RK4 at h = 1e-3 with located events matches h = 1e-4 to 1e-10 m") {
    Scenario s;  // paper ball, drag and Magnus
    s.method = Method::rk4;
    s.speed = 27.0;
    s.angle = 8.0;
    s.spin = 3000.0;
    const FlightResult coarse = simulate(s);
    s.step = 1e-4;
    const FlightResult fine = simulate(s);
    CHECK_CLOSE(coarse.landing.y[0], fine.landing.y[0], 1e-10);
    CHECK_CLOSE(coarse.landing.t, fine.landing.t, 1e-11);
    CHECK_CLOSE(coarse.apex.y[2], fine.apex.y[2], 1e-10);
    CHECK_CLOSE(coarse.net.y[2], fine.net.y[2], 1e-10);
    // Taking the first sample below ground instead would be off by up to v dt ~ 1 cm.
    CHECK(std::abs(coarse.landing.t - std::ceil(coarse.landing.t / 1e-3) * 1e-3) < 1e-3);
}

TEST_CASE("adaptive method agrees with RK4 on a drag + Magnus shot") {
    Scenario s;
    s.speed = 24.0;
    s.angle = 14.0;
    s.spin = -1500.0;
    s.wind_x = -3.0;
    s.wind_y = 2.0;
    s.method = Method::rk4;
    const FlightResult a = simulate(s);
    s.method = Method::adaptive;
    const FlightResult b = simulate(s);  // default tolerances: landing within 1e-6 m
    CHECK_CLOSE(a.landing.y[0], b.landing.y[0], 1e-6);
    CHECK_CLOSE(a.landing.y[1], b.landing.y[1], 1e-6);
    CHECK(b.steps < a.steps / 20);
    s.rtol = s.atol = 1e-12;
    const FlightResult c = simulate(s);
    CHECK_CLOSE(a.landing.y[0], c.landing.y[0], 1e-9);
    CHECK_CLOSE(a.landing.y[1], c.landing.y[1], 1e-9);
    CHECK_CLOSE(a.landing.t, c.landing.t, 1e-10);
    CHECK(c.steps < a.steps / 5);
    // Dormand–Prince 5(4) at the same tight tolerance lands at the same point.
    s.method = Method::dopri5;
    const FlightResult d = simulate(s);
    CHECK_CLOSE(a.landing.y[0], d.landing.y[0], 1e-9);
    CHECK_CLOSE(a.landing.t, d.landing.t, 1e-10);
    CHECK(d.steps > c.steps);  // the eighth-order method needs fewer steps
}

TEST_CASE("validity: range crossings and the slowest point are located inside long steps") {
    // A 31 m/s lob leaves the Stepanek range (v > 28 m/s) at launch, re-enters it, and slows to
    // its minimum speed near the apex. Reference: a fine RK4 run read sample by sample.
    Scenario s;
    s.speed = 31.0;
    s.angle = 30.0;
    s.spin = 2000.0;
    Scenario fine = s;
    fine.method = Method::rk4;
    fine.step = 2e-5;
    const FlightResult ref = simulate(fine);
    const Dynamics f(s);
    double t_cross = 0.0, u_min = 1e300;
    for (std::size_t i = 1; i < ref.t.size(); ++i) {
        const double u0 = f.air_speed(ref.y[i - 1]), u1 = f.air_speed(ref.y[i]);
        if (u0 > 28.0 && u1 <= 28.0)
            t_cross = ref.t[i - 1] + (u0 - 28.0) / (u0 - u1) * (ref.t[i] - ref.t[i - 1]);
        u_min = std::min(u_min, u1);
    }
    for (Method m : {Method::adaptive, Method::dopri5}) {
        s.method = m;
        const FlightResult r = simulate(s);
        CHECK(r.steps < (m == Method::adaptive ? 15 : 80));  // steps far longer than 1 ms
        CHECK(!r.validity.in_range());
        CHECK_CLOSE(r.validity.first_exit, 0.0, 0.0);
        CHECK_CLOSE(r.validity.time_outside, t_cross, 1e-8);
        CHECK_CLOSE(r.validity.speed_min, u_min, 1e-8);
        CHECK_CLOSE(r.validity.speed_max, 31.0, 1e-12);
    }
}

TEST_CASE("user planes: every crossing located, either way, against the closed form") {
    // Vacuum: the horizontal plane z = 2 m is crossed going up and coming down, the vertical
    // plane x = 6.4 m once, and a plane the ball never reaches not at all.
    Scenario s;
    s.density = 0.0;
    s.speed = 20.0;
    s.angle = 30.0;
    s.height = 1.2;
    const double vx = s.speed * std::cos(s.angle * pi / 180);
    const double vz = s.speed * std::sin(s.angle * pi / 180);
    const double g = s.gravity, dz = 2.0 - s.height;
    const double t_up = (vz - std::sqrt(vz * vz - 2 * g * dz)) / g;
    const double t_down = (vz + std::sqrt(vz * vz - 2 * g * dz)) / g;
    const std::vector<Plane> planes = {{Vec3(0, 0, 2.0), Vec3(0, 0, 3.0)},
                                       {Vec3(6.4, 0, 0), Vec3(1, 0, 0)},
                                       {Vec3(0, 50, 0), Vec3(0, 1, 0)}};
    for (Method m : {Method::rk4, Method::adaptive, Method::dopri5}) {
        s.method = m;
        const FlightResult r = simulate(s, 0.0, planes);
        CHECK(r.crossings.size() == 3);
        if (r.crossings.size() != 3) continue;
        CHECK(r.crossings[0].plane == 0 && r.crossings[0].direction == 1);
        CHECK_CLOSE(r.crossings[0].t, t_up, 1e-12);
        CHECK(r.crossings[1].plane == 1 && r.crossings[1].direction == 1);
        CHECK_CLOSE(r.crossings[1].t, 6.4 / vx, 1e-12);
        CHECK_CLOSE(r.crossings[1].y[0], 6.4, 1e-12);
        CHECK(r.crossings[2].plane == 0 && r.crossings[2].direction == -1);
        CHECK_CLOSE(r.crossings[2].t, t_down, 1e-12);
        CHECK_CLOSE(r.crossings[2].y[2], 2.0, 1e-12);
    }
    CHECK_THROWS(simulate(s, 0.0, {{Vec3(0, 0, 0), Vec3(0, 0, 0)}}));
}

TEST_CASE("a ball that never lands stops at max_time with a reason") {
    Scenario s;
    s.gravity = 0.0;
    s.density = 0.0;
    s.angle = 5.0;
    s.max_time = 2.0;
    for (Method m : {Method::rk4, Method::adaptive, Method::dopri5}) {
        s.method = m;
        const FlightResult r = simulate(s);
        CHECK(r.status == Status::max_time_reached);
        CHECK(!r.landing.found);
        CHECK(r.message.find("max_time") != std::string::npos);
        CHECK(r.t.back() >= 2.0);
    }
}

TEST_CASE("output_step samples lie on a uniform grid and end at the contact") {
    Scenario s;
    const FlightResult r = simulate(s, 0.01);
    for (std::size_t i = 0; i + 1 < r.t.size(); ++i) CHECK_CLOSE(r.t[i], 0.01 * double(i), 1e-15);
    CHECK(r.t.back() == r.landing.t);
    CHECK(r.t[r.t.size() - 2] < r.landing.t);
}

TEST_CASE("sampled states equal the stepper's own interpolant and stop at contact") {
    Scenario s;
    s.method = Method::rk4;
    const double times[] = {0.0, 0.1, 0.2505, 0.7, 5.0};
    double out[30];
    FlightStepper a(s);
    sample_states(a, times, 5, out);
    const FlightResult r = simulate(s);
    CHECK_CLOSE(out[0], 0.0, 0.0);
    CHECK_CLOSE(out[2], s.height, 0.0);
    // t = 0.1 is a grid point (step 100): the sample is that RK4 step's state.
    CHECK_CLOSE(out[6], r.y[100][0], 1e-12);
    CHECK_CLOSE(out[8], r.y[100][2], 1e-12);
    CHECK(std::isnan(out[24]));  // after contact
    // A partial RK4 step between grid points stays within RK4 accuracy of the finer grid.
    Scenario fine = s;
    fine.step = 1e-5;
    FlightStepper b(fine);
    double ref[30];
    sample_states(b, times, 5, ref);
    CHECK_CLOSE(out[12], ref[12], 1e-11);
    CHECK_CLOSE(out[14], ref[14], 1e-11);
    double bad[] = {0.2, 0.1};
    FlightStepper c(s);
    CHECK_THROWS(sample_states(c, bad, 2, out));
}

TEST_CASE("stepper state restores exactly, for every method") {
    for (Method m : {Method::rk4, Method::adaptive, Method::dopri5}) {
        Scenario s;
        s.method = m;
        FlightStepper a(s);
        a.advance_to(0.3);
        const StepperState saved = a.state();
        const State mid = a.state_at(0.5 * (saved.t_prev + saved.t));
        a.run();
        FlightStepper b(s);
        b.restore(saved);
        // The interpolant of the step in progress is rebuilt bit for bit.
        CHECK(b.state_at(0.5 * (saved.t_prev + saved.t)) == mid);
        b.run();
        CHECK(a.state().landing.t == b.state().landing.t);
        CHECK(a.state().landing.y == b.state().landing.y);
    }
}

TEST_CASE("DOP853 dense output is exact for a vacuum flight inside a step") {
    // Vacuum flight: positions are quadratic in t, so the extension must reproduce them to
    // rounding (a wrong dense-output coefficient breaks this).
    Scenario s;
    s.density = 0.0;
    FlightStepper a(s);
    a.step();
    const StepperState& st = a.state();
    const double vz = s.speed * std::sin(s.angle * 3.14159265358979323846 / 180);
    for (double f : {0.1, 0.37, 0.8}) {
        const double t = st.t_prev + f * (st.t - st.t_prev);
        CHECK_CLOSE(a.state_at(t)[2], s.height + vz * t - 0.5 * s.gravity * t * t, 1e-13);
    }
}

TEST_CASE("launch resting on the ground and aimed down lands at once") {
    Scenario s;
    s.height = radius(s);
    s.angle = -5.0;
    const FlightResult r = simulate(s);
    CHECK(r.status == Status::landed);
    CHECK(r.landing.t == 0.0);
}


namespace {
// Without gravity and drag, a constant lift force turns the ball on a circle of radius
// R = 1 / (k C_L) at constant speed. Launched downwards with backspin (lift up), the ball dips to
// the circle's lowest point and climbs again: where that point lies just below the contact height,
// the contact is a grazing one, inside a single step of any method with a long step.
struct Circle {
    Scenario s;
    double R, t_contact, x_contact, t_low;
};
Circle grazing_circle(Method m, double dip) {
    Circle c;
    Scenario& s = c.s;
    s.method = m;
    s.gravity = 0.0;
    s.aero = AeroModel::constant;
    s.cd = 0.0;
    s.cl = 0.2;
    s.spin = -3000.0;  // backspin: lift up for a ball moving downrange
    s.speed = 30.0;
    s.angle = -2.0;
    s.step = 0.02;     // RK4: long steps, so the dip lies inside one of them
    const double k = s.density * pi * s.diameter * s.diameter / (8.0 * s.mass);
    c.R = 1.0 / (k * s.cl);
    const double th = -s.angle * pi / 180.0, zc = contact_offset(s);
    // Lowest point z0 + R cos(th) - R placed `dip` below the contact height.
    s.height = zc - dip + c.R * (1.0 - std::cos(th));
    const double cz = s.height + c.R * std::cos(th), cx = c.R * std::sin(th);
    const double psi = -std::acos((cz - zc) / c.R);  // first root, before the lowest point
    c.t_contact = (psi + th) * c.R / s.speed;
    c.x_contact = cx + c.R * std::sin(psi);
    c.t_low = th * c.R / s.speed;
    return c;
}
}  // namespace

TEST_CASE("grazing contact inside one step is found at its first root (closed form)") {
    for (Method m : {Method::adaptive, Method::dopri5, Method::rk4}) {
        for (double dip : {1e-5, 1e-4}) {
            Circle c = grazing_circle(m, dip);
            c.s.step = 0.05;
            FlightStepper stepper(c.s);
            stepper.run();
            const StepperState& st = stepper.state();
            CHECK(st.status == Status::landed);
            // The ball is below the contact height for dt = 2 psi R / v around its lowest point.
            // The step that holds the contact must reach past that interval: both its ends are
            // above the ground, so only a check inside the step can find the contact.
            const double psi = std::acos(1.0 - dip / c.R), below = 2.0 * psi * c.R / c.s.speed;
            CHECK(st.t_prev < c.t_contact);
            CHECK(st.t_prev + st.h_last > c.t_contact + below);
            // The root is as well conditioned as the crossing is steep: |vz| = v sin(psi).
            const double vz = c.s.speed * std::sin(psi);
            const double ztol = m == Method::rk4 ? 1e-9 : 1e-11;
            CHECK_CLOSE(st.landing.t, c.t_contact, ztol / vz);
            CHECK_CLOSE(st.landing.y[0], c.x_contact, c.s.speed * ztol / vz);
            CHECK(st.landing.t < c.t_low);
        }
    }
}

TEST_CASE("a flight that stays just above the ground is not landed early") {
    for (Method m : {Method::adaptive, Method::dopri5, Method::rk4}) {
        Circle c = grazing_circle(m, -1e-4);  // lowest point 0.1 mm above contact
        c.s.max_time = 0.3;
        const FlightResult r = simulate(c.s);
        CHECK(r.status == Status::max_time_reached);
        double zmin = 1e300;
        for (const State& y : r.y) zmin = std::min(zmin, y[2]);
        CHECK(zmin > contact_offset(c.s));
    }
}

TEST_CASE("a plane crossed twice in one step reports both crossings in order") {
    for (Method m : {Method::adaptive, Method::dopri5, Method::rk4}) {
        Circle c = grazing_circle(m, -2e-4);  // lowest point 0.2 mm above contact: never lands
        c.s.max_time = 0.3;
        c.s.step = 0.05;
        // The horizontal plane 0.5 mm above the contact height: down through it, then back up.
        const double lift = 3e-4;  // the plane's height above the lowest point
        Plane p;
        p.point = Vec3(0.0, 0.0, contact_offset(c.s) + 2e-4 + lift);
        p.normal = Vec3::UnitZ();
        const FlightResult r = simulate(c.s, 0.0, {p});
        CHECK(r.crossings.size() == 2);
        if (r.crossings.size() != 2) continue;
        CHECK(r.crossings[0].direction == -1);
        CHECK(r.crossings[1].direction == 1);
        const double psi = std::acos(1.0 - lift / c.R), vz = c.s.speed * std::sin(psi);
        const double ttol = (m == Method::rk4 ? 1e-9 : 1e-11) / vz;
        CHECK_CLOSE(r.crossings[0].t, c.t_low - psi * c.R / c.s.speed, ttol);
        CHECK_CLOSE(r.crossings[1].t, c.t_low + psi * c.R / c.s.speed, ttol);
        // Both inside one step: no sample between them (RK4 and the adaptive methods alike).
        int between = 0;
        for (double t : r.t) between += t > r.crossings[0].t && t < r.crossings[1].t;
        CHECK(between == 0);
    }
}

TEST_CASE("monotone pieces: two hidden turning points between ends of equal slope") {
    // g = t^3 - 1.5 t^2 + 0.56 t + c on [0, 1]: g' = 0.56 at both ends, a maximum at
    // t = (3 - sqrt(2.28)) / 6 and a minimum at (3 + sqrt(2.28)) / 6 whose value is just below
    // zero: g is positive at both ends, yet it crosses zero twice.
    const double c = 1e-3;
    auto g = [&](double t) { return ((t - 1.5) * t + 0.56) * t + c; };
    auto dg = [](double t) { return (3.0 * t - 3.0) * t + 0.56; };
    const EventEnds e{0.0, 1.0, g(0.0), g(1.0), dg(0.0), dg(1.0)};
    CHECK(!crosses(Crossing::falling, e.g0, e.g1));
    CHECK(may_hold_event(Crossing::falling, e));
    const MonotonePieces p = monotone_pieces(e, g, dg);
    CHECK(p.count == 3);
    CHECK_CLOSE(p.t[1], (3.0 - std::sqrt(2.28)) / 6.0, 1e-15);
    CHECK_CLOSE(p.t[2], (3.0 + std::sqrt(2.28)) / 6.0, 1e-9);  // flat minimum: sqrt(eps) in t
    EventRoot roots[3];
    CHECK(crossings_in(p, Crossing::falling, g, roots) == 1);
    CHECK(crossings_in(p, Crossing::either, g, roots) == 2);
    // Independent roots by bisection on each side of the minimum.
    auto bisect = [&](double a, double b) {
        for (int i = 0; i < 200; ++i) {
            const double m = 0.5 * (a + b);
            ((g(a) < 0.0) == (g(m) < 0.0) ? a : b) = m;
        }
        return 0.5 * (a + b);
    };
    const double tmin = (3.0 + std::sqrt(2.28)) / 6.0;
    CHECK_CLOSE(roots[0].t, bisect(0.3, tmin), 1e-14);
    CHECK(roots[0].direction == -1);
    CHECK_CLOSE(roots[1].t, bisect(tmin, 1.0), 1e-14);
    CHECK(roots[1].direction == 1);
    // Lifted so that the minimum stays above zero: no crossing, although the pieces are found.
    const double c2 = 5e-3;
    auto g2 = [&](double t) { return ((t - 1.5) * t + 0.56) * t + c2; };
    const EventEnds e2{0.0, 1.0, g2(0.0), g2(1.0), dg(0.0), dg(1.0)};
    CHECK(crossings_in(monotone_pieces(e2, g2, dg), Crossing::either, g2, roots) == 0);
    // A monotone step needs no evaluation at all.
    int evaluations = 0;
    auto g3 = [&](double t) { ++evaluations; return 2.0 * t + 1.0; };
    auto dg3 = [&](double) { ++evaluations; return 2.0; };
    const EventEnds e3{0.0, 1.0, 1.0, 3.0, 2.0, 2.0};
    CHECK(!may_hold_event(Crossing::falling, e3));
    CHECK(monotone_pieces(e3, g3, dg3).count == 1);
    CHECK(evaluations == 0);
}

TEST_CASE("apex: a horizontal launch that only falls has none, one that rises has it later") {
    for (Method m : {Method::adaptive, Method::dopri5, Method::rk4}) {
        Scenario s;
        s.method = m;
        s.angle = 0.0;
        s.spin = 0.0;
        CHECK(!simulate(s).apex.found);
        // No gravity, no drag, a constant lift: launched horizontally with backspin, the ball turns
        // on a circle of radius 1 / (k C_L) and reaches its top after half a turn.
        Scenario c = s;
        c.gravity = 0.0;
        c.aero = AeroModel::constant;
        c.cd = 0.0;
        c.cl = 0.2;
        c.spin = -3000.0;
        c.speed = 30.0;
        c.max_time = 40.0;
        const double k = c.density * pi * c.diameter * c.diameter / (8.0 * c.mass);
        const double R = 1.0 / (k * c.cl);
        const FlightResult r = simulate(c);
        CHECK(r.apex.found);
        CHECK_CLOSE(r.apex.t, pi * R / c.speed, 1e-9 * pi * R / c.speed);
        CHECK_CLOSE(r.apex.y[2], c.height + 2.0 * R, 1e-8 * R);
    }
}

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const State& a, const State& b) {
    for (int i = 0; i < 6; ++i)
        if (!same_bits(a[i], b[i])) return false;
    return true;
}
}  // namespace

TEST_CASE("DOP853 steps accepted without their stages: the stepper redoes them, same bits and counts") {
    // The batch lanes hand a step's stages over only where a screen says its interpolant may be
    // needed; a stepper that needs it after all redoes the step from its start. The flight must
    // be the stepper's own, evaluation counts included (the redone stages are not counted again).
    for (double spin : {-3000.0, 0.0, 2500.0}) {
        for (double net_x : {11.885, 3.0}) {
            Scenario s;
            s.spin = spin;
            s.speed = 24.0;
            s.angle = 12.0;
            s.net_x = net_x;
            FlightStepper a(s);
            a.run();
            FlightStepper b(s);
            std::int64_t evaluations = 0;
            while (b.step_due()) {
                FlightStepper::Trial trial = b.start_trial();
                evaluations = 0;
                bool accepted = false;
                while (!accepted && b.trial_size_ok(trial)) {
                    const StepperState& st = b.state();
                    auto f = [&](double t, const State& y) { return b.dynamics()(t - st.t_start, y); };
                    const Dop853Step d = dop853_step(f, st.t, st.y, st.f, trial.h, s.rtol, s.atol);
                    evaluations += 12;
                    const double h = trial.h;
                    double t1;
                    if (!b.settle_trial(trial, d.error, t1)) continue;
                    b.accept_step(t1, d.y1, d.f1, h, evaluations, nullptr, nullptr);
                    accepted = true;
                }
            }
            const StepperState &sa = a.state(), &sb = b.state();
            CHECK(sb.status == Status::landed);
            CHECK(sa.steps == sb.steps);
            CHECK(a.rhs_evaluations() == b.rhs_evaluations());
            CHECK(same_bits(sa.t, sb.t) && same_bits(sa.y, sb.y));
            CHECK(same_bits(sa.landing.t, sb.landing.t) && same_bits(sa.landing.y, sb.landing.y));
            CHECK(sa.apex.found == sb.apex.found && same_bits(sa.apex.t, sb.apex.t) &&
                  same_bits(sa.apex.y, sb.apex.y));
            CHECK(sa.net.found == sb.net.found && same_bits(sa.net.t, sb.net.t) &&
                  same_bits(sa.net.y, sb.net.y));
            CHECK(same_bits(sa.validity.time_outside, sb.validity.time_outside) &&
                  same_bits(sa.validity.speed_min, sb.validity.speed_min) &&
                  same_bits(sa.validity.first_exit, sb.validity.first_exit));
            // The last step's interpolant, asked for after the flight.
            for (double theta : {0.1, 0.5, 0.9}) {
                const double t = sa.t_prev + theta * (sa.t - sa.t_prev);
                CHECK(same_bits(a.state_at(t), b.state_at(t)));
                CHECK(same_bits(a.component_at(t, 2), b.component_at(t, 2)));
            }
            CHECK(a.rhs_evaluations() == b.rhs_evaluations());
        }
    }
}

TEST_CASE("dense output slope: d/dtheta of the DOP853 interpolant against its expanded polynomial") {
    // Coefficients with no structure; the nested form expanded by hand in long double:
    // P = y0 + th (c0 + s (c1 + th (c2 + s (c3 + th (c4 + s (c5 + th c6)))))), s = 1 - th.
    Dop853Dense d;
    d.y0 = State::Constant(0.3);
    const double c[7] = {1.25, -0.75, 2.5, -3.0, 0.625, 4.0, -1.5};
    for (int r = 0; r < 7; ++r) d.coef[r] = State::Constant(c[r]);
    auto p = [&](long double th) {
        const long double s = 1.0L - th;
        long double v = c[6];
        v = c[5] + th * v;
        v = c[4] + s * v;
        v = c[3] + th * v;
        v = c[2] + s * v;
        v = c[1] + th * v;
        v = c[0] + s * v;
        return 0.3L + th * v;
    };
    for (double th : {0.0, 0.1, 0.37, 0.5, 0.81, 1.0}) {
        double slope;
        const double value = d.component_slope(th, 2, slope);
        CHECK(value == d.component(th, 2));  // the same operations, the same bits
        // Central difference of the long-double polynomial (a degree-7 polynomial: step 1e-4
        // leaves a truncation error of order 1e-8 times its third derivative).
        const long double k = 1e-5L;
        const double fd = static_cast<double>((p(th + k) - p(th - k)) / (2.0L * k));
        CHECK_CLOSE(slope, fd, 1e-8 * (1.0 + std::abs(fd)));
    }
}

TEST_CASE("Newton root on a polynomial: closed-form roots, a root at the bracket end, a double root") {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    int evaluations = 0;
    // (x - r)(x + 2)(x^2 + 1) on [0, 1]: one simple root r.
    for (double r : {1e-3, 0.25, 0.5, 0.7071067811865476, 0.999}) {
        auto at = [&](double x, double& slope) {
            ++evaluations;
            const double q = (x + 2.0) * (x * x + 1.0);
            slope = q + (x - r) * ((x * x + 1.0) + (x + 2.0) * 2.0 * x);
            return (x - r) * q;
        };
        double s0, s1;
        const double g0 = at(0.0, s0), g1 = at(1.0, s1);
        evaluations = 0;
        const double x = newton_bracketed(at, 0.0, 0.0, 1.0, g0, g1, 2.0 * eps);
        CHECK(std::abs(x - r) <= 4.0 * eps * r);
        CHECK(evaluations <= 8);
    }
    // A level: x^3 = 0.3 on [0, 2].
    {
        auto at = [](double x, double& slope) {
            slope = 3.0 * x * x;
            return x * x * x;
        };
        const double x = newton_bracketed(at, 0.3, 0.0, 2.0, -0.3, 7.7, 4.0 * eps);
        CHECK_CLOSE(x, std::cbrt(0.3), 4.0 * eps);
    }
    // The root at the upper end of the bracket, its end value rounding-level negative: the
    // search ends there, not by bisection towards it.
    {
        evaluations = 0;
        auto at = [&](double x, double& slope) {
            ++evaluations;
            slope = -1.0 - 2.0 * x;
            return 0.75 - x - x * x;  // root 0.5
        };
        const double x = newton_bracketed(at, 0.0, 0.0, 0.5, 0.75, -1e-17, 2.0 * eps);
        CHECK_CLOSE(x, 0.5, 4.0 * eps);
        CHECK(evaluations <= 8);
    }
    // A double root (a tangency): (x - 0.4)^2 - 1e-12, roots 0.4 +- 1e-6, on [0, 0.4]: linear
    // convergence towards a near-double root still ends at the root to the tolerance.
    {
        auto at = [](double x, double& slope) {
            slope = 2.0 * (x - 0.4);
            return (x - 0.4) * (x - 0.4) - 1e-12;
        };
        const double x = newton_bracketed(at, 0.0, 0.0, 0.4, 0.16 - 1e-12, -1e-12, 2.0 * eps);
        CHECK_CLOSE(x, 0.4 - 1e-6, 1e-15);
    }
}

TEST_CASE("DOP853 event roots on the dense output are roots of the interpolant the stepper keeps") {
    // Drag and Magnus flights: at each event the stepper's own interpolant of the step that holds
    // it, evaluated at the located time, is at the event level to rounding.
    int checked = 0;
    for (double spin : {-3000.0, 0.0, 2500.0}) {
        for (double angle : {2.0, 9.0, 17.0}) {
            Scenario s;
            s.speed = 24.0;
            s.angle = angle;
            s.spin = spin;
            FlightStepper fs(s);
            while (!fs.finished()) {
                const bool had_apex = fs.state().apex.found, had_net = fs.state().net.found;
                fs.step();
                const StepperState& st = fs.state();
                if (!had_apex && st.apex.found && st.apex.t < st.t) {
                    CHECK(st.apex.t >= st.t_prev);
                    CHECK(std::abs(fs.component_at(st.apex.t, 5)) <= 1e-14);
                    ++checked;
                }
                if (!had_net && st.net.found && st.net.t < st.t) {
                    CHECK(st.net.t >= st.t_prev);
                    CHECK(std::abs(fs.component_at(st.net.t, 0) - s.net_x) <= 1e-14);
                    ++checked;
                }
                if (st.status == Status::landed) {
                    // The step ends at the contact; just before it, z - ground = -vz delta to
                    // O(delta^2): a contact time off by dt would show as vz dt.
                    const double delta = 1e-9, t = st.landing.t - delta;
                    CHECK(t > st.t_prev);
                    const double z = fs.component_at(t, 2) - fs.ground_height();
                    CHECK(std::abs(z + st.landing.y[5] * delta) <= 1e-14);
                    ++checked;
                }
            }
        }
    }
    CHECK(checked >= 25);
}

TEST_MAIN()
