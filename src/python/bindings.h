// What the pieces of the Python module (_evorec) share: the cloud it hands to Python, the
// numpy conversions, the keyword options and the error translation.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "io/model_db.h"

namespace evorec::python {

namespace py = pybind11;

/// A scan as Python holds it: the cloud, the reader's warnings (they go into the result's
/// warnings, as the CLI's do), the name that messages use, and its image grid when it is
/// organized (a depth camera's width x height points, row-major; 0 x 0 otherwise), which
/// detect's depth-camera filters need, as `evorec detect` takes it from the PCD header.
struct PyCloud {
  Cloud cloud;
  std::vector<std::string> warnings;
  std::string name = "points";
  size_t width = 0, height = 0;
};

using Database = std::shared_ptr<io::ModelDatabase>;

/// An (N, 3) float32 or float64 array as a cloud, or an organized (H, W, 3) one (an image of
/// points, NaN where nothing returned) as a cloud with that grid (caller's frame; the origin
/// chosen as the readers choose it); Error kDataErr naming the shape or dtype otherwise.
PyCloud CloudFromArray(const py::array& points);
/// The points in the caller's frame, (N, 3) float64.
py::array_t<double> CloudPoints(const Cloud& cloud);

/// The keyword options of `function` as a command line parsed by `app` (the CLI's own flags:
/// particles=24 -> --particles 24, remove_plane=True -> --remove-plane). An unknown keyword, or
/// one of `file_options` (the CLI's input and output files), is a TypeError naming it; a bad
/// value is Error kUsage with CLI11's message.
void ParseOptions(CLI::App* app, const py::dict& options, const std::string& function,
                  const std::vector<std::string>& file_options);

/// Turns evorec::Error into the evorec.Error subclass of its exit code (evorec/_errors.py).
void RegisterErrorTranslator();

/// The JSON text of a recognition / detection (the GIL released while it runs).
std::string RecognizeJson(const Database& db, const PyCloud& target, const py::dict& options);
std::string DetectJson(const Database& db, const PyCloud& scene, const py::dict& options);

}  // namespace evorec::python
