# A program of your own on the installed mobman package: configure with
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=<mobman's prefix>
# (scripts/test-install.sh builds and runs it against an installed tree).
cmake_minimum_required(VERSION 3.22)
project(mobman_example LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(mobman CONFIG REQUIRED)

add_executable(voltage_step voltage_step.cc)
# mobman::integrators brings the plant (mobman::model) and CVODE; the
# targets carry Simbody's and SUNDIALS' build requirements.
target_link_libraries(voltage_step PRIVATE mobman::integrators)
