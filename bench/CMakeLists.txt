# Each bench/*.cpp is one benchmark program (lvst_bench_<name>); they print ratios against a
# baseline measured in the same run.
file(GLOB LVST_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${LVST_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(lvst_${name} ${src})
  target_link_libraries(lvst_${name} PRIVATE lvst::runtime lvst::btf lvst::groundtruth lvst::fit OpenImageIO::OpenImageIO
                                             ${OpenCV_LIBS} TBB::tbb)
  if(TARGET lvst::synth)
    target_link_libraries(lvst_${name} PRIVATE lvst::synth flann::flann_cpp)
  endif()
  if(TARGET lvst::runtime_gl)
    target_link_libraries(lvst_${name} PRIVATE lvst::runtime_gl)
  endif()
  target_compile_definitions(lvst_${name} PRIVATE LVST_EXE="$<TARGET_FILE:lvst>")
  lvst_target_defaults(lvst_${name})
endforeach()
