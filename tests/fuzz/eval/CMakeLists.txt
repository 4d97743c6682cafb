# Track, annotation, decision-log and intent-log parsers on arbitrary bytes.
aura_add_fuzzer(fuzz_eval_inputs SOURCES fuzz_eval_inputs.cpp LIBRARIES aura_eval)
# The study file loader (aura-eval study) on arbitrary bytes.
aura_add_fuzzer(fuzz_study_file SOURCES fuzz_study_file.cpp LIBRARIES aura_eval)
