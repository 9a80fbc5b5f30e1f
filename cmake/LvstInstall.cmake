# Installation by component: every installable library has its own export set
# (lvst-<component>-targets.cmake) so that find_package(lvst COMPONENTS ...) loads, and looks
# for the dependencies of, only what the consumer asked for (lvstConfig.cmake.in).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(LVST_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/lvst)
set(LVST_INSTALL_SHADERDIR ${CMAKE_INSTALL_DATADIR}/lvst/shaders)

# lvst_install_component(<component> <target> <public include folder>)
function(lvst_install_component component target include_dir)
  if(NOT LVST_INSTALL)
    return()
  endif()
  install(TARGETS ${target} EXPORT lvst-${component}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${component}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${component}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${include_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT ${component})
  install(EXPORT lvst-${component}-targets NAMESPACE lvst:: DESTINATION ${LVST_INSTALL_CMAKEDIR}
          COMPONENT ${component})
endfunction()

# The package configuration; called once from the top-level CMakeLists.txt.
function(lvst_install_package_config)
  if(NOT LVST_INSTALL)
    return()
  endif()
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lvstConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/lvstConfig.cmake
                                INSTALL_DESTINATION ${LVST_INSTALL_CMAKEDIR}
                                PATH_VARS LVST_INSTALL_SHADERDIR)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/lvstConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/lvstConfig.cmake ${PROJECT_BINARY_DIR}/lvstConfigVersion.cmake
          DESTINATION ${LVST_INSTALL_CMAKEDIR} COMPONENT runtime)
endfunction()
