#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "register.hpp"
#include "signals.hpp"
#include "spinflight/aerodynamics.hpp"
#include "spinflight/dynamics.hpp"
#include "spinflight/flight.hpp"
#include "spinflight/parameters.hpp"
#include "spinflight/presets.hpp"

#include <chrono>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <ctime>

namespace py = pybind11;

namespace spinflight::python {

namespace {

py::object event_to_python(const EventPoint& e) {
    if (!e.found) return py::none();
    // (t, x, y, z, vx, vy, vz) as plain floats: cheaper to unpack than a small array.
    return py::make_tuple(e.t, e.y[0], e.y[1], e.y[2], e.y[3], e.y[4], e.y[5]);
}

py::dict validity_to_python(const Validity& v, const Scenario& s) {
    const ValidityRange r = validity_range(s);
    py::dict d;
    d["bounded"] = v.bounded;
    d["in_range"] = v.in_range();
    d["time_outside"] = v.time_outside;
    d["first_exit"] = v.first_exit;
    d["speed_min"] = v.speed_min;
    d["speed_max"] = v.speed_max;
    d["spin_rpm"] = v.spin_rpm;
    d["spin_in_range"] = v.spin_in_range;
    d["s_min"] = v.s_min;  // S seen along the flight (S-models; NaN otherwise)
    d["s_max"] = v.s_max;
    // The S-models' fitted S range, checked along the flight with the spin as it decays, and
    // their fitted speed range on its own: the core's speed bounds fold in the S bounds at the
    // launch spin, which a decaying spin moves.
    const bool s_model = s.aero == AeroModel::spin_parameter && v.bounded;
    if (s_model)
        d["s_range"] = py::make_tuple(s.fit_s_min, s.fit_s_max);
    else
        d["s_range"] = py::none();
    if (v.bounded) {
        double lo = r.speed_min, hi = r.speed_max;
        if (s_model) stated_speed_range(s, lo, hi);
        d["speed_range"] = py::make_tuple(lo, hi);
        d["spin_range"] = py::make_tuple(r.spin_min, r.spin_max);
    } else {
        d["speed_range"] = py::none();
        d["spin_range"] = py::none();
    }
    return d;
}

// The samples of a flight as numpy arrays: t (n), y (n x 6), C_D (n), C_L (n).
struct SampleArrays {
    py::array_t<double> t, y, cd, cl;
};
SampleArrays sample_arrays(const FlightResult& r) {
    const auto n = static_cast<py::ssize_t>(r.t.size());
    SampleArrays a{py::array_t<double>(n), py::array_t<double>({n, static_cast<py::ssize_t>(6)}),
                   py::array_t<double>(n), py::array_t<double>(n)};
    auto tv = a.t.mutable_unchecked<1>();
    auto yv = a.y.mutable_unchecked<2>();
    auto cdv = a.cd.mutable_unchecked<1>();
    auto clv = a.cl.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
        tv(i) = r.t[i];
        for (py::ssize_t j = 0; j < 6; ++j) yv(i, j) = r.y[i][j];
        cdv(i) = r.coefficients[i].drag;
        clv(i) = r.coefficients[i].lift;
    }
    return a;
}

// Plane crossings as (plane, t, x, y, z, vx, vy, vz, direction) tuples.
py::list crossings_to_python(const std::vector<PlaneCrossing>& crossings) {
    py::list out;
    for (const PlaneCrossing& c : crossings)
        out.append(py::make_tuple(c.plane, c.t, c.y[0], c.y[1], c.y[2], c.y[3], c.y[4], c.y[5],
                                  c.direction));
    return out;
}

}  // namespace

// Shared with register_court.cpp (register.hpp).
py::dict result_to_python(const FlightResult& r, const Scenario& s) {
    const SampleArrays a = sample_arrays(r);
    py::dict d;
    d["status"] = to_string(r.status);
    d["message"] = r.message;
    d["steps"] = r.steps;
    d["rhs_evaluations"] = r.rhs_evaluations;
    d["t"] = a.t;
    d["y"] = a.y;
    d["cd"] = a.cd;
    d["cl"] = a.cl;
    d["landing"] = event_to_python(r.landing);
    d["apex"] = event_to_python(r.apex);
    d["net"] = event_to_python(r.net);
    d["net_clearance"] = r.net_clearance;
    d["validity"] = validity_to_python(r.validity, s);
    d["crossings"] = crossings_to_python(r.crossings);
    return d;
}

