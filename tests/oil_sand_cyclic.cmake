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

# A sweep over samples ([[samples]]): each sample's rows, files, report rows and figures, and the
# first sample's rows equal to a run of it alone (tests/sweep_check.py); and the errors of a bad
# [[samples]] entry name the entry.
if(VISCODEM_BUILD_EXAMPLES AND EXISTS /usr/bin/python3)
  set(_sweep_out ${PROJECT_BINARY_DIR}/oil_sand_cyclic_sweep)
  add_test(NAME oil_sand_cyclic_sweep
           COMMAND $<TARGET_FILE:oil_sand_cyclic> --config ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cyclic.toml
                   --out ${_sweep_out})
  set_tests_properties(oil_sand_cyclic_sweep PROPERTIES FIXTURES_SETUP sweep_study TIMEOUT 300)
  add_test(NAME oil_sand_cyclic_sweep_checks
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep_check.py
                   --program $<TARGET_FILE:oil_sand_cyclic>
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cyclic.toml --out ${_sweep_out}
                   --plot ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/plot.py
                   --work ${PROJECT_BINARY_DIR}/oil_sand_cyclic_sweep_check)
  set_tests_properties(oil_sand_cyclic_sweep_checks PROPERTIES FIXTURES_REQUIRED sweep_study
                       TIMEOUT 300)
endif()
if(VISCODEM_BUILD_EXAMPLES)
  viscodem_bad_study(sweep_physics_key "" "[[samples]]\nname = \"a\"\nquartz = { friction = 0.2 }\n"
                     "unknown key 'samples\\[0\\].quartz', a table .*the rest of the physics is \\[sample\\]'s")
  viscodem_bad_study(sweep_duplicate_name "" "[[samples]]\nname = \"a\"\n[[samples]]\nname = \"a\"\n"
                     "samples\\[1\\].name \"a\" is another entry's too")
  viscodem_bad_study(sweep_entry_value "" "[[samples]]\nname = \"a\"\nmicrograph = { crop_x_px = -5 }\n"
                     "\\(sample 'a'\\): sample.micrograph.crop_x_px must be in \\[0, 1000000\\], got -5 \\(line [0-9]+\\)")
endif()

