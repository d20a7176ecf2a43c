// Evaluation of recognition and detection results against ground truth (interface.md): per
// object RE, TE, ADD, ADD-S and success; for scenes greedy matching and precision/recall/F1.
#pragma once
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"

namespace evorec::eval {

/// What the metrics need to know about a model.
struct EvalModel {
  std::string name;
  std::vector<Point> points;  ///< model-frame samples used by ADD / ADD-S, relative to `origin`
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< model file frame
  double diameter = 0.0;
  bool symmetric = false;     ///< ADD-S decides success instead of ADD
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< model file frame position of points' zero
};
using ModelMap = std::map<std::string, EvalModel>;

/// One ground-truth instance.
struct TruthObject {
  std::string model;
  Pose pose;
  double visible_fraction = 1.0;
};

/// A ground-truth file.
struct Truth {
  std::string path;
  std::string models;  ///< "models" field: folder relative to the truth file ("" when absent)
  std::vector<TruthObject> objects;
};

/// One detection of a result file.
struct Detection {
  std::string model;
  double score = 0.0;
  Pose pose;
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
};

/// Evaluation of one (truth, result) pair.
struct SceneEval {
  std::string truth_path, result_path, mode;  ///< mode: "recognize" or "detect"
  std::vector<ObjectEval> objects;
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  double precision = 0, recall = 0, f1 = 0;
  std::optional<double> total_ms;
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

/// Aggregate over pairs: mean, median, success rate, summed TP/FP/FN and their P/R/F1.
nlohmann::ordered_json Summarize(const std::vector<SceneEval>& evals);
nlohmann::ordered_json ToJson(const SceneEval& eval);
/// Precision, recall and F1 from counts (precision is 1 when nothing was detected and nothing
/// was to be found, 0 when nothing was detected but something was; recall likewise).
void FillRates(SceneEval& eval);

}  // namespace evorec::eval
