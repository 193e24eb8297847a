#include "spinflight/flight.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "spinflight/parameters.hpp"
#include "spinflight/root_finding.hpp"

namespace spinflight {

const char* to_string(Status s) {
    switch (s) {
        case Status::in_flight: return "in_flight";
        case Status::landed: return "landed";
        case Status::max_time_reached: return "max_time_reached";
        case Status::step_size_too_small: return "step_size_too_small";
        case Status::invalid_input: return "invalid_input";
        case Status::non_finite: return "non_finite";
    }
    return "unknown";
}

namespace {

bool speed_in(const ValidityRange& r, double v) { return v >= r.speed_min && v <= r.speed_max; }

const Scenario& validated(const Scenario& s) {
    validate(s);
    return s;
}

}  // namespace

FlightStepper::FlightStepper(const Scenario& s, double t_start, std::vector<Plane> planes)
    : scenario_(validated(s)),
      dynamics_(s),
      ground_(contact_offset(s)),
      net_top_(s.net_height + contact_offset(s)),
      planes_(std::move(planes)) {
    for (std::size_t i = 0; i < planes_.size(); ++i) {
        Plane& p = planes_[i];
        const double n = p.normal.norm();
        if (!p.point.allFinite() || !p.normal.allFinite() || n == 0.0) {
            throw InvalidParameter("planes", "plane " + std::to_string(i) +
                                                 " needs a finite point and a finite, nonzero normal");
        }
        p.normal /= n;
    }
    st_.t_start = st_.t_prev = st_.t = t_start;
    st_.y_prev = st_.y = initial_state(s);
    st_.f = dynamics_(0.0, st_.y);
    st_.rhs_evaluations = 1;
    st_.h_next = s.method == Method::rk4 ? s.step : initial_step();
    const ValidityRange range = validity_range(s);
    Validity& v = st_.validity;
    v.bounded = range.bounded;
    v.spin_rpm = std::abs(s.spin);  // the axis is a unit vector: |omega| in rpm, exactly
    v.spin_in_range = !range.bounded || (v.spin_rpm >= range.spin_min && v.spin_rpm <= range.spin_max);
    const double u0 = dynamics_.air_speed(st_.y);
    v.speed_min = v.speed_max = u0;
    if (range.bounded && (!v.spin_in_range || !speed_in(range, u0))) v.first_exit = t_start;
    // A ball resting on the ground and launched downwards or horizontally lands at once.
    if (st_.y[2] <= ground_ && st_.y[5] <= 0.0) {
        st_.status = Status::landed;
        st_.landing = {true, t_start, st_.y};
    }
}

double FlightStepper::initial_step() {
    // Starting-step heuristic of Hairer, Nørsett & Wanner (Solving ODEs I, II.4): an explicit
    // Euler probe estimates the second derivative, and h is chosen so that an error term of the
    // method's order meets the tolerance. Saves the several rejected or tiny steps a fixed guess costs.
    const State& y0 = st_.y;
    const State& f0 = st_.f;
    auto norm = [&](const State& v) {
        double sum = 0.0;
        for (int i = 0; i < 6; ++i) {
            const double r = v[i] / (scenario_.atol + scenario_.rtol * std::abs(y0[i]));
            sum += r * r;
        }
        return std::sqrt(sum / 6.0);
    };
    const double d0 = norm(y0), d1 = norm(f0);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, scenario_.max_time);
    const State f1 = rhs(st_.t + h0, y0 + h0 * f0);
    const double d2 = norm(f1 - f0) / h0;
    const double dmax = std::max(d1, d2);
    const double order = scenario_.method == Method::adaptive ? 8.0 : 5.0;
    const double h1 =
        dmax <= 1e-15 ? std::max(1e-6, 1e-3 * h0) : std::pow(0.01 / dmax, 1.0 / order);
    return std::min({100.0 * h0, h1, scenario_.max_time});
}

