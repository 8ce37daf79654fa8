# The Camera and Projector interfaces, the frame types and the factory: no backend's library. Each
# backend is a folder of its own below, behind an option (docs/architecture.md: adding one).
add_library(gridscan_drivers STATIC camera.cpp camera_config.cpp factory.cpp projector.cpp
                                    simulation.cpp stage.cpp)
target_link_libraries(gridscan_drivers PUBLIC gridscan_pipeline)

gridscan_optional_feature(GRIDSCAN_WITH_ARAVIS
  "Build the Aravis camera backend (GigE Vision, USB3 Vision)" ARAVIS_FOUND "aravis-0.8")
if(GRIDSCAN_WITH_ARAVIS)
  add_subdirectory(camera/aravis)
endif()
gridscan_optional_feature(GRIDSCAN_WITH_V4L2
  "Build the V4L2 camera backend (Video4Linux2 capture devices)" GRIDSCAN_HAVE_VIDEODEV2
  "linux/videodev2.h (linux-libc-dev)")
if(GRIDSCAN_WITH_V4L2)
  add_subdirectory(camera/v4l2)
endif()
gridscan_optional_feature(GRIDSCAN_WITH_GPIO
  "Build the GPIO projector backend (a projector that a wire triggers)" GPIOD_FOUND
  "libgpiod (libgpiod-dev)")
if(GRIDSCAN_WITH_GPIO)
  add_subdirectory(projector/gpio)
endif()
gridscan_optional_feature(GRIDSCAN_WITH_DLPC350
  "Build the DLPC350 projector backend (DLP LightCrafter 4500 over USB)" LIBUSB_FOUND
  "libusb-1.0 (libusb-1.0-0-dev)")
if(GRIDSCAN_WITH_DLPC350)
  add_subdirectory(projector/dlpc350)
endif()
if(GRIDSCAN_WITH_SIMULATOR)
  add_subdirectory(sim)
endif()
