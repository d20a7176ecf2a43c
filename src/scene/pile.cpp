// Piles: every body (a model's mesh or a distractor) gets the convex hull of its support points
// for the dynamics, starts under a random orientation above a small disc, one above the other,
// and falls onto the plane z = 0 and the bodies below it until all are at rest (Bullet). The
// table is the rectangle under the pile plus a margin; the sensor looks at it from a random
// azimuth and elevation and ray casts the triangle meshes themselves.
#include "scene/pile.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "scene/mesh_builder.h"
#include "scene/physics.h"
#include "scene/pile_truth.h"
#include "scene/raycast.h"
#include "scene/sampling.h"
#include "scene/scanner.h"
#include "scene/scene_common.h"

namespace evorec::scene {
namespace {

constexpr double kTableMargin = 0.02;     // m of table around the pile
constexpr size_t kSurfaceSamples = 4000;  // per body, for the visible fractions

PileItem MakeItem(Mesh mesh) {
  PileItem it;
  it.mesh = std::move(mesh);
  std::vector<Eigen::Vector3d> v;
  v.reserve(it.mesh.vertices.size());
  for (const Point& p : it.mesh.vertices) v.push_back(p.cast<double>());
  ConvexHull hull = SupportHull(v);
  if (hull.faces.empty())
    Fail(ExitCode::kDataErr, "a pile body is flat: its convex hull has no volume");
  it.centroid = hull.centroid;
  for (auto& p : hull.vertices) p -= it.centroid;
  for (const auto& p : v) it.radius = std::max(it.radius, (p - it.centroid).norm());
  it.hull = std::move(hull);
  return it;
}

PileItem MakeDistractor(Rng& rng) {
  const int kind = int(rng.Index(4));
  nlohmann::ordered_json shape;
  Mesh mesh;
  if (kind == 0) {
    const Eigen::Vector3d e(rng.Uniform(0.03, 0.12), rng.Uniform(0.03, 0.12),
                            rng.Uniform(0.02, 0.10));
    mesh = Box(e, Eigen::Vector3d::Zero());
    shape = {{"kind", "box"}, {"extent", {e.x(), e.y(), e.z()}}};
  } else if (kind == 1) {
    const double r = rng.Uniform(0.015, 0.045), h = rng.Uniform(0.03, 0.15);
    mesh = Cylinder({0, 0, -h / 2}, {0, 0, h / 2}, r, 32);
    shape = {{"kind", "cylinder"}, {"radius", r}, {"height", h}};
  } else if (kind == 2) {
    const double r = rng.Uniform(0.02, 0.05);
    mesh = Ellipsoid(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(r), 32);
    shape = {{"kind", "sphere"}, {"radius", r}};
  } else {
    // A random convex blob: the hull of 24 points on an ellipsoid with random radii.
    const Eigen::Vector3d radii(rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06),
                                rng.Uniform(0.02, 0.06));
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 24; ++i) {
      Eigen::Vector3d d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
      pts.push_back(radii.cwiseProduct(d.normalized()));
    }
    const ConvexHull h = ComputeHull(pts);
    for (const auto& p : h.vertices) mesh.vertices.push_back(p.cast<float>());
    mesh.faces = h.faces;
    shape = {{"kind", "blob"},
             {"radii", {radii.x(), radii.y(), radii.z()}},
             {"vertices", h.vertices.size()}};
  }
  PileItem it = MakeItem(std::move(mesh));
  it.shape = shape;
  return it;
}

// Distinct models while there are enough, then repeats.
std::vector<size_t> ChooseModels(size_t database, size_t n, Rng& rng) {
  std::vector<size_t> out;
  while (out.size() < n) {
    std::vector<size_t> deck(database);
    for (size_t i = 0; i < database; ++i) deck[i] = i;
    for (size_t i = database; i > 1; --i) std::swap(deck[i - 1], deck[rng.Index(i)]);
    for (size_t i = 0; i < database && out.size() < n; ++i) out.push_back(deck[i]);
  }
  return out;
}

