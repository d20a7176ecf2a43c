// Stage "prepare models": every model centred on its centroid, with normals, sampled for the
// search (uploaded to the fitness backend once) and for verification, and its principal axes;
// the models on `threads` threads (each on its own, so the slots do not depend on the count).
#include <algorithm>

#include "core/parallel.h"
#include "detect/preprocess.h"
#include "detect/stages.h"
#include "geometry/normals.h"
#include "geometry/principal_axes.h"

namespace evorec::detect::stages {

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
  });
  for (Slot& slot : slots) slot.reference = backend.AddReference(slot.search);
  return slots;
}

}  // namespace evorec::detect::stages
