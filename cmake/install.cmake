# `cmake --install`: the headers, the libraries, the program, the shipped
# data (robots, rules, scenarios, configurations, models, sweeps, plot
# scripts) and a CMake package: find_package(mobman CONFIG) gives the
# namespaced targets mobman::model, mobman::integrators, mobman::control,
# mobman::planning, mobman::identification and mobman::studies, and
# mobman_DATA_DIR. The tree is relocatable: the program and the libraries
# find the data relative to libmobman_data.so, the package relative to its
# own file (docs/library.md).
include(CMakePackageConfigHelpers)

install(TARGETS mobman_simbody mobman_urdfdom mobman_data mobman_model mobman_cvode
                mobman_integrators mobman_control mobman_planning mobman_identification
                mobman_studies
        EXPORT mobmanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS mobman RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(lib model integrators control planning identification)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${lib}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/studies/src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mobman/studies
        FILES_MATCHING PATTERN "*.h")

install(DIRECTORY ${PROJECT_SOURCE_DIR}/studies/robots ${PROJECT_SOURCE_DIR}/studies/rules
                  ${PROJECT_SOURCE_DIR}/studies/scenarios ${PROJECT_SOURCE_DIR}/studies/configs
                  ${PROJECT_SOURCE_DIR}/studies/models ${PROJECT_SOURCE_DIR}/studies/sweeps
                  ${PROJECT_SOURCE_DIR}/studies/scripts
        DESTINATION ${MOBMAN_INSTALL_DATADIR}
        PATTERN "__pycache__" EXCLUDE)

install(EXPORT mobmanTargets NAMESPACE mobman:: DESTINATION ${MOBMAN_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mobmanConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mobmanConfig.cmake
  INSTALL_DESTINATION ${MOBMAN_INSTALL_CMAKEDIR}
  PATH_VARS MOBMAN_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mobmanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mobmanConfig.cmake ${PROJECT_BINARY_DIR}/mobmanConfigVersion.cmake
        DESTINATION ${MOBMAN_INSTALL_CMAKEDIR})
