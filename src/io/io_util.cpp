// Shared reader helpers: see io_util.h.
#include "io/io_util.h"

#include "core/interrupt.h"

#include <locale.h>
#include <stdlib.h>

#include <cctype>
#include <cmath>
#include <cstdio>

namespace evorec::io::detail {

void CheckInterrupt(const std::string& file) {
  if (Interrupted()) Fail(ExitCode::kInterrupted, file + ": interrupted while reading");
}

void StoreWide(const std::vector<Eigen::Vector3d>& xyz, Cloud* cloud) {
  Cloud c = FromAbsolute(xyz);
  cloud->origin = c.origin;
  cloud->points = std::move(c.points);
}

std::string HumanBytes(double bytes) {
  static const char* const kUnits[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB", "ZB"};
  int unit = 0;
  while (bytes >= 1000.0 && unit < 7) bytes /= 1000.0, ++unit;
  char buf[32];
  if (unit == 0 || bytes >= 100.0)
    std::snprintf(buf, sizeof buf, "%.0f %s", bytes, kUnits[unit]);
  else
    std::snprintf(buf, sizeof buf, "%.3g %s", bytes, kUnits[unit]);
  return buf;
}

std::string Quote(std::string_view token) {
  std::string s(token.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + s + (token.size() > 40 ? "...'" : "'");
}

std::string Extension(const std::string& path) {
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string Sniff(std::string_view d) {
  auto starts = [&](std::string_view m) { return d.substr(0, m.size()) == m; };
  if (starts("\x89PNG")) return "a PNG image";
  if (starts("\xFF\xD8\xFF")) return "a JPEG image";
  if (starts("GIF8")) return "a GIF image";
  if (starts("%PDF")) return "a PDF document";
  if (starts("\x1F\x8B")) return "a gzip archive";
  if (starts("PK\x03\x04")) return "a zip archive";
  if (starts("\x7F" "ELF")) return "an executable (ELF)";
  if (starts("ply\n") || starts("ply\r\n")) return "a PLY file";
  if (starts("# .PCD") || starts("VERSION") || starts("FIELDS")) return "a PCD file";
  if (d.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, d.data() + 80, 4);
    if (uint64_t(n) * 50 + 84 == d.size()) return "a binary STL file";
  }
  if (starts("solid")) return "an ASCII STL file";
  // OBJ and XYZ are plain text: judge by the first non-comment line.
  LineReader lines(d.substr(0, 4096));
  std::string_view line;
  while (lines.Next(&line)) {
    size_t b = line.find_first_not_of(" \t");
    if (b == std::string_view::npos || line[b] == '#') continue;
    line.remove_prefix(b);
    if (line.substr(0, 8) == "VERSION " || line.substr(0, 7) == "FIELDS ") return "a PCD file";
    if (line.substr(0, 2) == "v " || line.substr(0, 2) == "o " || line.substr(0, 2) == "g " ||
        line.substr(0, 7) == "mtllib " || line.substr(0, 3) == "vn ")
      return "an OBJ file";
    std::vector<std::string_view> tokens;
    Split(line, &tokens, true);
    double v;
    bool numeric = tokens.size() >= 3;
    for (auto t : tokens) numeric = numeric && ParseNumber(t, &v);
    if (numeric) return "an XYZ text file";
    break;
  }
  size_t binary = 0;
  for (size_t i = 0; i < std::min<size_t>(d.size(), 512); ++i)
    if (d[i] == 0) ++binary;
  return binary ? "binary data" : "";
}

void CheckFits(const std::string& file, const char* what, uint64_t count, uint64_t record_bytes,
               uint64_t available, uint64_t file_size, const std::string& where) {
  uint64_t need;
  if (__builtin_mul_overflow(count, record_bytes, &need) || need > available) {
    const double need_d = double(count) * double(record_bytes);
    char expected[32];
    std::snprintf(expected, sizeof expected, "%.0f", need_d);
    DataError(file, where + "header claims " + std::to_string(count) + " " + what + " of at least " +
                        std::to_string(record_bytes) + " B: expected " + expected +
                        " bytes of data, found " + std::to_string(available) + " (needs " +
                        HumanBytes(need_d) + ", file has " + HumanBytes(double(file_size)) +
                        "); hint: the file is truncated or its header is wrong");
  }
}

void Split(std::string_view line, std::vector<std::string_view>* out, bool commas) {
  out->clear();
  size_t i = 0;
  const size_t n = line.size();
  auto blank = [&](char c) { return c == ' ' || c == '\t' || (commas && c == ','); };
  while (i < n) {
    while (i < n && blank(line[i])) ++i;
    if (i >= n) break;
    size_t j = i;
    while (j < n && !blank(line[j])) ++j;
    out->push_back(line.substr(i, j - i));
    i = j;
  }
}

bool LineReader::Next(std::string_view* line) {
  if (pos_ >= data_.size()) return false;
  size_t end = data_.find('\n', pos_);
  const size_t stop = end == std::string_view::npos ? data_.size() : end;
  std::string_view l = data_.substr(pos_, stop - pos_);
  pos_ = end == std::string_view::npos ? data_.size() : end + 1;
  while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
  ++line_;
  *line = l;
  return true;
}

bool ParseWide(const char* b, const char* e, long double* out) {
#if EVOREC_FLOAT_CHARCONV
  const auto r = std::from_chars(b, e, *out);
  if (r.ptr != e) return false;
  if (r.ec == std::errc()) return true;
  if (r.ec != std::errc::result_out_of_range) return false;
  // Beyond even long double: the exponent's sign says overflow or underflow.
  const std::string_view s(b, size_t(e - b));
  const bool tiny = s.find("e-") != std::string_view::npos || s.find("E-") != std::string_view::npos;
  *out = tiny ? 0.0L : std::numeric_limits<long double>::infinity();
  if (s.front() == '-') *out = -*out;
  return true;
#else
  static const locale_t c_locale = newlocale(LC_ALL_MASK, "C", locale_t(0));
  // strtold accepts hex floats and leading blanks, which from_chars does not: refuse them.
  if (b == e || std::isspace(static_cast<unsigned char>(*b))) return false;
  const std::string token(b, e);
  if (token.find_first_of("xX") != std::string::npos) return false;
  char* stop = nullptr;
  *out = strtold_l(token.c_str(), &stop, c_locale);
  return stop == token.c_str() + token.size();
#endif
}

namespace {

// Shortest round-trip text (to_chars), or `digits` significant digits (enough to round-trip T)
// where <charconv> has no floating point.
template <typename T>
void AppendReal(std::string* out, T v, [[maybe_unused]] int digits) {
  char buf[40];
  if (std::isnan(v)) {
    out->append("nan");
    return;
  }
#if EVOREC_FLOAT_CHARCONV
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
#else
  std::snprintf(buf, sizeof buf, "%.*g", digits, double(v));
  out->append(buf);
#endif
}

}  // namespace

void AppendFloat(std::string* out, float v) { AppendReal(out, v, 9); }
void AppendDouble(std::string* out, double v) { AppendReal(out, v, 17); }

}  // namespace evorec::io::detail
