aura_add_test(test_task
  SOURCES test_expression.cpp test_tasks.cpp test_interventions.cpp test_broken_tasks.cpp test_yaml_profile.cpp test_owners.cpp workflow_config_test.cpp test_messages.cpp test_skill_gates.cpp
  LIBRARIES aura_task aura_action nlohmann_json::nlohmann_json)
