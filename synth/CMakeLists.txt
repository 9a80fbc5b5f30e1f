# lvst::synth: patch-based synthesis of LVST materials (FLANN search over layer features).
add_library(lvst_synth
  src/candidate_search.cpp
  src/coord_map.cpp
  src/features.cpp
  src/knn_index.cpp
  src/patch_grid.cpp
  src/place_patch.cpp
  src/quality.cpp
  src/seam_cut.cpp
  src/synthesize.cpp)
add_library(lvst::synth ALIAS lvst_synth)
target_include_directories(lvst_synth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# OpenImageIO writes the exemplar-coordinate map (coord_map.cpp).
target_link_libraries(lvst_synth
  PUBLIC lvst::runtime lvst::io
  PRIVATE flann::flann_cpp Eigen3::Eigen TBB::tbb Threads::Threads nlohmann_json::nlohmann_json
          OpenImageIO::OpenImageIO)
lvst_target_defaults(lvst_synth)
