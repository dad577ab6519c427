# cmake --install: the libraries and their headers, the etdmpc program, the data and the figure
# tools, and a CMake package so that another project can
#   find_package(etdmpc REQUIRED)
#   target_link_libraries(app PRIVATE etdmpc::solvers)   # or etdmpc::problems, ::mpc, ::studies
# Layout under the prefix:
#   bin/etdmpc
#   lib/libetdmpc_*.a, lib/cmake/etdmpc/ (the package)
#   include/etdmpc/<folder>/*.hpp and include/etdmpc/common/build_info.hpp
#   share/etdmpc/data/, share/etdmpc/tools/ (the program finds them relative to bin/)
include(CMakePackageConfigHelpers)

set(ETDMPC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/etdmpc)
set(ETDMPC_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/etdmpc)

install(FILES ${PROJECT_BINARY_DIR}/generated/common/build_info.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/etdmpc/common)
install(TARGETS etdmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/tools
        DESTINATION ${ETDMPC_INSTALL_DATADIR} USE_SOURCE_PERMISSIONS
        PATTERN "__pycache__" EXCLUDE)

install(EXPORT etdmpcTargets NAMESPACE etdmpc:: DESTINATION ${ETDMPC_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/etdmpcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/etdmpcConfig.cmake INSTALL_DESTINATION ${ETDMPC_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/etdmpcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/etdmpcConfig.cmake ${PROJECT_BINARY_DIR}/etdmpcConfigVersion.cmake
        DESTINATION ${ETDMPC_INSTALL_CMAKEDIR})
