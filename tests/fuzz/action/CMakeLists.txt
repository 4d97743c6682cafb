aura_add_fuzzer(fuzz_prog_parser
  SOURCES fuzz_prog_parser.cpp
  LIBRARIES aura_action)
