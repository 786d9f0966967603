# The quick oil-sand study and a small sieve-curve (PSD) study through the flagship example, then
# the checks of their summary.csv (skipped doctest cases of test_oil_sand_cyclic, run with
# --no-skip).
if(VISCODEM_BUILD_EXAMPLES AND TARGET test_oil_sand_cyclic)
  # name: the study run (fixture setup) and name_checks, the doctest case `test_case` on its
  # output folder, passed in the environment variable `variable`.
  function(viscodem_study_test name config test_case variable)
    set(_out ${PROJECT_BINARY_DIR}/${name})
    add_test(NAME ${name} COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${config} --out ${_out})
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${name}_study TIMEOUT 900)
    add_test(NAME ${name}_checks
             COMMAND $<TARGET_FILE:test_oil_sand_cyclic> --no-intro --no-skip
                     "--test-case=${test_case}")
    set_tests_properties(${name}_checks PROPERTIES FIXTURES_REQUIRED ${name}_study
                         ENVIRONMENT ${variable}=${_out})
  endfunction()
  viscodem_study_test(oil_sand_cyclic_quick
                      ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/quick.toml
                      "quick oil-sand study*" VISCODEM_QUICK_OUT)
  viscodem_study_test(oil_sand_cyclic_psd ${PROJECT_SOURCE_DIR}/tests/psd_cyclic.toml
                      "sieve-curve sample through the cyclic stage*" VISCODEM_PSD_OUT)
  # The quick study's figures: with three temperatures plot.py also draws temperature.png.
  if(EXISTS /usr/bin/python3)
    set(_quick_out ${PROJECT_BINARY_DIR}/oil_sand_cyclic_quick)
    add_test(NAME oil_sand_cyclic_quick_plot
             COMMAND sh -c "rm -f \"$1\"/*.png && /usr/bin/python3 \"$0\" \"$1\" && for f in strain_response modulus_phase hysteresis hysteresis_detrended temperature; do test -s \"$1/$f.png\" || { echo \"no $f.png\"; exit 1; }; done"
                     ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/plot.py ${_quick_out})
    set_tests_properties(oil_sand_cyclic_quick_plot PROPERTIES
                         FIXTURES_REQUIRED oil_sand_cyclic_quick_study TIMEOUT 120)
  endif()
endif()

