#include "calib/lens.h"

namespace gridscan::calib {

IntrinsicBlock toBlock(const CameraIntrinsics& c) {
  const Distortion& d = c.distortion;
  return {c.fx, c.fy, c.cx, c.cy, d.k1, d.k2, d.p1, d.p2, d.k3};
}

CameraIntrinsics fromBlock(const IntrinsicBlock& b, const CameraIntrinsics& like) {
  CameraIntrinsics c = like;
  c.fx = b[0], c.fy = b[1], c.cx = b[2], c.cy = b[3];
  c.distortion = {b[4], b[5], b[6], b[7], b[8]};
  return c;
}

}  // namespace gridscan::calib
