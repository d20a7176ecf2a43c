#include "core/fault.h"

#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>
#include <string>

namespace evorec {
namespace {
struct FaultTable {
  std::map<std::string, long> target;  // site -> n (1-based)
  std::map<std::string, long> count;
  std::mutex mutex;
  FaultTable() {
    const char* spec = std::getenv("EVOREC_FAULT");
    if (!spec) return;
    std::stringstream ss(spec);
    std::string item;
    while (std::getline(ss, item, ',')) {
      auto colon = item.rfind(':');
      if (colon == std::string::npos) continue;
      target[item.substr(0, colon)] = std::atol(item.c_str() + colon + 1);
    }
  }
};
FaultTable& Table() {
  static FaultTable table;
  return table;
}
}  // namespace

bool FaultHit(const char* site) {
  FaultTable& t = Table();
  if (t.target.empty()) return false;
  std::lock_guard<std::mutex> lock(t.mutex);
  auto it = t.target.find(site);
  if (it == t.target.end()) return false;
  return ++t.count[site] == it->second;
}

}  // namespace evorec
