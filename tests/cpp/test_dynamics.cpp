// Equations of motion: the 2D reduction (Gander & Hřebíček), Magnus directions, wind.
#include "check.hpp"
#include "spinflight/dynamics.hpp"

using namespace spinflight;

namespace {
constexpr double pi = 3.14159265358979323846;

State state(double vx, double vy, double vz) {
    State y;
    y << 1.0, 0.0, 2.0, vx, vy, vz;
    return y;
}
}  // namespace

TEST_CASE("2D reduction equals the Gander & Hrebicek equations term by term") {
    for (double eta : {1.0, -1.0}) {
        Scenario s;  // paper ball
        s.spin = eta * 2000.0;
        const Dynamics f(s);
        const double vx = 21.0, vz = 4.5, v = std::hypot(vx, vz);
        const double k = s.density * pi * s.diameter * s.diameter / (8 * s.mass);
        const double w = 2000.0 * 2 * pi / 60 * s.diameter / 2;
        const double r = v / w;
        const double cd = 0.508 + std::pow(s.stepanek_k + 4.196 * std::pow(r, 2.5), -0.4);
        const double cl = 1.0 / (2.022 + 0.981 * r);
        const State dy = f(0.0, state(vx, 0.0, vz));
        CHECK_CLOSE(dy[0], vx, 0.0);
        CHECK_CLOSE(dy[2], vz, 0.0);
        CHECK_CLOSE(dy[3], -cd * k * v * vx + eta * cl * k * v * vz, 1e-13);
        CHECK_CLOSE(dy[4], 0.0, 1e-15);
        CHECK_CLOSE(dy[5], -s.gravity - cd * k * v * vz - eta * cl * k * v * vx, 1e-13);
    }
}

// Magnus acceleration alone: full acceleration minus the same ball with C_L = 0.
Vec3 magnus(Scenario s, const State& y) {
    Scenario no_lift = s;
    no_lift.cl_scale = 0.0;
    return Dynamics(s)(0.0, y).tail<3>() - Dynamics(no_lift)(0.0, y).tail<3>();
}

TEST_CASE("Magnus force: topspin down, backspin up, sidespin sideways") {
    Scenario s;
    s.spin = 2500.0;
    const State y = state(20.0, 0.0, 0.0);
    const Vec3 top = magnus(s, y);
    CHECK(top[2] < 0.0);
    CHECK_CLOSE(top[0], 0.0, 1e-14);
    CHECK_CLOSE(top[1], 0.0, 1e-14);
    s.spin = -2500.0;
    const Vec3 back = magnus(s, y);
    CHECK(back[2] > 0.0);
    CHECK_CLOSE(back[2], -top[2], 1e-14);
    // Spin about +z (counter-clockwise seen from above): z x x = +y, a curve to the left.
    s.spin = 2500.0;
    s.spin_axis_z = 1.0;
    const Vec3 side = magnus(s, y);
    CHECK(side[1] > 0.0);
    CHECK_CLOSE(side[2], 0.0, 1e-14);
    CHECK_CLOSE(side.norm(), top.norm(), 1e-12);
    // Spin along the flight direction has no Magnus direction.
    s.spin_axis_z = 0.0;
    s.spin_axis_x = 1.0;
    CHECK_CLOSE(magnus(s, y).norm(), 0.0, 0.0);
}

TEST_CASE("default spin axis follows the launch azimuth") {
    Scenario s;
    s.azimuth = 90.0;  // launched along +y: topspin axis is z x y = -x
    s.spin = 60.0 / (2 * pi);  // 1 rad/s
    const Vec3 w = spin_vector(s);
    CHECK_CLOSE(w[0], -1.0, 1e-15);
    CHECK_CLOSE(w[1], 0.0, 1e-15);
    const Vec3 v = launch_velocity(s);
    CHECK_CLOSE(v[0], 0.0, 1e-14);
    CHECK_CLOSE(v[1], s.speed * std::cos(s.angle * pi / 180), 1e-14);
}

TEST_CASE("wind enters through the air-relative velocity") {
    Scenario s;
    s.wind_x = 5.0;
    s.wind_z = -1.0;
    Scenario still = s;
    still.wind_x = still.wind_z = 0.0;
    // A ball moving with (v + wind) through moving air feels what a ball moving at v in still air does.
    const State moving = state(25.0, 1.0, 3.0);
    const State relative = state(20.0, 1.0, 4.0);
    CHECK((Dynamics(s)(0.0, moving).tail<3>() - Dynamics(still)(0.0, relative).tail<3>()).norm() < 1e-14);
}

TEST_CASE("spin decay: at time t the ball flies as if launched with spin omega0 exp(-lambda t)") {
    Scenario s;
    s.spin = 3000.0;
    s.spin_decay = 0.4;
    const State y = state(22.0, 1.0, 3.0);
    for (double t : {0.0, 0.3, 1.7}) {
        Scenario frozen = s;
        frozen.spin_decay = 0.0;
        frozen.spin = s.spin * std::exp(-s.spin_decay * t);
        const State a = Dynamics(s)(t, y), b = Dynamics(frozen)(0.0, y);
        CHECK((a - b).norm() < 1e-13 * b.norm());
    }
    // Without decay the time does not matter.
    s.spin_decay = 0.0;
    CHECK(Dynamics(s)(5.0, y) == Dynamics(s)(0.0, y));
}

TEST_CASE("vacuum: gravity alone") {
    Scenario s;
    s.density = 0.0;
    const State dy = Dynamics(s)(0.0, state(20.0, 3.0, 1.0));
    CHECK(dy[3] == 0.0 && dy[4] == 0.0 && dy[5] == -s.gravity);
}

TEST_MAIN()
