# Device backends: one folder and one static library each, which registers its devices with the
# factory (drivers/backend_registration.h). Nothing in a program refers to a registration, so a
# program links each backend it asks for whole; that also makes the program's backends exactly
# those it asks for.

# gridscan_backend(<target> [LIBRARIES <lib>...]): the backend in the current folder, from its
# .cpp files, linking gridscan_drivers and its own libraries privately.
function(gridscan_backend target)
  cmake_parse_arguments(arg "" "" "LIBRARIES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(${target} STATIC ${sources})
  target_link_libraries(${target} PUBLIC gridscan_drivers PRIVATE ${arg_LIBRARIES})
endfunction()

# gridscan_link_backends(<target> <backend>...): links the named backends whole into <target>.
# Naming a backend this configuration does not build is an error, so that a program never lacks
# one silently.
function(gridscan_link_backends target)
  foreach(backend IN LISTS ARGN)
    if(NOT TARGET ${backend})
      message(FATAL_ERROR "${target} asks for backend ${backend}, which this configuration does "
                          "not build")
    endif()
    target_link_libraries(${target} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${backend}>")
  endforeach()
endfunction()

# gridscan_link_hardware_backends(<target>): every hardware backend this configuration builds,
# for the programs that open whatever device a user names (gridscan, gridscand).
function(gridscan_link_hardware_backends target)
  if(GRIDSCAN_WITH_ARAVIS)
    gridscan_link_backends(${target} gridscan_camera_aravis)
  endif()
  if(GRIDSCAN_WITH_V4L2)
    gridscan_link_backends(${target} gridscan_camera_v4l2)
  endif()
  if(GRIDSCAN_WITH_GPIO)
    gridscan_link_backends(${target} gridscan_projector_gpio)
  endif()
  if(GRIDSCAN_WITH_DLPC350)
    gridscan_link_backends(${target} gridscan_projector_dlpc350)
  endif()
endfunction()
