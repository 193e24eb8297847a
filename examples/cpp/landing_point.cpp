// Where does a 26 m/s, 10 degree, 3200 rpm topspin shot land? The paper's RK4 and the adaptive
// method side by side, straight from the C++ core.
#include <cstdio>

#include "spinflight/flight.hpp"
#include "spinflight/presets.hpp"

int main() {
    spinflight::Scenario s = spinflight::preset("paper");
    s.speed = 26.0;
    s.angle = 10.0;
    s.spin = 3200.0;
    for (auto method : {spinflight::Method::rk4, spinflight::Method::adaptive}) {
        s.method = method;
        const spinflight::FlightResult r = spinflight::simulate(s);
        std::printf("%-8s lands at x = %.9f m after %.9f s (%lld steps); net clearance %.4f m\n",
                    spinflight::to_string(method), r.landing.y[0], r.landing.t,
                    static_cast<long long>(r.steps), r.net_clearance);
        if (r.status != spinflight::Status::landed) return 1;
    }
    return 0;
}
