#include "common.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace rgnf::python {
namespace {

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << '(';
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s << (k ? ", " : "") << a.shape(k);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

std::string expected_shape(const char* name, py::ssize_t rows, py::ssize_t cols) {
  const std::string r = rows >= 0 ? std::to_string(rows) : std::string("#") + name;
  return "(" + r + ", " + std::to_string(cols) + ")";
}

// Any array-like as an ndarray (lists and other buffers are converted by numpy here).
py::array as_array(py::handle obj, const char* fn, const char* name) {
  if (obj.is_none()) throw InvalidInputError(std::string(fn) + ": " + name + " is None, expected an array");
  py::array a = py::array::ensure(obj);
  if (!a) {
    throw InvalidInputError(std::string(fn) + ": " + name + " must be a numpy array or array-like, got " +
                          py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
  }
  return a;
}

void check_2d(const py::array& a, const char* fn, const char* name, py::ssize_t cols, py::ssize_t rows) {
  if (a.ndim() != 2 || a.shape(1) != cols || (rows >= 0 && a.shape(0) != rows)) {
    throw InvalidInputError(std::string(fn) + ": " + name + " must have shape " + expected_shape(name, rows, cols) +
                          ", got shape " + shape_text(a));
  }
}

}  // namespace

DoubleArray double_rows(py::handle obj, const char* fn, const char* name, py::ssize_t cols, py::ssize_t rows) {
  if (DoubleArray::check_(obj)) {  // already float64 and C-contiguous: viewed as it is
    auto a = py::reinterpret_borrow<py::array>(obj);
    check_2d(a, fn, name, cols, rows);
    return py::reinterpret_borrow<DoubleArray>(obj);
  }
  py::array a = as_array(obj, fn, name);
  check_2d(a, fn, name, cols, rows);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InvalidInputError(std::string(fn) + ": " + name + " must hold real numbers, got dtype " + dtype_text(a));
  }
  auto converted = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!converted) throw py::error_already_set();
  return converted;
}

IntArray int_rows(py::handle obj, const char* fn, const char* name, py::ssize_t cols) {
  if (IntArray::check_(obj)) {
    auto a = py::reinterpret_borrow<py::array>(obj);
    check_2d(a, fn, name, cols, -1);
    return py::reinterpret_borrow<IntArray>(obj);
  }
  py::array a = as_array(obj, fn, name);
  check_2d(a, fn, name, cols, -1);
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw InvalidInputError(std::string(fn) + ": " + name + " must hold integer vertex indices, got dtype " +
                          dtype_text(a));
  }
  if (a.size() > 0 && a.dtype().itemsize() >= 4 && !(kind == 'i' && a.dtype().itemsize() == 4)) {
    // int64 / uint32 / uint64: a value beyond int32 would wrap into a valid-looking index.
    const py::object lo = a.attr("min")(), hi = a.attr("max")();
    if (lo < py::int_(std::numeric_limits<std::int32_t>::min()) ||
        hi > py::int_(std::numeric_limits<std::int32_t>::max())) {
      throw InvalidInputError(std::string(fn) + ": " + name + " has indices outside the int32 range (min " +
                            py::str(lo).cast<std::string>() + ", max " + py::str(hi).cast<std::string>() + ")");
    }
  }
  auto converted = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!converted) throw py::error_already_set();
  return converted;
}

DoubleArray double_vector(py::handle obj, const char* fn, const char* name, py::ssize_t size) {
  py::array a = DoubleArray::check_(obj) ? py::reinterpret_borrow<py::array>(obj) : as_array(obj, fn, name);
  if (a.ndim() != 1 || (size >= 0 && a.shape(0) != size)) {
    throw InvalidInputError(std::string(fn) + ": " + name + " must have shape (" +
                          (size >= 0 ? std::to_string(size) : std::string("n")) + ",), got shape " + shape_text(a));
  }
  if (DoubleArray::check_(a)) return py::reinterpret_borrow<DoubleArray>(a);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InvalidInputError(std::string(fn) + ": " + name + " must hold real numbers, got dtype " + dtype_text(a));
  }
  auto converted = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!converted) throw py::error_already_set();
  return converted;
}

