# The SDK as a third party sees it: install the build, build examples/ out of tree against
# the installed package, check a task that enables them with the installed aura-host; then
# exercise the examples' behaviour through the host library.
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME sdk_out_of_tree
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${work}
    -DGENERATOR=${CMAKE_GENERATOR} -DC_COMPILER=${CMAKE_C_COMPILER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
set_tests_properties(sdk_out_of_tree PROPERTIES
  FIXTURES_SETUP aura_sdk_examples ENVIRONMENT "AURA_PLUGIN_PATH=" TIMEOUT 600 LABELS integration)

aura_add_test(test_sdk_examples SOURCES examples_test.cpp LIBRARIES aura_plugin)
if(TARGET test_sdk_examples)
  target_compile_definitions(test_sdk_examples PRIVATE AURA_EXAMPLES_WORK_DIR="${work}")
  set_tests_properties(test_sdk_examples PROPERTIES FIXTURES_REQUIRED aura_sdk_examples LABELS integration)
endif()