bool FlightStepper::try_step(double& t1, State& y1) {
    const double t0 = st_.t;
    if (scenario_.method == Method::rk4) {
        // The grid is anchored at the start time: t_n = t_start + n h, never accumulated.
        const double h = scenario_.step;
        t1 = st_.t_start + static_cast<double>(st_.steps + 1) * h;
        st_.h_last = t1 - t0;
        y1 = rk4_step([this](double t, const State& y) { return rhs(t, y); }, t0, st_.y, st_.h_last);
        return true;
    }
    return try_adaptive(t0, t1, y1);
}

namespace {

// Step-size factor from a scaled error: safety 0.9, bounded growth and shrink (Hairer et al.).
double step_factor(double err, double order, double shrink, double grow) {
    if (err == 0.0) return grow;
    return std::clamp(0.9 * std::pow(err, -1.0 / order), shrink, grow);
}

}  // namespace

bool FlightStepper::try_adaptive(double t0, double& t1, State& y1) {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const bool dop = scenario_.method == Method::adaptive;
    // Step-size bounds of the two codes (Hairer et al.): DOP853 grows at most 6x and shrinks at
    // most 3x per step, Dormand-Prince 5(4) 5x either way.
    const double order = dop ? 8.0 : 5.0, shrink = dop ? 1.0 / 3.0 : 0.2, grow = dop ? 6.0 : 5.0;
    auto f = [this](double t, const State& y) { return rhs(t, y); };
    // Never step past the time limit, so a flight that does not land stops at max_time.
    double h = std::min(st_.h_next, st_.t_start + scenario_.max_time - t0);
    bool rejected = false;
    for (;;) {
        if (h < 64.0 * eps * std::max(1.0, std::abs(t0))) {
            st_.status = Status::step_size_too_small;
            return false;
        }
        Dop853Step d8;
        DormandPrinceStep d5;
        double error;
        if (dop) {
            d8 = dop853_step(f, t0, st_.y, st_.f, h, scenario_.rtol, scenario_.atol);
            error = d8.error;
        } else {
            d5 = dormand_prince_step(f, t0, st_.y, st_.f, h, scenario_.rtol, scenario_.atol);
            error = d5.error;
        }
        if (error > 1.0) {
            h *= step_factor(error, order, shrink, 1.0);
            rejected = true;
            continue;
        }
        st_.h_next = h * (rejected ? std::min(1.0, step_factor(error, order, shrink, grow))
                                   : step_factor(error, order, shrink, grow));
        st_.h_last = h;
        t1 = t0 + h;
        if (dop) {
            y1 = d8.y1;
            st_.f = d8.f1;
            dop853_ = d8;
            dop853_valid_ = true;
            dense853_valid_ = false;
        } else {
            y1 = d5.y1;
            st_.f = d5.f1;
            st_.dense = d5;
        }
        return true;
    }
}

void FlightStepper::ensure_dense853() const {
    if (dense853_valid_) return;
    if (!dop853_valid_) {
        // After restore(): redo the last step from its start; the arithmetic is the same, so the
        // stages are bit for bit those of the original step.
        auto f = [this](double t, const State& y) { return f_at(t, y); };
        dop853_ = dop853_step(f, st_.t_prev, st_.y_prev, f_at(st_.t_prev, st_.y_prev), st_.h_last,
                              scenario_.rtol, scenario_.atol);
        dop853_valid_ = true;
    }
    dense853_ = dop853_dense([this](double t, const State& y) { return f_at(t, y); }, st_.t_prev,
                             st_.y_prev, st_.h_last, dop853_);
    dense853_valid_ = true;
}

State FlightStepper::state_at(double t) const {
    if (t <= st_.t_prev) return st_.y_prev;
    if (t >= st_.t) return st_.y;
    if (scenario_.method == Method::rk4)
        return rk4_step([this](double s, const State& y) { return f_at(s, y); }, st_.t_prev,
                        st_.y_prev, t - st_.t_prev);
    const double theta = (t - st_.t_prev) / st_.h_last;
    if (scenario_.method == Method::dopri5) return st_.dense.at(theta);
    ensure_dense853();
    return dense853_.at(theta);
}

