#include "spinflight/flight.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "spinflight/events.hpp"
#include "spinflight/lanes.hpp"
#include "spinflight/parameters.hpp"
#include "spinflight/root_finding.hpp"
#include "spinflight/work_bounds.hpp"

namespace spinflight {

const char* to_string(Status s) {
    switch (s) {
        case Status::in_flight: return "in_flight";
        case Status::landed: return "landed";
        case Status::max_time_reached: return "max_time_reached";
        case Status::step_size_too_small: return "step_size_too_small";
        case Status::invalid_input: return "invalid_input";
        case Status::non_finite: return "non_finite";
        case Status::step_limit: return "step_limit";
        case Status::unstable: return "unstable";
    }
    return "unknown";
}

namespace {

bool speed_in(const ValidityRange& r, double v) { return v >= r.speed_min && v <= r.speed_max; }

const Scenario& validated(const Scenario& s, bool validate_all) {
    if (validate_all) validate(s);
    check_work(s);  // bounded work: RK4's step against the flight's time scale and stability
    return s;
}

}  // namespace

FlightStepper::FlightStepper(const Scenario& s, double t_start, std::vector<Plane> planes)
    : FlightStepper(s, t_start, std::move(planes), true) {}

FlightStepper::FlightStepper(Prevalidated, const Scenario& s) : FlightStepper(s, 0.0, {}, false) {}

FlightStepper::FlightStepper(const Scenario& s, double t_start, std::vector<Plane> planes,
                             bool validate_all)
    : scenario_(validated(s, validate_all)),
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
    if (!std::isfinite(t_start))
        throw InvalidParameter("t_start", "t_start = " + std::to_string(t_start) +
                                              " s is not allowed: the start time must be finite");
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
    if (tracks_s()) v.s_min = v.s_max = spin_parameter_at(t_start, u0);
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
        // The last step stops at the time limit, like the adaptive methods' last step.
        t1 = rk4_step_end();
        st_.h_last = t1 - t0;
        auto f = [this](double t, const State& y) { return rhs(t, y); };
        y1 = rk4_step(f, t0, st_.y, st_.h_last, st_.f);
        // f at the new point: the first stage of the next step, and the slope of the event
        // functions at the end of this one (the apex's g' is the vertical acceleration).
        st_.f = rhs(t1, y1);
        return true;
    }
    return try_adaptive(t0, t1, y1);
}

namespace {

// Step-size factor from a scaled error: safety 0.9, bounded growth and shrink (Hairer et al.).
// `power` is err^(-1/order) (for DOP853 as FlightStepper::dop853_error_power gives it).
double step_factor(double err, double order, double shrink, double grow, double power) {
    if (err == 0.0) return grow;
    // Where 0.9 err^(-1/order) lies above the growth bound by far more than the power's rounding,
    // the clamp gives the bound without the power (the bound is met at err = (0.9/grow)^order:
    // 2.56e-7 for DOP853, 1.89e-4 for Dormand-Prince 5(4); a first step is often that small).
    if (order == 8.0 && grow == 6.0 && err < 2.5e-7) return grow;
    if (order == 5.0 && grow == 5.0 && err < 1.8e-4) return grow;
    return std::clamp(0.9 * power, shrink, grow);
}

}  // namespace

FlightStepper::Trial FlightStepper::start_trial() const {
    // Never step past the time limit, so a flight that does not land stops at max_time; a step
    // that reaches it ends exactly on it (t0 + (limit - t0) may round below the limit).
    Trial trial;
    trial.t0 = st_.t;
    const double limit = time_limit();
    trial.to_limit = st_.h_next >= limit - trial.t0;
    trial.h = trial.to_limit ? limit - trial.t0 : st_.h_next;
    return trial;
}

bool FlightStepper::trial_size_ok(const Trial& trial) {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    if (trial.h < 64.0 * eps * std::max(1.0, std::abs(trial.t0))) {
        st_.status = Status::step_size_too_small;
        return false;
    }
    return true;
}

bool FlightStepper::settle_trial(Trial& trial, double error, double& t1) {
    const bool dop = scenario_.method == Method::adaptive;
    // The power only where step_factor's shortcuts below the growth bound do not decide.
    double power = 0.0;
    if (!(error < (dop ? 2.5e-7 : 1.8e-4))) power = dop ? dop853_error_power(error) : std::pow(error, -0.2);
    return settle_trial(trial, error, power, t1);
}

