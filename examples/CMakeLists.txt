find_package(tomlplusplus QUIET)
find_package(CLI11 QUIET)
# The examples write JSON sidecars; io/json.hpp reads the micrograph metadata with it.
find_package(nlohmann_json 3 REQUIRED)

# One program per folder: examples/<name>/main.cpp -> executable <name>.
file(GLOB VISCODEM_EXAMPLE_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/main.cpp)
foreach(src IN LISTS VISCODEM_EXAMPLE_MAINS)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(name ${dir} NAME)
  file(GLOB extra_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  add_executable(${name} ${extra_sources})
  target_link_libraries(${name} PRIVATE viscodem::viscodem viscodem_warnings)
  if(TARGET tomlplusplus::tomlplusplus)
    target_link_libraries(${name} PRIVATE tomlplusplus::tomlplusplus)
  endif()
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  if(TARGET CLI11::CLI11)
    target_link_libraries(${name} PRIVATE CLI11::CLI11)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
endforeach()

# Built with MPI, oil_sand_cyclic hands its tasks to MPI ranks (examples/oil_sand_cyclic/ranks.hpp);
# without, it refuses to run as one of several ranks (launch.hpp).
if(MPI_CXX_FOUND AND TARGET oil_sand_cyclic)
  target_link_libraries(oil_sand_cyclic PRIVATE MPI::MPI_CXX)
  target_compile_definitions(oil_sand_cyclic PRIVATE VISCODEM_WITH_MPI)
endif()
