# The cookbook examples (examples/cookbook_<name>/main.cpp, one feature each): each runs as a
# test on one thread (well under 20 s of one core), then its check.py tests the physics against
# the closed forms and bands that it states, and every CSV they wrote must be plain.
if(VISCODEM_BUILD_EXAMPLES)
  set(_cookbook ${PROJECT_BINARY_DIR}/cookbook)
  set(_cookbook_dirs)
  set(_cookbook_fixtures)
  foreach(name pour creep biaxial clump)
    add_test(NAME cookbook_${name}
             COMMAND $<TARGET_FILE:cookbook_${name}> --out ${_cookbook}/${name})
    set_tests_properties(cookbook_${name} PROPERTIES FIXTURES_SETUP cookbook_${name}_out
                         ENVIRONMENT OMP_NUM_THREADS=1 TIMEOUT 120)
    if(EXISTS /usr/bin/python3)
      add_test(NAME cookbook_${name}_physics
               COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/cookbook_${name}/check.py
                       ${_cookbook}/${name})
      set_tests_properties(cookbook_${name}_physics PROPERTIES
                           FIXTURES_REQUIRED cookbook_${name}_out TIMEOUT 60)
    endif()
    list(APPEND _cookbook_dirs ${_cookbook}/${name})
    list(APPEND _cookbook_fixtures cookbook_${name}_out)
  endforeach()
  # The pour again with dt kept at 0.3 dt_crit (Settings::auto_time_step), and a fraction out of
  # (0, 1] refused by name.
  add_test(NAME cookbook_pour_auto
           COMMAND $<TARGET_FILE:cookbook_pour> --out ${_cookbook}/pour_auto
                   --time-step-fraction 0.3)
  set_tests_properties(cookbook_pour_auto PROPERTIES FIXTURES_SETUP cookbook_pour_auto_out
                       ENVIRONMENT OMP_NUM_THREADS=1 TIMEOUT 120)
  add_test(NAME cookbook_pour_bad_fraction
           COMMAND sh -c "\"$0\" --out \"$1\" --time-step-fraction 1.5; echo \"exit status $?\""
                   $<TARGET_FILE:cookbook_pour> ${_cookbook}/pour_bad)
  set_tests_properties(cookbook_pour_bad_fraction PROPERTIES
                       PASS_REGULAR_EXPRESSION
                       "--time-step-fraction \\(dt / dt_crit\\) must be a number in \\(0, 1\\], got '1.5'(.|\n)*exit status 1\n"
                       TIMEOUT 60)
  if(EXISTS /usr/bin/python3)
    add_test(NAME cookbook_pour_auto_physics
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/cookbook_pour/check.py
                     ${_cookbook}/pour_auto)
    set_tests_properties(cookbook_pour_auto_physics PROPERTIES
                         FIXTURES_REQUIRED cookbook_pour_auto_out TIMEOUT 60)
  endif()
  list(APPEND _cookbook_dirs ${_cookbook}/pour_auto)
  list(APPEND _cookbook_fixtures cookbook_pour_auto_out)
  if(EXISTS /usr/bin/python3)
    add_test(NAME cookbook_plain_csv
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plain_csv_check.py
                     ${_cookbook_dirs})
    set_tests_properties(cookbook_plain_csv PROPERTIES FIXTURES_REQUIRED "${_cookbook_fixtures}"
                         TIMEOUT 60)
  endif()
endif()
