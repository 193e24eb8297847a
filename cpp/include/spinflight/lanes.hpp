// The batch engine's lanes: W flights advanced together in structure-of-arrays form, each lane
// with its own step size, its own events and its own flight; a lane whose flight ends is refilled
// from the queue. The lanes only take the steps (stages, error estimate); every decision and all
// event location go through the flight's own FlightStepper (start_trial, settle_trial,
// accept_step), so a flight gets the same bits in a lane as in a single simulate() call, whatever
// its neighbours.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>

#include "spinflight/flight.hpp"

namespace spinflight::lanes {

// Flights per pack of lanes in the portable and AVX2 packs (AVX-512: sixteen, two packs of eight).
constexpr int width = 4;

// How a flight can ride in a lane: in the launch plane (x, z: spin axis along y, no cross wind,
// launched along x), in space (6 components), or not at all (models the lanes do not vectorise,
// such as decaying spin: the scalar stepper runs those).
enum class Shape { none = 0, planar = 1, spatial = 2 };
Shape lane_shape(const Scenario& s);

// Hands the next flight to a lane: constructs it in `slot` and names its row; false when the queue
// is empty. Rows whose parameters are rejected are the source's business (it skips them).
using Source = std::function<bool(std::optional<FlightStepper>& slot, std::size_t& row)>;
// Receives each finished flight.
using Sink = std::function<void(std::size_t row, const FlightStepper& stepper)>;

// Runs every flight of the source (all of one shape and one method) through the lanes. Stops
// early, leaving flights unfinished, when *cancel becomes true.
void run(Shape shape, Method method, const Source& source, const Sink& sink,
         const std::atomic<bool>* cancel = nullptr);

// Runs one flight, constructed by the caller, through a single lane (portable arithmetic), with
// `on_step` called after every step the lane hands over: simulate()'s path. The same bits as
// FlightStepper::step with less arithmetic (no Eigen temporaries; 4 components in the plane).
// False, and nothing done, when the lanes are switched off or do not take the flight's shape.
// `dense_always`: the caller evaluates every step's interpolant (samples on a grid, planes).
bool run_one(FlightStepper& stepper, const std::function<void(const FlightStepper&)>& on_step,
             bool dense_always = false);

// Instruction set the lanes use: "avx512" (sixteen lanes) or "avx2" (four) where the CPU has it,
// else "generic" (portable C++, four); "scalar" when the lanes are switched off.
const char* instruction_set();
// Forces "generic", "avx2" or "avx512" (if the CPU has it) or "scalar" (no lanes: every batch
// row on the scalar stepper), or "auto"; false for other names or an unavailable set. For tests
// and benchmarks; results are the same bits with each.
bool set_instruction_set(const char* name);
bool enabled();

// Seconds per right-hand-side evaluation and lane in the current instruction set's lanes, along
// a dependent chain, every lane flying `s` (planar or spatial lanes as the scenario allows).
double time_rhs(const Scenario& s, std::size_t evaluations);

namespace detail {
void run_generic(Shape shape, Method method, const Source& source, const Sink& sink,
                 const std::atomic<bool>* cancel);
bool avx2_compiled();
void run_avx2(Shape shape, Method method, const Source& source, const Sink& sink,
              const std::atomic<bool>* cancel);
double time_rhs_generic(Shape shape, const Source& source, std::size_t evaluations);
double time_rhs_avx2(Shape shape, const Source& source, std::size_t evaluations);
bool avx512_compiled();
void run_avx512(Shape shape, Method method, const Source& source, const Sink& sink,
                const std::atomic<bool>* cancel);
double time_rhs_avx512(Shape shape, const Source& source, std::size_t evaluations);
}  // namespace detail

}  // namespace spinflight::lanes
