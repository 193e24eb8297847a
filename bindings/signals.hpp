// Ctrl-C while the core computes. Python runs signal handlers only between bytecodes, so a long
// C++ call with the GIL released would ignore SIGINT until it returned. The core polls a
// CancelToken; here the token's poll takes the GIL back briefly on the calling thread and runs
// the pending signal handlers (PyErr_CheckSignals). When one raises (KeyboardInterrupt), the core
// throws Cancelled, and the Python error set by the handler is raised in its place.
#pragma once

#include <pybind11/pybind11.h>

#include <chrono>
#include <utility>

#include "spinflight/cancel.hpp"

namespace spinflight::python {

// A token whose poll checks Python's signals; for a computation on the calling thread, with the
// GIL released (the poll takes it for a moment every 50 ms).
inline CancelToken::Poll signal_poll() {
    return [] {
        pybind11::gil_scoped_acquire gil;
        return PyErr_CheckSignals() != 0;
    };
}

// Run `body` with the GIL released; Ctrl-C (any signal handler that raises) stops it within a
// step of the core and raises that exception. `body` takes the CancelToken& to pass to the core.
template <class Body>
auto interruptible(Body&& body) {
    CancelToken token(signal_poll());
    try {
        pybind11::gil_scoped_release release;
        return std::forward<Body>(body)(token);
    } catch (const Cancelled&) {
        // The GIL is held again here; the handler's exception is pending.
        if (PyErr_Occurred()) throw pybind11::error_already_set();
        PyErr_SetNone(PyExc_KeyboardInterrupt);
        throw pybind11::error_already_set();
    }
}

// interruptible() for one flight on the calling thread, which keeps the GIL for its first
// stretch: most flights end within it, and giving the GIL up and taking it back costs as much as
// a tenth of a short flight. The core polls the token every 64 steps (every 64 checks); the
// first poll gives the GIL up (other Python threads then wait at most those steps, tens of
// microseconds), and from then on the signals are checked every 50 ms, as interruptible() does.
template <class Body>
auto interruptible_flight(Body&& body) {
    using clock = std::chrono::steady_clock;
    struct Released {
        PyThreadState* state = nullptr;
        void take_back() {
            if (state != nullptr) PyEval_RestoreThread(state);
            state = nullptr;
        }
        ~Released() { take_back(); }  // before any exception leaves for Python
    } released;
    clock::time_point next_check{};
    auto poll = [&]() -> bool {
        const clock::time_point now = clock::now();
        if (released.state == nullptr) {
            released.state = PyEval_SaveThread();
            next_check = now + std::chrono::milliseconds(50);
            return false;
        }
        if (now < next_check) return false;
        next_check = now + std::chrono::milliseconds(50);
        PyEval_RestoreThread(released.state);
        const bool raised = PyErr_CheckSignals() != 0;
        released.state = PyEval_SaveThread();
        return raised;
    };
    CancelToken token(CancelToken::Poll(poll), clock::duration::zero());
    try {
        return std::forward<Body>(body)(token);
    } catch (const Cancelled&) {
        released.take_back();  // the handler's exception is pending on this thread
        if (PyErr_Occurred()) throw pybind11::error_already_set();
        PyErr_SetNone(PyExc_KeyboardInterrupt);
        throw pybind11::error_already_set();
    }
}

}  // namespace spinflight::python
