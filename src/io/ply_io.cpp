// PLY reader and writer (ascii, binary little and big endian). Vertices with x y z and optional
// nx ny nz; other vertex properties (colour, intensity, confidence) and other elements
// (range_grid, edges) are read past; faces are fanned into triangles with range-checked indices.
#include <cmath>

#include "io/formats.h"
#include "io/io_util.h"

namespace evorec::io::detail {
namespace {

enum class PlyType { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

bool ParseType(std::string_view s, PlyType* t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kI8},    {"int8", PlyType::kI8},     {"uchar", PlyType::kU8},
      {"uint8", PlyType::kU8},   {"short", PlyType::kI16},   {"int16", PlyType::kI16},
      {"ushort", PlyType::kU16}, {"uint16", PlyType::kU16},  {"int", PlyType::kI32},
      {"int32", PlyType::kI32},  {"uint", PlyType::kU32},    {"uint32", PlyType::kU32},
      {"float", PlyType::kF32},  {"float32", PlyType::kF32}, {"double", PlyType::kF64},
      {"float64", PlyType::kF64}};
  for (auto& [name, type] : kNames)
    if (s == name) return *t = type, true;
  return false;
}

size_t TypeSize(PlyType t) {
  switch (t) {
    case PlyType::kI8: case PlyType::kU8: return 1;
    case PlyType::kI16: case PlyType::kU16: return 2;
    case PlyType::kI32: case PlyType::kU32: case PlyType::kF32: return 4;
    default: return 8;
  }
}

bool IsInteger(PlyType t) { return t != PlyType::kF32 && t != PlyType::kF64; }

double LoadPly(const char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::kI8: return Load<int8_t>(p, swap);
    case PlyType::kU8: return Load<uint8_t>(p, swap);
    case PlyType::kI16: return Load<int16_t>(p, swap);
    case PlyType::kU16: return Load<uint16_t>(p, swap);
    case PlyType::kI32: return Load<int32_t>(p, swap);
    case PlyType::kU32: return Load<uint32_t>(p, swap);
    case PlyType::kF32: return Load<float>(p, swap);
    default: return Load<double>(p, swap);
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kF32;
  bool list = false;
  PlyType count_type = PlyType::kU8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;
  std::vector<PlyProperty> props;
  bool fixed() const {
    for (auto& p : props)
      if (p.list) return false;
    return true;
  }
  size_t min_row_bytes() const {  // binary; a list counts with zero entries
    size_t s = 0;
    for (auto& p : props) s += TypeSize(p.list ? p.count_type : p.type);
    return s;
  }
  int find(const char* n) const {
    for (size_t i = 0; i < props.size(); ++i)
      if (props[i].name == n) return int(i);
    return -1;
  }
};

// Indices of x y z (and nx ny nz) among a vertex element's properties.
struct VertexLayout {
  int xyz[3] = {-1, -1, -1};
  int normal[3] = {-1, -1, -1};
  bool has_normals = false;
};

VertexLayout Layout(const std::string& file, const PlyElement& v) {
  VertexLayout l;
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    l.xyz[k] = v.find(names[k]);
    if (l.xyz[k] < 0)
      DataError(file, "header line " + std::to_string(v.line) + ": element vertex has no " +
                          "property " + names[k] + "; hint: evorec needs x, y and z per vertex");
  }
  const char* nn[3] = {"nx", "ny", "nz"};
  const char* nn2[3] = {"normal_x", "normal_y", "normal_z"};
  l.has_normals = true;
  for (int k = 0; k < 3; ++k) {
    l.normal[k] = v.find(nn[k]) >= 0 ? v.find(nn[k]) : v.find(nn2[k]);
    l.has_normals = l.has_normals && l.normal[k] >= 0;
  }
  return l;
}

int FaceListIndex(const PlyElement& e) {
  for (size_t i = 0; i < e.props.size(); ++i)
    if (e.props[i].list && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
      return int(i);
  return -1;
}

}  // namespace

void AddPolygon(const std::string& file, const std::string& where, const uint32_t* idx,
                size_t corners, size_t vertex_count, std::vector<std::array<uint32_t, 3>>* faces) {
  for (size_t k = 0; k < corners; ++k)
    if (idx[k] >= vertex_count)
      DataError(file, where + "vertex index " + std::to_string(idx[k]) + " out of range (" +
                          std::to_string(vertex_count) + " vertices)");
  for (size_t k = 2; k < corners; ++k) faces->push_back({idx[0], idx[k - 1], idx[k]});
}

