# lvst::btf: BTF data sets (UBO2003 layout, btf.json, UBO2014 DFMF .btf), validation, the
# sample store, writers.
add_library(lvst_btf
  src/btf_dataset_decode.cpp
  src/btf_dataset_open.cpp
  src/btf_dataset_store.cpp
  src/btf_dataset_write.cpp
  src/opened_data_set.cpp
  src/sample_source.cpp
  src/ubo2014.cpp)
add_library(lvst::btf ALIAS lvst_btf)
target_include_directories(lvst_btf PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(lvst_btf
  PUBLIC lvst::runtime lvst::io
  PRIVATE ${OpenCV_LIBS} Eigen3::Eigen OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json
          TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_btf)
