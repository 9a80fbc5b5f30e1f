# lvst::fit: the LVST fitter (the paper's Section 4), the height estimate, evaluation and the
# baselines it is measured against. Reads data sets through lvst::btf only.
add_library(lvst_fit
  src/attenuation_solve.cpp
  src/baselines.cpp
  src/brdf_solve.cpp
  src/diffuse_radiance.cpp
  src/empty_layers.cpp
  src/evaluation.cpp
  src/fit_schedule.cpp
  src/fitter.cpp
  src/layer_layout.cpp
  src/rarely_seen_texels.cpp
  src/view_constants.cpp
  src/joint_refine.cpp
  src/layer_plan.cpp
  src/model_choice.cpp
  src/ray_gradient.cpp
  src/texel_fill.cpp
  src/height_estimate.cpp
  src/height_estimate_consensus.cpp
  src/height_estimate_ncc.cpp
  src/height_estimate_pairs.cpp
  src/outlier_screen.cpp)
add_library(lvst::fit ALIAS lvst_fit)
target_include_directories(lvst_fit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(lvst_fit
  PUBLIC lvst::btf lvst::runtime lvst::io
  PRIVATE flann::flann_cpp ${OpenCV_LIBS} nlohmann_json::nlohmann_json Eigen3::Eigen TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_fit)