// Random orientations over a disc, stacked in random order, then settled.
SettleResult DropAndSettle(std::vector<PileItem>& items, Rng& rng) {
  std::vector<size_t> order(items.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.Index(i)]);
  // A bin about as large as the bodies' footprints together, so that they land on each other.
  double sum_r2 = 0.0, r_max = 0.0;
  for (const PileItem& it : items)
    sum_r2 += it.radius * it.radius, r_max = std::max(r_max, it.radius);
  SettleOptions settle;
  settle.bin_half = std::max(1.1 * r_max, 0.45 * std::sqrt(sum_r2));
  const double disc = settle.bin_half - r_max;
  std::vector<Body> bodies(items.size());
  double z = 0.005;
  for (size_t k : order) {
    const double a = rng.Uniform(0, 2 * M_PI), r = disc * std::sqrt(rng.Uniform());
    bodies[k].hull = items[k].hull;
    bodies[k].pose.R = rng.Rotation();
    bodies[k].pose.t = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z + items[k].radius);
    z += 2 * items[k].radius + 0.01;
  }
  SettleResult s = Settle(bodies, settle);
  for (size_t i = 0; i < items.size(); ++i)
    items[i].pose = Pose{s.poses[i].R, s.poses[i].t - s.poses[i].R * items[i].centroid};
  return s;
}

