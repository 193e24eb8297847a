// The model behind the FMU: the scenario the variables set, the core's FlightStepper that
// integrates it, and the outputs read from it. No FMI types here; errors are thrown as
// ModelError (or the core's InvalidParameter) and turned into fmi2Error by the glue.
//
// Time: the RK4 grid is anchored at the start time (t_n = t_start + n h, never accumulated) and
// does not depend on the communication points. At a communication point between grid points the
// outputs come from a partial RK4 step from the start of the grid step that contains it, so they
// are exactly what RK4 gives there and the grid is never shifted.
//
// Ground contact is located inside the step. From then on the ball rests at the contact point:
// position = contact point, velocity and speed = 0, `landed` = true, and the landing_* outputs
// hold the contact time, place and impact speed.
//
// Wind inputs are held over each solver step: a step uses the wind set at the communication
// point from which the step is taken.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spinflight/flight.hpp"
#include "spinflight/scenario.hpp"
#include "variables.hpp"

namespace spinflight::fmu {

class ModelError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The FMU's defaults: the `paper` preset, integrated with RK4.
Scenario default_scenario();

enum class StepOutcome { complete, did_not_land };

class Model {
public:
    Model();

    // Before initialisation (parameters and inputs) and during the run (inputs only; the glue
    // checks causality). Values are checked against the core's ranges; a rejected value leaves
    // the old one and throws ModelError naming the variable, the value and the range.
    void set_real(Var v, double value);
    void set_integer(Var v, int value);
    void set_boolean(Var v, bool value);
    double get_real(Var v) const;
    int get_integer(Var v) const;
    bool get_boolean(Var v) const;

    void set_start_time(double t);
    // Validate the whole scenario and place the ball at the launch point.
    void initialize();
    bool initialized() const { return stepper_.has_value(); }

    // Advance from the communication point t (which must be the model's time, to a tolerance)
    // by h. If the ball has not landed by max_time, the model stops there and says so.
    StepOutcome do_step(double t, double h);
    double time() const { return time_; }
    std::string describe_end() const;

    // Values only, no pointers: restores in another process. Throws ModelError on bad input.
    void write(std::vector<char>& out) const;
    static Model read(const char* data, std::size_t size, std::size_t& offset);

private:
    struct Outputs {
        State y;
        bool landed;
        double landing_time, landing_x, landing_y, landing_speed;
    };
    Outputs outputs() const;
    double& real_parameter(Var v);
    double real_parameter(Var v) const;

    Scenario scenario_;
    double start_time_ = 0.0;
    double time_ = 0.0;
    Vec3 wind_input_;                  // as set by the importer
    Vec3 wind_in_use_;                 // what the stepper's last step used
    std::optional<FlightStepper> stepper_;
};

}  // namespace spinflight::fmu
