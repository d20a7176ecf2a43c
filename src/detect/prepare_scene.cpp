// Stage "prepare scene": the input filtered, centred, stripped of its support plane, indexed
// and split into connected components; the truncation tau chosen from the models and spacing.
#include <time.h>

#include <algorithm>
#include <cmath>

#include "detect/preprocess.h"
#include "detect/stages.h"
#include "geometry/normals.h"
#include "geometry/voxel.h"

namespace evorec::detect::stages {
namespace {

Eigen::Vector3d MedianPoint(const std::vector<Point>& pts) {
  Eigen::Vector3d m;
  std::vector<float> v(pts.size());
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < pts.size(); ++i) v[i] = pts[i][a];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    m[a] = v[v.size() / 2];
  }
  return m;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Objects = the scene without its support plane; `full_index` maps back to the scene.
void RemoveSupport(const Cloud& local, const DetectOptions& o, DetectResult& res,
                   WorkingScene& ws) {
  std::vector<bool> keep(local.size(), true);
  if (o.scene.remove_plane) {
    PlaneOptions po;
    po.threshold = o.scene.plane_threshold > 0 ? o.scene.plane_threshold
                                               : std::max(0.5 * ws.tau, 1.5 * ws.spacing);
    po.seed = o.seed;
    const std::optional<Plane> plane = FindDominantPlane(local, po);
    if (!plane)
      res.warnings.push_back("--remove-plane: no dominant plane found; the scene is used as is");
    else {
      for (size_t i = 0; i < local.size(); ++i)
        keep[i] = std::abs(plane->Distance(local.points[i].cast<double>())) > po.threshold;
      const double side = plane->Distance(ws.viewpoint) < 0 ? -1.0 : 1.0;
      ws.support_normal = side * plane->normal;
      ws.support_d = side * plane->d;
    }
  }
  for (size_t i = 0; i < local.size(); ++i)
    if (keep[i])
      ws.full_index.push_back(int(i)), ws.objects.points.push_back(local.points[i]);
    else
      ws.support.push_back(local.points[i]);
}

}  // namespace

double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

bool FilterScene(const Cloud& input, const SceneOptions& o, DetectResult& res,
                 Eigen::Vector3d* vp) {
  auto warn = [&](const std::string& w) { res.warnings.push_back(w); };
  Cloud s = input;
  res.sensor_known = o.viewpoint.has_value() || s.sensor_origin.has_value();
  *vp = o.viewpoint ? *o.viewpoint : s.sensor_origin.value_or(Eigen::Vector3d::Zero());
  // On the image grid, before anything removes points from it (flying pixels become NaN).
  if (o.flying_pixel_angle > 0 && res.sensor_known)
    res.dropped_flying =
        DropFlyingPixels(s, o.image_width, o.image_height, *vp, o.flying_pixel_angle);
  if (o.depth_smoothing > 0 && res.sensor_known)
    SmoothDepth(s, o.image_width, o.image_height, *vp, o.depth_smoothing,
                o.depth_smoothing_tolerance);
  res.dropped = DropNonFinite(s);
  res.dropped.nan -= res.dropped_flying;  // counted apart: they were finite in the input
  if (res.dropped.nan + res.dropped.inf)
    warn("dropped " + std::to_string(res.dropped.nan) + " NaN and " +
         std::to_string(res.dropped.inf) + " infinite scene points");
  // Range first, so that a far outlier cannot inflate the voxel grid or the working frame.
  if (!s.empty()) {
    const bool user = o.max_range > 0;
    const double range = user ? o.max_range : 1000.0;
    const size_t n =
        DropBeyondRange(s, user ? *vp : Eigen::Vector3d(s.origin + MedianPoint(s.points)), range);
    res.dropped_range = n;
    if (n)
      warn("dropped " + std::to_string(n) + " points farther than " + std::to_string(range) +
           " m " +
           (user ? "from the viewpoint (--max-range)"
                 : "from the scene's median point (set --max-range)"));
  }
  if (o.crop) CropBox(s, *o.crop);
  if (o.voxel > 0 && !s.empty()) {
    std::string w;
    s = geometry::VoxelDownsample(s, o.voxel, &w);
    if (!w.empty()) warn(w);
  }
  if (o.sor && !s.empty()) StatisticalOutlierRemoval(s);
  res.scene = std::move(s);
  if (res.scene.size() >= 3) return true;
  warn("the scene has no usable points (" + std::to_string(res.scene.size()) +
       " after preprocessing): nothing to detect");
  return false;
}

