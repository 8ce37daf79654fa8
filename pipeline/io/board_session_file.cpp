#include "pipeline/io/board_session_file.h"

#include <algorithm>
#include <set>
#include <span>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/model_json.h"
#include "pipeline/io/png_image.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "gridscan-board-session";
constexpr int kVersion = 1;
constexpr const char* kIndexName = "session.json";
constexpr const char* kWhiteName = "white.png";

bool plainName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

}  // namespace

void writeBoardSessionIndex(const fs::path& dir, const BoardSessionIndex& index) {
  const Json document = {{"format", kFormat},
                         {"version", kVersion},
                         {"board",
                          {{"corners_x", index.board.corners_x},
                           {"corners_y", index.board.corners_y},
                           {"square_mm", index.board.square_mm}}},
                         {"views", index.views}};
  fs::create_directories(dir);
  writeFileAtomically(dir / kIndexName, document.dump(2) + "\n");
}

void writeBoardView(const fs::path& dir, const FrameSet& frames, const FrameImage& white,
                    const std::function<void(const fs::path&)>& extra) {
  writeFrameSet(dir, frames, [&](const fs::path& staging) {
    std::visit([&](const auto& image) { writePng(staging / kWhiteName, image); }, white);
    if (extra) extra(staging);
  });
}

BoardSessionIndex readBoardSessionIndex(const fs::path& dir) {
  const fs::path path = dir / kIndexName;
  const std::string what = path.string();
  const Json document = parseJson(readFile(path, 1 << 20, "a session.json"), what);
  JsonFields root(document, what, "");
  root.formatVersion(kFormat, kVersion, kVersion);
  BoardSessionIndex index;
  JsonFields board = root.object("board");
  index.board.corners_x = int(board.integer("corners_x", 2, 1000));
  index.board.corners_y = int(board.integer("corners_y", 2, 1000));
  index.board.square_mm = board.number("square_mm");
  if (!(index.board.square_mm > 0))
    board.fail("square_mm", "must be positive, got " + std::to_string(index.board.square_mm));
  board.finish();
  const Json& views = root.array("views");
  if (views.empty()) root.fail("views", "no views");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::string field = "views[" + std::to_string(i) + "]";
    if (!views[i].is_string()) root.fail(field, "expected a directory name");
    const std::string name = views[i].get<std::string>();
    if (!plainName(name)) root.fail(field, "\"" + name + "\" is not a plain directory name");
    if (!seen.insert(name).second) root.fail(field, "\"" + name + "\" appears twice");
    index.views.push_back(name);
  }
  root.finish();
  return index;
}

BoardViewFrames readBoardView(const fs::path& dir) {
  BoardViewFrames view{readFrameSet(dir), {}};
  const fs::path path = dir / kWhiteName;
  const std::string what = path.string();
  const bool eight = view.frames.bit_depth == 8;
  const std::size_t raw = std::size_t(view.frames.width()) * std::size_t(view.frames.height());
  const std::string file = readFile(path, 2 * raw * (eight ? 1 : 2) + (1 << 20), "a white PNG");
  const std::span<const std::uint8_t> bytes = asBytes(file);
  const PngHeader header = readPngHeader(bytes, what);
  if (header.width != std::uint32_t(view.frames.width()) ||
      header.height != std::uint32_t(view.frames.height()))
    throw Error(what + ": the image is " + std::to_string(header.width) + "x" +
                std::to_string(header.height) + ", the frames are " +
                std::to_string(view.frames.width()) + "x" + std::to_string(view.frames.height()));
  view.white = eight ? FrameImage(decodePng8(bytes, what)) : FrameImage(decodePng16(bytes, what));
  return view;
}

}  // namespace gridscan
