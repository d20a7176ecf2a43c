// Organized clouds (a sensor's image grid, NaN where it returned nothing) written as PCD with
// WIDTH x HEIGHT, as depth cameras and PCL write them.
#pragma once
#include <string>

#include "core/cloud.h"
#include "io/cloud_io.h"

namespace evorec::io {

/// Writes `cloud` (width * height points, row-major) atomically as binary PCD; Error
/// kSoftware when the sizes disagree, kCantCreate as WriteCloud.
void WriteOrganizedPcd(const std::string& path, const Cloud& cloud, size_t width, size_t height,
                       bool overwrite = true);
/// The bytes WriteOrganizedPcd writes (format: one of the three PCD kinds).
std::string EncodeOrganizedPcd(const Cloud& cloud, size_t width, size_t height,
                               Format format = Format::kPcdBinary);

}  // namespace evorec::io
