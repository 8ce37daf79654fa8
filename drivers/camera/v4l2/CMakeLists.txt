# The V4L2 backend: Video4Linux2 capture devices (UVC webcams, sensor drivers, vivid). It needs only
# the kernel's headers.
gridscan_backend(gridscan_camera_v4l2)
