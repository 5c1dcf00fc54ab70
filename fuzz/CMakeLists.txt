# libFuzzer targets, one per reader. Two builds use them:
#  - NDTSLAM_FUZZ=ON with clang: real fuzzers (-fsanitize=fuzzer,address,undefined), run by
#    scripts/fuzz;
#  - the normal build: each target linked with replay_main.cpp, and ctest replays the seed
#    corpus and every crash found so far (fuzz/regressions/TARGET/).
set(_fuzz_targets pointcloud trajectory config buildings pointcloud2)
if(RosbagStorage_FOUND)
  list(APPEND _fuzz_targets rosbag)
endif()
foreach(t IN LISTS _fuzz_targets)
  set(_name fuzz_${t})
  if(NDTSLAM_FUZZ)
    add_executable(${_name} ${_name}.cpp)
    target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  else()
    set(_name replay_${t})
    add_executable(${_name} fuzz_${t}.cpp replay_main.cpp)
    ndtslam_target_options(${_name})
    add_test(NAME Fuzz.Replay.${t}
             COMMAND ${_name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  target_link_libraries(${_name} PRIVATE ndtslam_io ndtslam_core)
endforeach()
if(NDTSLAM_FUZZ)
  set(_cfg fuzz_config)
  set(_bld fuzz_buildings)
else()
  set(_cfg replay_config)
  set(_bld replay_buildings)
endif()
target_link_libraries(${_cfg} PRIVATE ndtslam_pipeline)
target_link_libraries(${_bld} PRIVATE ndtslam_buildings)
