# The protocol server: the control socket (REP, JSON requests) and the stream socket (PUB, patches
# and events) over ZeroMQ; docs/protocol.md is the contract.
add_library(gridscan_protocol_server STATIC control_handler.cpp control_server.cpp curve_authenticator.cpp
                                            socket_binding.cpp stream_publisher.cpp)
target_include_directories(gridscan_protocol_server SYSTEM PUBLIC ${CPPZMQ_INCLUDE_DIR})
target_link_libraries(gridscan_protocol_server PUBLIC gridscan_patch_store gridscan_daemon_config
                      PkgConfig::ZMQ nlohmann_json::nlohmann_json)
