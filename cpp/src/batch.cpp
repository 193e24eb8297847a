#include "spinflight/batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "spinflight/flight.hpp"
#include "spinflight/lanes.hpp"
#include "spinflight/parameters.hpp"

namespace spinflight {

std::size_t batch_rows(const std::vector<BatchColumn>& columns) {
    std::size_t rows = 1;
    for (const auto& c : columns) {
        if (c.size == 1) continue;
        if (rows != 1 && c.size != rows) {
            throw InvalidParameter(c.name, "batch column " + c.name + " has " +
                                               std::to_string(c.size) + " values but other columns have " +
                                               std::to_string(rows) + "; give one value or one per row");
        }
        rows = c.size;
    }
    for (const auto& c : columns)
        if (c.size == 0) throw InvalidParameter(c.name, "batch column " + c.name + " is empty");
    return rows;
}

namespace {

struct ResolvedColumn {
    double Scenario::*member;
    const double* data;
    bool broadcast;
};

void write_row(const BatchOutput& out, std::size_t i, const StepperState& st, double net_top) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    out.status[i] = static_cast<std::int8_t>(st.status);
    out.steps[i] = static_cast<std::int32_t>(st.steps);
    const State& l = st.landing.y;
    out.landing_t[i] = st.landing.t;
    out.landing_x[i] = l[0];
    out.landing_y[i] = l[1];
    out.landing_z[i] = l[2];
    out.landing_vx[i] = l[3];
    out.landing_vy[i] = l[4];
    out.landing_vz[i] = l[5];
    const State& a = st.apex.y;
    out.apex_t[i] = st.apex.t;
    out.apex_x[i] = a[0];
    out.apex_y[i] = a[1];
    out.apex_z[i] = a[2];
    const State& n = st.net.y;
    out.net_t[i] = st.net.t;
    out.net_y[i] = n[1];
    out.net_z[i] = n[2];
    out.net_clearance[i] = st.net.found ? n[2] - net_top : nan;
    if (out.net_vx) out.net_vx[i] = n[3];
    if (out.net_vy) out.net_vy[i] = n[4];
    if (out.net_vz) out.net_vz[i] = n[5];
    out.time_outside[i] = st.validity.time_outside;
    out.in_range[i] = st.validity.in_range() ? 1 : 0;
}

void write_invalid(const BatchOutput& out, std::size_t i) {
    StepperState empty;
    empty.status = Status::invalid_input;
    empty.validity.time_outside = std::numeric_limits<double>::quiet_NaN();
    write_row(out, i, empty, 0.0);
    out.in_range[i] = 0;
}

}  // namespace

