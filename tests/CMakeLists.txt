# One GoogleTest binary per folder under test, built where what it tests is built; its ctest label
# is the folder (ctest -L drivers/sim).
include(GoogleTest)

# gridscan_test_suite(<name> <folder> [OWN_NETWORK] [IN_VM] [LINK <target>...]
#                     [SUPPORT <tests/support source>...] [BACKENDS <backend>...]
#                     [RUNS <program target>...] [SOURCES <glob>])
# SOURCES: which of the folder's sources, a glob (*.cpp unless told).
# RUNS: the programs the tests start (gridscan, gridscan-simcam); they are built first, and
# test_environment.h finds them. That file's source is generated per test program, the one source
# that holds the build's paths.
# OWN_NETWORK: each test runs in a network namespace of its own (support/run-in-own-network), so
# that GigE Vision devices outside the test cannot answer on its 127.0.0.1. gtest_discover_tests
# takes the target's CROSSCOMPILING_EMULATOR as the launcher of both the listing and the tests.
# IN_VM: the tests run inside a VM (tests/vm/vm-run), not here, so ctest does not list them; a vm
# test runs the program.
function(gridscan_test_suite name folder)
  cmake_parse_arguments(arg "OWN_NETWORK;IN_VM" "SOURCES" "LINK;SUPPORT;BACKENDS;RUNS" ${ARGN})
  if(NOT arg_SOURCES)
    set(arg_SOURCES *.cpp)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${arg_SOURCES})
  list(TRANSFORM arg_SUPPORT PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/support/)

  set(test_tmp ${CMAKE_CURRENT_BINARY_DIR}/tmp)
  set(test_simcam "")
  set(test_cli "")
  set(test_daemon "")
  set(test_arv_camera_test "${ARV_CAMERA_TEST_EXECUTABLE}")
  if(NOT test_arv_camera_test)
    set(test_arv_camera_test "")
  endif()
  set(test_arv_fake_gv_camera "${ARV_FAKE_GV_CAMERA_EXECUTABLE}")
  if(NOT test_arv_fake_gv_camera)
    set(test_arv_fake_gv_camera "")
  endif()
  if(gridscan-simcam IN_LIST arg_RUNS)
    set(test_simcam "$<TARGET_FILE:gridscan-simcam>")
  endif()
  if(gridscan IN_LIST arg_RUNS)
    set(test_cli "$<TARGET_FILE:gridscan>")
  endif()
  if(gridscand IN_LIST arg_RUNS)
    set(test_daemon "$<TARGET_FILE:gridscand>")
  endif()
  set(environment ${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cpp)
  configure_file(support/test_environment.cpp.in ${environment}.in @ONLY)
  file(GENERATE OUTPUT ${environment} INPUT ${environment}.in)

  add_executable(${name} ${sources} ${arg_SUPPORT} ${environment})
  target_link_libraries(${name} PRIVATE ${arg_LINK} gridscan_pipeline GTest::gtest GTest::gtest_main)
  if(arg_BACKENDS)
    gridscan_link_backends(${name} ${arg_BACKENDS})
  endif()
  if(arg_RUNS)
    add_dependencies(${name} ${arg_RUNS})
  endif()
  if(arg_OWN_NETWORK)
    set_property(TARGET ${name} PROPERTY CROSSCOMPILING_EMULATOR
                                         ${CMAKE_CURRENT_SOURCE_DIR}/support/run-in-own-network)
  endif()
  if(NOT arg_IN_VM)
    gtest_discover_tests(${name} PROPERTIES LABELS ${folder} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# The pipeline-only build (the arm64 cross build, whose tests run under qemu-aarch64, 10 to 50 times
# slower than the host): the decoder's tests alone, which are what differs between architectures.
# None of them reads or writes PNG, which that build cannot link (cmake/GridscanDependencies.cmake).
if(GRIDSCAN_PIPELINE_ONLY)
  if(NOT TARGET gridscan_sim)
    message(FATAL_ERROR "GRIDSCAN_PIPELINE_ONLY: the decoder's tests render on the simulator, and "
                        "Embree 3 for the target (libembree-dev:arm64) was not found")
  endif()
  gridscan_test_suite(test_pipeline_decode pipeline SOURCES test_decode*.cpp LINK gridscan_sim)
  return()
endif()

# Tests against real kernel drivers in a QEMU VM (tests/vm/vm-run): the release preset runs them.
option(GRIDSCAN_VM_TESTS "Run the tests that boot a QEMU VM on Debian's kernel (label vm)" OFF)
if(GRIDSCAN_VM_TESTS)
  foreach(tool qemu-system-x86_64 busybox cpio depmod v4l2-ctl debootstrap mkfs.ext4)
    string(MAKE_C_IDENTIFIER "VM_TOOL_${tool}" variable)
    find_program(${variable} ${tool})
    if(NOT ${variable})
      message(FATAL_ERROR "GRIDSCAN_VM_TESTS is ON but ${tool} was not found (scripts/install-deps "
                          "installs it; or configure with -DGRIDSCAN_VM_TESTS=OFF)")
    endif()
  endforeach()
endif()

# gridscan_cli_backends(<test target>): the device backends `gridscan` links in this build, by
# their URI names, as GRIDSCAN_CLI_CAMERA_BACKENDS and GRIDSCAN_CLI_PROJECTOR_BACKENDS ("aravis,
# sim, v4l2"), so that a test of `gridscan devices` checks that the program has exactly those.
function(gridscan_cli_backends target)
  set(cameras)
  set(projectors)
  if(GRIDSCAN_WITH_ARAVIS)
    list(APPEND cameras aravis)
  endif()
  if(GRIDSCAN_WITH_V4L2)
    list(APPEND cameras v4l2)
  endif()
  if(GRIDSCAN_WITH_GPIO)
    list(APPEND projectors gpio)
  endif()
  if(GRIDSCAN_WITH_DLPC350)
    list(APPEND projectors dlpc350)
  endif()
  if(GRIDSCAN_WITH_SIMULATOR)
    list(APPEND cameras sim)
    list(APPEND projectors sim simcam)
  endif()
  list(SORT cameras)
  list(SORT projectors)
  list(JOIN cameras ", " cameras)
  list(JOIN projectors ", " projectors)
  target_compile_definitions(${target} PRIVATE "GRIDSCAN_CLI_CAMERA_BACKENDS=\"${cameras}\""
                                               "GRIDSCAN_CLI_PROJECTOR_BACKENDS=\"${projectors}\"")
endfunction()

# The layering check and its own test (a planted upward include must fail).
find_program(PYTEST_EXECUTABLE NAMES pytest-3 pytest)
if(PYTEST_EXECUTABLE)
  add_test(NAME scripts.check_layers_tree COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers)
  add_test(NAME scripts.check_layers_rules
           COMMAND ${PYTEST_EXECUTABLE} -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_check_layers.py)
  set_tests_properties(scripts.check_layers_tree scripts.check_layers_rules PROPERTIES
                       LABELS scripts ENVIRONMENT
                       "GRIDSCAN_CHECK_LAYERS=${PROJECT_SOURCE_DIR}/scripts/check-layers")
else()
  message(WARNING "pytest not found: the layering check's own test is not registered")
endif()

# systemd/'s files, checked by systemd's own tools (label systemd).
find_program(SYSTEMD_ANALYZE_EXECUTABLE systemd-analyze)
if(SYSTEMD_ANALYZE_EXECUTABLE)
  set(check ${CMAKE_CURRENT_SOURCE_DIR}/systemd/check-systemd-files)
  add_test(NAME systemd.unit_verifies_clean
           COMMAND ${check} verify ${PROJECT_BINARY_DIR}/systemd/gridscand.service)
  add_test(NAME systemd.sysusers_makes_the_user
           COMMAND ${check} sysusers ${PROJECT_SOURCE_DIR}/systemd/sysusers.conf)
  set_tests_properties(systemd.unit_verifies_clean systemd.sysusers_makes_the_user
                       PROPERTIES LABELS systemd)
  if(NOT CMAKE_CROSSCOMPILING)  # it runs the installed gridscand --check-config
    add_test(NAME systemd.install_puts_the_files_where_the_unit_looks
             COMMAND ${check} install ${PROJECT_BINARY_DIR}
                     ${PROJECT_BINARY_DIR}/systemd/gridscand.service)
    set_tests_properties(systemd.install_puts_the_files_where_the_unit_looks
                         PROPERTIES LABELS systemd)
  endif()
else()
  message(WARNING "systemd-analyze not found: the systemd files' tests are not registered")
endif()
if(GRIDSCAN_VM_TESTS)
  # The installed unit under a real systemd: Debian booted in the VM harness with gridscand
  # installed, started, scanned, hung and stopped there (docs/systemd.md, "Tests"). The first run
  # builds the Debian root (debootstrap, as root); later runs take it from the VM cache.
  add_test(NAME vm.systemd_unit
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd/vm/run ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/vm/systemd)
  set_tests_properties(vm.systemd_unit PROPERTIES LABELS vm TIMEOUT 1800)
endif()

gridscan_test_suite(test_drivers drivers LINK gridscan_drivers)
gridscan_test_suite(test_daemon_config daemon/config LINK gridscan_daemon_config
                    nlohmann_json::nlohmann_json PkgConfig::ZMQ)
gridscan_test_suite(test_patch_store daemon/store LINK gridscan_patch_store)

# A program built without an optional part carries none of its library: a rig's gridscan without
# the simulator has no ray tracer, without the Aravis backend no Aravis.
set(left_out)
if(NOT GRIDSCAN_WITH_SIMULATOR)
  list(APPEND left_out embree)
endif()
if(NOT GRIDSCAN_WITH_ARAVIS)
  list(APPEND left_out aravis)
endif()
if(NOT GRIDSCAN_WITH_GPIO)
  list(APPEND left_out gpiod)
endif()
if(NOT GRIDSCAN_WITH_DLPC350 AND NOT GRIDSCAN_WITH_ARAVIS)
  list(APPEND left_out libusb)  # Aravis loads it too
endif()
if(left_out)
  add_test(NAME programs.gridscan_carries_no_left_out_library
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-program-links $<TARGET_FILE:gridscan>
                   ${left_out})
  set_tests_properties(programs.gridscan_carries_no_left_out_library PROPERTIES LABELS programs)
endif()

if(NOT TARGET gridscan_sim)
  message(STATUS "Embree not found: the tests that measure against the simulator are not built")
  return()
endif()

gridscan_test_suite(test_pipeline pipeline LINK gridscan_sim gridscan_alignment gridscan_opencv
                    nlohmann_json::nlohmann_json)
gridscan_test_suite(test_sim sim LINK gridscan_sim)
gridscan_test_suite(test_calib calib LINK gridscan_calib gridscan_sim gridscan_opencv)

if(GRIDSCAN_WITH_SIMULATOR)
  gridscan_test_suite(test_sim_devices drivers/sim SUPPORT frame_check.cpp
                      BACKENDS gridscan_sim_devices)
  gridscan_test_suite(test_clients clients LINK gridscan_client gridscan_protocol_server
                      nlohmann_json::nlohmann_json SUPPORT cli_run.cpp
                      RUNS gridscan)
  gridscan_cli_backends(test_clients)
  gridscan_test_suite(test_acquisition daemon/acquisition LINK gridscan_acquisition
                      SUPPORT frame_check.cpp BACKENDS gridscan_sim_devices)
  # gridscand on the simulated rig through real sockets: its protocol, the C++ client and the CLI,
  # the spool across a SIGTERM, sd_notify through a NOTIFY_SOCKET the test binds.
  gridscan_test_suite(test_gridscand daemon/gridscand LINK gridscan_client gridscan_sim
                      SUPPORT child_process.cpp cli_run.cpp RUNS gridscand gridscan)

  # The Python package (clients/python), with pytest on the system python: not installed, but
  # imported from the source tree through PYTHONPATH. Its reader is checked against the C++ one
  # through gsp_tool, and its client against a live gridscand on the simulated rig.
  add_executable(gridscan-test-gsp-tool clients/python/gsp_tool.cpp)
  target_link_libraries(gridscan-test-gsp-tool PRIVATE gridscan_sim nlohmann_json::nlohmann_json)
  if(CMAKE_CROSSCOMPILING)
    # pytest starts gridscand and gsp_tool itself, with no CROSSCOMPILING_EMULATOR in between.
    message(STATUS "Cross-compiling: the Python package's tests are not registered")
  elseif(PYTEST_EXECUTABLE)
    foreach(suite gsp client protocol_example install)
      add_test(NAME clients.python.${suite}
               COMMAND ${PYTEST_EXECUTABLE} -q -p no:cacheprovider
                       ${CMAKE_CURRENT_SOURCE_DIR}/clients/python/test_${suite}.py)
      set(environment "PYTHONPATH=${PROJECT_SOURCE_DIR}/clients/python"
                      "GRIDSCAND=$<TARGET_FILE:gridscand>"
                      "GRIDSCAN_GSP_TOOL=$<TARGET_FILE:gridscan-test-gsp-tool>"
                      "GRIDSCAN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/python-${suite}"
                      "GRIDSCAN_PROTOCOL_DOC=${PROJECT_SOURCE_DIR}/docs/protocol.md")
      set_tests_properties(clients.python.${suite} PROPERTIES LABELS clients TIMEOUT 900
                                                              ENVIRONMENT "${environment}")
    endforeach()
  else()
    message(WARNING "pytest not found: the Python package's tests are not registered")
  endif()
endif()

if(GRIDSCAN_WITH_ARAVIS)
  gridscan_test_suite(test_camera_aravis drivers/aravis OWN_NETWORK BACKENDS gridscan_camera_aravis)
endif()

if(GRIDSCAN_WITH_V4L2)
  gridscan_test_suite(test_camera_v4l2 drivers/v4l2 BACKENDS gridscan_camera_v4l2)
endif()
if(GRIDSCAN_WITH_V4L2 AND GRIDSCAN_VM_TESTS)
  # Every V4L2 test against vivid, in one VM boot; v4l2-ctl cross-checks the backend there.
  gridscan_test_suite(test_camera_v4l2_vm drivers/v4l2/vm IN_VM BACKENDS gridscan_camera_v4l2)
  add_test(NAME vm.v4l2_vivid
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/vm-run
                   --guest ${CMAKE_CURRENT_SOURCE_DIR}/drivers/v4l2/vm/guest.sh
                   --program $<TARGET_FILE:test_camera_v4l2_vm> --program ${VM_TOOL_v4l2_ctl}
                   --module vivid --work ${CMAKE_CURRENT_BINARY_DIR}/vm/v4l2 --timeout 600)
  set_tests_properties(vm.v4l2_vivid PROPERTIES LABELS vm TIMEOUT 900)
endif()

if(GRIDSCAN_WITH_GPIO)
  gridscan_test_suite(test_projector_gpio drivers/gpio BACKENDS gridscan_projector_gpio)
endif()
if(GRIDSCAN_WITH_GPIO AND GRIDSCAN_VM_TESTS)
  # The GPIO backend against gpio-sim (built for the VM's kernel by tests/vm/build-gpio-sim), in a
  # boot of its own: a real gpiochip whose lines the tests read and drive from the simulator's side.
  gridscan_test_suite(test_projector_gpio_vm drivers/gpio/vm IN_VM LINK PkgConfig::GPIOD
                      BACKENDS gridscan_projector_gpio)
  add_test(NAME vm.gpio_sim
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/vm-run
                   --guest ${CMAKE_CURRENT_SOURCE_DIR}/drivers/gpio/vm/guest.sh
                   --program $<TARGET_FILE:test_projector_gpio_vm> --gpio-sim yes
                   --work ${CMAKE_CURRENT_BINARY_DIR}/vm/gpio --timeout 600)
  set_tests_properties(vm.gpio_sim PROPERTIES LABELS vm TIMEOUT 900)
endif()

if(GRIDSCAN_WITH_DLPC350)
  gridscan_test_suite(test_projector_dlpc350 drivers/dlpc350 BACKENDS gridscan_projector_dlpc350)
endif()
if(GRIDSCAN_WITH_DLPC350 AND GRIDSCAN_VM_TESTS)
  # The DLPC350 backend against a USB device of the VM's kernel: dummy_hcd and a configfs HID
  # gadget 0451:6401, whose firmware side fake-dlpc350 plays and records, in a boot of its own.
  add_executable(fake-dlpc350 drivers/dlpc350/vm/firmware/fake_dlpc350.cpp)
  gridscan_test_suite(test_projector_dlpc350_vm drivers/dlpc350/vm IN_VM
                      SUPPORT child_process.cpp BACKENDS gridscan_projector_dlpc350)
  target_compile_definitions(test_projector_dlpc350_vm
                             PRIVATE "GRIDSCAN_FAKE_DLPC350=\"$<TARGET_FILE:fake-dlpc350>\"")
  add_dependencies(test_projector_dlpc350_vm fake-dlpc350)
  add_test(NAME vm.dlpc350_gadget
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/vm-run
                   --guest ${CMAKE_CURRENT_SOURCE_DIR}/drivers/dlpc350/vm/guest.sh
                   --program $<TARGET_FILE:test_projector_dlpc350_vm>
                   --program $<TARGET_FILE:fake-dlpc350>
                   --module dummy_hcd --module libcomposite --module usb_f_hid --module usbhid
                   --work ${CMAKE_CURRENT_BINARY_DIR}/vm/dlpc350 --timeout 600)
  set_tests_properties(vm.dlpc350_gadget PROPERTIES LABELS vm TIMEOUT 900)
endif()

if(TARGET gridscan-simcam)
  # gridscan-simcam through the Aravis backend, and the acquisition library through both.
  gridscan_test_suite(test_simcam tools/simcam OWN_NETWORK LINK gridscan_acquisition
                      SUPPORT frame_check.cpp child_process.cpp simcam_process.cpp simcam_frames.cpp
                      BACKENDS gridscan_camera_aravis gridscan_sim_devices RUNS gridscan-simcam)
  add_test(NAME tools.simcam.a_stray_device_cannot_answer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/simcam/stray_device_test.sh
                   ${CMAKE_CURRENT_SOURCE_DIR}/support/run-in-own-network
                   $<TARGET_FILE:test_simcam> $<TARGET_FILE:gridscan-simcam>)
  set_tests_properties(tools.simcam.a_stray_device_cannot_answer PROPERTIES LABELS tools/simcam)
  # `gridscan devices` against a gridscan-simcam: a GigE suite like test_simcam (the same lock on
  # 127.0.0.1), kept apart from test_clients, which needs no device and no Aravis.
  gridscan_test_suite(test_clients_gige clients/gige OWN_NETWORK LINK gridscan_sim PkgConfig::ARAVIS
                      nlohmann_json::nlohmann_json
                      SUPPORT cli_run.cpp child_process.cpp simcam_process.cpp
                      RUNS gridscan gridscan-simcam)
  gridscan_cli_backends(test_clients_gige)
  # `make demo`'s script end to end (gridscan-simcam, gridscand through Aravis, the CLI), at a
  # small sensor, its summary checked against the simulator's truth.
  add_test(NAME scripts.demo_scans_8_views_through_gridscand
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/demo_test.sh
                   ${CMAKE_CURRENT_SOURCE_DIR}/support/run-in-own-network
                   ${PROJECT_SOURCE_DIR}/scripts/demo $<TARGET_FILE_DIR:gridscan>
                   ${CMAKE_CURRENT_BINARY_DIR}/tmp/demo)
  set_tests_properties(scripts.demo_scans_8_views_through_gridscand PROPERTIES LABELS scripts
                       TIMEOUT 600)
endif()
