// SPDX-License-Identifier: GPL-3.0-or-later
// The Python module `workspan` (pybind11): the library's stages on numpy arrays.
//
// Conventions (docs/python.md):
//  - Point sets are numpy arrays of shape (n, 3), dtype float64, C- or Fortran-ordered, in
//    metres (or any strided view of float64, such as points[::2]). Evaluation (Map.__call__,
//    jacobian) reads them in place, with no copy; the stages that take a whole point set (fits,
//    boundaries, filters) copy once into the column-major matrix the library works on. Other
//    arrays (integer or float32 dtype, another shape) are refused with a ValueError saying how
//    to convert them; Python lists are converted.
//  - Meshes are (vertices, faces) pairs: (V, 3) float64 and (F, 3) integer indices from 0.
//  - The library's errors are raised as workspan.InputError and workspan.ComputeError, both
//    ValueError subclasses, with the library's message (the CLI prints the same one after
//    naming its file).
//  - Long computations release the GIL, so other Python threads run meanwhile.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boundary/boundary.h"
#include "boundary/iou.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "common/parallel.h"
#include "common/version.h"
#include "demo/simulate.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "landmarks/landmarks.h"
#include "mapping/clamp.h"
#include "mapping/inverse.h"
#include "mapping/mapping.h"
#include "mapping/mapping_file.h"
#include "mesh/exact/measures.h"
#include "pipeline/pipeline.h"
#include "pipeline/reports.h"
#include "preprocess/pipeline.h"
#include "tps/sparse/sparse_evaluator.h"
#include "tps/spline.h"

namespace py = pybind11;
using namespace workspan;

namespace {

// ---------------------------------------------------------------------------------------------
// Arrays in and out

/// A read-only view of an (n, 3) float64 array: row i is (p[i*rs], p[i*rs+cs], p[i*rs+2*cs]).
/// Holds a reference to the array, so the data stay alive (also with the GIL released).
struct Points {
  py::array array;
  const double* data = nullptr;
  Eigen::Index rows = 0;
  Eigen::Index rs = 3, cs = 1;  // strides in doubles
  bool single = false;          // given as one point of shape (3,)

  Eigen::Vector3d row(Eigen::Index i) const {
    const double* p = data + i * rs;
    return {p[0], p[cs], p[2 * cs]};
  }
  /// The library's column-major copy.
  Eigen::MatrixX3d matrix() const {
    Eigen::MatrixX3d M(rows, 3);
    if (cs == rows && rs == 1) {  // Fortran order: the same layout as the library's
      if (rows > 0) std::memcpy(M.data(), data, sizeof(double) * std::size_t(3 * rows));
    } else {
      for (Eigen::Index i = 0; i < rows; ++i) M.row(i) = row(i).transpose();
    }
    return M;
  }
};

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    s += (d ? ", " : "") + std::to_string(a.shape(d));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

// A keyword argument's value as what it stands for, or an InputError that names the argument
// and what it got: pybind11's own cast fails with "Unable to cast Python instance to C++
// type", which names neither. A bool is refused where a number is meant (True would pass as 1).
std::string type_name(const py::handle& v) {
  return py::str(py::type::of(v).attr("__name__")).cast<std::string>();
}

double number_arg(const py::handle& v, const std::string& name) {
  if (!py::isinstance<py::bool_>(v)) {
    try {
      return v.cast<double>();
    } catch (const py::cast_error&) {
    }
  }
  throw InputError("'" + name + "' must be a number; got " + type_name(v) + " " +
                   py::repr(v).cast<std::string>());
}

long long integer_arg(const py::handle& v, const std::string& name) {
  if (!py::isinstance<py::bool_>(v)) {
    try {
      return v.cast<long long>();
    } catch (const py::cast_error&) {
    }
  }
  throw InputError("'" + name + "' must be an integer; got " + type_name(v) + " " +
                   py::repr(v).cast<std::string>());
}

int int_arg(const py::handle& v, const std::string& name) {
  const long long x = integer_arg(v, name);
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    throw InputError("'" + name + "' " + std::to_string(x) + " is out of range");
  return int(x);
}

std::string text_arg(const py::handle& v, const std::string& name) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  throw InputError("'" + name + "' must be a string; got " + type_name(v) + " " +
                   py::repr(v).cast<std::string>());
}

/// `obj` as an (n, 3) float64 point array, checked: the right dtype (a Python list is
/// converted), C or Fortran order, at least `min_rows` rows, every coordinate finite.
/// `allow_single` also takes one point of shape (3,).
Points points_arg(const py::handle& obj, const std::string& name, Eigen::Index min_rows = 1,
                  bool allow_single = false) {
  py::array a;
  if (py::isinstance<py::array>(obj)) {
    a = py::reinterpret_borrow<py::array>(obj);
  } else if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a) throw py::error_already_set();
  } else {
    throw InputError("'" + name + "' must be a numpy array of shape (n, 3), dtype float64 " +
                     "(metres); got " + py::str(py::type::of(obj)).cast<std::string>());
  }
  if (!py::isinstance<py::array_t<double>>(a)) {
    throw InputError("'" + name + "' must have dtype float64; got " + dtype_text(a) +
                     " (convert it with " + name + ".astype(numpy.float64))");
  }
  Points p;
  p.array = a;
  p.data = static_cast<const double*>(a.data());
  const py::ssize_t d = sizeof(double);
  if (allow_single && a.ndim() == 1 && a.shape(0) == 3) {
    p.single = true;
    p.rows = 1;
    p.rs = 3;
    p.cs = a.strides(0) / d;
    if (a.strides(0) % d != 0) {
      throw InputError("'" + name + "' has strides that are not whole doubles; pass numpy.array(" +
                       name + ")");
    }
  } else {
    if (a.ndim() != 2 || a.shape(1) != 3) {
      throw InputError("'" + name + "' must have shape (n, 3), one point (x, y, z) per row; got " +
                       "shape " + shape_text(a));
    }
    // Any layout whose strides are whole doubles is read in place: C and Fortran order, and
    // views such as points[::2] or points[::-1].
    p.rows = a.shape(0);
    if (a.strides(0) % d != 0 || a.strides(1) % d != 0) {
      throw InputError("'" + name + "' has strides that are not whole doubles; pass numpy.array(" +
                       name + ")");
    }
    p.rs = a.strides(0) / d;
    p.cs = a.strides(1) / d;
  }
  if (reinterpret_cast<std::uintptr_t>(p.data) % alignof(double) != 0) {
    throw InputError("'" + name + "' is not aligned to 8 bytes; pass numpy.array(" + name + ")");
  }
  if (p.rows < min_rows) {
    throw InputError("'" + name + "' has " + std::to_string(p.rows) + " points; at least " +
                     std::to_string(min_rows) + " needed");
  }
  for (Eigen::Index i = 0; i < p.rows; ++i) {
    const Eigen::Vector3d x = p.row(i);
    if (!x.allFinite()) {
      throw InputError("'" + name + "' row " + std::to_string(i) + " is not finite: (" +
                       format_double(x.x()) + ", " + format_double(x.y()) + ", " +
                       format_double(x.z()) + "); remove or repair it");
    }
  }
  return p;
}

/// A new C-ordered float64 array of the given shape.
py::array_t<double> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<double>(std::move(shape));
}

/// An (n, 3) C-ordered copy of a column-major matrix.
py::array_t<double> to_array(const Eigen::MatrixX3d& M) {
  py::array_t<double> a = new_array({M.rows(), 3});
  double* out = a.mutable_data();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = M(i, c);
  return a;
}

py::array_t<double> to_array(const Eigen::MatrixXd& M) {
  py::array_t<double> a = new_array({M.rows(), M.cols()});
  double* out = a.mutable_data();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index c = 0; c < M.cols(); ++c) out[M.cols() * i + c] = M(i, c);
  return a;
}

py::array_t<std::int32_t> to_array(const Eigen::MatrixX3i& F) {
  py::array_t<std::int32_t> a({F.rows(), py::ssize_t(3)});
  std::int32_t* out = a.mutable_data();
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = F(i, c);
  return a;
}

