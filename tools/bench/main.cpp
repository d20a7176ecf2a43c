// evorec-bench: prints throughput tables (markdown). `evorec-bench` runs every table;
// `evorec-bench <table> [options]` runs one. Tables live in bench_<name>.cpp.
#include <iostream>

#include "bench.h"
#include "core/error.h"

#ifdef EVOREC_BENCH_DETECT
namespace evorec::bench {
Table MakeDetectTable();  ///< bench_detect.cpp: detect time and peak memory vs models, points, instances
}
#endif

int main(int argc, char** argv) {
  using namespace evorec::bench;
  CLI::App app{"evorec-bench: throughput tables of the evorec kernels"};
  bool quick = false;
  app.add_flag("--quick", quick, "small sizes and short timings (a smoke run)");
  std::vector<Table> tables;
#ifdef EVOREC_BENCH_KERNELS
  tables.push_back(MakeFitnessTable());
  tables.push_back(MakeNearestTable());
#endif
#ifdef EVOREC_BENCH_RESIDENT
  tables.push_back(MakeResidentTable());
  tables.push_back(MakeResidentBatchTable());
#endif
#ifdef EVOREC_BENCH_RECOGNIZE
  tables.push_back(MakeRecognizeTable());
  tables.push_back(MakeRecognizeCpuTable());
#endif
#ifdef EVOREC_BENCH_DETECT
  tables.push_back(MakeDetectTable());
#endif
  std::vector<std::pair<CLI::App*, TableRunner>> runners;
  for (Table& t : tables) {
    CLI::App* sub = app.add_subcommand(t.name, "the " + t.name + " table");
    runners.emplace_back(sub, t.attach(*sub, quick));
  }
  CLI11_PARSE(app, argc, argv);
  try {
    bool any = false;
    for (auto& [sub, run] : runners) any = any || sub->parsed();
    int rc = 0;
    for (auto& [sub, run] : runners) {
      if (!any || sub->parsed()) rc = std::max(rc, run());
    }
    return rc;
  } catch (const evorec::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  }
}
