# The SDK: the C ABI (plugin.h) and its header-only C++ layer (plugin.hpp). Nothing else.
add_library(aura_sdk INTERFACE)
add_library(Aura::sdk ALIAS aura_sdk)
target_include_directories(aura_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(aura_sdk INTERFACE cxx_std_20)
set_target_properties(aura_sdk PROPERTIES EXPORT_NAME sdk)

include(CMakePackageConfigHelpers)
install(DIRECTORY include/aura DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS aura_sdk EXPORT AuraSDKTargets)
install(EXPORT AuraSDKTargets NAMESPACE Aura:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/AuraSDK)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/AuraSDKConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/AuraSDKConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/AuraSDK
  PATH_VARS AURA_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/AuraSDKConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/AuraSDKConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/AuraSDKConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/AuraPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/AuraSDK)