py::array_t<std::int64_t> to_array(const std::vector<Eigen::Index>& v) {
  py::array_t<std::int64_t> a(py::ssize_t(v.size()));
  std::int64_t* out = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = std::int64_t(v[i]);
  return a;
}

py::tuple mesh_tuple(const TriangleMesh& m) {
  return py::make_tuple(to_array(m.V), to_array(m.F));
}

/// A mesh argument: a (vertices, faces) pair, checked (finite vertices, faces of 3 indices that
/// name vertices).
TriangleMesh mesh_arg(const py::handle& obj, const std::string& name) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj) || py::len(obj) != 2) {
    throw InputError("'" + name + "' must be a mesh: a pair (vertices, faces) of an (n, 3) " +
                     "float64 array (metres) and an (m, 3) integer array");
  }
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  TriangleMesh mesh;
  mesh.V = points_arg(seq[0], name + " vertices", 1).matrix();
  py::object faces = seq[1];
  if (!py::isinstance<py::array>(faces))
    faces = py::module_::import("numpy").attr("asarray")(faces);
  const py::array fa = py::reinterpret_borrow<py::array>(faces);
  const char kind = fa.dtype().kind();
  if ((kind != 'i' && kind != 'u') || fa.ndim() != 2 || fa.shape(1) != 3 || fa.shape(0) < 1) {
    throw InputError("'" + name + "' faces must be a non-empty integer array of shape (m, 3) " +
                     "(vertex indices from 0); got dtype " + dtype_text(fa) + ", shape " +
                     shape_text(fa));
  }
  const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(fa);
  const std::int64_t* d = f.data();
  mesh.F.resize(f.shape(0), 3);
  for (Eigen::Index i = 0; i < mesh.F.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const std::int64_t k = d[3 * i + c];
      if (k < 0 || k >= mesh.V.rows()) {
        throw InputError("'" + name + "' face " + std::to_string(i) + " names vertex " +
                         std::to_string(k) + ", but there are " + std::to_string(mesh.V.rows()) +
                         " vertices (indices 0.." + std::to_string(mesh.V.rows() - 1) + ")");
      }
      mesh.F(i, c) = int(k);
    }
  }
  return mesh;
}

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

Kernel kernel_arg(const std::string& name) {
  Kernel k{};
  if (!parse_kernel(name.c_str(), k)) {
    throw InputError("unknown kernel '" + name + "'; use paper, biharmonic or wendland");
  }
  return k;
}

// ---------------------------------------------------------------------------------------------
// Mappings

/// A mapping as Python sees it: the model, its evaluator (the sparse one for a Wendland spline,
/// as `workspan apply` uses) and the slave boundary a mapping file may carry.
struct PyMap {
  Mapping mapping;
  std::shared_ptr<const SparseSplineEvaluator> sparse;
  std::optional<TriangleMesh> slave_boundary;
  /// The clamp onto slave_boundary, built on first use (under the GIL).
  mutable std::shared_ptr<const BoundaryClamp> clamp;

  PyMap() = default;
  explicit PyMap(Mapping m, std::optional<TriangleMesh> boundary = std::nullopt)
      : mapping(std::move(m)), slave_boundary(std::move(boundary)) {
    if (mapping.tps() && mapping.tps()->kernel() == Kernel::Wendland) {
      sparse = std::make_shared<const SparseSplineEvaluator>(*mapping.tps());
    }
  }
  Eigen::Vector3d value(const Eigen::Vector3d& x) const {
    return sparse ? (*sparse)(x) : mapping(x);
  }
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const {
    return sparse ? sparse->jacobian(x) : mapping.jacobian(x);
  }
  /// Work estimate of one evaluation, for parallel_for_rows.
  double cost() const {
    if (sparse) return 50.0;
    if (const ThinPlateSpline* t = mapping.tps())
      return double(std::max<Eigen::Index>(t->centre_count(), 1));
    return 1000.0;
  }
};

/// A thin plate spline (the model of `workspan tps fit`): a PyMap whose mapping is a TPS.
struct PySpline : PyMap {
  using PyMap::PyMap;
  const ThinPlateSpline& spline() const { return *mapping.tps(); }
};

/// The clamp `g(points, clamp=True, boundary=...)` uses, as `workspan apply --clamp
/// [--boundary]` chooses it: the mesh given wins over the one the mapping file carries.
std::shared_ptr<const BoundaryClamp> clamp_for(const PyMap& g, bool clamp,
                                               const py::object& boundary) {
  if (!boundary.is_none() && !clamp) {
    throw InputError("boundary is only used with clamp=True; add clamp=True");
  }
  if (!clamp) return nullptr;
  if (!boundary.is_none())
    return std::make_shared<const BoundaryClamp>(mesh_arg(boundary, "boundary"));
  if (!g.slave_boundary) {
    throw InputError(
        "clamp=True needs the slave boundary: this mapping carries none (a mapping "
        "file from 'workspan map' does); pass boundary=(vertices, faces)");
  }
  if (!g.clamp) {
    try {
      auto c = std::make_shared<const BoundaryClamp>(*g.slave_boundary);
      require_landmarks_on(*c, g.mapping.target(), "it");  // as apply --clamp (cli/slave_clamp)
      g.clamp = std::move(c);
    } catch (const InputError& e) {
      throw InputError(std::string("the mapping's \"slave_boundary\": ") + e.what() +
                       "; write the mapping again with 'workspan map' or pass "
                       "boundary=(vertices, faces)");
    }
  }
  return g.clamp;
}

py::object evaluate(const PyMap& g, const py::handle& points, bool clamp,
                    const py::object& boundary) {
  const std::shared_ptr<const BoundaryClamp> c = clamp_for(g, clamp, boundary);
  const Points P = points_arg(points, "points", 0, true);
  py::array_t<double> out = P.single ? new_array({3}) : new_array({P.rows, 3});
  double* y = out.mutable_data();
  {
    py::gil_scoped_release release;
    parallel_for_rows(P.rows, double(P.rows) * g.cost(), [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i) {
        const Eigen::Vector3d v = c ? c->clamp(g.value(P.row(i))) : g.value(P.row(i));
        y[3 * i] = v.x();
        y[3 * i + 1] = v.y();
        y[3 * i + 2] = v.z();
      }
    });
  }
  return out;
}

py::object jacobians(const PyMap& g, const py::handle& points) {
  const Points P = points_arg(points, "points", 0, true);
  py::array_t<double> out = P.single ? new_array({3, 3}) : new_array({P.rows, 3, 3});
  double* y = out.mutable_data();
  {
    py::gil_scoped_release release;
    parallel_for_rows(P.rows, 3.0 * double(P.rows) * g.cost(), [&](Eigen::Index b, Eigen::Index e) {
      for (Eigen::Index i = b; i < e; ++i) {
        const Eigen::Matrix3d J = g.jacobian(P.row(i));
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) y[9 * i + 3 * r + c] = J(r, c);
      }
    });
  }
  return out;
}

/// The inverse of g at a batch of slave points.
struct PyInverse {
  py::array_t<double> x;
  py::array_t<bool> converged;
  std::vector<std::string> status;
  py::array_t<std::int32_t> iterations;
  py::array_t<double> residual;
  py::array_t<double> determinant;
};

