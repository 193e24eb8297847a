// A flight from launch to ground contact: the stepper that integrates it and locates its events
// inside the step, and the result of a whole flight.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spinflight/cancel.hpp"
#include "spinflight/dynamics.hpp"
#include "spinflight/integrators.hpp"
#include "spinflight/scenario.hpp"

namespace spinflight {

enum class Status : std::int8_t {
    in_flight = 0,
    landed = 1,
    max_time_reached = 2,     // never came down within max_time
    step_size_too_small = 3,  // the adaptive method could not meet its tolerance
    invalid_input = 4,        // only in batches: the row's parameters were rejected
    non_finite = 5,           // the state overflowed (inputs far outside any physical range)
    step_limit = 6,           // took max_steps steps (work_bounds.hpp) without landing
    unstable = 7,             // RK4's first step landed behind a forward launch: step too large
};
const char* to_string(Status s);

// A located event: time and full state. `found` is false until the event happens.
struct EventPoint {
    bool found = false;
    double t = std::numeric_limits<double>::quiet_NaN();
    State y = State::Constant(std::numeric_limits<double>::quiet_NaN());
};

// Where the flight stood against the coefficient model's fitted range.
struct Validity {
    bool bounded = false;         // the model states a range
    bool spin_in_range = true;
    double spin_rpm = 0.0;        // spin magnitude
    double speed_min = std::numeric_limits<double>::infinity();   // air-relative speed seen
    double speed_max = 0.0;
    double time_outside = 0.0;    // s spent outside the range (crossings located in the step)
    double first_exit = std::numeric_limits<double>::quiet_NaN();  // first time outside
    // The spin parameter S = w / |u| seen along the flight, with w the surface speed of the
    // (decaying) spin: tracked for the S-models (aero = spin_parameter) only, NaN otherwise.
    double s_min = std::numeric_limits<double>::quiet_NaN();
    double s_max = std::numeric_limits<double>::quiet_NaN();
    bool in_range() const { return time_outside == 0.0 && std::isnan(first_exit); }
};

// A plane the flight's crossings of are reported: the points r with normal . (r - point) = 0.
// A vertical plane x = X (a service line, a wall) has point (X, 0, 0) and normal (1, 0, 0).
struct Plane {
    Vec3 point = Vec3::Zero();
    Vec3 normal = Vec3::UnitX();
};

// One passage through a plane, located inside the step; direction +1 along the normal, -1 against.
struct PlaneCrossing {
    std::size_t plane;
    double t;
    State y;
    int direction;
};

// Everything a flight's integration carries from step to step, as plain values (no pointers),
// so that it can be copied, stored and restored in another process (FMU state).
struct StepperState {
    double t_start = 0.0;
    double t_prev = 0.0, t = 0.0;  // the last step ran from t_prev to t
    State y_prev = State::Zero(), y = State::Zero();
    State f = State::Zero();       // f(y), reused by the adaptive method (FSAL)
    double h_last = 0.0;           // full length of the last step (before any event cut)
    double h_next = 0.0;           // adaptive: next trial step
    std::int64_t steps = 0;
    std::int64_t rhs_evaluations = 0;
    Status status = Status::in_flight;
    EventPoint landing, apex, net;
    Validity validity;
    DormandPrinceStep dense{};     // dopri5: dense output of the last step
};

class FlightStepper {
public:
    // Validates the scenario (throws InvalidParameter) and places the ball at the launch point.
    // `planes` adds planes whose crossings are located and recorded (every crossing, either way).
    explicit FlightStepper(const Scenario& s, double t_start = 0.0,
                           std::vector<Plane> planes = {});
    // For a scenario the caller has validated itself (validate(), or validate_relations() after
    // checking every value that differs from a validated one): the same stepper without
    // validate()'s walk over the parameter table. The work bounds are checked as always.
    struct Prevalidated {};
    FlightStepper(Prevalidated, const Scenario& s);

    // Take one step; events inside it are located and a ground contact ends the flight there.
    // Throws Cancelled when the cancel token (if any) is set.
    void step();
    // Step until time t is reached or passed, or the flight has ended.
    void advance_to(double t);
    // Integrate to the end of the flight.
    void run();

