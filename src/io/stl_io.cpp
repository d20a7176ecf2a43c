// STL meshes, binary (80-byte header, uint32 count, 50 bytes per triangle) and ASCII
// ("solid ... facet normal ... outer loop vertex x y z ..."). Identical corners are merged
// into one vertex so clouds read from STL have no triplicated points.
#include <cstring>
#include <unordered_map>

#include <Eigen/Geometry>

#include "io/formats.h"
#include "io/io_util.h"

namespace evorec::io::detail {
namespace {

// Exact-bit vertex merging (float corners of binary STL, double ones of ASCII STL).
template <typename P, typename Bits>
struct VertexMerger {
  struct Key {
    Bits b[3];
    bool operator==(const Key& o) const { return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2]; }
  };
  struct Hash {
    size_t operator()(const Key& k) const {
      return (size_t(k.b[0]) * 73856093u) ^ (size_t(k.b[1]) * 19349663u) ^ (size_t(k.b[2]) * 83492791u);
    }
  };
  std::unordered_map<Key, uint32_t, Hash> map;
  std::vector<P>* verts;
  uint32_t Add(const P& p) {
    static_assert(sizeof(Key) == sizeof(P));
    Key k;
    std::memcpy(k.b, p.data(), sizeof(Key));
    auto [it, inserted] = map.emplace(k, uint32_t(verts->size()));
    if (inserted) verts->push_back(p);
    return it->second;
  }
};

bool LooksBinary(std::string_view data) {
  if (data.size() < 84) return false;
  const uint32_t n = Load<uint32_t>(data.data() + 80, false);
  return 84 + uint64_t(n) * 50 == data.size();
}

}  // namespace

Decoded DecodeStl(const std::string& file, std::string_view data) {
  Decoded out;
  VertexMerger<Point, uint32_t> merge{{}, &out.cloud.points};
  const size_t first = data.find_first_not_of(" \t\r\n");
  // Binary headers may start with "solid" too: a NUL byte early on says binary.
  const bool ascii = !LooksBinary(data) && first != std::string_view::npos &&
                     data.substr(first, 5) == "solid" &&
                     data.substr(0, 1024).find('\0') == std::string_view::npos;
  if (!ascii) {
    if (data.size() < 84)
      DataError(file, "binary STL: expected at least 84 bytes (header and triangle count), found " +
                          std::to_string(data.size()));
    const uint32_t n = Load<uint32_t>(data.data() + 80, false);
    CheckFits(file, "triangles", n, 50, data.size() - 84, data.size(), "binary STL: ");
    out.faces.reserve(n);
    merge.map.reserve(n);
    for (size_t t = 0; t < n; ++t) {
      const char* p = data.data() + 84 + t * 50 + 12;  // skip the stored normal
      std::array<uint32_t, 3> f;
      for (int k = 0; k < 3; ++k)
        f[size_t(k)] = merge.Add(Point(Load<float>(p + 12 * k, false), Load<float>(p + 12 * k + 4, false),
                                       Load<float>(p + 12 * k + 8, false)));
      out.faces.push_back(f);
    }
    out.info.format = "stl binary";
  } else {
    std::vector<Eigen::Vector3d> corners;  // in double: StoreWide picks an origin for far meshes
    VertexMerger<Eigen::Vector3d, uint64_t> wide{{}, &corners};
    LineReader lines(data);
    std::string_view line;
    std::vector<std::string_view> tok;
    uint32_t loop[3];
    int in_loop = -1;  // corners seen in the current loop, -1 outside a loop
    bool in_facet = false;
    while (lines.Next(&line)) {
      Split(line, &tok);
      if (tok.empty()) continue;
      const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
      const std::string_view k = tok[0];
      if (k == "facet" || k == "endfacet") in_facet = k == "facet";
      if (k == "solid" || k == "endsolid" || k == "facet" || k == "endfacet") continue;
      if (k == "outer") {
        in_loop = 0;
      } else if (k == "vertex") {
        double x, y, z;
        if (tok.size() != 4 || !ParseNumber(tok[1], &x) || !ParseNumber(tok[2], &y) ||
            !ParseNumber(tok[3], &z))
          DataError(file, at + "expected 'vertex x y z', found " + Quote(line));
        if (in_loop < 0 || in_loop >= 3)
          DataError(file, at + "vertex outside an 'outer loop' of 3 vertices");
        loop[in_loop++] = wide.Add(Eigen::Vector3d(x, y, z));
      } else if (k == "endloop") {
        if (in_loop != 3)
          DataError(file, at + "facet loop has " + std::to_string(std::max(in_loop, 0)) +
                              " vertices, expected 3");
        out.faces.push_back({loop[0], loop[1], loop[2]});
        in_loop = -1;
      } else {
        DataError(file, at + "unknown ASCII STL keyword " + Quote(k) +
                            " (expected solid, facet, outer loop, vertex, endloop, endfacet, endsolid)");
      }
    }
    if (in_loop >= 0 || in_facet)  // case 37: a cut file would silently lose its last triangle
      DataError(file, "line " + std::to_string(lines.line_number()) +
                          ": the file ends inside a facet (" +
                          (in_loop >= 0 ? std::to_string(in_loop) + " of 3 vertices read"
                                        : std::string("no endfacet")) +
                          "); hint: the file is truncated");
    StoreWide(corners, &out.cloud);
    out.info.format = "stl ascii";
  }
  out.info.points = out.cloud.size();
  out.info.fields = {"x", "y", "z"};
  return out;
}

std::string EncodeStl(const Mesh& mesh, bool ascii) {
  auto normal = [&](const std::array<uint32_t, 3>& f) -> Point {
    const Point& a = mesh.vertices[f[0]];
    const Point n = (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a);
    const float len = n.norm();
    return len > 0 ? Point(n / len) : Point::Zero();
  };
  std::string s;
  if (ascii) {
    s = "solid evorec\n";
    for (auto& f : mesh.faces) {
      const Point n = normal(f);
      s += "facet normal ";
      for (int c = 0; c < 3; ++c) AppendFloat(&s, n[c]), s += c < 2 ? " " : "\n";
      s += "outer loop\n";
      for (uint32_t v : f) {
        s += "vertex ";
        for (int c = 0; c < 3; ++c) {
          if (mesh.origin.isZero()) AppendFloat(&s, mesh.vertices[v][c]);
          else AppendDouble(&s, mesh.origin[c] + double(mesh.vertices[v][c]));
          s += c < 2 ? " " : "\n";
        }
      }
      s += "endloop\nendfacet\n";
    }
    s += "endsolid evorec\n";
    return s;
  }
  s.assign(80, ' ');
  s.replace(0, 28, "binary STL written by evorec");
  Store(&s, uint32_t(mesh.faces.size()), false);
  for (auto& f : mesh.faces) {
    const Point n = normal(f);
    for (int c = 0; c < 3; ++c) Store(&s, n[c], false);
    for (uint32_t v : f)
      for (int c = 0; c < 3; ++c)  // binary STL holds float only: far meshes lose precision here
        Store(&s, ToFloat(mesh.origin[c] + double(mesh.vertices[v][c])), false);
    Store(&s, uint16_t(0), false);
  }
  return s;
}

}  // namespace evorec::io::detail
