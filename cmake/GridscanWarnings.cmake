# Warning and sanitizer flags, applied to every gridscan target through gridscan_options.
add_library(gridscan_options INTERFACE)
target_compile_options(gridscan_options INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug 105329,
# a false positive fixed in GCC 13), so that one warning is off.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(gridscan_options INTERFACE -Wno-restrict)
endif()
if(GRIDSCAN_WERROR)
  target_compile_options(gridscan_options INTERFACE -Werror)
endif()
if(GRIDSCAN_SANITIZE)
  target_compile_options(gridscan_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(gridscan_options INTERFACE -fsanitize=address,undefined)
endif()