    // Steps taken outside the stepper (the batch engine's lanes) use the same rules through
    // these: a trial step of the adaptive method (its size, the too-small check and the error
    // verdict), the RK4 grid, and the bookkeeping of an accepted step (events, validity).
    struct Trial {
        double t0 = 0.0, h = 0.0;
        bool to_limit = false, rejected = false;
    };
    // False when no step is due: the flight has ended (or ends here at max_time).
    bool step_due();
    // First trial of the next adaptive step.
    Trial start_trial() const;
    // False (and the flight ends with step_size_too_small) when the trial step is too small.
    bool trial_size_ok(const Trial& trial);
    // Accepts (true, with the end time t1 and the next step size set) or shrinks the trial.
    bool settle_trial(Trial& trial, double error, double& t1);
    // The same with `power` = error^(-1/order) given by the caller: for DOP853 exactly as
    // dop853_error_power computes it, for Dormand-Prince 5(4) as std::pow(error, -0.2).
    bool settle_trial(Trial& trial, double error, double power, double& t1);
    // error^(-1/8) for DOP853's step control: three correctly rounded square roots and a
    // division (within 2 ulp of the exact power), the same bits in a vector lane.
    static double dop853_error_power(double error) { return 1.0 / std::sqrt(std::sqrt(std::sqrt(error))); }
    // End time of the next RK4 step on the grid t_start + n h, stopping at max_time.
    double rk4_step_end() const;
    // Record an accepted step from t to t1 of length h (the full step, for the interpolant) with
    // f1 = f(t1, y1), that cost `rhs_evaluations` evaluations; `dop853` / `dopri5` carry the
    // adaptive step's stages, `dense853` the DOP853 step's continuous extension where the caller
    // made it (its three stages are counted when the step's interpolant is first used, as when
    // the stepper makes it). A DOP853 step given with neither has its stages redone from its
    // start if its interpolant is asked for (the same bits and counts, at a higher cost).
    void accept_step(double t1, const State& y1, const State& f1, double h,
                     std::int64_t rhs_evaluations, const Dop853Step* dop853,
                     const DormandPrinceStep* dopri5, const Dop853Dense* dense853 = nullptr);
    // accept_step for a step its caller has shown to be quiet with the stepper's own tests, in
    // the same arithmetic: y1 finite, no ground contact, apex or net crossing inside (the screens
    // of locate_events find none; the stepper has no planes), and for a bounded model the speed
    // without an extremum inside (u.a keeps its sign) and on one side of the fitted range at both
    // ends. `air_speed1` is |y1 - wind|, `inside1` whether it is inside the range with the spin in
    // it. The step's bookkeeping is then that of accept_step, without its searches.
    void accept_quiet_step(double t1, const State& y1, const State& f1, double h,
                           std::int64_t rhs_evaluations, const DormandPrinceStep* dopri5,
                           double air_speed1, bool inside1);
    // Events the next accepted step cannot hold, as the caller has found with locate_events' own
    // screen (may_hold_event) on the step's end data: that screen is skipped for them. The hint
    // holds for one accepted step only.
    enum QuietEvent : unsigned { quiet_ground = 1, quiet_apex = 2, quiet_net = 4 };
    void hint_quiet_events(unsigned events) { quiet_events_ = events; }
    // The stepper's own store for a DOP853 step's stages: a step taken outside may be written
    // here and passed to accept_step, which then copies nothing. Writing it discards the last
    // step's stages (they are rebuilt from its start if that step's interpolant is asked for).
    Dop853Step& dop853_store() {
        dop853_valid_ = dense853_valid_ = false;
        return dop853_;
    }
    // The same for the continuous extension of the step about to be accepted.
    Dop853Dense& dense853_store() {
        dop853_valid_ = dense853_valid_ = false;
        return dense853_;
    }

    bool finished() const { return st_.status != Status::in_flight; }
    // State at a time inside the last step [t_prev, t]: RK4 takes a partial step from the start
    // of the step, the adaptive method evaluates its dense output.
    State state_at(double t) const;
    // Component i of state_at(t), bit for bit, at a sixth of the cost on the dense output.
    double component_at(double t, int i) const;

    const StepperState& state() const { return st_; }
    const std::vector<PlaneCrossing>& crossings() const { return crossings_; }
    // Every right-hand-side evaluation so far: the steps' stages plus those spent on
    // interpolation (partial RK4 steps, DOP853 extension stages) and event location.
    std::int64_t rhs_evaluations() const { return st_.rhs_evaluations + interpolant_evaluations_; }
    void restore(const StepperState& s) {
        st_ = s;
        dop853_valid_ = dense853_valid_ = false;  // rebuilt from y_prev and h_last when needed
        dense853_uncounted_ = stages_dropped_ = false;
        quiet_events_ = 0;
    }
    const Scenario& scenario() const { return scenario_; }
    const Dynamics& dynamics() const { return dynamics_; }
    // Changing the wind in flight takes effect from the next step (co-simulation inputs).
    void set_wind(const Vec3& wind) {
        if (wind == dynamics_.wind()) return;
        dynamics_.set_wind(wind);
        st_.f = rhs(st_.t, st_.y);  // the first stage of the next step sees the new wind
    }
    // Checked before every step (nullptr: none); the token must outlive its use here.
    void set_cancel(CancelToken* cancel) { cancel_ = cancel; }

