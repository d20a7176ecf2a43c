// BOP CSV rows and text; formatting is fixed (printf) so exports are byte-stable.
#include "eval/bop.h"

#include <cstdio>

#include "core/error.h"

namespace evorec::eval {

std::map<std::string, int> BopObjectIds(const std::vector<std::string>& names) {
  std::map<std::string, int> ids;
  for (const std::string& n : names) ids.emplace(n, int(ids.size()) + 1);
  return ids;
}

std::vector<BopRow> BopRows(const Result& result, int scene_id, int im_id,
                            const std::map<std::string, int>& obj_ids) {
  std::vector<BopRow> rows;
  for (const Detection& d : result.detections) {
    const auto it = obj_ids.find(d.model);
    if (it == obj_ids.end())
      Fail(ExitCode::kDataErr, result.path + ": model \"" + d.model + "\" has no BOP object id");
    rows.push_back({scene_id, im_id, it->second, d.score, d.pose,
                    result.total_ms ? *result.total_ms / 1000.0 : -1.0});
  }
  return rows;
}

std::string BopCsv(const std::vector<BopRow>& rows) {
  std::string out = "scene_id,im_id,obj_id,score,R,t,time\n";
  char buf[64];
  for (const BopRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%d,%d,%d,%.6g,", r.scene_id, r.im_id, r.obj_id, r.score);
    out += buf;
    for (int i = 0; i < 9; ++i) {
      std::snprintf(buf, sizeof buf, i ? " %.9g" : "%.9g", r.pose.R(i / 3, i % 3));
      out += buf;
    }
    out += ",";
    for (int i = 0; i < 3; ++i) {
      std::snprintf(buf, sizeof buf, i ? " %.6f" : "%.6f", r.pose.t[i] * 1000.0);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.6g\n", r.time_s);
    out += buf;
  }
  return out;
}

}  // namespace evorec::eval
