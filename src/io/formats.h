// Internal: one decoder and encoder per file format, working on in-memory bytes so that
// stdin, size checks and sniffing are handled once in cloud_io.cpp.
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "io/cloud_io.h"

namespace evorec::io::detail {

using Decoded = FileContents;

Decoded DecodePcd(const std::string& file, std::string_view data);
Decoded DecodePly(const std::string& file, std::string_view data);
Decoded DecodeXyz(const std::string& file, std::string_view data);
Decoded DecodeObj(const std::string& file, std::string_view data);
Decoded DecodeStl(const std::string& file, std::string_view data);

/// width x height (row-major) when both are non-zero and width * height == cloud.size(), else
/// an unorganized n x 1 cloud.
std::string EncodePcd(const Cloud& cloud, Format format, size_t width = 0, size_t height = 0);
/// Vertices are relative to `origin`; a non-zero origin writes double x y z (origin + point).
std::string EncodePly(const std::vector<Point>& points, const std::vector<Point>& normals,
                      const std::vector<std::array<uint32_t, 3>>& faces, Format format,
                      const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());
std::string EncodeXyz(const Cloud& cloud);
std::string EncodeObj(const Mesh& mesh);
std::string EncodeStl(const Mesh& mesh, bool ascii);

/// Appends a face-index triangle fan (polygons with > 3 corners) after range checks.
void AddPolygon(const std::string& file, const std::string& where, const uint32_t* idx,
                size_t corners, size_t vertex_count, std::vector<std::array<uint32_t, 3>>* faces);

}  // namespace evorec::io::detail
