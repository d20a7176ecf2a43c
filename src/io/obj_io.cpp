// Wavefront OBJ meshes: "v x y z" vertices and "f" polygons (i, i/t, i//n, i/t/n; negative
// indices count back from the last vertex). Texture, normal, group and material lines are
// read past.
#include "io/formats.h"
#include "io/io_util.h"

namespace evorec::io::detail {

Decoded DecodeObj(const std::string& file, std::string_view data) {
  Decoded out;
  std::vector<Eigen::Vector3d> verts;  // in double: StoreWide picks an origin for far-away meshes
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::vector<uint32_t> corners;
  struct PendingFace {
    size_t line;
    size_t first, count;  // into `indices`
  };
  std::vector<int64_t> indices;
  std::vector<PendingFace> pending;
  while (lines.Next(&line)) {
    Split(line, &tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
    if (tok[0] == "v") {
      double x, y, z;
      if (tok.size() < 4 || !ParseNumber(tok[1], &x) || !ParseNumber(tok[2], &y) ||
          !ParseNumber(tok[3], &z))
        DataError(file, at + "expected 'v x y z', found " + Quote(line));
      verts.emplace_back(x, y, z);
    } else if (tok[0] == "f") {
      if (tok.size() < 4)
        DataError(file, at + "a face needs at least 3 vertices, found " + std::to_string(tok.size() - 1));
      PendingFace f{lines.line_number(), indices.size(), tok.size() - 1};
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k].substr(0, tok[k].find('/'));
        int64_t i;
        if (!ParseNumber(t, &i) || i == 0)
          DataError(file, at + "face corner " + Quote(tok[k]) +
                              " is not a vertex index (1-based, or negative from the end)");
        if (i < 0) {  // relative to the vertices defined so far
          if (-i > int64_t(verts.size()))
            DataError(file, at + "relative index " + std::to_string(i) + " reaches before the first "
                                 "vertex (" + std::to_string(verts.size()) + " defined so far)");
          i = int64_t(verts.size()) + i + 1;
        }
        indices.push_back(i - 1);
      }
      pending.push_back(f);
    }
  }
  out.faces.reserve(pending.size());
  for (const PendingFace& f : pending) {
    corners.clear();
    for (size_t k = 0; k < f.count; ++k) {
      const int64_t i = indices[f.first + k];
      if (i >= int64_t(verts.size()))
        DataError(file, "line " + std::to_string(f.line) + ": vertex index " + std::to_string(i + 1) +
                            " out of range (" + std::to_string(verts.size()) + " vertices)");
      corners.push_back(uint32_t(i));
    }
    AddPolygon(file, "line " + std::to_string(f.line) + ": ", corners.data(), corners.size(),
               verts.size(), &out.faces);
  }
  if (verts.empty()) DataError(file, "no 'v x y z' vertex lines found; is this an OBJ file?");
  StoreWide(verts, &out.cloud);
  out.info.format = "obj";
  out.info.points = verts.size();
  out.info.fields = {"x", "y", "z"};
  return out;
}

std::string EncodeObj(const Mesh& mesh) {
  std::string s = "# written by evorec\n";
  s.reserve(mesh.vertices.size() * 32 + mesh.faces.size() * 24);
  for (const Point& p : mesh.vertices) {
    s += "v ";
    for (int c = 0; c < 3; ++c) {
      if (c) s += ' ';
      if (mesh.origin.isZero()) AppendFloat(&s, p[c]);
      else AppendDouble(&s, mesh.origin[c] + double(p[c]));
    }
    s += '\n';
  }
  for (auto& f : mesh.faces)
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " +
         std::to_string(f[2] + 1) + "\n";
  return s;
}

}  // namespace evorec::io::detail
