#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "register.hpp"
#include "spinflight/batch.hpp"

namespace py = pybind11;

namespace spinflight::python {

void register_batch(py::module_& m) {
    m.def(
        "simulate_batch",
        [](const Scenario& base, const py::dict& columns, unsigned threads) {
            // Keep the converted arrays alive while the threads read them.
            std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> arrays;
            std::vector<BatchColumn> cols;
            for (auto item : columns) {
                const auto name = py::cast<std::string>(item.first);
                parameter_info(name);  // unknown names fail before any work
                auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
                    item.second);
                if (!a) throw py::value_error("batch column " + name + " is not numeric");
                if (a.ndim() > 1) throw py::value_error("batch column " + name + " must be 1-D");
                arrays.push_back(a);
                cols.push_back({name, arrays.back().data(), static_cast<std::size_t>(arrays.back().size())});
            }
            const auto rows = static_cast<py::ssize_t>(batch_rows(cols));
            py::array_t<std::int8_t> status(rows);
            py::array_t<std::int32_t> steps(rows);
            py::array_t<std::uint8_t> in_range(rows);
            const char* names[] = {"landing_t", "landing_x", "landing_y", "landing_vx",
                                   "landing_vy", "landing_vz", "apex_t", "apex_x", "apex_y",
                                   "apex_z", "net_t", "net_y", "net_z", "net_clearance",
                                   "time_outside"};
            py::dict out;
            std::vector<double*> ptr;
            for (const char* n : names) {
                py::array_t<double> a(rows);
                ptr.push_back(a.mutable_data());
                out[n] = a;
            }
            BatchOutput o{status.mutable_data(), steps.mutable_data(), ptr[0], ptr[1], ptr[2],
                          ptr[3], ptr[4], ptr[5], ptr[6], ptr[7], ptr[8], ptr[9], ptr[10],
                          ptr[11], ptr[12], ptr[13], ptr[14], in_range.mutable_data()};
            BatchReport report;
            {
                py::gil_scoped_release release;
                report = run_batch(base, cols, o, threads);
            }
            out["status"] = status;
            out["steps"] = steps;
            out["in_range"] = in_range;
            out["errors"] = report.errors;
            out["threads"] = report.threads;
            return out;
        },
        py::arg("scenario"), py::arg("columns"), py::arg("threads") = 0,
        "Run many flights; columns maps parameter names to 1-D arrays (length 1 or n).");
}

}  // namespace spinflight::python
