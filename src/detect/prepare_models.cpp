// Stage "prepare models": every model centred on its centroid, with normals, sampled for the
// search (uploaded to the fitness backend once) and for verification, and its principal axes;
// the models on `threads` threads (each on its own, so the slots do not depend on the count).
#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "detect/preprocess.h"
#include "detect/stages.h"
#include "geometry/neighbours.h"
#include "geometry/normals.h"
#include "geometry/principal_axes.h"

namespace evorec::detect::stages {

// The axis about which the model most nearly maps onto itself (a mug's or a burner's body):
// over directions spread on a hemisphere, the mean truncated distance of the sample turned by
// 60, 120 and 180 degrees to the model. Turns about it are the ones that explain as many points
// as the true pose but for a handle, and the principal axes of a near-isotropic model (a mug
// with its handle) can lie anywhere.
Eigen::Vector3d NearSymmetryAxis(const Cloud& sample, double diameter) {
  const geometry::KdTree tree(sample.points);
  const double cap = 0.05 * diameter, cap2 = cap * cap;
  const size_t step = std::max<size_t>(1, sample.size() / 300);
  const int directions = 96;
  Eigen::Vector3d best = Eigen::Vector3d::UnitZ();
  double best_cost = 1e300;
  for (int d = 0; d < directions; ++d) {
    // A Fibonacci hemisphere (z >= 0): an axis and its opposite are the same turn axis.
    const double z = 1.0 - (d + 0.5) / directions;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = d * M_PI * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d u(r * std::cos(phi), r * std::sin(phi), z);
    double cost = 0.0;
    for (double angle : {M_PI / 3, 2 * M_PI / 3, M_PI}) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, u).toRotationMatrix();
      for (size_t i = 0; i < sample.size(); i += step) {
        double d2 = cap2;
        tree.Nearest(R * sample.points[i].cast<double>(), &d2, cap);
        cost += std::min(d2, cap2);
      }
    }
    if (cost < best_cost) best_cost = cost, best = u;
  }
  return best;
}

std::vector<double> ModelDiameters(const io::ModelDatabase& db) {
  std::vector<double> diameters;
  for (const io::Model& m : db.models)
    diameters.push_back(m.diameter > 0 ? m.diameter : Diameter(m.cloud.points));
  return diameters;
}

std::vector<Slot> PrepareModels(const io::ModelDatabase& db, const std::vector<double>& diameters,
                                const DetectOptions& o, fitness::Backend& backend) {
  // Each model on its own thread (normals and samples), uploaded in the database's order.
  std::vector<Slot> slots(db.models.size());
  ParallelFor(db.models.size(), o.threads, [&](size_t m) {
    Cloud mc = db.models[m].cloud;
    if (!mc.has_normals()) {
      geometry::NormalOptions no;
      no.k = 12;
      no.viewpoint = mc.sensor_origin;
      no.away_from = Centroid(mc.points);
      geometry::EstimateNormals(mc, no);
    }
    Slot& slot = slots[m];
    slot.model = int(m);
    slot.centroid = db.models[m].centroid;
    const Cloud centred = Translated(mc, slot.centroid);
    slot.search = DownsampleTo(centred, o.models.search_points);
    slot.verify = DownsampleTo(centred, o.models.verify_points);
    if (o.propose.generator) slot.full = centred;
    for (const Point& p : centred.points) slot.radius = std::max(slot.radius, double(p.norm()));
    slot.diameter = diameters[m];
    slot.axes = geometry::PrincipalAxes(slot.verify.points);
    for (int a = 0; a < 3; ++a) slot.turn_axes.push_back(slot.axes.col(a));
    if (o.refine.symmetry_turns) {
      const Eigen::Vector3d u = NearSymmetryAxis(slot.verify, slot.diameter);
      // Within 10 degrees of a principal axis it adds nothing that axis' turns do not try.
      double closest = 0.0;
      for (int a = 0; a < 3; ++a) closest = std::max(closest, std::abs(u.dot(slot.axes.col(a))));
      if (closest < std::cos(10.0 * M_PI / 180)) slot.turn_axes.push_back(u);
    }
  });
  for (Slot& slot : slots) slot.reference = backend.AddReference(slot.search);
  return slots;
}

}  // namespace evorec::detect::stages
