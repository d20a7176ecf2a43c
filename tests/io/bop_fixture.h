// A tiny BOP dataset written into a folder for the tests: one box model (mm), one 64x48 depth
// image of a plane at `plane_mm`, camera intrinsics and one ground-truth instance of the box.
#pragma once
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/png_io.h"

namespace evorec::io::testing {

struct BopFixtureSpec {
  int width = 64, height = 48;
  double fx = 60, fy = 62, cx = 31.5, cy = 23.5;
  double depth_scale = 0.1;  ///< mm per unit: the PNG stores plane_mm / depth_scale
  double plane_mm = 800;
  int scene_id = 2, im_id = 7;
  bool gt_info = true;
};

/// The box: 100 x 60 x 40 mm centred on the model origin, 12 triangles.
inline std::string BopBoxPly() {
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 12\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  for (int i = 0; i < 8; ++i) {
    char line[64];
    std::snprintf(line, sizeof line, "%d %d %d\n", i & 1 ? 50 : -50, i & 2 ? 30 : -30,
                  i & 4 ? 20 : -20);
    s += line;
  }
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f)
    s += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
         "\n";
  return s;
}

inline void WriteText(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

/// Writes the dataset under `root`; returns the scene folder (root/test/%06d).
inline std::filesystem::path WriteBopDataset(const std::filesystem::path& root,
                                             const BopFixtureSpec& s = {}) {
  char scene[16], im[16];
  std::snprintf(scene, sizeof scene, "%06d", s.scene_id);
  std::snprintf(im, sizeof im, "%06d", s.im_id);
  const auto dir = root / "test" / scene;
  WriteText(root / "models" / "obj_000001.ply", BopBoxPly());
  // Diameter of the box: its space diagonal, sqrt(100^2 + 60^2 + 40^2) mm.
  WriteText(root / "models" / "models_info.json",
            "{\"1\": {\"diameter\": 123.28828005937953, \"min_x\": -50, \"size_x\": 100,\n"
            " \"symmetries_discrete\": [[-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]]}}\n");
  const std::string k = "[" + std::to_string(s.fx) + ", 0, " + std::to_string(s.cx) + ", 0, " +
                        std::to_string(s.fy) + ", " + std::to_string(s.cy) + ", 0, 0, 1]";
  WriteText(dir / "scene_camera.json",
            "{\"0\": {\"cam_K\": [1, 0, 0, 0, 1, 0, 0, 0, 1], \"depth_scale\": 1.0},\n \"" +
                std::to_string(s.im_id) + "\": {\"cam_K\": " + k +
                ", \"depth_scale\": " + std::to_string(s.depth_scale) + "}}\n");
  // The box turned 90 degrees about the camera's z axis, 600 mm in front of it.
  WriteText(dir / "scene_gt.json", "{\"" + std::to_string(s.im_id) +
                                       "\": [{\"cam_R_m2c\": [0, -1, 0, 1, 0, 0, 0, 0, 1], "
                                       "\"cam_t_m2c\": [10, -20, 600], \"obj_id\": 1}]}\n");
  if (s.gt_info)
    WriteText(
        dir / "scene_gt_info.json",
        "{\"" + std::to_string(s.im_id) + "\": [{\"visib_fract\": 0.75, \"px_count_all\": 9}]}\n");
  Image16 depth;
  depth.width = s.width;
  depth.height = s.height;
  depth.pixels.assign(size_t(s.width) * s.height, uint16_t(s.plane_mm / s.depth_scale + 0.5));
  depth.pixels[0] = 0;  // one pixel without a measurement
  std::filesystem::create_directories(dir / "depth");
  WritePng16((dir / "depth" / (std::string(im) + ".png")).string(), depth);
  return dir;
}

}  // namespace evorec::io::testing
