// FMI 2.0 interface of spinflight, co-simulation and Model Exchange in one binary: the instance,
// the call-sequence checks of the FMI 2.0 state machines (sections 3.2.3 and 4.2.4 of the
// standard), logging and the FMU state. The model itself is in model.cpp; nothing here knows
// about physics.
//
// No globals: every value lives in the instance or in an FMU state object. No exception leaves
// an fmi2 function; every failure is an fmi2Error with a logged message.
#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "fmi2Functions.h"
#include "model.hpp"
#include "model_description.hpp"
#include "serialization.hpp"
#include "spinflight/parameters.hpp"
#include "variables.hpp"

namespace {

using spinflight::fmu::Causality;
using spinflight::fmu::Interface;
using spinflight::fmu::Model;
using spinflight::fmu::ModelError;
using spinflight::fmu::Type;
using spinflight::fmu::Var;
using spinflight::fmu::Variable;

// States of the FMI 2.0 state machines (co-simulation and Model Exchange), as bits so that a call
// lists where it is allowed. A step never stays in progress (no asynchronous steps), so that state
// is absent. Instantiated, InitializationMode, Terminated, Error and Fatal are common to both;
// the step states are co-simulation's, EventMode and ContinuousTimeMode Model Exchange's.
enum FmiState : unsigned {
    instantiated = 1u << 0,
    initialization_mode = 1u << 1,
    step_complete = 1u << 2,
    step_failed = 1u << 3,
    step_canceled = 1u << 4,
    terminated = 1u << 5,
    error = 1u << 6,
    fatal = 1u << 7,
    event_mode = 1u << 8,
    continuous_time_mode = 1u << 9,
};

const char* state_name(unsigned s) {
    switch (s) {
        case instantiated: return "Instantiated";
        case initialization_mode: return "InitializationMode";
        case step_complete: return "StepComplete";
        case step_failed: return "StepFailed";
        case step_canceled: return "StepCanceled";
        case terminated: return "Terminated";
        case error: return "Error";
        case fatal: return "Fatal";
        case event_mode: return "EventMode";
        case continuous_time_mode: return "ContinuousTimeMode";
    }
    return "unknown";
}

// Where each group of calls is allowed (FMI 2.0, tables in sections 3.2.3 and 4.2.4).
constexpr unsigned any_but_fatal = instantiated | initialization_mode | step_complete |
                                   step_failed | step_canceled | terminated | error | event_mode |
                                   continuous_time_mode;
constexpr unsigned may_get = initialization_mode | step_complete | step_failed | step_canceled |
                             terminated | error | event_mode | continuous_time_mode;
// Reals (the wind inputs) may be set in continuous time; Integers and Booleans only at events.
constexpr unsigned may_set = instantiated | initialization_mode | step_complete | event_mode |
                             continuous_time_mode;
constexpr unsigned may_set_discrete = instantiated | initialization_mode | step_complete |
                                      event_mode;
constexpr unsigned running = step_complete | step_failed | step_canceled | terminated | error |
                             event_mode | continuous_time_mode;
// Model Exchange only.
constexpr unsigned may_get_states = initialization_mode | event_mode | continuous_time_mode |
                                    terminated | error;
constexpr unsigned may_get_derivatives = event_mode | continuous_time_mode | terminated | error;
constexpr unsigned may_get_nominals = instantiated | event_mode | continuous_time_mode |
                                      terminated | error;
constexpr unsigned may_query_status = step_complete | step_failed | terminated;
constexpr unsigned may_get_output_derivatives =
    step_complete | step_failed | step_canceled | terminated | error;

constexpr std::uint64_t instance_magic = 0x7370696e666c6931ULL;  // "spinfli1"
constexpr std::uint64_t snapshot_magic = 0x7370696e666c7331ULL;  // "spinfls1"
constexpr char state_magic[4] = {'S', 'F', 'M', 'U'};
constexpr std::uint32_t state_version = 1;

struct Instance {
    std::uint64_t magic = instance_magic;
    std::string name;
    fmi2CallbackFunctions callbacks;
    bool logging_on = false;
    bool log_errors = true, log_discards = true, log_events = true;  // categories
    unsigned state = instantiated;
    Interface interface = Interface::co_simulation;
    Model model;
};

struct Snapshot {
    std::uint64_t magic = snapshot_magic;
    std::vector<char> bytes;
};

// The logger takes a printf format; our messages are passed as the format, so no '%' in them.
std::string printable(std::string text) {
    for (char& c : text)
        if (c == '%') c = '?';
    return text;
}

void log(const Instance& inst, fmi2Status status, const char* category, const std::string& text) {
    if (!inst.callbacks.logger) return;
    const bool is_event = status == fmi2OK;
    if (is_event && !(inst.logging_on && inst.log_events)) return;
    if (inst.logging_on) {
        if (status == fmi2Error && !inst.log_errors) return;
        if (status == fmi2Discard && !inst.log_discards) return;
    }
    const std::string message = printable(text);
    inst.callbacks.logger(inst.callbacks.componentEnvironment, inst.name.c_str(), status, category,
                          message.c_str());
}

Instance* as_instance(fmi2Component c) {
    auto* inst = static_cast<Instance*>(c);
    if (!inst || inst->magic != instance_magic) return nullptr;
    return inst;
}

// Run the body of an fmi2 call if the call is allowed in the instance's state (and, for the
// Model Exchange functions, by its interface); turn every failure into fmi2Error with a message
// and the Error state.
template <class Body>
fmi2Status guarded(fmi2Component c, const char* function, unsigned allowed, Body&& body,
                   bool model_exchange_only = false) {
    Instance* inst = as_instance(c);
    if (!inst) return fmi2Error;
    if (model_exchange_only && inst->interface != Interface::model_exchange) {
        log(*inst, fmi2Error, "logStatusError",
            std::string(function) +
                ": illegal call sequence: a Model Exchange function called on a co-simulation "
                "instance");
        if (inst->state != fatal) inst->state = error;
        return fmi2Error;
    }
    if (!(inst->state & allowed)) {
        log(*inst, fmi2Error, "logStatusError",
            std::string(function) + ": illegal call sequence: not allowed in state " +
                state_name(inst->state));
        if (inst->state != fatal) inst->state = error;
        return fmi2Error;
    }
    try {
        return body(*inst);
    } catch (const std::bad_alloc&) {
        log(*inst, fmi2Error, "logStatusError", std::string(function) + ": out of memory");
    } catch (const spinflight::InvalidParameter& e) {
        // The core names its own parameter; say which FMU variable that is.
        std::string variable = e.parameter();
        for (const Variable& v : spinflight::fmu::variables)
            if (e.parameter() == v.core) variable = v.name;
        log(*inst, fmi2Error, "logStatusError",
            std::string(function) + ": " + e.what() + " (FMU variable " + variable + ")");
    } catch (const std::exception& e) {
        log(*inst, fmi2Error, "logStatusError", std::string(function) + ": " + e.what());
    } catch (...) {
        log(*inst, fmi2Error, "logStatusError", std::string(function) + ": unexpected failure");
    }
    inst->state = error;
    return fmi2Error;
}

// The variable of a value reference, checked against the type the call handles.
Var variable_of(fmi2ValueReference vr, Type type) {
    if (vr >= spinflight::fmu::variable_count)
        throw ModelError("unknown value reference " + std::to_string(vr));
    const Var v = static_cast<Var>(vr);
    const Variable& row = spinflight::fmu::variable(v);
    if (row.type != type) {
        const char* expected = type == Type::real ? "Real" : type == Type::integer ? "Integer" : "Boolean";
        throw ModelError("value reference " + std::to_string(vr) + " (" + row.name +
                         ") is not of type " + expected);
    }
    return v;
}

void check_arrays(size_t n, const void* vr, const void* values) {
    if (n > 0 && (!vr || !values)) throw ModelError("null value-reference or value array");
}

// Model Exchange arrays: exactly the FMU's number of states or event indicators.
void check_count(const char* what, size_t n, size_t expected, const void* array) {
    if (n != expected)
        throw ModelError(std::string(what) + ": " + std::to_string(n) + " values, spinflight has " +
                         std::to_string(expected));
    if (!array) throw ModelError(std::string(what) + ": null array");
}

// Whether this variable may be set in the instance's state (FMI 2.0 causality rules).
void check_settable(const Instance& inst, Var v) {
    const Variable& row = spinflight::fmu::variable(v);
    if (row.causality == Causality::output)
        throw ModelError(std::string(row.name) + " is an output and cannot be set");
    if (row.causality == Causality::local)
        throw ModelError(std::string(row.name) + " is a state derivative and cannot be set");
    if (row.causality == Causality::parameter &&
        (inst.state & (step_complete | event_mode | continuous_time_mode)))
        throw ModelError(std::string(row.name) +
                         " is a fixed parameter: set it before fmi2ExitInitializationMode");
}

template <class Setter>
fmi2Status set_values(fmi2Component c, const char* function, const fmi2ValueReference vr[],
                      size_t nvr, const void* values, Type type, Setter&& set) {
    const unsigned allowed = type == Type::real ? may_set : may_set_discrete;
    return guarded(c, function, allowed, [&](Instance& inst) {
        check_arrays(nvr, vr, values);
        for (size_t i = 0; i < nvr; ++i) {
            const Var v = variable_of(vr[i], type);
            check_settable(inst, v);
            set(inst.model, v, i);
        }
        return fmi2OK;
    });
}

std::vector<char> serialize(const Instance& inst) {
    std::vector<char> bytes(state_magic, state_magic + sizeof state_magic);
    spinflight::fmu::Writer w(bytes);
    w.put<std::uint32_t>(state_version);
    w.put<std::uint64_t>(0);  // total size, filled in below
    w.put<std::uint32_t>(inst.state);
    inst.model.write(bytes);
    const std::uint64_t size = bytes.size();
    std::memcpy(bytes.data() + sizeof state_magic + sizeof(std::uint32_t), &size, sizeof size);
    return bytes;
}

struct Restored {
    unsigned state;
    Model model;
};

Restored deserialize(const char* data, size_t size) {
    if (!data || size < sizeof state_magic || std::memcmp(data, state_magic, sizeof state_magic) != 0)
        throw ModelError("not a serialised spinflight FMU state");
    spinflight::fmu::Reader r(data, size, sizeof state_magic);
    if (r.get<std::uint32_t>() != state_version)
        throw ModelError("the serialised FMU state has a different version");
    if (r.get<std::uint64_t>() != size)
        throw ModelError("the serialised FMU state has the wrong size");
    const unsigned state = r.get<std::uint32_t>();
    std::size_t offset = r.offset();
    Model model = Model::read(data, size, offset);
    if (offset != size) throw ModelError("the serialised FMU state has trailing bytes");
    const bool is_running = state & running;
    const bool before = state & (instantiated | initialization_mode);
    const bool me = model.interface() == Interface::model_exchange;
    const bool wrong_interface =
        (me && (state & (step_complete | step_failed | step_canceled))) ||
        (!me && (state & (event_mode | continuous_time_mode)));
    if (!(is_running || before) || (state & (state - 1)) != 0 ||
        is_running != model.initialized() || wrong_interface)
        throw ModelError("the serialised FMU state has an inconsistent instance state");
    return {state, std::move(model)};
}

Snapshot* as_snapshot(fmi2FMUstate s) {
    auto* snap = static_cast<Snapshot*>(s);
    if (!snap || snap->magic != snapshot_magic) throw ModelError("not an FMU state of spinflight");
    return snap;
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    return guarded(c, "fmi2SetDebugLogging", any_but_fatal, [&](Instance& inst) {
        if (nCategories > 0 && !categories) throw ModelError("null categories array");
        const bool on = loggingOn != fmi2False;
        if (nCategories == 0) {
            inst.logging_on = on;
            inst.log_errors = inst.log_discards = inst.log_events = true;
            return fmi2OK;
        }
        for (size_t i = 0; i < nCategories; ++i) {
            const std::string name = categories[i] ? categories[i] : "";
            if (name == "logStatusError") inst.log_errors = on;
            else if (name == "logStatusDiscard") inst.log_discards = on;
            else if (name == "logEvents") inst.log_events = on;
            else throw ModelError("unknown log category '" + name + "'");
        }
        if (on) inst.logging_on = true;
        return fmi2OK;
    });
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String /*fmuResourceLocation*/,
                              const fmi2CallbackFunctions* functions, fmi2Boolean /*visible*/,
                              fmi2Boolean loggingOn) {
    if (!functions || !functions->logger) return nullptr;
    const char* name = instanceName && *instanceName ? instanceName : "spinflight";
    auto refuse = [&](const std::string& why) -> fmi2Component {
        const std::string message = printable("fmi2Instantiate: " + why);
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          message.c_str());
        return nullptr;
    };
    try {
        if (!instanceName || !*instanceName) return refuse("instanceName must be a non-empty string");
        if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange)
            return refuse("fmuType = " + std::to_string(static_cast<int>(fmuType)) +
                          " is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)");
        const std::string guid = spinflight::fmu::model_guid();
        if (!fmuGUID || guid != fmuGUID)
            return refuse("GUID " + std::string(fmuGUID ? fmuGUID : "(null)") +
                          " does not match this binary's " + guid +
                          ": the modelDescription.xml belongs to a different build");
        auto* inst = new Instance();
        inst->interface = fmuType == fmi2ModelExchange ? Interface::model_exchange
                                                       : Interface::co_simulation;
        inst->model = Model(inst->interface);
        inst->name = instanceName;
        inst->callbacks = *functions;
        inst->logging_on = loggingOn != fmi2False;
        return inst;
    } catch (const std::exception& e) {
        return refuse(e.what());
    } catch (...) {
        return refuse("unexpected failure");
    }
}