# On MPI ranks (docs/oil-sand.md, "On MPI ranks"), where CMake found MPI and oil_sand_cyclic is
# built with it: the quick study on 2 ranks and on 4 (oversubscribed) writes what the
# one-process run wrote, figures included, with its cases on more than one rank; so does the
# sweep; a rank killed while it runs a case is named by rank 0 (mpirun ending the job, and
# under --enable-recovery); a task that fails is named with its rank. As root, Open MPI wants
# OMPI_ALLOW_RUN_AS_ROOT and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM (mpi_check.py sets them).
set(_mpi_root_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
if(VISCODEM_BUILD_EXAMPLES AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(_mpi_check /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mpi_check.py
                 --mpirun ${MPIEXEC_EXECUTABLE} --program $<TARGET_FILE:oil_sand_cyclic>)
  foreach(_ranks 2 4)
    set(_over "")
    if(_ranks GREATER 2)
      set(_over --oversubscribe)
    endif()
    add_test(NAME oil_sand_cyclic_quick_mpi${_ranks}
             COMMAND ${_mpi_check} same --ranks ${_ranks} ${_over}
                     --config ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/quick.toml
                     --serial ${PROJECT_BINARY_DIR}/oil_sand_cyclic_quick
                     --work ${PROJECT_BINARY_DIR}/oil_sand_cyclic_quick_mpi${_ranks}
                     --plot ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/plot.py)
    set_tests_properties(oil_sand_cyclic_quick_mpi${_ranks} PROPERTIES
                         FIXTURES_REQUIRED oil_sand_cyclic_quick_study TIMEOUT 1500 PROCESSORS 2)
  endforeach()
  add_test(NAME oil_sand_cyclic_sweep_mpi2
           COMMAND ${_mpi_check} same --ranks 2 --config ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cyclic.toml
                   --serial ${_sweep_out} --work ${PROJECT_BINARY_DIR}/oil_sand_cyclic_sweep_mpi2
                   --plot ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/plot.py)
  set_tests_properties(oil_sand_cyclic_sweep_mpi2 PROPERTIES FIXTURES_REQUIRED sweep_study
                       TIMEOUT 300 PROCESSORS 2)
  add_test(NAME oil_sand_cyclic_mpi_killed_rank
           COMMAND ${_mpi_check} kill --config ${CMAKE_CURRENT_SOURCE_DIR}/mpi_kill.toml
                   --work ${PROJECT_BINARY_DIR}/oil_sand_cyclic_mpi_kill --timeout 240)
  add_test(NAME oil_sand_cyclic_mpi_killed_rank_recovery
           COMMAND ${_mpi_check} kill --recovery --config ${CMAKE_CURRENT_SOURCE_DIR}/mpi_kill.toml
                   --work ${PROJECT_BINARY_DIR}/oil_sand_cyclic_mpi_kill --timeout 240)
  set_tests_properties(oil_sand_cyclic_mpi_killed_rank oil_sand_cyclic_mpi_killed_rank_recovery
                       PROPERTIES TIMEOUT 300 PROCESSORS 2 RESOURCE_LOCK mpi_kill_work)
  # The consolidation that does not converge (oil_sand_cyclic_bad_consolidation_not_converged's
  # config) on 2 ranks: named with its rank, its cases named as not run.
  add_test(NAME oil_sand_cyclic_mpi_failed_task
           COMMAND ${MPIEXEC_EXECUTABLE} -n 2 $<TARGET_FILE:oil_sand_cyclic>
                   --config ${_bad_dir}/consolidation_not_converged.toml
                   --out ${_bad_dir}/consolidation_not_converged_mpi)
  set_tests_properties(oil_sand_cyclic_mpi_failed_task PROPERTIES
                       ENVIRONMENT "${_mpi_root_env}" TIMEOUT 300 PROCESSORS 2
                       PASS_REGULAR_EXPRESSION "rank [01], prepare -30 degC: consolidation at -30 degC did not converge in 200 steps.*test -30 degC 10 Hz: not run: prepare -30 degC did not succeed")
  # A program built without MPI, started by mpiexec as one of 2 ranks, refuses to run
  # (launch.hpp, as oil_sand_cyclic built without MPI).
  add_executable(mpi_launch_probe ${CMAKE_CURRENT_SOURCE_DIR}/mpi_launch_probe.cpp)
  target_link_libraries(mpi_launch_probe PRIVATE viscodem_warnings)
  add_test(NAME mpi_launch_refused
           COMMAND ${MPIEXEC_EXECUTABLE} -n 2 $<TARGET_FILE:mpi_launch_probe>)
  set_tests_properties(mpi_launch_refused PROPERTIES ENVIRONMENT "${_mpi_root_env}" TIMEOUT 120
                       PASS_REGULAR_EXPRESSION "started by an MPI launcher as one of several processes \\(OMPI_COMM_WORLD_SIZE=2\\), but built without MPI")
elseif(VISCODEM_BUILD_EXAMPLES)
  # oil_sand_cyclic built without MPI, where a launcher is installed: it refuses to run as one
  # of several ranks.
  find_program(VISCODEM_MPIEXEC NAMES mpiexec mpirun)
  if(VISCODEM_MPIEXEC)
    add_test(NAME oil_sand_cyclic_mpi_refused
             COMMAND ${VISCODEM_MPIEXEC} -n 2 $<TARGET_FILE:oil_sand_cyclic>
                     --config ${PROJECT_SOURCE_DIR}/examples/oil_sand_cyclic/quick.toml
                     --out ${PROJECT_BINARY_DIR}/oil_sand_cyclic_mpi_refused)
    set_tests_properties(oil_sand_cyclic_mpi_refused PROPERTIES ENVIRONMENT "${_mpi_root_env}"
                         TIMEOUT 120 PASS_REGULAR_EXPRESSION "but built without MPI")
  endif()
endif()
