// optim_math.h in double precision on CUDA (built with -fmad=false so it rounds like the host).
#define EVOREC_PARITY_NAME(x) x##Double
#define EVOREC_PARITY_RUN ParityRunDouble
#include "cuda_parity_kernels.cuh"
