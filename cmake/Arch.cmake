# WORKSPAN_ARCH: the instruction set to compile for, passed as -march=. Empty (the default)
# keeps the compiler's portable x86-64 baseline, so a build runs on any x86-64 machine and CI
# checks the same code everyone gets. A controller built on the machine that runs it can ask
# for more, e.g. -DWORKSPAN_ARCH=x86-64-v3 (AVX2 + FMA) or native: Eigen's dense kernels (the
# fit's Cholesky, batch evaluation) then use the wider vectors (bench/README.md, "Spline").
# FMA changes rounding in the last bits, so results are reproducible bit for bit only between
# builds with the same WORKSPAN_ARCH.
set(WORKSPAN_ARCH "" CACHE STRING "-march= value (e.g. x86-64-v3, native); empty: portable")
if(WORKSPAN_ARCH)
  add_compile_options(-march=${WORKSPAN_ARCH})
endif()
