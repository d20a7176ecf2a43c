// Written directly (not through io::WriteCloud) because the cloud type carries no colour.
#include "detect/labels.h"

#include <cstring>
#include <vector>

#include "detect/preprocess.h"

namespace evorec::detect {
namespace {

void Append(std::string& out, const Point& p, const unsigned char rgb[3]) {
  static_assert(sizeof(float) == 4, "PLY float is 4 bytes");
  char buf[15];
  const float xyz[3] = {p.x(), p.y(), p.z()};
  std::memcpy(buf, xyz, 12);  // x86 and ARM hosts are little-endian, as the header says
  std::memcpy(buf + 12, rgb, 3);
  out.append(buf, 15);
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
  std::vector<Cloud> posed;
  size_t total = result.scene.size();
  for (const Detection& d : result.detections) {
    Cloud m = DownsampleTo(db.models[size_t(d.model_index)].cloud, model_points);
    for (Point& p : m.points) p = (d.pose * p.cast<double>()).cast<float>();
    total += m.size();
    posed.push_back(std::move(m));
  }
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment evorec detect labels: scene coloured by "
      "detection, posed models overlaid\nelement vertex " +
      std::to_string(total) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n";
  out.reserve(out.size() + 15 * total);
  const unsigned char grey[3] = {128, 128, 128};
  for (size_t i = 0; i < result.scene.size(); ++i) {
    unsigned char rgb[3];
    if (label[i] >= 0) LabelColour(label[i], rgb);
    Append(out, result.scene.points[i], label[i] >= 0 ? rgb : grey);
  }
  for (size_t d = 0; d < posed.size(); ++d) {
    unsigned char rgb[3];
    LabelColour(int(d), rgb);
    for (auto& c : rgb) c = static_cast<unsigned char>(c + (255 - c) / 2);
    for (const Point& p : posed[d].points) Append(out, p, rgb);
  }
  return out;
}

}  // namespace evorec::detect
