# The programs the README and the user guide show, and what they print, are checked against the
# real ones (tests/doc_programs_check.py), so the docs cannot go stale.
if(VISCODEM_BUILD_EXAMPLES AND EXISTS /usr/bin/python3)
  foreach(pair "README.md;first_program" "docs/user-guide.md;user_guide_settle")
    list(GET pair 0 doc)
    list(GET pair 1 name)
    add_test(NAME doc_program_${name}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_programs_check.py
                     ${PROJECT_SOURCE_DIR}/${doc} ${name}
                     ${PROJECT_SOURCE_DIR}/examples/${name}/main.cpp $<TARGET_FILE:${name}>)
    set_tests_properties(doc_program_${name} PROPERTIES TIMEOUT 300)
  endforeach()
  # A scene's "program" is its TOML file.
  add_test(NAME doc_program_scene_pour_servo
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_programs_check.py
                   ${PROJECT_SOURCE_DIR}/docs/user-guide.md scene_pour_servo
                   ${PROJECT_SOURCE_DIR}/examples/scene/pour_servo.toml $<TARGET_FILE:scene>
                   --config {source} --out out)
  set_tests_properties(doc_program_scene_pour_servo PROPERTIES TIMEOUT 300)
endif()
