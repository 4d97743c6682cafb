aura_add_fuzzer(fuzz_api_request SOURCES fuzz_api_request.cpp LIBRARIES aura_api)
if(TARGET fuzz_api_request)
  target_compile_definitions(fuzz_api_request PRIVATE AURA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
