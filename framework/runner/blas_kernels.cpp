// Why: OpenBLAS picks its GEMM kernels by CPU model, and kernels of different models sum in
// different orders, so one training run gives different floats on different machines, and a
// learner trained on them can end up anywhere (measured 2026-12-22, configs/dagger.yaml seed 0 on
// an Intel AVX-512 machine, where OpenBLAS chose its SkylakeX kernels: BC 438.85 instead of the
// published 34.47; with OPENBLAS_CORETYPE=Haswell 34.47 to the last digit, the BC loop as fast).
// The published results were computed with the Haswell kernels (AVX2 + FMA), which every
// x86-64 CPU of the last decade runs. oneDNN's convolutions and libtorch's own kernels gave the
// same bits on both machines.
#include "blas_kernels.h"

#include <unistd.h>

#include <cstdlib>

namespace il {

void pin_blas_kernels(char** argv) {
#if defined(__x86_64__)
  if (std::getenv("OPENBLAS_CORETYPE") != nullptr) return;
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return;
  if (::setenv("OPENBLAS_CORETYPE", "Haswell", 0) != 0) return;
  ::execv("/proc/self/exe", argv);
  // Only on failure (no /proc): go on with the kernels OpenBLAS chose; run.json records the variable.
  ::unsetenv("OPENBLAS_CORETYPE");
#else
  (void)argv;
#endif
}

}  // namespace il
