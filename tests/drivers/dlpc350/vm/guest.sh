# The guest script of the DLPC350 VM test (tests/CMakeLists.txt runs it with tests/vm/vm-run):
# dummy_hcd's UDC, configfs for the gadget the tests make (usb_gadget.h), usbhid so that the
# backend must take the device from the kernel's hid driver, then the tests.
modprobe dummy_hcd && modprobe libcomposite && modprobe usb_f_hid && modprobe usbhid || exit 3
mount -t configfs none /sys/kernel/config || exit 3
[ -e /sys/class/udc/dummy_udc.0 ] || { echo "guest: dummy_hcd made no UDC"; exit 3; }
test_projector_dlpc350_vm --gtest_color=no
