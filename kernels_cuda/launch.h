// Host-side launchers of the CUDA build of the portable kernels (kernels_cl/fitness.cl); each
// returns the launch's cudaError_t so the backend can name the failing kernel.
#pragma once
#include <cuda_runtime_api.h>

#include "abi.h"

/// evorec_exact (field = false) or evorec_field over a grid of njobs x chunks blocks; a field
/// job with texture >= 0 looks up texs[texture] (3-D float textures; texs may be null when no
/// job has one).
cudaError_t EvorecLaunchFitness(bool field, int njobs, int chunks, const float* buf,
                                const evorec_job* jobs, const unsigned long long* texs,
                                float* partial, float tau2, int visibility, const float* viewpoint,
                                cudaStream_t stream);
/// evorec_reduce: one thread per job, writes (fitness, inliers) pairs to result.
cudaError_t EvorecLaunchReduce(const float* partial, int chunks, int njobs, float empty_value,
                               float* result, cudaStream_t stream);
/// evorec_field_build: fills buf[field_offset ..] with the field of the data cloud at data_offset.
cudaError_t EvorecLaunchFieldBuild(float* buf, int data_offset, int data_count, int field_offset,
                                   const int* dims, const float* origin, float voxel,
                                   cudaStream_t stream);
/// evorec_grid_icp (kernels_cl/icp.cl): one block per run, results in out[run].
cudaError_t EvorecLaunchGridIcp(int nruns, const float* buf, const int* cells,
                                const evorec_icp_run* runs, const float* target, int n_target,
                                int max_iterations, float min_improvement, int min_pairs,
                                evorec_icp_out* out, cudaStream_t stream);
