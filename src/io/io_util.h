// Internal helpers shared by the format readers: strict number parsing, line iteration with
// line numbers, overflow-safe size checks, content sniffing and error wording.
#pragma once
#include <charconv>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <string>
#include <string_view>
#include <vector>

#include "core/cloud.h"
#include "core/error.h"

namespace evorec::io::detail {

/// "300 B", "1.5 MB", "48 GB" (decimal units, as people read file sizes).
std::string HumanBytes(double bytes);
/// A token shortened for messages, in single quotes.
std::string Quote(std::string_view token);
/// Lower-case extension without the dot ("" when none).
std::string Extension(const std::string& path);
/// What the first bytes look like ("PNG image", "PLY file", ...; "" when unknown).
std::string Sniff(std::string_view data);

/// Throws Error(kInterrupted) once SIGINT/SIGTERM arrived (polled by long read loops).
void CheckInterrupt(const std::string& file);

[[noreturn]] inline void DataError(const std::string& file, const std::string& message) {
  Fail(ExitCode::kDataErr, file + ": " + message);
}

/// a*b, or false on overflow.
inline bool Mul(size_t a, size_t b, size_t* out) { return !__builtin_mul_overflow(a, b, out); }

/// Throws unless `count` records of `record_bytes` fit in `available` bytes (checked before
/// any allocation, so a lying header never reserves gigabytes).
void CheckFits(const std::string& file, const char* what, uint64_t count, uint64_t record_bytes,
               uint64_t available, uint64_t file_size, const std::string& where = "");

/// double -> float without undefined behaviour: beyond the float range gives +-inf.
inline float ToFloat(double d) {
  if (d > 3.4028234663852886e38) return std::numeric_limits<float>::infinity();
  if (d < -3.4028234663852886e38) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(d);
}

// Floating-point <charconv> arrived in libstdc++ 11; older compilers (or
// -DEVOREC_NO_FLOAT_CHARCONV) use strtod in the C locale, which accepts the same tokens here.
#if defined(__cpp_lib_to_chars) && !defined(EVOREC_NO_FLOAT_CHARCONV)
#define EVOREC_FLOAT_CHARCONV 1
#else
#define EVOREC_FLOAT_CHARCONV 0
#endif

/// Floating parse of exactly [b, e) into long double; false unless the whole token is a
/// number. Out-of-range values come back as +-inf or 0.
bool ParseWide(const char* b, const char* e, long double* out);

/// Strict parse of a whole token; a leading '+' is accepted. Floating values beyond the
/// type's range become +-inf (or 0 for underflow) instead of failing.
template <typename T>
bool ParseNumber(std::string_view s, T* value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  if constexpr (std::is_floating_point_v<T>) {
#if EVOREC_FLOAT_CHARCONV
    const auto r = std::from_chars(s.data(), end, *value);
    if (r.ec == std::errc() && r.ptr == end) return true;
    if (r.ptr != end || r.ec != std::errc::result_out_of_range) return false;
#endif
    long double wide;
    if (!ParseWide(s.data(), end, &wide)) return false;
    const long double lim = std::numeric_limits<T>::max();
    *value = wide > lim    ? std::numeric_limits<T>::infinity()
             : wide < -lim ? -std::numeric_limits<T>::infinity()
                           : static_cast<T>(wide);  // an underflow rounds to 0
    return true;
  } else {
    const auto r = std::from_chars(s.data(), end, *value);
    return r.ec == std::errc() && r.ptr == end;
  }
}

/// Splits on blanks (space, tab, and ',' when `commas`) into `out` (cleared first).
void Split(std::string_view line, std::vector<std::string_view>* out, bool commas = false);

/// Iterates the lines of a buffer: strips "\r" and trailing blanks; counts lines from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view data, size_t offset = 0) : data_(data), pos_(offset) {}
  bool Next(std::string_view* line);
  size_t line_number() const { return line_; }
  size_t offset() const { return pos_; }  ///< byte offset just after the last line read
  void set_line_number(size_t n) { line_ = n; }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  size_t line_ = 0;
};

/// Stores coordinates a reader parsed in double into cloud->points, relative to ChooseOrigin
/// (so a scan at 1e6 m keeps its sub-millimetre detail); sets cloud->origin.
void StoreWide(const std::vector<Eigen::Vector3d>& xyz, Cloud* cloud);

/// Little/big-endian loads of plain scalar types from unaligned bytes.
template <typename T>
T Load(const char* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    char b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}
template <typename T>
void Store(std::string* out, T v, bool swap) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (swap)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out->append(b, sizeof(T));
}

/// Text that reads back as the same float (the shortest such with <charconv>).
void AppendFloat(std::string* out, float v);
/// Same for a double.
void AppendDouble(std::string* out, double v);

}  // namespace evorec::io::detail