BatchReport run_batch(const Scenario& base, const std::vector<BatchColumn>& columns,
                      const BatchOutput& out, unsigned threads, std::atomic<std::size_t>* done,
                      const std::atomic<bool>* cancel) {
    BatchReport report;
    report.rows = batch_rows(columns);
    for (std::size_t k = 0; out.samples != nullptr && k < out.sample_count; ++k) {
        if (!std::isfinite(out.sample_times[k]) ||
            (k > 0 && !(out.sample_times[k] >= out.sample_times[k - 1])))
            throw InvalidParameter("sample_times", "sample_times must be finite and non-decreasing");
    }
    std::vector<ResolvedColumn> resolved;
    for (const auto& c : columns)
        resolved.push_back({parameter_info(c.name).member, c.data, c.size == 1});
    // A row is the base with its columns' values: when the base is valid, checking those values
    // (in the table's order, so that a row reports the error validate() would) and the relations
    // between values validates the row without a walk over the whole table per row.
    bool base_valid = true;
    try {
        validate(base);
    } catch (const InvalidParameter&) {
        base_valid = false;
    }
    std::vector<const ParameterInfo*> column_info;
    for (const auto& c : columns) column_info.push_back(&parameter_info(c.name));
    std::sort(column_info.begin(), column_info.end());
    column_info.erase(std::unique(column_info.begin(), column_info.end()), column_info.end());
    auto stepper_of = [&](std::optional<FlightStepper>& slot, const Scenario& s) {
        if (!base_valid) {
            slot.emplace(s);
            return;
        }
        for (const ParameterInfo* p : column_info) check_parameter(*p, s.*(p->member));
        validate_relations(s);
        slot.emplace(FlightStepper::Prevalidated{}, s);
    };

    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    unsigned n_threads = threads == 0 ? hw : threads;
    const std::size_t chunk = 64;
    n_threads = static_cast<unsigned>(
        std::min<std::size_t>(n_threads, (report.rows + chunk - 1) / chunk));
    n_threads = std::max(1u, n_threads);
    report.threads = n_threads;

    std::mutex error_mutex;
    auto scenario_of = [&](std::size_t i) {
        Scenario s = base;
        for (const auto& c : resolved) s.*c.member = c.data[c.broadcast ? 0 : i];
        return s;
    };
    auto reject = [&](std::size_t i, const InvalidParameter& e) {
        write_invalid(out, i);
        if (out.samples != nullptr) {
            double* o = out.samples + 6 * out.sample_count * i;
            std::fill(o, o + 6 * out.sample_count, std::numeric_limits<double>::quiet_NaN());
        }
        std::lock_guard<std::mutex> lock(error_mutex);
        report.errors.emplace_back(i, e.what());
    };
    auto cancelled = [&]() { return cancel != nullptr && cancel->load(std::memory_order_relaxed); };
    // The scalar stepper checks the same flag every step (a token without a poll: thread-safe).
    CancelToken row_cancel(cancel);

    // Without samples, flights ride in the lanes (lanes.hpp): planar ones in a first pass, those
    // that leave the plane in a second, each pass handing out rows in chunks from its own
    // counter; flights the lanes do not vectorise run on the scalar stepper in the first pass.
    // With samples every flight runs on the scalar stepper (sample_states).
    const bool use_lanes = out.samples == nullptr && lanes::enabled();
    std::atomic<std::size_t> next[2] = {{0}, {0}};
    // Set in the first pass by the thread that meets a flight out of the plane: that thread, at
    // least, runs the second pass, and threads that have not seen the flag skip its walk.
    std::atomic<bool> any_spatial{false};
    auto worker = [&]() {
        // Finished rows are counted here and added to `done` sixteen at a time: a shared counter
        // written for every row bounces its cache line between the threads (and the line of any
        // flag beside it, such as the caller's cancel flag).
        constexpr std::size_t report_every = 16;
        std::size_t finished = 0;
        auto flush = [&]() {
            if (done != nullptr && finished > 0) done->fetch_add(finished, std::memory_order_relaxed);
            finished = 0;
        };
        auto finished_row = [&]() {
            if (++finished == report_every) flush();
        };
        for (int pass = 0; pass < (use_lanes ? 2 : 1); ++pass) {
            if (pass == 1 && !any_spatial.load()) break;
            const lanes::Shape shape = pass == 0 ? lanes::Shape::planar : lanes::Shape::spatial;
            std::size_t begin = 0, end = 0, i = 0;
            // Next row of this pass, or false when the pass is done.
            auto next_row = [&](std::size_t& row, Scenario& s) {
                for (;;) {
                    if (i == end) {
                        if (cancelled()) return false;
                        begin = next[pass].fetch_add(chunk);
                        if (begin >= report.rows) {
                            begin = end = i = report.rows;
                            return false;
                        }
                        end = std::min(report.rows, begin + chunk);
                        i = begin;
                    }
                    row = i++;
                    s = scenario_of(row);
                    if (!use_lanes) return true;
                    const lanes::Shape sh = lanes::lane_shape(s);
                    if (sh == shape) return true;
                    if (sh == lanes::Shape::spatial) any_spatial.store(true);
                    if (pass == 0 && sh == lanes::Shape::none) {
                        try {
                            FlightStepper stepper(s);
                            stepper.set_cancel(&row_cancel);  // a long flight stops within a step
                            stepper.run();
                            write_row(out, row, stepper.state(), stepper.net_top());
                        } catch (const Cancelled&) {
                            return false;
                        } catch (const InvalidParameter& e) {
                            reject(row, e);
                        }
                        finished_row();
                    }
                }
            };
            if (!use_lanes) {
                std::size_t row;
                Scenario s;
                while (next_row(row, s)) {
                    try {
                        FlightStepper stepper(s);
                        stepper.set_cancel(&row_cancel);
                        sample_states(stepper, out.sample_times, out.sample_count,
                                      out.samples + 6 * out.sample_count * row);
                        stepper.run();
                        write_row(out, row, stepper.state(), stepper.net_top());
                    } catch (const Cancelled&) {
                        break;
                    } catch (const InvalidParameter& e) {
                        reject(row, e);
                    }
                    finished_row();
                }
                continue;
            }
            const lanes::Source source = [&](std::optional<FlightStepper>& slot, std::size_t& row) {
                Scenario s;
                while (next_row(row, s)) {
                    try {
                        stepper_of(slot, s);
                    } catch (const InvalidParameter& e) {
                        reject(row, e);
                        finished_row();
                        continue;
                    }
                    if (!slot->finished()) return true;
                    write_row(out, row, slot->state(), slot->net_top());  // landed at launch
                    finished_row();
                }
                return false;
            };
            const lanes::Sink sink = [&](std::size_t row, const FlightStepper& stepper) {
                write_row(out, row, stepper.state(), stepper.net_top());
                finished_row();
            };
            lanes::run(shape, base.method, source, sink, cancel);
        }
        flush();
    };
    if (n_threads == 1) {
        worker();
    } else {
        std::vector<std::thread> pool;
        pool.reserve(n_threads);
        for (unsigned k = 0; k < n_threads; ++k) pool.emplace_back(worker);
        for (auto& t : pool) t.join();
    }
    std::sort(report.errors.begin(), report.errors.end());
    return report;
}

}  // namespace spinflight
