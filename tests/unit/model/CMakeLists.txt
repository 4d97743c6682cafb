# Unit tests of the model client, against a protocol-faithful local server (Boost.Beast).
aura_add_test(test_model
  SOURCES
    fake_openai_server.cpp
    test_codec.cpp
    test_endpoint_config.cpp
    test_chat_request.cpp
    test_chat_response.cpp
    test_chat_client.cpp
    test_model_service.cpp
  LIBRARIES aura_model Boost::headers Threads::Threads spdlog::spdlog aura_opencv)
