aura_add_test(test_twin SOURCES test_script.cpp test_performer.cpp test_render_source.cpp LIBRARIES aura_twin aura_eval)
