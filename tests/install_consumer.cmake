# consumer: installs the library into a scratch prefix, then configures, builds and runs
# tests/consumer, a project outside this tree that knows ViscoDEM only through
# find_package(viscodem CONFIG REQUIRED). It proves the install rules and the package config,
# with the generator and compiler of this build. The driver script lives in consumer/ because
# every *.cmake directly in tests/ is include()d at configure time. The install reads this build
# tree, which the compile-fail tests rebuild, hence the shared lock.
set(_consumer_work ${CMAKE_CURRENT_BINARY_DIR}/consumer_work)
add_test(NAME consumer
         COMMAND ${CMAKE_COMMAND}
                 -DMAIN_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${_consumer_work}
                 -DCONFIG=$<CONFIG>
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 "-DGENERATOR_PLATFORM=${CMAKE_GENERATOR_PLATFORM}"
                 "-DGENERATOR_TOOLSET=${CMAKE_GENERATOR_TOOLSET}"
                 "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
                 "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 "-DDEPENDENCY_PREFIX_PATH=${CMAKE_PREFIX_PATH}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/install_and_run.cmake)
set_tests_properties(consumer PROPERTIES TIMEOUT 600 RESOURCE_LOCK viscodem_build_tree)
