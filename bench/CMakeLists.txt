# Each bench/*.cpp is one benchmark program (lvst_bench_<name>); they print ratios against a
# baseline measured in the same run.
foreach(src bench_fit.cpp bench_gen.cpp bench_load.cpp bench_render.cpp bench_speed_error.cpp
            bench_synth.cpp bench_ubo2014.cpp bench_refine.cpp)
  get_filename_component(name ${src} NAME_WE)
  add_executable(lvst_${name} ${src})
  target_link_libraries(lvst_${name} PRIVATE lvst::runtime lvst::io lvst::btf lvst::groundtruth lvst::fit OpenImageIO::OpenImageIO
                                             ${OpenCV_LIBS} TBB::tbb)
  target_link_libraries(lvst_${name} PRIVATE lvst::synth flann::flann_cpp nlohmann_json::nlohmann_json)
  if(TARGET lvst::gl_tools)
    target_link_libraries(lvst_${name} PRIVATE lvst::runtime_gl lvst::gl_renderer lvst::gl_tools)
  endif()
  target_compile_definitions(lvst_${name} PRIVATE LVST_EXE="$<TARGET_FILE:lvst>"
                                                    LVST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  lvst_target_defaults(lvst_${name})
endforeach()
# The glTF asset per compression: bytes, export and load times, draw error (needs the GL part).
if(TARGET lvst::asset AND TARGET lvst::gl_tools)
  add_executable(lvst_bench_gltf bench_gltf.cpp)
  target_link_libraries(lvst_bench_gltf PRIVATE lvst::asset lvst::io lvst::runtime lvst::runtime_gl
                                                lvst::gl_renderer lvst::gl_tools)
  lvst_target_defaults(lvst_bench_gltf)
endif()
