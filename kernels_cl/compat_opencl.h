/* OpenCL C prelude: maps the portable kernel macros onto OpenCL built-ins, and the hooks of
   chunk.h onto buffer reads (OpenCL has no texture path here). */
#ifndef EVOREC_COMPAT_H
#define EVOREC_COMPAT_H
#define EVOREC_KERNEL __kernel
/* a kernel launched with exactly EVOREC_BLOCK work-items per group; the return type is inside */
#define EVOREC_BLOCK_KERNEL __kernel __attribute__((reqd_work_group_size(EVOREC_BLOCK, 1, 1))) void
#define EVOREC_GLOBAL __global
#define EVOREC_LOCAL __local
#define EVOREC_FUNC static inline
#define EVOREC_BARRIER() barrier(CLK_LOCAL_MEM_FENCE)
#define EVOREC_LOCAL_ID() ((int)get_local_id(0))
#define EVOREC_GROUP_X() ((int)get_group_id(0))
#define EVOREC_GROUP_Y() ((int)get_group_id(1))
#define EVOREC_GLOBAL_ID() ((int)get_global_id(0))
#define EVOREC_LOCAL_PTR __local
#define EVOREC_DEVICE_FENCE() mem_fence(CLK_GLOBAL_MEM_FENCE)
#define EVOREC_ATOMIC_INC(p) atomic_inc((volatile __global int*)(p))
/* chunk.h hooks: the point in float4 slot `slot`; the field sample of job at (x, y, z). The
   texture table is never read (the host passes a null buffer). */
#define EVOREC_LOAD_POINT(buf, slot, px, py, pz) \
  do {                                           \
    const int b_ = 4 * (slot);                   \
    *(px) = (buf)[b_];                           \
    *(py) = (buf)[b_ + 1];                       \
    *(pz) = (buf)[b_ + 2];                       \
  } while (0)
#define EVOREC_TEX_TABLE __global const int*
#define EVOREC_FIELD_LOOKUP(buf, texs, job, x, y, z)                                            \
  evorec_field_sample((buf) + (job)->field_offset, (job)->dims[0], (job)->dims[1], (job)->dims[2], \
                      (job)->origin[0], (job)->origin[1], (job)->origin[2], (job)->voxel,         \
                      (job)->inv_voxel, x, y, z)
#endif
