// Board capture sessions: the scene, the views' truth, the white frame and the sequence check.
#include <gtest/gtest.h>

#include <variant>

#include "sim/board_session.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "tests/support/error_text.h"

namespace gridscan::sim {
namespace {

TEST(BoardSession, ViewsSeeTheWholeBoardWithItsTruth) {
  const Scene scene = namedScene("board-session:poses=3");
  ASSERT_EQ(scene.views.size(), 3u);
  const RigSpec rig = withSensor(RigSpec(), 160, 128);
  const RigModel model = rig.model();
  for (int view = 0; view < 3; ++view) {
    const BoardViewRenderer renderer(rig, scene, view);
    const BoardViewRender render = renderer.render(boardSessionSequence(), 5);
    ASSERT_EQ(render.truth.camera.size(), 80u);  // 10 x 8 inner corners
    // The scene keeps camera-to-world, the inverse of the pose, so the truth is the pose after a
    // round trip through two inversions: equal within double rounding.
    EXPECT_NEAR(
        render.truth.board_to_camera.translation.z(),
        boardSessionPoses(BoardSessionSpec{{11, 9, 10, 0.3, 0.85}, 10, 3, 400})[std::size_t(view)]
            .translation.z(),
        1e-9);
    for (std::size_t i = 0; i < render.truth.camera.size(); ++i) {
      const Eigen::Vector2d& c = render.truth.camera[i];
      EXPECT_TRUE(c.x() > 0 && c.y() > 0 && c.x() < 159 && c.y() < 127) << "corner " << i;
      const Eigen::Vector2d& p = render.truth.projector[i];
      EXPECT_TRUE(p.x() > 0 && p.y() > 0 && p.x() < 911 && p.y() < 1139) << "corner " << i;
    }
    const Image8& white = std::get<Image8>(render.white);
    EXPECT_EQ(white.width(), 160);
    EXPECT_EQ(white.height(), 128);
    EXPECT_EQ(int(render.frames.frames.size()), boardSessionSequence().count());
  }
}

TEST(BoardSession, NeedsBothOrientationsAndABoard) {
  const Scene scene = namedScene("board-session:poses=1");
  const BoardViewRenderer renderer(withSensor(RigSpec(), 64, 48), scene, 0);
  EXPECT_CONTAINS(testing::errorOf([&] { renderer.render(PatternSequence(), 1); }),
                  "must have both fringe orientations (orient=vh)");
  EXPECT_CONTAINS(testing::errorOf([&] { BoardViewRenderer(RigSpec(), namedScene("plane"), 0); }),
                  "holds no checkerboard");
  EXPECT_CONTAINS(testing::errorOf([] { namedScene("board-session:poses=0"); }),
                  "poses: expected an integer in 1..1000");
}

}  // namespace
}  // namespace gridscan::sim