# Bad study configs: each must stop with a message that names the key (or says what went
# wrong), before any work where the config alone shows it. The quick sample underneath.
if(VISCODEM_BUILD_EXAMPLES)
  set(_bad_dir ${PROJECT_BINARY_DIR}/oil_sand_cyclic_bad)
  set(_bad_sample "[sample]
image_png = \"${PROJECT_SOURCE_DIR}/data/oil_sand_micrograph.png\"
labels_png = \"${PROJECT_SOURCE_DIR}/data/oil_sand_micrograph_grains.png\"
meta_json = \"${PROJECT_SOURCE_DIR}/data/oil_sand_micrograph.json\"
dsr_csv = \"${PROJECT_SOURCE_DIR}/data/bitumen_dsr.csv\"
quick = true
")
  # name, top-level keys, [sample] extra lines (appended after the sample table), expected output
  function(viscodem_bad_study name top extra expect)
    # The keys of `top` replace the defaults (TOML refuses a key given twice).
    set(_text "${top}\n")
    foreach(_line "temperatures_C = [-30.0]" "frequencies_Hz = [10.0]" "cycles = 3"
                  "skip_cycles = 1" "samples_per_cycle = 50" "vtk = false")
      string(REGEX REPLACE " = .*" "" _key "${_line}")
      if(NOT "\n${top}" MATCHES "\n${_key} =")
        string(APPEND _text "${_line}\n")
      endif()
    endforeach()
    file(WRITE ${_bad_dir}/${name}.toml "${_text}${_bad_sample}${extra}")
    add_test(NAME oil_sand_cyclic_bad_${name}
             COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${_bad_dir}/${name}.toml
                     --out ${_bad_dir}/${name} ${ARGN})
    set_tests_properties(oil_sand_cyclic_bad_${name} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${expect}" TIMEOUT 300)
  endfunction()
  viscodem_bad_study(negative_cycles "cycles = -1" "" "cycles must be in \\[2, 100000\\], got -1")
  viscodem_bad_study(duplicate_temperature "temperatures_C = [-30.0, -30.0]" ""
                     "temperatures_C lists -30 and -30, which name the same output files")
  viscodem_bad_study(temperature_outside_data "temperatures_C = [-30.0, 100.0]" ""
                     "calibrating the bitumen for temperatures_C entry 100: temperature_C = 100 degC is outside the range")
  viscodem_bad_study(sample_temperature "" "temperature_C = 5.0\n"
                     "sample.temperature_C is not used by the study")
  viscodem_bad_study(not_quasi_static "quasi_static_ratio = 0.3" ""
                     "quasi_static_ratio must be in \\[5, 10000\\], got 0.3")
  viscodem_bad_study(amplitude_count "amplitude_stress_Pa = [1e4, 2e4]" ""
                     "amplitude_stress_Pa lists 2 amplitudes for 1 temperatures_C")
  viscodem_bad_study(amplitude_entry "amplitude_stress_Pa = [-1e4]" ""
                     "amplitude_stress_Pa entries must be in \\[1e-09, 1e\\+12\\], got -10000")
  viscodem_bad_study(missing_measured "measured_csv = \"no_such_file.csv\"" ""
                     "measured_csv: cannot read")
  viscodem_bad_study(quick_and_crop "" "[sample.micrograph]\ncrop_x_px = 5\n"
                     "quick = true and the sample.micrograph.crop_._px keys both choose")
  viscodem_bad_study(negative_hold_steps "" "[sample.consolidation]\nhold_steps = -1\n"
                     "sample.consolidation.hold_steps must be in \\[0, 100000000\\], got -1")
  viscodem_bad_study(bulk_modulus_zero "" "[sample.bitumen]\nbulk_modulus_Pa = 0.0\n"
                     "sample.bitumen.bulk_modulus_Pa must be > 0, got 0")
  viscodem_bad_study(film_gap_negative "" "[sample.films]\nmin_gap_m = -1e-7\n"
                     "sample.films.min_gap_m must be > 0, got -1e-07")
  viscodem_bad_study(side_walls_unknown "side_walls = \"loose\"" ""
                     "side_walls: side_walls must be \"fixed\" or \"servo\", got \"loose\"")
  viscodem_bad_study(test_before_prepare "" "" "run the prepare stage first" --stage test)
  viscodem_bad_study(consolidation_not_converged "" "[sample.consolidation]\nmax_steps = 200\n"
                     "consolidation at -30 degC did not converge in 200 steps")
  # The platen through the sample: stopped with a diagnostic, the history up to there kept. The
  # run guard sees a grain pushed out through the bottom wall before the strain passes
  # max_strain (either sentence will do).
  viscodem_bad_study(platen_through_sample "temperatures_C = [10.0]\namplitude_stress_Pa = 1e11" ""
                     "unstable run stopped: (cyclic test at 10 Hz stopped at t = .* is beyond max_strain|run stopped at step [0-9]+ .*: body [0-9]+: position y \\[m\\] = .* it left the domain)")
endif()

# A saved sample belongs to the [sample] section it was prepared from: the test stage refuses
# one prepared from another (here: another consolidation stress).
if(VISCODEM_BUILD_EXAMPLES)
  set(_stage_dir ${_bad_dir}/stages)
  set(_stage_top "temperatures_C = [-30.0]\nfrequencies_Hz = [10.0]\ncycles = 3\nskip_cycles = 1
samples_per_cycle = 50\nvtk = false\n")
  file(WRITE ${_bad_dir}/stage_prepare.toml "${_stage_top}${_bad_sample}")
  file(WRITE ${_bad_dir}/stage_other_sample.toml
       "${_stage_top}${_bad_sample}target_stress_Pa = 2e5\n")
  add_test(NAME oil_sand_cyclic_stage_prepare
           COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${_bad_dir}/stage_prepare.toml
                   --out ${_stage_dir} --stage prepare)
  set_tests_properties(oil_sand_cyclic_stage_prepare PROPERTIES FIXTURES_SETUP prepared_quick
                       TIMEOUT 300)
  add_test(NAME oil_sand_cyclic_bad_test_on_other_sample
           COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${_bad_dir}/stage_other_sample.toml
                   --out ${_stage_dir} --stage test)
  set_tests_properties(oil_sand_cyclic_bad_test_on_other_sample PROPERTIES
                       FIXTURES_REQUIRED prepared_quick TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "was prepared from another \\[sample\\] section")
  # The same config's test stage runs on the saved sample.
  add_test(NAME oil_sand_cyclic_stage_test
           COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${_bad_dir}/stage_prepare.toml
                   --out ${_stage_dir} --stage test)
  set_tests_properties(oil_sand_cyclic_stage_test PROPERTIES FIXTURES_REQUIRED prepared_quick
                       TIMEOUT 300)
endif()
