include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
get_property(_formsim_modules GLOBAL PROPERTY FORMSIM_MODULES)
install(TARGETS ${_formsim_modules} formsim_options EXPORT formsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS formsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(_m IN LISTS _formsim_modules)
  get_target_property(_dir ${_m} SOURCE_DIR)
  install(DIRECTORY ${_dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/formsim/models)
install(EXPORT formsimTargets NAMESPACE formsim:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/formsim)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/formsimConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/formsimConfig.cmake
"include(CMakeFindDependencyMacro)
find_dependency(Eigen3)
find_dependency(spdlog)
include(\${CMAKE_CURRENT_LIST_DIR}/formsimTargets.cmake)
")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/formsimConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/formsimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/formsim)
