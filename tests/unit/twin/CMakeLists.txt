# The twin on its own (script, performer, renderer), and as the runtime sees it (its source scheme,
# observe, generated episodes read back by the episode source).
aura_add_test(test_twin SOURCES test_script.cpp test_performer.cpp test_render_source.cpp test_keypoints.cpp test_planned_path.cpp LIBRARIES aura_twin aura_eval)
aura_add_test(test_twin_source SOURCES test_source_runtime.cpp test_person_view.cpp LIBRARIES aura_twin aura_source aura_eval)
