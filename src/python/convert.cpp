// numpy arrays <-> clouds, and Python keyword options -> the CLI's flags.
#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "python/bindings.h"

namespace evorec::python {
namespace {

std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

template <typename T>
std::vector<Eigen::Vector3d> Rows(const py::array& points) {
  const auto v = points.unchecked<T, 2>();
  std::vector<Eigen::Vector3d> rows(size_t(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    rows[size_t(i)] = {double(v(i, 0)), double(v(i, 1)), double(v(i, 2))};
  return rows;
}

// A keyword's value as the CLI would read it: numbers as Python prints them (round trip),
// sequences (crop, viewpoint) as blank-separated numbers.
std::string ValueText(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) ||
      py::isinstance<py::array>(value)) {
    std::string s;
    for (const py::handle& x : py::iter(value)) s += (s.empty() ? "" : " ") + ValueText(x);
    return s;
  }
  return py::str(value).cast<std::string>();
}

}  // namespace

PyCloud CloudFromArray(const py::array& points) {
  const py::dtype dt = points.dtype();
  // Native-endian float32 / float64 only (array_t's check compares the dtypes, not their kind).
  const bool f32 = py::isinstance<py::array_t<float>>(points);
  const bool f64 = py::isinstance<py::array_t<double>>(points);
  const bool image = points.ndim() == 3 && points.shape(0) > 1 && points.shape(1) > 0;
  if (!(points.ndim() == 2 || image) || points.shape(points.ndim() - 1) != 3 || !(f32 || f64))
    Fail(ExitCode::kDataErr, std::string("points: expected an (N, 3) or organized (H, W, 3) "
                                         "array of float32 or float64, got shape ") +
                                 ShapeText(points) + " and dtype " +
                                 std::string(py::str(py::handle(dt))));
  // An image's rows one after another, as an organized PCD stores them.
  const py::array rows = image ? py::array(points.attr("reshape")(-1, 3)) : points;
  PyCloud c;
  c.cloud = FromAbsolute(f32 ? Rows<float>(rows) : Rows<double>(rows));
  if (image) c.height = size_t(points.shape(0)), c.width = size_t(points.shape(1));
  return c;
}

py::array_t<double> CloudPoints(const Cloud& cloud) {
  py::array_t<double> out({py::ssize_t(cloud.size()), py::ssize_t(3)});
  auto v = out.mutable_unchecked<2>();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = Absolute(cloud, i);
    for (int k = 0; k < 3; ++k) v(py::ssize_t(i), k) = p[k];
  }
  return out;
}

void ParseOptions(CLI::App* app, const py::dict& options, const std::string& function,
                  const std::vector<std::string>& file_options) {
  std::vector<std::string> argv;
  for (const auto& [key, value] : options) {
    const std::string name = key.cast<std::string>();
    std::string flag = "--" + name;
    std::replace(flag.begin(), flag.end(), '_', '-');
    const CLI::Option* opt = app->get_option_no_throw(flag);
    const bool file =
        std::find(file_options.begin(), file_options.end(), name) != file_options.end();
    if (opt == nullptr || file || name.find('-') != std::string::npos)
      throw py::type_error(function + "() got an unexpected keyword argument '" + name + "'" +
                           (file ? " (a file option of the CLI: the Python API takes and returns "
                                   "objects, write files yourself)"
                                 : ""));
    if (opt->get_expected_max() == 0) {  // a flag: True sets it, False its --no- form if any
      if (!py::isinstance<py::bool_>(value))
        throw py::type_error(function + "() argument '" + name + "' must be a bool");
      const std::string no = "--no-" + flag.substr(2);  // depth_filter=False: --no-depth-filter
      if (value.cast<bool>())
        argv.push_back(flag);
      else if (app->get_option_no_throw(no) != nullptr)
        argv.push_back(no);
      continue;
    }
    if (py::isinstance<py::bool_>(value) || value.is_none())
      throw py::type_error(function + "() argument '" + name + "' must be a number or a string");
    argv.push_back(flag);
    argv.push_back(ValueText(value));
  }
  std::reverse(argv.begin(), argv.end());  // CLI11 takes the vector from its back
  try {
    app->parse(argv);
  } catch (const CLI::ParseError& e) {
    Fail(ExitCode::kUsage, e.what());
  }
}

void RegisterErrorTranslator() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const py::object make = py::module_::import("evorec._errors").attr("error_for");
      const py::object exc = make(int(e.code()), e.what());
      PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
    }
  });
}

}  // namespace evorec::python
