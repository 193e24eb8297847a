// Štěpánek coefficient fits at spot points worked out by hand from the formula.
#include "check.hpp"
#include "spinflight/aerodynamics.hpp"

using namespace spinflight;

TEST_CASE("stepanek at v = 20 m/s, w = 10 m/s") {
    // r = v/w = 2, r^(5/2) = 5.656854, q = 22.503 + 4.196 * 5.656854 = 46.23916,
    // q^(-2/5) = exp(-0.4 ln 46.23916) = 0.2157725, C_D = 0.7237725; C_L = 1/(2.022 + 1.962).
    const Coefficients c = stepanek(20.0, 10.0, 22.503);
    CHECK_CLOSE(c.drag, 0.7237724655013311, 1e-15);
    CHECK_CLOSE(c.lift, 1.0 / 3.984, 1e-15);
}

TEST_CASE("stepanek at the top of the fitted speed range") {
    const Coefficients c = stepanek(28.0, 10.5558, 22.503);
    CHECK_CLOSE(c.drag, 0.6901837099187609, 1e-15);
    CHECK_CLOSE(c.lift, 0.21625496358181848, 1e-15);
}

TEST_CASE("stepanek with the alternative K = 22.053") {
    const Coefficients c = stepanek(13.6, 3.3, 22.053);
    CHECK_CLOSE(c.drag, 0.6371799324730455, 1e-15);
    CHECK_CLOSE(c.lift, 0.1648829331174866, 1e-15);
}

TEST_CASE("stepanek limits without spin") {
    const Coefficients c = stepanek(25.0, 0.0, 22.503);
    CHECK(c.drag == 0.508);
    CHECK(c.lift == 0.0);
    // Fast spin: v/w -> 0 gives C_D -> 0.508 + K^(-2/5) and C_L -> 1/2.022.
    const Coefficients f = stepanek(1e-9, 1e3, 22.503);
    CHECK_CLOSE(f.drag, 0.508 + std::pow(22.503, -0.4), 1e-12);
    CHECK_CLOSE(f.lift, 1.0 / 2.022, 1e-11);
}

TEST_CASE("scenario coefficients: constant model and Stepanek scale factors") {
    Scenario s;
    s.aero = AeroModel::constant;
    s.cd = 0.45;
    s.cl = -0.1;
    const Coefficients c = coefficients(s, 20.0, 10.0);
    CHECK(c.drag == 0.45 && c.lift == -0.1);
    CHECK(!validity_range(s).bounded);
    s.aero = AeroModel::stepanek;
    s.cd_scale = 1.1;
    s.cl_scale = 0.9;
    const Coefficients d = coefficients(s, 20.0, 10.0);
    CHECK_CLOSE(d.drag, 1.1 * 0.7237724655013311, 1e-15);
    CHECK_CLOSE(d.lift, 0.9 / 3.984, 1e-15);
    const ValidityRange r = validity_range(s);
    CHECK(r.bounded && r.speed_min == 13.6 && r.speed_max == 28.0);
    CHECK(r.spin_min == 800.0 && r.spin_max == 3250.0);
}

TEST_MAIN()
