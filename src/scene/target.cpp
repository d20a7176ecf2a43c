// `evorec-scene target`: one posed model, seen (optionally) by the virtual range sensor, then
// degraded in a fixed order: visibility, occlusion cut, dropout, noise, voxel grid.
#include "scene/target.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/log.h"
#include "core/version.h"
#include "geometry/voxel.h"
#include "scene/degrade.h"
#include "scene/random.h"
#include "scene/ray_cut.h"
#include "scene/sampling.h"
#include "scene/scene_common.h"

namespace evorec::scene {

Eigen::Vector3d SurfaceCentroid(const Mesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * (a + b + c) / 3.0;
    area += w;
  }
  return area > 0 ? Eigen::Vector3d(sum / area) : Eigen::Vector3d::Zero();
}

void PutPose(nlohmann::ordered_json& j, const Pose& pose) {
  std::vector<double> R, T;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(pose.R(r, c));
  const Eigen::Matrix4d M = pose.Matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.push_back(M(r, c));
  j["R"] = R;
  j["t"] = {pose.t.x(), pose.t.y(), pose.t.z()};
  j["T"] = T;
}

namespace {

// The ray cut's board as a two-triangle mesh and the view it was cut from (eval renders it into
// the target's depth image for BOP's VSD).
nlohmann::ordered_json OccluderJson(const RangeSensor& s, const std::vector<Eigen::Vector3d>& board) {
  auto xyz = [](const Eigen::Vector3d& v) { return nlohmann::ordered_json{v.x(), v.y(), v.z()}; };
  nlohmann::ordered_json j;
  j["kind"] = "board";
  j["origin"] = xyz(s.origin);
  j["look_at"] = xyz(s.look_at);
  j["up"] = xyz(s.up);
  j["vertices"] = nlohmann::ordered_json::array();
  for (const auto& v : board) j["vertices"].push_back(xyz(v));
  j["faces"] = board.empty() ? nlohmann::ordered_json::array()
                             : nlohmann::ordered_json{{0, 1, 2}, {0, 2, 3}};
  return j;
}

}  // namespace

