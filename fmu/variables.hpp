// The FMU's variables: the one table from which the value references (the enumerators of `Var`),
// the modelDescription.xml and the GUID are all generated. Append new rows at the end so that
// value references of existing variables stay the same.
#pragma once

#include <cstddef>

namespace spinflight::fmu {

enum class Type { real, integer, boolean };
enum class Causality { parameter, input, output };
enum class Variability { fixed, continuous, discrete };

// X(name, type, causality, variability, core, unit, description)
//   core: the core parameter (cpp/include/spinflight/parameters.hpp) the variable sets; its range
//         and the `paper` preset's value become min/max and start. Empty for outputs.
//   unit: checked against the core's unit of that parameter when the XML is generated.
#define SPINFLIGHT_FMU_VARIABLES(X)                                                                \
    X(mass, real, parameter, fixed, "mass", "kg", "mass of the ball (> 0)")                        \
    X(diameter, real, parameter, fixed, "diameter", "m", "diameter of the ball (> 0)")             \
    X(air_density, real, parameter, fixed, "density", "kg/m3", "air density (0 is a vacuum)")      \
    X(gravity, real, parameter, fixed, "gravity", "m/s2", "gravitational acceleration")            \
    X(launch_speed, real, parameter, fixed, "speed", "m/s", "launch speed")                        \
    X(launch_angle, real, parameter, fixed, "angle", "deg", "launch angle above the horizontal")   \
    X(launch_azimuth, real, parameter, fixed, "azimuth", "deg",                                    \
      "launch direction, from +x (downrange) towards +y (left)")                                   \
    X(launch_height, real, parameter, fixed, "height", "m",                                        \
      "height of the ball's centre at launch (x = y = 0)")                                         \
    X(spin_rate, real, parameter, fixed, "spin", "rpm",                                            \
      "spin rate; + is topspin about the default axis")                                            \
    X(spin_axis_x, real, parameter, fixed, "spin_axis_x", "1",                                     \
      "spin axis, x component (all three zero: the topspin axis, horizontal and normal to the "    \
      "launch direction)")                                                                         \
    X(spin_axis_y, real, parameter, fixed, "spin_axis_y", "1", "spin axis, y component")           \
    X(spin_axis_z, real, parameter, fixed, "spin_axis_z", "1", "spin axis, z component")           \
    X(aero_model, integer, parameter, fixed, "aero", "1",                                          \
      "aerodynamic coefficients: 1 = Stepanek (1988) tennis-ball fits, 2 = constant "              \
      "drag_coefficient and lift_coefficient")           \
    X(drag_coefficient, real, parameter, fixed, "cd", "1",                                         \
      "drag coefficient C_D of the constant model")                                                \
    X(lift_coefficient, real, parameter, fixed, "cl", "1",                                         \
      "lift (Magnus) coefficient C_L of the constant model; negative reverses the Magnus force")   \
    X(stepanek_k, real, parameter, fixed, "stepanek_k", "1",                                       \
      "constant K in the Stepanek drag fit (22.503; 22.053 in some listings)")                     \
    X(drag_scale, real, parameter, fixed, "cd_scale", "1", "factor on the Stepanek C_D fit")       \
    X(lift_scale, real, parameter, fixed, "cl_scale", "1", "factor on the Stepanek C_L fit")       \
    X(surface_contact, boolean, parameter, fixed, "contact", "1",                                  \
      "true: the ball lands when its surface touches the ground (centre at d/2); false: when its " \
      "centre reaches z = 0")                                                                      \
    X(solver_step, real, parameter, fixed, "step", "s",                                            \
      "RK4 step; the grid is anchored at the start time and independent of the communication "     \
      "steps")                                                                                     \
    X(max_time, real, parameter, fixed, "max_time", "s",                                           \
      "longest flight; a ball still in the air then ends the simulation (fmi2Discard)")            \
    X(wind_x, real, input, continuous, "wind_x", "m/s",                                            \
      "wind velocity, downrange; each solver step uses the value held at its start")               \
    X(wind_y, real, input, continuous, "wind_y", "m/s", "wind velocity, lateral (to the left)")    \
    X(wind_z, real, input, continuous, "wind_z", "m/s", "wind velocity, vertical")                 \
    X(x, real, output, continuous, "", "m", "position of the ball's centre, downrange")            \
    X(y, real, output, continuous, "", "m", "position of the ball's centre, lateral (left)")       \
    X(z, real, output, continuous, "", "m", "height of the ball's centre")                         \
    X(vx, real, output, continuous, "", "m/s", "velocity, downrange (0 once landed)")              \
    X(vy, real, output, continuous, "", "m/s", "velocity, lateral (0 once landed)")                \
    X(vz, real, output, continuous, "", "m/s", "velocity, vertical (0 once landed)")               \
    X(speed, real, output, continuous, "", "m/s", "ground speed |v| (0 once landed)")              \
    X(landed, boolean, output, discrete, "", "1",                                                  \
      "true from the located ground contact on; the ball then rests at the contact point")         \
    X(landing_time, real, output, discrete, "", "s", "time of ground contact (0 until landed)")    \
    X(landing_x, real, output, discrete, "", "m", "x of the ground contact (0 until landed)")      \
    X(landing_y, real, output, discrete, "", "m", "y of the ground contact (0 until landed)")      \
    X(landing_speed, real, output, discrete, "", "m/s",                                            \
      "speed at ground contact (0 until landed)")

// The value reference of a variable is its position in the table.
enum class Var : unsigned {
#define SPINFLIGHT_FMU_ENUMERATOR(name, type, causality, variability, core, unit, description) name,
    SPINFLIGHT_FMU_VARIABLES(SPINFLIGHT_FMU_ENUMERATOR)
#undef SPINFLIGHT_FMU_ENUMERATOR
        count
};

constexpr std::size_t variable_count = static_cast<std::size_t>(Var::count);

struct Variable {
    const char* name;
    Type type;
    Causality causality;
    Variability variability;
    const char* core;  // core parameter name, "" for outputs
    const char* unit;
    const char* description;
};

constexpr Variable variables[variable_count] = {
#define SPINFLIGHT_FMU_ROW(name, type, causality, variability, core, unit, description) \
    {#name, Type::type, Causality::causality, Variability::variability, core, unit, description},
    SPINFLIGHT_FMU_VARIABLES(SPINFLIGHT_FMU_ROW)
#undef SPINFLIGHT_FMU_ROW
};

constexpr const Variable& variable(Var v) { return variables[static_cast<std::size_t>(v)]; }
constexpr unsigned value_reference(Var v) { return static_cast<unsigned>(v); }

// The values of aero_model (an Integer parameter; 1-based like FMI enumerations).
constexpr int aero_stepanek = 1;
constexpr int aero_constant = 2;

constexpr const char* model_identifier = "spinflight";

}  // namespace spinflight::fmu
