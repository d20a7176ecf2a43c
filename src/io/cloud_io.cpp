// Format dispatch: reads the whole file (or stdin), checks the extension against the content,
// runs one decoder and summarizes the result; writes go through WriteFileAtomic.
#include "io/cloud_io.h"

#include <cmath>

#include "io/atomic_file.h"
#include "io/formats.h"
#include "io/io_util.h"

namespace evorec::io {
namespace {
using namespace detail;

enum class Kind { kUnknown, kPcd, kPly, kXyz, kObj, kStl };

const char* KindName(Kind k) {
  switch (k) {
    case Kind::kPcd: return "a PCD file";
    case Kind::kPly: return "a PLY file";
    case Kind::kXyz: return "an XYZ text file";
    case Kind::kObj: return "an OBJ file";
    case Kind::kStl: return "an STL file";
    default: return "an unknown file";
  }
}

Kind FromExtension(const std::string& ext) {
  if (ext == "pcd") return Kind::kPcd;
  if (ext == "ply") return Kind::kPly;
  if (ext == "xyz" || ext == "txt" || ext == "pts" || ext == "csv") return Kind::kXyz;
  if (ext == "obj") return Kind::kObj;
  if (ext == "stl") return Kind::kStl;
  return Kind::kUnknown;
}

Kind FromSniff(const std::string& what) {
  if (what == "a PCD file") return Kind::kPcd;
  if (what == "a PLY file") return Kind::kPly;
  if (what == "an XYZ text file") return Kind::kXyz;
  if (what == "an OBJ file") return Kind::kObj;
  if (what == "a binary STL file" || what == "an ASCII STL file") return Kind::kStl;
  return Kind::kUnknown;
}

void Summarize(FileContents* c) {
  FileInfo& info = c->info;
  info.faces = c->faces.size();
  info.nan_points = info.inf_points = 0;
  bool first = true;
  for (const Point& p : c->cloud.points) {
    if (p.array().isNaN().any()) {
      ++info.nan_points;
      continue;
    }
    if (!p.array().isFinite().all()) {
      ++info.inf_points;
      continue;
    }
    const Eigen::Vector3d q = c->cloud.origin + p.cast<double>();
    if (first) info.bounds.min = info.bounds.max = q, first = false;
    info.bounds.min = info.bounds.min.cwiseMin(q);
    info.bounds.max = info.bounds.max.cwiseMax(q);
  }
  info.dense_flag = info.nan_points == 0 && info.inf_points == 0;
}

Format FormatFor(const std::string& path, bool mesh) {
  const std::string ext = Extension(path);
  if (ext == "pcd") return Format::kPcdBinary;
  if (ext == "ply") return Format::kPlyBinaryLE;
  if (ext == "xyz" || ext == "txt" || ext == "pts") return Format::kXyz;
  if (ext == "obj") return Format::kObj;
  if (ext == "stl") return Format::kStl;
  if (path == "-") return mesh ? Format::kPlyAscii : Format::kPcdAscii;
  Fail(ExitCode::kUsage, path + ": unknown output extension " + Quote(ext) +
                             "; expected .pcd, .ply, .xyz, .txt" + (mesh ? ", .obj or .stl" : ""));
}

}  // namespace

FileContents ReadAny(const std::string& path) { return ParseBytes(path, ReadFile(path)); }

FileContents ParseBytes(const std::string& path, const std::string& data) {
  const std::string name = path == "-" ? "stdin" : path;
  if (data.empty())
    DataError(name, "empty file (0 bytes); expected a point cloud or mesh");
  const std::string ext = Extension(path);
  const Kind by_ext = path == "-" ? Kind::kUnknown : FromExtension(ext);
  const std::string sniffed = Sniff(data);
  const Kind by_content = FromSniff(sniffed);
  Kind kind = by_ext;
  if (by_ext == Kind::kUnknown) {
    if (by_content == Kind::kUnknown)
      DataError(name, "cannot tell the format" + (ext.empty() ? "" : " of extension ." + ext) +
                          (sniffed.empty() ? "" : " (content looks like " + sniffed + ")") +
                          "; expected PCD, PLY, XYZ/TXT, OBJ or STL");
    kind = by_content;
  } else if (!sniffed.empty() && sniffed != "binary data" && by_content != by_ext) {
    DataError(name, std::string("expected ") + KindName(by_ext) + " (extension ." + ext +
                        ") but the content is " + sniffed +
                        "; hint: rename or convert the file");
  } else if (by_ext == Kind::kPly && by_content != Kind::kPly) {
    DataError(name, "expected a PLY file (first line 'ply') but it starts with " +
                        Quote(std::string_view(data).substr(0, data.find('\n'))));
  }
  FileContents c;
  switch (kind) {
    case Kind::kPcd: c = DecodePcd(name, data); break;
    case Kind::kPly: c = DecodePly(name, data); break;
    case Kind::kXyz: c = DecodeXyz(name, data); break;
    case Kind::kObj: c = DecodeObj(name, data); break;
    default: c = DecodeStl(name, data); break;
  }
  // Decoders that read float coordinates leave the origin at zero: pick one now (exact, since a
  // float far from zero minus a whole-metre origin is representable).
  if (c.cloud.origin.isZero()) c.cloud = WithAutoOrigin(c.cloud);
  Summarize(&c);
  return c;
}

Cloud ReadCloud(const std::string& path, FileInfo* info) {
  FileContents c = ReadAny(path);
  if (info) *info = std::move(c.info);
  return std::move(c.cloud);
}

Mesh ReadMesh(const std::string& path) {
  FileContents c = ReadAny(path);
  Mesh m;
  m.vertices = std::move(c.cloud.points);
  m.faces = std::move(c.faces);
  m.origin = c.cloud.origin;
  return m;
}

bool FileHasFaces(const std::string& path) { return !ReadAny(path).faces.empty(); }

FileInfo Inspect(const std::string& path) { return ReadAny(path).info; }

std::string EncodeCloud(const Cloud& cloud, Format format) {
  switch (format) {
    case Format::kPcdAscii:
    case Format::kPcdBinary:
    case Format::kPcdBinaryCompressed:
      if (format == Format::kPcdBinaryCompressed && cloud.size() * 36 > 0xFFFFFFFFull)
        Fail(ExitCode::kUsage, "cloud too large for PCD binary_compressed (4 GB limit); use binary");
      return EncodePcd(cloud, format);
    case Format::kPlyAscii:
    case Format::kPlyBinaryLE:
    case Format::kPlyBinaryBE: return EncodePly(cloud.points, cloud.normals, {}, format, cloud.origin);
    case Format::kXyz: return EncodeXyz(cloud);
    case Format::kObj: return EncodeObj(Mesh{cloud.points, {}, cloud.origin});
    default:
      Fail(ExitCode::kUsage, "a cloud cannot be written as STL (it has no faces); use .ply or .pcd");
  }
}

Format OutputCloudFormat(const std::string& path) {
  const Format f = FormatFor(path, false);
  if (f == Format::kStl)
    Fail(ExitCode::kUsage, path + ": a cloud cannot be written as STL (it has no faces); use .ply or .pcd");
  return f;
}

void WriteCloud(const std::string& path, const Cloud& cloud, Format format, bool overwrite) {
  if (format == Format::kAuto) format = OutputCloudFormat(path);
  WriteFileAtomic(path, EncodeCloud(cloud, format), overwrite);
}

void WriteMesh(const std::string& path, const Mesh& mesh, bool overwrite) {
  WriteMesh(path, mesh, FormatFor(path, true), overwrite);
}

void WriteMesh(const std::string& path, const Mesh& mesh, Format format, bool overwrite) {
  for (auto& f : mesh.faces)
    for (uint32_t v : f)
      if (v >= mesh.vertices.size())
        Fail(ExitCode::kSoftware, path + ": internal: face index " + std::to_string(v) +
                                      " out of range (" + std::to_string(mesh.vertices.size()) +
                                      " vertices)");
  if (format == Format::kAuto) format = FormatFor(path, true);
  std::string bytes;
  switch (format) {
    case Format::kPlyAscii:
    case Format::kPlyBinaryLE:
    case Format::kPlyBinaryBE: bytes = EncodePly(mesh.vertices, {}, mesh.faces, format, mesh.origin); break;
    case Format::kObj: bytes = EncodeObj(mesh); break;
    case Format::kStl: bytes = EncodeStl(mesh, false); break;
    case Format::kStlAscii: bytes = EncodeStl(mesh, true); break;
    default:
      Fail(ExitCode::kUsage, path + ": meshes are written as .ply, .obj or .stl");
  }
  WriteFileAtomic(path, bytes, overwrite);
}

}  // namespace evorec::io
