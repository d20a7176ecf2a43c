// Reading BOP datasets (bop.felk.cvut.cz, the BOP toolkit's layout): a test image's depth PNG and
// camera as an organized cloud in metres, its ground-truth poses, and models_info.json (diameters
// and symmetries). BOP stores millimetres; everything here is converted to metres.
#pragma once
#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec::io {

/// One image of a BOP dataset: DATASET/SPLIT/SCENE(6 digits)/depth/IM(6 digits).png.
struct BopFrameId {
  std::string dataset;  ///< the dataset folder (holding models/ and the split folders)
  std::string split = "test";
  int scene_id = 0;
  int im_id = 0;
};

/// A BOP continuous symmetry: every rotation about `axis` through `offset` (model frame, m).
struct BopContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

/// One object of models_info.json, in metres.
struct BopModelInfo {
  double diameter = 0.0;
  std::vector<Pose> symmetries_discrete;  ///< the listed transforms (identity not included)
  std::vector<BopContinuousSymmetry> symmetries_continuous;
};

/// One ground-truth instance of scene_gt.json (+ scene_gt_info.json).
struct BopGtObject {
  int obj_id = 0;
  Pose model_to_camera;         ///< cam_R_m2c, cam_t_m2c (mm -> m)
  double visible_fraction = 1;  ///< visib_fract; 1 when scene_gt_info.json is absent
};

/// A BOP image read as evorec uses it.
struct BopFrame {
  BopFrameId id;
  std::string depth_path;
  int width = 0, height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< cam_K (pixels)
  double depth_scale = 1.0;                         ///< mm per depth unit
  /// width * height points, row-major, the camera frame (x right, y down, z forward) in metres;
  /// NaN where the depth is 0 (no measurement); sensor_origin (0, 0, 0).
  Cloud cloud;
  std::vector<float> depth_m;  ///< the depth image in metres, 0 where missing
  std::vector<BopGtObject> objects;
  bool has_gt_info = false;  ///< scene_gt_info.json was there (visible fractions known)
  std::vector<std::string> warnings;
};

/// The folder of a scene: DATASET/SPLIT/%06d.
std::string BopSceneDir(const BopFrameId& id);
/// The files ReadBopFrame reads (for the output check), whether they exist or not.
std::vector<std::string> BopFrameFiles(const BopFrameId& id);
/// Reads one image. Errors: kUsage for negative ids; kNoInput when the dataset, scene folder,
/// scene_camera.json, scene_gt.json or the depth PNG is missing; kDataErr (naming the file and
/// key) for a missing image entry or key, a cam_K that is not 9 finite numbers with fx, fy > 0,
/// depth_scale <= 0 or not finite, a depth image that is not 16-bit grayscale or whose size
/// disagrees with the dataset's camera*.json or puts the principal point outside it, and
/// ground truth without obj_id, a 9-number rotation or a 3-number translation.
BopFrame ReadBopFrame(const BopFrameId& id);

/// Parses models_info.json; Error kDataErr naming the key when an entry lacks a positive
/// diameter or a symmetry is malformed (a discrete one not 16 numbers of a rigid transform, a
/// continuous one without a non-zero 3-number axis and a 3-number offset).
std::map<int, BopModelInfo> ReadBopModelsInfo(const std::string& path);

/// The ground-truth JSON of interface.md for this frame (what `evorec-scene from-bop` writes):
/// "cloud", "models" (as given), "sensor", "camera" {K, width, height}, "bop" {dataset, split,
/// scene_id, im_id, depth (the PNG, absolute), depth_scale}, and "objects" with model
/// (obj_%06d), obj_id, instance, R, t (m), T and visible_fraction (when known).
nlohmann::ordered_json BopTruth(const BopFrame& frame, const std::string& cloud_name,
                                const std::string& models_ref);

/// BOP's model file name of an object: obj_%06d.ply; its model name is the same without ".ply".
std::string BopModelFile(int obj_id);
std::string BopModelName(int obj_id);

}  // namespace evorec::io
