cmake_minimum_required(VERSION 3.25)
project(viscodem VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only 2D DEM for viscoelastic granular composites")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(VISCODEM_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(VISCODEM_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(VISCODEM_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(VISCODEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(VISCODEM_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP COMPONENTS CXX)
# The oil-sand study example spreads its cases over MPI ranks where CMake finds MPI (Debian:
# libopenmpi-dev); without it the study runs in one process. The library itself needs no MPI.
option(VISCODEM_MPI "Build oil_sand_cyclic with MPI where it is found" ON)
if(VISCODEM_MPI AND VISCODEM_BUILD_EXAMPLES)
  set(MPI_CXX_SKIP_MPICXX ON) # the C interface only: no C++ bindings library
  find_package(MPI COMPONENTS CXX)
endif()
# io/vtk.hpp compresses its binary DataArrays with zlib.
find_package(ZLIB REQUIRED)

add_library(viscodem INTERFACE)
add_library(viscodem::viscodem ALIAS viscodem)
target_compile_features(viscodem INTERFACE cxx_std_20)
target_link_libraries(viscodem INTERFACE Eigen3::Eigen Boost::headers ZLIB::ZLIB)
if(OpenMP_CXX_FOUND)
  target_link_libraries(viscodem INTERFACE OpenMP::OpenMP_CXX)
endif()
# Component io: the headers that read configs, images and JSON metadata (io/config.hpp and what
# includes it: oilsand/run_config.hpp; io/png.hpp, io/json.hpp, io/micrograph.hpp,
# oilsand/sample.hpp) need toml++, stb and nlohmann-json. find_package(viscodem COMPONENTS io)
# finds them and gives viscodem::io.
find_package(tomlplusplus QUIET)
find_package(nlohmann_json 3 QUIET)
find_path(VISCODEM_STB_INCLUDE_DIR stb/stb_image.h)
add_library(viscodem_io INTERFACE)
add_library(viscodem::io ALIAS viscodem_io)
set_target_properties(viscodem_io PROPERTIES EXPORT_NAME io)
target_link_libraries(viscodem_io INTERFACE viscodem)
if(TARGET tomlplusplus::tomlplusplus)
  target_link_libraries(viscodem_io INTERFACE tomlplusplus::tomlplusplus)
endif()
if(TARGET nlohmann_json::nlohmann_json)
  target_link_libraries(viscodem_io INTERFACE nlohmann_json::nlohmann_json)
endif()
if(VISCODEM_STB_INCLUDE_DIR)
  target_include_directories(viscodem_io SYSTEM INTERFACE $<BUILD_INTERFACE:${VISCODEM_STB_INCLUDE_DIR}>)
endif()
file(GLOB_RECURSE VISCODEM_PUBLIC_HEADERS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/include/viscodem/*.hpp)
# FILE_SET lets CMake check that every public header is installed with its folder layout.
target_sources(viscodem INTERFACE
  FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include FILES ${VISCODEM_PUBLIC_HEADERS})

install(TARGETS viscodem EXPORT viscodemTargets FILE_SET HEADERS)
install(EXPORT viscodemTargets NAMESPACE viscodem::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/viscodem)
install(TARGETS viscodem_io EXPORT viscodemIoTargets)
install(EXPORT viscodemIoTargets NAMESPACE viscodem::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/viscodem)
configure_package_config_file(cmake/viscodemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/viscodemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/viscodem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/viscodemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/viscodemConfig.cmake
              ${PROJECT_BINARY_DIR}/viscodemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/viscodem)

if(VISCODEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Targets of the project itself (tests, examples, benchmarks) share these warnings ...
add_library(viscodem_warnings INTERFACE)
target_compile_options(viscodem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# ... and this code-generation option: sqrt becomes one instruction (the library never reads
# errno). It is the project's choice for its own programs, not forced on users (who may add it).
target_compile_options(viscodem_warnings INTERFACE -fno-math-errno)

if(VISCODEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VISCODEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VISCODEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(VISCODEM_FUZZ)
  add_subdirectory(fuzz)
endif()
