// BOP challenge CSV export (interface.md): scene_id,im_id,obj_id,score,R,t,time with R row-major
// space-separated, t in millimetres, time in seconds per scan (the same on every row of a scan).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "eval/eval.h"

namespace evorec::eval {

/// One row of a BOP results file.
struct BopRow {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 0.0;
  Pose pose;          ///< metres (converted to mm on output)
  double time_s = -1; ///< -1 when unknown (BOP's convention)
};

/// Object ids 1..n in the order given (database order).
std::map<std::string, int> BopObjectIds(const std::vector<std::string>& names);
/// Rows for every detection of `result`; time from timing_ms.total. Error kDataErr when a
/// detection's model has no id.
std::vector<BopRow> BopRows(const Result& result, int scene_id, int im_id,
                            const std::map<std::string, int>& obj_ids);
/// The CSV text, header included.
std::string BopCsv(const std::vector<BopRow>& rows);

}  // namespace evorec::eval
