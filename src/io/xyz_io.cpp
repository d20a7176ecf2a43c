// XYZ/TXT text clouds: one point per line, "x y z" or "x y z nx ny nz" (blanks or commas);
// other column counts keep x y z. '#' lines are comments. All lines need the same columns.
#include <cctype>
#include <cmath>

#include "io/formats.h"
#include "io/io_util.h"

namespace evorec::io::detail {

namespace {

// Commas separate columns ("1,2,3" or "1, 2, 3"), but a comma inside a blank-separated number
// ("0,5 0,1 0,2") is a decimal comma: read as columns it gives wrong coordinates (case 37).
void CheckCommas(const std::string& file, std::string_view line, size_t line_number) {
  std::vector<std::string_view> words;
  Split(line, &words, false);
  if (words.size() < 2) return;
  for (std::string_view w : words) {
    const size_t comma = w.find(',');
    if (comma != std::string_view::npos && comma > 0 && comma + 1 < w.size() &&
        std::isdigit(static_cast<unsigned char>(w[comma - 1])) &&
        std::isdigit(static_cast<unsigned char>(w[comma + 1])))
      DataError(file, "line " + std::to_string(line_number) + ": " + Quote(w) +
                          " has a decimal comma; write numbers with a point (0.5), and "
                          "separate columns with blanks or with commas alone");
  }
}

}  // namespace

Decoded DecodeXyz(const std::string& file, std::string_view data) {
  Decoded out;
  Cloud& cloud = out.cloud;
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  size_t columns = 0;
  std::vector<double> v;
  std::vector<Eigen::Vector3d> xyz;  // in double: StoreWide picks an origin for far-away scans
  xyz.reserve(data.size() / 24);
  while (lines.Next(&line)) {
    Split(line, &tok, true);
    if (tok.empty() || tok[0].front() == '#') continue;
    if (line.find(',') != std::string_view::npos) CheckCommas(file, line, lines.line_number());
    if ((xyz.size() & 0xFFFF) == 0xFFFF) CheckInterrupt(file);
    const std::string at = "line " + std::to_string(lines.line_number()) + ": ";
    if (columns == 0) {
      columns = tok.size();
      if (columns < 3)
        DataError(file, at + "expected at least 3 numbers (x y z), found " +
                            std::to_string(columns));
    }
    if (tok.size() != columns)
      DataError(file, at + "expected " + std::to_string(columns) +
                          " columns (as on the first data line), found " + std::to_string(tok.size()));
    v.resize(columns);
    for (size_t c = 0; c < columns; ++c)
      if (!ParseNumber(tok[c], &v[c]))
        DataError(file, at + "column " + std::to_string(c + 1) + ": expected a number, found " +
                            Quote(tok[c]));
    xyz.emplace_back(v[0], v[1], v[2]);
    if (columns == 6) cloud.normals.emplace_back(ToFloat(v[3]), ToFloat(v[4]), ToFloat(v[5]));
  }
  StoreWide(xyz, &cloud);
  // Six columns are normals only when they look like unit vectors (else e.g. x y z r g b).
  bool unit = columns == 6;
  for (const Point& n : cloud.normals) unit = unit && std::abs(n.norm() - 1.f) < 1e-2f;
  if (!unit) cloud.normals.clear();
  out.info.format = "xyz";
  out.info.points = cloud.size();
  out.info.fields = {"x", "y", "z"};
  if (unit) {
    out.info.fields.insert(out.info.fields.end(), {"nx", "ny", "nz"});
  } else {
    for (size_t c = 3; c < columns; ++c) out.info.fields.push_back("c" + std::to_string(c + 1));
  }
  return out;
}

std::string EncodeXyz(const Cloud& cloud) {
  std::string s;
  const bool normals = cloud.has_normals();
  s.reserve(cloud.size() * (normals ? 60 : 30));
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (int c = 0; c < (normals ? 6 : 3); ++c) {
      if (c) s += ' ';
      if (c < 3 && !cloud.origin.isZero()) AppendDouble(&s, cloud.origin[c] + double(cloud.points[i][c]));
      else AppendFloat(&s, c < 3 ? cloud.points[i][c] : cloud.normals[i][c - 3]);
    }
    s += '\n';
  }
  return s;
}

}  // namespace evorec::io::detail
