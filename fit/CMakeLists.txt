# lvst::fit: BTF data sets, ground truth generation and the LVST fitter (the offline side).
file(GLOB LVST_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lvst_fit ${LVST_FIT_SOURCES})
add_library(lvst::fit ALIAS lvst_fit)
target_include_directories(lvst_fit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(lvst_fit
  PUBLIC lvst::runtime
  PRIVATE ${OpenCV_LIBS} OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json Eigen3::Eigen
          TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_fit)
