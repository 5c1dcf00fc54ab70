# One place for warnings and machine flags, applied per target (never forcing the build type).
option(NDTSLAM_NATIVE "Compile our code with -march=native (the benchmarks use it)" OFF)

# ndtslam_target_options(target [NO_NATIVE]): NO_NATIVE for objects that share PCL's types
# (PCL is built for the generic x86-64 baseline; see below).
function(ndtslam_target_options target)
  cmake_parse_arguments(ARG "NO_NATIVE" "" "" ${ARGN})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter
                                           $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
  if(NDTSLAM_NATIVE AND NOT ARG_NO_NATIVE)
    # GCC 12 reports false maybe-uninitialized / array-bounds warnings inside Eigen's AVX-512
    # kernels; they are not in our code.
    target_compile_options(${target} PRIVATE -march=native -Wno-maybe-uninitialized
                                             -Wno-array-bounds)
  endif()
endfunction()

# Eigen's alignment is pinned to 16 bytes (the value of the distribution's PCL build) whenever
# native code is generated: with AVX Eigen would align to 32 and objects built with and without
# -march=native would disagree on the layout of Eigen members. Only over-alignment is given up.
if(NDTSLAM_NATIVE)
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
endif()

# Sanitizer preset: cmake -DNDTSLAM_SANITIZE=ON
option(NDTSLAM_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(NDTSLAM_SANITIZE)
  # -g1: line numbers in the reports at a fraction of -g's compile time.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen switches to its own aligned allocator (an offset stored before each
  # block), while Debian's PCL, built without ASan, uses malloc: Eigen objects that cross the
  # boundary (PCL's NDT voxel leaves in test_ndt_vs_pcl) were freed the wrong way (ASan:
  # heap-buffer-overflow in handmade_aligned_free). malloc is 16-byte aligned under ASan too.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
