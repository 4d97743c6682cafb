aura_add_test(test_eval
  SOURCES
    test_adversaries.cpp
    test_alternatives.cpp
    test_ascore.cpp
    test_baselines.cpp
    test_decisions.cpp
    test_intent.cpp
    test_parameters.cpp
    test_plot_report.cpp
    test_properties.cpp
    test_track.cpp
  LIBRARIES aura_eval aura_opencv)
