// Parameter table, presets and validation messages.
#include "check.hpp"
#include "spinflight/parameters.hpp"
#include "spinflight/presets.hpp"

using namespace spinflight;

namespace {
std::string message_of(void (*f)()) {
    try {
        f();
    } catch (const InvalidParameter& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST_CASE("out-of-range values name the parameter, the value and the range") {
    const std::string m = message_of([] {
        Scenario s;
        set_parameter(s, "mass", -1.0);
    });
    CHECK(m.find("mass") != std::string::npos);
    CHECK(m.find("-1") != std::string::npos);
    CHECK(m.find("> 0") != std::string::npos);
    CHECK(!message_of([] {
               Scenario s;
               set_parameter(s, "diameter", std::nan(""));
           }).empty());
    CHECK(!message_of([] {
               Scenario s;
               set_parameter(s, "step", 0.0);
           }).empty());
    CHECK(!message_of([] {
               Scenario s;
               set_parameter(s, "density", -0.1);
           }).empty());
    CHECK(message_of([] {
              Scenario s;
              set_parameter(s, "density", 0.0);  // a vacuum is valid
          }).empty());
    CHECK(message_of([] {
              Scenario s;
              set_parameter(s, "nonsense", 1.0);
          }).find("unknown parameter") != std::string::npos);
}

TEST_CASE("presets") {
    const Scenario p = preset("paper");
    CHECK(p.mass == 0.0567 && p.diameter == 0.063 && p.density == 1.225);
    CHECK(p.stepanek_k == 22.503 && p.height == 1.0 && p.contact == Contact::surface);
    const Scenario g = preset("gander-hrebicek");
    CHECK(g.mass == 0.05 && g.density == 1.29 && g.contact == Contact::center);
    CHECK_CLOSE(g.spin * 2 * 3.14159265358979323846 / 60 * g.diameter / 2, 20.0, 1e-12);
    CHECK(message_of([] { preset("moon"); }).find("moon") != std::string::npos);
}

TEST_CASE("launch below the contact height is rejected") {
    Scenario s;
    s.height = 0.01;
    CHECK_THROWS(validate(s));
    s.contact = Contact::center;
    validate(s);
}

TEST_CASE("choices") {
    Scenario s;
    set_choice(s, "method", "rk4");
    CHECK(s.method == Method::rk4);
    CHECK(message_of([] {
              Scenario t;
              set_choice(t, "aero", "magic");
          }).find("stepanek") != std::string::npos);
}

TEST_MAIN()
