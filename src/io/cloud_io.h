// Reading and writing clouds and meshes: PCD (ascii/binary/binary_compressed), PLY (ascii,
// binary LE/BE, optional normals and faces), XYZ/TXT, OBJ and STL meshes. Every reader validates
// sizes against the file before allocating and throws evorec::Error with interface.md's codes.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cloud.h"

namespace evorec::io {

enum class Format { kAuto, kPcdAscii, kPcdBinary, kPcdBinaryCompressed, kPlyAscii, kPlyBinaryLE,
                    kPlyBinaryBE, kXyz, kObj, kStl, kStlAscii };

/// What a file holds (for `evorec info`).
struct FileInfo {
  std::string format;               ///< e.g. "pcd binary", "ply ascii"
  size_t points = 0;                ///< points/vertices in the file (before dropping)
  size_t faces = 0;
  std::vector<std::string> fields;  ///< x y z normal_x ... rgb ...
  size_t nan_points = 0, inf_points = 0;
  Bounds bounds;                    ///< of the finite points
  bool dense_flag = false;          ///< PCD is_dense / organized files
  size_t width = 0, height = 0;     ///< organized PCD
  std::vector<std::string> warnings;  ///< the data read is intact but something is off
};

/// Everything one read of a file gives: its vertices (normals when present), triangles (polygons
/// are fanned), and the summary.
struct FileContents {
  Cloud cloud;
  std::vector<std::array<uint32_t, 3>> faces;
  FileInfo info;
};
/// Reads any supported file ("-" reads stdin); the format comes from the extension, checked
/// against the content (a mismatch is an error naming what the content is), or from the content
/// alone when the extension says nothing.
FileContents ReadAny(const std::string& path);
/// Decodes `bytes` as ReadAny would a file named `name` (its extension picks the format).
FileContents ParseBytes(const std::string& name, const std::string& bytes);

/// Reads a cloud ("-" reads stdin); meshes yield their vertices. Non-finite points are kept
/// (callers drop them and report counts).
Cloud ReadCloud(const std::string& path, FileInfo* info = nullptr);
/// Reads a mesh (PLY with faces, OBJ, STL); a file without faces gives a mesh without faces.
Mesh ReadMesh(const std::string& path);
/// True when the file holds faces (PLY face element, OBJ f lines, STL).
bool FileHasFaces(const std::string& path);
FileInfo Inspect(const std::string& path);

/// Writes atomically (temporary file + rename): nothing partial on failure. Format from the
/// extension when kAuto (.pcd -> binary, .ply -> binary LE, .xyz/.txt -> xyz).
/// Refuses to overwrite when `overwrite` is false (Error kCantCreate).
void WriteCloud(const std::string& path, const Cloud& cloud, Format format = Format::kAuto,
                bool overwrite = true);
void WriteMesh(const std::string& path, const Mesh& mesh, bool overwrite = true);  ///< .ply/.obj/.stl
/// Mesh in an explicit format: kPlyAscii/kPlyBinaryLE/kPlyBinaryBE, kObj, kStl (binary), kStlAscii.
void WriteMesh(const std::string& path, const Mesh& mesh, Format format, bool overwrite = true);
/// The format WriteCloud picks for `path` ("-": ASCII PCD); Error kUsage for an extension that
/// names no cloud format (or STL, which needs faces).
Format OutputCloudFormat(const std::string& path);
/// The bytes WriteCloud would write (kAuto is not allowed here).
std::string EncodeCloud(const Cloud& cloud, Format format);

/// Area-weighted uniform surface sampling with normals; deterministic for a seed.
Cloud SampleMesh(const Mesh& mesh, size_t count, uint64_t seed = 1);

}  // namespace evorec::io
