// GeneratedTargetCamera: the view, the z-buffer of the target's points and the board.
#include "eval/target_view.h"

#include <cmath>

#include "core/error.h"
#include "render/raster.h"

namespace evorec::eval {
namespace {

Eigen::Vector3d Vec(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    Fail(ExitCode::kDataErr, what + ": expected 3 numbers");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// The board of a ray cut (degradations.occluder) as a mesh in the scene frame.
Mesh Board(const nlohmann::json& occluder) {
  Mesh m;
  for (const auto& v : occluder.at("vertices"))
    m.vertices.push_back(Vec(v, "degradations.occluder.vertices").cast<float>());
  for (const auto& f : occluder.at("faces")) {
    std::array<uint32_t, 3> face{};
    for (int k = 0; k < 3; ++k) {
      const long i = f.at(k).get<long>();
      if (i < 0 || size_t(i) >= m.vertices.size())
        Fail(ExitCode::kDataErr, "degradations.occluder.faces: vertex index out of range");
      face[size_t(k)] = uint32_t(i);
    }
    m.faces.push_back(face);
  }
  return m;
}

}  // namespace

render::Intrinsics TargetIntrinsics() {
  render::Intrinsics K;
  K.fx = 572.4114;
  K.fy = 573.57043;
  K.cx = 325.2611;
  K.cy = 242.04899;
  K.width = 640;
  K.height = 480;
  return K;
}

bool IsGeneratedTarget(const nlohmann::json& truth) {
  return truth.is_object() && truth.contains("noise_origin") && !truth.contains("camera");
}

TruthCamera GeneratedTargetCamera(const nlohmann::json& truth,
                                  const std::vector<Eigen::Vector3d>& cloud) {
  Eigen::Vector3d eye, target = Eigen::Vector3d::Zero();
  const nlohmann::json* occluder = nullptr;
  if (truth.contains("degradations") && truth["degradations"].contains("occluder"))
    occluder = &truth["degradations"]["occluder"];
  if (truth.contains("sensor") && truth["sensor"].is_object()) {
    eye = Vec(truth["sensor"].at("origin"), "sensor.origin");
    target = Vec(truth["sensor"].at("look_at"), "sensor.look_at");
  } else if (occluder) {
    eye = Vec(occluder->at("origin"), "degradations.occluder.origin");
    target = Vec(occluder->at("look_at"), "degradations.occluder.look_at");
  } else {
    eye = Vec(truth.at("noise_origin"), "noise_origin");
    for (const auto& p : cloud) target += p;
    if (!cloud.empty()) target /= double(cloud.size());
  }
  if (!((target - eye).norm() > 0))
    Fail(ExitCode::kDataErr, "generated target: the view's origin and target coincide");
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d up = std::abs(forward.y()) > 0.9
                                 ? Eigen::Vector3d(-Eigen::Vector3d::UnitX())
                                 : Eigen::Vector3d::UnitY();

  TruthCamera c;
  const render::Intrinsics K = TargetIntrinsics();
  c.K << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1;
  c.width = K.width;
  c.height = K.height;
  c.world_to_camera = render::LookAt(eye, target, up);
  render::DepthImage d;
  if (occluder && !(*occluder)["faces"].empty()) {
    d = render::RenderDepth(Board(*occluder), c.world_to_camera, K);
  } else {
    d.width = K.width;
    d.height = K.height;
    d.depth.assign(size_t(K.width) * size_t(K.height), 0.0f);
  }
  for (const auto& p : cloud) {
    const Eigen::Vector3d q = c.world_to_camera * p;
    if (!(q.z() > 1e-4)) continue;
    const long col = std::lround(K.fx * q.x() / q.z() + K.cx),
               row = std::lround(K.fy * q.y() / q.z() + K.cy);
    if (col < 0 || row < 0 || col >= K.width || row >= K.height) continue;
    float& px = d.depth[size_t(row) * size_t(K.width) + size_t(col)];
    if (px == 0.0f || float(q.z()) < px) px = float(q.z());
  }
  c.depth_image = std::move(d);
  return c;
}

}  // namespace evorec::eval
