# One place for warnings and machine flags, applied per target (never forcing the build type).
function(ndtslam_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
                                           -Wno-unused-parameter)
endfunction()

# Sanitizer preset: cmake -DNDTSLAM_SANITIZE=ON
option(NDTSLAM_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(NDTSLAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# -march=native must be global: Eigen's alignment and vectorisation must agree in every object.
if(NDTSLAM_NATIVE)
  add_compile_options(-march=native)
endif()
