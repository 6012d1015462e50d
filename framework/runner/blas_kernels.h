// The runner's BLAS kernels: the same on every x86-64 machine with AVX2 and FMA, so that a spec,
// seed and thread count give the same numbers on any of them (docs/reliability.md, "Across machines").
#pragma once

namespace il {

// Call first in main. When OPENBLAS_CORETYPE is unset and the CPU has AVX2 and FMA, sets it to
// Haswell and re-executes the runner with the same arguments (OpenBLAS reads it when it is loaded,
// before main). A value the environment sets, even an empty one, is left alone. Returns only
// when no re-execution was needed or it failed (then the runner goes on with OpenBLAS's choice).
void pin_blas_kernels(char** argv);

}  // namespace il
