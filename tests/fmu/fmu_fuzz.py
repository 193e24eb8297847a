"""Random FMI call sequences against the FMU binary, through ctypes (run as a separate process).

    python fmu_fuzz.py BINARY.so GUID SEED CALLS

Calls every fmi2 function (co-simulation and Model Exchange) in random order with random (also
NaN, infinite, null, out-of-range) arguments on a few instances of either interface, then frees
everything. The process must end normally: any return
status is fine, a crash is not. Pointers passed are always NULL or ones the FMU returned.
"""

from __future__ import annotations

import ctypes as C
import math
import random
import sys

REAL, INT, BOOL = C.c_double, C.c_int, C.c_int
VR = C.c_uint
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class EventInfo(C.Structure):
    _fields_ = [("newDiscreteStatesNeeded", BOOL), ("terminateSimulation", BOOL),
                ("nominalsOfContinuousStatesChanged", BOOL), ("valuesOfContinuousStatesChanged", BOOL),
                ("nextEventTimeDefined", BOOL), ("nextEventTime", REAL)]


class Callbacks(C.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", C.c_void_p)]


def main(so: str, guid: str, seed: int, calls: int) -> None:
    lib = C.CDLL(so)
    libc = C.CDLL(None)
    libc.calloc.restype = C.c_void_p
    libc.calloc.argtypes = [C.c_size_t, C.c_size_t]
    libc.free.argtypes = [C.c_void_p]
    messages = []
    logger = LOGGER(lambda env, name, status, cat, msg: messages.append(msg))
    callbacks = Callbacks(logger, ALLOC(lambda n, s: libc.calloc(n, s)), FREE(lambda p: libc.free(p)),
                          STEP_FINISHED(0), None)

    lib.fmi2Instantiate.restype = C.c_void_p
    lib.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_void_p, C.c_int, C.c_int]
    for name in ("fmi2FreeInstance",):
        getattr(lib, name).argtypes = [C.c_void_p]
    rng = random.Random(seed)
    instances: list[int] = []
    states: list[C.c_void_p] = []
    times: dict[int, float] = {}
    model_exchange: dict[int, bool] = {}
    steps_done = 0
    me_done = 0  # successful Model Exchange calls

    def real() -> float:
        return rng.choice([0.0, -1.0, 1e-3, 0.01, 0.5, 26.0, 3200.0, 1e300, -1e300, math.nan, math.inf,
                           -math.inf, rng.uniform(-100, 100)])

    def vr_array(n: int):
        return (VR * n)(*[rng.choice([rng.randrange(0, 48), rng.randrange(0, 2**32)]) for _ in range(n)])

    def inst() -> int | None:
        if instances and rng.random() < 0.95:
            return rng.choice(instances)
        return None

    def state_ptr():
        if states and rng.random() < 0.8:
            return rng.choice(states)
        return C.c_void_p(None)

    def maybe_null(array):
        return None if rng.random() < 0.05 else array

    for _ in range(calls):
        op = rng.randrange(34)
        c = inst()
        n = rng.randrange(0, 5)
        if op == 0 and len(instances) < 4:
            g = guid.encode() if rng.random() < 0.9 else b"{wrong}"
            cb = C.byref(callbacks) if rng.random() < 0.95 else None
            kind = rng.choice([1, 1, 0, 0, 7])
            h = lib.fmi2Instantiate(b"fuzz", kind, g, b"", cb, 0, rng.randrange(2))
            if h:
                instances.append(h)
                times[h] = 0.0
                model_exchange[h] = kind == 0
        elif op == 1 and instances and rng.random() < 0.2:
            h = instances.pop(rng.randrange(len(instances)))
            lib.fmi2FreeInstance(C.c_void_p(h))
        elif op == 2:
            lib.fmi2SetupExperiment(C.c_void_p(c), rng.randrange(2), REAL(real()), REAL(rng.choice([0.0, real()])),
                                    rng.randrange(2), REAL(real()))
        elif op == 3:
            lib.fmi2EnterInitializationMode(C.c_void_p(c))
        elif op == 4:
            lib.fmi2ExitInitializationMode(C.c_void_p(c))
        elif op == 5:
            t = times.get(c, 0.0) if c is not None and rng.random() < 0.8 else real()
            h = rng.choice([0.01, 0.0037, 0.0, 0.3, real()])
            status = lib.fmi2DoStep(C.c_void_p(c), REAL(t), REAL(h), 1)
            if status == 0 and c is not None:
                times[c] = t + h
                steps_done += 1
        elif op == 6:
            lib.fmi2SetReal(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null((REAL * n)(*[real() for _ in range(n)])))
        elif op == 7:
            lib.fmi2GetReal(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null((REAL * n)()))
        elif op == 8:
            values = (INT * n)(*[rng.choice([0, 1, 2, 3, -5, 2**31 - 1]) for _ in range(n)])
            lib.fmi2SetInteger(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null(values))
        elif op == 9:
            lib.fmi2GetInteger(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null((INT * n)()))
        elif op == 10:
            values = (BOOL * n)(*[rng.choice([0, 1, 7]) for _ in range(n)])
            lib.fmi2SetBoolean(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null(values))
        elif op == 11:
            lib.fmi2GetBoolean(C.c_void_p(c), maybe_null(vr_array(n)), C.c_size_t(n), maybe_null((BOOL * n)()))
        elif op == 12:
            lib.fmi2Terminate(C.c_void_p(c))
        elif op == 13:
            lib.fmi2Reset(C.c_void_p(c))
            if c is not None:
                times[c] = 0.0
        elif op == 14:
            s = C.c_void_p(None)
            if lib.fmi2GetFMUstate(C.c_void_p(c), C.byref(s)) == 0 and s.value:
                states.append(s)
        elif op == 15:
            lib.fmi2SetFMUstate(C.c_void_p(c), state_ptr())
        elif op == 16 and states and rng.random() < 0.3:
            s = states.pop(rng.randrange(len(states)))
            lib.fmi2FreeFMUstate(C.c_void_p(c), C.byref(s))
            if c is None:  # the call was refused: free it with an instance
                if instances:
                    lib.fmi2FreeFMUstate(C.c_void_p(instances[0]), C.byref(s))
                else:
                    states.append(s)
        elif op == 17:
            s = state_ptr()
            size = C.c_size_t(0)
            if lib.fmi2SerializedFMUstateSize(C.c_void_p(c), s, C.byref(size)) == 0:
                buf = (C.c_char * size.value)()
                cut = size.value if rng.random() < 0.7 else rng.randrange(0, size.value + 1)
                lib.fmi2SerializeFMUstate(C.c_void_p(c), s, buf, C.c_size_t(cut))
                data = bytearray(buf.raw)
                if data and rng.random() < 0.5:  # damage it
                    i = rng.randrange(len(data))
                    data[i] = rng.randrange(256)
                length = len(data) if rng.random() < 0.8 else rng.randrange(0, len(data) + 1)
                raw = (C.c_char * max(len(data), 1)).from_buffer_copy(bytes(data) or b"\0")
                out = C.c_void_p(None)
                if lib.fmi2DeSerializeFMUstate(C.c_void_p(c), raw, C.c_size_t(length), C.byref(out)) == 0 and out.value:
                    states.append(out)
        elif op == 18:
            lib.fmi2SetDebugLogging(C.c_void_p(c), rng.randrange(2), C.c_size_t(0), None)
        elif op == 19:
            value = REAL(0.0)
            lib.fmi2GetRealStatus(C.c_void_p(c), rng.randrange(4), C.byref(value) if rng.random() < 0.9 else None)
        elif op == 20:
            value = BOOL(0)
            lib.fmi2GetBooleanStatus(C.c_void_p(c), rng.randrange(4), C.byref(value) if rng.random() < 0.9 else None)
        elif op == 21:
            lib.fmi2CancelStep(C.c_void_p(c))
        elif op == 22:
            lib.fmi2EnterEventMode(C.c_void_p(c))
        elif op == 23:
            info = EventInfo()
            me_done += lib.fmi2NewDiscreteStates(C.c_void_p(c), C.byref(info) if rng.random() < 0.95 else None) == 0
        elif op == 24:
            lib.fmi2EnterContinuousTimeMode(C.c_void_p(c))
        elif op == 25:
            a, b = BOOL(0), BOOL(0)
            lib.fmi2CompletedIntegratorStep(C.c_void_p(c), rng.randrange(2), C.byref(a) if rng.random() < 0.95 else None,
                                            C.byref(b))
        elif op == 26:
            lib.fmi2SetTime(C.c_void_p(c), REAL(rng.choice([times.get(c, 0.0) + 0.01, real()])))
        elif op == 27:
            k = rng.choice([6, 6, 6, n, 7])
            values = [rng.choice([0.0, 1.0, 0.03, -0.01, 20.0, real()]) for _ in range(k)]
            me_done += lib.fmi2SetContinuousStates(C.c_void_p(c), maybe_null((REAL * k)(*values)), C.c_size_t(k)) == 0
        elif op == 28:
            k = rng.choice([6, 6, 1, n])
            function = rng.choice(["fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
                                   "fmi2GetNominalsOfContinuousStates"])
            me_done += getattr(lib, function)(C.c_void_p(c), maybe_null((REAL * max(k, 1))()), C.c_size_t(k)) == 0
        elif op >= 29 and c is not None:
            # A proper start, so that the random calls also reach a running flight (and, for a
            # Model Exchange instance, continuous-time mode).
            lib.fmi2Reset(C.c_void_p(c))
            lib.fmi2SetupExperiment(C.c_void_p(c), 0, REAL(0.0), REAL(0.0), 0, REAL(0.0))
            lib.fmi2EnterInitializationMode(C.c_void_p(c))
            lib.fmi2ExitInitializationMode(C.c_void_p(c))
            info = EventInfo()
            if model_exchange.get(c) and lib.fmi2NewDiscreteStates(C.c_void_p(c), C.byref(info)) == 0:
                lib.fmi2EnterContinuousTimeMode(C.c_void_p(c))
            times[c] = 0.0

    while states:
        s = states.pop()
        if instances:
            lib.fmi2FreeFMUstate(C.c_void_p(instances[0]), C.byref(s))
    for h in instances:
        lib.fmi2FreeInstance(C.c_void_p(h))
    print(f"fuzz done: {calls} calls, {steps_done} successful steps, {me_done} successful Model Exchange calls, "
          f"{len(messages)} messages")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
