# Driven by tests/install_consumer.cmake (cmake -P; not part of the consumer project): install,
# configure the consumer in a fresh directory against the installed package only, build it, run
# it. A step that fails stops the test with its output.
foreach(var MAIN_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "install_consumer_run.cmake: -D${var}=... is required")
  endif()
endforeach()
if("${CONFIG}" STREQUAL "")
  set(CONFIG Release)
endif()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${name}:\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${name} failed (exit ${rc})")
  endif()
endfunction()

step("install" ${CMAKE_COMMAND} --install ${MAIN_BUILD_DIR} --prefix ${prefix} --config ${CONFIG})

# The installed prefix first; the main build's own search path after it, for Eigen and Boost
# installed in custom prefixes. The package registry is off, so only the install can be found.
set(search ${prefix})
if(NOT "${DEPENDENCY_PREFIX_PATH}" STREQUAL "")
  list(APPEND search ${DEPENDENCY_PREFIX_PATH})
endif()
string(REPLACE ";" "\\;" search "${search}")
set(configure ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${build} -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=${CONFIG}
    -DCMAKE_PREFIX_PATH=${search} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(NOT "${GENERATOR_PLATFORM}" STREQUAL "")
  list(APPEND configure -A ${GENERATOR_PLATFORM})
endif()
if(NOT "${GENERATOR_TOOLSET}" STREQUAL "")
  list(APPEND configure -T ${GENERATOR_TOOLSET})
endif()
if(NOT "${MAKE_PROGRAM}" STREQUAL "")
  list(APPEND configure -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
step("configure" ${configure})

# The package must have come from the install, not from anywhere else on the machine.
file(STRINGS ${build}/CMakeCache.txt found REGEX "^viscodem_DIR:")
string(REGEX REPLACE "^viscodem_DIR:[A-Z]+=" "" found "${found}")
file(REAL_PATH "${found}" found)
file(REAL_PATH "${prefix}" real_prefix)
string(FIND "${found}/" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "consumer test: viscodem was found in '${found}', not in the install "
                      "prefix '${real_prefix}'")
endif()

step("build" ${CMAKE_COMMAND} --build ${build} --config ${CONFIG})

set(exe ${build}/consumer)
if(EXISTS ${build}/${CONFIG}/consumer${CMAKE_EXECUTABLE_SUFFIX})
  set(exe ${build}/${CONFIG}/consumer)
endif()
step("run" ${exe})
