/* Plain-float structs and launch constants shared verbatim by the host (C++), OpenCL C and CUDA.
   No float3 (16 bytes in OpenCL, 12 in CUDA), no vector types: the host static_asserts sizes. */
#ifndef EVOREC_ABI_H
#define EVOREC_ABI_H

#define EVOREC_BLOCK 128                          /* threads per block / work-group (power of 2) */
#define EVOREC_QPT 4                              /* query points per thread (register blocking) */
#define EVOREC_TILE 512                           /* data points per local-memory tile */
#define EVOREC_CHUNK (EVOREC_BLOCK * EVOREC_QPT)  /* query points per block */
#ifndef EVOREC_FIELD_QPT /* overridable (host and CUDA alike) for tuning runs */
#define EVOREC_FIELD_QPT 4 /* points per thread of evorec_field; 4 is what the H100 run measured */
#endif
#define EVOREC_FIELD_CHUNK (EVOREC_BLOCK * EVOREC_FIELD_QPT) /* query points per evorec_field block */
#define EVOREC_PARTIAL 3                          /* floats per (pose, chunk): sum, count, inliers */
#define EVOREC_FAR 3.0e38f                        /* "no neighbour yet" squared distance */

/* One evaluation job (a resolved pose): query points are mapped by (r, t) into the data
   cloud's frame; the data cloud is searched (exact) or its field is sampled (field).
   Offsets count float4 slots (points, normals) or floats (field) in the one static buffer. */
typedef struct evorec_job {
  float r[9];         /* row-major rotation applied to query points (and normals) */
  float t[3];         /* translation applied after r */
  int query_offset;   /* first query point, in float4 slots */
  int query_count;    /* number of query points */
  int normal_offset;  /* first query normal, in float4 slots; -1 when absent */
  int data_offset;    /* first data point, in float4 slots */
  int data_count;     /* number of data points */
  int field_offset;   /* first field sample, in floats; -1 when no field */
  int dims[3];        /* field samples along x, y, z (each >= 2) */
  float origin[3];    /* position of sample (0, 0, 0) in the data frame */
  float voxel;        /* sample spacing */
  float inv_voxel;    /* 1 / voxel */
  int texture;        /* CUDA: the field's 3-D texture in the launch's table; -1: buffer lookups */
  float texture_scale; /* CUDA: texel -> squared distance (1, or voxel^2 for half fields) */
  int pad[4];
} evorec_job;

/* One run of the batched grid ICP (icp.cl): a start pose of one reference, the reference's
   points (float4 slots of the ICP's points buffer) and its closest-point grid (cells of the
   grid buffer: the index of a reference point, -1 for none; geometry::ClosestPointGrid's). */
typedef struct evorec_icp_run {
  float r[9];         /* start pose, model -> target: row-major rotation */
  float t[3];
  int ref_offset;     /* first reference point, in float4 slots of the points buffer */
  int ref_count;
  int grid_offset;    /* first cell of the reference's grid */
  int dims[3];        /* cells along x, y, z */
  float origin[3];    /* corner of cell (0, 0, 0), model frame */
  float inv_cell;     /* 1 / cell size */
  int pad[2];
} evorec_icp_run;

/* What a run ends with: the pose, its fitness over the grid pairs (mean squared pair distance;
   EVOREC_FAR when no pair), the steps kept and the pairs behind the fitness. */
typedef struct evorec_icp_out {
  float r[9];
  float t[3];
  float fitness;
  int iterations;
  int pairs;
  int pad;
} evorec_icp_out;

#endif