Decoded DecodePly(const std::string& file, std::string_view data) {
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  lines.Next(&line);
  if (line != "ply") DataError(file, "line 1: expected 'ply', found " + Quote(line));
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended && lines.Next(&line)) {
    const std::string at = "header line " + std::to_string(lines.line_number()) + ": ";
    Split(line, &tok);
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (!format.empty()) DataError(file, at + "duplicated format line");
      if (tok.size() != 3)
        DataError(file, at + "expected 'format ascii|binary_little_endian|binary_big_endian 1.0', "
                             "found " + Quote(line) + (tok.size() == 2 ? " (no version)" : ""));
      if (tok[1] != "ascii" && tok[1] != "binary_little_endian" && tok[1] != "binary_big_endian")
        DataError(file, at + "unknown format " + Quote(tok[1]) +
                            " (expected ascii, binary_little_endian or binary_big_endian)");
      if (tok[2] != "1.0" && tok[2] != "1")
        DataError(file, at + "unsupported PLY version " + Quote(tok[2]) + " (expected 1.0)");
      format = std::string(tok[1]);
    } else if (tok[0] == "element") {
      PlyElement e;
      if (tok.size() != 3) DataError(file, at + "expected 'element NAME COUNT', found " + Quote(line));
      e.name = std::string(tok[1]);
      if (!ParseNumber(tok[2], &e.count) || tok[2].front() == '+')
        DataError(file, at + "element " + e.name + ": count " + Quote(tok[2]) +
                            " is not an integer in 0..2^64-1");
      e.line = lines.line_number();
      for (auto& other : elements)
        if (other.name == e.name) DataError(file, at + "duplicated element " + e.name);
      elements.push_back(e);
    } else if (tok[0] == "property") {
      if (elements.empty()) DataError(file, at + "property before any element");
      PlyElement& e = elements.back();
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.list = true;
        if (!ParseType(tok[2], &p.count_type) || !ParseType(tok[3], &p.type))
          DataError(file, at + "unknown type in " + Quote(line) +
                              " (expected char uchar short ushort int uint float double or "
                              "int8..float64)");
        if (!IsInteger(p.count_type) || (!IsInteger(p.type) && e.name == "face"))
          DataError(file, at + "list property needs integer count and index types, found " +
                              Quote(line));
        p.name = std::string(tok[4]);
        if (e.name == "vertex")
          DataError(file, at + "list property " + p.name + " on element vertex; evorec reads "
                              "vertices with scalar properties only");
      } else if (tok.size() == 3) {
        if (!ParseType(tok[1], &p.type))
          DataError(file, at + "unknown property type " + Quote(tok[1]) +
                              " (expected char uchar short ushort int uint float double or "
                              "int8..float64)");
        p.name = std::string(tok[2]);
      } else {
        DataError(file, at + "expected 'property TYPE NAME' or 'property list COUNT_TYPE "
                             "INDEX_TYPE NAME', found " + Quote(line));
      }
      for (auto& q : e.props)
        if (q.name == p.name) DataError(file, at + "duplicated property " + p.name);
      e.props.push_back(p);
    } else if (tok[0] == "end_header") {
      ended = true;
    } else {
      DataError(file, at + "unknown header line " + Quote(line) +
                          " (expected format, element, property, comment or end_header)");
    }
  }
  if (!ended) DataError(file, "header has no end_header line");
  for (auto& e : elements)
    if (e.props.empty() && e.count > 0)
      DataError(file, "header line " + std::to_string(e.line) + ": element " + e.name +
                          " has no properties");
  if (format.empty()) DataError(file, "header has no format line (expected 'format ascii 1.0' "
                                      "or a binary format)");
  const PlyElement* vertex = nullptr;
  for (auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) DataError(file, "header has no 'element vertex'");
  const VertexLayout layout = Layout(file, *vertex);

  Decoded out;
  Cloud& cloud = out.cloud;
  out.info.points = vertex->count;
  out.info.format = "ply " + format;
  for (auto& p : vertex->props) out.info.fields.push_back(p.name);
  const size_t body_start = lines.offset();
  const std::string_view body = data.substr(body_start);
  const uint64_t file_size = data.size();
  const bool ascii = format == "ascii";
  const bool swap = format == "binary_big_endian";  // hosts here are little-endian
  std::vector<uint32_t> corners;

  std::vector<Eigen::Vector3d> wide;  // vertices read in double (StoreWide picks the origin)
  if (ascii) {
    std::vector<double> row;
    for (const PlyElement& e : elements) {
      // At least one character per value.
      CheckFits(file, (e.name + " rows").c_str(), e.count, e.props.size(), body.size(),
                file_size, "element " + e.name + ": ");
      const bool is_vertex = &e == vertex;
      const bool is_face = e.name == "face";
      const int list_idx = is_face ? FaceListIndex(e) : -1;
      if (is_vertex) {
        wide.reserve(e.count);
        if (layout.has_normals) cloud.normals.reserve(e.count);
      }
      if (is_face) out.faces.reserve(e.count);
      for (uint64_t r = 0; r < e.count; ++r) {
        do {
          if (!lines.Next(&line))
            DataError(file, "element " + e.name + ": expected " + std::to_string(e.count) +
                                " rows, found " + std::to_string(r) + "; hint: the file is truncated");
          Split(line, &tok);
        } while (tok.empty());
        if ((r & 0xFFFF) == 0xFFFF) CheckInterrupt(file);
        const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
        size_t t = 0;
        row.clear();
        for (size_t pi = 0; pi < e.props.size(); ++pi) {
          const PlyProperty& p = e.props[pi];
          auto number = [&](bool integer) {
            double v;
            if (t >= tok.size())
              DataError(file, at + "element " + e.name + " row has too few values (property " +
                                  p.name + " missing)");
            if (!ParseNumber(tok[t], &v) || (integer && std::trunc(v) != v))
              DataError(file, at + "property " + p.name + ": expected " +
                                  (integer ? "an integer" : "a number") + ", found " + Quote(tok[t]));
            ++t;
            return v;
          };
          if (!p.list) {
            row.push_back(number(IsInteger(p.type)));
            continue;
          }
          const double n = number(true);
          if (n < 0 || n > double(tok.size()))
            DataError(file, at + "list " + p.name + " claims " + Quote(tok[t - 1]) +
                                " entries, the line has " + std::to_string(tok.size() - t));
          if (int(pi) == list_idx) corners.clear();
          for (size_t k = 0; k < size_t(n); ++k) {
            const double v = number(true);
            if (int(pi) == list_idx) {
              if (v < 0 || v >= double(vertex->count))
                DataError(file, at + "face " + std::to_string(r) + ": vertex index " +
                                    Quote(tok[t - 1]) + " out of range (" +
                                    std::to_string(vertex->count) + " vertices)");
              corners.push_back(uint32_t(v));
            }
          }
          if (int(pi) == list_idx)
            AddPolygon(file, at, corners.data(), corners.size(), vertex->count, &out.faces);
        }
        if (t != tok.size())
          DataError(file, at + "element " + e.name + " row has " + std::to_string(tok.size()) +
                              " values, expected " + std::to_string(t));
        if (is_vertex) {
          wide.emplace_back(row[size_t(layout.xyz[0])], row[size_t(layout.xyz[1])], row[size_t(layout.xyz[2])]);
          if (layout.has_normals)
            cloud.normals.emplace_back(ToFloat(row[size_t(layout.normal[0])]),
                                       ToFloat(row[size_t(layout.normal[1])]),
                                       ToFloat(row[size_t(layout.normal[2])]));
        }
      }
    }
    StoreWide(wide, &cloud);
    return out;
  }

  size_t pos = 0;  // within body
  for (const PlyElement& e : elements) {
    const std::string where = "element " + e.name + " at byte offset " +
                              std::to_string(body_start + pos) + ": ";
    CheckFits(file, (e.name + " rows").c_str(), e.count, e.min_row_bytes(), body.size() - pos,
              file_size, where);
    const bool is_vertex = &e == vertex;
    if (e.fixed()) {
      const size_t row_bytes = e.min_row_bytes();
      if (is_vertex) {
        std::vector<size_t> offset(e.props.size());
        for (size_t i = 0, o = 0; i < e.props.size(); o += TypeSize(e.props[i].type), ++i) offset[i] = o;
        cloud.points.resize(e.count);
        if (layout.has_normals) cloud.normals.resize(e.count);
        auto get = [&](const char* row, int i) {
          const PlyProperty& p = e.props[size_t(i)];
          return p.type == PlyType::kF32 ? Load<float>(row + offset[size_t(i)], swap)
                                         : ToFloat(LoadPly(row + offset[size_t(i)], p.type, swap));
        };
        bool float_xyz = true;
        for (int k : layout.xyz) float_xyz = float_xyz && e.props[size_t(k)].type == PlyType::kF32;
        if (!float_xyz) wide.resize(e.count);
        for (size_t r = 0; r < e.count; ++r) {
          const char* row = body.data() + pos + r * row_bytes;
          if (float_xyz) {
            cloud.points[r] = Point(get(row, layout.xyz[0]), get(row, layout.xyz[1]), get(row, layout.xyz[2]));
          } else {
            for (int k = 0; k < 3; ++k) {
              const int i = layout.xyz[k];
              wide[r][k] = LoadPly(row + offset[size_t(i)], e.props[size_t(i)].type, swap);
            }
          }
          if (layout.has_normals)
            cloud.normals[r] =
                Point(get(row, layout.normal[0]), get(row, layout.normal[1]), get(row, layout.normal[2]));
        }
        if (!float_xyz) StoreWide(wide, &cloud);
      }
      pos += e.count * row_bytes;
      continue;
    }
    const bool is_face = e.name == "face";
    const int list_idx = is_face ? FaceListIndex(e) : -1;
    if (is_face) out.faces.reserve(e.count);
    for (uint64_t r = 0; r < e.count; ++r) {
      for (size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        const size_t cs = TypeSize(p.list ? p.count_type : p.type);
        if (body.size() - pos < cs)
          DataError(file, "element " + e.name + " row " + std::to_string(r) + " at byte offset " +
                              std::to_string(body_start + pos) + ": expected " + std::to_string(cs) +
                              " bytes, found " + std::to_string(body.size() - pos) +
                              "; hint: the file is truncated");
        if (!p.list) {
          pos += cs;
          continue;
        }
        const double n = LoadPly(body.data() + pos, p.count_type, swap);
        pos += cs;
        const size_t is = TypeSize(p.type);
        if (n < 0 || n * double(is) > double(body.size() - pos))
          DataError(file, "element " + e.name + " row " + std::to_string(r) + " at byte offset " +
                              std::to_string(body_start + pos) + ": list of " +
                              std::to_string(int64_t(n)) + " entries: expected " +
                              std::to_string(int64_t(n) * int64_t(is)) + " bytes, found " +
                              std::to_string(body.size() - pos));
        if (int(pi) == list_idx) {
          corners.clear();
          for (size_t k = 0; k < size_t(n); ++k) {
            const double v = LoadPly(body.data() + pos + k * is, p.type, swap);
            if (v < 0 || v >= double(vertex->count))
              DataError(file, "face " + std::to_string(r) + " at byte offset " +
                                  std::to_string(body_start + pos) + ": vertex index " +
                                  std::to_string(int64_t(v)) + " out of range (" +
                                  std::to_string(vertex->count) + " vertices)");
            corners.push_back(uint32_t(v));
          }
          AddPolygon(file, "", corners.data(), corners.size(), vertex->count, &out.faces);
        }
        pos += size_t(n) * is;
      }
    }
  }
  return out;
}