Scene MakeTarget(const SceneModel& model, const TargetOptions& o) {
  CheckCommon(o.points, o.noise, o.dropout, o.voxel);
  if (!(o.occlusion >= 0.0 && o.occlusion < 1.0))
    Fail(ExitCode::kUsage, "--occlusion " + std::to_string(o.occlusion) + ": expected a fraction in [0, 1)");
  if (o.occlusion_axis < 0 || o.occlusion_axis > 2) Fail(ExitCode::kUsage, "--occlusion-axis: expected x, y or z");
  if (!(o.translation >= 0.0 && std::isfinite(o.translation)))
    Fail(ExitCode::kUsage, "--translation: expected a distance >= 0 in metres");
  if (o.sensor && model.mesh.faces.empty())
    Fail(ExitCode::kDataErr, "model " + model.name +
                                 " has no faces: the sensor simulation needs a mesh; drop --sensor");

  // Separate streams: changing the noise level or the sensor never changes the pose or samples.
  Rng pose_rng(StreamSeed(o.seed, 1)), sample_rng(StreamSeed(o.seed, 2)),
      drop_rng(StreamSeed(o.seed, 3)), noise_rng(StreamSeed(o.seed, 4)),
      occlusion_rng(StreamSeed(o.seed, 5));
  // The work is done relative to the mesh's origin O (zero unless the model file lies far from
  // zero): scene = O + pose(vertex). Poses and positions in the truth are in file coordinates.
  const Eigen::Vector3d O = model.mesh.origin;
  const Eigen::Vector3d c = SurfaceCentroid(model.mesh);
  Pose pose;
  if (o.pose) {
    pose = *o.pose;
    pose.t += pose.R * O - O;
  } else {
    // A uniform rotation about the model's centroid, then a shift of up to +-translation.
    pose.R = pose_rng.Rotation();
    Eigen::Vector3d shift;
    for (int k = 0; k < 3; ++k) shift[k] = pose_rng.Uniform(-o.translation, o.translation);
    pose.t = c + shift - pose.R * c;
  }

  Points points;
  if (model.mesh.faces.empty()) {
    // A cloud-only model: a random subset of its points (all of them when it has fewer).
    std::vector<size_t> order(model.mesh.vertices.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    const size_t take = std::min(o.points, order.size());
    for (size_t i = 0; i < take; ++i) std::swap(order[i], order[i + sample_rng.Index(order.size() - i)]);
    for (size_t i = 0; i < take; ++i) points.push_back(model.mesh.vertices[order[i]].cast<double>());
  } else {
    points = SampleSurface(model.mesh, o.points, sample_rng).points;
  }
  if (points.empty()) Fail(ExitCode::kDataErr, "model " + model.name + " has no surface to sample");
  for (auto& p : points) p = pose * p;
  const size_t points_sampled = points.size();

  RangeSensor sensor = o.sensor_params;
  sensor.origin = o.sensor_origin ? Eigen::Vector3d(*o.sensor_origin - O) : c + Eigen::Vector3d(0, 0, o.sensor_distance);
  sensor.look_at = c;
  sensor.up = Eigen::Vector3d::UnitY();
  if (o.sensor) {
    SensorImage image(sensor);
    image.AddTriangles(Transformed(model.mesh, pose), model.mesh.faces, 0);
    const std::vector<uint32_t> owners(points.size(), 0);
    points = Select(points, VisibleIndices(image, points, QueryAll(image, points, owners), o.range_image));
  }
  const bool ray_cut = o.occlusion_model == OcclusionModel::kRay;
  std::vector<Eigen::Vector3d> board;
  if (ray_cut) {
    const double angle = occlusion_rng.Uniform(0.0, 2.0 * M_PI);
    RayCut cut = RayCutKeep(points, sensor.origin, sensor.look_at, sensor.up, o.occlusion, angle);
    points = Select(points, cut.keep);
    board = std::move(cut.board);
  } else {
    points = Select(points, OcclusionKeep(points, o.occlusion_axis, o.occlusion));
  }
  points = Select(points, DropoutKeep(points.size(), o.dropout, drop_rng));
  const size_t visible = points.size();
  if (visible < 3)
    log::Warn("target: only " + std::to_string(visible) + " points left of " + model.name +
              " (is it out of the sensor's view? check --sensor-origin, --fov, --translation)");
  AddNoise(points, o.noise, o.noise_kind, sensor.origin, noise_rng);
  if (o.voxel > 0) points = geometry::VoxelDownsample(points, o.voxel);

  Scene scene;
  if (O.isZero()) {
    for (const auto& p : points) scene.cloud.points.push_back(p.cast<float>());
  } else {
    for (auto& p : points) p += O;
    scene.cloud = FromAbsolute(points);
    sensor.origin += O;
    sensor.look_at += O;
    for (auto& v : board) v += O;
    pose.t += O - pose.R * O;
  }
  if (o.sensor) scene.cloud.sensor_origin = sensor.origin;
  auto& j = scene.truth;
  j["cloud"] = o.cloud_name;
  j["generator"] = std::string("evorec-scene ") + kVersion + " target";
  j["seed"] = o.seed;
  j["models"] = o.models_ref;
  j["points"] = scene.cloud.size();
  j["sensor"] = o.sensor ? SensorJson(sensor) : nlohmann::ordered_json();
  j["noise_origin"] = {sensor.origin.x(), sensor.origin.y(), sensor.origin.z()};
  nlohmann::ordered_json d;
  d["sampled_points"] = points_sampled;
  d["range_image"] = o.sensor && o.range_image;
  d["noise"] = o.noise;
  d["noise_kind"] = o.noise_kind == NoiseKind::kUniform ? "uniform" : "gaussian";
  d["occlusion"] = o.occlusion;
  if (ray_cut) {
    d["occlusion_model"] = "ray";
    d["occluder"] = OccluderJson(sensor, board);
  } else {
    d["occlusion_axis"] = std::string(1, "xyz"[o.occlusion_axis]);
  }
  d["dropout"] = o.dropout;
  d["voxel"] = o.voxel;
  j["degradations"] = d;
  nlohmann::ordered_json obj;
  obj["model"] = model.name;
  PutPose(obj, pose);
  obj["visible_fraction"] = double(visible) / double(points_sampled);
  obj["visible_points"] = visible;
  j["objects"] = nlohmann::ordered_json::array({obj});
  return scene;
}

}  // namespace evorec::scene
