// The outputs a run will write, checked before any work starts (bad-inputs.md cases 25, 29, 30):
// two outputs naming one file, an output that is an input (a target, a truth, models.json or a
// model file the database reads), a bad extension, a missing or unwritable folder.
#pragma once
#include <string>
#include <vector>

namespace evorec::io {

enum class OutputKind {
  kAny,    ///< any name (JSON, CSV)
  kCloud,  ///< a cloud format by extension (.pcd .ply .xyz .txt .pts .obj)
  kPly,    ///< PLY only
};

struct PlannedOutput {
  std::string option;  ///< "--json", for messages
  std::string path;    ///< "" = not written; "-" = stdout
  OutputKind kind = OutputKind::kAny;
};

/// Throws Error kUsage (64) when two outputs name one file (stdout counts as a file) or an
/// extension does not fit `kind`; kCantCreate (73) when an output resolves to one of `inputs`,
/// is a directory or a dangling symbolic link, or its folder is missing or not writable.
/// Creates nothing (a probe file in each folder is removed at once); FIFOs and devices are not
/// opened, so a reader waiting on a FIFO still gets the whole output later.
void CheckOutputPlan(const std::vector<PlannedOutput>& outputs,
                     const std::vector<std::string>& inputs);

}  // namespace evorec::io