void fmi2FreeInstance(fmi2Component c) {
    Instance* inst = as_instance(c);
    if (!inst) return;
    inst->magic = 0;
    delete inst;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean /*toleranceDefined*/,
                               fmi2Real /*tolerance*/, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    // RK4 runs at solver_step; a tolerance does not apply to a fixed-step method.
    return guarded(c, "fmi2SetupExperiment", instantiated, [&](Instance& inst) {
        if (stopTimeDefined && !(stopTime >= startTime))
            throw ModelError("stopTime = " + spinflight::fmu::format_real(stopTime) +
                             " s is before startTime = " +
                             spinflight::fmu::format_real(startTime) + " s");
        inst.model.set_start_time(startTime);
        return fmi2OK;
    });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return guarded(c, "fmi2EnterInitializationMode", instantiated, [](Instance& inst) {
        inst.state = initialization_mode;
        return fmi2OK;
    });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return guarded(c, "fmi2ExitInitializationMode", initialization_mode, [](Instance& inst) {
        inst.model.initialize();
        // Model Exchange continues with the initial event iteration.
        inst.state = inst.interface == Interface::model_exchange ? event_mode : step_complete;
        return fmi2OK;
    });
}

fmi2Status fmi2Terminate(fmi2Component c) {
    constexpr unsigned allowed = step_complete | step_failed | event_mode | continuous_time_mode;
    return guarded(c, "fmi2Terminate", allowed, [](Instance& inst) {
        inst.state = terminated;
        return fmi2OK;
    });
}

