#include "drivers/camera/v4l2/device_uri.h"

#include "drivers/camera/v4l2/formats.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers::v4l2 {

DeviceUri parseDeviceUri(std::string_view argument, const std::string& id) {
  DeviceUri uri;
  const std::size_t query = argument.find('?');
  uri.device = std::string(argument.substr(0, query));
  if (uri.device.empty())
    throw Error(id + ": no device: name a node (v4l2:/dev/video0), a card name or a bus info");
  if (query == std::string_view::npos) return uri;

  const std::string_view option = argument.substr(query + 1);
  constexpr std::string_view kFormat = "format=";
  if (option.substr(0, kFormat.size()) != kFormat)
    throw Error(id + ": unknown option '" + std::string(option) + "' (the one option is format=)");
  const std::string_view name = option.substr(kFormat.size());
  uri.fourcc = parseFourcc(name);
  if (!uri.fourcc || !deliveredAs(*uri.fourcc))
    throw Error(id + ": format '" + std::string(name) +
                "' is not one this backend delivers (it delivers " +
                fourccList(deliverableFourccs()) + ")");
  return uri;
}

}  // namespace gridscan::drivers::v4l2
