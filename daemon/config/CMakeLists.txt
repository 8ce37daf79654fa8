# gridscand's configuration: TOML (toml11) over the embedded default, validated key by key.
add_library(gridscan_daemon_config STATIC daemon_config.cpp endpoint.cpp curve_key_file.cpp)
target_link_libraries(gridscan_daemon_config PUBLIC gridscan_pipeline
                      PRIVATE nlohmann_json::nlohmann_json PkgConfig::ZMQ)
