// Written directly (not through io::WriteCloud) because the cloud type carries no colour.
#include "detect/labels.h"

#include <cstring>
#include <vector>

#include "detect/preprocess.h"

namespace evorec::detect {
namespace {

// x86 and ARM hosts are little-endian, as the header says. A scene far from zero (one with an
// origin) is written with double coordinates so that it keeps its precision.
void Append(std::string& out, const Eigen::Vector3d& p, bool wide, const unsigned char rgb[3]) {
  static_assert(sizeof(float) == 4 && sizeof(double) == 8, "PLY float/double are 4/8 bytes");
  char buf[27];
  size_t n = 0;
  if (wide) {
    const double xyz[3] = {p.x(), p.y(), p.z()};
    std::memcpy(buf, xyz, n = 24);
  } else {
    const float xyz[3] = {float(p.x()), float(p.y()), float(p.z())};
    std::memcpy(buf, xyz, n = 12);
  }
  std::memcpy(buf + n, rgb, 3);
  out.append(buf, n + 3);
}

}  // namespace

void LabelColour(int i, unsigned char rgb[3]) {
  static const unsigned char kPalette[10][3] = {{230, 25, 75},  {60, 180, 75},  {255, 225, 25},
                                                {0, 130, 200},  {245, 130, 48}, {145, 30, 180},
                                                {70, 240, 240}, {240, 50, 230}, {210, 245, 60},
                                                {0, 128, 128}};
  std::memcpy(rgb, kPalette[i % 10], 3);
}

std::string LabelsPly(const DetectResult& result, const io::ModelDatabase& db, size_t model_points) {
  std::vector<int> label(result.scene.size(), -1);
  for (size_t d = 0; d < result.detections.size(); ++d)
    for (int j : result.detections[d].scene_points)
      if (j >= 0 && size_t(j) < label.size()) label[size_t(j)] = int(d);
  std::vector<std::vector<Eigen::Vector3d>> posed;
  size_t total = result.scene.size();
  for (const Detection& d : result.detections) {
    const Cloud m = DownsampleTo(db.models[size_t(d.model_index)].cloud, model_points);
    std::vector<Eigen::Vector3d> p(m.size());
    for (size_t i = 0; i < m.size(); ++i) p[i] = d.pose * Absolute(m, i);  // in double: far scenes stay exact
    total += p.size();
    posed.push_back(std::move(p));
  }
  const bool wide = !result.scene.origin.isZero();
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment evorec detect labels: scene coloured by "
      "detection, posed models overlaid\nelement vertex " +
      std::to_string(total) +
      (wide ? "\nproperty double x\nproperty double y\nproperty double z\n"
            : "\nproperty float x\nproperty float y\nproperty float z\n") +
      "property uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n";
  out.reserve(out.size() + (wide ? 27 : 15) * total);
  const unsigned char grey[3] = {128, 128, 128};
  for (size_t i = 0; i < result.scene.size(); ++i) {
    unsigned char rgb[3];
    if (label[i] >= 0) LabelColour(label[i], rgb);
    Append(out, Absolute(result.scene, i), wide, label[i] >= 0 ? rgb : grey);
  }
  for (size_t d = 0; d < posed.size(); ++d) {
    unsigned char rgb[3];
    LabelColour(int(d), rgb);
    for (auto& c : rgb) c = static_cast<unsigned char>(c + (255 - c) / 2);
    for (const Eigen::Vector3d& p : posed[d]) Append(out, p, wide, rgb);
  }
  return out;
}

}  // namespace evorec::detect