namespace {

// One flight's result as the core left it; the Python values are made on first access (most
// callers read the landing point and nothing else).
struct Flight {
    FlightResult result;
    Scenario scenario;
    py::object t, y, cd, cl, validity, crossings;

    void arrays() {
        if (result.coefficients.size() != result.t.size()) {
            // fly() leaves them to first access: the same function on the same samples.
            const Dynamics dynamics(scenario);
            result.coefficients.reserve(result.t.size());
            for (std::size_t i = 0; i < result.t.size(); ++i)
                result.coefficients.push_back(dynamics.coefficients_at(result.t[i] - result.t[0], result.y[i]));
        }
        SampleArrays a = sample_arrays(result);
        t = a.t, y = a.y, cd = a.cd, cl = a.cl;
    }

    // The keys of result_to_python's dict.
    py::object get(const std::string& key) {
        if (key == "status") return py::str(to_string(result.status));
        if (key == "landing") return event_to_python(result.landing);
        if (key == "t" || key == "y" || key == "cd" || key == "cl") {
            if (!t) arrays();
            return key == "t" ? t : key == "y" ? y : key == "cd" ? cd : cl;
        }
        if (key == "apex") return event_to_python(result.apex);
        if (key == "net") return event_to_python(result.net);
        if (key == "net_clearance") return py::float_(result.net_clearance);
        if (key == "steps") return py::int_(result.steps);
        if (key == "rhs_evaluations") return py::int_(result.rhs_evaluations);
        if (key == "message") {
            if (result.message.empty()) result.message = describe_end(scenario, result);
            return py::str(result.message);
        }
        if (key == "validity") {
            if (!validity) validity = validity_to_python(result.validity, scenario);
            return validity;
        }
        if (key == "crossings") {
            if (!crossings) crossings = crossings_to_python(result.crossings);
            return crossings;
        }
        throw py::key_error(key);
    }
};

// The Python object of a Flight: a plain extension type rather than a pybind11 class, since
// every simulate() call makes one (pybind11 would also register and unregister each instance in
// its table of C++ pointers, a good part of a short flight's cost outside the core).
struct FlightObject {
    PyObject_HEAD
    Flight* flight;
};

// Sets the Python error for the C++ exception being handled, as pybind11 translates them.
void set_python_error() {
    try {
        throw;
    } catch (py::error_already_set& e) {
        e.restore();
    } catch (const py::builtin_exception& e) {
        e.set_error();
    } catch (const std::bad_alloc&) {
        PyErr_NoMemory();
    } catch (const std::invalid_argument& e) {
        PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::exception& e) {
        PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (...) {
        PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
    }
}

Flight* flight_of(PyObject* self) {
    Flight* f = reinterpret_cast<FlightObject*>(self)->flight;
    if (f == nullptr) PyErr_SetString(PyExc_TypeError, "an empty Flight (Flights are made by the core)");
    return f;
}

void flight_dealloc(PyObject* self) {
    PyTypeObject* type = Py_TYPE(self);
    delete reinterpret_cast<FlightObject*>(self)->flight;  // the GIL is held: its objects go too
    type->tp_free(self);
    Py_DECREF(type);  // instances of a heap type hold a reference to it
}

PyObject* flight_new(PyTypeObject*, PyObject*, PyObject*) {
    PyErr_SetString(PyExc_TypeError, "Flight objects are made by the core (fly, fly_from, fly_launch)");
    return nullptr;
}

PyObject* flight_subscript(PyObject* self, PyObject* key) {
    Flight* f = flight_of(self);
    if (f == nullptr) return nullptr;
    if (!PyUnicode_Check(key)) {
        PyErr_SetObject(PyExc_KeyError, key);
        return nullptr;
    }
    Py_ssize_t size;
    const char* chars = PyUnicode_AsUTF8AndSize(key, &size);
    if (chars == nullptr) return nullptr;
    try {
        return f->get(std::string(chars, static_cast<std::size_t>(size))).release().ptr();
    } catch (...) {
        set_python_error();
        return nullptr;
    }
}

PyObject* flight_scenario(PyObject* self, void*) {
    Flight* f = flight_of(self);
    if (f == nullptr) return nullptr;
    try {
        return py::cast(f->scenario).release().ptr();
    } catch (...) {
        set_python_error();
        return nullptr;
    }
}

PyObject* flight_landed(PyObject* self, void*) {
    Flight* f = flight_of(self);
    if (f == nullptr) return nullptr;
    return PyBool_FromLong(f->result.status == Status::landed ? 1 : 0);
}

PyGetSetDef flight_getset[] = {
    {"scenario", &flight_scenario, nullptr, "A copy of the validated scenario the flight ran.", nullptr},
    {"landed", &flight_landed, nullptr, "True when the ball landed.", nullptr},
    {nullptr, nullptr, nullptr, nullptr, nullptr}};

PyTypeObject* flight_type = nullptr;  // made in register_flight, kept for the life of the module

PyTypeObject* make_flight_type() {
    static PyType_Slot slots[] = {
        {Py_tp_dealloc, reinterpret_cast<void*>(&flight_dealloc)},
        {Py_tp_new, reinterpret_cast<void*>(&flight_new)},
        {Py_mp_subscript, reinterpret_cast<void*>(&flight_subscript)},
        {Py_tp_getset, flight_getset},
        {Py_tp_doc, const_cast<char*>("One flight's core result: flight[key] makes the value of the "
                                      "result dict's key on first access (samples, events, validity, "
                                      "counts, message).")},
        {0, nullptr}};
    static PyType_Spec spec = {"spinflight._core.Flight", static_cast<int>(sizeof(FlightObject)), 0,
                               Py_TPFLAGS_DEFAULT, slots};
    PyObject* type = PyType_FromSpec(&spec);
    if (type == nullptr) throw py::error_already_set();
    return reinterpret_cast<PyTypeObject*>(type);
}

// The Python object owning `flight`.
py::object flight_object(std::unique_ptr<Flight> flight) {
    PyObject* o = flight_type->tp_alloc(flight_type, 0);
    if (o == nullptr) throw py::error_already_set();
    reinterpret_cast<FlightObject*>(o)->flight = flight.release();
    return py::reinterpret_steal<py::object>(o);
}

// The numeric parameters as a Python dict of name -> row of parameter_table(). Keyword names
// arrive as interned strings whose hash Python has already computed, so looking one up here costs
// less than making a std::string of it and hashing that.
PyObject* parameter_rows() {
    static PyObject* rows = [] {
        PyObject* d = PyDict_New();
        if (d == nullptr) throw py::error_already_set();
        const auto& table = parameter_table();
        for (std::size_t i = 0; i < table.size(); ++i) {
            py::object row = py::int_(i);
            if (PyDict_SetItemString(d, table[i].name, row.ptr()) != 0) throw py::error_already_set();
        }
        return d;  // kept for the life of the module
    }();
    return rows;
}

const ParameterInfo& numeric_row(const char* name) {
    PyObject* row = PyDict_GetItemString(parameter_rows(), name);
    return parameter_table()[static_cast<std::size_t>(PyLong_AsSsize_t(row))];
}

// A float or an int (not a bool): the values the fast path takes as they are.
bool plain_number(PyObject* o, double& value) {
    if (PyFloat_Check(o)) {
        value = PyFloat_AS_DOUBLE(o);
        return true;
    }
    if (PyLong_CheckExact(o)) {
        value = PyLong_AsDouble(o);
        if (value == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            return false;
        }
        return true;
    }
    return false;
}

// A built-in preset, validated once: its values then need no second check per call. Null for
// a name that is not one (a bundle file, or a mistake: the Python path handles and words both).
const Scenario* validated_preset(const py::object& preset_name) {
    static const Scenario bare = [] {
        const Scenario s;
        validate(s);
        return s;
    }();
    if (preset_name.is_none()) return &bare;
    Py_ssize_t size;
    const char* chars = PyUnicode_AsUTF8AndSize(preset_name.ptr(), &size);
    if (chars == nullptr) throw py::error_already_set();
    const std::string name(chars, static_cast<std::size_t>(size));
    static std::vector<std::pair<std::string, Scenario>> cache;  // GIL held: one thread at a time
    for (const auto& entry : cache)
        if (entry.first == name) return &entry.second;
    bool known = false;
    for (const auto& p : presets()) known = known || name == p.name;
    if (!known) return nullptr;
    Scenario s = preset(name);
    validate(s);
    cache.emplace_back(name, s);
    return &cache.back().second;
}

enum class Built { scenario, python_path, watched };

// The preset and then the keywords into `s`, validated; python_path where a value needs the
// full Python path (vectors, numpy integers, words for numbers, unknown names, bundle files: it
// also words the errors), watched where a name in the set `watched` (not null) was given. Each
// value is checked as it is set, in keyword order, and the preset's own values are valid, so
// only the conditions between values remain: the errors of validate() on the whole.
Built build_scenario(const py::object& preset_name, const py::dict& params, Scenario& s,
                     PyObject* watched = nullptr) {
    const Scenario* base = validated_preset(preset_name);
    if (base == nullptr) return Built::python_path;
    PyObject* rows = parameter_rows();
    PyObject* key;
    PyObject* value;
    Py_ssize_t pos = 0;
    if (watched != nullptr) {
        while (PyDict_Next(params.ptr(), &pos, &key, &value)) {
            const int found = PySet_Contains(watched, key);
            if (found < 0) throw py::error_already_set();
            if (found == 1) return Built::watched;
        }
        pos = 0;
    }
    s = *base;
    const auto& table = parameter_table();
    while (PyDict_Next(params.ptr(), &pos, &key, &value)) {
        if (!PyUnicode_Check(key)) return Built::python_path;
        if (value == Py_None) continue;
        if (PyObject* row = PyDict_GetItemWithError(rows, key)) {
            double v;
            if (!plain_number(value, v)) return Built::python_path;
            const ParameterInfo& p = table[static_cast<std::size_t>(PyLong_AsSsize_t(row))];
            check_parameter(p, v);
            s.*(p.member) = v;
            continue;
        }
        if (PyErr_Occurred()) throw py::error_already_set();
        if (!PyUnicode_Check(value)) return Built::python_path;
        Py_ssize_t size;
        const char* chars = PyUnicode_AsUTF8AndSize(key, &size);
        if (chars == nullptr) throw py::error_already_set();
        const std::string name(chars, static_cast<std::size_t>(size));
        if (name != "aero" && name != "contact" && name != "method") return Built::python_path;
        set_choice(s, name, py::cast<std::string>(value));
    }
    validate_relations(s);
    return Built::scenario;
}

py::object scenario_from(const py::object& preset_name, const py::dict& params) {
    Scenario s;
    if (build_scenario(preset_name, params, s) != Built::scenario) return py::none();
    return py::cast(s);
}

// A flown Flight for Python: the Flight when the ball landed, else the words for how the flight
// ended (FlightResult raises NoLandingError with them; the Flight is not needed).
py::object flown(std::unique_ptr<Flight> flight) {
    if (flight->result.status != Status::landed)
        return py::str(describe_end(flight->scenario, flight->result));
    return flight_object(std::move(flight));
}

py::object fly(const Scenario& s) {
    auto flight = std::make_unique<Flight>();
    flight->scenario = s;
    flight->result = interruptible_flight([&](CancelToken& cancel) { return simulate(s, 0.0, {}, &cancel, false); });
    return flown(std::move(flight));
}

// Fly the Flight's own scenario, which has passed validate().
py::object fly_validated(std::unique_ptr<Flight> flight) {
    const Scenario& s = flight->scenario;
    flight->result = interruptible_flight([&](CancelToken& cancel) { return simulate_validated(s, &cancel, false); });
    return flown(std::move(flight));
}

// simulate()'s common case in one call: the scenario built and validated in the Flight itself,
// then flown; None where a value needs the Python path, NotImplemented (nothing flown) where a
// name in `watched` was given (one whose effect depends on the model or method: Python decides).
py::object fly_from(const py::object& preset_name, const py::dict& params, const py::object& watched) {
    auto flight = std::make_unique<Flight>();
    switch (build_scenario(preset_name, params, flight->scenario, watched.is_none() ? nullptr : watched.ptr())) {
        case Built::python_path: return py::none();
        case Built::watched: return py::reinterpret_borrow<py::object>(Py_NotImplemented);
        case Built::scenario: break;
    }
    return fly_validated(std::move(flight));
}

// Steps of a Python-held stepper, with the GIL released and Ctrl-C checked every step.
template <class F>
void stepping(FlightStepper& f, F&& steps) {
    interruptible([&](CancelToken& cancel) {
        struct Detach {
            FlightStepper& f;
            ~Detach() { f.set_cancel(nullptr); }
        } detach{f};
        f.set_cancel(&cancel);
        steps();
    });
}

}  // namespace

void register_flight(py::module_& m) {
    flight_type = make_flight_type();
    m.add_object("Flight", py::reinterpret_borrow<py::object>(reinterpret_cast<PyObject*>(flight_type)));

    m.def("scenario_from", &scenario_from, py::arg("preset"), py::arg("params"),
          "The preset with the keyword parameters set and validated, or None when a value needs "
          "the Python path (vectors, numpy integers, unknown names).");
    m.def("fly", &fly, py::arg("scenario"),
          "Integrate one flight (samples at every step): a Flight whose values are made on access "
          "when the ball landed, else the words for how the flight ended.");
    m.def("fly_from", &fly_from, py::arg("preset"), py::arg("params"), py::arg("watched") = py::none(),
          "scenario_from() and fly() in one call; None when a value needs the Python path, "
          "NotImplemented (nothing flown) when a name in the set `watched` was given.");
    m.def(
        "fly_launch",
        [](const Scenario& base, py::object speed, py::object angle, py::object spin,
           py::object azimuth, py::object height, bool validated) {
            static const ParameterInfo* const rows[5] = {&numeric_row("speed"), &numeric_row("angle"),
                                                         &numeric_row("spin"), &numeric_row("azimuth"),
                                                         &numeric_row("height")};
            auto flight = std::make_unique<Flight>();
            Scenario& s = flight->scenario;
            s = base;
            auto set = [&](int which, const py::object& value) {
                const ParameterInfo& p = *rows[which];
                const char* name = p.name;
                if (value.is_none()) return;
                double v;
                if (!plain_number(value.ptr(), v)) {
                    if (PyBool_Check(value.ptr()) || !PyNumber_Check(value.ptr()))
                        throw py::value_error(std::string(name) + " = " +
                                              py::cast<std::string>(py::repr(value)) +
                                              " is not a number");
                    v = py::cast<double>(value);
                }
                check_parameter(p, v);
                s.*p.member = v;
            };
            set(0, speed);
            set(1, angle);
            set(2, spin);
            set(3, azimuth);
            set(4, height);
            // A base that has passed validate() needs only the conditions between values checked
            // again (each new value was checked as it was set), as in build_scenario.
            if (validated)
                validate_relations(s);
            else
                validate(s);
            return fly_validated(std::move(flight));
        },
        py::arg("scenario"), py::arg("speed") = py::none(), py::arg("angle") = py::none(),
        py::arg("spin") = py::none(), py::arg("azimuth") = py::none(), py::arg("height") = py::none(),
        py::arg("validated") = false,
        "fly() of a copy of the scenario with new launch values (range-checked); validated: the "
        "scenario has passed validate() (Simulator's).");
    m.def(
        "time_simulate",
        [](const Scenario& s, std::size_t calls) {
            // Seconds per core simulate() call as fly_from() makes it (the scenario validated
            // once, message and coefficients left to first access): the integration a Python
            // call wraps.
            validate(s);
            const std::clock_t t0 = std::clock();  // CPU time: the machine may be shared
            for (std::size_t i = 0; i < calls; ++i) {
                const FlightResult r = simulate_validated(s, nullptr, false);
                if (r.status == Status::in_flight) throw std::runtime_error("time_simulate");
            }
            const std::clock_t t1 = std::clock();
            return static_cast<double>(t1 - t0) / CLOCKS_PER_SEC / static_cast<double>(calls);
        },
        py::arg("scenario"), py::arg("calls") = 1000, py::call_guard<py::gil_scoped_release>());

    m.def(
        "simulate",
        [](const Scenario& s, double output_step, const std::vector<std::pair<Vec3, Vec3>>& planes) {
            std::vector<Plane> ps;
            for (const auto& p : planes) ps.push_back({p.first, p.second});
            const FlightResult r = interruptible(
                [&](CancelToken& cancel) { return simulate(s, output_step, ps, &cancel); });
            return result_to_python(r, s);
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
        .def("advance_to", [](FlightStepper& f, double t) { stepping(f, [&] { f.advance_to(t); }); },
             py::arg("t"))
        .def("run", [](FlightStepper& f) { stepping(f, [&] { f.run(); }); })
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