std::string EncodePly(const std::vector<Point>& points, const std::vector<Point>& normals,
                      const std::vector<std::array<uint32_t, 3>>& faces, Format format,
                      const Eigen::Vector3d& origin) {
  const bool wide = !origin.isZero();
  const bool has_normals = !normals.empty() && normals.size() == points.size();
  const char* fmt = format == Format::kPlyAscii      ? "ascii"
                    : format == Format::kPlyBinaryBE ? "binary_big_endian"
                                                     : "binary_little_endian";
  std::string s = std::string("ply\nformat ") + fmt + " 1.0\ncomment written by evorec\n";
  s += "element vertex " + std::to_string(points.size()) +
       (wide ? "\nproperty double x\nproperty double y\nproperty double z\n"
             : "\nproperty float x\nproperty float y\nproperty float z\n");
  if (has_normals) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!faces.empty())
    s += "element face " + std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\n";
  s += "end_header\n";
  const bool swap = format == Format::kPlyBinaryBE;
  if (format == Format::kPlyAscii) {
    for (size_t i = 0; i < points.size(); ++i) {
      for (int c = 0; c < (has_normals ? 6 : 3); ++c) {
        if (c) s += ' ';
        if (wide && c < 3) AppendDouble(&s, origin[c] + double(points[i][c]));
        else AppendFloat(&s, c < 3 ? points[i][c] : normals[i][c - 3]);
      }
      s += '\n';
    }
    for (auto& f : faces)
      s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
    return s;
  }
  s.reserve(s.size() + points.size() * (has_normals ? 36 : 24) + faces.size() * 13);
  for (size_t i = 0; i < points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (wide) Store(&s, origin[c] + double(points[i][c]), swap);
      else Store(&s, points[i][c], swap);
    }
    if (has_normals)
      for (int c = 0; c < 3; ++c) Store(&s, normals[i][c], swap);
  }
  for (auto& f : faces) {
    s += char(3);
    for (uint32_t v : f) Store(&s, int32_t(v), swap);
  }
  return s;
}

}  // namespace evorec::io::detail
