# Runs one compile-fail build (cmake -P, from tests/compile_fail.cmake; kept out of tests/, whose
# *.cmake files are included at configure time) and passes only if the build fails and the
# compiler's FIRST error line carries the library's sentence: a sentence buried under a template
# error, or a failure for another reason (a missing header, say), does not count.
#   BUILD_DIR, TARGET, CONFIG  what to build
#   MESSAGE                    regular expression the first "error:" line must match
#   ALSO                       optional: a regular expression the output must match elsewhere
#                              (what the sentence points at, e.g. the phase names)
#   ONCE                       optional, true: MESSAGE's error appears exactly once
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET} --config ${CONFIG}
                OUTPUT_VARIABLE out ERROR_VARIABLE out RESULT_VARIABLE rc)
string(REGEX MATCHALL "[^\n]*\n" lines "${out}\n")
list(LENGTH lines line_count)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} built, but must not:\n${out}")
endif()
string(REGEX MATCH "[^\n]*error:[^\n]*" first "${out}")
if(NOT first MATCHES "${MESSAGE}")
  message(FATAL_ERROR "${TARGET}: the first error is not the expected sentence\n"
                      "  expected: ${MESSAGE}\n  first error: ${first}\n\n${out}")
endif()
if(DEFINED ALSO AND NOT out MATCHES "${ALSO}")
  message(FATAL_ERROR "${TARGET}: the output does not show ${ALSO}\n\n${out}")
endif()
if(ONCE)
  string(REGEX MATCHALL "error:[^\n]*${MESSAGE}" hits "${out}")
  list(LENGTH hits count)
  if(NOT count EQUAL 1)
    message(FATAL_ERROR "${TARGET}: the sentence appears ${count} times, not once\n\n${out}")
  endif()
endif()
message(STATUS "${TARGET}: refused as expected, first error: ${first} (${line_count} lines of "
               "build output)")
