// `gridscan info FILE.gsp` (a patch file's header, in words, after the whole file is checked) and
// `gridscan export FILE.gsp --format ply|pcd|png` (the patch in a format other tools read).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>

#include "clients/cli/commands.h"
#include "clients/cli/patch_export.h"
#include "pipeline/core/error.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan::cli {
namespace {

// UTC, to the millisecond; 0 (never set) says so.
std::string utcTime(std::int64_t ns) {
  if (ns == 0) return "not recorded";
  const std::time_t seconds = std::time_t(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
  std::snprintf(text + n, sizeof text - n, ".%03lld UTC",
                static_cast<long long>((ns / 1'000'000) % 1000));
  return text;
}

void printInfo(const std::filesystem::path& path) {
  const GspHeader h = readPatchFileHeader(path);
  // The whole file, every checksum and zstd frame and the valid count checked.
  const DepthPatch patch = readPatchFile(path);
  const CameraIntrinsics& c = h.camera;
  const double pixels = double(c.width) * double(c.height);
  std::printf("%s: gridscan patch (.gsp version %d), %ju bytes\n", path.c_str(), kGspVersion,
              std::uintmax_t(std::filesystem::file_size(path)));
  std::printf("  size         %dx%d pixels, %ju points (acquisition ratio e = %.3f)\n", c.width,
              c.height, std::uintmax_t(h.valid_count), double(h.valid_count) / pixels);
  std::printf("  camera       fx %.3f, fy %.3f, cx %.3f, cy %.3f px", c.fx, c.fy, c.cx, c.cy);
  const Distortion& d = c.distortion;
  if (d.isZero())
    std::printf("; no distortion\n");
  else
    std::printf("; distortion k1 %.6g, k2 %.6g, p1 %.6g, p2 %.6g, k3 %.6g\n", d.k1, d.k2, d.p1,
                d.p2, d.k3);
  const Eigen::AngleAxisd turn(h.pose.rotation);
  const Eigen::Vector3d axis = turn.angle() > 0 ? turn.axis() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& t = h.pose.translation;
  std::printf(
      "  pose         camera to world: turned %.3f deg about (%.4f, %.4f, %.4f), camera at "
      "(%.3f, %.3f, %.3f) mm\n",
      turn.angle() * 180 / M_PI, axis.x(), axis.y(), axis.z(), t.x(), t.y(), t.z());
  const PatchMetadata& m = h.metadata;
  std::printf("  acquired     %s; patch %llu, scan %llu, view %u, exposure %g us\n",
              utcTime(m.timestamp_ns).c_str(), static_cast<unsigned long long>(m.patch_id),
              static_cast<unsigned long long>(m.scan_id), m.view, m.exposure_us);
  std::printf("  pattern      %s\n", m.pattern.empty() ? "(not recorded)" : m.pattern.c_str());
  for (const GspChannel& ch : h.channels) {
    std::printf("  channel      %-10s %s, %s, %ju of %ju bytes, CRC-32 %08x",
                gspChannelName(ch.name),
                ch.dtype == GspChannel::Dtype::F32 ? "float32" : "uint16 code",
                ch.encoding == GspChannel::Encoding::Zstd ? "zstd" : "raw",
                std::uintmax_t(ch.bytes), std::uintmax_t(ch.raw_bytes), ch.crc32);
    if (ch.dtype == GspChannel::Dtype::U16)
      std::printf(", depth = %.6g + code * %.6g mm", ch.offset, ch.scale);
    std::printf("\n");
  }
  float lo = INFINITY, hi = -INFINITY;
  const Grid<float>& depth = patch.depth();
  for (std::size_t i = 0; i < depth.size(); ++i)
    if (!std::isnan(depth[i])) lo = std::min(lo, depth[i]), hi = std::max(hi, depth[i]);
  if (h.valid_count > 0)
    std::printf("  depth        %.3f .. %.3f mm (z in the camera frame)\n", lo, hi);
  std::printf(
      "  checked      the header, every payload's CRC-32 and zstd frame, the valid count\n");
}

void exportPatch(const std::filesystem::path& in, const std::string& format,
                 std::optional<std::filesystem::path> out) {
  const DepthPatch patch = readPatchFile(in);
  const std::filesystem::path path =
      out ? *out : std::filesystem::path(in).replace_extension(format);
  if (std::filesystem::weakly_canonical(path) == std::filesystem::weakly_canonical(in))
    throw Error(path.string() + ": the export would overwrite its input");
  writePatchAs(path, patch, format);
  std::printf("%s: %zu points -> %s (%s)\n", in.c_str(), patch.validCount(), path.c_str(),
              format.c_str());
}

}  // namespace

void addFileCommands(CLI::App& app) {
  auto* info = app.add_subcommand("info", "Describe a .gsp patch file: its header, in words");
  static std::filesystem::path info_path;
  info->add_option("file", info_path, "The .gsp file")->required();
  info->callback([] { printInfo(info_path); });

  auto* exporter =
      app.add_subcommand("export", "Write a .gsp patch as PLY mesh, organized PCD or PNG depth");
  static std::filesystem::path export_path;
  static std::string format;
  static std::optional<std::filesystem::path> out;
  exporter->add_option("file", export_path, "The .gsp file")->required();
  exporter
      ->add_option("--format", format,
                   "ply (the grid mesh), pcd (organized cloud) or png (16-bit depth and its "
                   ".camera.json)")
      ->check(CLI::IsMember({"ply", "pcd", "png"}))
      ->required();
  exporter->add_option("-o,--out", out,
                       "The file to write (default: FILE with the format's extension)");
  exporter->callback([] { exportPatch(export_path, format, out); });
}

}  // namespace gridscan::cli
