// PCD v0.7 reader and writer (ascii, binary, binary_compressed). The header is validated in
// full (keys once each, consistent SIZE/TYPE/COUNT, WIDTH*HEIGHT == POINTS) and the payload
// size is checked against the file before anything is allocated.
#include <map>

#include "io/formats.h"
#include "io/io_util.h"
#include "io/lzf.h"
#include "io/organized_pcd.h"
#include "io/atomic_file.h"
#include "core/error.h"

namespace evorec::io::detail {
namespace {

struct PcdField {
  std::string name;
  char type = 'F';
  size_t size = 4;
  size_t count = 1;
  size_t offset = 0;  // within one point record
};

double LoadScalar(const char* p, char type, size_t size) {
  switch (type) {
    case 'F':
      return size == 4 ? double(Load<float>(p, false)) : Load<double>(p, false);
    case 'U':
      switch (size) {
        case 1: return Load<uint8_t>(p, false);
        case 2: return Load<uint16_t>(p, false);
        case 4: return Load<uint32_t>(p, false);
        default: return double(Load<uint64_t>(p, false));
      }
    default:
      switch (size) {
        case 1: return Load<int8_t>(p, false);
        case 2: return Load<int16_t>(p, false);
        case 4: return Load<int32_t>(p, false);
        default: return double(Load<int64_t>(p, false));
      }
  }
}

const char* const kKeys[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT",
                             "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

}  // namespace

Decoded DecodePcd(const std::string& file, std::string_view data) {
  LineReader lines(data);
  std::map<std::string, size_t> seen;  // key -> line
  std::map<std::string, std::vector<std::string_view>> values;
  std::vector<std::string_view> tok;
  std::string_view line, data_kind;
  size_t data_line = 0;
  while (lines.Next(&line)) {
    Split(line, &tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string at = "header line " + std::to_string(lines.line_number()) + ": ";
    std::string key(tok[0]);
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known)
      DataError(file, at + "unknown key " + Quote(key) +
                          "; expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, "
                          "POINTS or DATA" + (lines.line_number() == 1 ? " (is this a PCD file?)" : ""));
    if (key == "COLUMNS") key = "FIELDS";  // PCD v0.5 spelling
    if (seen.count(key))
      DataError(file, at + "duplicated key " + key + " (first on line " +
                          std::to_string(seen[key]) + ")");
    seen[key] = lines.line_number();
    if (tok.size() < 2) DataError(file, at + "key " + key + " has no value");
    values[key].assign(tok.begin() + 1, tok.end());
    if (key == "DATA") {
      data_kind = tok[1];
      data_line = lines.line_number();
      break;
    }
  }
  if (data_kind.empty())
    DataError(file, "header has no DATA line (expected 'DATA ascii|binary|binary_compressed' as "
                    "the last header line)");
  const size_t header_end = lines.offset();
  auto line_of = [&](const char* key) {
    return "header line " + std::to_string(seen[key]) + ": ";
  };
  if (!seen.count("FIELDS")) DataError(file, "header has no FIELDS line before DATA");

  std::vector<PcdField> fields;
  for (auto name : values["FIELDS"]) fields.push_back({std::string(name)});
  const size_t nf = fields.size();
  auto check_count = [&](const char* key) {
    if (seen.count(key) && values[key].size() != nf)
      DataError(file, line_of(key) + key + " has " + std::to_string(values[key].size()) +
                          " entries but FIELDS has " + std::to_string(nf) +
                          "; hint: SIZE, TYPE and COUNT need one entry per field");
  };
  check_count("SIZE");
  check_count("TYPE");
  check_count("COUNT");
  if (!seen.count("SIZE") || !seen.count("TYPE"))
    DataError(file, std::string("header has no ") + (seen.count("SIZE") ? "TYPE" : "SIZE") +
                        " line; PCD needs SIZE and TYPE per field");
  size_t point_bytes = 0, values_per_point = 0;
  for (size_t i = 0; i < nf; ++i) {
    PcdField& f = fields[i];
    const std::string_view t = values["TYPE"][i];
    if (t.size() != 1 || (t[0] != 'F' && t[0] != 'U' && t[0] != 'I'))
      DataError(file, line_of("TYPE") + "field " + f.name + ": unknown TYPE " + Quote(t) +
                          " (expected F, U or I)");
    f.type = t[0];
    if (!ParseNumber(values["SIZE"][i], &f.size) ||
        (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8))
      DataError(file, line_of("SIZE") + "field " + f.name + ": SIZE " +
                          Quote(values["SIZE"][i]) + " (expected 1, 2, 4 or 8)");
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      DataError(file, line_of("SIZE") + "field " + f.name + ": TYPE F needs SIZE 4 or 8, found " +
                          std::to_string(f.size));
    if (seen.count("COUNT") &&
        (!ParseNumber(values["COUNT"][i], &f.count) || f.count == 0 || f.count > (1u << 20)))
      DataError(file, line_of("COUNT") + "field " + f.name + ": COUNT " +
                          Quote(values["COUNT"][i]) + " (expected an integer 1..1048576)");
    f.offset = point_bytes;
    point_bytes += f.size * f.count;
    values_per_point += f.count;
  }
  for (size_t i = 0; i < nf; ++i)  // FIELDS x x y z: which x would be x? (case 37)
    for (size_t j = 0; j < i; ++j)
      if (fields[i].name == fields[j].name && fields[i].name != "_")
        DataError(file, line_of("FIELDS") + "FIELDS names " + Quote(fields[i].name) +
                            " twice (fields " + std::to_string(j + 1) + " and " +
                            std::to_string(i + 1) + "); each field needs its own name");
  auto find = [&](const char* name) -> int {
    for (size_t i = 0; i < nf; ++i)
      if (fields[i].name == name) return int(i);
    return -1;
  };
  const int ix = find("x"), iy = find("y"), iz = find("z");
  if (ix < 0 || iy < 0 || iz < 0)
    DataError(file, line_of("FIELDS") + "FIELDS has no x y z (found: " +
                        [&] {
                          std::string s;
                          for (auto& f : fields) s += (s.empty() ? "" : " ") + f.name;
                          return s;
                        }() +
                        "); hint: evorec reads point clouds with x, y and z fields");
  for (int i : {ix, iy, iz})
    if (fields[size_t(i)].count != 1)
      DataError(file, line_of("COUNT") + "field " + fields[size_t(i)].name + " has COUNT " +
                          std::to_string(fields[size_t(i)].count) + ", expected 1");
  int in[3] = {find("normal_x"), find("normal_y"), find("normal_z")};
  const bool has_normals = in[0] >= 0 && in[1] >= 0 && in[2] >= 0 && fields[size_t(in[0])].count == 1 &&
                           fields[size_t(in[1])].count == 1 && fields[size_t(in[2])].count == 1;

  auto parse_size = [&](const char* key, size_t* out) {
    if (values[key].size() != 1 || !ParseNumber(values[key][0], out))
      DataError(file, line_of(key) + key + " " + Quote(values[key].empty() ? "" : values[key][0]) +
                          " is not a non-negative integer");
  };
  size_t width = 0, height = 1, points = 0;
  if (!seen.count("WIDTH")) DataError(file, "header has no WIDTH line");
  parse_size("WIDTH", &width);
  if (seen.count("HEIGHT")) parse_size("HEIGHT", &height);
  if (height == 0)
    DataError(file, line_of("HEIGHT") + "HEIGHT is 0; expected 1 for an unorganized cloud or the "
                    "number of rows for an organized one");
  size_t wh = 0;
  if (!Mul(width, height, &wh))
    DataError(file, line_of("WIDTH") + "WIDTH*HEIGHT overflows");
  if (seen.count("POINTS")) {
    parse_size("POINTS", &points);
    if (points != wh)
      DataError(file, line_of("POINTS") + "POINTS is " + std::to_string(points) +
                          " but WIDTH*HEIGHT is " + std::to_string(width) + "*" +
                          std::to_string(height) + " = " + std::to_string(wh));
  }
  points = wh;

  Decoded out;
  Cloud& cloud = out.cloud;
  if (seen.count("VIEWPOINT")) {
    auto& v = values["VIEWPOINT"];
    double vp[7];
    bool ok = v.size() == 7;
    for (size_t i = 0; ok && i < 7; ++i) ok = ParseNumber(v[i], &vp[i]);
    if (!ok)
      DataError(file, line_of("VIEWPOINT") + "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    cloud.sensor_origin = Eigen::Vector3d(vp[0], vp[1], vp[2]);
  }
  for (auto& f : fields) out.info.fields.push_back(f.name);
  out.info.points = points;
  if (height > 1) out.info.width = width, out.info.height = height;

  const std::string_view body = data.substr(header_end);
  const uint64_t file_size = data.size();
  // Coordinates stored as float are read as float; anything wider (F8, 32-bit integers) goes
  // through double so that a far-away scan keeps its precision (StoreWide picks the origin).
  bool float_xyz = true;
  for (int i : {ix, iy, iz}) float_xyz = float_xyz && fields[size_t(i)].type == 'F' && fields[size_t(i)].size == 4;
  auto read_binary = [&](const char* base, auto&& offset_of) {
    auto wide = [&](int fi, size_t i) {
      const PcdField& f = fields[size_t(fi)];
      return LoadScalar(base + offset_of(f, i), f.type, f.size);
    };
    auto get = [&](int fi, size_t i) {
      const PcdField& f = fields[size_t(fi)];
      const char* p = base + offset_of(f, i);
      return f.type == 'F' && f.size == 4 ? Load<float>(p, false) : ToFloat(LoadScalar(p, f.type, f.size));
    };
    if (float_xyz) {
      cloud.points.resize(points);
      for (size_t i = 0; i < points; ++i) cloud.points[i] = Point(get(ix, i), get(iy, i), get(iz, i));
    } else {
      std::vector<Eigen::Vector3d> xyz(points);
      for (size_t i = 0; i < points; ++i) xyz[i] = Eigen::Vector3d(wide(ix, i), wide(iy, i), wide(iz, i));
      StoreWide(xyz, &cloud);
    }
    if (has_normals) {
      cloud.normals.resize(points);
      for (size_t i = 0; i < points; ++i) cloud.normals[i] = Point(get(in[0], i), get(in[1], i), get(in[2], i));
    }
  };

  if (data_kind == "ascii") {
    out.info.format = "pcd ascii";
    // At least one character per value; the exact minimum is not needed to stop a lying header.
    CheckFits(file, "points", points, values_per_point, body.size(), file_size);
    std::vector<Eigen::Vector3d> xyz;
    xyz.reserve(points);
    if (has_normals) cloud.normals.reserve(points);
    // Column of each value in a line.
    std::vector<size_t> column(nf);
    for (size_t i = 0, c = 0; i < nf; c += fields[i].count, ++i) column[i] = c;
    size_t read = 0;
    while (lines.Next(&line)) {
      Split(line, &tok);
      if (tok.empty()) continue;
      if ((read & 0xFFFF) == 0xFFFF) CheckInterrupt(file);
      const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
      if (read == points)
        DataError(file, at + "more data lines than POINTS " + std::to_string(points));
      if (tok.size() != values_per_point)
        DataError(file, at + "expected " + std::to_string(values_per_point) +
                            " values per point (from FIELDS/COUNT), found " +
                            std::to_string(tok.size()));
      for (size_t c = 0; c < tok.size(); ++c) {
        double v;
        if (!ParseNumber(tok[c], &v))
          DataError(file, at + "column " + std::to_string(c + 1) + ": expected a number, found " +
                              Quote(tok[c]));
      }
      auto val = [&](int fi) {
        float v = 0;
        ParseNumber(tok[column[size_t(fi)]], &v);
        return v;
      };
      auto wide = [&](int fi) {
        double v = 0;
        ParseNumber(tok[column[size_t(fi)]], &v);
        return v;
      };
      xyz.emplace_back(wide(ix), wide(iy), wide(iz));
      if (has_normals) cloud.normals.emplace_back(val(in[0]), val(in[1]), val(in[2]));
      ++read;
    }
    if (read != points)
      DataError(file, "expected " + std::to_string(points) + " data lines (POINTS), found " +
                          std::to_string(read) + "; hint: the file is truncated");
    // A file cut inside its last number still has every line; only the missing newline shows it.
    const size_t last = body.find_last_not_of(" \t\r");
    if (points > 0 && last != std::string_view::npos && body[last] != '\n')
      out.info.warnings.push_back(file + ": the last data line has no newline: the file may be "
                                         "cut inside its last number");
    StoreWide(xyz, &cloud);
  } else if (data_kind == "binary") {
    out.info.format = "pcd binary";
    CheckFits(file, "points", points, point_bytes, body.size(), file_size,
              "binary data at byte offset " + std::to_string(header_end) + ": ");
    read_binary(body.data(), [&](const PcdField& f, size_t i) { return i * point_bytes + f.offset; });
    const size_t extra = body.size() - points * point_bytes;
    if (extra > 1 || (extra == 1 && body.back() != '\n'))
      out.info.warnings.push_back(file + ": " + std::to_string(extra) +
                                  " bytes after the binary payload (byte offset " +
                                  std::to_string(header_end + points * point_bytes) +
                                  ") ignored; POINTS " + std::to_string(points) + " x " +
                                  std::to_string(point_bytes) + " bytes ends there");
  } else if (data_kind == "binary_compressed") {
    out.info.format = "pcd binary_compressed";
    if (body.size() < 8)
      DataError(file, "byte offset " + std::to_string(header_end) +
                          ": expected 8 bytes of compressed/uncompressed size words, found " +
                          std::to_string(body.size()));
    const uint32_t csize = Load<uint32_t>(body.data(), false);
    const uint32_t usize = Load<uint32_t>(body.data() + 4, false);
    size_t need = 0;
    if (!Mul(points, point_bytes, &need) || need != usize)
      DataError(file, "byte offset " + std::to_string(header_end + 4) + ": uncompressed size word " +
                          std::to_string(usize) + " does not match POINTS*point size = " +
                          std::to_string(points) + "*" + std::to_string(point_bytes) +
                          "; hint: the file is corrupt");
    if (csize > body.size() - 8)
      DataError(file, "byte offset " + std::to_string(header_end) + ": compressed data: expected " +
                          std::to_string(csize) + " bytes, found " +
                          std::to_string(body.size() - 8) + "; hint: the file is truncated");
    // LZF expands at most 88x (3 bytes -> 264), so a larger claim is a lie: refuse to allocate.
    if (uint64_t(usize) > uint64_t(csize) * 88 + 64)
      DataError(file, "byte offset " + std::to_string(header_end) + ": size words claim " +
                          std::to_string(csize) + " compressed bytes expand to " +
                          std::to_string(usize) + ", impossible for LZF; the file is corrupt");
    std::string raw;
    if (points > 0 && !LzfDecompress(body.substr(8, csize), usize, &raw))
      DataError(file, "byte offset " + std::to_string(header_end + 8) +
                          ": compressed data is corrupt (LZF stream does not decode to " +
                          std::to_string(usize) + " bytes)");
    // Decompressed data is field-major: every point's first field, then the second, ...
    read_binary(raw.data(), [&](const PcdField& f, size_t i) {
      return points * f.offset + i * f.size * f.count;
    });
  } else {
    DataError(file, "header line " + std::to_string(data_line) + ": unknown DATA " +
                        Quote(data_kind) + " (expected ascii, binary or binary_compressed)");
  }
  return out;
}

std::string EncodePcd(const Cloud& cloud, Format format, size_t width, size_t height) {
  const bool normals = cloud.has_normals();
  const size_t n = cloud.size();
  // A cloud with an origin is far from zero: its coordinates go out as doubles (origin + point).
  const bool wide = !cloud.origin.isZero();
  const Eigen::Vector3d vp = cloud.sensor_origin.value_or(Eigen::Vector3d::Zero());
  std::string s = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  s += normals ? "FIELDS x y z normal_x normal_y normal_z\n" : "FIELDS x y z\n";
  s += wide ? "SIZE 8 8 8" : "SIZE 4 4 4";
  s += normals ? " 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\n" : "\nTYPE F F F\nCOUNT 1 1 1\n";
  const bool organized = width > 0 && height > 0 && width * height == n;
  s += "WIDTH " + std::to_string(organized ? width : n) + "\nHEIGHT " +
       std::to_string(organized ? height : 1) + "\nVIEWPOINT ";
  for (int i = 0; i < 3; ++i) {
    AppendDouble(&s, vp[i]);
    s += ' ';
  }
  s += "1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA ";
  const size_t nv = normals ? 6 : 3;
  auto value = [&](size_t i, size_t c) {
    return c < 3 ? cloud.points[i][int(c)] : cloud.normals[i][int(c - 3)];
  };
  auto coordinate = [&](size_t i, size_t c) {
    return cloud.origin[int(c)] + double(cloud.points[i][int(c)]);
  };
  auto store = [&](std::string* out, size_t i, size_t c) {
    if (wide && c < 3) Store(out, coordinate(i, c), false);
    else Store(out, value(i, c), false);
  };
  if (format == Format::kPcdAscii) {
    s += "ascii\n";
    s.reserve(s.size() + n * nv * (wide ? 20 : 12));
    for (size_t i = 0; i < n; ++i) {
      for (size_t c = 0; c < nv; ++c) {
        if (c) s += ' ';
        if (wide && c < 3) AppendDouble(&s, coordinate(i, c));
        else AppendFloat(&s, value(i, c));
      }
      s += '\n';
    }
  } else if (format == Format::kPcdBinary) {
    s += "binary\n";
    s.reserve(s.size() + n * nv * 8);
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < nv; ++c) store(&s, i, c);
  } else {
    s += "binary_compressed\n";
    std::string raw;
    raw.reserve(n * nv * 8);
    for (size_t c = 0; c < nv; ++c)
      for (size_t i = 0; i < n; ++i) store(&raw, i, c);
    const std::string packed = LzfCompress(raw);
    Store(&s, uint32_t(packed.size()), false);
    Store(&s, uint32_t(raw.size()), false);
    s += packed;
  }
  return s;
}

}  // namespace evorec::io::detail

namespace evorec::io {

std::string EncodeOrganizedPcd(const Cloud& cloud, size_t width, size_t height, Format format) {
  if (width == 0 || height == 0 || width * height != cloud.size())
    Fail(ExitCode::kSoftware, "internal: organized cloud of " + std::to_string(cloud.size()) +
                                  " points is not " + std::to_string(width) + " x " +
                                  std::to_string(height));
  return detail::EncodePcd(cloud, format, width, height);
}

void WriteOrganizedPcd(const std::string& path, const Cloud& cloud, size_t width, size_t height,
                       bool overwrite) {
  WriteFileAtomic(path, EncodeOrganizedPcd(cloud, width, height), overwrite);
}

}  // namespace evorec::io
