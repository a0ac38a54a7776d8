# Compiler flags shared by every target of the project (host and cross builds).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths relative to the source tree, and the build folder left out of the hash (ccache hashes
  # it into every -g compile by default), so that every clone of the repository shares the
  # cache: a fresh clone's CI then compiles only what changed. The price: debug information of a
  # cached object names the folder of the build that compiled it first.
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CMAKE_COMMAND}" -E env "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}"
      CCACHE_NOHASHDIR=1 "${CCACHE_PROGRAM}")
endif()

add_library(teleloco_flags INTERFACE)
target_compile_options(teleloco_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
# No fused multiply-add unless the source says so: g++ contracts a*b+c into one FMA by default in
# C++ where the target has it (aarch64 does, x86-64's baseline does not), and the robot's arm64
# computer would round our scalar code differently from the host's tests. Eigen's NEON products
# fuse by their own intrinsics regardless, unless told otherwise (below).
target_compile_options(teleloco_flags INTERFACE -ffp-contract=off)
option(TELELOCO_ARM64_FUSED_MULTIPLY_ADD
       "arm64: let Eigen's NEON packets fuse multiply-adds (faster; rounds unlike the x86-64 build)" OFF)
if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64" AND NOT TELELOCO_ARM64_FUSED_MULTIPLY_ADD)
  # Eigen's NEON packet multiply-add is vfmaq wherever the target has FMA (every arm64); without
  # the feature macro it is a multiply and an add, rounded as on x86-64 (tests/cross/
  # same_numbers.sh: the same numbers to the bit).
  target_compile_options(teleloco_flags INTERFACE -U__ARM_FEATURE_FMA)
endif()
if(TELELOCO_WERROR)
  target_compile_options(teleloco_flags INTERFACE -Werror)
endif()
if(TELELOCO_WERROR AND CMAKE_CROSSCOMPILING)
  # g++ 12 for aarch64 at -O2 reports a null dereference inside libstdc++'s std::string, inlined
  # from CLI11's split() (a false positive the amd64 build at -O3 does not see): a warning there,
  # not an error.
  target_compile_options(teleloco_flags INTERFACE -Wno-error=null-dereference)
endif()
if(TELELOCO_SANITIZE)
  target_compile_options(teleloco_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(teleloco_flags INTERFACE -fsanitize=address,undefined)
endif()
if(TELELOCO_FUZZ)
  # Every object instrumented for libFuzzer's coverage; the harnesses link -fsanitize=fuzzer.
  target_compile_options(teleloco_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(teleloco_flags INTERFACE -fsanitize=address,undefined)
endif()
if(TELELOCO_SANITIZE_THREAD)
  target_compile_options(teleloco_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(teleloco_flags INTERFACE -fsanitize=thread)
endif()
# Eigen checks at run time that nothing allocates while a test forbids it (tests/support/
# alloc_guard.h). Defined for every translation unit so all agree on Eigen's inline functions.
target_compile_definitions(teleloco_flags INTERFACE EIGEN_RUNTIME_NO_MALLOC)
# Every matrix product is evaluated coefficient by coefficient, never by Eigen's blocked GEMM
# kernel: no matrix of the controller has a dimension above 29 (the HQP's stacked rows), so a
# product's rows + columns + depth stays below 128, where Eigen's default switches at 20 —
# already at the model's 7 × 7 · 7 × 7. The GEMM kernel packs its operands (overhead at these
# sizes) and on NEON fuses multiply-adds by its own intrinsics, so the same product would round
# differently on the robot's arm64 computer and in the host's tests.
target_compile_definitions(teleloco_flags INTERFACE EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=128)