fmi2Status fmi2Reset(fmi2Component c) {
    return guarded(c, "fmi2Reset", any_but_fatal, [](Instance& inst) {
        inst.model = Model(inst.interface);
        inst.state = instantiated;
        return fmi2OK;
    });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    return guarded(c, "fmi2GetReal", may_get, [&](Instance& inst) {
        check_arrays(nvr, vr, value);
        for (size_t i = 0; i < nvr; ++i) value[i] = inst.model.get_real(variable_of(vr[i], Type::real));
        return fmi2OK;
    });
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    return guarded(c, "fmi2GetInteger", may_get, [&](Instance& inst) {
        check_arrays(nvr, vr, value);
        for (size_t i = 0; i < nvr; ++i)
            value[i] = inst.model.get_integer(variable_of(vr[i], Type::integer));
        return fmi2OK;
    });
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    return guarded(c, "fmi2GetBoolean", may_get, [&](Instance& inst) {
        check_arrays(nvr, vr, value);
        for (size_t i = 0; i < nvr; ++i)
            value[i] = inst.model.get_boolean(variable_of(vr[i], Type::boolean)) ? fmi2True : fmi2False;
        return fmi2OK;
    });
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    return guarded(c, "fmi2GetString", may_get, [&](Instance&) {
        check_arrays(nvr, vr, value);
        if (nvr > 0) throw ModelError("unknown value reference " + std::to_string(vr[0]) +
                                      " (spinflight has no String variables)");
        return fmi2OK;
    });
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    return set_values(c, "fmi2SetReal", vr, nvr, value, Type::real,
                      [&](Model& m, Var v, size_t i) { m.set_real(v, value[i]); });
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    return set_values(c, "fmi2SetInteger", vr, nvr, value, Type::integer,
                      [&](Model& m, Var v, size_t i) { m.set_integer(v, value[i]); });
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    return set_values(c, "fmi2SetBoolean", vr, nvr, value, Type::boolean,
                      [&](Model& m, Var v, size_t i) { m.set_boolean(v, value[i] != fmi2False); });
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    return guarded(c, "fmi2SetString", may_set, [&](Instance&) {
        check_arrays(nvr, vr, value);
        if (nvr > 0) throw ModelError("unknown value reference " + std::to_string(vr[0]) +
                                      " (spinflight has no String variables)");
        return fmi2OK;
    });
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
    return guarded(c, "fmi2GetFMUstate", any_but_fatal, [&](Instance& inst) {
        if (!FMUstate) throw ModelError("null FMUstate pointer");
        std::vector<char> bytes = serialize(inst);
        if (*FMUstate) {
            as_snapshot(*FMUstate)->bytes = std::move(bytes);  // reuse the importer's object
        } else {
            auto* snap = new Snapshot();
            snap->bytes = std::move(bytes);
            *FMUstate = snap;
        }
        return fmi2OK;
    });
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    return guarded(c, "fmi2SetFMUstate", any_but_fatal, [&](Instance& inst) {
        const Snapshot* snap = as_snapshot(FMUstate);
        Restored r = deserialize(snap->bytes.data(), snap->bytes.size());
        if (r.model.interface() != inst.interface)
            throw ModelError(inst.interface == Interface::model_exchange
                                 ? "the FMU state is from a co-simulation instance; this one is Model Exchange"
                                 : "the FMU state is from a Model Exchange instance; this one is co-simulation");
        inst.model = std::move(r.model);
        inst.state = r.state;
        return fmi2OK;
    });
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
    return guarded(c, "fmi2FreeFMUstate", any_but_fatal, [&](Instance&) {
        if (!FMUstate || !*FMUstate) return fmi2OK;
        Snapshot* snap = as_snapshot(*FMUstate);
        snap->magic = 0;
        delete snap;
        *FMUstate = nullptr;
        return fmi2OK;
    });
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size) {
    return guarded(c, "fmi2SerializedFMUstateSize", any_but_fatal, [&](Instance&) {
        if (!size) throw ModelError("null size pointer");
        *size = as_snapshot(FMUstate)->bytes.size();
        return fmi2OK;
    });
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    return guarded(c, "fmi2SerializeFMUstate", any_but_fatal, [&](Instance&) {
        const Snapshot* snap = as_snapshot(FMUstate);
        if (!serializedState) throw ModelError("null buffer");
        if (size < snap->bytes.size())
            throw ModelError("buffer of " + std::to_string(size) + " bytes is too small for " +
                             std::to_string(snap->bytes.size()));
        std::memcpy(serializedState, snap->bytes.data(), snap->bytes.size());
        return fmi2OK;
    });
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate* FMUstate) {
    return guarded(c, "fmi2DeSerializeFMUstate", any_but_fatal, [&](Instance&) {
        if (!FMUstate) throw ModelError("null FMUstate pointer");
        deserialize(serializedState, size);  // reject a bad state now, not when it is set
        auto* snap = new Snapshot();
        snap->bytes.assign(serializedState, serializedState + size);
        if (*FMUstate) {
            Snapshot* old = as_snapshot(*FMUstate);
            old->magic = 0;
            delete old;
        }
        *FMUstate = snap;
        return fmi2OK;
    });
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,
                                        const fmi2ValueReference[], size_t, const fmi2Real[],
                                        fmi2Real[]) {
    return guarded(c, "fmi2GetDirectionalDerivative", may_get, [](Instance&) -> fmi2Status {
        throw ModelError("directional derivatives are not provided (providesDirectionalDerivative=false)");
    });
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                       const fmi2Integer[], const fmi2Real[]) {
    return guarded(c, "fmi2SetRealInputDerivatives", may_set, [](Instance&) -> fmi2Status {
        throw ModelError("input derivatives are not used (canInterpolateInputs=false)");
    });
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                        const fmi2Integer[], fmi2Real[]) {
    return guarded(c, "fmi2GetRealOutputDerivatives", may_get_output_derivatives,
                   [](Instance&) -> fmi2Status {
                       throw ModelError("output derivatives are not provided (maxOutputDerivativeOrder=0)");
                   });
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean /*noSetFMUStatePriorToCurrentPoint*/) {
    return guarded(c, "fmi2DoStep", step_complete, [&](Instance& inst) {
        const bool was_landed = inst.model.get_boolean(Var::landed);
        const auto outcome = inst.model.do_step(currentCommunicationPoint, communicationStepSize);
        if (outcome == spinflight::fmu::StepOutcome::did_not_land) {
            log(inst, fmi2Discard, "logStatusDiscard", "fmi2DoStep: " + inst.model.describe_end());
            inst.state = step_failed;
            return fmi2Discard;
        }
        if (!was_landed && inst.model.get_boolean(Var::landed))
            log(inst, fmi2OK, "logEvents", "ground contact: " + inst.model.describe_end());
        return fmi2OK;
    });
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    // Steps are synchronous: there is never a step in progress to cancel.
    return guarded(c, "fmi2CancelStep", 0u, [](Instance&) { return fmi2Error; });
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status* value) {
    return guarded(c, "fmi2GetStatus", may_query_status, [&](Instance&) {
        if (!value) throw ModelError("null value pointer");
        return fmi2Discard;  // only meaningful for asynchronous steps
    });
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
    return guarded(c, "fmi2GetRealStatus", may_query_status, [&](Instance& inst) {
        if (!value) throw ModelError("null value pointer");
        if (s != fmi2LastSuccessfulTime) return fmi2Discard;
        *value = inst.model.time();
        return fmi2OK;
    });
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer* value) {
    return guarded(c, "fmi2GetIntegerStatus", may_query_status, [&](Instance&) {
        if (!value) throw ModelError("null value pointer");
        return fmi2Discard;
    });
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
    return guarded(c, "fmi2GetBooleanStatus", may_query_status, [&](Instance& inst) {
        if (!value) throw ModelError("null value pointer");
        if (s != fmi2Terminated) return fmi2Discard;
        // The slave asks to end the simulation only when a flight did not land by max_time.
        *value = inst.state == step_failed ? fmi2True : fmi2False;
        return fmi2OK;
    });
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String* value) {
    return guarded(c, "fmi2GetStringStatus", may_query_status, [&](Instance&) {
        if (!value) throw ModelError("null value pointer");
        return fmi2Discard;
    });
}