bool FlightStepper::settle_trial(Trial& trial, double error, double power, double& t1) {
    const bool dop = scenario_.method == Method::adaptive;
    // Step-size bounds of the two codes (Hairer et al.): DOP853 grows at most 6x and shrinks at
    // most 3x per step, Dormand-Prince 5(4) 5x either way.
    const double order = dop ? 8.0 : 5.0, shrink = dop ? 1.0 / 3.0 : 0.2, grow = dop ? 6.0 : 5.0;
    const double h = trial.h;
    if (error > 1.0) {
        trial.h = h * step_factor(error, order, shrink, 1.0, power);
        trial.rejected = true;
        return false;
    }
    st_.h_next = h * (trial.rejected ? std::min(1.0, step_factor(error, order, shrink, grow, power))
                                     : step_factor(error, order, shrink, grow, power));
    st_.h_last = h;
    t1 = (trial.to_limit && !trial.rejected) ? time_limit() : trial.t0 + h;
    return true;
}

bool FlightStepper::try_adaptive(double t0, double& t1, State& y1) {
    const bool dop = scenario_.method == Method::adaptive;
    auto f = [this](double t, const State& y) { return rhs(t, y); };
    Trial trial = start_trial();
    for (;;) {
        if (!trial_size_ok(trial)) return false;
        Dop853Step d8;
        DormandPrinceStep d5;
        double error;
        if (dop) {
            d8 = dop853_step(f, t0, st_.y, st_.f, trial.h, scenario_.rtol, scenario_.atol);
            error = d8.error;
        } else {
            d5 = dormand_prince_step(f, t0, st_.y, st_.f, trial.h, scenario_.rtol, scenario_.atol);
            error = d5.error;
        }
        if (!settle_trial(trial, error, t1)) continue;
        if (dop) {
            y1 = d8.y1;
            st_.f = d8.f1;
            dop853_ = d8;
            dop853_valid_ = true;
            dense853_valid_ = stages_dropped_ = false;
        } else {
            y1 = d5.y1;
            st_.f = d5.f1;
            st_.dense = d5;
        }
        return true;
    }
}

double FlightStepper::rk4_step_end() const {
    // The grid is anchored at the start time: t_n = t_start + n h, never accumulated.
    return std::min(st_.t_start + static_cast<double>(st_.steps + 1) * scenario_.step, time_limit());
}

