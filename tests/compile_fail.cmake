# Compile-fail tests in Eigen's failtest style: each source in compile_fail/ is built twice, as
# <name>_ok (must build) and <name>_ko with VISCODEM_SHOULD_FAIL (must fail, and the compiler's
# output must carry the library's static_assert sentence). The targets are excluded from `all`;
# the ctest cases build them, one at a time (RESOURCE_LOCK), through the build tool.
function(viscodem_compile_fail name message)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${name}.cpp)
  foreach(kind ok ko)
    set(target compile_fail_${name}_${kind})
    add_executable(${target} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(${target} PRIVATE viscodem::viscodem)
    if(kind STREQUAL "ko")
      target_compile_definitions(${target} PRIVATE VISCODEM_SHOULD_FAIL)
    endif()
    add_test(NAME compile_fail_${name}_${kind}
             COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${target}
                     --config $<CONFIG>)
    set_tests_properties(compile_fail_${name}_${kind} PROPERTIES
                         RESOURCE_LOCK viscodem_build_tree TIMEOUT 300)
  endforeach()
  # Pass only if the build failed with the expected sentence (a failure for another reason,
  # a missing header say, does not count).
  set_tests_properties(compile_fail_${name}_ko PROPERTIES PASS_REGULAR_EXPRESSION "${message}")
endfunction()

viscodem_compile_fail(law_without_evaluate
  "a contact law needs static ContactResponse<State> evaluate")
viscodem_compile_fail(uncovered_phase_pair "ByPhase: no rule covers the phase pair")
