# The test suite: unit/<area>, integration/, abi/, e2e/, bench/, fuzz/.
if(AURA_BUILD_TESTS)
  add_library(aura_test_main OBJECT support/catch_main.cpp)
  target_link_libraries(aura_test_main PUBLIC Catch2::Catch2)
  target_include_directories(aura_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

  # The local OpenAI-compatible server (tests/unit/model/fake_openai_server.hpp), compiled
  # once for every test that talks to a model.
  if(TARGET aura_model)
    find_package(OpenSSL REQUIRED)
    add_library(aura_test_openai_server STATIC unit/model/fake_openai_server.cpp unit/model/fake_openai_replies.cpp)
    target_include_directories(aura_test_openai_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/unit/model)
    target_link_libraries(aura_test_openai_server PUBLIC aura_model Boost::headers OpenSSL::SSL OpenSSL::Crypto
                                                         Threads::Threads spdlog::spdlog aura_opencv)
  endif()
endif()

foreach(group unit integration abi e2e bench fuzz fixtures)
  file(GLOB _children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*)
  list(SORT _children)
  foreach(dir IN LISTS _children)
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/CMakeLists.txt)
    add_subdirectory(${group})
  endif()
endforeach()
