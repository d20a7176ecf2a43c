// Test-only fault injection: EVOREC_FAULT="<site>:<n>[,<site>:<n>...]" makes the n-th call at a
// site fail. Inert (one getenv at first use) unless the variable is set.
#pragma once

namespace evorec {

/// Sites: "device_alloc", "kernel_launch", "opencl_build", "file_write", "host_alloc".
/// Returns true when this call at `site` must fail.
bool FaultHit(const char* site);

}  // namespace evorec
