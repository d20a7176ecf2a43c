// Byte images of the bad input files of bad-inputs.md (cases 2, 3, 6, 7), written by the tests.
#pragma once
#include <string>

namespace evorec::clitest {

/// The first bytes of a PNG image (case 3: renamed to .ply).
inline std::string PngBytes() {
  return std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10\0\0\0\x10\x08\x02\0\0\0", 29) +
         std::string(64, '\0');
}

/// A valid ASCII PLY with three points (case 3: named .pcd).
inline std::string PlyAscii() {
  return "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
}

/// Case 6: a 300-byte binary PCD whose header claims 4e9 points.
inline std::string HugeClaimPcd() {
  std::string s =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
      "TYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 4000000000\nDATA binary\n";
  s.resize(300, '\0');
  return s;
}

/// Case 7: a binary PCD claiming 100 points with only 40 points' bytes.
inline std::string TruncatedPcd() {
  std::string s =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
      "TYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA binary\n";
  return s + std::string(40 * 12, '\x01');
}

/// Case 7: a binary little-endian PLY claiming 100 vertices with 40 vertices' bytes.
inline std::string TruncatedPly() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  return s + std::string(40 * 12, '\x01');
}

}  // namespace evorec::clitest
