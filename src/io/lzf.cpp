// LZF codec. Stream: a control byte c; c < 32 means c+1 literal bytes follow; otherwise a
// back-reference of length (c >> 5) + 2 (7 means "add the next byte") at distance
// ((c & 31) << 8 | next byte) + 1.
#include "io/lzf.h"

#include <cstdint>
#include <cstring>
#include <vector>

namespace evorec::io {
namespace {
constexpr size_t kMaxLiteral = 32;
constexpr size_t kMaxOffset = 1 << 13;
constexpr size_t kMaxMatch = 7 + 255 + 2;
constexpr int kHashBits = 14;

inline uint32_t Hash3(const unsigned char* p) {
  const uint32_t v = uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2];
  return (v * 2654435761u) >> (32 - kHashBits);
}
}  // namespace

std::string LzfCompress(std::string_view in_view) {
  const auto* in = reinterpret_cast<const unsigned char*>(in_view.data());
  const size_t n = in_view.size();
  std::string out;
  out.reserve(n + n / 32 + 16);
  std::vector<int64_t> table(size_t(1) << kHashBits, -1);
  size_t lit_start = 0;  // first byte of the pending literal run
  auto flush_literals = [&](size_t end) {
    while (lit_start < end) {
      const size_t run = std::min(kMaxLiteral, end - lit_start);
      out.push_back(char(run - 1));
      out.append(reinterpret_cast<const char*>(in + lit_start), run);
      lit_start += run;
    }
  };
  size_t ip = 0;
  while (ip + 2 < n) {
    const uint32_t h = Hash3(in + ip);
    const int64_t ref = table[h];
    table[h] = int64_t(ip);
    if (ref >= 0 && ip - size_t(ref) <= kMaxOffset && std::memcmp(in + ref, in + ip, 3) == 0) {
      const size_t max_len = std::min(kMaxMatch, n - ip);
      size_t len = 3;
      while (len < max_len && in[size_t(ref) + len] == in[ip + len]) ++len;
      flush_literals(ip);
      const size_t off = ip - size_t(ref) - 1;
      const size_t code = len - 2;
      if (code < 7) {
        out.push_back(char((code << 5) | (off >> 8)));
      } else {
        out.push_back(char((7 << 5) | (off >> 8)));
        out.push_back(char(code - 7));
      }
      out.push_back(char(off & 0xFF));
      for (size_t k = ip + 1; k < ip + len && k + 2 < n; ++k) table[Hash3(in + k)] = int64_t(k);
      ip += len;
      lit_start = ip;
    } else {
      ++ip;
    }
  }
  flush_literals(n);
  return out;
}

bool LzfDecompress(std::string_view in_view, size_t out_size, std::string* out_str) {
  out_str->assign(out_size, '\0');
  const auto* ip = reinterpret_cast<const unsigned char*>(in_view.data());
  const auto* const in_end = ip + in_view.size();
  auto* const out = reinterpret_cast<unsigned char*>(out_str->data());
  size_t op = 0;
  while (ip < in_end) {
    const size_t ctrl = *ip++;
    if (ctrl < 32) {
      const size_t run = ctrl + 1;
      if (size_t(in_end - ip) < run || out_size - op < run) return false;
      std::memcpy(out + op, ip, run);
      ip += run;
      op += run;
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_end) return false;
      len += *ip++;
    }
    len += 2;
    if (ip >= in_end) return false;
    const size_t dist = ((ctrl & 0x1F) << 8) + *ip++ + 1;
    if (dist > op || out_size - op < len) return false;
    // Byte by byte: the reference may overlap the bytes being written (run-length style).
    for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - dist];
  }
  return op == out_size;
}

}  // namespace evorec::io
