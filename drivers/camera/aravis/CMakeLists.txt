# The Aravis backend: GigE Vision and USB3 Vision cameras.
gridscan_backend(gridscan_camera_aravis LIBRARIES PkgConfig::ARAVIS)
