# PatchStore: patches spooled to a state directory as .gsp files, bounded in bytes and count.
add_library(gridscan_patch_store STATIC patch_store.cpp)
target_link_libraries(gridscan_patch_store PUBLIC gridscan_pipeline)
