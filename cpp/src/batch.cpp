#include "spinflight/batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "spinflight/flight.hpp"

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

    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    unsigned n_threads = threads == 0 ? hw : threads;
    const std::size_t chunk = 64;
    n_threads = static_cast<unsigned>(
        std::min<std::size_t>(n_threads, (report.rows + chunk - 1) / chunk));
    n_threads = std::max(1u, n_threads);
    report.threads = n_threads;

    std::atomic<std::size_t> next{0};
    std::mutex error_mutex;
    auto worker = [&]() {
        for (;;) {
            if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) return;
            const std::size_t begin = next.fetch_add(chunk);
            if (begin >= report.rows) return;
            const std::size_t end = std::min(report.rows, begin + chunk);
            for (std::size_t i = begin; i < end; ++i) {
                Scenario s = base;
                for (const auto& c : resolved) s.*c.member = c.data[c.broadcast ? 0 : i];
                try {
                    FlightStepper stepper(s);
                    if (out.samples != nullptr)
                        sample_states(stepper, out.sample_times, out.sample_count,
                                      out.samples + 6 * out.sample_count * i);
                    stepper.run();
                    write_row(out, i, stepper.state(), stepper.net_top());
                } catch (const InvalidParameter& e) {
                    write_invalid(out, i);
                    if (out.samples != nullptr) {
                        double* o = out.samples + 6 * out.sample_count * i;
                        std::fill(o, o + 6 * out.sample_count, std::numeric_limits<double>::quiet_NaN());
                    }
                    std::lock_guard<std::mutex> lock(error_mutex);
                    report.errors.emplace_back(i, e.what());
                }
            }
            if (done != nullptr) done->fetch_add(end - begin, std::memory_order_relaxed);
        }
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
