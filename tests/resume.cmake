# Kill and resume: the flagship and the sample example, killed with SIGKILL at seeded random
# moments and started again with --resume, must write exactly what an uninterrupted run writes
# (tests/resume_check.py, on tiny configs beside it; one thread). Files with wall times are
# compared without them: checks.csv without its wall_s column, prepared_<T>C.toml without its
# wall_seconds line; report.md and report.json are left out.
if(VISCODEM_BUILD_EXAMPLES AND EXISTS /usr/bin/python3)
  add_test(NAME resume_oil_sand_cyclic
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume_check.py
                   --program $<TARGET_FILE:oil_sand_cyclic>
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/resume_cyclic.toml
                   --work ${PROJECT_BINARY_DIR}/resume_oil_sand_cyclic --kills 5 --seed 24
                   --every-steps 300
                   --compare summary.csv cycles.csv moduli_by_contact.csv checks.csv
                             "history_*.csv" "consolidation_*.csv" "sample_*.vds"
                             "prepared_*.toml" "vtk/*"
                   --drop-column checks.csv:wall_s --drop-lines "prepared_*.toml:wall_seconds")
  set_tests_properties(resume_oil_sand_cyclic PROPERTIES TIMEOUT 1500)
  add_test(NAME resume_oil_sand_sample
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume_check.py
                   --program $<TARGET_FILE:oil_sand_sample>
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/resume_sample.toml
                   --work ${PROJECT_BINARY_DIR}/resume_oil_sand_sample --kills 5 --seed 7
                   --every-steps 300
                   --compare consolidation_history.csv sample.vds phases.png)
  set_tests_properties(resume_oil_sand_sample PROPERTIES TIMEOUT 900)
endif()

# A law whose State lists no fields runs, but saving it stops the build with one sentence.
if(COMMAND viscodem_compile_fail)
  viscodem_compile_fail(law_without_serialize
    "static assertion failed: saving or restoring contacts .* needs the contact law.s State to list its fields")
endif()