void FlightStepper::step() {
    if (finished()) return;
    if (st_.t - st_.t_start >= scenario_.max_time) {
        st_.status = Status::max_time_reached;
        return;
    }
    double t1;
    State y1;
    const State f0 = st_.f;  // f at the start of the step (adaptive methods keep it current)
    if (!try_step(t1, y1)) return;
    if (!y1.allFinite()) {
        st_.status = Status::non_finite;
        return;
    }
    st_.t_prev = st_.t;
    st_.y_prev = st_.y;
    st_.t = t1;
    st_.y = y1;
    ++st_.steps;
    locate_events(t1, y1);
    update_validity(st_.t_prev, st_.y_prev, f0, st_.t, st_.y);
}

void FlightStepper::locate_events(double t1, const State& y1) {
    const double t0 = st_.t_prev;
    const State& y0 = st_.y_prev;
    // Root of one state component minus a level, inside [t0, t1].
    auto locate = [&](int component, double level, double g0, double g1) {
        auto g = [&](double t) { return state_at(t)[component] - level; };
        return brent_root(g, t0, t1, g0, g1);
    };
    double t_end = t1;
    const double g0 = y0[2] - ground_, g1 = y1[2] - ground_;
    const double net_x = scenario_.net_x;
    const bool any_event = (g0 >= 0.0 && g1 <= 0.0) || (y0[5] > 0.0 && y1[5] <= 0.0) ||
                           (y0[0] < net_x && y1[0] >= net_x);
    if (any_event) prepare_dense();
    if ((g0 >= 0.0 && g1 < 0.0) || (g0 > 0.0 && g1 == 0.0)) {
        t_end = locate(2, ground_, g0, g1);
        State yl = state_at(t_end);
        yl[2] = ground_;  // the root is exact to rounding; state the contact height exactly
        st_.landing = {true, t_end, yl};
        st_.status = Status::landed;
    }
    if (!st_.apex.found && y0[5] > 0.0 && y1[5] <= 0.0) {
        const double ta = locate(5, 0.0, y0[5], y1[5]);
        if (ta <= t_end) st_.apex = {true, ta, state_at(ta)};
    }
    if (!st_.net.found && y0[0] < net_x && y1[0] >= net_x) {
        const double tn = locate(0, net_x, y0[0] - net_x, y1[0] - net_x);
        if (tn <= t_end) st_.net = {true, tn, state_at(tn)};
    }
    for (std::size_t i = 0; i < planes_.size(); ++i) {
        const Plane& p = planes_[i];
        auto g = [&](double t) { return p.normal.dot(state_at(t).head<3>() - p.point); };
        const double p0 = p.normal.dot(y0.head<3>() - p.point);
        const double p1 = p.normal.dot(y1.head<3>() - p.point);
        if ((p0 < 0.0) == (p1 < 0.0)) continue;
        prepare_dense();
        const double tc = brent_root(g, t0, t1, p0, p1);
        if (tc <= t_end) crossings_.push_back({i, tc, state_at(tc), p0 < 0.0 ? 1 : -1});
    }
    if (crossings_.size() > 1)  // several planes crossed in one step: keep time order
        std::stable_sort(crossings_.begin(), crossings_.end(),
                         [](const PlaneCrossing& a, const PlaneCrossing& b) { return a.t < b.t; });
    if (st_.status == Status::landed) {
        st_.t = t_end;
        st_.y = st_.landing.y;
    }
}

