// LZF (liblzf's format, used by PCD binary_compressed): a small compressor and a decompressor
// that checks every length and back-reference against both buffers.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace evorec::io {

/// Compressed bytes of `in` (may be slightly larger than `in` for incompressible data).
std::string LzfCompress(std::string_view in);
/// Decompresses into exactly `out_size` bytes; false when the stream is corrupt, overruns
/// either buffer or yields a different size (never reads or writes out of bounds).
bool LzfDecompress(std::string_view in, size_t out_size, std::string* out);

}  // namespace evorec::io
