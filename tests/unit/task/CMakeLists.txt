aura_add_test(test_task
  SOURCES test_expression.cpp test_tasks.cpp test_interventions.cpp
  LIBRARIES aura_task nlohmann_json::nlohmann_json)
