// The extension module evorec._evorec: the model database, clouds, and the two runs. The
// package around it (evorec/__init__.py) checks and converts the points and wraps the results.
#include <pybind11/stl.h>

#include "core/log.h"
#include "core/version.h"
#include "detect/options.h"
#include "io/cloud_io.h"
#include "python/bindings.h"

namespace py = pybind11;
using evorec::python::Database;
using evorec::python::PyCloud;

namespace {

Database LoadDatabase(const std::string& folder) {
  py::gil_scoped_release release;
  return std::make_shared<evorec::io::ModelDatabase>(evorec::io::LoadModelDatabase(folder));
}

PyCloud ReadCloud(const std::string& path) {
  PyCloud c;
  c.name = path;
  evorec::io::FileInfo info;
  {
    py::gil_scoped_release release;
    c.cloud = evorec::io::ReadCloud(path, &info);
  }
  c.warnings = info.warnings;
  if (evorec::detect::IsImageGrid(info.width, info.height, c.cloud.size()))
    c.width = info.width, c.height = info.height;
  return c;
}

// (height, width), numpy's order for an image: points.reshape(*grid, 3) is the image.
py::object Grid(const PyCloud& c) {
  if (c.width == 0) return py::none();
  return py::make_tuple(c.height, c.width);
}

std::string Repr(const PyCloud& c) {
  const std::string grid =
      c.width == 0 ? ""
                   : ", organized " + std::to_string(c.width) + " x " + std::to_string(c.height);
  return "<evorec.Cloud " + c.name + ": " + std::to_string(c.cloud.size()) + " points" + grid + ">";
}

std::vector<std::string> ModelNames(const evorec::io::ModelDatabase& db) {
  std::vector<std::string> names;
  for (const auto& m : db.models) names.push_back(m.name);
  return names;
}

py::object Viewpoint(const PyCloud& c) {
  if (!c.cloud.sensor_origin) return py::none();
  const Eigen::Vector3d& v = *c.cloud.sensor_origin;
  return py::array_t<double>(3, v.data());
}

}  // namespace

PYBIND11_MODULE(_evorec, m) {
  m.doc() = "evorec's C++ core (use the evorec package, not this module)";
  m.attr("__version__") = evorec::kVersion;
  // Warnings and notes go into each result's "warnings"; nothing is printed to stderr.
  evorec::log::SetLevel(evorec::log::Level::kQuiet);
  evorec::python::RegisterErrorTranslator();

  py::class_<evorec::io::ModelDatabase, std::shared_ptr<evorec::io::ModelDatabase>>(m,
                                                                                    "ModelDatabase")
      .def(py::init([](const py::object& path) {
             return LoadDatabase(py::str(py::module_::import("os").attr("fspath")(path)));
           }),
           py::arg("path"))
      .def_property_readonly("path", [](const evorec::io::ModelDatabase& db) { return db.folder; })
      .def_property_readonly("names", &ModelNames)
      .def_property_readonly("warnings",
                             [](const evorec::io::ModelDatabase& db) { return db.warnings; })
      .def("__len__", [](const evorec::io::ModelDatabase& db) { return db.models.size(); })
      .def("__repr__", [](const evorec::io::ModelDatabase& db) {
        return "<evorec.ModelDatabase " + db.folder + ": " + std::to_string(db.models.size()) +
               " models>";
      });

  py::class_<PyCloud>(m, "Cloud")
      .def(py::init(&evorec::python::CloudFromArray), py::arg("points"))
      .def_property_readonly("points",
                             [](const PyCloud& c) { return evorec::python::CloudPoints(c.cloud); })
      .def_property_readonly("viewpoint", &Viewpoint)
      .def_property_readonly("grid", &Grid)
      .def_readonly("warnings", &PyCloud::warnings)
      .def_readonly("name", &PyCloud::name)
      .def("__len__", [](const PyCloud& c) { return c.cloud.size(); })
      .def("__repr__", &Repr);

  m.def(
      "read_cloud",
      [](const py::object& path) {
        return ReadCloud(py::str(py::module_::import("os").attr("fspath")(path)));
      },
      py::arg("path"));
  m.def("recognize", &evorec::python::RecognizeJson, py::arg("db"), py::arg("target"),
        py::arg("options"));
  m.def("detect", &evorec::python::DetectJson, py::arg("db"), py::arg("scene"), py::arg("options"));
}
