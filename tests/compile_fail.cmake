# Compile-fail tests in Eigen's failtest style: each source in compile_fail/ is built twice, as
# <name>_ok (must build) and <name>_ko with VISCODEM_SHOULD_FAIL (must fail, and the compiler's
# first error must be the library's sentence: compile_fail/check.cmake). The targets are
# excluded from `all`; the ctest cases build them, one at a time (RESOURCE_LOCK), through the
# build tool.
#   viscodem_compile_fail(name message [ALSO regex] [ONCE])
# message: regular expression of the first error line; ALSO: one the output must match besides;
# ONCE: the message's error must appear exactly once.
function(viscodem_compile_fail name message)
  cmake_parse_arguments(PARSE_ARGV 2 arg "ONCE" "ALSO" "")
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${name}.cpp)
  foreach(kind ok ko)
    set(target compile_fail_${name}_${kind})
    add_executable(${target} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(${target} PRIVATE viscodem::viscodem)
    if(kind STREQUAL "ko")
      target_compile_definitions(${target} PRIVATE VISCODEM_SHOULD_FAIL)
    endif()
  endforeach()
  add_test(NAME compile_fail_${name}_ok
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target compile_fail_${name}_ok
                   --config $<CONFIG>)
  set(check -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=compile_fail_${name}_ko
            -DCONFIG=$<CONFIG> -DMESSAGE=${message} -DONCE=${arg_ONCE})
  if(DEFINED arg_ALSO)
    list(APPEND check -DALSO=${arg_ALSO})
  endif()
  add_test(NAME compile_fail_${name}_ko
           COMMAND ${CMAKE_COMMAND} ${check} -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/check.cmake)
  set_tests_properties(compile_fail_${name}_ok compile_fail_${name}_ko PROPERTIES
                       RESOURCE_LOCK viscodem_build_tree TIMEOUT 300)
endfunction()

viscodem_compile_fail(law_without_evaluate
  "static assertion failed: a contact law needs static ContactResponse<State> evaluate")
# The pair by its phases' names, once (it used to come as (A, B) = (0, 1), twice).
viscodem_compile_fail(uncovered_phase_pair "static assertion failed: ByPhase: no rule covers the phase pair"
  ALSO "no_rule_covers<viscodem::detail::phase_label{\"quartz\"}, viscodem::detail::phase_label{\"bitumen\"}>"
  ONCE)
viscodem_compile_fail(policy_in_wrong_slot
  "static assertion failed: Simulation's second argument \\(Integrator\\) is a damping policy: the order is")
viscodem_compile_fail(integrator_without_step
  "static assertion failed: an integrator needs template <class Engine> void step\\(Engine& e, double dt\\)")
viscodem_compile_fail(missing_law_params
  "static assertion failed: Simulation needs one law parameter set \\(the law's Params\\) per contact rule"
  ALSO "law_parameter_sets<viscodem::detail::rules<2>, viscodem::detail::given<1> >" ONCE)
viscodem_compile_fail(extra_law_params
  "static assertion failed: Simulation needs one law parameter set \\(the law's Params\\) per contact rule"
  ALSO "law_parameter_sets<viscodem::detail::rules<1>, viscodem::detail::given<2> >" ONCE)
viscodem_compile_fail(odeint_with_platens
  "static assertion failed: a multi-stage integrator \\(Odeint\\) cannot drive a boundary control that integrates its own motion")
# g++'s own sentence (no library check can come first): keeps docs/user-guide.md's quote true.
viscodem_compile_fail(designator_order
  "designator order for field [^ ]*viscodem::Settings::time_step[^ ]* does not match declaration order")
