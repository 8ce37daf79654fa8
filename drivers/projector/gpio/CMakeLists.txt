# The GPIO backend: a projector that a wire triggers, through libgpiod 1.6 (the character device's
# v1 interface, as Debian 12 ships it).
gridscan_backend(gridscan_projector_gpio LIBRARIES PkgConfig::GPIOD Threads::Threads)
