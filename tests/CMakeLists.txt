find_package(doctest REQUIRED)

# One doctest main for all test programs, compiled once.
add_library(viscodem_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(viscodem_doctest_main PUBLIC doctest::doctest)

# One program per header area: tests/test_<area>.cpp -> ctest case <area>.
file(GLOB VISCODEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS VISCODEM_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "test_" "" area ${name})
  add_executable(${name} ${src} $<TARGET_OBJECTS:viscodem_doctest_main>)
  target_link_libraries(${name} PRIVATE viscodem::viscodem viscodem_warnings doctest::doctest)
  target_compile_definitions(${name} PRIVATE VISCODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${area} COMMAND ${name} --no-intro)
  set_tests_properties(${area} PROPERTIES TIMEOUT 600)
endforeach()

# Extra registrations (python checks, compile-fail, install consumer) live beside their sources.
file(GLOB VISCODEM_TEST_EXTRAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(extra IN LISTS VISCODEM_TEST_EXTRAS)
  include(${extra})
endforeach()
