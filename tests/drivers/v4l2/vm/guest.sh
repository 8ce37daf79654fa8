# The guest script of the V4L2 VM test (tests/CMakeLists.txt runs it with tests/vm/vm-run): vivid
# with a capture node (/dev/video0) and an output node (/dev/video1), then the tests.
modprobe vivid n_devs=1 node_types=0x101 || exit 3
[ -e /dev/video0 ] && [ -e /dev/video1 ] || { echo "guest: vivid made no /dev/video0, video1"; exit 3; }
test_camera_v4l2_vm --gtest_color=no
