add_subdirectory(acquisition)
add_subdirectory(config)
add_subdirectory(store)
