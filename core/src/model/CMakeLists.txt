# aura_model: the OpenAI-compatible chat client (libcurl), request building (images as
# JPEG data URLs, structured output), accounting, the record/replay cache, and the JSON POST
# client of the non-chat model services (segmentation, pose).
add_library(aura_model STATIC
  accounting.cpp
  chat_client.cpp
  chat_request.cpp
  chat_response.cpp
  chat_stream.cpp
  codec.cpp
  endpoint_config.cpp
  errors.cpp
  json_post.cpp
  model_service.cpp
  response_cache.cpp)
target_include_directories(aura_model PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_model
  PUBLIC aura_json nlohmann_json::nlohmann_json aura_opencv
  PRIVATE CURL::libcurl spdlog::spdlog Threads::Threads)
target_link_libraries(aura_core INTERFACE aura_model)
