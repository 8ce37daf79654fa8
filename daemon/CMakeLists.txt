add_subdirectory(acquisition)
add_subdirectory(config)