void PrepareScene(const Eigen::Vector3d& vp, const std::vector<double>& diameters, Run& run,
                  WorkingScene& ws) {
  const DetectOptions& o = run.o;
  DetectResult& res = run.res;
  ws.offset = Centroid(res.scene);  // caller's frame (the scene's origin folded in)
  const Cloud local = Translated(res.scene, ws.offset);
  ws.viewpoint = vp - ws.offset;
  ws.spacing = MedianSpacing(local.points);
  const double median_d = Median(diameters);
  ws.tau = o.tau > 0 ? o.tau : std::max(0.05 * median_d, 2.5 * ws.spacing);
  res.tau = ws.tau;
  const double scene_diag = ComputeBounds(local.points).Extent().norm();
  if (median_d > 2.0 * scene_diag || median_d * 1000.0 < scene_diag)
    res.warnings.push_back("the models' median diameter is " + std::to_string(median_d) +
                           " m but the scene spans " + std::to_string(scene_diag) +
                           " m: are they in the same units?");
  if (res.sensor_known && o.scene.free_space)
    ws.range.emplace(local.points, ws.viewpoint, 1.5, ws.spacing);
  RemoveSupport(local, o, res, ws);
  ws.grid.emplace(ws.objects.points, ws.tau);
  ws.nearest.emplace(ws.objects.points, ws.tau);
  // Generous: a sparse surface split into fragments loses its seeds, while merged objects
  // only get grid seeds.
  ws.cluster_tolerance = std::max(3.0 * ws.spacing, ws.tau);
  ws.labels.assign(ws.objects.size(), -1);
  ws.components = EuclideanClusters(ws.objects.points, ws.cluster_tolerance, 1);
  for (size_t c = 0; c < ws.components.size(); ++c)
    for (int i : ws.components[c]) ws.labels[size_t(i)] = int(c);

  VerifyContext& ctx = ws.ctx;
  ctx.scene = &ws.objects.points;
  ctx.grid = &*ws.grid;
  ctx.range = ws.range ? &*ws.range : nullptr;
  ctx.viewpoint = ws.viewpoint;
  ctx.tau = ws.tau;
  ctx.clutter_radius = o.verify.clutter_radius_tau * ws.tau;
  ctx.clutter_weight = o.verify.clutter_weight;
  ctx.labels = &ws.labels;
  ctx.min_facing = std::cos(o.verify.max_incidence * M_PI / 180.0);
  ctx.unobserved_cos = o.verify.unobserved_incidence < 90
                           ? std::cos(o.verify.unobserved_incidence * M_PI / 180.0)
                           : 0;
  if (o.verify.segment_angle > 0 || o.verify.continuation_angle > 0) {
    Cloud oriented = ws.objects;
    geometry::NormalOptions no;
    no.k = 12;
    no.viewpoint = ws.viewpoint;
    geometry::EstimateNormals(oriented, no);
    ws.normals = std::move(oriented.normals);
    if (o.verify.segment_angle > 0) {
      ws.segments = SmoothSegments(ws.objects.points, ws.normals, ws.cluster_tolerance,
                                   o.verify.segment_angle);
      ctx.segments = &ws.segments;
    }
    if (o.verify.continuation_angle > 0) {
      ctx.normals = &ws.normals;
      if (!ws.support.empty()) {
        ws.support_grid.emplace(ws.support, ws.tau);
        ctx.support = &*ws.support_grid;
        ctx.support_points = &ws.support;
        ctx.support_normal = ws.support_normal;
        ctx.support_d = ws.support_d;
      }
      ctx.continuation_cos = std::cos(o.verify.continuation_angle * M_PI / 180.0);
      ctx.continuation_tol = o.verify.continuation_tol_tau * ws.tau;
      ctx.continuation_radius = o.verify.continuation_radius_tau * ws.tau;
      ctx.continuation_step = ws.tau;
      ctx.continuation_step_tol = o.verify.continuation_step_tol_tau * ws.tau;
      ctx.veil_cos = std::cos(o.verify.veil_incidence * M_PI / 180.0);
    }
  }
  ws.quick_ctx = ctx;
  ws.quick_ctx.clutter_radius = 0;
  // The search uses a wider truncation than verification: wider basins let the swarms find
  // a rotation from afar; ICP and verification then work at tau.
  ws.search_tau = o.propose.search_tau_factor * ws.tau;
  ws.search.tau = float(ws.search_tau);
  ws.search.visibility = true;
  for (int a = 0; a < 3; ++a) ws.search.viewpoint[a] = float(ws.viewpoint[a]);
}

}  // namespace evorec::detect::stages