    double ground_height() const { return ground_; }
    double net_top() const { return net_top_; }

private:
    FlightStepper(const Scenario& s, double t_start, std::vector<Plane> planes, bool validate_all);
    // f at absolute time t (the dynamics count time from the launch at t_start).
    State rhs(double t, const State& y) {
        ++st_.rhs_evaluations;
        return dynamics_(t - st_.t_start, y);
    }
    // The same for interpolation and event location (const: counted apart, see rhs_evaluations).
    State f_at(double t, const State& y) const {
        ++interpolant_evaluations_;
        return dynamics_(t - st_.t_start, y);
    }
    bool spin_in_range_at(double t) const;
    // The S-models' S along the flight, and the speed bounds at time t (the S bounds taken at the
    // spin of that time; the Štěpánek bounds and those without spin decay are fixed).
    bool tracks_s() const { return scenario_.aero == AeroModel::spin_parameter; }
    double spin_parameter_at(double t, double u) const;
    void speed_bounds(const ValidityRange& range, double t, double& lo, double& hi) const;
    double initial_step();
    double time_limit() const { return st_.t_start + scenario_.max_time; }
    bool try_step(double& t1, State& y1);
    bool try_adaptive(double t0, double& t1, State& y1);
    void finish_step(double t1, const State& y1, const State& f0);
    void ensure_dense853() const;
    void locate_events(double t1, const State& y1, const State& f0);
    // Root in [a, b] of component i of the DOP853 dense output minus `level`, where its values
    // at a and b are ga and gb (of opposite signs, or one of them zero).
    double dense_root(int i, double level, double a, double b, double ga, double gb) const;
    void update_validity(double t0, const State& y0, const State& f0, double t1, const State& y1);
    void prepare_dense();

    Scenario scenario_;
    Dynamics dynamics_;
    double ground_;   // height of the ball's centre at ground contact
    double net_top_;  // height of the ball's centre when it just touches the net top
    StepperState st_;
    std::vector<Plane> planes_;
    std::vector<PlaneCrossing> crossings_;
    // DOP853: stages of the last step and its continuous extension, derived from st_ (y_prev,
    // h_last) and rebuilt on demand, so they are not part of the saved state.
    mutable Dop853Step dop853_{};
    mutable Dop853Dense dense853_{};
    mutable bool dop853_valid_ = false;
    mutable bool dense853_valid_ = false;
    // The extension came from accept_step: its three stages are not counted yet.
    mutable bool dense853_uncounted_ = false;
    // The last DOP853 step came without its stages (accept_step): redone uncounted if needed.
    mutable bool stages_dropped_ = false;
    mutable std::int64_t interpolant_evaluations_ = 0;
    unsigned quiet_events_ = 0;  // hint_quiet_events, for the next locate_events
    CancelToken* cancel_ = nullptr;
};

// A whole flight with its samples.
struct FlightResult {
    Status status = Status::in_flight;
    std::string message;  // why the flight ended, in words
    std::int64_t steps = 0;
    std::int64_t rhs_evaluations = 0;
    EventPoint landing, apex, net;
    double net_clearance = std::numeric_limits<double>::quiet_NaN();
    Validity validity;
    std::vector<double> t;
    std::vector<State> y;
    std::vector<Coefficients> coefficients;
    std::vector<PlaneCrossing> crossings;  // of the planes given to simulate(), in time order
};

// Integrate a flight. Samples are taken at every step, or every `output_step` seconds on the
// dense output when output_step > 0; the located landing point is always the last sample.
// `cancel` is checked every step (throws Cancelled). With `details` false the message and the
// coefficients at the samples are left empty (they cost as much as a tenth of a short flight);
// a caller that shows them on demand makes them with describe_end and Dynamics::coefficients_at,
// which give the same values.
FlightResult simulate(const Scenario& s, double output_step = 0.0,
                      const std::vector<Plane>& planes = {}, CancelToken* cancel = nullptr,
                      bool details = true);

// simulate() with samples at every step and no planes, of a scenario that has passed validate()
// (the Python edge checks each value as it builds the scenario): the same result without the
// second walk over the parameter table. The work bounds are still checked.
FlightResult simulate_validated(const Scenario& s, CancelToken* cancel = nullptr, bool details = true);

// State at each of `count` non-decreasing times (s), written to out[6 k .. 6 k + 5]: evaluated on
// the method's own interpolant inside the step that holds the time (exact RK4 partial steps, or
// the Dormand–Prince dense output). NaN before the stepper's start and after ground contact.
// The stepper is advanced as far as the last time needs. Throws InvalidParameter when the times
// are not finite and non-decreasing.
void sample_states(FlightStepper& stepper, const double* times, std::size_t count, double* out);

// Words for how a flight ended, naming the limit it hit.
std::string describe_end(const Scenario& s, const StepperState& st);
// The same for a finished simulate() result (its last sample is the flight's final state).
std::string describe_end(const Scenario& s, const FlightResult& r);

}  // namespace spinflight
