# The guest script of the GPIO VM test (tests/CMakeLists.txt runs it with tests/vm/vm-run
# --gpio-sim yes): a gpio-sim chip of one bank of 8 lines, line 5 named projector-trigger, then
# the tests (tests/drivers/gpio/vm/gpio_sim.h says what they expect).
modprobe gpio-sim || exit 3
mount -t configfs none /sys/kernel/config || exit 3
chip=/sys/kernel/config/gpio-sim/chip0
mkdir "$chip" "$chip/bank0" "$chip/bank0/line5" || exit 3
echo 8 >"$chip/bank0/num_lines" && echo projector-trigger >"$chip/bank0/line5/name" &&
  echo 1 >"$chip/live" || exit 3
[ -e "/dev/$(cat "$chip/bank0/chip_name")" ] || { echo "guest: gpio-sim made no gpiochip"; exit 3; }
test_projector_gpio_vm --gtest_color=no