void FlightStepper::update_validity(double t0, const State& y0, const State& f0, double t1,
                                    const State& y1) {
    Validity& v = st_.validity;
    auto air_speed_at = [this](double t) { return dynamics_.air_speed(state_at(t)); };
    const double u0 = dynamics_.air_speed(y0), u1 = dynamics_.air_speed(y1);
    v.speed_min = std::min(v.speed_min, u1);
    v.speed_max = std::max(v.speed_max, u1);
    if (!v.bounded) return;
    const bool adaptive = scenario_.method != Method::rk4;
    if (adaptive) {
        // Long adaptive steps can hide the slowest (or fastest) point of the flight between their
        // ends. d|u|/dt has the sign of u.a; where it changes sign inside the step, the extremum
        // is found on the dense output by golden-section search (no further RHS evaluations).
        const Vec3 w = dynamics_.wind();
        // f(y1) is the FSAL stage of the step, except where a ground contact cut the step short.
        const State f1 = st_.status == Status::landed ? f_at(t1, y1) : st_.f;
        const double p0 = (y0.tail<3>() - w).dot(f0.tail<3>());
        const double p1 = (y1.tail<3>() - w).dot(f1.tail<3>());
        if ((p0 < 0.0) != (p1 < 0.0)) {
            prepare_dense();
            const double sign = p0 < 0.0 ? 1.0 : -1.0;  // +1: a minimum, -1: a maximum
            const double te = golden_section_minimum(
                [&](double t) { return sign * air_speed_at(t); }, t0, t1);
            const double ue = air_speed_at(te);
            v.speed_min = std::min(v.speed_min, ue);
            v.speed_max = std::max(v.speed_max, ue);
        }
    }
    // Inside the fitted range means spin and speed both inside. Each changes at most once in a
    // step; where one does, its crossing is located (spin in closed form, speed on the dense
    // output), and the time inside is the overlap of the two "inside" intervals.
    const ValidityRange range = validity_range(scenario_);
    const bool spin0 = spin_in_range_at(t0), spin1 = spin_in_range_at(t1);
    const bool speed0 = speed_in(range, u0), speed1 = speed_in(range, u1);
    v.spin_in_range = v.spin_in_range && spin1;
    auto inside = [&](bool ok0, bool ok1, double tc, double& lo, double& hi) {
        if (ok0 && ok1) return;
        if (!ok0 && !ok1) lo = hi;  // empty
        else if (ok0) hi = std::min(hi, tc);
        else lo = std::max(lo, tc);
    };
    double lo = t0, hi = t1;
    if (spin0 != spin1) {
        const double s0 = v.spin_rpm * dynamics_.spin_factor(t0 - st_.t_start);
        const double bound = spin0 ? range.spin_min : range.spin_max;  // decay only lowers the spin
        const double tc = t0 + std::log(s0 / bound) / scenario_.spin_decay;
        inside(spin0, spin1, std::clamp(tc, t0, t1), lo, hi);
    } else {
        inside(spin0, spin1, t0, lo, hi);
    }
    if (speed0 != speed1) {
        const double u_out = speed0 ? u1 : u0;
        const double bound = u_out > range.speed_max ? range.speed_max : range.speed_min;
        if (adaptive) prepare_dense();
        const double tc = brent_root([&](double t) { return air_speed_at(t) - bound; }, t0, t1,
                                     u0 - bound, u1 - bound);
        inside(speed0, speed1, tc, lo, hi);
    } else {
        inside(speed0, speed1, t0, lo, hi);
    }
    const double time_inside = std::max(0.0, hi - lo);
    v.time_outside += (t1 - t0) - time_inside;
    const bool in0 = spin0 && speed0;
    if (in0 && (time_inside < t1 - t0) && std::isnan(v.first_exit)) v.first_exit = hi;
    if (!in0 && std::isnan(v.first_exit)) v.first_exit = t0;
}

bool FlightStepper::spin_in_range_at(double t) const {
    const ValidityRange range = validity_range(scenario_);
    if (!range.bounded) return true;
    const double rpm = st_.validity.spin_rpm * dynamics_.spin_factor(t - st_.t_start);
    return rpm >= range.spin_min && rpm <= range.spin_max;
}

void FlightStepper::prepare_dense() {
    if (scenario_.method == Method::adaptive && !dense853_valid_) {
        ensure_dense853();  // three more stages, only in steps that need the interpolant
        st_.rhs_evaluations += 3;
    }
}

void FlightStepper::advance_to(double t) {
    while (!finished() && st_.t < t) step();
}

void FlightStepper::run() {
    while (!finished()) step();
}

