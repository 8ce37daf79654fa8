// client::Subscriber against the daemon's own StreamPublisher over a real ZeroMQ socket (loopback
// TCP, in this process): patches of one camera share one CameraModel, so its ray table is built
// once for the stream and not once a patch.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <optional>
#include <variant>
#include <zmq.hpp>

#include "clients/client/client.h"
#include "daemon/server/stream_publisher.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan::testing {
namespace {

EncodedPatch encodedPatch(std::uint64_t id) {
  const CameraIntrinsics camera{.width = 64,
                                .height = 48,
                                .fx = 80,
                                .fy = 80,
                                .cx = 31.5,
                                .cy = 23.5,
                                .distortion = {.k1 = -0.1}};
  DepthPatch patch(std::make_shared<const CameraModel>(camera));
  for (std::size_t i = 0; i < patch.depth().size(); ++i) patch.depth()[i] = 500.0f + float(i % 9);
  patch.metadata().patch_id = id;
  return encodePatch(patch);
}

// The next patch, skipping events; publishing `ping` events while none comes, so that the
// subscription reaches the publisher (ZeroMQ's slow joiner) before the patches are sent.
std::optional<DepthPatch> nextPatch(client::Subscriber& stream) {
  for (int tries = 0; tries < 200; ++tries)
    if (auto message = stream.next(std::chrono::milliseconds(50)))
      if (auto* patch = std::get_if<DepthPatch>(&*message)) return std::move(*patch);
  return std::nullopt;
}

TEST(Subscriber, PatchesOfOneCameraShareItsModelAfterTheLastIsGone) {
  zmq::context_t context;
  daemon::StreamPublisher publisher(context, {"tcp://127.0.0.1:*"});
  client::Subscriber stream(publisher.endpoints().at(0));
  bool joined = false;
  for (int tries = 0; tries < 200 && !joined; ++tries) {
    publisher.publishEvent({{"event", "ping"}});
    joined = stream.next(std::chrono::milliseconds(50)).has_value();
  }
  ASSERT_TRUE(joined) << "no event reached the subscriber";

  publisher.publishPatch(encodedPatch(1));
  std::weak_ptr<const CameraModel> first_camera;
  {
    const std::optional<DepthPatch> first = nextPatch(stream);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->metadata().patch_id, 1u);
    first_camera = first->cameraPtr();
  }
  EXPECT_FALSE(first_camera.expired()) << "the subscriber let the last patch's camera go";

  publisher.publishPatch(encodedPatch(2));
  const std::optional<DepthPatch> second = nextPatch(stream);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->metadata().patch_id, 2u);
  EXPECT_EQ(second->cameraPtr(), first_camera.lock()) << "the second patch built its own model";
}

}  // namespace
}  // namespace gridscan::testing