// ---- Model Exchange ------------------------------------------------------------------------

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    return guarded(
        c, "fmi2EnterEventMode", event_mode | continuous_time_mode,
        [](Instance& inst) {
            inst.state = event_mode;
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* eventInfo) {
    return guarded(
        c, "fmi2NewDiscreteStates", event_mode,
        [&](Instance& inst) {
            if (!eventInfo) throw ModelError("null eventInfo pointer");
            const spinflight::fmu::EventUpdate u = inst.model.update_discrete_states();
            eventInfo->newDiscreteStatesNeeded = fmi2False;
            eventInfo->terminateSimulation = u.terminate ? fmi2True : fmi2False;
            eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
            eventInfo->valuesOfContinuousStatesChanged = u.states_changed ? fmi2True : fmi2False;
            eventInfo->nextEventTimeDefined = u.next_time_defined ? fmi2True : fmi2False;
            eventInfo->nextEventTime = u.next_time;
            if (u.landed_now)
                log(inst, fmi2OK, "logEvents", "ground contact: " + inst.model.describe_end());
            if (u.terminate)
                log(inst, fmi2Warning, "logEvents",
                    "fmi2NewDiscreteStates: " + inst.model.describe_end() + "; terminating");
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    return guarded(
        c, "fmi2EnterContinuousTimeMode", event_mode,
        [](Instance& inst) {
            inst.state = continuous_time_mode;
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean /*noSetFMUStatePriorToCurrentPoint*/,
                                       fmi2Boolean* enterEventMode, fmi2Boolean* terminateSimulation) {
    return guarded(
        c, "fmi2CompletedIntegratorStep", continuous_time_mode,
        [&](Instance& inst) {
            if (!enterEventMode || !terminateSimulation) throw ModelError("null result pointer");
            // The event indicator locates the contact; an integrator that stepped below the
            // ground without noticing is asked for an event all the same.
            double z = 0.0;
            inst.model.get_event_indicators(&z);
            *enterEventMode = !inst.model.landed() && z < 0.0 ? fmi2True : fmi2False;
            *terminateSimulation = fmi2False;
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    return guarded(
        c, "fmi2SetTime", event_mode | continuous_time_mode,
        [&](Instance& inst) {
            inst.model.set_time(time);
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    return guarded(
        c, "fmi2SetContinuousStates", continuous_time_mode,
        [&](Instance& inst) {
            check_count("continuous states", nx, spinflight::fmu::state_count, x);
            inst.model.set_states(x);
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    return guarded(
        c, "fmi2GetDerivatives", may_get_derivatives,
        [&](Instance& inst) {
            check_count("derivatives", nx, spinflight::fmu::state_count, derivatives);
            inst.model.get_derivatives(derivatives);
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    return guarded(
        c, "fmi2GetEventIndicators", may_get_states,
        [&](Instance& inst) {
            check_count("event indicators", ni, spinflight::fmu::event_indicator_count,
                        eventIndicators);
            inst.model.get_event_indicators(eventIndicators);
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    return guarded(
        c, "fmi2GetContinuousStates", may_get_states,
        [&](Instance& inst) {
            check_count("continuous states", nx, spinflight::fmu::state_count, x);
            inst.model.get_states(x);
            return fmi2OK;
        },
        true);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    return guarded(
        c, "fmi2GetNominalsOfContinuousStates", may_get_nominals,
        [&](Instance&) {
            check_count("nominals", nx, spinflight::fmu::state_count, x_nominal);
            // No nominal attributes are declared: the FMI default, 1 (m and m/s).
            for (size_t i = 0; i < nx; ++i) x_nominal[i] = 1.0;
            return fmi2OK;
        },
        true);
}

}  // extern "C"
