// `evorec-scene clutter`: models resting on the plane z = 0 in stable poses without
// interpenetration (footprints, the convex hulls of their projections on the plane, kept apart),
// seen obliquely from above by one virtual range sensor so objects occlude each other.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/version.h"
#include "geometry/voxel.h"
#include "scene/mesh_builder.h"
#include "scene/random.h"
#include "scene/sampling.h"
#include "scene/scene_common.h"
#include "scene/target.h"

namespace evorec::scene {
namespace {

constexpr uint32_t kPlaneOwner = 0xFFFFFFFFu;

// A resting orientation: R0 turns the model so one of its six axis directions points down.
struct Rest {
  Eigen::Matrix3d R0;
  double com_height;
};

// Orientations whose centroid projects inside the support footprint, keeping those whose
// centroid is lowest (within 25 % of the lowest): the poses a dropped object tends to settle in.
std::vector<Rest> RestingPoses(const Mesh& mesh) {
  const Eigen::Vector3d com = SurfaceCentroid(mesh);
  std::vector<Rest> stable, all;
  const std::pair<Eigen::Vector3d, double> turns[6] = {
      {Eigen::Vector3d::UnitX(), 0.0},      {Eigen::Vector3d::UnitX(), M_PI},
      {Eigen::Vector3d::UnitY(), M_PI / 2}, {Eigen::Vector3d::UnitY(), -M_PI / 2},
      {Eigen::Vector3d::UnitX(), M_PI / 2}, {Eigen::Vector3d::UnitX(), -M_PI / 2}};
  for (const auto& [axis, angle] : turns) {
    Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    R = R.array().round().matrix();  // signed permutations: exact
    double min_z = 1e300;
    for (const Point& v : mesh.vertices) min_z = std::min(min_z, (R * v.cast<double>()).z());
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const Point& v : mesh.vertices) {
      const Eigen::Vector3d p = R * v.cast<double>();
      if (p.z() > min_z + 1e-6) continue;
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
    const Eigen::Vector3d c = R * com;
    const Rest rest{R, c.z() - min_z};
    all.push_back(rest);
    if ((c.head<2>().array() > lo.array()).all() && (c.head<2>().array() < hi.array()).all())
      stable.push_back(rest);
  }
  std::vector<Rest>& pool = stable.empty() ? all : stable;
  double lowest = 1e300;
  for (const Rest& r : pool) lowest = std::min(lowest, r.com_height);
  std::vector<Rest> out;
  for (const Rest& r : pool)
    if (r.com_height <= 1.25 * lowest) out.push_back(r);
  return out;
}

struct Placed {
  Mesh mesh;                // in its own frame
  Pose pose;                // model -> scene
  Eigen::Vector2d centre;   // of the bounding circle
  double radius = 0.0;
  std::vector<Eigen::Vector2d> hull;  // footprint relative to centre, counter-clockwise
  std::string model;
  int kind = 0;             // 0 instance, 1 sphere, 2 cylinder
  double size_a = 0, size_b = 0;
};

// Orients the mesh (rest pose and yaw) and returns the pose with the circle centre at the origin.
Placed Orient(const Mesh& mesh, const Eigen::Matrix3d& R0, double yaw) {
  Placed p;
  p.mesh = mesh;
  p.pose.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R0;
  const Eigen::Vector3d com = p.pose.R * SurfaceCentroid(mesh);
  double min_z = 1e300;
  for (const Point& v : mesh.vertices) {
    const Eigen::Vector3d q = p.pose.R * v.cast<double>();
    min_z = std::min(min_z, q.z());
    p.radius = std::max(p.radius, (q.head<2>() - com.head<2>()).norm());
  }
  p.pose.t = Eigen::Vector3d(-com.x(), -com.y(), -min_z);
  return p;
}

// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> Hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double HullArea(const std::vector<Eigen::Vector2d>& h) {
  double a = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    const auto& p = h[i];
    const auto& q = h[(i + 1) % h.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2;
}

// Separating-axis test: true when some edge normal of either hull shows a gap >= clearance
// (which bounds the true distance from below, so the hulls are at least that far apart).
bool Apart(const std::vector<Eigen::Vector2d>& a, const Eigen::Vector2d& ca,
           const std::vector<Eigen::Vector2d>& b, const Eigen::Vector2d& cb, double clearance) {
  for (int pass = 0; pass < 2; ++pass) {
    const auto& h = pass == 0 ? a : b;
    for (size_t i = 0; i < h.size(); ++i) {
      const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
      if (e.norm() < 1e-12) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();
      double lo_a = 1e300, hi_a = -1e300, lo_b = 1e300, hi_b = -1e300;
      for (const auto& p : a) lo_a = std::min(lo_a, n.dot(p + ca)), hi_a = std::max(hi_a, n.dot(p + ca));
      for (const auto& p : b) lo_b = std::min(lo_b, n.dot(p + cb)), hi_b = std::max(hi_b, n.dot(p + cb));
      if (lo_b - hi_a >= clearance || lo_a - hi_b >= clearance) return true;
    }
  }
  return false;
}

void SetFootprint(Placed& p) {
  std::vector<Eigen::Vector2d> xy;
  for (const Point& v : p.mesh.vertices) xy.push_back((p.pose * v.cast<double>()).head<2>());
  p.hull = Hull(xy);
  p.radius = 0;
  for (const auto& q : p.hull) p.radius = std::max(p.radius, q.norm());
}

}  // namespace

Scene MakeClutter(const std::vector<SceneModel>& models, const ClutterOptions& o) {
  CheckCommon(o.points, o.noise, o.dropout, o.voxel);
  if (o.objects < 1 || o.objects > 200)
    Fail(ExitCode::kUsage, "--objects " + std::to_string(o.objects) + ": expected 1 .. 200");
  if (o.distractors > 200)
    Fail(ExitCode::kUsage, "--distractors " + std::to_string(o.distractors) + ": expected 0 .. 200");
  if (!(o.clearance >= 0.0 && o.clearance < 1.0)) Fail(ExitCode::kUsage, "--clearance: expected metres in [0, 1)");
  if (models.empty()) Fail(ExitCode::kDataErr, "--models: the database holds no model");
  for (const SceneModel& m : models)
    if (m.mesh.faces.empty())
      Fail(ExitCode::kDataErr, "model " + m.name + " has no faces: clutter scenes need mesh models");

  Rng choose_rng(StreamSeed(o.seed, 11)), place_rng(StreamSeed(o.seed, 12)),
      drop_rng(StreamSeed(o.seed, 14)), noise_rng(StreamSeed(o.seed, 15));
  std::vector<std::vector<Rest>> rests;
  for (const SceneModel& m : models) rests.push_back(RestingPoses(m.mesh));

  std::vector<Placed> placed;
  for (size_t i = 0; i < o.objects; ++i) {
    const size_t m = size_t(choose_rng.Index(models.size()));
    const Rest& rest = rests[m][place_rng.Index(rests[m].size())];
    Placed p = Orient(models[m].mesh, rest.R0, place_rng.Uniform(0, 2 * M_PI));
    p.model = models[m].name;
    placed.push_back(std::move(p));
  }
  for (size_t k = 0; k < o.distractors; ++k) {
    Placed p;
    if (place_rng.Uniform() < 0.5) {
      p.kind = 1;
      p.size_a = place_rng.Uniform(0.02, 0.05);
      p.mesh = Ellipsoid({0, 0, p.size_a}, Eigen::Vector3d::Constant(p.size_a), 32);
    } else {
      p.kind = 2;
      p.size_a = place_rng.Uniform(0.015, 0.04);
      p.size_b = place_rng.Uniform(0.04, 0.15);
      p.mesh = Cylinder({0, 0, 0}, {0, 0, p.size_b}, p.size_a, 32);
    }
    placed.push_back(std::move(p));
  }

  // Rejection sampling of positions in a square sized for ~45 % footprint coverage; it grows by
  // 10 % whenever an object finds no free spot in 200 tries. Disjoint bounding circles accept at
  // once; otherwise the footprints must be apart by the clearance.
  double area = 0.0;
  for (Placed& p : placed) {
    SetFootprint(p);
    area += HullArea(p.hull);
  }
  double half = std::max(0.12, std::sqrt(area / 0.45) / 2);
  for (size_t i = 0; i < placed.size(); ++i) {
    Placed& p = placed[i];
    for (int attempt = 0;; ++attempt) {
      if (attempt > 0 && attempt % 200 == 0) half *= 1.1;
      const double span = std::max(0.0, half - p.radius);
      const Eigen::Vector2d c(place_rng.Uniform(-span, span), place_rng.Uniform(-span, span));
      bool free = true;
      for (size_t j = 0; j < i && free; ++j) {
        const Placed& q = placed[j];
        free = (c - q.centre).norm() >= p.radius + q.radius + o.clearance ||
               Apart(p.hull, c, q.hull, q.centre, o.clearance);
      }
      if (!free) continue;
      p.centre = c;
      p.pose.t += Eigen::Vector3d(c.x(), c.y(), 0);
      break;
    }
  }

  RangeSensor sensor = o.sensor_params;
  const double distance = std::max(0.6, 2.6 * half);
  const double el = o.elevation_deg * M_PI / 180.0;
  sensor.origin = o.sensor_origin ? *o.sensor_origin
                                  : Eigen::Vector3d(0, -distance * std::cos(el), distance * std::sin(el));
  sensor.look_at = Eigen::Vector3d(0, 0, 0.05);
  sensor.up = Eigen::Vector3d::UnitZ();
  SensorImage image(sensor);

  // Surface samples: o.points per instance, other surfaces at the instances' mean density.
  double instance_area = 0.0;
  for (size_t i = 0; i < o.objects; ++i) instance_area += SurfaceArea(placed[i].mesh);
  const double density = double(o.points) * double(o.objects) / instance_area;
  Points points;
  std::vector<uint32_t> owners;
  for (size_t i = 0; i < placed.size(); ++i) {
    const Placed& p = placed[i];
    image.AddTriangles(Transformed(p.mesh, p.pose), p.mesh.faces, uint32_t(i));
    Rng rng(StreamSeed(o.seed, 100 + i));
    const size_t n = i < o.objects ? o.points : size_t(std::llround(density * SurfaceArea(p.mesh)));
    for (const auto& x : SampleSurface(p.mesh, n, rng).points) {
      points.push_back(p.pose * x);
      owners.push_back(uint32_t(i));
    }
  }
  const double plane_half = half + 0.1;
  if (o.plane) {
    Mesh plane;
    for (const auto& [x, y] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
      plane.vertices.push_back(Point(float(x * plane_half), float(y * plane_half), 0.0f));
    plane.faces = {{0, 1, 2}, {0, 2, 3}};
    image.AddTriangles(Transformed(plane, Pose()), plane.faces, kPlaneOwner);
    Rng rng(StreamSeed(o.seed, 99));
    const size_t n = std::min<size_t>(size_t(std::llround(density * 4 * plane_half * plane_half)), 20000000);
    for (const auto& x : SampleSurface(plane, n, rng).points) {
      points.push_back(x);
      owners.push_back(kPlaneOwner);
    }
  }

  const std::vector<Occlusion> occlusion = QueryAll(image, points, owners);
  std::vector<size_t> unoccluded(placed.size(), 0), visible(placed.size(), 0);
  for (size_t i = 0; i < points.size(); ++i)
    if (owners[i] != kPlaneOwner && occlusion[i].in_view && !occlusion[i].by_self) ++unoccluded[owners[i]];
  std::vector<size_t> keep = VisibleIndices(image, points, occlusion, o.range_image);
  keep = Select(keep, DropoutKeep(keep.size(), o.dropout, drop_rng));
  for (size_t i : keep)
    if (owners[i] != kPlaneOwner) ++visible[owners[i]];
  Points kept = Select(points, keep);
  AddNoise(kept, o.noise, o.noise_kind, sensor.origin, noise_rng);
  if (o.voxel > 0) kept = geometry::VoxelDownsample(kept, o.voxel);

  Scene scene;
  for (const auto& p : kept) scene.cloud.points.push_back(p.cast<float>());
  scene.cloud.sensor_origin = sensor.origin;
  auto& j = scene.truth;
  j["cloud"] = o.cloud_name;
  j["generator"] = std::string("evorec-scene ") + kVersion + " clutter";
  j["seed"] = o.seed;
  j["models"] = o.models_ref;
  j["points"] = scene.cloud.size();
  j["sensor"] = SensorJson(sensor);
  nlohmann::ordered_json d;
  d["sampled_points"] = o.points;
  d["range_image"] = o.range_image;
  d["noise"] = o.noise;
  d["noise_kind"] = o.noise_kind == NoiseKind::kUniform ? "uniform" : "gaussian";
  d["occlusion"] = 0.0;
  d["dropout"] = o.dropout;
  d["voxel"] = o.voxel;
  j["degradations"] = d;
  j["plane"] = {{"present", o.plane}, {"z", 0.0}, {"half_size", plane_half}};
  j["visible_fraction_definition"] =
      "points of the instance in the cloud / its sampled surface points; unoccluded_fraction "
      "counts what the sensor would see without the other objects";
  nlohmann::ordered_json objects = nlohmann::ordered_json::array(), distractors = nlohmann::ordered_json::array();
  for (size_t i = 0; i < placed.size(); ++i) {
    const Placed& p = placed[i];
    nlohmann::ordered_json e;
    if (i < o.objects) {
      e["model"] = p.model;
      e["instance"] = i;
      // The mesh's vertices are relative to its origin; the truth maps model file coordinates.
      PutPose(e, Pose{p.pose.R, p.pose.t - p.pose.R * p.mesh.origin});
      e["visible_fraction"] = double(visible[i]) / double(o.points);
      e["unoccluded_fraction"] = double(unoccluded[i]) / double(o.points);
      e["visible_points"] = visible[i];
      e["bounding_circle"] = {{"centre", {p.centre.x(), p.centre.y()}}, {"radius", p.radius}};
      nlohmann::ordered_json hull = nlohmann::ordered_json::array();
      for (const auto& q : p.hull) hull.push_back({q.x() + p.centre.x(), q.y() + p.centre.y()});
      e["footprint"] = hull;
      objects.push_back(e);
    } else {
      e["kind"] = p.kind == 1 ? "sphere" : "cylinder";
      e["centre"] = {p.centre.x(), p.centre.y()};
      e["radius"] = p.size_a;
      if (p.kind == 2) e["height"] = p.size_b;
      e["visible_points"] = visible[i];
      distractors.push_back(e);
    }
  }
  j["distractors"] = distractors;
  j["objects"] = objects;
  return scene;
}

}  // namespace evorec::scene