void sample_states(FlightStepper& stepper, const double* times, std::size_t count, double* out) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < count; ++k) {
        if (!std::isfinite(times[k]) || (k > 0 && times[k] < times[k - 1])) {
            throw InvalidParameter("sample_times", "sample_times must be finite and non-decreasing (entry " +
                                                       std::to_string(k) + " is " +
                                                       std::to_string(times[k]) + ")");
        }
    }
    const double t_start = stepper.state().t_start;
    for (std::size_t k = 0; k < count; ++k) {
        const double t = times[k];
        double* o = out + 6 * k;
        stepper.advance_to(t);
        const StepperState& st = stepper.state();
        const bool after_contact = st.status == Status::landed && t > st.landing.t;
        if (t < t_start || t > st.t || after_contact) {
            for (int i = 0; i < 6; ++i) o[i] = nan;
            continue;
        }
        const State y = stepper.state_at(t);
        for (int i = 0; i < 6; ++i) o[i] = y[i];
    }
}

std::string describe_end(const Scenario& s, const StepperState& st) {
    std::ostringstream out;
    out.precision(6);
    switch (st.status) {
        case Status::landed:
            out << "landed at t = " << st.landing.t << " s, x = " << st.landing.y[0] << " m";
            break;
        case Status::max_time_reached:
            out << "the ball did not land within max_time = " << s.max_time << " s (at t = " << st.t
                << " s it was at z = " << st.y[2] << " m with vz = " << st.y[5]
                << " m/s); raise max_time or check gravity and launch";
            break;
        case Status::step_size_too_small:
            out << "the adaptive method could not meet rtol = " << s.rtol << ", atol = " << s.atol
                << " at t = " << st.t << " s; loosen the tolerances or use method rk4";
            break;
        case Status::non_finite:
            out << "the state became non-finite after t = " << st.t
                << " s: the inputs are far outside any physical range (launch speed "
                << s.speed << " m/s, spin " << s.spin << " rpm)";
            break;
        case Status::in_flight: out << "in flight at t = " << st.t << " s"; break;
        case Status::invalid_input: out << "invalid input"; break;
    }
    return out.str();
}

FlightResult simulate(const Scenario& s, double output_step, const std::vector<Plane>& planes) {
    FlightStepper stepper(s, 0.0, planes);
    FlightResult r;
    auto record = [&](double t, const State& y) {
        r.t.push_back(t);
        r.y.push_back(y);
        r.coefficients.push_back(stepper.dynamics().coefficients_at(t - stepper.state().t_start, y));
    };
    const double t0 = stepper.state().t;
    record(t0, stepper.state().y);
    std::int64_t next_sample = 1;
    if (output_step > 0.0) {
        const std::size_t expected = static_cast<std::size_t>(std::min(s.max_time / output_step, 1e7));
        r.t.reserve(expected + 2);
        r.y.reserve(expected + 2);
        r.coefficients.reserve(expected + 2);
    }
    while (!stepper.finished()) {
        stepper.step();
        const StepperState& st = stepper.state();
        if (st.steps == 0) break;
        if (output_step > 0.0) {
            for (;;) {
                const double ts = t0 + static_cast<double>(next_sample) * output_step;
                if (ts >= st.t) break;  // the end of the step is recorded below or next time
                record(ts, stepper.state_at(ts));
                ++next_sample;
            }
            const double ts = t0 + static_cast<double>(next_sample) * output_step;
            if (ts == st.t) ++next_sample;
            if (ts == st.t || stepper.finished()) record(st.t, st.y);
        } else {
            record(st.t, st.y);
        }
    }
    const StepperState& st = stepper.state();
    r.status = st.status;
    r.message = describe_end(s, st);
    r.steps = st.steps;
    r.rhs_evaluations = st.rhs_evaluations;
    r.landing = st.landing;
    r.apex = st.apex;
    r.net = st.net;
    if (st.net.found) r.net_clearance = st.net.y[2] - stepper.net_top();
    r.validity = st.validity;
    r.crossings = stepper.crossings();
    return r;
}

}  // namespace spinflight