void FlightStepper::ensure_dense853() const {
    if (dense853_valid_) {
        if (dense853_uncounted_) interpolant_evaluations_ += 3;  // made by the caller of accept_step
        dense853_uncounted_ = false;
        return;
    }
    if (!dop853_valid_) {
        // After restore(), or a step accepted without its stages: redo the last step from its
        // start; the arithmetic is the same, so the stages are bit for bit those of the original
        // step. Stages the step had already paid for are not counted again.
        const std::int64_t before = interpolant_evaluations_;
        auto f = [this](double t, const State& y) { return f_at(t, y); };
        dop853_ = dop853_step(f, st_.t_prev, st_.y_prev, f_at(st_.t_prev, st_.y_prev), st_.h_last,
                              scenario_.rtol, scenario_.atol);
        if (stages_dropped_) interpolant_evaluations_ = before;
        stages_dropped_ = false;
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

double FlightStepper::component_at(double t, int i) const {
    if (t <= st_.t_prev) return st_.y_prev[i];
    if (t >= st_.t) return st_.y[i];
    if (scenario_.method == Method::rk4) return state_at(t)[i];
    const double theta = (t - st_.t_prev) / st_.h_last;
    if (scenario_.method == Method::dopri5) return st_.dense.component(theta, i);
    ensure_dense853();
    return dense853_.component(theta, i);
}

bool FlightStepper::step_due() {
    if (finished()) return false;
    if (st_.t >= time_limit()) {
        st_.status = Status::max_time_reached;
        return false;
    }
    if (st_.steps >= max_steps) {
        st_.status = Status::step_limit;
        return false;
    }
    return true;
}

void FlightStepper::step() {
    if (cancel_ && !finished()) cancel_->check();
    if (!step_due()) return;
    double t1;
    State y1;
    const State f0 = st_.f;  // f at the start of the step (adaptive methods keep it current)
    if (!try_step(t1, y1)) return;
    finish_step(t1, y1, f0);
}

void FlightStepper::accept_step(double t1, const State& y1, const State& f1, double h,
                                std::int64_t rhs_evaluations, const Dop853Step* dop853,
                                const DormandPrinceStep* dopri5, const Dop853Dense* dense853) {
    const State f0 = st_.f;
    st_.rhs_evaluations += rhs_evaluations;
    st_.h_last = h;
    st_.f = f1;
    dense853_uncounted_ = stages_dropped_ = false;
    if (dop853 != nullptr) {
        if (dop853 != &dop853_) dop853_ = *dop853;
        dop853_valid_ = true;
        dense853_valid_ = false;
    } else if (dopri5 != nullptr) {
        st_.dense = *dopri5;
    } else if (scenario_.method == Method::adaptive) {
        dop853_valid_ = dense853_valid_ = false;
        stages_dropped_ = true;
    }
    if (dense853 != nullptr) {
        if (dense853 != &dense853_) dense853_ = *dense853;
        dense853_valid_ = dense853_uncounted_ = true;
    }
    finish_step(t1, y1, f0);
}

void FlightStepper::accept_quiet_step(double t1, const State& y1, const State& f1, double h,
                                      std::int64_t rhs_evaluations, const DormandPrinceStep* dopri5,
                                      double air_speed1, bool inside1) {
    // accept_step and finish_step where locate_events finds nothing and update_validity takes
    // its common short path (the caller has shown both).
    st_.rhs_evaluations += rhs_evaluations;
    st_.h_last = h;
    st_.f = f1;
    dense853_uncounted_ = stages_dropped_ = false;
    if (dopri5 != nullptr) {
        st_.dense = *dopri5;
    } else if (scenario_.method == Method::adaptive) {
        dop853_valid_ = dense853_valid_ = false;
        stages_dropped_ = true;
    }
    const double t0 = st_.t;
    st_.t_prev = t0;
    st_.y_prev = st_.y;
    st_.t = t1;
    st_.y = y1;
    ++st_.steps;
    Validity& v = st_.validity;
    v.speed_min = std::min(v.speed_min, air_speed1);
    v.speed_max = std::max(v.speed_max, air_speed1);
    if (!v.bounded) return;
    const bool any_inside = inside1 && t1 > t0;
    v.time_outside += (t1 - t0) - (any_inside ? 0.0 + (t1 - t0) : 0.0);
    if (std::isnan(v.first_exit) && !any_inside) v.first_exit = t0;
}

void FlightStepper::finish_step(double t1, const State& y1, const State& f0) {
    if (!y1.allFinite()) {
        st_.status = Status::non_finite;
        quiet_events_ = 0;
        return;
    }
    st_.t_prev = st_.t;
    st_.y_prev = st_.y;
    st_.t = t1;
    st_.y = y1;
    ++st_.steps;
    locate_events(t1, y1, f0);
    update_validity(st_.t_prev, st_.y_prev, f0, st_.t, st_.y);
    if (st_.steps == 1 && st_.status == Status::landed && scenario_.method == Method::rk4) {
        // A forward launch that lands behind its launch point within RK4's first step has been
        // thrown back by a step too large for its drag: no physical flight does that in a step.
        const Vec3 v0 = launch_velocity(scenario_);
        const Vec3 moved = st_.landing.y.head<3>() - st_.y_prev.head<3>();
        const double forward = v0[0] * moved[0] + v0[1] * moved[1];
        if (v0.head<2>().norm() > 0.0 && forward < 0.0) st_.status = Status::unstable;
    }
}

void FlightStepper::locate_events(double t1, const State& y1, const State& f0) {
    const double t0 = st_.t_prev;
    const State& y0 = st_.y_prev;
    const State& f1 = st_.f;  // f(t1, y1): every method keeps f at the end of the step
    // The step's interpolant (RK4 partial steps, or the dense output, built on first use).
    auto at = [&](double t) {
        prepare_dense();
        return state_at(t);
    };
    // Crossings of zero by the event function g (derivative dg) inside the step, first one first.
    const unsigned quiet = quiet_events_;  // events the caller's screen has ruled out
    quiet_events_ = 0;
    EventRoot roots[3];
    auto find = [&](Crossing rule, const EventEnds& e, const auto& g, const auto& dg) {
        if (!may_hold_event(rule, e)) return 0;
        return crossings_in(monotone_pieces(e, g, dg), rule, g, roots);
    };
    // The same for g = component i - level: on DOP853's dense output by Newton's method on the
    // polynomial (dense_root), with the other methods by Brent's method on g.
    const bool polynomial = scenario_.method == Method::adaptive;
    auto find_component = [&](Crossing rule, const EventEnds& e, int i, double level, const auto& g,
                              const auto& dg) {
        if (!polynomial) return find(rule, e, g, dg);
        if (!may_hold_event(rule, e)) return 0;
        auto root = [&](double a, double b, double ga, double gb) { return dense_root(i, level, a, b, ga, gb); };
        return crossings_in_with(monotone_pieces(e, g, dg), rule, root, roots);
    };

    // Ground contact: g = z - contact height, g' = vz. The first contact ends the flight, even one
    // where the ball only grazes the ground between the ends of the step.
    double t_end = t1;
    if (!(quiet & quiet_ground)) {
        const EventEnds e{t0, t1, y0[2] - ground_, y1[2] - ground_, y0[5], y1[5]};
        auto g = [&](double t) { return component_at(t, 2) - ground_; };
        auto dg = [&](double t) { return component_at(t, 5); };
        if (find_component(Crossing::falling, e, 2, ground_, g, dg) > 0) {
            t_end = roots[0].t;
            State yl = at(t_end);
            yl[2] = ground_;  // the root is exact to rounding; state the contact height exactly
            st_.landing = {true, t_end, yl};
            st_.status = Status::landed;
        }
    }
    // Apex: g = vz falling through zero, g' = az.
    if (!st_.apex.found && !(quiet & quiet_apex)) {
        const EventEnds e{t0, t1, y0[5], y1[5], f0[5], f1[5]};
        auto g = [&](double t) { return component_at(t, 5); };
        auto dg = [&](double t) { return f_at(t, at(t))[5]; };
        const int n = find_component(Crossing::falling, e, 5, 0.0, g, dg);
        for (int k = 0; k < n; ++k) {
            // vz from + to -: a launch with vz = 0 that only falls from there never rose.
            if (roots[k].t == t0 && e.g0 <= 0.0) continue;
            if (roots[k].t <= t_end) st_.apex = {true, roots[k].t, at(roots[k].t)};
            break;
        }
    }
    // The net plane x = net_x, crossed downrange: g = x - net_x, g' = vx.
    const double net_x = scenario_.net_x;
    if (!st_.net.found && !(quiet & quiet_net)) {
        const EventEnds e{t0, t1, y0[0] - net_x, y1[0] - net_x, y0[3], y1[3]};
        auto g = [&](double t) { return component_at(t, 0) - net_x; };
        auto dg = [&](double t) { return component_at(t, 3); };
        if (find_component(Crossing::rising, e, 0, net_x, g, dg) > 0 && roots[0].t <= t_end)
            st_.net = {true, roots[0].t, at(roots[0].t)};
    }
    // User planes: every passage, either way; g = n . (r - p), g' = n . v.
    const std::size_t first_new = crossings_.size();
    for (std::size_t i = 0; i < planes_.size(); ++i) {
        const Plane& p = planes_[i];
        const EventEnds e{t0, t1, p.normal.dot(y0.head<3>() - p.point),
                          p.normal.dot(y1.head<3>() - p.point), p.normal.dot(y0.tail<3>()),
                          p.normal.dot(y1.tail<3>())};
        auto g = [&](double t) { return p.normal.dot(at(t).head<3>() - p.point); };
        auto dg = [&](double t) { return p.normal.dot(at(t).tail<3>()); };
        const int n = find(Crossing::either, e, g, dg);
        for (int k = 0; k < n && roots[k].t <= t_end; ++k)
            crossings_.push_back({i, roots[k].t, at(roots[k].t), roots[k].direction});
    }
    if (crossings_.size() > first_new + 1)  // several crossings in this step: time order
        std::stable_sort(crossings_.begin() + static_cast<std::ptrdiff_t>(first_new), crossings_.end(),
                         [](const PlaneCrossing& a, const PlaneCrossing& b) { return a.t < b.t; });
    if (st_.status == Status::landed) {
        st_.t = t_end;
        st_.y = st_.landing.y;
    }
}

double FlightStepper::dense_root(int i, double level, double a, double b, double ga, double gb) const {
    // As brent_root: an end where g is zero is the root.
    if (ga == 0.0) return a;
    if (gb == 0.0) return b;
    ensure_dense853();
    const double t0 = st_.t_prev, h = st_.h_last;
    // Brent's tolerance, 2 eps |t|, in units of the step.
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const double tol = 2.0 * eps * std::max(std::abs(a), std::abs(b)) / h;
    auto at = [&](double theta, double& slope) { return dense853_.component_slope(theta, i, slope); };
    const double theta = newton_bracketed(at, level, (a - t0) / h, (b - t0) / h, ga, gb, tol);
    return std::clamp(t0 + theta * h, a, b);
}

double FlightStepper::spin_parameter_at(double t, double u) const {
    const double w = dynamics_.surface_speed(t - st_.t_start);
    if (w == 0.0) return 0.0;
    return u > 0.0 ? w / u : std::numeric_limits<double>::infinity();
}

void FlightStepper::speed_bounds(const ValidityRange& range, double t, double& lo, double& hi) const {
    lo = range.speed_min;
    hi = range.speed_max;
    if (!tracks_s() || scenario_.spin_decay == 0.0) return;
    // S in [S_min, S_max] is v in [w(t)/S_max, w(t)/S_min] at the surface speed w(t) of time t.
    const Scenario& s = scenario_;
    const double w = dynamics_.surface_speed(t - st_.t_start);
    stated_speed_range(s, lo, hi);
    if (std::isfinite(s.fit_s_max)) lo = std::max(lo, w / s.fit_s_max);
    if (s.fit_s_min > 0.0) hi = std::min(hi, w / s.fit_s_min);
}

void FlightStepper::update_validity(double t0, const State& y0, const State& f0, double t1,
                                    const State& y1) {
    Validity& v = st_.validity;
    auto air_speed_at = [this](double t) { return dynamics_.air_speed(state_at(t)); };
    const double u0 = dynamics_.air_speed(y0), u1 = dynamics_.air_speed(y1);
    v.speed_min = std::min(v.speed_min, u1);
    v.speed_max = std::max(v.speed_max, u1);
    const bool s_model = tracks_s();
    if (s_model) {
        const double S1 = spin_parameter_at(t1, u1);
        v.s_min = std::min(v.s_min, S1);
        v.s_max = std::max(v.s_max, S1);
    }
    if (!v.bounded && !s_model) return;
    const bool adaptive = scenario_.method != Method::rk4;
    // Long adaptive steps can hide the slowest (or fastest) point of the flight between their
    // ends. d|u|/dt has the sign of u.a; where it changes sign inside the step, the extremum is
    // its root on the dense output, with a from the right-hand side there (Brent's method takes
    // a handful of evaluations where a golden-section search of |u| took forty). (RK4 steps are
    // short: the paper's 1 ms.)
    // S = w/|u| with w = w0 exp(-lambda t) has dS/dt of the sign of -(lambda |u|^2 + u.a): its
    // extremum is the speed's without spin decay, and is searched for apart with it.
    bool has_extremum = false;
    double te = t0, ue = u0;
    if (adaptive) {
        const Vec3 w = dynamics_.wind();
        // f(y1) is the FSAL stage of the step, except where a ground contact cut the step short.
        const State f1 = st_.status == Status::landed ? f_at(t1, y1) : st_.f;
        const double p0 = (y0.tail<3>() - w).dot(f0.tail<3>());
        const double p1 = (y1.tail<3>() - w).dot(f1.tail<3>());
        if ((p0 < 0.0) != (p1 < 0.0)) {
            prepare_dense();
            auto power = [&](double t) {
                const State y = state_at(t);
                return (y.tail<3>() - w).dot(f_at(t, y).tail<3>());
            };
            // |u| is flat at its extremum: a root to 1e-10 of the step gives |u| to rounding.
            te = brent_root(power, t0, t1, p0, p1, 1e-10 * (t1 - t0));
            ue = air_speed_at(te);
            has_extremum = true;
            v.speed_min = std::min(v.speed_min, ue);
            v.speed_max = std::max(v.speed_max, ue);
            if (s_model && scenario_.spin_decay == 0.0) {
                const double Se = spin_parameter_at(te, ue);
                v.s_min = std::min(v.s_min, Se);
                v.s_max = std::max(v.s_max, Se);
            }
        }
        const double lambda = scenario_.spin_decay;
        if (s_model && lambda > 0.0) {
            const double q0 = lambda * (y0.tail<3>() - w).squaredNorm() + p0;
            const double q1 = lambda * (y1.tail<3>() - w).squaredNorm() + p1;
            if ((q0 < 0.0) != (q1 < 0.0)) {
                prepare_dense();
                const double sign = q0 < 0.0 ? -1.0 : 1.0;  // S rises, then falls: a maximum
                auto S_at = [&](double t) { return spin_parameter_at(t, air_speed_at(t)); };
                const double Se = S_at(golden_section_minimum([&](double t) { return sign * S_at(t); }, t0, t1));
                v.s_min = std::min(v.s_min, Se);
                v.s_max = std::max(v.s_max, Se);
            }
        }
    }
    if (!v.bounded) return;
    const ValidityRange range = validity_range(scenario_);
    if (!has_extremum && !s_model && scenario_.spin_decay == 0.0) {
        // The common step: constant spin and fixed bounds (spin_in_range_at is the launch
        // value), and the speed on one side of them at both ends: the step is one piece, and
        // the general sweep below would add to the time outside exactly this.
        const bool speed0 = speed_in(range, u0);
        if (speed0 == speed_in(range, u1)) {
            const double s0 = v.spin_rpm;
            const bool spin_ok = !(s0 < range.spin_min || s0 > range.spin_max);
            const bool any_inside = speed0 && spin_ok && t1 > t0;
            v.time_outside += (t1 - t0) - (any_inside ? 0.0 + (t1 - t0) : 0.0);
            if (std::isnan(v.first_exit) && !any_inside) v.first_exit = t0;
            return;
        }
    }
    v.spin_in_range = v.spin_in_range && spin_in_range_at(t1);

    // The spin is inside the fitted range on one interval of time [spin_lo, spin_hi] (it only
    // decays), known in closed form.
    constexpr double inf = std::numeric_limits<double>::infinity();
    double spin_lo = -inf, spin_hi = inf;
    const double s0 = v.spin_rpm, lambda = scenario_.spin_decay;
    if (s0 < range.spin_min || (lambda == 0.0 && s0 > range.spin_max)) {
        spin_lo = inf;  // never inside
    } else if (lambda > 0.0) {
        if (s0 > range.spin_max) spin_lo = st_.t_start + std::log(s0 / range.spin_max) / lambda;
        spin_hi = st_.t_start + std::log(s0 / range.spin_min) / lambda;
    }

    // The speed is inside or outside on pieces of the step between its crossings of the bounds,
    // located on the step's interpolant (on both sides of an interior extremum). The bounds are
    // fixed, except that the S-models' S bounds move with a decaying spin: then the crossings
    // are those of u(t) - bound(t).
    auto bound_at = [&](int k, double t) {
        double lo, hi;
        speed_bounds(range, t, lo, hi);
        return k == 0 ? lo : hi;
    };
    auto inside = [&](double t, double u) { return u >= bound_at(0, t) && u <= bound_at(1, t); };
    double cuts[8];
    int n = 0;
    cuts[n++] = t0;
    const bool speed0 = inside(t0, u0), speed1 = inside(t1, u1);
    if (speed0 != speed1 || (has_extremum && inside(te, ue) != speed0)) {
        if (adaptive) prepare_dense();
        const double ends[3][2] = {{t0, u0}, {te, ue}, {t1, u1}};
        for (int k = 0; k < 2; ++k) {
            const double a = ends[has_extremum ? k : 2 * k][0], ua = ends[has_extremum ? k : 2 * k][1];
            const double b = ends[has_extremum ? k + 1 : 2][0], ub = ends[has_extremum ? k + 1 : 2][1];
            for (int which = 0; which < 2; ++which) {
                const double ga = ua - bound_at(which, a), gb = ub - bound_at(which, b);
                if (ga * gb < 0.0)
                    cuts[n++] = brent_root([&](double t) { return air_speed_at(t) - bound_at(which, t); },
                                           a, b, ga, gb);
            }
            if (!has_extremum) break;
        }
        for (int i = 2; i < n; ++i)  // at most four crossings: insertion sort
            for (int j = i; j > 1 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
    }
    cuts[n++] = t1;

    double time_inside = 0.0;
    double exit = std::numeric_limits<double>::quiet_NaN();  // first time outside in this step
    for (int k = 0; k + 1 < n; ++k) {
        const double a = cuts[k], b = cuts[k + 1];
        const double mid = 0.5 * (a + b);
        const bool speed_ok = n == 2 ? speed0 : inside(mid, air_speed_at(mid));
        const double lo = std::max(a, spin_lo), hi = std::min(b, spin_hi);
        const bool any_inside = speed_ok && hi > lo;
        if (any_inside) time_inside += hi - lo;
        if (std::isnan(exit)) {
            if (!any_inside) exit = a;
            else if (lo > a) exit = a;
            else if (hi < b) exit = hi;
        }
    }
    v.time_outside += (t1 - t0) - time_inside;
    if (std::isnan(v.first_exit) && !std::isnan(exit)) v.first_exit = exit;
}

bool FlightStepper::spin_in_range_at(double t) const {
    const ValidityRange range = validity_range(scenario_);
    if (!range.bounded) return true;
    const double rpm = st_.validity.spin_rpm * dynamics_.spin_factor(t - st_.t_start);
    return rpm >= range.spin_min && rpm <= range.spin_max;
}

void FlightStepper::prepare_dense() {
    // Three more stages, only in steps that need the interpolant (counted by f_at).
    if (scenario_.method == Method::adaptive) ensure_dense853();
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
    if (st.status == Status::landed) {
        // The common case without a stream (a stream costs about a microsecond, as much as a
        // tenth of a whole flight); %.6g is the stream's precision-6 default format.
        char text[96];
        std::snprintf(text, sizeof text, "landed at t = %.6g s, x = %.6g m", st.landing.t,
                      st.landing.y[0]);
        return text;
    }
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
        case Status::step_limit:
            out << "the flight took the limit of " << max_steps << " steps without landing (at t = "
                << st.t << " s); use a larger step or a shorter max_time";
            break;
        case Status::unstable:
            out << "RK4's first step of " << s.step << " s landed behind the launch point (x = "
                << st.landing.y[0] << " m): the step is too large for this flight's drag; "
                << "use a smaller step or method adaptive";
            break;
        case Status::in_flight: out << "in flight at t = " << st.t << " s"; break;
        case Status::invalid_input: out << "invalid input"; break;
    }
    return out.str();
}

std::string describe_end(const Scenario& s, const FlightResult& r) {
    StepperState st;
    st.status = r.status;
    st.landing = r.landing;
    if (!r.t.empty()) {
        st.t = r.t.back();
        st.y = r.y.back();
    }
    return describe_end(s, st);
}

namespace {

FlightResult run_to_end(FlightStepper& stepper, double output_step, bool has_planes,
                        CancelToken* cancel, bool details);

}  // namespace

FlightResult simulate(const Scenario& s, double output_step, const std::vector<Plane>& planes,
                      CancelToken* cancel, bool details) {
    FlightStepper stepper(s, 0.0, planes);
    return run_to_end(stepper, output_step, !planes.empty(), cancel, details);
}

FlightResult simulate_validated(const Scenario& s, CancelToken* cancel, bool details) {
    FlightStepper stepper(FlightStepper::Prevalidated{}, s);
    return run_to_end(stepper, 0.0, false, cancel, details);
}

namespace {

FlightResult run_to_end(FlightStepper& stepper, double output_step, bool has_planes,
                        CancelToken* cancel, bool details) {
    const Scenario& s = stepper.scenario();
    stepper.set_cancel(cancel);
    FlightResult r;
    constexpr std::size_t max_samples = 10000000;
    auto record = [&](double t, const State& y) {
        if (r.t.size() >= max_samples) {
            if (output_step == 0.0)
                throw InvalidParameter("output_step", "the flight has more than 10 million steps, each a "
                                                      "sample; give output_step to sample it on a grid");
            throw InvalidParameter("output_step", "output_step = " + std::to_string(output_step) +
                                                      " s would give more than 10 million samples;"
                                                      " choose a larger output_step");
        }
        r.t.push_back(t);
        r.y.push_back(y);
        if (details) r.coefficients.push_back(stepper.dynamics().coefficients_at(t - stepper.state().t_start, y));
    };
    const double t0 = stepper.state().t;
    std::int64_t next_sample = 1;
    if (output_step > 0.0 && flight_time_scale(s) / output_step > static_cast<double>(max_samples)) {
        // Refused before any work: the flight could last its time scale.
        std::ostringstream out;
        out.precision(3);
        out << "output_step = " << output_step << " s could give " << flight_time_scale(s) / output_step
            << " samples over the flight (time scale " << flight_time_scale(s)
            << " s), more than 10 million; output_step must be >= "
            << flight_time_scale(s) / static_cast<double>(max_samples) << " s";
        throw InvalidParameter("output_step", out.str());
    }
    // Room for the samples: the output grid, or a step count that covers most adaptive flights
    // (a few dozen steps) and RK4 at the paper's step (a second of flight), so that the vectors
    // rarely grow.
    const std::size_t expected =
        output_step > 0.0 ? static_cast<std::size_t>(std::min(s.max_time / output_step, 1e7))
        : s.method == Method::rk4 ? static_cast<std::size_t>(std::min(1.0 / s.step, 1e4))
                                  : 30;
    r.t.reserve(expected + 2);
    r.y.reserve(expected + 2);
    if (details) r.coefficients.reserve(expected + 2);
    record(t0, stepper.state().y);  // after the reserve: no allocation for a vector of one
    // Samples of each step taken (a call that only ended the flight, at max_time or on a
    // failure, took none).
    std::int64_t sampled_steps = 0;
    auto after_step = [&](const FlightStepper&) {
        const StepperState& st = stepper.state();
        if (st.steps == sampled_steps) return;
        sampled_steps = st.steps;
        if (output_step > 0.0) {
            for (;;) {
                const double ts = t0 + static_cast<double>(next_sample) * output_step;
                if (ts >= st.t) break;  // the end of the step is recorded below or next time
                record(ts, stepper.state_at(ts));
                ++next_sample;
            }
            if (t0 + static_cast<double>(next_sample) * output_step == st.t) {
                ++next_sample;
                record(st.t, st.y);
            }
        } else {
            record(st.t, st.y);
        }
    };
    // Flights the lanes take run in a one-wide lane (the same bits, less arithmetic); the cancel
    // token is checked before every step, as step() does.
    if (cancel != nullptr) cancel->check();
    auto lane_step = [&](const FlightStepper& f) {
        after_step(f);
        if (cancel != nullptr && !stepper.finished()) cancel->check();
    };
    // Handed over by reference: a std::function holds a reference in place, where a copy of the
    // lambda (three references) would be put on the heap, once per flight.
    const bool in_lane = lanes::run_one(stepper, std::ref(lane_step), output_step > 0.0 || has_planes);
    if (!in_lane) {
        while (!stepper.finished()) {
            const std::int64_t before = stepper.state().steps;
            stepper.step();
            if (stepper.state().steps == before) break;
            after_step(stepper);
        }
    }
    // The end of the flight (the located contact, or the last state) is always the last sample.
    const StepperState& st = stepper.state();
    if (r.t.back() < st.t) record(st.t, st.y);
    r.status = st.status;
    if (details) r.message = describe_end(s, st);
    r.steps = st.steps;
    r.rhs_evaluations = stepper.rhs_evaluations();
    r.landing = st.landing;
    r.apex = st.apex;
    r.net = st.net;
    if (st.net.found) r.net_clearance = st.net.y[2] - stepper.net_top();
    r.validity = st.validity;
    r.crossings = stepper.crossings();
    return r;
}

}  // namespace

}  // namespace spinflight
