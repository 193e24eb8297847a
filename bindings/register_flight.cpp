#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "register.hpp"
#include "spinflight/aerodynamics.hpp"
#include "spinflight/dynamics.hpp"
#include "spinflight/flight.hpp"

namespace py = pybind11;

namespace spinflight::python {

namespace {

py::object event_to_python(const EventPoint& e) {
    if (!e.found) return py::none();
    // (t, x, y, z, vx, vy, vz) as plain floats: cheaper to unpack than a small array.
    return py::make_tuple(e.t, e.y[0], e.y[1], e.y[2], e.y[3], e.y[4], e.y[5]);
}

py::dict validity_to_python(const Validity& v) {
    const ValidityRange r = stepanek_validity();
    py::dict d;
    d["bounded"] = v.bounded;
    d["in_range"] = v.in_range();
    d["time_outside"] = v.time_outside;
    d["first_exit"] = v.first_exit;
    d["speed_min"] = v.speed_min;
    d["speed_max"] = v.speed_max;
    d["spin_rpm"] = v.spin_rpm;
    d["spin_in_range"] = v.spin_in_range;
    if (v.bounded) {
        d["speed_range"] = py::make_tuple(r.speed_min, r.speed_max);
        d["spin_range"] = py::make_tuple(r.spin_min, r.spin_max);
    } else {
        d["speed_range"] = py::none();
        d["spin_range"] = py::none();
    }
    return d;
}

py::dict result_to_python(const FlightResult& r) {
    const auto n = static_cast<py::ssize_t>(r.t.size());
    py::array_t<double> t(n), y({n, static_cast<py::ssize_t>(6)}), cd(n), cl(n);
    auto tv = t.mutable_unchecked<1>();
    auto yv = y.mutable_unchecked<2>();
    auto cdv = cd.mutable_unchecked<1>();
    auto clv = cl.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
        tv(i) = r.t[i];
        for (py::ssize_t j = 0; j < 6; ++j) yv(i, j) = r.y[i][j];
        cdv(i) = r.coefficients[i].drag;
        clv(i) = r.coefficients[i].lift;
    }
    py::dict d;
    d["status"] = to_string(r.status);
    d["message"] = r.message;
    d["steps"] = r.steps;
    d["rhs_evaluations"] = r.rhs_evaluations;
    d["t"] = t;
    d["y"] = y;
    d["cd"] = cd;
    d["cl"] = cl;
    d["landing"] = event_to_python(r.landing);
    d["apex"] = event_to_python(r.apex);
    d["net"] = event_to_python(r.net);
    d["net_clearance"] = r.net_clearance;
    d["validity"] = validity_to_python(r.validity);
    py::list crossings;
    for (const PlaneCrossing& c : r.crossings) {
        crossings.append(py::make_tuple(c.plane, c.t, c.y[0], c.y[1], c.y[2], c.y[3], c.y[4],
                                        c.y[5], c.direction));
    }
    d["crossings"] = crossings;
    return d;
}

}  // namespace

void register_flight(py::module_& m) {
    m.def(
        "simulate",
        [](const Scenario& s, double output_step, const std::vector<std::pair<Vec3, Vec3>>& planes) {
            std::vector<Plane> ps;
            for (const auto& p : planes) ps.push_back({p.first, p.second});
            FlightResult r;
            {
                py::gil_scoped_release release;
                r = simulate(s, output_step, ps);
            }
            return result_to_python(r);
        },
        py::arg("scenario"), py::arg("output_step") = 0.0,
        py::arg("planes") = std::vector<std::pair<Vec3, Vec3>>{},
        "Integrate one flight; samples at every step or every output_step seconds; crossings of "
        "the (point, normal) planes are located and returned.");

    m.def(
        "stepanek",
        [](double v, double w, double k) {
            const Coefficients c = stepanek(v, w, k);
            return py::make_tuple(c.drag, c.lift);
        },
        py::arg("speed"), py::arg("surface_speed"), py::arg("k") = 22.503,
        "Stepanek (1988) tennis-ball C_D and C_L at air speed v and surface speed w.");

    m.def(
        "derivative",
        [](const Scenario& s, const State& y, double t) { return State(Dynamics(s)(t, y)); },
        py::arg("scenario"), py::arg("state"), py::arg("t") = 0.0,
        "dy/dt of the state (x, y, z, vx, vy, vz), t seconds after launch.");
    m.def("spin_vector", [](const Scenario& s) { return Vec3(spin_vector(s)); });
    m.def("initial_state", [](const Scenario& s) { return State(initial_state(s)); });

    py::class_<FlightStepper>(m, "FlightStepper")
        .def(py::init<const Scenario&, double>(), py::arg("scenario"), py::arg("t_start") = 0.0)
        .def("step", &FlightStepper::step)
        .def("advance_to", &FlightStepper::advance_to, py::arg("t"),
             py::call_guard<py::gil_scoped_release>())
        .def("run", &FlightStepper::run, py::call_guard<py::gil_scoped_release>())
        .def("state_at", [](const FlightStepper& f, double t) { return State(f.state_at(t)); })
        .def("set_wind", [](FlightStepper& f, const Vec3& w) { f.set_wind(w); })
        .def_property_readonly("finished", &FlightStepper::finished)
        .def_property_readonly("t", [](const FlightStepper& f) { return f.state().t; })
        .def_property_readonly("t_prev", [](const FlightStepper& f) { return f.state().t_prev; })
        .def_property_readonly("y", [](const FlightStepper& f) { return State(f.state().y); })
        .def_property_readonly("steps", [](const FlightStepper& f) { return f.state().steps; })
        .def_property_readonly("status",
                               [](const FlightStepper& f) { return to_string(f.state().status); })
        .def_property_readonly("landing",
                               [](const FlightStepper& f) { return event_to_python(f.state().landing); });
}

}  // namespace spinflight::python