Table MakeTable(const std::vector<PileItem>& items) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const PileItem& it : items)
    for (const Point& v : it.mesh.vertices) {
      const Eigen::Vector3d p = it.pose * v.cast<double>();
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
  Table t;
  t.centre = Eigen::Vector2d((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2);
  t.half =
      Eigen::Vector2d((hi.x() - lo.x()) / 2 + kTableMargin, (hi.y() - lo.y()) / 2 + kTableMargin);
  t.top = hi.z();
  for (int i = 0; i < 4; ++i) {
    const double sx = (i == 1 || i == 2) ? 1 : -1, sy = i >= 2 ? 1 : -1;
    t.mesh_vertices.push_back(
        Eigen::Vector3d(t.centre.x() + sx * t.half.x(), t.centre.y() + sy * t.half.y(), 0));
  }
  t.faces = {{0, 1, 2}, {0, 2, 3}};
  return t;
}

// The box the sensor must see: the table and everything on it.
std::vector<Eigen::Vector3d> SceneCorners(const Table& t) {
  std::vector<Eigen::Vector3d> c;
  for (const auto& v : t.mesh_vertices)
    c.push_back(v), c.push_back(v + Eigen::Vector3d(0, 0, t.top));
  return c;
}

Viewpoint ChooseView(const Table& t, const PileOptions& o, const DepthCameraParams& cam, Rng& rng) {
  const PileSensor sensor = o.sensor;
  const double az = rng.Uniform(0, 2 * M_PI),
               el = rng.Uniform(o.elevation_min_deg, o.elevation_max_deg) * M_PI / 180;
  double distance = sensor == PileSensor::kLaser ? rng.Uniform(0.6, 0.8) : rng.Uniform(1.0, 1.25);
  Viewpoint v;
  v.look_at = Eigen::Vector3d(t.centre.x(), t.centre.y(), 0.03);
  const Eigen::Vector3d toward(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                               std::sin(el));
  for (int grow = 0; grow < 40; ++grow, distance *= 1.05) {
    v.origin = v.look_at + distance * toward;
    if (sensor == PileSensor::kLaser) break;
    // The camera backs away until the whole table is in its image.
    const SensorFrame f = FrameOf(v);
    bool inside = true;
    for (const auto& c : SceneCorners(t)) {
      const Eigen::Vector3d d = c - v.origin;
      const double z = d.dot(f.forward), x = cam.fx * d.dot(f.right) / z,
                   y = cam.fy * d.dot(f.down) / z;
      inside = inside && z > 0 && std::abs(x) < cam.width / 2.0 - 4 &&
               std::abs(y) < cam.height / 2.0 - 4;
    }
    if (inside) break;
  }
  return v;
}

// Each body's surface samples, seen or not from the sensor with and without the other bodies.
template <typename InView>
std::vector<SurfaceCount> MeasureSurfaces(const std::vector<PileItem>& items,
                                          const RayCaster& caster, const Eigen::Vector3d& origin,
                                          uint64_t seed, InView in_view) {
  std::vector<SurfaceCount> out(items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    Rng rng(StreamSeed(seed, 100 + i));
    for (const Eigen::Vector3d& x : SampleSurface(items[i].mesh, kSurfaceSamples, rng).points) {
      const Eigen::Vector3d p = items[i].pose * x;
      ++out[i].samples;
      if (!in_view(p)) continue;
      const Eigen::Vector3d d = p - origin;
      const double range = d.norm();
      // The sample's own face meets the ray at the sample: stop a micrometre short.
      const double limit = range * (1.0 - 1e-9) - 1e-6;
      if (caster.Blocked(origin, d / range, limit, uint32_t(i))) continue;
      ++out[i].unoccluded;
      out[i].visible += caster.Blocked(origin, d / range, limit) ? 0 : 1;
    }
  }
  return out;
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void CheckOptions(const std::vector<SceneModel>& models, const PileOptions& o) {
  if (o.objects < 1 || o.objects > 30)
    Fail(ExitCode::kUsage, "--objects " + std::to_string(o.objects) + ": expected 1 .. 30");
  if (o.distractors > 30)
    Fail(ExitCode::kUsage, "--distractors " + std::to_string(o.distractors) + ": expected 0 .. 30");
  if (!(o.elevation_min_deg >= 5 && o.elevation_min_deg <= o.elevation_max_deg &&
        o.elevation_max_deg <= 85))
    Fail(ExitCode::kUsage, "--elevation " + Num(o.elevation_min_deg) + " " +
                               Num(o.elevation_max_deg) +
                               ": expected 5 <= MIN <= MAX <= 85 degrees");
  if (models.empty()) Fail(ExitCode::kDataErr, "--models: the database holds no model");
  for (const SceneModel& m : models)
    if (m.mesh.faces.empty())
      Fail(ExitCode::kDataErr, "model " + m.name + " has no faces: piles need mesh models");
}

}  // namespace

Scene MakePile(const std::vector<SceneModel>& models, const PileOptions& o) {
  CheckOptions(models, o);
  Rng choose_rng(StreamSeed(o.seed, 21)), shape_rng(StreamSeed(o.seed, 22)),
      drop_rng(StreamSeed(o.seed, 23)), view_rng(StreamSeed(o.seed, 24)),
      sensor_rng(StreamSeed(o.seed, 25));
  std::vector<PileItem> items;
  for (size_t m : ChooseModels(models.size(), o.objects, choose_rng)) {
    PileItem it = MakeItem(models[m].mesh);
    it.model = &models[m];
    items.push_back(std::move(it));
  }
  for (size_t k = 0; k < o.distractors; ++k) items.push_back(MakeDistractor(shape_rng));
  const SettleResult settled = DropAndSettle(items, drop_rng);
  const Table table = MakeTable(items);

  RayCaster caster;
  for (size_t i = 0; i < items.size(); ++i)
    caster.Add(Transformed(items[i].mesh, items[i].pose), items[i].mesh.faces, uint32_t(i));
  caster.Add(table.mesh_vertices, table.faces, uint32_t(items.size()));
  caster.Build();
  const DepthCameraParams camera;
  const Viewpoint view = ChooseView(table, o, camera, view_rng);
  Scan scan;
  std::vector<SurfaceCount> surfaces;
  if (o.sensor == PileSensor::kLaser) {
    LaserParams laser;
    FitLaserFov(view, SceneCorners(table), &laser);
    scan = ScanLaser(caster, view, laser, sensor_rng);
    surfaces = MeasureSurfaces(items, caster, view.origin, o.seed,
                               [&](const Eigen::Vector3d& p) { return LaserSees(view, laser, p); });
  } else {
    scan = ScanDepthCamera(caster, view, camera, sensor_rng);
    surfaces = MeasureSurfaces(items, caster, view.origin, o.seed, [&](const Eigen::Vector3d& p) {
      return CameraSees(view, camera, p);
    });
  }
  Scene scene;
  scene.truth = PileTruth(items, table, settled, scan, surfaces, o);
  scene.cloud = std::move(scan.cloud);
  scene.width = scan.width;
  scene.height = scan.height;
  return scene;
}

}  // namespace evorec::scene
