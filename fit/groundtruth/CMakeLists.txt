# lvst::groundtruth: ray-traced ground-truth BTFs of true 3-D materials (`lvst gen`).
add_library(lvst_groundtruth
  src/groundtruth_dataset.cpp
  src/groundtruth_presets.cpp
  src/groundtruth_trace.cpp)
add_library(lvst::groundtruth ALIAS lvst_groundtruth)
target_include_directories(lvst_groundtruth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(lvst_groundtruth
  PUBLIC lvst::btf lvst::runtime lvst::io
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_groundtruth)
