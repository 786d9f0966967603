# The scene runner (examples/scene): each shipped scene runs on one thread (seconds), then
# check.py tests its physics against the closed forms it states and reads its VTK back, and every
# CSV it wrote must be plain. Bad scenes are refused naming the file, key, value and line, with
# exit status 2; a servo that does not reach its stress fails the run with status 1.
if(VISCODEM_BUILD_EXAMPLES)
  set(_scene_out ${PROJECT_BINARY_DIR}/scene)
  set(_scene_dirs)
  set(_scene_fixtures)
  foreach(name pour_servo pour_servo_auto burgers_haversine periodic_pairs)
    set(_toml ${PROJECT_SOURCE_DIR}/examples/scene/${name}.toml)
    add_test(NAME scene_${name}
             COMMAND sh -c "rm -rf \"$2\" && \"$0\" --config \"$1\" --out \"$2\""
                     $<TARGET_FILE:scene> ${_toml} ${_scene_out}/${name})
    set_tests_properties(scene_${name} PROPERTIES FIXTURES_SETUP scene_${name}_out
                         ENVIRONMENT OMP_NUM_THREADS=1 TIMEOUT 120)
    if(EXISTS /usr/bin/python3)
      add_test(NAME scene_${name}_physics
               COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/scene/check.py ${_toml}
                       ${_scene_out}/${name})
      set_tests_properties(scene_${name}_physics PROPERTIES
                           FIXTURES_REQUIRED scene_${name}_out TIMEOUT 60)
    endif()
    list(APPEND _scene_dirs ${_scene_out}/${name})
    list(APPEND _scene_fixtures scene_${name}_out)
  endforeach()
  if(EXISTS /usr/bin/python3)
    add_test(NAME scene_plain_csv
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plain_csv_check.py
                     ${_scene_dirs})
    set_tests_properties(scene_plain_csv PROPERTIES FIXTURES_REQUIRED "${_scene_fixtures}"
                         TIMEOUT 60)
  endif()

  # Refusals: a small valid scene (two discs at rest in a box, line numbers as commented), then
  # one change each. The valid one must run, so that each refusal is the change's doing.
  set(_bad ${CMAKE_CURRENT_BINARY_DIR}/scene_configs)
  set(_valid [=[time_step_s = 1e-5
[box]
width_m = 0.01
height_m = 0.01
[[discs]]
phase = "quartz"
density_kg_per_m3 = 2650.0
x_m = [0.003, 0.007]
y_m = [0.002, 0.002]
radius_m = [1e-3, 1e-3]
[contacts.quartz_quartz]
law = "linear"
normal_stiffness_N_per_m = 1e6
friction = 0.5
[contacts.quartz_wall]
law = "linear"
normal_stiffness_N_per_m = 1e6
friction = 0.0
[[stages]]
type = "hold"
duration_s = 1e-4
]=])
  # Line 1 time_step_s, 8 x_m, 11 [contacts.quartz_quartz], 13 its stiffness, 15
  # [contacts.quartz_wall], 17 its stiffness, 19 [[stages]], 20 type, 21 duration_s.
  # viscodem_scene_case(name status expect [from to]...): the valid scene with each `from`
  # replaced by its `to`.
  function(viscodem_scene_case name status expect)
    set(toml "${_valid}")
    set(edits "${ARGN}") # quoted: an empty `to` stays
    while(edits)
      list(POP_FRONT edits from to)
      string(FIND "${toml}" "${from}" at)
      if(at EQUAL -1)
        message(FATAL_ERROR "scene_${name}: '${from}' is not in the scene")
      endif()
      string(REPLACE "${from}" "${to}" toml "${toml}")
    endwhile()
    file(WRITE ${_bad}/${name}.toml "${toml}")
    add_test(NAME scene_${name}
             COMMAND sh -c "\"$0\" --config \"$1\" --out \"$2\"; echo \"exit status $?\""
                     $<TARGET_FILE:scene> ${_bad}/${name}.toml ${_bad}/out_${name})
    set_tests_properties(scene_${name} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${expect}(.|\n)*exit status ${status}\n"
                         TIMEOUT 60)
  endfunction()
  set(_wall_law "[contacts.quartz_wall]\nlaw = \"linear\"\nnormal_stiffness_N_per_m = 1e6\nfriction = 0.0\n")
  viscodem_scene_case(valid 0 "stage 1 \\(1_hold\\): 10 steps to t = 0.0001 s, held")
  viscodem_scene_case(unknown_key 2
    "unknown_key.toml: unknown key 'contacts.quartz_wall.normal_damping_ration' = 0.3 \\(line 19\\); did you mean 'contacts.quartz_wall.normal_damping_ratio'\\?"
    "friction = 0.0" "friction = 0.0\nnormal_damping_ration = 0.3")
  viscodem_scene_case(negative 2
    "negative.toml: contacts.quartz_quartz.normal_stiffness_N_per_m must be > 0, got -1000000 \\(line 13\\)"
    "normal_stiffness_N_per_m = 1e6\nfriction = 0.5" "normal_stiffness_N_per_m = -1e6\nfriction = 0.5")
  viscodem_scene_case(missing_law 2
    "missing_law.toml: no law for the phase pair \\(quartz, wall\\): add a table \\[contacts.quartz_wall\\] with a law \\(discs\\[1\\], line 5 \\(quartz\\); the walls of \\[box\\], line 2\\)"
    "${_wall_law}" "")
  viscodem_scene_case(law_name 2
    "law_name.toml: contacts.quartz_quartz.law must be linear, burgers, linear\\+capillary or burgers\\+capillary, got 'hertz' \\(line 12\\)"
    "law = \"linear\"\nnormal_stiffness_N_per_m = 1e6\nfriction = 0.5" "law = \"hertz\"\nnormal_stiffness_N_per_m = 1e6\nfriction = 0.5")
  viscodem_scene_case(other_law_key 2
    "other_law_key.toml: unknown key 'contacts.quartz_quartz.normal_maxwell_stiffness_N_per_m' = 1000000 \\(line 15\\)"
    "friction = 0.5" "friction = 0.5\nnormal_maxwell_stiffness_N_per_m = 1e6")
  viscodem_scene_case(stage_type 2
    "stage_type.toml: stages\\[1\\].type must be pour, servo, hold or haversine, got 'squash' \\(line 20\\)"
    "type = \"hold\"" "type = \"squash\"")
  viscodem_scene_case(stage_key 2
    "stage_key.toml: unknown key 'stages\\[1\\].stress_Pa' = 5000 \\(line 22\\)"
    "duration_s = 1e-4" "duration_s = 1e-4\nstress_Pa = 5e3")
  viscodem_scene_case(missing_duration 2
    "missing_duration.toml: missing key 'stages\\[1\\].duration_s' \\(in the table from line 19\\)"
    "duration_s = 1e-4\n" "")
  viscodem_scene_case(periodic_walls 2
    "periodic_walls.toml: \\[contacts.quartz_wall\\]: a periodic cell has no walls \\(line 15\\)"
    "[box]" "[periodic]")
  viscodem_scene_case(periodic_servo 2
    "periodic_servo.toml: stages\\[1\\].type = 'servo' needs the walls of a box; a periodic cell has none \\(line 16\\)"
    "[box]" "[periodic]" "${_wall_law}" "" "type = \"hold\"" "type = \"servo\"\nstress_Pa = 1e4")
  viscodem_scene_case(outside 2
    "outside.toml: discs\\[1\\].x_m\\[2\\] = 0.0095: the disc must lie inside the box \\(line 8\\)"
    "x_m = [0.003, 0.007]" "x_m = [0.003, 0.0095]")
  viscodem_scene_case(time_step 2
    "time_step.toml: time_step_s = 0.001 s is above the critical time step [0-9.e-]+ s of this scene \\(dt/dt_crit = [0-9.]+\\): reduce it, soften the contacts or make the discs heavier \\(line 1\\)"
    "time_step_s = 1e-5" "time_step_s = 1e-3")
  # The automatic time step: runs, and its keys are refused by name.
  viscodem_scene_case(time_step_auto 0
    "stage 1 \\(1_hold\\): [0-9]+ steps to t = 0.0001[0-9]* s, held 0.0001 s; dt [0-9.e-]+ to [0-9.e-]+ s \\(time_step_fraction 0.3\\)"
    "time_step_s = 1e-5" "time_step_fraction = 0.3")
  viscodem_scene_case(time_step_fraction 2
    "time_step_fraction.toml: time_step_fraction \\(dt / dt_crit\\) must be in \\(0, 1\\], got 1.5 \\(line 1\\)"
    "time_step_s = 1e-5" "time_step_fraction = 1.5")
  viscodem_scene_case(time_step_both 2
    "time_step_both.toml: give one of time_step_s \\(a fixed step\\) and time_step_fraction \\(dt kept at that fraction of dt_crit\\), not both \\(line 2\\)"
    "time_step_s = 1e-5" "time_step_s = 1e-5\ntime_step_fraction = 0.3")
  viscodem_scene_case(time_step_bound 2
    "time_step_bound.toml: max_time_step_s bounds an automatic step: it needs time_step_fraction, not time_step_s \\(line 2\\)"
    "time_step_s = 1e-5" "time_step_s = 1e-5\nmax_time_step_s = 1e-4")
  viscodem_scene_case(time_step_floor 2
    "time_step_floor.toml: time_step_fraction = 0.3: automatic time step: dt = fraction 0.3 x dt_crit [0-9.e-]+ s = [0-9.e-]+ s is below auto_time_step.min_step = 0.001 s \\(line 1\\)"
    "time_step_s = 1e-5" "time_step_fraction = 0.3\nmin_time_step_s = 1e-3")
  # A servo that cannot reach its stress in its duration is a failure, not a result.
  viscodem_scene_case(servo_short 1
    "servo_short.toml: stages\\[1\\], line 19, servo: did not reach 10000 Pa within 0.5 % and settled in duration_s: bottom 0 Pa, right 0 Pa, top 0 Pa, left 0 Pa"
    "type = \"hold\"" "type = \"servo\"\nstress_Pa = 1e4")
endif()
