// Evaluation of recognition and detection results against ground truth (interface.md): per
// object RE, TE, ADD, ADD-S and success; for scenes greedy matching and precision/recall/F1.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "render/raster.h"

namespace evorec::eval {

/// What the metrics need to know about a model.
struct EvalModel {
  std::string name;
  std::vector<Point> points;  ///< model-frame samples used by ADD / ADD-S, relative to `origin`
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< model file frame
  double diameter = 0.0;
  bool symmetric = false;     ///< ADD-S decides success instead of ADD
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< model file frame position of points' zero
  /// BOP's metrics: the points MSSD and MSPD measure (mesh vertices, else the cloud), in the
  /// model file's frame; the symmetry transforms (identity first); the mesh VSD renders (no
  /// faces: no VSD for this model).
  std::vector<Eigen::Vector3d> bop_points;
  std::vector<Pose> symmetries = {Pose::Identity()};
  Mesh mesh;
  int bop_obj_id = 0;  ///< models_info.json's id (0: not a BOP model)
};
using ModelMap = std::map<std::string, EvalModel>;

/// One ground-truth instance.
struct TruthObject {
  std::string model;
  Pose pose;
  double visible_fraction = 1.0;
};

/// The camera of a ground-truth scene (from-bop writes it; GeneratedTargetCamera makes one for
/// a generated target): what MSPD and VSD need.
struct TruthCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  int width = 0, height = 0;
  std::string depth;         ///< the measured depth PNG ("" = none: no VSD), as written
  double depth_scale = 1.0;  ///< mm per PNG unit
  /// Scene -> camera: BOP truths are in the camera's frame (identity), generated ones are not.
  Pose world_to_camera = Pose::Identity();
  /// The measured depth itself (metres, 0 = none), used instead of `depth` when set.
  std::optional<render::DepthImage> depth_image = std::nullopt;
};

/// A ground-truth file.
struct Truth {
  std::string path;
  std::string models;  ///< "models" field: folder relative to the truth file ("" when absent)
  std::vector<TruthObject> objects;
  std::optional<TruthCamera> camera;  ///< "camera" (and "bop".depth), when present
  std::string cloud;  ///< a generated target's cloud, read for its camera ("" when not read)
  int bop_scene_id = -1, bop_im_id = -1;  ///< "bop".scene_id / im_id (-1: not a BOP image)
};

/// One detection of a result file.
struct Detection {
  std::string model;
  double score = 0.0;
  Pose pose;
  /// recognize's `ambiguous` flag and its alternatives: poses the view could not tell apart.
  bool ambiguous = false;
  std::vector<Pose> alternatives = {};
};

/// A result file of `evorec recognize` or `evorec detect`.
struct Result {
  std::string path;
  std::string command;  ///< "recognize", "detect" or "" when the file does not say
  std::string status;
  std::vector<Detection> detections;
  std::optional<double> total_ms;  ///< timing_ms.total
};

/// Errors of one ground-truth instance against the detection it was matched with.
struct ObjectEval {
  std::string model;
  size_t instance = 0;
  double visible_fraction = 1.0;
  bool required = true;                  ///< visible_fraction >= min_visible
  std::optional<std::string> detected_model;  ///< empty when nothing could be compared
  bool correct_model = false;
  double score = 0.0;
  double re_deg = 0, te_m = 0, add = 0, adds = 0;  ///< metres for add/adds
  double add_rel = 0, adds_rel = 0;                ///< fractions of the diameter
  double diameter = 0;
  bool symmetric = false;
  bool success = false;
  bool ambiguous = false;  ///< the detection was flagged ambiguous
  /// Ambiguity-aware success: `success`, or the detection is flagged ambiguous and one of its
  /// alternatives passes the same ADD(-S) test (the right model, < threshold * diameter).
  bool ambiguity_aware_success = false;
  std::optional<size_t> detection;  ///< index in the result's detections of the compared one
  std::optional<double> mssd, mspd;  ///< BOP's errors of that detection (m, px)
  std::vector<double> vsd;           ///< VSD per tau of BopFractions() x diameter
};

/// BOP average-recall counts: per threshold, the true positives of BOP's own matching
/// (estimates by score, the top n per object and image, n = its valid instances).
struct BopCounts {
  size_t targets = 0;  ///< valid ground-truth instances
  std::vector<size_t> mssd_tp = std::vector<size_t>(10);
  std::vector<size_t> mspd_tp = std::vector<size_t>(10);
  std::vector<size_t> vsd_tp = std::vector<size_t>(100);  ///< tau-major: [tau * 10 + theta]
  bool has_mspd = true, has_vsd = true;  ///< every scene had a camera / depth and meshes
  BopCounts& operator+=(const BopCounts& other);
};

/// Evaluation of one (truth, result) pair.
struct SceneEval {
  std::string truth_path, result_path, mode;  ///< mode: "recognize" or "detect"
  std::vector<ObjectEval> objects;
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  double precision = 0, recall = 0, f1 = 0;
  std::optional<double> total_ms;
  BopCounts bop;
};

struct EvalOptions {
  double threshold = 0.1;    ///< success: ADD(-S) < threshold * diameter
  double min_visible = 0.0;  ///< instances less visible are not required (neither FN nor FP)
};

/// Readers: Error kNoInput when missing, kDataErr for malformed JSON (line and column) or a
/// missing/ill-typed key (named by its path, e.g. objects[1].R).
Truth ReadTruth(const std::string& path);
Result ReadResult(const std::string& path);
/// Models from a database folder (io::LoadModelDatabase), keyed by name.
ModelMap LoadEvalModels(const std::string& folder);

/// Errors of `est` against `truth` measured on `model`.
ObjectEval Compare(const Detection& est, const TruthObject& truth, const EvalModel& model,
                   double threshold);
/// recognize: the first detection against the single (first) truth object; detect: detections
/// by descending score, each matched to the unmatched same-model instance with the smallest
/// ADD(-S) if below threshold * diameter (TP), else FP; unmatched required instances are FN.
SceneEval Evaluate(const Truth& truth, const Result& result, const ModelMap& models,
                   const EvalOptions& options = {});

/// BOP's errors and average-recall counts of a pair (Evaluate calls it): fills s->bop and the
/// mssd / mspd / vsd of s->objects that have a detection. MSPD needs truth.camera; VSD also its
/// depth image (Error kNoInput when missing, kDataErr when its size is not the camera's) and
/// meshes. Instances with visible_fraction < min_visible are not targets.
void ScoreBop(const Truth& truth, const Result& result, const ModelMap& models,
              const EvalOptions& options, SceneEval* s);
/// {"bop_targets", "ar_vsd", "ar_mssd", "ar_mspd", "ar"}: recall averaged over BOP's thresholds
/// (VSD over taus x thetas); null where a metric was not available for every scene.
nlohmann::ordered_json ArJson(const BopCounts& counts);

/// Aggregate over pairs: mean, median, success rate, summed TP/FP/FN and their P/R/F1.
nlohmann::ordered_json Summarize(const std::vector<SceneEval>& evals);
nlohmann::ordered_json ToJson(const SceneEval& eval);
/// Precision, recall and F1 from counts (precision is 1 when nothing was detected and nothing
/// was to be found, 0 when nothing was detected but something was; recall likewise).
void FillRates(SceneEval& eval);

}  // namespace evorec::eval
