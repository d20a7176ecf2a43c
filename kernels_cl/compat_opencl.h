/* OpenCL C prelude: maps the portable kernel macros onto OpenCL built-ins. */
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
#endif
