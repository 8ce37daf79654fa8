# The DLPC350 backend: a DLP LightCrafter 4500 over USB HID, through libusb-1.0.
gridscan_backend(gridscan_projector_dlpc350 LIBRARIES PkgConfig::LIBUSB)
