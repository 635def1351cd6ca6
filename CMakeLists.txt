# vicontrol's compiled core (src/core), built by scikit-build-core during `pip install -e .`
# against the Pinocchio headers of the `pin` wheel (its cmeel prefix). -O2, no -march=native
# (see docs/performance.md).
cmake_minimum_required(VERSION 3.18)
project(vicontrol_core LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
string(REPLACE ":" ";" CMEEL_PREFIX "${CMEEL_PREFIX}")  # one entry per site directory
list(APPEND CMAKE_PREFIX_PATH ${CMEEL_PREFIX})
find_package(nanobind CONFIG REQUIRED)
find_package(pinocchio CONFIG REQUIRED)
find_package(coal CONFIG REQUIRED)  # the wheel's collision library: convex meshes (mesh.cpp)
find_package(Boost REQUIRED COMPONENTS serialization)

# one translation unit per job (the bindings, reading the parameters, the loop, the plant, the
# nominal model, the convex mesh through coal), so that the heavy ones compile in parallel
nanobind_add_module(_vicontrol_core NB_STATIC NOMINSIZE src/core/module.cpp src/core/parse.cpp
                    src/core/loop.cpp src/core/plant.cpp src/core/nominal.cpp src/core/mesh.cpp)
# header-only: linking the prebuilt pinocchio_default (its explicit instantiations) cut the
# compile by only 13 % (259 s against 298 s of CPU), not worth its ABI coupling
target_link_libraries(_vicontrol_core PRIVATE pinocchio::pinocchio_headers Boost::serialization
                      coal::coal)
# the wheel's libraries live in the cmeel prefix; find them at run time from site-packages
set_target_properties(_vicontrol_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _vicontrol_core LIBRARY DESTINATION vicontrol)