PyInverse invert_points(const PyMap& g, const py::handle& points, const py::object& start,
                        bool path, double tolerance, int max_iterations, double max_step_fraction) {
  const Points Y = points_arg(points, "points", 1);
  std::optional<Points> X0;
  if (!start.is_none()) {
    X0 = points_arg(start, "start", 1, true);
    if (!X0->single && X0->rows != Y.rows && !(path && X0->rows == 1)) {
      throw InputError("'start' has " + std::to_string(X0->rows) + " points but 'points' has " +
                       std::to_string(Y.rows) + "; give one start per point, or one for all");
    }
  }
  InverseOptions o;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.max_step_fraction = max_step_fraction;
  const Eigen::Index n = Y.rows;
  std::vector<InverseResult> results(static_cast<std::size_t>(n));
  {
    py::gil_scoped_release release;
    auto start_of = [&](Eigen::Index i) -> Eigen::Vector3d {
      if (!X0) return inverse_start(g.mapping, Y.row(i));
      return X0->rows == 1 ? X0->row(0) : X0->row(i);
    };
    if (path) {
      const InversePath p = invert_path(g.mapping, Y.matrix(), start_of(0), o);
      for (Eigen::Index i = 0; i < n; ++i) results[std::size_t(i)] = p.points[std::size_t(i)];
    } else {
      // Check the options once (invert throws InputError for bad ones) before the threads.
      if (n > 0) results[0] = invert(g.mapping, Y.row(0), start_of(0), o);
      parallel_for_rows(n, double(n) * 20.0 * g.cost(), [&](Eigen::Index b, Eigen::Index e) {
        for (Eigen::Index i = std::max<Eigen::Index>(b, 1); i < e; ++i)
          results[std::size_t(i)] = invert(g.mapping, Y.row(i), start_of(i), o);
      });
    }
  }
  PyInverse r;
  r.x = new_array({n, 3});
  r.converged = py::array_t<bool>(n);
  r.iterations = py::array_t<std::int32_t>(n);
  r.residual = new_array({n});
  r.determinant = new_array({n});
  for (Eigen::Index i = 0; i < n; ++i) {
    const InverseResult& q = results[std::size_t(i)];
    for (int c = 0; c < 3; ++c) r.x.mutable_data()[3 * i + c] = q.x(c);
    r.converged.mutable_data()[i] = q.converged;
    r.status.emplace_back(inverse_status_name(q.status));
    r.iterations.mutable_data()[i] = q.iterations;
    r.residual.mutable_data()[i] = q.residual;
    r.determinant.mutable_data()[i] = q.determinant;
  }
  return r;
}

/// Write a mapping file whole or not at all, as the CLI does.
template <typename Writer>
void write_output(const std::string& path, const Writer& writer) {
  OutputTransaction tx;
  const auto staged = tx.stage(path);
  writer(staged);
  tx.commit();
}

py::dict spline_report(const ThinPlateSpline& g) {
  py::dict d;
  d["pairs"] = g.parts().source.rows();
  d["centres"] = g.centre_count();
  d["kernel"] = kernel_name(g.kernel());
  d["lambda"] = g.parts().lambda;
  d["support"] = g.parts().support;
  const Eigen::MatrixX3d res = g.landmark_residuals();
  d["max_residual"] = res.rows() ? res.rowwise().norm().maxCoeff() : 0.0;
  d["bending_energy"] = g.bending_energy();
  d["condition"] = g.condition_estimate();
  d["refinement_steps"] = g.refinement_steps();
  d["affine"] = g.is_affine();
  return d;
}

// ---------------------------------------------------------------------------------------------
// The pipeline's result

struct PyMapResult {
  std::shared_ptr<MapResult> result;
  PyMap mapping;
};

// ---------------------------------------------------------------------------------------------
// Demonstrations

struct PyDemonstration {
  py::array_t<double> t;
  py::array_t<double> positions;
  py::array_t<bool> outlier;
  py::array_t<double> joints;
};

const char* kModuleDoc = R"doc(workspan: nonlinear workspace mapping for assistive teleoperation.

A patient's recorded range of motion (the master workspace) is mapped onto an object's
workspace (the slave workspace) by a 3D thin plate spline, or a fold-free model, fitted to
landmark pairs on the two workspaces' boundaries. This module is the C++ library on numpy
arrays; `workspan --help` is the same library on files.

Conventions:
  points   numpy array of shape (n, 3), dtype float64, metres: C- or Fortran-ordered, or a
           view such as points[::2]. Other dtypes are refused (convert with
           .astype(numpy.float64)); Python lists are converted. Evaluation reads the array in
           place, without a copy.
  meshes   (vertices, faces) pairs: (V, 3) float64 metres and (F, 3) integer indices from 0;
           boundaries are closed and outward-oriented. Returned faces are int32.
  errors   workspan.InputError (bad input) and workspan.ComputeError (a computation that
           cannot give a trustworthy answer), both subclasses of ValueError, with the message
           of the library (the CLI prints the same after naming its file).
  threads  long calls release the GIL and use all cores.

Stages, in pipeline order: simulate -> filter -> boundary -> landmarks -> Spline.fit (or
map, all of them at once) -> Map / Spline evaluation, Jacobian and inverse. Measures:
volume, area, inside, hausdorff, iou, check_mesh. Files: read_points, read_mesh, Map.load,
Spline.load, Spline.save.
)doc";

}  // namespace

