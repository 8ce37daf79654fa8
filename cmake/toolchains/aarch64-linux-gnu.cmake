# Cross build for aarch64 (arm64) Linux on a Debian x86-64 host: Debian's cross compiler
# (crossbuild-essential-arm64, g++-12-aarch64-linux-gnu) and the arm64 -dev packages installed
# through multiarch (dpkg --add-architecture arm64), so the target's libraries live beside the
# host's in /usr/lib/aarch64-linux-gnu and share /usr/include. scripts/install-deps installs them.
# The programs run under qemu-user (qemu-aarch64); the arm64 preset (CMakePresets.json) uses this
# file.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc-12)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++-12)

# Multiarch puts the target's files under the host's own prefix, so the search is not rerooted;
# CMAKE_LIBRARY_ARCHITECTURE makes find_library and find_package look in
# /usr/lib/aarch64-linux-gnu, never in the host's /usr/lib/x86_64-linux-gnu. pkg-config is told
# the same: the arm64 .pc files and the architecture-independent ones, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
unset(ENV{PKG_CONFIG_PATH})

# Every arm64 program, test listing (gtest_discover_tests) and test runs through qemu-aarch64. The
# interpreter and libc come from the cross toolchain's sysroot (libc6-arm64-cross); the libraries
# that it lacks are found by the arm64 loader in /usr/lib/aarch64-linux-gnu.
find_program(GRIDSCAN_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${GRIDSCAN_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
