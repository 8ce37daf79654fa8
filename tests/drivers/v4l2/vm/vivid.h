// What the tests inside the VM need beside the backend: vivid's own controls, v4l2-ctl's view of
// the device, the open file descriptors, and a check of vivid's test pattern.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/frame.h"

namespace gridscan::testing::vivid {

// vivid (modprobe vivid n_devs=1 node_types=0x101, tests/drivers/v4l2/vm/guest.sh): a capture
// node, and an output node that is no camera.
inline constexpr const char* kCapture = "/dev/video0";
inline constexpr const char* kOutput = "/dev/video1";

// vivid's private controls (VIVID_CID_CUSTOM_BASE + n, as v4l2-ctl --list-ctrls lists them).
inline constexpr std::uint32_t kOsdTextMode = 0x00f0f001;  // 0: all, 2: none
inline constexpr std::uint32_t kTestPattern = 0x00f0f000;  // 0: 75% colour bars, 5: 100% black
inline constexpr std::uint32_t kInjectBufferError = 0x00f0f042;
inline constexpr std::uint32_t kPercentDroppedBuffers = 0x00f0f040;

// Sets a control through a node of its own, as another program would while the camera streams.
void setControl(std::uint32_t id, std::int32_t value);

// Selects vivid's input: 0 is its webcam (discrete sizes, no cropping), 3 its HDMI input (crops).
void setInput(int index);

// v4l2-ctl's output for `arguments` (the device is kCapture); fails the test when it fails.
std::string v4l2Ctl(const std::string& arguments);

// Whether the frame shows vivid's default pattern, 75% colour bars: 8 bars, each of one luma,
// brighter to darker from left to right (white, yellow, cyan, green, magenta, red, blue, black).
// Checked below the text vivid writes at the top. Empty when it does; otherwise what is wrong.
std::string colourBarProblem(const drivers::Frame& frame);

// Unbinds vivid's platform device, as if it were unplugged.
void unbindVivid();
// Binds it again and waits until kCapture is back; false if it does not come.
bool bindVivid();

}  // namespace gridscan::testing::vivid
