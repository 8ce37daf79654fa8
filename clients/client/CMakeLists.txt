# The C++ client library of gridscand's protocol (docs/protocol.md).
add_library(gridscan_client STATIC client.cpp)
target_include_directories(gridscan_client SYSTEM PUBLIC ${CPPZMQ_INCLUDE_DIR})
# gridscan_daemon_config for the CURVE key files, read as the daemon reads its own.
target_link_libraries(gridscan_client PUBLIC gridscan_pipeline PkgConfig::ZMQ
                      nlohmann_json::nlohmann_json PRIVATE gridscan_daemon_config)
