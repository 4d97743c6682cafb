# The media sources (video, image folder, episode, pattern, camera specs) and events.jsonl.
aura_add_test(test_source SOURCES test_frame_source.cpp LIBRARIES aura_source)
