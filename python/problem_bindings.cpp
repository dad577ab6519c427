// etdmpc.Problem (any solvers::Problem) and etdmpc.Fhocp (a library file's local FHOCP).
#include <stdexcept>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "common/resources.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "python/bindings.hpp"
#include "python/json_convert.hpp"

namespace etdmpc::python {

namespace py = pybind11;
using Eigen::VectorXd;

const solvers::Problem& ProblemHandle::get() const {
  if (alive && !*alive) {
    throw std::runtime_error(
        "this Problem was handed to a Python backend for one solve, which has returned; it can "
        "no longer be evaluated");
  }
  return *problem;
}

namespace {

/// A library file and its problem, kept together (the problem is built from the file's data).
struct FhocpHandle : ProblemHandle {
  std::shared_ptr<const problems::FhocpFile> file;
  const problems::LocalFhocp& local() const {
    return static_cast<const problems::LocalFhocp&>(get());
  }
};

void check_point(const solvers::Problem& p, const VectorXd& x) {
  if (x.size() != p.dimension()) {
    throw py::value_error("x has " + std::to_string(x.size()) + " values; the problem has " +
                          std::to_string(p.dimension()) + " variables");
  }
}

py::dict point_dict(const problems::KnownPoint& point) {
  py::dict d;
  d["x"] = point.x;
  d["cost"] = point.cost;
  d["found_by"] = point.found_by;
  return d;
}

}  // namespace

void bind_problems(py::module_& m) {
  py::class_<ProblemHandle>(m, "Problem", R"doc(
A bounded nonlinear program, as every backend sees it:
    minimise f(x) subject to lower <= x <= upper, c(x) <= 0, d(x) = 0.
Points are 1-D NumPy arrays of `dimension` values.)doc")
      .def_property_readonly("dimension",
                             [](const ProblemHandle& h) { return h.get().dimension(); })
      .def_property_readonly("lower",
                             [](const ProblemHandle& h) { return VectorXd(h.get().lower()); })
      .def_property_readonly("upper",
                             [](const ProblemHandle& h) { return VectorXd(h.get().upper()); })
      .def_property_readonly(
          "bounds",
          [](const ProblemHandle& h) {
            py::list out;
            for (int k = 0; k < h.get().dimension(); ++k)
              out.append(py::make_tuple(h.get().lower()[k], h.get().upper()[k]));
            return out;
          },
          "[(lower, upper)] per variable, as scipy.optimize.minimize takes them")
      .def_property_readonly("num_inequalities",
                             [](const ProblemHandle& h) { return h.get().num_inequalities(); })
      .def_property_readonly("num_equalities",
                             [](const ProblemHandle& h) { return h.get().num_equalities(); })
      .def_property_readonly("has_gradient",
                             [](const ProblemHandle& h) { return h.get().has_gradient(); })
      .def(
          "cost",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            return h.get().cost(x);
          },
          py::arg("x"), "f(x)")
      .def(
          "gradient",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            if (!h.get().has_gradient()) throw py::value_error("this problem has no gradient");
            VectorXd g(x.size());
            h.get().cost_and_gradient(x, g);
            return g;
          },
          py::arg("x"), "The exact gradient of f at x")
      .def(
          "cost_and_gradient",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            if (!h.get().has_gradient()) throw py::value_error("this problem has no gradient");
            VectorXd g(x.size());
            const double f = h.get().cost_and_gradient(x, g);
            return py::make_tuple(f, g);
          },
          py::arg("x"), "(f(x), gradient) from one evaluation")
      .def(
          "cost_batch",
          [](const ProblemHandle& h,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& points) {
            const solvers::Problem& p = h.get();
            if (points.ndim() != 2 || points.shape(1) != p.dimension()) {
              throw py::value_error("expected an array of shape (k, " +
                                    std::to_string(p.dimension()) + "): one point per row");
            }
            const Eigen::Index k = points.shape(0);
            // A C-ordered (k, n) array is, column-major, the (n, k) matrix of points as columns.
            const Eigen::Map<const Eigen::MatrixXd> columns(points.data(), p.dimension(), k);
            VectorXd costs(k);
            p.cost_batch(columns, costs);
            return costs;
          },
          py::arg("points"), "f of every row of a (k, dimension) array, vectorised")
      .def(
          "constraints",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            VectorXd c(h.get().num_inequalities());
            if (c.size() > 0) h.get().inequalities(x, c);
            return c;
          },
          py::arg("x"), "c(x): the inequality constraints, feasible where every value <= 0")
      .def(
          "jacobian",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            const solvers::Problem& p = h.get();
            Eigen::MatrixXd j(p.num_inequalities(), p.dimension());
            if (j.rows() > 0) {
              if (!p.has_inequality_jacobian())
                throw py::value_error("this problem has no constraint Jacobian");
              p.inequality_jacobian(x, j);
            }
            return j;
          },
          py::arg("x"), "dc/dx, num_inequalities x dimension")
      .def(
          "equalities",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            VectorXd d(h.get().num_equalities());
            if (d.size() > 0) h.get().equalities(x, d);
            return d;
          },
          py::arg("x"), "d(x): the equality constraints")
      .def(
          "max_violation",
          [](const ProblemHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            return h.get().max_violation(x);
          },
          py::arg("x"), "max(0, c_i(x), |d_j(x)|): 0 at a feasible point")
      .def_property_readonly("name", [](const ProblemHandle& h) { return h.get().name(); });

  py::class_<FhocpHandle, ProblemHandle>(m, "Fhocp", R"doc(
One local FHOCP (the paper's Problem 2) from an etdmpc.fhocp/1 file, such as the library in
data/fhocp/ (see data_path('data/fhocp')). The decision vector is the K controls
[a_0, omega_0, a_1, omega_1, ...].)doc")
      .def_static(
          "load",
          [](const std::string& path) {
            FhocpHandle h;
            auto file = std::make_shared<problems::FhocpFile>(
                problems::read_fhocp_file(find_input_file(path, "data/fhocp")));
            h.problem = std::make_shared<problems::LocalFhocp>(file->data);
            h.file = std::move(file);
            return h;
          },
          py::arg("path"),
          "Reads and checks a file (a bare name is a library file of data/fhocp/); ValueError "
          "names the bad field")
      .def_property_readonly("file_name", [](const FhocpHandle& h) { return h.file->name; })
      .def_property_readonly("origin",
                             [](const FhocpHandle& h) { return to_python(h.file->origin); })
      .def_property_readonly(
          "start", [](const FhocpHandle& h) { return h.file->start; },
          "The warm start the closed loop gave its solver")
      .def_property_readonly(
          "recorded", [](const FhocpHandle& h) { return point_dict(h.file->recorded); },
          "{x, cost, found_by}: the closed loop's own solve")
      .def_property_readonly(
          "best_known", [](const FhocpHandle& h) { return point_dict(h.file->best_known); },
          "{x, cost, found_by}: the best point known")
      .def_property_readonly(
          "zone_model",
          [](const FhocpHandle& h) { return problems::to_string(h.file->data.zone_model); })
      .def(
          "cost_terms",
          [](const FhocpHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            const problems::LocalCostTerms t = h.local().cost_terms(x);
            py::dict d;
            d["formation"] = t.formation;
            d["centroid"] = t.centroid;
            d["control"] = t.control;
            d["penalty"] = t.penalty;
            d["consistency"] = t.consistency;
            d["control_rate"] = t.control_rate;
            d["barrier"] = t.barrier;
            d["separation"] = t.separation;
            d["total"] = t.total();
            return d;
          },
          py::arg("x"), "The parts of the cost (21) at x")
      .def(
          "predicted_states",
          [](const FhocpHandle& h, const VectorXd& x) {
            check_point(h.get(), x);
            const auto states = h.local().predicted_states(x);
            Eigen::MatrixXd out(static_cast<Eigen::Index>(states.size()), 4);
            for (std::size_t n = 0; n < states.size(); ++n) {
              const auto r = static_cast<Eigen::Index>(n);
              out.row(r) << states[n].px, states[n].py, states[n].theta, states[n].v;
            }
            return out;
          },
          py::arg("x"), "[px, py, theta, v] at every quadrature node under the controls x");
}

}  // namespace etdmpc::python
