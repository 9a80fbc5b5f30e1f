# lvst::io: the `.lvst` material folder through OpenImageIO, progress reporting and a oneTBB
# thread pool (with the runtime's ParallelFor hook over it).
add_library(lvst_io
  src/image_file.cpp
  src/material_folder.cpp
  src/output_policy.cpp
  src/packed_file.cpp
  src/parallel.cpp
  src/progress.cpp
  src/temporary_names.cpp
  src/text_file.cpp
  src/text_format.cpp)
add_library(lvst::io ALIAS lvst_io)
set_target_properties(lvst_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
target_include_directories(lvst_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lvst_io
  PUBLIC lvst::runtime
  PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_io)
lvst_install_component(io lvst_io ${CMAKE_CURRENT_SOURCE_DIR}/include)
