# The Python module `mobman` (pybind11 from Debian, Debian's /usr/bin/python3):
# the plant, the integrators, model inspection, identification, roadmap
# queries and the navigation study (docs/python.md).
set(Python3_EXECUTABLE /usr/bin/python3)
set(PYTHON_EXECUTABLE /usr/bin/python3)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(mobman_python MODULE module.cc bindings.cc model_py.cc integrators_py.cc
                    control_py.cc planning_py.cc identification_py.cc studies_py.cc)
set_target_properties(mobman_python PROPERTIES OUTPUT_NAME mobman
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mobman_python PRIVATE mobman_studies mobman_warnings)
mobman_precompile(mobman_python <pybind11/pybind11.h> <Simbody.h> <Eigen/Core>)

# Installed as Debian lays out its own modules under a prefix
# (lib/python3/dist-packages); the module finds libmobman_data.so and
# libmobman_cvode.so two levels up, and so the installed data.
set_target_properties(mobman_python PROPERTIES INSTALL_RPATH
                      "${MOBMAN_REFERENCE_LAPACK_DIRS};$ORIGIN/../..")
install(TARGETS mobman_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
