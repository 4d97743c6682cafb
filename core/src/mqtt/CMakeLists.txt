# aura_mqtt: the RAII MQTT client over libmosquitto (Debian libmosquitto-dev) that the
# mqtt monitor plugin and the host's run publisher use.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
find_package(OpenSSL REQUIRED)  # check_tls loads the TLS files as the handshake will
add_library(aura_mqtt STATIC client.cpp)
target_include_directories(aura_mqtt PUBLIC ${PROJECT_SOURCE_DIR}/core/include)
target_link_libraries(aura_mqtt PRIVATE PkgConfig::MOSQUITTO OpenSSL::SSL spdlog::spdlog Threads::Threads)
set_target_properties(aura_mqtt PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(aura_core INTERFACE aura_mqtt)
