// The built-in scenes, made from a spec "name" or "name:key=value;key=value". In every scene mm,
// and view 0 looks at the subject from about 400 mm.
//   plane            distance=400 tilt=0,0 (degrees about the camera x, y axes) size=400x400
//                    albedo=0.8 views=1 arc=40
//   sphere-on-plane  sim::SphereOnPlane's geometry in the camera frame of view 0; albedo=0.8
//                    views=1 arc=40
//   board            a checkerboard on a plane: cols=9 rows=7 square=15 margin=10 distance=400
//                    tilt=0,0 views=1 arc=40
//   board-session    a board capture session (sim/board_session.h): the board at the origin and
//                    one view per pose; cols=11 rows=9 square=10 dark=0.3 light=0.85 margin=10
//                    distance=400 poses=12
//   part             a machined block on a table (world z up): steps, a chamfer, a through hole,
//                    blind holes and a slot; views=8 elevation=45 (a full turntable)
// views=N > 1 spreads the camera over `arc` degrees about the subject's vertical axis, or for
// `part` around a full turn.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/scene/scene.h"

namespace gridscan::sim {

// Throws gridscan::Error naming an unknown scene (listing the valid names), an unknown key
// (listing that scene's keys) or a bad value.
Scene namedScene(std::string_view spec);
std::vector<std::string> sceneNames();

}  // namespace gridscan::sim