PYBIND11_MODULE(workspan, m) {
  m.doc() = kModuleDoc;
  m.attr("__version__") = version();

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<ComputeError> compute_error(m, "ComputeError", PyExc_ValueError);
  input_error.attr("__doc__") =
      "Bad input (a value, an array, a file): the message names it and the fix.";
  compute_error.attr("__doc__") =
      "A computation that cannot give a trustworthy answer on this input: the message says why "
      "and which parameter to change.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const ComputeError& e) {
      PyErr_SetString(compute_error.ptr(), e.what());
    }
  });

  // ------------------------------------------------------------------------------- files
  // ------------------------------------------------------------------------------- map
  py::class_<PyMapResult>(m, "MapResult", R"doc(Everything map() made (`workspan map`'s outputs).

Attributes:
  mapping                 Map: g, master -> slave, fitted to the landmark pairs
  master_boundary         (vertices, faces) of the master (patient) workspace
  slave_boundary          (vertices, faces) of the slave (object) workspace
  mapped_master_boundary  (vertices, faces): a refinement of the master boundary sent
                          through g (the image of the master workspace)
  landmarks               (master, slave): (p, 3) float64 landmark pairs, metres
  master_kept, slave_kept (k,) int64: rows of the inputs the filter kept
  report                  dict: the report `workspan map --export` writes as report.json
                          (options, each stage's report, the fit, the check; seconds))doc")
      .def_property_readonly(
          "mapping", [](const PyMapResult& r) { return r.mapping; }, "Map: g, master -> slave.")
      .def_property_readonly(
          "master_boundary",
          [](const PyMapResult& r) { return mesh_tuple(r.result->master_boundary.mesh); },
          "(vertices, faces) of the master boundary, metres.")
      .def_property_readonly(
          "slave_boundary",
          [](const PyMapResult& r) { return mesh_tuple(r.result->slave_boundary.mesh); },
          "(vertices, faces) of the slave boundary, metres.")
      .def_property_readonly(
          "mapped_master_boundary",
          [](const PyMapResult& r) { return mesh_tuple(r.result->mapped_master_boundary); },
          "(vertices, faces): the refined master boundary sent through g, metres.")
      .def_property_readonly(
          "landmarks",
          [](const PyMapResult& r) {
            return py::make_tuple(to_array(r.result->landmarks.master),
                                  to_array(r.result->landmarks.slave));
          },
          "(master, slave): (p, 3) float64 landmark pairs, metres.")
      .def_property_readonly(
          "master_kept", [](const PyMapResult& r) { return to_array(r.result->master_kept); },
          "(k,) int64: rows of master the filter kept.")
      .def_property_readonly(
          "slave_kept", [](const PyMapResult& r) { return to_array(r.result->slave_kept); },
          "(k,) int64: rows of slave the filter kept (empty for a given slave boundary).")
      .def_property_readonly(
          "report", [](const PyMapResult& r) { return json_loads(map_report_json(*r.result)); },
          "dict: report.json of `workspan map --export` (options, stages, fit, check, seconds).")
      .def(
          "save",
          [](const PyMapResult& r, const std::string& path) {
            py::gil_scoped_release release;
            write_output(path, [&](const std::filesystem::path& p) { write_map(p, *r.result); });
          },
          py::arg("path"),
          R"doc(Write the mapping file as `workspan map -o` does (with the slave boundary, for
clamping, and the "pipeline" record): byte for byte the CLI's file for the same input and
options. Written whole or not at all.)doc")
      .def("__repr__", [](const PyMapResult& r) {
        return "<workspan.MapResult model=" + std::string(map_model_name(r.result->options.model)) +
               ", " + std::to_string(r.result->report.pairs) + " landmark pairs>";
      });

  m.def(
      "map",
      [](const py::handle& master, const py::object& slave, const py::object& slave_boundary,
         const std::string& preset, const py::object& filter, const py::object& boundary,
         const py::object& landmarks, const py::object& kernel, const py::object& lam,
         const py::object& support, const py::object& model, const py::object& count,
         const py::object& centre, bool allow_folds, const py::object& master_sharpness,
         const py::object& slave_sharpness, const py::object& margin,
         const py::object& smoothness_goal, const py::object& rate, const py::object& end_slope) {
        MapOptions options;
        try {
          MapOverrides o;
          if (!filter.is_none()) o.filter = parse_filter_spec(text_arg(filter, "filter"));
          if (!boundary.is_none())
            o.boundary = parse_boundary_method(text_arg(boundary, "boundary"));
          if (!landmarks.is_none())
            o.landmarks = parse_landmark_method(text_arg(landmarks, "landmarks"));
          if (!kernel.is_none()) o.kernel = kernel_arg(text_arg(kernel, "kernel"));
          if (!lam.is_none()) o.lambda = number_arg(lam, "lam");
          if (!support.is_none()) o.support = number_arg(support, "support");
          if (!model.is_none()) o.model = parse_map_model(text_arg(model, "model"));
          if (!centre.is_none()) o.centre = parse_centre_method(text_arg(centre, "centre"));
          if (!count.is_none()) o.landmark_count = int_arg(count, "count");
          if (!master_sharpness.is_none())
            o.master_sharpness = number_arg(master_sharpness, "master_sharpness");
          if (!slave_sharpness.is_none())
            o.slave_sharpness = number_arg(slave_sharpness, "slave_sharpness");
          if (!margin.is_none()) o.margin = number_arg(margin, "margin");
          if (!end_slope.is_none()) o.end_slope = number_arg(end_slope, "end_slope");
          if (!smoothness_goal.is_none())
            o.smoothness_goal = number_arg(smoothness_goal, "smoothness_goal");
          options = map_options(parse_map_preset(preset), o);
          options.allow_folds = allow_folds;
          if (!rate.is_none()) {
            options.quality.sample_rate = number_arg(rate, "rate");
            check_map_options(options);
          }
        } catch (const InputError& e) {
          throw InputError(std::string("map: ") + e.what());  // as `workspan map` says it
        }
        if (slave.is_none() == slave_boundary.is_none()) {
          throw InputError(
              "map: give the slave demonstration (slave=...) or the slave boundary "
              "mesh (slave_boundary=(vertices, faces)), not both or neither");
        }
        const Eigen::MatrixX3d M = points_arg(master, "master", 0).matrix();
        PyMapResult out;
        out.result = std::make_shared<MapResult>();
        if (!slave.is_none()) {
          const Eigen::MatrixX3d S = points_arg(slave, "slave", 0).matrix();
          py::gil_scoped_release release;
          *out.result = build_map(M, S, options);
        } else {
          const TriangleMesh SB = mesh_arg(slave_boundary, "slave_boundary");
          py::gil_scoped_release release;
          *out.result =
              build_map(M, SB, options, {"the master demonstration", "the slave boundary"});
        }
        out.mapping = PyMap(out.result->mapping, out.result->slave_boundary.mesh);
        return out;
      },
      py::arg("master"), py::arg("slave") = py::none(), py::kw_only(),
      py::arg("slave_boundary") = py::none(), py::arg("preset") = "recommended",
      py::arg("filter") = py::none(), py::arg("boundary") = py::none(),
      py::arg("landmarks") = py::none(), py::arg("kernel") = py::none(),
      py::arg("lam") = py::none(), py::arg("support") = py::none(), py::arg("model") = py::none(),
      py::arg("count") = py::none(), py::arg("centre") = py::none(), py::arg("allow_folds") = false,
      py::arg("master_sharpness") = py::none(), py::arg("slave_sharpness") = py::none(),
      py::arg("margin") = py::none(), py::arg("smoothness_goal") = py::none(),
      py::arg("rate") = py::none(), py::arg("end_slope") = py::none(),
      R"doc(The whole pipeline, as `workspan map`: filter -> boundaries -> landmark pairs -> mapping
model -> check.

master: (n, 3) float64 master (patient) demonstration samples, metres.
slave: (m, 3) float64 slave (object) demonstration samples, metres; or instead
slave_boundary: (vertices, faces) of the object's known closed boundary (a CAD mesh).
preset: "recommended" (filter ror=0.005,2, convex boundaries, fibonacci landmarks N=100 from
  the deepest interior points, the fold-free radial model) or "paper" (downsample=2000, slices,
  paper rays d=10 from the vertex medians, thin plate spline with the paper kernel; it folds,
  so pass allow_folds=True). Every other argument overrides the preset (None keeps it):
filter: filter spec, e.g. "ror=0.005,2;downsample=5000" or "none".
boundary: "slices", "convex", "alpha-shape" or "alpha-wrap".
landmarks: "paper-rays", "fibonacci" or "angle-matched"; count: their directions.
centre: ray origin, "deepest", "median" or "centroid".
model: "radial", "flow" or "tps"; kernel: "paper", "biharmonic" or "wendland" (with support,
  metres); lam: smoothing >= 0.
allow_folds: keep a mapping that folds (det dg/dx <= 0) instead of raising ComputeError.
master_sharpness, slave_sharpness, margin: the radial model's roundings of the two hulls
  (1 to 1e4; 60 and 200) and margin (0 to 0.05; 0.003), as `workspan map --master-sharpness`,
  `--slave-sharpness`, `--margin`.
end_slope: the radial model's dR/dr on the rounded master boundary over R / r there (0.05 to
  1; 0.5), as `workspan map --end-slope`.
smoothness_goal: soften both roundings (x 0.8, then x 0.65) while the map is rougher than this
  along the master recording (the Jacobian's p99.9 relative change per second; 100, i.e. 0.1
  per sample at 1 kHz; 0 keeps them), as `workspan map --smoothness-goal`.
rate: the master recording's sample rate, Hz (default 1000; `workspan map` reads it from the
  CSV's t column): the smoothness per second, and so the goal, are per sample times this.
Returns: a MapResult (mapping, boundaries, landmarks, report).)doc");

  // ------------------------------------------------------------------------------- simulate
  py::class_<PyDemonstration>(m, "Demonstration", R"doc(A simulated demonstration (simulate()).

Attributes:
  t          (n,) float64: sample times, seconds
  positions  (n, 3) float64: end-effector positions, metres, device frame
  outlier    (n,) bool: True for an injected spike
  joints     (n, k) float64: arm scenarios' postures before tremor (empty for objects))doc")
      .def_readonly("t", &PyDemonstration::t, "(n,) float64: sample times, seconds.")
      .def_readonly("positions", &PyDemonstration::positions,
                    "(n, 3) float64: end-effector positions, metres, device frame.")
      .def_readonly("outlier", &PyDemonstration::outlier, "(n,) bool: True for an injected spike.")
      .def_readonly("joints", &PyDemonstration::joints,
                    "(n, k) float64: arm postures before tremor, radians (empty for objects).");

  auto sim_options = [](const std::string& scenario, std::uint64_t seed, double duration,
                        double rate, double outliers, const std::vector<double>& dimensions,
                        double tremor, double resolution, double body_height,
                        const py::object& region) {
    demo::SimulationOptions o;
    o.scenario = scenario;
    o.seed = seed;
    o.duration = duration;
    o.rate = rate;
    o.outliers = outliers;
    o.dimensions = dimensions;
    o.tremor = tremor;
    o.resolution = resolution;
    o.body_height = body_height;
    if (!region.is_none()) {
      if (scenario != "mesh") {
        throw InputError("region is for scenario 'mesh' (got scenario '" + scenario + "')");
      }
      o.region = mesh_arg(region, "region");
    }
    return o;
  };

  m.def(
      "simulate",
      [sim_options](const std::string& scenario, std::uint64_t seed, double duration, double rate,
                    double outliers, const std::vector<double>& dimensions, double tremor,
                    double resolution, double body_height, const py::object& region) {
        const demo::SimulationOptions o =
            sim_options(scenario, seed, duration, rate, outliers, dimensions, tremor, resolution,
                        body_height, region);
        demo::Demonstration d;
        {
          py::gil_scoped_release release;
          d = demo::simulate(o);
        }
        PyDemonstration r;
        r.t = new_array({d.t.size()});
        std::memcpy(r.t.mutable_data(), d.t.data(), sizeof(double) * std::size_t(d.t.size()));
        r.positions = to_array(d.positions);
        r.outlier = py::array_t<bool>(py::ssize_t(d.outlier.size()));
        for (std::size_t i = 0; i < d.outlier.size(); ++i)
          r.outlier.mutable_data()[i] = d.outlier[i];
        r.joints = to_array(d.joints);
        return r;
      },
      py::arg("scenario"), py::arg("seed"), py::kw_only(), py::arg("duration") = 45.0,
      py::arg("rate") = 1000.0, py::arg("outliers") = 0.0,
      py::arg("dimensions") = std::vector<double>{}, py::arg("tremor") = 0.1e-3,
      py::arg("resolution") = 0.03e-3, py::arg("body_height") = 1.75,
      py::arg("region") = py::none(),
      R"doc(Simulate a demonstration, as `workspan simulate` (the same seed gives the same
samples, bit for bit).

scenario: "container", "mug", "pot", "sphere" (objects), "healthy", "wrist", "shoulder",
  "hypertonic" (arms) or "mesh" (with region).
seed: random seed (int >= 0).
duration: seconds (45); rate: samples per second (1000).
outliers: fraction of samples replaced by labelled spikes, 0..0.5.
dimensions: object size, metres: container (W, D, H); mug, pot (diameter, H); sphere (R);
  empty for the defaults.
tremor: tremor amplitude per axis, METRES (the CLI's --tremor is in mm); resolution: device
  position resolution, metres; body_height: arm scenarios, metres.
region: (vertices, faces), the closed region of scenario "mesh".
Returns: a Demonstration (t, positions, outlier, joints).)doc");

  m.def(
      "scenario_truth",
      [sim_options](const std::string& scenario, const std::vector<double>& dimensions,
                    double body_height, const py::object& region) {
        const demo::SimulationOptions o = sim_options(scenario, 1, 45.0, 1000.0, 0.0, dimensions,
                                                      0.1e-3, 0.03e-3, body_height, region);
        demo::TruthReport report;
        TriangleMesh truth;
        {
          py::gil_scoped_release release;
          truth = demo::scenario_truth(scenario, o, &report);
        }
        py::dict rep;
        rep["method"] = report.method;
        rep["volume"] = report.volume;
        rep["analytic_volume"] = report.analytic_volume;
        rep["joint_samples"] = report.joint_samples;
        rep["alpha"] = report.alpha;
        rep["offset"] = report.offset;
        return py::make_tuple(to_array(truth.V), to_array(truth.F), rep);
      },
      py::arg("scenario"), py::kw_only(), py::arg("dimensions") = std::vector<double>{},
      py::arg("body_height") = 1.75, py::arg("region") = py::none(),
      R"doc(The ground-truth region of a scenario (`workspan simulate --truth`): analytic for the
objects, an alpha wrap of a dense joint-space sampling for the arms.

Returns: (vertices, faces, report): (V, 3) float64 metres, (F, 3) int32, and a dict with method,
volume (m^3), analytic_volume (m^3, objects), joint_samples, alpha and offset (metres, arms).)doc");

  // ------------------------------------------------------------------------------- filter
  m.def(
      "filter",
      [](const py::handle& points, const py::object& sor, const py::object& ror,
         const py::object& voxel, const py::object& downsample, const std::string& backend,
         bool return_reports) {
        const Points P = points_arg(points, "points", 0);
        // The steps as a filter spec (parse_filter_spec checks and names them, as `map
        // --filter` does); doubles in their exact shortest form.
        auto values = [](const py::object& v, const char* step, std::size_t count) {
          std::string s = step;
          if (v.is_none() || (py::isinstance<py::bool_>(v) && v.cast<bool>())) return s;
          std::vector<double> x;
          if (py::isinstance<py::sequence>(v) && !py::isinstance<py::str>(v)) {
            for (const py::handle item : v) x.push_back(number_arg(item, step));
          } else {
            x.push_back(number_arg(v, step));
          }
          if (x.size() != count) {
            throw InputError(std::string(step) + " takes " + std::to_string(count) +
                             (count == 1 ? " value" : " values") +
                             ", or True for its defaults; got " + std::to_string(x.size()));
          }
          for (std::size_t i = 0; i < x.size(); ++i) s += (i ? "," : "=") + format_double(x[i]);
          return s;
        };
        std::string spec;
        auto add = [&](const py::object& v, const char* step, std::size_t count) {
          if (v.is_none() || (py::isinstance<py::bool_>(v) && !v.cast<bool>())) return;
          spec += (spec.empty() ? "" : ";") + values(v, step, count);
        };
        add(sor, "sor", 2);
        add(ror, "ror", 2);
        add(voxel, "voxel", 1);
        if (!downsample.is_none()) {
          spec += (spec.empty() ? "" : ";") + std::string("downsample=") +
                  std::to_string(integer_arg(downsample, "downsample"));
        }
        if (spec.empty()) {
          throw InputError(
              "filter: no step given; pass sor, ror, voxel or downsample=M (sor, ror "
              "and voxel =True use their defaults)");
        }
        if (backend != "fast" && backend != "pcl") {
          throw InputError("unknown filter backend '" + backend + "'; use fast or pcl");
        }
        FilterPipeline pipeline = parse_filter_spec(spec);
        const FilterBackend b = backend == "pcl" ? FilterBackend::Pcl : FilterBackend::Fast;
        if (pipeline.statistical) pipeline.statistical->backend = b;
        if (pipeline.radius) pipeline.radius->backend = b;
        if (pipeline.voxel) pipeline.voxel->backend = b;
        const Eigen::MatrixX3d X = P.matrix();
        PipelineResult result;
        {
          py::gil_scoped_release release;
          result = run_filters(X, pipeline);
        }
        py::list reports;
        for (const FilterReport& r : result.reports) {
          py::dict d;
          d["step"] = r.step;
          d["parameters"] = r.parameters;
          d["input"] = r.input_count;
          d["kept"] = r.kept_count;
          d["note"] = r.note;
          d["summary"] = r.summary();
          reports.append(d);
        }
        if (return_reports) return py::object(py::make_tuple(to_array(result.kept), reports));
        return py::object(to_array(result.kept));
      },
      py::arg("points"), py::kw_only(), py::arg("sor") = py::none(), py::arg("ror") = py::none(),
      py::arg("voxel") = py::none(), py::arg("downsample") = py::none(),
      py::arg("backend") = "fast", py::arg("return_reports") = false,
      R"doc(Outlier removal and down-sampling, as `workspan filter`; the steps run in the order
sor, ror, voxel, downsample whatever the order of the arguments.

points: (n, 3) float64 samples, metres, in recording order.
sor: statistical outlier removal: True (k=2, std=1) or (K, STD): remove points whose mean
  distance to their K nearest neighbours exceeds the mean by STD standard deviations.
ror: radius outlier removal: True (0.0015 m, 2) or (RADIUS metres, MIN): remove points with
  fewer than MIN others within RADIUS.
voxel: True (0.002 m) or LEAF (metres): one sample per voxel, the one nearest its centre.
downsample: M: keep M samples evenly spaced in index (eq. 8), first and last included.
backend: "fast" (this project's k-d tree and voxel hash) or "pcl" (PCL's filters).
return_reports: also return the steps' reports.
Returns: kept, (k,) int64: the ascending row indices of points that every step kept
(points[kept] is `workspan filter`'s output); with return_reports, (kept, reports) with one
dict per step run (step, parameters, input, kept, note, summary: the line the CLI prints).)doc");

  // ------------------------------------------------------------------------------- boundary
  m.def(
      "boundary",
      [](const py::handle& points, const std::string& method, const std::string& axis,
         const std::string& hull, double slice_thickness, double alpha, double offset,
         double alpha_fraction, double offset_fraction) {
        const Points P = points_arg(points, "points", 0);
        BoundaryOptions o;
        o.method = parse_boundary_method(method);
        if (axis != "z" && axis != "x") throw InputError("axis '" + axis + "': use z or x");
        if (hull != "qhull" && hull != "cgal")
          throw InputError("hull '" + hull + "': use qhull or cgal");
        o.axis = axis == "x" ? SliceAxis::X : SliceAxis::Z;
        o.hull = hull == "cgal" ? HullEngine::Cgal : HullEngine::Qhull;
        o.slice_thickness = slice_thickness;
        if (o.method == BoundaryMethod::AlphaShape) o.alpha = alpha;
        if (o.method == BoundaryMethod::AlphaWrap) {
          o.wrap_alpha = alpha;
          o.wrap_offset = offset;
          if (alpha_fraction != 0.0) o.wrap_alpha_fraction = alpha_fraction;
          if (offset_fraction != 0.0) o.wrap_offset_fraction = offset_fraction;
        }
        const Eigen::MatrixX3d samples = P.matrix();
        Boundary b;
        std::string report;
        {
          py::gil_scoped_release release;
          b = compute_boundary(samples, o);
          report = boundary_report_json(b, measure_boundary(b, samples), samples);
        }
        return py::make_tuple(to_array(b.mesh.V), to_array(b.mesh.F), json_loads(report));
      },
      py::arg("points"), py::arg("method") = "slices", py::kw_only(), py::arg("axis") = "z",
      py::arg("hull") = "qhull", py::arg("slice_thickness") = 0.0, py::arg("alpha") = 0.0,
      py::arg("offset") = 0.0, py::arg("alpha_fraction") = 0.0, py::arg("offset_fraction") = 0.0,
      R"doc(The workspace boundary of demonstration samples (section III-A), as `workspan boundary`:
a closed, manifold, outward-oriented triangle mesh.

points: (n, 3) float64 samples, metres.
method: "slices" (the paper's stacked 2D hulls), "convex" (3D hull), "alpha-shape" or
  "alpha-wrap".
axis: slices along "z" (horizontal bands) or "x"; slice_thickness: band thickness H, metres
  (0: from the data).
hull: convex: "qhull" or "cgal".
alpha: alpha-shape: squared radius, m^2 (0: 8 x CGAL's optimal); alpha-wrap: radius, metres
  (0: 1/20 of the bounding-box diagonal). offset: alpha-wrap offset, metres (0: 1/600 of the
  diagonal). alpha_fraction, offset_fraction: alpha-wrap, as fractions of the diagonal.
Returns: (vertices, faces, report): (V, 3) float64 metres, (F, 3) int32, and the dict of
`workspan boundary --report` (volume_m3, area_m2, fraction_inside, parameters, seconds...).)doc");

  // ------------------------------------------------------------------------------- measures
  m.def(
      "volume", [](const py::handle& mesh) { return volume(mesh_arg(mesh, "mesh")); },
      py::arg("mesh"),
      R"doc(Signed volume enclosed by a mesh (vertices, faces), m^3: positive for a closed,
outward-oriented boundary.)doc");
  m.def(
      "area", [](const py::handle& mesh) { return area(mesh_arg(mesh, "mesh")); }, py::arg("mesh"),
      "Surface area of a mesh (vertices, faces), m^2.");
  m.def(
      "check_mesh",
      [](const py::handle& mesh) {
        const MeshCheck c = check_mesh(mesh_arg(mesh, "mesh"));
        py::dict d;
        d["ok"] = c.ok();
        d["closed"] = c.closed;
        d["manifold"] = c.manifold;
        d["oriented"] = c.oriented;
        d["outward"] = c.outward;
        d["components"] = c.components;
        d["solids"] = c.solids;
        d["cavities"] = c.cavities;
        d["cavity_volume"] = c.cavity_volume;
        d["degenerate_faces"] = c.degenerate_faces;
        d["zero_area_faces"] = c.zero_area_faces;
        d["message"] = c.message;
        return d;
      },
      py::arg("mesh"),
      R"doc(Whether a mesh (vertices, faces) is a valid boundary. Returns a dict: ok, closed,
manifold, oriented, outward, components, solids and cavities (its outward and inward shells,
when they bound a solid), cavity_volume (the cavities' volume over the solids'; a workspace for
landmarks and map is 1 solid, cavities of at most 0.001 aside), degenerate_faces,
zero_area_faces, message.)doc");
  m.def(
      "inside",
      [](const py::handle& mesh, const py::handle& points) {
        const TriangleMesh M = mesh_arg(mesh, "mesh");
        require_closed(M, "the mesh");
        const Eigen::MatrixX3d P = points_arg(points, "points", 0).matrix();
        std::vector<bool> in;
        {
          py::gil_scoped_release release;
          in = inside(M, P);
        }
        py::array_t<bool> out(py::ssize_t(in.size()));
        for (std::size_t i = 0; i < in.size(); ++i) out.mutable_data()[i] = in[i];
        return out;
      },
      py::arg("mesh"), py::arg("points"),
      R"doc(Inside test of every point against a closed mesh (vertices, faces); points on the
boundary count as inside.

points: (n, 3) float64, metres. Returns: (n,) bool.)doc");
  m.def(
      "hausdorff",
      [](const py::handle& a, const py::handle& b, int samples) {
        const TriangleMesh A = mesh_arg(a, "a");
        const TriangleMesh B = mesh_arg(b, "b");
        if (samples < 0) throw InputError("samples = " + std::to_string(samples) + " must be >= 0");
        py::gil_scoped_release release;
        return hausdorff_distance(A, B, samples);
      },
      py::arg("a"), py::arg("b"), py::arg("samples") = 20000,
      R"doc(Symmetric Hausdorff distance between two meshes (vertices, faces), metres: exact
closest-point distances from every vertex plus `samples` area-uniform points of each surface
(fixed seed: reproducible), so a lower bound of the true distance.)doc");
  m.def(
      "iou",
      [](const py::handle& a, const py::handle& b, const std::string& method, int grid) {
        const TriangleMesh A = mesh_arg(a, "a");
        const TriangleMesh B = mesh_arg(b, "b");
        require_closed(A, "mesh a");
        require_closed(B, "mesh b");
        IouOptions o;
        if (method == "auto")
          o.method = IouMethod::Auto;
        else if (method == "corefine")
          o.method = IouMethod::Corefine;
        else if (method == "grid")
          o.method = IouMethod::Grid;
        else
          throw InputError("iou method '" + method + "': use auto, corefine or grid");
        o.grid = grid;
        py::gil_scoped_release release;
        return volume_iou(A, B, o).iou;
      },
      py::arg("a"), py::arg("b"), py::arg("method") = "auto", py::arg("grid") = 96,
      R"doc(Volume intersection over union of two closed meshes (vertices, faces), 0..1.
method: "auto", "corefine" (exact, CGAL) or "grid" (inside tests on `grid` cells along the
longest side).)doc");

  // ------------------------------------------------------------------------------- landmarks
  m.def(
      "landmarks",
      [](const py::handle& master, const py::handle& slave, const std::string& method, int d,
         int count, double c_theta, double c_phi, const std::string& centre) {
        LandmarkOptions o;
        o.method = parse_landmark_method(method);
        o.centre = parse_centre_method(centre);
        o.paper.d = d;
        o.paper.c_theta = c_theta;
        o.paper.c_phi = c_phi;
        o.count = count;
        const TriangleMesh M = mesh_arg(master, "master");
        const TriangleMesh S = mesh_arg(slave, "slave");
        LandmarkPairs pairs;
        {
          py::gil_scoped_release release;
          pairs = compute_landmarks(M, S, o);
        }
        return py::make_tuple(to_array(pairs.master), to_array(pairs.slave),
                              json_loads(landmark_report_json(pairs)));
      },
      py::arg("master"), py::arg("slave"), py::arg("method") = "paper-rays", py::kw_only(),
      py::arg("d") = 10, py::arg("count") = 100, py::arg("c_theta") = PaperRayOptions{}.c_theta,
      py::arg("c_phi") = PaperRayOptions{}.c_phi, py::arg("centre") = "median",
      R"doc(Landmark pairs on a master and a slave boundary (section III-B), as `workspan landmarks`.

master, slave: closed boundaries (vertices, faces), metres.
method: "paper-rays" (the d*d rays of eq. 10-11), "fibonacci" (count quasi-uniform rays) or
  "angle-matched" (boundary vertices paired by direction, improved by bending energy; count
  seed directions).
d: paper-rays per angle (>= 2); c_theta, c_phi: the constants of eq. 11, radians, each
  between -2 pi and 2 pi.
centre: ray origin, "median" (the paper's), "centroid" or "deepest".
Returns: (master_landmarks, slave_landmarks, report): (p, 3) float64 each, metres (row i of
one pairs with row i of the other), and the dict of `workspan landmarks --report`.)doc");

  m.def(
      "read_points",
      [](const std::string& path) {
        Eigen::MatrixX3d P;
        {
          py::gil_scoped_release release;
          P = read_points(path);
        }
        return to_array(P);
      },
      py::arg("path"),
      R"doc(Read the positions of a point file (.csv with x,y,z columns, .xyz, .ply or .pcd), as
`workspan` commands read their --in files: exactly the doubles written.

Returns: (n, 3) float64, metres.)doc");
  m.def(
      "read_mesh",
      [](const std::string& path) {
        TriangleMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = read_mesh(path);
        }
        return mesh_tuple(mesh);
      },
      py::arg("path"),
      R"doc(Read a triangle mesh (.ply, .off, .obj, .stl, .gltf, .glb).

Returns: (vertices, faces): (V, 3) float64 metres and (F, 3) int32 indices from 0.)doc");

  // ------------------------------------------------------------------------------- Map
  py::class_<PyInverse>(m, "Inverse", R"doc(The result of Map.invert for n slave points.

Attributes:
  x            (n, 3) float64: the master positions found (the best iterate where a point did
               not converge), metres
  converged    (n,) bool: |g(x) - y| <= tolerance
  status       list of n str: "converged", "stalled" (a local minimum of |g(x) - y|, typically
               on a fold of g or outside its image) or "max-iterations"
  iterations   (n,) int32: Newton iterations taken
  residual     (n,) float64: |g(x) - y|, metres
  determinant  (n,) float64: det dg/dx at x (<= 0: x lies where g folds))doc")
      .def_readonly("x", &PyInverse::x,
                    "(n, 3) float64: the master positions found (the best iterate where not "
                    "converged), metres.")
      .def_readonly("converged", &PyInverse::converged, "(n,) bool: |g(x) - y| <= tolerance.")
      .def_readonly("status", &PyInverse::status,
                    "list of n str: converged, stalled or max-iterations.")
      .def_readonly("iterations", &PyInverse::iterations, "(n,) int32: Newton iterations taken.")
      .def_readonly("residual", &PyInverse::residual, "(n,) float64: |g(x) - y|, metres.")
      .def_readonly("determinant", &PyInverse::determinant,
                    "(n,) float64: det dg/dx at x (<= 0: g folds there).");

  py::class_<PyMap>(m, "Map", R"doc(A mapping g: master workspace -> slave workspace, any model.

The models (docs/mapping.md, "Mapping models"): "tps", the paper's thin plate spline (see
Spline); "radial", a fold-free star-shaped map about the boundaries' ray origins; "flow", a
fold-free composition of small spline steps. Load one with Map.load(path) from a mapping file of
`workspan tps fit` or `workspan map`, or take it from map(...).mapping. Evaluation is
thread-safe, releases the GIL and runs on all cores.)doc")
      .def_static(
          "load",
          [](const std::string& path) {
            MappingFile f;
            {
              py::gil_scoped_release release;
              f = read_mapping_file(path);
            }
            return PyMap(std::move(f.mapping), std::move(f.slave_boundary));
          },
          py::arg("path"),
          R"doc(Read a mapping file (JSON) of any model and version this workspan knows, as
`workspan apply` reads it; raises InputError naming the file (and the field) when it cannot.)doc")
      .def(
          "save",
          [](const PyMap& g, const std::string& path) {
            py::gil_scoped_release release;
            const TriangleMesh* boundary = g.slave_boundary ? &*g.slave_boundary : nullptr;
            write_output(path, [&](const std::filesystem::path& p) {
              write_mapping(p, g.mapping, {}, boundary);
            });
          },
          py::arg("path"),
          R"doc(Write the mapping file (JSON; doubles exact, so a re-read map evaluates to the same
bits), with the slave boundary when the map carries one. Written whole or not at all.)doc")
      .def("__call__", &evaluate, py::arg("points"), py::kw_only(), py::arg("clamp") = false,
           py::arg("boundary") = py::none(),
           R"doc(g at every point, as `workspan apply` (the same doubles).

points: (n, 3) float64 master positions, metres (or one point of shape (3,)).
clamp: move every output outside the slave boundary onto its closest boundary point
  (`apply --clamp`): the boundary is the one the mapping file carries (`workspan map` writes
  it), or boundary=(vertices, faces), a closed mesh in metres, which wins.
Returns: (n, 3) float64 slave positions, metres (or (3,)).)doc")
      .def("jacobian", &jacobians, py::arg("points"),
           R"doc(dg/dx at every point, analytic.

points: (n, 3) float64 master positions, metres (or one point of shape (3,)).
Returns: (n, 3, 3) float64 (or (3, 3)); J[i, r, c] = d g_r / d x_c at point i (dimensionless).
J.reshape(n, 9) is `workspan apply --jacobian`'s j11..j33.)doc")
      .def("invert", &invert_points, py::arg("points"), py::arg("start") = py::none(),
           py::arg("path") = false, py::arg("tolerance") = 1e-12, py::arg("max_iterations") = 50,
           py::arg("max_step_fraction") = 1.0,
           R"doc(Solve g(x) = y for every slave point y by damped Newton on the analytic Jacobian.

points: (n, 3) float64 slave positions, metres.
start: None (each point starts from the master landmark whose slave landmark is nearest y;
  for the radial model its exact inverse), or master starts: (3,), (1, 3) or (n, 3), metres.
path: False solves the points independently (on all cores); True solves them in order, each
  from the previous solution, so that a densely sampled path stays on one branch of g.
tolerance: converged when |g(x) - y| <= tolerance (metres).
max_iterations: Newton iterations per point at most.
max_step_fraction: longest step as a fraction of the master landmarks' radius.
Returns: an Inverse (x, converged, status, iterations, residual, determinant).)doc")
      .def_property_readonly(
          "model", [](const PyMap& g) { return std::string(map_model_name(g.mapping.model())); },
          "\"tps\", \"radial\" or \"flow\".")
      .def_property_readonly(
          "source", [](const PyMap& g) { return to_array(g.mapping.source()); },
          "(n, 3) float64: the master landmarks the mapping was fitted to, metres.")
      .def_property_readonly(
          "target", [](const PyMap& g) { return to_array(g.mapping.target()); },
          "(n, 3) float64: the slave landmarks, row i pairs with source row i, metres.")
      .def_property_readonly(
          "residuals", [](const PyMap& g) { return to_array(g.mapping.landmark_residuals()); },
          "(n, 3) float64: g(source_i) - target_i, metres.")
      .def_property_readonly(
          "slave_boundary",
          [](const PyMap& g) -> py::object {
            if (!g.slave_boundary) return py::none();
            return mesh_tuple(*g.slave_boundary);
          },
          "(vertices, faces) of the slave boundary the mapping file carries (`workspan map` "
          "writes it, for clamping), or None.")
      .def_property_readonly(
          "spline",
          [](const PyMap& g) -> py::object {
            if (!g.mapping.tps()) return py::none();
            return py::cast(PySpline(g.mapping, g.slave_boundary));
          },
          "The thin plate spline (a Spline) when the model is \"tps\", else None.")
      .def("__repr__", [](const PyMap& g) {
        return "<workspan.Map model=" + std::string(map_model_name(g.mapping.model())) + ", " +
               std::to_string(g.mapping.source().rows()) + " landmark pairs>";
      });

  // ------------------------------------------------------------------------------- Spline
  py::class_<PySpline, PyMap>(m, "Spline", R"doc(The thin plate spline g of section II (eq. 2-7).

g(x) = b0 + B^T x + sum_i w_i U(||x - r_i||), fitted so that g(r_i) = t_i for landmark pairs
(r_i, t_i) in metres. Kernels U (docs/spline.md, "Kernels"): "paper" r^2 ln(r^2) (eq. 3, the
2D thin plate spline; scipy's thin_plate_spline gives the same interpolant), "biharmonic" r (the
3D minimiser of eq. 1), "wendland" (1 - r/R)^4_+ (4 r/R + 1) with support R (sparse, solved by
CHOLMOD).
A Spline is a Map: it evaluates, differentiates and inverts the same way.)doc")
      .def_static(
          "fit",
          [](const py::handle& source, const py::handle& target, const std::string& kernel,
             double lam, const py::object& support, const std::string& solver,
             const std::string& precision) {
            FitOptions fit;
            fit.kernel = kernel_arg(kernel);
            fit.lambda = lam;
            fit.support = support.is_none() ? 0.0 : number_arg(support, "support");
            if (solver != "nullspace" && solver != "lu") {
              throw InputError("unknown solver '" + solver + "'; use nullspace or lu");
            }
            fit.solver = solver == "lu" ? Solver::LU : Solver::NullSpace;
            if (precision != "auto" && precision != "double") {
              throw InputError("unknown precision '" + precision + "'; use auto or double");
            }
            fit.precision = precision == "double" ? Precision::Double : Precision::Auto;
            const Eigen::MatrixX3d S = points_arg(source, "source", 0).matrix();
            const Eigen::MatrixX3d T = points_arg(target, "target", 0).matrix();
            std::optional<PySpline> g;
            {
              py::gil_scoped_release release;
              g.emplace(Mapping(fit_spline(S, T, fit)));  // dense, or CHOLMOD for Wendland
            }
            return std::move(*g);
          },
          py::arg("source"), py::arg("target"), py::arg("kernel") = "biharmonic",
          py::arg("lam") = 0.0, py::arg("support") = py::none(), py::arg("solver") = "nullspace",
          py::arg("precision") = "auto",
          R"doc(Fit g with g(source_i) = target_i (lam = 0) or the smoothing spline (lam > 0), as
`workspan tps fit` does.

source: (n, 3) float64 master landmarks r_i, metres (n >= 4, not coplanar).
target: (n, 3) float64 slave landmarks t_i, metres; row i pairs with source row i.
kernel: "biharmonic" (U = r, the default here), "paper" (U = r^2 ln r^2, the CLI's default) or
  "wendland" (needs support).
lam: smoothing >= 0, in the units of U (m^2 for paper, m for biharmonic, 1 for wendland).
support: Wendland support radius R, metres.
solver: "nullspace" (QR projection + Cholesky) or "lu" (the paper's L^-1 Q).
precision: "auto" (from 1,000 landmarks the nullspace Cholesky is factored in float and refined
  in double where the system is well enough conditioned; `refinement_steps` says so) or
  "double".
Raises InputError for bad landmarks (too few, coplanar, count mismatch, one source with two
targets) and ComputeError for a singular or badly conditioned system (try lam > 0).)doc")
      .def_static(
          "load",
          [](const std::string& path) {
            std::optional<PySpline> g;
            {
              py::gil_scoped_release release;
              MappingFile f = read_mapping_file(path);
              if (!f.mapping.tps()) {
                // read_mapping's refusal, with its message.
                (void)read_mapping(path);
              }
              g.emplace(std::move(f.mapping), std::move(f.slave_boundary));
            }
            return std::move(*g);
          },
          py::arg("path"),
          R"doc(Read a thin plate spline mapping file (version 1, as `workspan tps fit` writes it);
a file of another model is refused with the CLI's message (use Map.load for any model).)doc")
      .def(
          "save",
          [](const PySpline& g, const std::string& path) {
            py::gil_scoped_release release;
            const TriangleMesh* boundary = g.slave_boundary ? &*g.slave_boundary : nullptr;
            write_output(path, [&](const std::filesystem::path& p) {
              write_mapping(p, g.spline(), {}, boundary);
            });
          },
          py::arg("path"),
          R"doc(Write the mapping file, byte for byte what `workspan tps fit` writes for the same
landmarks and options. Written whole or not at all.)doc")
      .def_property_readonly(
          "kernel", [](const PySpline& g) { return std::string(kernel_name(g.spline().kernel())); },
          "\"paper\", \"biharmonic\" or \"wendland\".")
      .def_property_readonly(
          "lam", [](const PySpline& g) { return g.spline().parts().lambda; },
          "The smoothing lambda of the fit (0: interpolating).")
      .def_property_readonly(
          "support", [](const PySpline& g) { return g.spline().parts().support; },
          "Wendland support radius R, metres (0 for the global kernels).")
      .def_property_readonly(
          "centres", [](const PySpline& g) { return to_array(g.spline().parts().centres); },
          "(c, 3) float64: the kernel centres r_i (the distinct sources), metres.")
      .def_property_readonly(
          "weights", [](const PySpline& g) { return to_array(g.spline().parts().weights); },
          "(c, 3) float64: the kernel weights w_i, in the normalised frame (mapping file).")
      .def_property_readonly(
          "affine",
          [](const PySpline& g) { return to_array(Eigen::MatrixXd(g.spline().parts().affine)); },
          "(4, 3) float64: b0; b1..b3 of the affine part, in the normalised frame.")
      .def_property_readonly(
          "normalisation",
          [](const PySpline& g) {
            const SplineParts& p = g.spline().parts();
            return py::make_tuple(to_array(Eigen::MatrixX3d(p.centre.transpose())), p.scale);
          },
          "(centre, scale): x^ = (x - centre) / scale, centre (1, 3) and scale in metres.")
      .def_property_readonly(
          "max_residual",
          [](const PySpline& g) {
            const Eigen::MatrixX3d r = g.spline().landmark_residuals();
            return r.rows() ? r.rowwise().norm().maxCoeff() : 0.0;
          },
          "Largest |g(r_i) - t_i| over the landmark pairs, metres (0 up to rounding at lam = 0).")
      .def_property_readonly(
          "bending_energy", [](const PySpline& g) { return g.spline().bending_energy(); },
          "s * sum over x, y, z of w^T K w in the original units (>= 0; 0 exactly when g is "
          "affine; s = -1 for biharmonic).")
      .def_property_readonly(
          "condition", [](const PySpline& g) { return g.spline().condition_estimate(); },
          "1-norm condition estimate of the solved system (NaN when unknown).")
      .def_property_readonly(
          "refinement_steps", [](const PySpline& g) { return g.spline().refinement_steps(); },
          "0 when the fit factored its system in double; k > 0 when it factored it in float and "
          "refined the solution in double in k steps (precision=\"auto\").")
      .def(
          "is_affine", [](const PySpline& g, double tol) { return g.spline().is_affine(tol); },
          py::arg("tol") = 1e-9,
          "True when every kernel weight is negligible (max |w| <= tol (1 + max |affine|)).")
      .def_property_readonly(
          "report", [](const PySpline& g) { return spline_report(g.spline()); },
          R"doc(The fit report (what `workspan tps fit` prints) as a dict: pairs, centres, kernel,
lambda, support, max_residual (metres), bending_energy, condition, affine (bool).)doc")
      .def("__repr__", [](const PySpline& g) {
        return "<workspan.Spline kernel=" + std::string(kernel_name(g.spline().kernel())) + ", " +
               std::to_string(g.spline().parts().source.rows()) + " landmark pairs>";
      });
}
