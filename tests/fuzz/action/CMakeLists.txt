aura_add_fuzzer(fuzz_prog_parser
  SOURCES fuzz_prog_parser.cpp
  LIBRARIES aura_action)

aura_add_fuzzer(fuzz_rtde_decoder
  SOURCES fuzz_rtde_decoder.cpp
  LIBRARIES aura_action)