std::vector<Index> index_list(py::handle obj, const char* fn, const char* name) {
  const py::array a = obj.is_none() ? py::array() : py::array::ensure(obj);
  if (!a) PyErr_Clear();
  const bool integral = a && (a.dtype().kind() == 'i' || a.dtype().kind() == 'u');
  if (!a || a.ndim() != 1 || (!integral && a.size() > 0)) {
    throw InvalidInputError(std::string(fn) + ": " + name + " must be a 1-D sequence of integer indices" +
                            (a ? ", got shape " + shape_text(a) + " of dtype " + dtype_text(a) : std::string()));
  }
  const auto ids = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!ids) throw py::error_already_set();
  return std::vector<Index>(ids.data(), ids.data() + ids.size());
}

std::vector<double> value_list(py::handle obj, const char* fn, const char* name, bool* scalar) {
  const py::array a = obj.is_none() ? py::array() : py::array::ensure(obj);
  if (!a) PyErr_Clear();
  const char kind = a ? a.dtype().kind() : '?';
  const bool numeric = kind == 'f' || kind == 'i' || kind == 'u';
  if (!a || a.ndim() > 1 || (!numeric && a.size() > 0)) {
    throw InvalidInputError(std::string(fn) + ": " + name + " must be a number or a 1-D sequence of numbers" +
                            (a ? ", got shape " + shape_text(a) + " of dtype " + dtype_text(a) : std::string()));
  }
  if (scalar) *scalar = a.ndim() == 0;
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!v) throw py::error_already_set();
  return std::vector<double>(v.data(), v.data() + v.size());
}

py::object finite_or_none(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

MeshArrays mesh_arrays(py::handle V, py::handle F, const char* fn) {
  return MeshArrays{double_rows(V, fn, "V"), int_rows(F, fn, "F")};
}

// --- Progress -----------------------------------------------------------------------------------

ProgressBridge::ProgressBridge(py::object callback)
    : callback_(std::move(callback)), last_check_(std::chrono::steady_clock::now()) {
  if (!callback_.is_none() && !PyCallable_Check(callback_.ptr())) {
    throw py::type_error("progress must be a callable progress(fraction, stage) -> bool, got " +
                         py::str(py::type::of(callback_).attr("__name__")).cast<std::string>());
  }
  const py::module_ threading = py::module_::import("threading");
  main_thread_ = threading.attr("current_thread")().is(threading.attr("main_thread")());
}

ProgressCallback ProgressBridge::callback() {
  if (callback_.is_none() && !main_thread_) return {};  // nothing to call, no signals to see
  return [this](double fraction, std::string_view stage) { return report(fraction, stage); };
}

bool ProgressBridge::report(double fraction, std::string_view stage) {
  if (error_) return false;  // already cancelling
  if (callback_.is_none()) {
    // Only the main thread receives signals: look every 100 ms, not at every report.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(100)) return true;
    last_check_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error_.emplace();  // fetches the KeyboardInterrupt (or whatever the handler raised)
      return false;
    }
    return true;
  }
  py::gil_scoped_acquire gil;
  try {
    const py::object result = callback_(fraction, py::str(stage.data(), stage.size()));
    if (result.is_none()) return true;
    const int truth = PyObject_IsTrue(result.ptr());
    if (truth < 0) throw py::error_already_set();
    return truth != 0;
  } catch (py::error_already_set& e) {
    error_.emplace(std::move(e));
    return false;
  }
}

void ProgressBridge::rethrow_python_error() {
  if (!error_) return;
  py::error_already_set e = std::move(*error_);
  error_.reset();
  throw e;
}

std::string join_choices(std::initializer_list<std::string_view> names) {
  std::string out;
  size_t k = 0;
  for (const std::string_view n : names) {
    if (k > 0) out += (k + 1 == names.size()) ? " or " : ", ";
    out += n;
    ++k;
  }
  return out;
}

}  // namespace rgnf::python
